#pragma once

/// @file
/// How a result was made: the program (version, git revision), the scenario file (its path and
/// the SHA-256 of its bytes), every effective setting after overrides, the command line, and the
/// start and end times. Every output carries one (docs/outputs.md, "Provenance"); merge and
/// `compare --montecarlo` compare the settings that change the statistics before they combine
/// two results (statistics_mismatch()).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace lincov_mc::core {

/// The provenance of one run.
struct Provenance {
  std::string program = "lincov-mc";
  std::string version;                    ///< kVersion
  std::string revision;                   ///< kRevision (git)
  std::string command;                    ///< the subcommand: "montecarlo", "compare", ...
  std::vector<std::string> command_line;  ///< argv as given
  std::string scenario_path;              ///< as the user gave it
  std::string scenario_sha256;            ///< SHA-256 of the scenario file's bytes (hex)
  /// Every effective setting, after command-line overrides: system, filter, error_scale,
  /// study_index, seed, sample_range, threads, store, ... (the command decides which apply).
  nlohmann::ordered_json settings = nlohmann::ordered_json::object();
  std::string started_utc;   ///< ISO 8601, UTC
  std::string finished_utc;  ///< ISO 8601, UTC; empty while the run is going on
};

/// A provenance for `command` with the program's version and revision, `argv`, the scenario's
/// path and digest (none if `scenario_path` is empty) and the start time (now).
/// @throws std::runtime_error if the scenario file cannot be read.
Provenance make_provenance(const std::string& command, const std::vector<std::string>& argv,
                           const std::string& scenario_path);

/// The JSON object docs/outputs.md describes (field order fixed).
nlohmann::ordered_json to_json(const Provenance& p);

/// The provenance a JSON object describes. @throws std::invalid_argument naming a missing or
/// malformed field.
Provenance provenance_from_json(const nlohmann::ordered_json& j);

/// The settings that change the statistics of a Monte Carlo run: a result flown with different
/// values of any of them must never be merged with or compared as this one. `overrides` is
/// present only in runs of a scenario with values replaced from Python (docs/python.md),
/// `only_source` only in runs of `compare --only-source` (docs/budget.md).
inline const std::vector<std::string>& statistics_settings() {
  static const std::vector<std::string> keys = {"format",    "system",      "scenario_sha256",
                                                "filter",    "error_scale", "study_index",
                                                "overrides", "only_source", "seed"};
  return keys;
}

/// The first setting of statistics_settings() (scenario_sha256 is the provenance's own field)
/// whose values differ between `a` and `b`, as "name (A vs B)"; empty if none does.
std::string statistics_mismatch(const Provenance& a, const Provenance& b);

/// SHA-256 of `bytes`, as 64 lowercase hex digits (OpenSSL EVP).
std::string sha256_hex(std::string_view bytes);

/// SHA-256 of a file's bytes. @throws std::runtime_error naming the file if it cannot be read.
std::string sha256_file(const std::filesystem::path& file);

/// The current time, UTC, as "2026-12-20T14:25:07Z".
std::string utc_now();

}  // namespace lincov_mc::core
