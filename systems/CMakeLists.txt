# systems/: closed-loop systems wiring truth/ and flight/ behind core's system interface.
lincov_mc_add_layer(systems
  SOURCES
    src/translational_system.cpp
    src/translational_scenario.cpp
    src/rendezvous_system.cpp
    src/rendezvous_scenario.cpp
    src/event_timeline.cpp
    src/registry.cpp
    src/rendezvous_schema.cpp
    src/translational_schema.cpp
    src/section_io.cpp
    src/error_scaling.cpp
  DEPS
    lincov_mc::truth
    lincov_mc::flight)
