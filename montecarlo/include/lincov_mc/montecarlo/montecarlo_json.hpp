#pragma once

/// @file
/// montecarlo.json: the Monte Carlo run as JSON (the contract docs/montecarlo.md describes), and
/// the reader that loads it back into a MonteCarloRun (for merge_monte_carlo()).
///
/// Doubles are written by nlohmann_json's shortest round-trip form and read back exactly, so a
/// read-back run equals the written one to the bit. Every field except `threads` and `timing_s`
/// is the same for any thread count.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "lincov_mc/montecarlo/monte_carlo.hpp"

namespace lincov_mc::montecarlo {

/// The JSON document of a run (field order as in docs/montecarlo.md).
nlohmann::ordered_json monte_carlo_to_json(const MonteCarloRun& run);

/// The run a JSON document describes: metadata, reference, per-sample values (if present),
/// covariance sums, statistics (from the full matrices) and the drawn-value check.
/// @throws std::invalid_argument naming the missing or malformed field.
MonteCarloRun monte_carlo_from_json(const nlohmann::ordered_json& j);

/// monte_carlo_to_json(run) as text (one-space indentation).
std::string monte_carlo_json_text(const MonteCarloRun& run);

/// Writes `file` atomically: the text goes to a temporary file in the same directory, which is
/// then renamed over `file` (std::filesystem::rename), so a reader never sees half a file.
/// @throws std::runtime_error if the file cannot be written.
void write_monte_carlo_json(const MonteCarloRun& run, const std::filesystem::path& file);

/// Reads a montecarlo.json written by write_monte_carlo_json().
/// @throws std::runtime_error if the file cannot be read or parsed, std::invalid_argument if a
///   field is missing or malformed.
MonteCarloRun read_monte_carlo_json(const std::filesystem::path& file);

}  // namespace lincov_mc::montecarlo
