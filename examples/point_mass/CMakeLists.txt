# The worked example of docs/adding_a_model.md: a closed-loop system and its scenario schema added
# beside the project, touching no file of core/, the engines or systems/. Built with the tests
# (tests/CMakeLists.txt adds this folder).
add_library(lincov_mc_example_point_mass STATIC point_mass.cpp)
target_include_directories(lincov_mc_example_point_mass PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lincov_mc_example_point_mass PUBLIC lincov_mc::core lincov_mc::flight
                      lincov_mc::systems fmt::fmt)

# Its scenario read by its own schema, its Jacobians against autodiff, Monte Carlo against
# LinCov (about 2 s).
lincov_mc_add_test(example_point_mass_test SOURCES point_mass_test.cpp
  DEPS lincov_mc_example_point_mass lincov_mc_app lincov_mc::lincov lincov_mc::montecarlo
       lincov_mc::validation)
