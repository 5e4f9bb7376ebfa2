# studies/: analyses that compose scenarios, systems and engines — the sweep (trade studies).
lincov_mc_add_layer(studies
  SOURCES src/planning.cpp src/sweep_grid.cpp src/sweep.cpp src/sweep_output.cpp src/sweep_report.cpp
  DEPS lincov_mc::core lincov_mc::systems lincov_mc::lincov lincov_mc::validation TBB::tbb fmt::fmt
       nlohmann_json::nlohmann_json)
