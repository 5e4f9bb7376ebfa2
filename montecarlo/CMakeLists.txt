# montecarlo/: sample runner. Knows only core's closed-loop system interface.
lincov_mc_add_layer(montecarlo
  SOURCES src/random_streams.cpp src/exact_sum.cpp src/consistency.cpp src/run_sums.cpp src/monte_carlo.cpp src/montecarlo_json.cpp
          src/sample_store.cpp src/run_folder.cpp src/replay.cpp
  DEPS lincov_mc::core TBB::tbb Random123::Random123 nlohmann_json::nlohmann_json HDF5::HDF5)
