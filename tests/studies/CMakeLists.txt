# studies/: the sweep's grid, outputs and parallel runs (the command line's own tests are in
# tests/app/sweep_cli_test.cpp).
lincov_mc_add_test(studies_test SOURCES sweep_grid_test.cpp sweep_test.cpp
                   DEPS lincov_mc::studies lincov_mc::systems)
# The plan's candidates, figures and selection (studies/planning.hpp), on synthetic LinCov results.
lincov_mc_add_test(studies_planning_test SOURCES planning_test.cpp DEPS lincov_mc::studies)
