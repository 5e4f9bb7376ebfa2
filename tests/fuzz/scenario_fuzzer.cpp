// libFuzzer target over the scenario reader, validation and describe() (docs/hardening.md).
// Built with -DLINCOV_MC_FUZZ=ON and CXX=clang++-14.

#include <cstddef>
#include <cstdint>

#include "scenario_fuzz_entry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return lincov_mc::fuzz::run_scenario_input(data, size);
}
