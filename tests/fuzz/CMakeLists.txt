# The fuzzed function, shared by the libFuzzer target and the corpus replay test.
add_library(lincov_mc_fuzz_entry STATIC scenario_fuzz_entry.cpp)
target_link_libraries(lincov_mc_fuzz_entry PUBLIC lincov_mc::core lincov_mc::systems_schemas)

if(LINCOV_MC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LINCOV_MC_FUZZ needs clang (CXX=clang++-14)")
  endif()
  add_executable(scenario_fuzzer scenario_fuzzer.cpp)
  target_link_libraries(scenario_fuzzer PRIVATE lincov_mc_fuzz_entry)
  target_link_options(scenario_fuzzer PRIVATE -fsanitize=fuzzer)
endif()

# Every corpus file through the same function, in the normal (gcc) build.
lincov_mc_add_test(fuzz_corpus_test SOURCES corpus_replay_test.cpp DEPS lincov_mc_fuzz_entry
  LABELS sanitize)
