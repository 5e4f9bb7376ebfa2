#pragma once

/// @file
/// The human-readable comparison report: one self-contained HTML file (no network; plots are
/// inline SVG made by gnuplot, `set terminal svg`, through a pipe) and a Markdown summary.
/// Without gnuplot the report says so in place of each plot. Sections and how to read them:
/// docs/report.md.
///
/// What the engines report (core::EngineResults) is always enough for the verdict, the tables and
/// the 3σ time histories. Everything else is passed in a ReportData: the Monte Carlo's per-sample
/// records (faint sample trajectories, the scatter of the dispersion ellipses, the Δv
/// histograms), the scenario summary, and the sections other commands add — the options of
/// `plan` with their arrival ellipses, and error against range (the paper's Fig. 8).

#include <Eigen/Core>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "lincov_mc/core/engine_results.hpp"
#include "lincov_mc/core/statistic.hpp"
#include "lincov_mc/lincov/validity.hpp"
#include "lincov_mc/montecarlo/monte_carlo.hpp"
#include "lincov_mc/validation/comparison.hpp"

namespace lincov_mc::validation {

struct ReportOptions {
  std::string gnuplot = "gnuplot";  ///< gnuplot executable (looked up on PATH)
  std::string title;                ///< page title; "LinCov vs Monte Carlo — <scenario>" if empty
  int trajectory_samples = 20;      ///< faint sample trajectories per panel (the first samples)
  int scatter_samples = 300;        ///< at most this many samples in each ellipse scatter
  /// Matrices whose dispersion ellipses are drawn at every key time, for every report block
  /// of 3 components ("D_true", "D_nav", "P_true").
  std::vector<core::Statistic> ellipse_matrices = {core::Statistic::kDTrue,
                                                   core::Statistic::kPTrue};
};

/// How the components of one report block are named and measured, for axis labels.
struct BlockAxes {
  std::string quantity;                 ///< e.g. "relative position (LVLH)"
  std::vector<std::string> components;  ///< e.g. {"downrange", "crosstrack", "altitude"}
  std::string unit;                     ///< e.g. "m"; empty if none
};

/// The axes of a report block by the project's naming (docs/report.md): a 3-vector block named
/// `r` or `*.r` is a position in LVLH [downrange, crosstrack, altitude] in m, `v` / `*.v` its
/// velocity in m/s; an attitude block (or one named `*.theta`) is a rotation error in rad;
/// anything else is "component i" without a unit.
BlockAxes default_block_axes(const core::StateBlock& block);

/// The scenario summary at the top of the report.
struct ScenarioSummary {
  std::string file;             ///< scenario file as given
  std::string description;      ///< the scenario's description
  std::string program_version;  ///< "lincov-mc <version>"
  /// Further inputs as (name, value) rows (system, filter, duration, ...), in order.
  std::vector<std::pair<std::string, std::string>> inputs;
  std::string text;  ///< the scenario file's text, shown folded (empty: not shown)
};

/// One candidate plan of `plan` (paper Example A: the midcourse at T−2, T−5, T−10 min or none).
struct PlanOption {
  std::string name;                ///< e.g. "T-5 min"
  double dv_3sigma_mps = 0.0;      ///< 3σ of the total Δv of the plan [m/s]
  Eigen::Matrix3d arrival_cov_m2;  ///< LinCov arrival position dispersion, LVLH [m²]
  bool meets_requirement = false;  ///< the plan meets the dispersion requirement
};

/// The `plan` section: the options table and the arrival ellipse of each option.
struct PlanSection {
  std::string requirement;  ///< the requirement in words, e.g. "arrival position within ±4 m 3σ"
  /// Half-width of the required arrival box per axis, 3σ [m]; drawn on the ellipse plots
  /// (NaN: not drawn).
  double requirement_3sigma_m = std::numeric_limits<double>::quiet_NaN();
  std::string chosen;  ///< name of the chosen option (empty: none meets the requirement)
  std::vector<PlanOption> options;
  BlockAxes axes{"arrival position (LVLH)", {"downrange", "crosstrack", "altitude"}, "m"};
};

/// One curve of an error-against-range plot.
struct RangeSeries {
  std::string label;            ///< e.g. "feature knowledge 0.1 cm 3σ"
  std::vector<double> range_m;  ///< range [m]
  std::vector<double> value;    ///< the plotted quantity (a 3σ), same length
};

/// One plot of error against range (paper Fig. 8: relative attitude and position error).
struct RangePlot {
  std::string id;       ///< plot id suffix: the figure's id is "range-<id>"
  std::string title;    ///< e.g. "relative attitude navigation error"
  std::string y_label;  ///< with its unit, e.g. "3σ error [rad]"
  std::vector<RangeSeries> series;
  bool log_x = true;  ///< logarithmic range axis (the approach spans 20 m to 0.6 m)
  bool log_y = false;
};

/// What the report shows beyond the engines' statistics.
struct ReportData {
  /// The Monte Carlo's per-sample records (MonteCarloRun::samples, kept with keep_samples), in
  /// the engines' key-time, maneuver and grid order. Null or empty: no sample trajectories,
  /// scatter or histograms (the report says so).
  const std::vector<montecarlo::SampleRecord>* samples = nullptr;
  /// The Monte Carlo's filter-consistency check (MonteCarloRun::consistency): NEES per key time
  /// with its χ² band and verdict, NIS per sensor, diverged samples. Null: no section.
  const montecarlo::ConsistencySummary* consistency = nullptr;
  ScenarioSummary scenario;
  std::map<std::string, BlockAxes> axes;  ///< by report block name; default_block_axes() else
  std::optional<PlanSection> plan;        ///< the `plan` section, if any
  std::vector<RangePlot> error_vs_range;  ///< the error-against-range section, if any
  /// LinCov's validity events (LinCovResults::validity, `--validity`): plotted per sensor
  /// against time with the threshold marked (docs/validity.md). Empty: no section.
  std::vector<lincov::ValidityEvent> validity;
  /// LinCov's second-order covariance (LinCovResults::second_order, the same key times and
  /// maneuvers as the LinCov results drawn): the validity section lists the rows whose σ it
  /// moves most (docs/validity.md "Predicted σ ratio"). Null: no list.
  const core::EngineResults* second_order = nullptr;
};

/// Whether `gnuplot` runs (`gnuplot --version` exits 0).
bool gnuplot_available(const std::string& gnuplot = "gnuplot");

/// The HTML report (docs/report.md): the verdict first; at a glance, the rows outside the
/// family-wise interval per key time and matrix; the rows outside their interval; the
/// scenario summary; per report block the 3σ time histories of D_true, D_nav, P_true and P̂
/// (LinCov against the Monte Carlo, with faint sample trajectories); dispersion ellipses at the
/// key times with the Monte Carlo scatter; Δv per maneuver (LinCov 3σ against the Monte Carlo
/// histogram); the `plan` options and error against range when given; the ratio table with
/// intervals (failing rows marked); whole-block, mean and correlation tests.
/// Every plot is a `<figure class="plot" id="...">` holding one inline SVG; plot_ids() lists the
/// ids it draws.
std::string html_report(const Comparison& comparison, const core::EngineResults& lincov,
                        const core::EngineResults& mc, const ComparisonSetup& setup,
                        const ReportData& data, const ReportOptions& options = {});

/// html_report() without ReportData: no samples, no scenario summary, no extra sections.
std::string html_report(const Comparison& comparison, const core::EngineResults& lincov,
                        const core::EngineResults& mc, const ComparisonSetup& setup,
                        const ReportOptions& options = {});

/// The ids of the plots html_report() draws for these inputs, in page order (independent of
/// whether gnuplot is present).
std::vector<std::string> plot_ids(const Comparison& comparison, const core::EngineResults& lincov,
                                  const core::EngineResults& mc, const ComparisonSetup& setup,
                                  const ReportData& data, const ReportOptions& options = {});

/// The report of LinCov alone — for `plan` (and a LinCov run): the plan decision first when
/// data.plan is given, then the plan options and their arrival ellipses, the scenario summary,
/// the LinCov 3σ time histories (P̂ against LinCov's P_true), LinCov's dispersion ellipses at the
/// key times, the Δv table, and error against range when given. No Monte Carlo, no ratio tables;
/// data.samples is not used. `setup` gives the layouts, Δv labels, scenario name and LinCov time.
std::string lincov_html_report(const core::EngineResults& lincov, const ComparisonSetup& setup,
                               const ReportData& data, const ReportOptions& options = {});

/// The ids of the plots lincov_html_report() draws, in page order.
std::vector<std::string> lincov_plot_ids(const core::EngineResults& lincov,
                                         const ComparisonSetup& setup, const ReportData& data,
                                         const ReportOptions& options = {});

/// Writes lincov_html_report() to `path`, atomically.
void write_lincov_report(const core::EngineResults& lincov, const ComparisonSetup& setup,
                         const ReportData& data, const std::filesystem::path& path,
                         const ReportOptions& options = {});

/// The Markdown summary of LinCov alone: the plan decision, Δv per maneuver, the plan options.
std::string lincov_markdown_summary(const core::EngineResults& lincov, const ComparisonSetup& setup,
                                    const ReportData& data);

/// Writes report.html (write_lincov_report()) and summary.md (lincov_markdown_summary()) into
/// `dir` (created if missing) — what `plan` writes for people.
/// @throws std::runtime_error naming the file if one cannot be written.
void write_lincov_outputs(const core::EngineResults& lincov, const ComparisonSetup& setup,
                          const ReportData& data, const std::filesystem::path& dir,
                          const ReportOptions& options = {});

/// Writes html_report() to `path`, atomically.
void write_html_report(const Comparison& comparison, const core::EngineResults& lincov,
                       const core::EngineResults& mc, const ComparisonSetup& setup,
                       const ReportData& data, const std::filesystem::path& path,
                       const ReportOptions& options = {});

/// Writes html_report() without ReportData to `path`, atomically.
void write_html_report(const Comparison& comparison, const core::EngineResults& lincov,
                       const core::EngineResults& mc, const ComparisonSetup& setup,
                       const std::filesystem::path& path, const ReportOptions& options = {});

/// The Markdown summary: verdict, setup, counts, the rows outside their interval, Δv per
/// maneuver, and the plan options when given.
std::string markdown_summary(const Comparison& comparison, const core::EngineResults& lincov,
                             const core::EngineResults& mc, const ReportData& data);

/// The Markdown summary from the comparison alone: verdict, setup, counts, failing rows.
std::string markdown_summary(const Comparison& comparison);

/// Writes markdown_summary() to `path` (summary.md), atomically.
void write_markdown_summary(const Comparison& comparison, const std::filesystem::path& path);

/// Writes the three outputs of a comparison into `dir` (created if missing): comparison.json
/// (write_comparison_json()), report.html (write_html_report()) and summary.md
/// (markdown_summary()).
/// @throws std::runtime_error naming the file if one cannot be written.
void write_comparison_outputs(const Comparison& comparison, const core::EngineResults& lincov,
                              const core::EngineResults& mc, const ComparisonSetup& setup,
                              const ReportData& data, const std::filesystem::path& dir,
                              const ReportOptions& options = {});

/// write_comparison_outputs() without ReportData.
void write_comparison_outputs(const Comparison& comparison, const core::EngineResults& lincov,
                              const core::EngineResults& mc, const ComparisonSetup& setup,
                              const std::filesystem::path& dir, const ReportOptions& options = {});

}  // namespace lincov_mc::validation
