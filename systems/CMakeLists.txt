# systems/: closed-loop systems wiring truth/ and flight/ behind core's system interface.
lincov_mc_add_layer(systems
  SOURCES
    src/translational_system.cpp
    src/translational_scenario.cpp
    src/rendezvous_system.cpp
    src/rendezvous_scenario.cpp
    src/event_timeline.cpp
    src/registry.cpp
    src/error_scaling.cpp
  DEPS
    lincov_mc::truth
    lincov_mc::flight)

# The systems' scenario schemas and the reader that uses them (scenario_schemas.hpp): core/ only,
# so what reads and validates files (the scenario tests, the fuzzer, the sanitizer build) does not
# compile the truth models and the flight software.
add_library(lincov_mc_systems_schemas
  src/scenario_schemas.cpp
  src/rendezvous_schema.cpp
  src/translational_schema.cpp
  src/section_io.cpp)
add_library(lincov_mc::systems_schemas ALIAS lincov_mc_systems_schemas)
set_target_properties(lincov_mc_systems_schemas PROPERTIES EXPORT_NAME systems_schemas
                                                         POSITION_INDEPENDENT_CODE ${LINCOV_MC_PIC})
target_include_directories(lincov_mc_systems_schemas PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(lincov_mc_systems_schemas PUBLIC lincov_mc_options lincov_mc_core)
install(TARGETS lincov_mc_systems_schemas EXPORT lincov_mc_targets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
target_link_libraries(lincov_mc_systems PUBLIC lincov_mc_systems_schemas)
