# flight/: flight software models (navigation, targeting, control). Depends on core only;
# never includes truth/.
lincov_mc_add_layer(flight DEPS lincov_mc::core)
