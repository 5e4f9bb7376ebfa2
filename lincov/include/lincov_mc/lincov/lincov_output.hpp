#pragma once

/// @file
/// LinCov's output files (docs/lincov.md, "Output contract"):
///
/// - `lincov.json`: system, timing, Jacobian source, options, and the statistics section both
///   engines write (core/engine_results_json.hpp: the layouts, every key time's covariances,
///   every maneuver's reference Δv and Δv covariances, the report σ on the output grid), with
///   LinCov's own fields (augmented C_A, validity);
/// - `lincov_history.csv`: `t_s` and the 3σ of every report component for D_true, D_nav, P_true
///   and P̂ on the output grid.
///
/// Both are written atomically: to a temporary file in the same folder, then renamed.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lincov_mc/core/atomic_file.hpp"
#include "lincov_mc/core/engine_results_json.hpp"
#include "lincov_mc/core/state_layout.hpp"
#include "lincov_mc/lincov/lincov.hpp"

namespace lincov_mc::lincov {

/// The format of lincov.json, and its version (bumped on any incompatible change; a reader
/// refuses any other).
inline constexpr const char* kLinCovJsonFormat = "lincov-mc/lincov";
inline constexpr int kLinCovJsonVersion = 2;

/// What lincov.json holds of the grid by default: the σ of the report quantities, not their
/// covariances (they would double Example A's file).
inline constexpr core::ResultsJsonOptions kLinCovJsonDefaults{.grid_covariances = false};

/// One label per error component of a layout: the block name for a 1-component block,
/// `name[i]` otherwise (e.g. "chaser.r[0]").
std::vector<std::string> component_labels(const core::StateLayout& layout);

/// The layouts of the results' statistics (core/engine_results_json.hpp).
core::ResultLayouts result_layouts(const LinCovResults& results);

/// The lincov.json document (docs/outputs.md): the statistics section of
/// core/engine_results_json.hpp and LinCov's own fields.
nlohmann::json lincov_json(const LinCovResults& results,
                           const core::ResultsJsonOptions& options = kLinCovJsonDefaults);

/// The statistics of a lincov.json document (without the grid's covariances unless the file has
/// them). @throws std::invalid_argument on another format or version, or a missing or
/// malformed field.
core::EngineResultsRead lincov_results_from_json(const nlohmann::json& doc);

/// lincov_results_from_json() of a file. @throws std::runtime_error if it cannot be read or
/// parsed, std::invalid_argument as lincov_results_from_json().
core::EngineResultsRead read_lincov_json(const std::filesystem::path& file);

/// The lincov_history.csv text: header `t_s,D_true.<c>_3sigma,...,D_nav...,P_true...,P_hat...`
/// with <c> the report component labels, one row per grid point, 17 significant digits.
std::string lincov_history_csv(const LinCovResults& results);

/// Writes a file atomically (core/atomic_file.hpp: a temporary file in the same folder, then
/// rename).
using core::write_file_atomically;  // core/atomic_file.hpp

/// The texts of lincov.json and lincov_history.csv, as write_lincov_outputs() writes them.
struct LinCovOutputText {
  std::string json;
  std::string history_csv;
};

/// lincov.json (lincov_json(), in the form dump(1) writes) and lincov_history.csv of `results`.
LinCovOutputText lincov_output_text(const LinCovResults& results);

/// Writes out_dir/lincov.json and out_dir/lincov_history.csv (the folder is created if missing).
/// @throws std::runtime_error naming the file if it cannot be written.
void write_lincov_outputs(const LinCovResults& results, const std::filesystem::path& out_dir);

/// The same, of texts made before (lincov_output_text()).
void write_lincov_outputs(const LinCovOutputText& text, const std::filesystem::path& out_dir);

}  // namespace lincov_mc::lincov
