#pragma once

/// @file
/// The `[study]` sweep of `lincov-mc lincov` (docs/outputs.md, "Study"): one LinCov per value of
/// the study key, each in `<out>/study/<value>/` (lincov.json, lincov_history.csv), the combined
/// `<out>/study.json`, and — for a rendezvous system with a proximity phase — relative attitude
/// and relative position navigation error (P_true 3σ and the filter's P̂ 3σ) against range, the
/// paper's Fig. 8, in `<out>/report.html` and `<out>/summary.md`.
///
/// Range is the proximity range of the reference trajectory (|attach point − docking port|,
/// RendezvousSystem::proximity_range_m()), the abscissa of Fig. 8; the curves run over the grid
/// points of the proximity phase whose range is within [end_range, min(20 m, start_range)].
/// An error in a curve is the root-sum-square of its block's three 3σ (3·√trace); study.json has
/// the per-axis 3σ as well.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/lincov/lincov_output.hpp"
#include "lincov_mc/validation/comparison.hpp"
#include "lincov_mc/validation/report.hpp"
#include "system_factory.hpp"

namespace lincov_mc::app {

/// One point of an error-against-range curve (or a key time).
struct StudyPoint {
  std::string name;  ///< key-time name; empty for grid points
  double t_s = 0.0;
  double range_m = 0.0;  ///< NaN when the system has no proximity range
  Eigen::Vector3d position_P_true_sigma3_m = Eigen::Vector3d::Zero();  ///< rel.r, LVLH per axis
  Eigen::Vector3d position_P_hat_sigma3_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d attitude_P_true_sigma3_rad = Eigen::Vector3d::Zero();  ///< rel.q per axis
  Eigen::Vector3d attitude_P_hat_sigma3_rad = Eigen::Vector3d::Zero();
};

/// One value of the study and its LinCov.
struct StudyCase {
  double value = 0.0;         ///< in the key's file unit
  std::string label;          ///< "<key leaf> = <value>"
  std::filesystem::path dir;  ///< relative to the output folder: study/<value>
  lincov::LinCovResults lincov;
  lincov::LinCovOutputText text;  ///< its lincov.json and history, made beside the other runs
  std::vector<StudyPoint> key_times;
  std::vector<StudyPoint> curve;  ///< grid points within the range window (file comment)
};

struct StudyResult {
  std::string key;
  std::string description;
  std::vector<StudyCase> cases;        ///< in the order of the values
  std::optional<std::size_t> nominal;  ///< the case whose value is the scenario file's own
};

/// The scenario loaded with value `index` of its [study] applied (`--study-index`).
/// @throws core::InputError if the scenario has no [study] or the index is out of range.
core::Scenario load_study_case(const std::filesystem::path& path, const core::Scenario& base,
                               int index);

/// Runs the study of `scenario` (which has a [study]): every value is loaded and its system
/// built before any LinCov runs, so bad input stops the run before anything is written.
StudyResult run_lincov_study(const core::Scenario& scenario, const SystemRequest& request,
                             const lincov::LinCovOptions& options);

/// Writes the study's outputs into `out_dir` (file comment), each file atomically; the nominal
/// case's lincov.json and lincov_history.csv also at the top (the `lincov` contract).
void write_study_outputs(const StudyResult& study, const core::Scenario& scenario,
                         const std::filesystem::path& out_dir);

/// What the study's report.html shows: the nominal case's LinCov (the first if the file's value
/// is not among the values) and Fig. 8's two error-against-range plots.
struct StudyReport {
  validation::ComparisonSetup setup;
  validation::ReportData data;
};
StudyReport study_report(const StudyResult& study, const core::Scenario& scenario);

/// The Markdown table of the study: per value, at each key time of the proximity phase, range and
/// the RSS 3σ of P_true (and P̂) for relative position and attitude.
std::string study_markdown(const StudyResult& study);

}  // namespace lincov_mc::app
