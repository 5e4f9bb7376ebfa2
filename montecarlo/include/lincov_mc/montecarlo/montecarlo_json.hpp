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

/// The format of montecarlo.json (a reader refuses any other).
inline constexpr const char* kMonteCarloFormat = "lincov_mc.montecarlo/4";
/// File names in a Monte Carlo output folder.
inline constexpr const char* kMonteCarloFile = "montecarlo.json";
inline constexpr const char* kSumsFile = "sums.bin";

/// The JSON document of a run (field order as in docs/montecarlo.md).
nlohmann::ordered_json monte_carlo_to_json(const MonteCarloRun& run);

/// The run a JSON document describes: metadata, reference, statistics (from the full matrices),
/// the drawn-value check, failures and provenance — not the exact sums (sums.bin).
/// @throws std::invalid_argument naming the missing or malformed field.
MonteCarloRun monte_carlo_from_json(const nlohmann::ordered_json& j);

/// monte_carlo_to_json(run) as text (one-space indentation).
std::string monte_carlo_json_text(const MonteCarloRun& run);

/// Writes `file` atomically: the text goes to a temporary file in the same directory, which is
/// then renamed over `file` (std::filesystem::rename), so a reader never sees half a file.
/// @throws std::runtime_error if the file cannot be written.
void write_monte_carlo_json(const MonteCarloRun& run, const std::filesystem::path& file);

/// Writes a run's outputs into `dir`: sums.bin (its exact sums: what merge adds) and
/// montecarlo.json (statistics, failures, provenance), each atomically.
void write_monte_carlo_outputs(const MonteCarloRun& run, const std::filesystem::path& dir);

/// Reads the outputs write_monte_carlo_outputs() wrote, checking that sums.bin and
/// montecarlo.json belong together (the statistics recomputed from the sums equal the JSON's to
/// the bit). @throws std::runtime_error if a file cannot be read, std::invalid_argument if
/// malformed or inconsistent.
MonteCarloRun read_monte_carlo_outputs(const std::filesystem::path& dir);

/// Reads a montecarlo.json written by write_monte_carlo_json().
/// @throws std::runtime_error if the file cannot be read or parsed, std::invalid_argument if a
///   field is missing or malformed.
MonteCarloRun read_monte_carlo_json(const std::filesystem::path& file);

}  // namespace lincov_mc::montecarlo
