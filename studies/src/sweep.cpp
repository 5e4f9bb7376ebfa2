// The sweep: every point validated, then LinCov or the plan at each in parallel (sweep.hpp).

#include "lincov_mc/studies/sweep.hpp"

#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "lincov_mc/core/input_error.hpp"
#include "lincov_mc/core/time_tolerance.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/validation/report.hpp"

namespace lincov_mc::studies {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kPositionBlock = "rel.r";  ///< the arrival figures' report block (LVLH)
constexpr const char* kAxisNames[] = {"downrange", "crosstrack", "altitude"};

core::InputError bad_output(std::string_view text, const std::string& expected,
                            const std::string& why) {
  return core::InputError({"command line", 0, 0}, "--output", expected, fmt::format("\"{}\"", text),
                          fmt::format("option '--output {}': {}", text, why));
}

/// "KEY1 = V1, KEY2 = V2" of a point.
std::string point_text(const std::vector<SweepAxis>& axes, const std::vector<std::size_t>& index) {
  std::string text;
  for (std::size_t a = 0; a < axes.size(); ++a) {
    text += fmt::format("{}{}={}", a ? " " : "", axes[a].key, axes[a].values[index[a]]);
  }
  return text;
}

/// A point's bad input as an error of `--set`, naming the point's keys and values; the key is
/// the axis key the loader named, if it named one.
core::InputError refused_point(const std::vector<SweepAxis>& axes,
                               const std::vector<std::size_t>& index, const core::InputError& e) {
  std::string key = "--set";
  for (const SweepAxis& a : axes) {
    if (a.key == e.key()) key = a.key;
  }
  return core::InputError({"command line", 0, 0}, key, e.expected(), e.found(),
                          fmt::format("option '--set': the point {} is refused: {}",
                                      point_text(axes, index), e.what()));
}

/// The arrival time of the `arrival` figures: that of the [planning] maneuver's cw_target, else
/// of the first cw_target; nullopt without one.
std::optional<double> arrival_time_s(const core::Scenario& s) {
  if (s.planning) return s.maneuvers.at(s.planning->maneuver_index).arrival_t_s;
  for (const core::Maneuver& m : s.maneuvers) {
    if (m.kind == core::ManeuverKind::kCwTarget) return m.arrival_t_s;
  }
  return std::nullopt;
}

/// The key time of the `arrival` figures in a LinCov result: the first at the arrival time (in
/// event order), else the last key time; null if there are none.
const core::KeyTimeResult* arrival_key_time(const core::Scenario& s,
                                            const lincov::LinCovResults& r) {
  if (r.key_times.empty()) return nullptr;
  if (const std::optional<double> t = arrival_time_s(s)) {
    for (const core::KeyTimeResult& k : r.key_times) {
      if (std::abs(k.t_s - *t) <= core::kTimeTolerance_s * std::max(1.0, std::abs(*t))) return &k;
    }
  }
  return &r.key_times.back();
}

double requirement_of(const core::Scenario& s) {
  return s.planning ? 3.0 * s.planning->arrival_position_dispersion_sigma_m : kNaN;
}

bool has_position_block(const core::StateLayout& report) {
  return report.contains(kPositionBlock) && report.block(kPositionBlock).error_size == 3;
}

void add_arrival_columns(std::vector<SweepColumn>& cols) {
  const std::string title = "arrival position dispersion, D_true 3σ (LVLH)";
  for (const char* axis : kAxisNames) {
    cols.push_back({fmt::format("arrival_sigma3_m.{}", axis), "m", "arrival", title, axis, false});
  }
  cols.push_back(
      {"arrival_max_axis_sigma3_m", "m", "arrival", title, "largest axis", /*requirement=*/true});
}

void add_dv_column(std::vector<SweepColumn>& cols) {
  cols.push_back({"total_dv_sigma3_m_s", "m/s", "dv", "total 3σ Δv (sum of the maneuvers' 3σ)",
                  "total 3σ Δv", false});
}

/// `--output` as given, or (none given) `arrival` and `dv`.
std::vector<OutputSpec> outputs_or_defaults(const std::vector<OutputSpec>& specs) {
  if (!specs.empty()) return specs;
  return {{OutputSpec::Kind::kArrival, "", core::Statistic::kDTrue, "", "arrival"},
          {OutputSpec::Kind::kDv, "", core::Statistic::kDTrue, "", "dv"}};
}

/// The columns of a LinCov sweep, checked against the first point's scenario and system.
std::vector<SweepColumn> lincov_columns(const std::vector<OutputSpec>& specs,
                                        const core::Scenario& s,
                                        const core::ClosedLoopSystem& system) {
  const core::StateLayout& report = system.report_layout();
  std::vector<SweepColumn> cols;
  const bool defaults = specs.empty();
  const std::vector<OutputSpec> used = outputs_or_defaults(specs);
  for (const OutputSpec& o : used) {
    if (o.kind != OutputSpec::Kind::kBlock) {
      // arrival, and the Δv sum that comes with the arrival figures (option_figures()).
      if (!has_position_block(report)) {
        if (defaults) continue;  // a system without a relative position: neither
        throw bad_output(o.text, "a system with the report block rel.r (3 components)",
                         fmt::format("the system \"{}\" has no report block {} of 3 components",
                                     s.info.system_name, kPositionBlock));
      }
      if (o.kind == OutputSpec::Kind::kArrival) {
        add_arrival_columns(cols);
      } else {
        add_dv_column(cols);
      }
    } else {
      const bool known_time =
          std::any_of(s.timeline.key_times.begin(), s.timeline.key_times.end(),
                      [&](const core::KeyTime& k) { return k.name == o.key_time; });
      if (!known_time) {
        std::string names;
        for (const core::KeyTime& k : s.timeline.key_times)
          names += (names.empty() ? "" : ", ") + k.name;
        throw bad_output(o.text, "a key time of the scenario",
                         fmt::format("no key time '{}' (key times: {})", o.key_time, names));
      }
      if (!report.contains(o.block)) {
        std::string names;
        for (const core::StateBlock& b : report.blocks())
          names += (names.empty() ? "" : ", ") + b.name;
        throw bad_output(o.text, "a report block of the system",
                         fmt::format("no report block '{}' (blocks: {})", o.block, names));
      }
      const core::StateBlock& b = report.block(o.block);
      const validation::BlockAxes axes = validation::default_block_axes(b);
      const std::string title =
          fmt::format("{} 3σ ({}) at '{}'", axes.quantity, to_string(o.matrix), o.key_time);
      for (int i = 0; i < b.error_size; ++i) {
        const std::string component = static_cast<std::size_t>(i) < axes.components.size()
                                          ? axes.components[i]
                                          : fmt::format("{}", i);
        cols.push_back(
            {fmt::format("{}.{}.{}.{}_sigma3", o.key_time, to_string(o.matrix), o.block, component),
             axes.unit, o.text, title, component, false});
      }
    }
  }
  return cols;
}

/// The option names of a plan sweep's columns: the candidates' names when every point has the
/// same ("none", "T-5 min", ...), else (a swept planning option renames its candidate) "option0",
/// "option1", ... in candidate order.
std::vector<std::string> plan_option_names(const std::vector<core::Scenario>& scenarios) {
  std::vector<std::string> names;
  for (const PlanCandidate& c : plan_candidates(scenarios.front())) {
    names.push_back(c.name);
  }
  for (const core::Scenario& s : scenarios) {
    const std::vector<PlanCandidate> cs = plan_candidates(s);
    bool same = cs.size() == names.size();
    for (std::size_t k = 0; same && k < cs.size(); ++k) same = cs[k].name == names[k];
    if (!same) {
      for (std::size_t k = 0; k < names.size(); ++k) names[k] = fmt::format("option{}", k);
      break;
    }
  }
  return names;
}

/// The columns of a plan sweep.
std::vector<SweepColumn> plan_columns(const std::vector<std::string>& names) {
  std::vector<SweepColumn> cols;
  cols.push_back({"selected_total_dv_sigma3_m_s", "m/s", "selected",
                  "total 3σ Δv of the selected option (none: no option meets the requirement)",
                  "selected option", false});
  cols.push_back({"best_arrival_max_axis_sigma3_m", "m", "best_arrival",
                  "least largest-axis arrival 3σ of the options (D_true, LVLH)", "best option",
                  true});
  for (const std::string& name : names) {
    cols.push_back({name + ".total_dv_sigma3_m_s", "m/s", "options_dv",
                    "total 3σ Δv of each option", name, false});
  }
  for (const std::string& name : names) {
    cols.push_back({name + ".arrival_max_axis_sigma3_m", "m", "options_arrival",
                    "largest-axis arrival 3σ of each option (D_true, LVLH)", name, true});
  }
  return cols;
}

double sigma3(const Eigen::MatrixXd& cov, int i) {
  return 3.0 * std::sqrt(std::max(0.0, cov(i, i)));
}

/// A LinCov point's columns (lincov_columns() order).
void lincov_outputs(const std::vector<OutputSpec>& specs, const core::Scenario& s,
                    SweepPointResult& p) {
  const lincov::LinCovResults& r = *p.lincov;
  const core::KeyTimeResult* at = arrival_key_time(s, r);
  const bool position = has_position_block(r.report_layout);
  std::optional<PlanOptionResult> fig;
  if (at != nullptr && position) {
    p.arrival_key_time = at->name;
    fig = option_figures({"", std::nullopt}, r, "", at->t_s, kPositionBlock,
                         std::isfinite(p.requirement_sigma3_m)
                             ? p.requirement_sigma3_m
                             : std::numeric_limits<double>::infinity(),
                         s.source_path);
  }
  const std::vector<OutputSpec> used = outputs_or_defaults(specs);
  for (const OutputSpec& o : used) {
    if (o.kind == OutputSpec::Kind::kArrival) {
      if (!position) continue;
      for (int i = 0; i < 3; ++i) p.outputs.push_back(fig->arrival_sigma3_m(i));
      p.outputs.push_back(fig->arrival_sigma3_m.maxCoeff());
    } else if (o.kind == OutputSpec::Kind::kDv) {
      if (!position) continue;
      p.outputs.push_back(fig->total_dv_sigma3_m_s);
    } else {
      const core::KeyTimeResult* k = nullptr;
      for (const core::KeyTimeResult& kt : r.key_times) {
        if (kt.name == o.key_time) k = &kt;
      }
      const core::StateBlock& b = r.report_layout.block(o.block);
      for (int i = 0; i < b.error_size; ++i) {
        p.outputs.push_back(k == nullptr
                                ? kNaN
                                : sigma3(core::covariance(k->stats, o.matrix, core::Space::kReport),
                                         b.error_offset + i));
      }
    }
  }
}

/// A plan point's columns (plan_columns() order).
void plan_outputs(SweepPointResult& p) {
  const PlanResult& plan = *p.plan;
  if (plan.selected) p.selected = plan.options[*plan.selected].name;
  p.arrival_key_time = plan.arrival_key_time;
  p.outputs.push_back(plan.selected ? plan.options[*plan.selected].total_dv_sigma3_m_s : kNaN);
  double best = std::numeric_limits<double>::infinity();
  for (const PlanOptionResult& o : plan.options) {
    best = std::min(best, o.arrival_sigma3_m.maxCoeff());
  }
  p.outputs.push_back(best);
  for (const PlanOptionResult& o : plan.options) p.outputs.push_back(o.total_dv_sigma3_m_s);
  for (const PlanOptionResult& o : plan.options) {
    p.outputs.push_back(o.arrival_sigma3_m.maxCoeff());
  }
}

}  // namespace

std::string engine_name(SweepEngine engine) {
  return engine == SweepEngine::kPlan ? "plan" : "lincov";
}

OutputSpec parse_output_spec(std::string_view text) {
  OutputSpec o;
  o.text = std::string(text);
  if (text == "arrival") {
    o.kind = OutputSpec::Kind::kArrival;
    return o;
  }
  if (text == "dv") {
    o.kind = OutputSpec::Kind::kDv;
    return o;
  }
  const std::string expected =
      "arrival, dv or KEYTIME:MATRIX:BLOCK (MATRIX D_true, D_nav, "
      "P_true or P_hat)";
  const std::size_t a = text.find(':');
  const std::size_t b = a == std::string_view::npos ? a : text.find(':', a + 1);
  if (b == std::string_view::npos || text.find(':', b + 1) != std::string_view::npos) {
    throw bad_output(text, expected, "expected " + expected);
  }
  o.kind = OutputSpec::Kind::kBlock;
  o.key_time = std::string(text.substr(0, a));
  const std::string_view matrix = text.substr(a + 1, b - a - 1);
  o.block = std::string(text.substr(b + 1));
  if (o.key_time.empty() || o.block.empty())
    throw bad_output(text, expected, "expected " + expected);
  const std::optional<core::Statistic> statistic = core::statistic_from_string(matrix);
  if (!statistic || !core::is_covariance(*statistic)) {
    throw bad_output(
        text, expected,
        fmt::format("expected the matrix D_true, D_nav, P_true or P_hat, found \"{}\"", matrix));
  }
  o.matrix = *statistic;
  return o;
}

PreparedSweep prepare_sweep(const std::filesystem::path& scenario_file, const SweepRequest& request,
                            const SystemFactory& factory) {
  PreparedSweep p;
  p.request = request;
  p.scenario_file = scenario_file;
  p.scenario = systems::load_scenario(scenario_file);
  if (request.engine == SweepEngine::kPlan) {
    if (!request.outputs.empty()) {
      throw bad_output(request.outputs.front().text, "no --output with --plan",
                       "a plan sweep reports the plan's figures (docs/sweeps.md); --output is "
                       "for LinCov sweeps");
    }
    (void)plan_candidates(p.scenario);  // no [planning]: bad input, now
  }
  p.indices = grid_indices(request.axes);
  for (const std::vector<std::size_t>& index : p.indices) {
    std::vector<core::ScenarioOverride> overrides;
    for (std::size_t a = 0; a < request.axes.size(); ++a) {
      overrides.push_back({request.axes[a].key, request.axes[a].values[index[a]]});
    }
    try {
      core::Scenario s = systems::load_scenario(scenario_file, overrides);
      if (request.engine == SweepEngine::kPlan) {
        (void)plan_candidates(s);
        (void)factory(s);  // buildable; run_plan() builds each option's system itself
      } else {
        p.systems.push_back(factory(s));
      }
      p.scenarios.push_back(std::move(s));
    } catch (const core::InputError& e) {
      throw refused_point(request.axes, index, e);
    }
  }
  if (request.engine == SweepEngine::kPlan) {
    // Every point has as many options: the option list's length is the file's.
    p.columns = plan_columns(plan_option_names(p.scenarios));
  } else {
    p.columns = lincov_columns(request.outputs, p.scenarios.front(), *p.systems.front());
  }
  return p;
}

SweepResult run_sweep(PreparedSweep& prepared, const SystemFactory& factory) {
  const SweepRequest& rq = prepared.request;
  SweepResult result;
  result.request = rq;
  result.scenario = prepared.scenario.info.name;
  result.columns = prepared.columns;
  const std::size_t n = prepared.indices.size();
  result.points.resize(n);
  tbb::task_arena arena(rq.threads > 0 ? rq.threads : tbb::task_arena::automatic);
  result.threads = arena.max_concurrency();
  // Points run side by side fill the cores: a covariance thread per run
  // (LinCovOptions::covariance_thread; the same bits either way) would only crowd them.
  lincov::LinCovOptions lincov_options = rq.lincov;
  if (result.threads > 1 && n > 1) lincov_options.covariance_thread = false;
  const auto start = std::chrono::steady_clock::now();
  arena.execute([&] {
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
      SweepPointResult& p = result.points[i];
      const core::Scenario& s = prepared.scenarios[i];
      p.index = prepared.indices[i];
      for (std::size_t a = 0; a < rq.axes.size(); ++a)
        p.values.push_back(rq.axes[a].values[p.index[a]]);
      p.requirement_sigma3_m = requirement_of(s);
      const auto t0 = std::chrono::steady_clock::now();
      if (rq.engine == SweepEngine::kPlan) {
        PlanOptions options;
        options.lincov = lincov_options;
        p.plan = run_plan(s, factory, options);
        p.run_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        plan_outputs(p);
      } else {
        p.lincov = lincov::run_lincov(*prepared.systems[i], lincov_options);
        p.run_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        lincov_outputs(rq.outputs, s, p);
      }
    });
  });
  result.timing_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace lincov_mc::studies
