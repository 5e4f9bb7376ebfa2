# studies/: the sweep's grid, outputs and parallel runs (the command line's own tests are in
# tests/app/sweep_cli_test.cpp).
lincov_mc_add_test(studies_test SOURCES sweep_grid_test.cpp sweep_test.cpp
                   DEPS lincov_mc::studies lincov_mc::systems)
