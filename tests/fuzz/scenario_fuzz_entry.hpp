#pragma once

// The fuzzed function: a scenario file's bytes through the reader, every validation and
// describe(). Bad input must end in core::InputError (caught here); anything else escaping
// (another exception, a crash, a sanitizer report, a hang) is a finding (docs/hardening.md).

#include <cstddef>
#include <cstdint>

namespace lincov_mc::fuzz {

/// Loads `size` bytes as a scenario file named "fuzz.toml" and describes it.
/// @return 0 (libFuzzer's convention); an InputError is the expected outcome of bad input
int run_scenario_input(const std::uint8_t* data, std::size_t size);

}  // namespace lincov_mc::fuzz
