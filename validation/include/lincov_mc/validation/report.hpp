#pragma once

/// @file
/// The human-readable comparison report: one self-contained HTML file (no network) and a
/// Markdown summary. Plots are made by gnuplot (`set terminal svg`) through a pipe and embedded
/// inline; without gnuplot the report says so in place of each plot.

#include <filesystem>
#include <string>

#include "lincov_mc/core/engine_results.hpp"
#include "lincov_mc/validation/comparison.hpp"

namespace lincov_mc::validation {

struct ReportOptions {
  std::string gnuplot = "gnuplot";  ///< gnuplot executable (looked up on PATH)
  std::string title;                ///< page title; "LinCov vs Monte Carlo — <scenario>" if empty
};

/// Whether `gnuplot` runs (`gnuplot --version` exits 0).
bool gnuplot_available(const std::string& gnuplot = "gnuplot");

/// The HTML report: verdict first, setup, rows outside their interval, the ratio table with
/// intervals (failing rows marked), block, mean and correlation tests, and per report block a
/// time-history plot per component of LinCov 3σ (line, with the 99.73 % sampling band of a
/// Monte Carlo 3σ for N samples) and Monte Carlo 3σ (points), from EngineResults::grid.
std::string html_report(const Comparison& comparison, const core::EngineResults& lincov,
                        const core::EngineResults& mc, const ComparisonSetup& setup,
                        const ReportOptions& options = {});

/// Writes html_report() to `path`, atomically.
void write_html_report(const Comparison& comparison, const core::EngineResults& lincov,
                       const core::EngineResults& mc, const ComparisonSetup& setup,
                       const std::filesystem::path& path, const ReportOptions& options = {});

/// The Markdown summary: verdict, setup, counts, and the rows outside their interval.
std::string markdown_summary(const Comparison& comparison);

/// Writes markdown_summary() to `path` (summary.md), atomically.
void write_markdown_summary(const Comparison& comparison, const std::filesystem::path& path);

/// Writes the three outputs of a comparison into `dir` (created if missing): comparison.json
/// (write_comparison_json()), report.html (write_html_report()) and summary.md
/// (write_markdown_summary()).
/// @throws std::runtime_error naming the file if one cannot be written.
void write_comparison_outputs(const Comparison& comparison, const core::EngineResults& lincov,
                              const core::EngineResults& mc, const ComparisonSetup& setup,
                              const std::filesystem::path& dir, const ReportOptions& options = {});

}  // namespace lincov_mc::validation
