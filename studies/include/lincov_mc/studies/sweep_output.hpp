#pragma once

/// @file
/// The outputs of a sweep (docs/outputs.md, "sweep.json"; docs/sweeps.md): sweep.json (every
/// point's values and outputs), sweep.csv (one row per point), summary.md (the table),
/// report.html (1-D: each output group against the value; 2-D: a heat map per output, with the
/// requirement's contour and, for plan sweeps, the selected option in each cell), and each
/// point's own results in `sweep/<i>/` (lincov.json and lincov_history.csv, or plan.json).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "lincov_mc/studies/sweep.hpp"

namespace lincov_mc::studies {

/// The folder of point `i` relative to the output folder: `sweep/<i>`.
std::filesystem::path point_dir(std::size_t i);

/// The sweep.json document.
nlohmann::ordered_json sweep_json(const SweepResult& sweep);

/// sweep.csv: a header, then one row per point in grid order: the point's index per axis, its
/// values, every column (empty where undefined) and, for plan sweeps, the selected option.
std::string sweep_csv(const SweepResult& sweep);

/// The Markdown table of the points (summary.md without its provenance).
std::string sweep_markdown(const SweepResult& sweep);

/// report.html: the table and the figures drawn by `gnuplot` (the report says so where gnuplot
/// cannot draw).
std::string sweep_html(const SweepResult& sweep, const std::string& gnuplot = "gnuplot");

/// Writes every output into `dir` (which exists), each file atomically.
void write_sweep_outputs(const SweepResult& sweep, const std::filesystem::path& dir);

}  // namespace lincov_mc::studies
