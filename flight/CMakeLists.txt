# flight/: flight software models (navigation, targeting, control). Depends on core only;
# never includes truth/.
lincov_mc_add_layer(flight
  SOURCES
    src/translational_nav.cpp
    src/rendezvous_nav.cpp
    src/rendezvous_guidance.cpp
    src/rendezvous_proximity.cpp
    src/rendezvous_control.cpp
    src/nav_map.cpp
    src/measurement_update.cpp
    src/jacobian_checks.cpp
  DEPS
    lincov_mc::core)
