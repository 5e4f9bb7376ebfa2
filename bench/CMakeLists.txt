find_package(benchmark REQUIRED)
# Google Benchmark targets. Run: build/bench/core_bench (see README, "Benchmarks").
add_executable(core_bench core_bench.cpp)
target_link_libraries(core_bench PRIVATE lincov_mc::core lincov_mc::systems benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(core_bench PRIVATE LINCOV_MC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# End-to-end engine timing: LinCov vs Monte Carlo on the translational system, or with --scenario
# on Example A (LinCov, plan-equivalent, Monte Carlo samples/s/core on 1 and 2 threads).
add_executable(engine_timing engine_timing.cpp)
target_link_libraries(engine_timing PRIVATE lincov_mc::systems lincov_mc::studies
                      lincov_mc::montecarlo)

# One LinCov propagation step of Example A: the structured discretisation and propagation, and
# the dense Van Loan exponential. Run: build/bench/discretization_bench.
add_executable(discretization_bench discretization_bench.cpp)
target_link_libraries(discretization_bench PRIVATE lincov_mc::systems lincov_mc::lincov
                      benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(discretization_bench PRIVATE LINCOV_MC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Step-length study of LinCov on a 6-DOF scenario (docs/lincov.md "Step length and evaluation").
# Run: build/bench/step_length_study --scenario scenarios/example_a.toml
add_executable(step_length_study step_length_study.cpp)
target_link_libraries(step_length_study PRIVATE lincov_mc::systems lincov_mc::lincov)
