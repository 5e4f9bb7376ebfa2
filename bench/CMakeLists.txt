find_package(benchmark REQUIRED)
# Google Benchmark targets. Run: build/bench/core_bench (see README, "Benchmarks").
add_executable(core_bench core_bench.cpp)
target_link_libraries(core_bench PRIVATE lincov_mc::core benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(core_bench PRIVATE LINCOV_MC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
