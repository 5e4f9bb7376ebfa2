# A flight library that links an engine.
lincov_mc_add_layer(flight SOURCES src/upward_include.cpp DEPS lincov_mc::core lincov_mc::lincov)
