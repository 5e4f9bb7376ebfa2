find_package(GTest REQUIRED)
include(GoogleTest)

# Shared test helpers (CompareMatrices, JetClose, named tolerances).
add_library(lincov_mc_test_support STATIC support/test_support.cpp support/linear_toy_system.cpp
            support/browser.cpp)
target_include_directories(lincov_mc_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(lincov_mc_test_support PUBLIC lincov_mc::core GTest::gtest)

# lincov_mc_add_test(NAME SOURCES... [DEPS ...] [LABELS ...] [SLOW filter]): one GoogleTest
# binary, registered with CTest. Every test is labelled `fast` or `slow`: SLOW is a GoogleTest
# filter (`Suite.*:Other.Name*`) of the binary's tests that take more than a few seconds; the
# others are `fast` (`ctest -L fast` runs in under a minute on 2 cores). LABELS are added to every
# test of the binary (`sanitize`: the subset CI runs under AddressSanitizer +
# UndefinedBehaviorSanitizer, docs/hardening.md).
function(lincov_mc_add_test name)
  cmake_parse_arguments(T "" "SLOW" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE lincov_mc_test_support GTest::gtest_main ${T_DEPS})
  target_compile_definitions(${name} PRIVATE
    LINCOV_MC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    LINCOV_MC_EXE="$<TARGET_FILE:lincov-mc>")
  if(T_SLOW)
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                         TEST_FILTER "${T_SLOW}" TEST_LIST ${name}_slow_tests)
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                         TEST_FILTER "-${T_SLOW}" TEST_LIST ${name}_fast_tests)
  else()
    gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                         TEST_LIST ${name}_fast_tests)
  endif()
  # The labels, set once the tests are discovered (at ctest time): gtest_discover_tests'
  # PROPERTIES cannot carry a list, so a label list is set by a script CTest includes after the
  # discovered tests.
  set(script "${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake")
  file(WRITE "${script}" "")
  foreach(speed fast slow)
    set(labels "${speed}")
    list(APPEND labels ${T_LABELS})
    file(APPEND "${script}"
         "if(${name}_${speed}_tests)\n"
         "  set_tests_properties(\${${name}_${speed}_tests} PROPERTIES LABELS \"${labels}\")\n"
         "endif()\n")
  endforeach()
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${script}")
endfunction()

add_subdirectory(core)
add_subdirectory(truth)
add_subdirectory(flight)
add_subdirectory(systems)
add_subdirectory(montecarlo)
add_subdirectory(lincov)
add_subdirectory(validation)
add_subdirectory(studies)
add_subdirectory(app)
add_subdirectory(consumer)
add_subdirectory(fuzz)
add_subdirectory(layering)
add_subdirectory(golden)
# The worked example system of docs/adding_a_model.md and its test.
add_subdirectory(${PROJECT_SOURCE_DIR}/examples/point_mass ${CMAKE_CURRENT_BINARY_DIR}/example_point_mass)
