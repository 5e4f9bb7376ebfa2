// The [study] sweep of `lincov-mc lincov` (study.hpp).

#include "study.hpp"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "lincov_mc/core/atomic_file.hpp"
#include "lincov_mc/core/closed_loop_driver.hpp"
#include "lincov_mc/core/eigen_json.hpp"
#include "lincov_mc/core/input_error.hpp"
#include "lincov_mc/core/text_escape.hpp"
#include "lincov_mc/lincov/lincov_output.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/systems/rendezvous_system.hpp"
#include "lincov_mc/validation/comparison.hpp"
#include "lincov_mc/validation/report.hpp"

namespace lincov_mc::app {

namespace {

/// The upper end of Fig. 8's range axis [m].
constexpr double kFigure8MaxRange_m = 20.0;

std::string value_text(double v) { return fmt::format("{}", v); }

/// The reference proximity range at every grid point and key time (NaN without a proximity
/// phase), from one reference flight (the reference does not depend on the study's error values).
class RangeRecorder final : public core::FlightObserver {
 public:
  explicit RangeRecorder(const systems::RendezvousSystem* sys) : sys_(sys) {}
  void at_grid(const core::ClosedLoopState& s, int /*grid_index*/) override {
    grid.push_back(range(s));
  }
  void at_key_time(const core::ClosedLoopState& s, int /*key*/) override {
    keys.push_back(range(s));
  }
  std::vector<double> grid, keys;

 private:
  double range(const core::ClosedLoopState& s) const {
    return sys_ != nullptr ? sys_->proximity_range_m(s.x)
                           : std::numeric_limits<double>::quiet_NaN();
  }
  const systems::RendezvousSystem* sys_;
};

Eigen::Vector3d sigma3(const Eigen::MatrixXd& report_cov, const core::StateBlock& b) {
  return 3.0 * report_cov.block(b.error_offset, b.error_offset, 3, 3)
                   .diagonal()
                   .cwiseMax(0.0)
                   .cwiseSqrt();
}

StudyPoint point(const core::StateLayout& report, const std::string& name, double t_s,
                 double range_m, const Eigen::MatrixXd& P_true, const Eigen::MatrixXd& P_hat) {
  const core::StateBlock& r = report.block("rel.r");
  const core::StateBlock& q = report.block("rel.q");
  StudyPoint p;
  p.name = name;
  p.t_s = t_s;
  p.range_m = range_m;
  p.position_P_true_sigma3_m = sigma3(P_true, r);
  p.position_P_hat_sigma3_m = sigma3(P_hat, r);
  p.attitude_P_true_sigma3_rad = sigma3(P_true, q);
  p.attitude_P_hat_sigma3_rad = sigma3(P_hat, q);
  return p;
}

nlohmann::json to_json(const StudyPoint& p) {
  nlohmann::json j = {
      {"t_s", p.t_s},
      {"range_m", std::isfinite(p.range_m) ? nlohmann::json(p.range_m) : nullptr},
      {"position_P_true_sigma3_m", core::vector_json<nlohmann::json>(p.position_P_true_sigma3_m)},
      {"position_P_hat_sigma3_m", core::vector_json<nlohmann::json>(p.position_P_hat_sigma3_m)},
      {"attitude_P_true_sigma3_rad",
       core::vector_json<nlohmann::json>(p.attitude_P_true_sigma3_rad)},
      {"attitude_P_hat_sigma3_rad", core::vector_json<nlohmann::json>(p.attitude_P_hat_sigma3_rad)},
      {"position_P_true_rss_sigma3_m", p.position_P_true_sigma3_m.norm()},
      {"position_P_hat_rss_sigma3_m", p.position_P_hat_sigma3_m.norm()},
      {"attitude_P_true_rss_sigma3_rad", p.attitude_P_true_sigma3_rad.norm()},
      {"attitude_P_hat_rss_sigma3_rad", p.attitude_P_hat_sigma3_rad.norm()}};
  if (!p.name.empty()) j["name"] = p.name;
  return j;
}

/// Fig. 8's two plots: per value, the P_true and P̂ RSS 3σ against range.
std::vector<validation::RangePlot> range_plots(const StudyResult& study) {
  validation::RangePlot att{
      "attitude", "relative attitude navigation error", "3σ error [rad]", {}, true, true};
  validation::RangePlot pos{
      "position", "relative position navigation error", "3σ error [m]", {}, true, true};
  for (const StudyCase& c : study.cases) {
    validation::RangeSeries at{"P_true, " + c.label, {}, {}}, ah{"P_hat, " + c.label, {}, {}};
    validation::RangeSeries pt{"P_true, " + c.label, {}, {}}, ph{"P_hat, " + c.label, {}, {}};
    for (const StudyPoint& p : c.curve) {
      for (validation::RangeSeries* s : {&at, &ah, &pt, &ph}) s->range_m.push_back(p.range_m);
      at.value.push_back(p.attitude_P_true_sigma3_rad.norm());
      ah.value.push_back(p.attitude_P_hat_sigma3_rad.norm());
      pt.value.push_back(p.position_P_true_sigma3_m.norm());
      ph.value.push_back(p.position_P_hat_sigma3_m.norm());
    }
    att.series.push_back(std::move(at));
    att.series.push_back(std::move(ah));
    pos.series.push_back(std::move(pt));
    pos.series.push_back(std::move(ph));
  }
  return {att, pos};
}

}  // namespace

core::Scenario load_study_case(const std::filesystem::path& path, const core::Scenario& base,
                               int index) {
  if (!base.study) {
    throw core::InputError(
        {"command line", 0, 0}, "--study-index", "a scenario with a [study]",
        "no [study] in " + path.string(),
        "option '--study-index': the scenario " + path.string() + " has no [study]");
  }
  const int n = static_cast<int>(base.study->values.size());
  if (index < 0 || index >= n) {
    throw core::InputError(
        {"command line", 0, 0}, "--study-index", fmt::format("an index in [0, {})", n),
        std::to_string(index),
        fmt::format(
            "option '--study-index': expected an index in [0, {}) of study.values, found {}", n,
            index));
  }
  const core::ScenarioOverride o{base.study->key,
                                 base.study->values[static_cast<std::size_t>(index)]};
  return systems::load_scenario(path, std::span<const core::ScenarioOverride>(&o, 1));
}

StudyResult run_lincov_study(const core::Scenario& scenario, const SystemRequest& request,
                             const lincov::LinCovOptions& options) {
  const core::Study& st = *scenario.study;
  StudyResult study;
  study.key = st.key;
  study.description = st.description;
  // Every value loaded and built first: bad input stops here, before any work or output.
  std::vector<std::unique_ptr<core::ClosedLoopSystem>> systems;
  for (std::size_t i = 0; i < st.values.size(); ++i) {
    const core::Scenario s = load_study_case(scenario.source_path, scenario, static_cast<int>(i));
    systems.push_back(make_system(s, request));
    StudyCase c;
    c.value = st.values[i];
    const std::string leaf = st.key.substr(st.key.rfind('.') + 1);
    c.label = leaf + " = " + value_text(c.value);
    c.dir = std::filesystem::path("study") / value_text(c.value);
    if (c.value == st.file_value && !study.nominal) study.nominal = i;
    study.cases.push_back(std::move(c));
  }
  const auto* rendezvous = dynamic_cast<const systems::RendezvousSystem*>(systems.front().get());
  // The ranges from the first value's reference flight, recorded as its run flies it.
  RangeRecorder ranges(rendezvous);
  lincov::LinCovOptions first = options;
  first.flight_observer = &ranges;
  double lo = -std::numeric_limits<double>::infinity(), hi = -lo, t0 = -hi;
  if (rendezvous != nullptr && rendezvous->options().proximity.interval_s > 0.0) {
    const systems::RendezvousProximityOptions& p = rendezvous->options().proximity;
    lo = p.end_range_m;
    hi = std::min(kFigure8MaxRange_m, p.start_range_m);
    t0 = p.start_t_s;
  }
  const core::StateLayout& report = systems.front()->report_layout();
  // The values' runs are independent: one task each, on all cores, and a task for each run's
  // output texts, which a core free of runs takes. A run is the same computation whatever
  // thread it is on, so the results do not depend on the thread count.
  tbb::task_group texts;
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, systems.size(), 1),
      [&](const tbb::blocked_range<std::size_t>& cases) {
        for (std::size_t i = cases.begin(); i != cases.end(); ++i) {
          StudyCase& c = study.cases[i];
          c.lincov = lincov::run_lincov(*systems[i], i == 0 ? first : options);
          texts.run([&c] { c.text = lincov::lincov_output_text(c.lincov); });
        }
      },
      tbb::simple_partitioner());
  texts.wait();
  for (StudyCase& c : study.cases) {
    for (std::size_t k = 0; k < c.lincov.key_times.size(); ++k) {
      const core::KeyTimeResult& kt = c.lincov.key_times[k];
      c.key_times.push_back(point(report, kt.name, kt.t_s, ranges.keys.at(k),
                                  kt.stats.report_P_true, kt.stats.report_P_hat));
    }
    for (std::size_t g = 0; g < c.lincov.grid.size(); ++g) {
      const core::GridPointResult& gp = c.lincov.grid[g];
      const double range = ranges.grid.at(g);
      // The proximity phase within the window, with a millimetre of slack at its ends.
      if (!(gp.t_s >= t0 && range >= lo - 1e-3 && range <= hi + 1e-3)) continue;
      c.curve.push_back(point(report, "", gp.t_s, range, gp.report_P_true, gp.report_P_hat));
    }
  }
  return study;
}

void write_study_outputs(const StudyResult& study, const core::Scenario& scenario,
                         const std::filesystem::path& out_dir) {
  // Every file is written by one task: each value's lincov.json and history; the nominal
  // case's (or the first's) at the top, as a plain `lincov` run writes them; the report and
  // summary of that case with Fig. 8 beside it. study.json and study.md on this thread meanwhile.
  const StudyCase& shown = study.cases.at(study.nominal.value_or(0));
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw std::runtime_error("cannot create " + out_dir.string() + ": " + ec.message());
  tbb::task_group writers;
  for (const StudyCase& c : study.cases) {
    writers.run([&c, &out_dir] { lincov::write_lincov_outputs(c.text, out_dir / c.dir); });
  }
  writers.run([&shown, &out_dir] { lincov::write_lincov_outputs(shown.text, out_dir); });
  writers.run([&] {
    const StudyReport report = study_report(study, scenario);
    validation::write_lincov_outputs(shown.lincov, report.setup, report.data, out_dir);
  });
  nlohmann::json cases = nlohmann::json::array();
  for (const StudyCase& c : study.cases) {
    nlohmann::json keys = nlohmann::json::array();
    for (const StudyPoint& p : c.key_times) keys.push_back(to_json(p));
    nlohmann::json curve = nlohmann::json::array();
    for (const StudyPoint& p : c.curve) curve.push_back(to_json(p));
    cases.push_back({{"value", c.value},
                     {"label", c.label},
                     {"dir", c.dir.generic_string()},
                     {"lincov_time_s", c.lincov.timing_s},
                     {"key_times", keys},
                     {"error_vs_range", curve}});
  }
  const nlohmann::json j = {
      {"format", "lincov-mc study"},
      {"format_version", 1},
      {"scenario", scenario.info.name},
      {"key", study.key},
      {"description", study.description},
      {"values", scenario.study->values},
      {"file_value", scenario.study->file_value},
      {"nominal_index", study.nominal ? nlohmann::json(*study.nominal) : nullptr},
      {"error_definition",
       "3-sigma per axis of the report blocks rel.r (LVLH, m) and rel.q (chaser w.r.t. object, "
       "rad); *_rss_* = root-sum-square of the three axes"},
      {"range_definition",
       "|attach point - docking port| of the reference trajectory (m); error_vs_range holds the "
       "grid points of the proximity phase with range in [end_range, min(20 m, start_range)]"},
      {"cases", cases}};
  core::write_file_atomically(out_dir / "study.json", j.dump(1) + "\n");  // finish_outputs()
  core::write_file_atomically(out_dir / "study.md", study_markdown(study));
  writers.wait();
}

StudyReport study_report(const StudyResult& study, const core::Scenario& scenario) {
  const StudyCase& shown = study.cases.at(study.nominal.value_or(0));
  StudyReport r;
  validation::ComparisonSetup& setup = r.setup;
  setup.truth_layout = shown.lincov.truth_layout;
  setup.nav_layout = shown.lincov.nav_layout;
  setup.report_layout = shown.lincov.report_layout;
  setup.dv_labels = shown.lincov.dv_labels;
  setup.scenario = scenario.info.name;
  setup.lincov_time_s = shown.lincov.timing_s;
  validation::ReportData& data = r.data;
  data.scenario.file = scenario.source_path.string();
  data.scenario.description = scenario.info.description;
  std::string values;
  for (const StudyCase& c : study.cases)
    values += (values.empty() ? "" : ", ") + value_text(c.value);
  data.scenario.inputs = {{"study", study.key + " = [" + values + "]"},
                          {"report body", "LinCov of " + shown.label}};
  if (!shown.curve.empty()) data.error_vs_range = range_plots(study);
  return r;
}

std::string study_markdown(const StudyResult& study) {
  std::ostringstream md;
  md << "# Study: " << core::escape_markdown(study.key) << "\n\n"
     << core::escape_markdown(study.description) << "\n\n";
  md << "RSS of the three axes' 3σ; P_true (P̂ in parentheses).\n\n";
  md << "| value | key time | range [m] | position [m] | attitude [rad] |\n";
  md << "|---|---|---|---|---|\n";
  for (const StudyCase& c : study.cases) {
    for (const StudyPoint& p : c.key_times) {
      if (!std::isfinite(p.range_m) || p.range_m > kFigure8MaxRange_m + 1.0) continue;
      md << fmt::format("| {} | {} | {:.3f} | {:.4f} ({:.4f}) | {:.4f} ({:.4f}) |\n",
                        value_text(c.value), p.name, p.range_m, p.position_P_true_sigma3_m.norm(),
                        p.position_P_hat_sigma3_m.norm(), p.attitude_P_true_sigma3_rad.norm(),
                        p.attitude_P_hat_sigma3_rad.norm());
    }
  }
  return md.str();
}

}  // namespace lincov_mc::app
