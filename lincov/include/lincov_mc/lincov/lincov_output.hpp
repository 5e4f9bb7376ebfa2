#pragma once

/// @file
/// LinCov's output files (docs/lincov.md, "Output contract"):
///
/// - `lincov.json`: system, timing, Jacobian source, options, the layouts, every key time's
///   covariances (full matrix, σ per component and the diagonal blocks by name), every maneuver's
///   reference Δv and Δv covariances, and the σ time histories of the report quantities on the
///   output grid;
/// - `lincov_history.csv`: `t_s` and the 3σ of every report component for D_true, D_nav, P_true
///   and P̂ on the output grid.
///
/// Both are written atomically: to a temporary file in the same folder, then renamed.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lincov_mc/core/atomic_file.hpp"
#include "lincov_mc/core/state_layout.hpp"
#include "lincov_mc/lincov/lincov.hpp"

namespace lincov_mc::lincov {

/// Version of the lincov.json format (bumped on any incompatible change).
inline constexpr int kLinCovJsonVersion = 1;

/// One label per error component of a layout: the block name for a 1-component block,
/// `name[i]` otherwise (e.g. "chaser.r[0]").
std::vector<std::string> component_labels(const core::StateLayout& layout);

/// The lincov.json document (see docs/lincov.md for every key).
nlohmann::json lincov_json(const LinCovResults& results);

/// The lincov_history.csv text: header `t_s,D_true.<c>_3sigma,...,D_nav...,P_true...,P_hat...`
/// with <c> the report component labels, one row per grid point, 17 significant digits.
std::string lincov_history_csv(const LinCovResults& results);

/// Writes a file atomically (core/atomic_file.hpp: a temporary file in the same folder, then
/// rename).
using core::write_file_atomically;  // core/atomic_file.hpp

/// Writes out_dir/lincov.json and out_dir/lincov_history.csv (the folder is created if missing).
/// @throws std::runtime_error naming the file if it cannot be written.
void write_lincov_outputs(const LinCovResults& results, const std::filesystem::path& out_dir);

}  // namespace lincov_mc::lincov
