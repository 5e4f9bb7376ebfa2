# flight/: flight software models (navigation, targeting, control). Depends on core only;
# never includes truth/.
lincov_mc_add_layer(flight
  SOURCES
    src/translational_nav.cpp
  DEPS
    lincov_mc::core)
