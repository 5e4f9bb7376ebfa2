#pragma once

// Strict command-line values: every number is parsed in full (no sign where none is allowed, no
// wrap-around, no trailing text) and checked against its range before any work starts. A wrong
// value throws core::InputError naming the option ("command line" as its file), which
// lincov-mc reports with exit status 2 (docs/hardening.md, "A strict command line").

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "lincov_mc/core/input_error.hpp"
#include "lincov_mc/core/scenario.hpp"

namespace lincov_mc::app {

/// The largest sample index + 1 of `--samples` (indices key the random streams; 10¹² keeps
/// them exact in a double, as the JSON stores them).
inline constexpr std::int64_t kMaxSampleIndex = 1'000'000'000'000;
/// The most samples one process runs: each kept sample's record stays in memory.
inline constexpr std::int64_t kMaxSamplesPerRun = 1'000'000;
/// compare needs N ≥ 4: the correlation test's Fisher z interval has √(N − 3) in it.
inline constexpr std::int64_t kMinCompareSamples = 4;
/// `--threads`: 0 (all cores) to this many.
inline constexpr int kMaxThreads = 1024;
/// `--points` of check-jacobians.
inline constexpr int kMaxPoints = 1'000'000;
/// `--error-scale K` lies in [kMinErrorScale, the scenario's error_scale_limit].
inline constexpr double kMinErrorScale = 1e-6;

/// A command-line value that is wrong, reported like a scenario error naming the option.
core::InputError bad_option(const std::string& option, const std::string& expected,
                            const std::string& found);

/// A decimal integer in [lo, hi], the whole text (no sign unless lo < 0, no spaces, no '+').
/// @throws core::InputError naming `option`
std::int64_t parse_integer(const std::string& option, std::string_view text, std::int64_t lo,
                           std::int64_t hi, const std::string& what);
/// An unsigned 64-bit decimal integer in [0, 2⁶⁴ − 1], the whole text: `--seed`.
std::uint64_t parse_seed(const std::string& option, std::string_view text);
/// A finite decimal number (the whole text): `--error-scale`.
double parse_number(const std::string& option, std::string_view text, const std::string& what);

/// `--samples N` (samples [0, N)) or `--samples A:B` (the shard [A, B)): 0 ≤ A < B ≤
/// kMaxSampleIndex, B − A ≤ kMaxSamplesPerRun.
struct SampleRange {
  std::int64_t first = 0;
  std::int64_t end = 1000;
};
SampleRange parse_samples(std::string_view text);
/// compare: `--samples N` only, kMinCompareSamples ≤ N ≤ kMaxSamplesPerRun.
SampleRange parse_compare_samples(std::string_view text);

/// The memory of a Monte Carlo of `range` samples (core::estimated_run_bytes) within
/// core::kMaxRunBytes. @throws core::InputError naming `--samples` and the largest count that fits
void check_samples_memory(const SampleRange& range, const core::Scenario& scenario);

/// `--error-scale K`: kMinErrorScale ≤ K ≤ scenario.error_scale_limit (the largest K that keeps
/// every scaled error within the range of its key). @throws core::InputError naming the option
/// and the key that limits K
double check_error_scale(std::string_view text, const core::Scenario& scenario);

/// `--study-index I`: "" (none) or an index in [0, number of study values).
/// @return -1 for none
int parse_study_index(std::string_view text, const core::Scenario& scenario);

/// The subcommand names; `name` if it is one, else throws naming it with the closest one.
void check_subcommand(std::string_view name, const std::vector<std::string>& known);

}  // namespace lincov_mc::app
