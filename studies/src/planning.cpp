#include "lincov_mc/studies/planning.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "lincov_mc/core/closed_loop_driver.hpp"
#include "lincov_mc/core/input_error.hpp"
#include "lincov_mc/core/time_tolerance.hpp"
#include "lincov_mc/lincov/predicted_ratio.hpp"
#include "lincov_mc/systems/registry.hpp"

namespace lincov_mc::studies {

namespace {

using nlohmann::ordered_json;

/// The LVLH axis names of the arrival position block (frames.hpp: x downrange, y crosstrack,
/// z altitude).
constexpr const char* kAxes[] = {"downrange", "crosstrack", "altitude"};

/// 3·√trace of a Δv covariance: the RSS 3σ of the reports [m/s].
double rss_sigma3(const Eigen::MatrixXd& cov) {
  return cov.size() == 0 ? 0.0 : 3.0 * std::sqrt(std::max(0.0, cov.trace()));
}

const core::Planning& planning_of(const core::Scenario& scenario) {
  if (!scenario.planning) {
    throw core::InputError({scenario.source_path.string(), 1, 1}, "planning", "a [planning] table",
                           "nothing",
                           "missing table [planning]: plan needs the maneuver to place, "
                           "midcourse_options_min_before_arrival and "
                           "arrival_position_dispersion_sigma3_m (docs/scenarios.md)");
  }
  return *scenario.planning;
}

/// The first key time at `t_s`, in event order (before any maneuver at that time); null if none.
const core::KeyTimeResult* first_key_time_at(const lincov::LinCovResults& lincov, double t_s) {
  for (const core::KeyTimeResult& k : lincov.key_times) {
    if (std::abs(k.t_s - t_s) <= core::kTimeTolerance_s * std::max(1.0, std::abs(t_s))) return &k;
  }
  return nullptr;
}

ordered_json matrix_json(const Eigen::Matrix3d& m) {
  ordered_json rows = ordered_json::array();
  for (int i = 0; i < 3; ++i) rows.push_back({m(i, 0), m(i, 1), m(i, 2)});
  return rows;
}

ordered_json axes_json(const Eigen::Vector3d& v) {
  ordered_json j;
  for (int i = 0; i < 3; ++i) j[kAxes[i]] = v(i);
  return j;
}

}  // namespace

std::vector<PlanCandidate> plan_candidates(const core::Scenario& scenario) {
  const core::Planning& p = planning_of(scenario);
  const core::Maneuver& m = scenario.maneuvers.at(p.maneuver_index);
  std::vector<PlanCandidate> out = {{"none", std::nullopt}};
  for (const double before_s : p.options_before_arrival_s) {
    out.push_back({fmt::format("T-{:g} min", before_s / 60.0), m.arrival_t_s - before_s});
  }
  return out;
}

core::Scenario candidate_scenario(const core::Scenario& scenario, const PlanCandidate& candidate) {
  const core::Planning& p = planning_of(scenario);
  const std::string& name = scenario.maneuvers.at(p.maneuver_index).name;
  // The file again, with the scenario's own overrides and the candidate's: validated as any file
  // (a candidate is no plan: its [planning] goes).
  std::vector<core::ScenarioOverride> o = scenario.overrides;
  o.push_back({.key = "planning", .remove = true});
  if (candidate.midcourse_t_s) {
    o.push_back({.key = "maneuvers." + name + ".t_s", .value = *candidate.midcourse_t_s});
  } else {
    // Removed: the key times of its events go with it.
    o.push_back({.key = "maneuvers." + name, .remove = true});
    for (const core::KeyTime& k : scenario.timeline.key_times) {
      if (k.side != core::EventSide::kNone && k.event == name) {
        o.push_back({.key = "timeline.key_times." + k.name, .remove = true});
      }
    }
  }
  return systems::load_scenario(scenario.source_path, o);
}

double plan_horizon_s(const core::Scenario& scenario) {
  const core::Planning& p = planning_of(scenario);
  double t = scenario.maneuvers.at(p.maneuver_index).arrival_t_s;
  for (const core::Maneuver& m : scenario.maneuvers) t = std::max(t, m.t_s);
  return t;
}

core::Scenario ending_at(const core::Scenario& scenario, double t_end_s) {
  core::Scenario s = scenario;
  s.timeline.duration_s = std::min(s.timeline.duration_s, t_end_s);
  std::erase_if(s.timeline.key_times, [&](const core::KeyTime& k) {
    return k.side == core::EventSide::kNone && k.t_s > s.timeline.duration_s;
  });
  return s;
}

bool meets_requirement(const Eigen::Vector3d& arrival_sigma3_m, double requirement_sigma3_m) {
  return (arrival_sigma3_m.array() <= requirement_sigma3_m).all();
}

std::optional<std::size_t> select_option(const std::vector<PlanOptionResult>& options) {
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < options.size(); ++i) {
    if (!options[i].meets_requirement) continue;
    if (!best || options[i].total_dv_sigma3_m_s < options[*best].total_dv_sigma3_m_s) best = i;
  }
  return best;
}

PlanOptionResult option_figures(const PlanCandidate& candidate, const lincov::LinCovResults& lincov,
                                const std::string& maneuver, double arrival_t_s,
                                const std::string& position_block, double requirement_sigma3_m,
                                const std::filesystem::path& scenario_file) {
  PlanOptionResult o;
  o.name = candidate.name;
  o.midcourse_t_s = candidate.midcourse_t_s;
  o.lincov_time_s = lincov.timing_s;

  const core::StateBlock& block = lincov.report_layout.block(position_block);
  if (block.error_size != 3) {
    throw std::invalid_argument("planning: report block '" + position_block + "' has " +
                                std::to_string(block.error_size) +
                                " components, expected 3 (a position in LVLH)");
  }
  const core::KeyTimeResult* at_arrival = first_key_time_at(lincov, arrival_t_s);
  if (at_arrival == nullptr) {
    throw core::InputError({scenario_file.string(), 0, 0}, "planning.maneuver",
                           "a maneuver whose arrival is a key time of the system",
                           fmt::format("no key time at the arrival t = {} s", arrival_t_s));
  }
  o.arrival_cov_m2 =
      lincov.report_layout.error_block(at_arrival->stats.report_D_true, position_block);
  o.arrival_sigma3_m = 3.0 * o.arrival_cov_m2.diagonal().cwiseMax(0.0).cwiseSqrt();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(o.arrival_cov_m2);
  for (int i = 0; i < 3; ++i) {  // eigenvalues ascend: largest first
    o.ellipse_semi_axes_sigma3_m(i) = 3.0 * std::sqrt(std::max(0.0, eig.eigenvalues()(2 - i)));
    o.ellipse_axes_lvlh.col(i) = eig.eigenvectors().col(2 - i);
  }

  bool found = false;
  for (const core::ManeuverResultStats& m : lincov.maneuvers) {
    PlanManeuverDv dv;
    dv.name = m.name;
    dv.t_s = m.t_s;
    dv.dv_reference_m_s = m.dv_applied_reference.norm();
    dv.dv_rss_sigma3_m_s = rss_sigma3(m.dv_applied_cov);
    if (dv.dv_reference_m_s > 0.0 && m.dv_applied_cov.rows() == m.dv_applied_reference.size()) {
      const Eigen::VectorXd u = m.dv_applied_reference / dv.dv_reference_m_s;
      dv.dv_magnitude_sigma3_m_s = 3.0 * std::sqrt(std::max(0.0, u.dot(m.dv_applied_cov * u)));
    }
    dv.deterministic =
        dv.dv_magnitude_sigma3_m_s && dv.dv_reference_m_s >= *dv.dv_magnitude_sigma3_m_s;
    dv.dv_sigma3_m_s = dv.deterministic ? *dv.dv_magnitude_sigma3_m_s : dv.dv_rss_sigma3_m_s;
    o.total_dv_sigma3_m_s += dv.dv_sigma3_m_s;
    if (m.name == maneuver) {
      o.midcourse_dv_sigma3_m_s = dv.dv_sigma3_m_s;
      found = true;
    }
    o.maneuvers.push_back(std::move(dv));
  }
  if (found != candidate.midcourse_t_s.has_value()) {
    throw std::logic_error("planning: option '" + candidate.name + "' " +
                           (found ? "has" : "lacks") + " the maneuver '" + maneuver +
                           "' in its LinCov results");
  }
  o.meets_requirement = meets_requirement(o.arrival_sigma3_m, requirement_sigma3_m);
  if (!lincov.second_order.key_times.empty()) {
    PlanValidity v;
    if (const lincov::ValidityEvent* e = largest_before(lincov.validity, arrival_t_s)) {
      v.max_index = e->max_index;
      v.event = e->name;
      v.event_t_s = e->t_s;
    }
    const auto k = static_cast<std::size_t>(at_arrival - lincov.key_times.data());
    const Eigen::Matrix3d d_m2 = lincov.report_layout.error_block(
        lincov.second_order.key_times.at(k).stats.report_D_true, position_block);
    for (int i = 0; i < 3; ++i) {
      const double c = o.arrival_cov_m2(i, i);
      v.arrival_predicted_ratio(i) = c > 0.0 ? lincov::predicted_sigma_ratio(c, d_m2(i, i)) : 1.0;
    }
    v.arrival_sigma3_second_order_m = o.arrival_sigma3_m.cwiseProduct(v.arrival_predicted_ratio);
    for (std::size_t m = 0; m < lincov.maneuvers.size(); ++m) {
      if (lincov.maneuvers[m].name != maneuver) continue;
      const Eigen::MatrixXd& c = lincov.maneuvers[m].dv_applied_cov;
      const Eigen::MatrixXd& d = lincov.second_order.maneuvers.at(m).dv_applied_cov;
      for (Eigen::Index i = 0; i < c.rows(); ++i) {
        if (c(i, i) > 0.0) {
          v.midcourse_dv_predicted_ratio = std::max(
              v.midcourse_dv_predicted_ratio, lincov::predicted_sigma_ratio(c(i, i), d(i, i)));
        }
      }
    }
    v.meets_with_second_order =
        meets_requirement(v.arrival_sigma3_second_order_m, requirement_sigma3_m);
    o.validity = v;
  }
  return o;
}

namespace {

/// LinCov of the options `group` (indices into `systems`), whose flights are all `from`'s up to
/// its time: the group splits there into the sets of options whose timelines still agree after
/// it; a set of one is resumed to its end, a larger set flies what its options share once more
/// (to plan_branch_time() of the set) and splits again — a tree of branch points, each one
/// appended to `branch_points_s` (depth first, in set order).
/// The sets are independent flights from the same checkpoint: each set but the last runs on a
/// thread of its own (std::async), the last on the caller's, so the tree's branches use both
/// cores. Every run is the same computation as alone, whatever thread it is on: the results and
/// the order of `branch_points_s` do not depend on the scheduling.
void split_and_run(const std::vector<std::size_t>& group, const lincov::LinCovCheckpoint& from,
                   const std::vector<PlanCandidate>& candidates,
                   const std::vector<const core::ClosedLoopSystem*>& systems,
                   std::vector<std::optional<lincov::LinCovResults>>& runs,
                   std::vector<double>& branch_points_s) {
  std::vector<bool> placed(group.size(), false);
  std::vector<std::vector<std::size_t>> sets;
  for (std::size_t a = 0; a < group.size(); ++a) {
    if (placed[a]) continue;
    std::vector<std::size_t> set = {group[a]};
    const core::EventTimeline& ta = systems[group[a]]->timeline();
    for (std::size_t b = a + 1; b < group.size(); ++b) {
      if (!placed[b] && core::first_difference_s(ta, systems[group[b]]->timeline()) > from.t_s()) {
        set.push_back(group[b]);
        placed[b] = true;
      }
    }
    sets.push_back(std::move(set));
  }
  // The runs of one set: into `runs` (distinct indices per set), its branch points into `points`.
  const auto run_set = [&](const std::vector<std::size_t>& set, std::vector<double>& points) {
    std::optional<double> t;
    if (set.size() > 1) {
      std::vector<PlanCandidate> set_candidates;
      std::vector<const core::ClosedLoopSystem*> set_systems;
      for (const std::size_t i : set) {
        set_candidates.push_back(candidates[i]);
        set_systems.push_back(systems[i]);
      }
      std::string why;
      t = plan_branch_time(set_candidates, set_systems, why);
    }
    if (!t || *t <= from.t_s()) {
      for (const std::size_t i : set) runs[i] = lincov::resume_lincov(from, *systems[i]);
      return;
    }
    points.push_back(*t);
    split_and_run(set, resume_lincov_until(from, *systems[set.front()], *t), candidates, systems,
                  runs, points);
  };
  std::vector<std::vector<double>> points(sets.size());
  std::vector<std::future<void>> others;
  for (std::size_t k = 0; k + 1 < sets.size(); ++k) {
    others.push_back(std::async(std::launch::async, [&, k] { run_set(sets[k], points[k]); }));
  }
  if (!sets.empty()) run_set(sets.back(), points.back());
  for (std::future<void>& f : others) f.get();  // rethrows a run's exception
  for (const std::vector<double>& p : points) {
    branch_points_s.insert(branch_points_s.end(), p.begin(), p.end());
  }
}

}  // namespace

std::optional<double> plan_branch_time(const std::vector<PlanCandidate>& candidates,
                                       const std::vector<const core::ClosedLoopSystem*>& systems,
                                       std::string& why) {
  if (systems.size() < 2) {
    why = "one option: nothing to share";
    return std::nullopt;
  }
  double earliest_burn_s = std::numeric_limits<double>::infinity();
  for (const PlanCandidate& c : candidates) {
    if (c.midcourse_t_s) earliest_burn_s = std::min(earliest_burn_s, *c.midcourse_t_s);
  }
  const core::ClosedLoopSystem& first = *systems.front();
  std::vector<const core::EventTimeline*> timelines;
  for (const core::ClosedLoopSystem* s : systems) {
    if (!(s->truth_layout() == first.truth_layout() && s->nav_layout() == first.nav_layout() &&
          s->report_layout() == first.report_layout() && s->dv_labels() == first.dv_labels())) {
      why = "full runs: the options' systems have different layouts";
      return std::nullopt;
    }
    timelines.push_back(&s->timeline());
  }
  const std::optional<double> t = core::latest_branch_time(timelines, earliest_burn_s);
  if (!t) {
    why = fmt::format(
        "full runs: no time after the start at or before the earliest burn (t = {:g} s) is a "
        "stop of every option's timeline with the timelines equal before it",
        earliest_burn_s);
    return std::nullopt;
  }
  why = fmt::format(
      "the options share their flight before t = {:g} s (the earliest burn is at t = {:g} s): "
      "flown once, each option resumed from it",
      *t, earliest_burn_s);
  return t;
}

PlanResult run_plan(const core::Scenario& scenario, const SystemFactory& factory,
                    const PlanOptions& options) {
  const std::vector<PlanCandidate> candidates = plan_candidates(scenario);
  const core::Planning& p = *scenario.planning;
  const core::Maneuver& m = scenario.maneuvers.at(p.maneuver_index);
  PlanResult plan;
  plan.scenario = scenario.info.name;
  plan.maneuver = m.name;
  plan.arrival_t_s = m.arrival_t_s;
  plan.position_block = options.position_block;
  plan.requirement_sigma3_m = 3.0 * p.arrival_position_dispersion_sigma_m;
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::unique_ptr<core::ClosedLoopSystem>> systems;
  std::vector<const core::ClosedLoopSystem*> views;
  if (options.end_at_horizon && plan_horizon_s(scenario) < scenario.timeline.duration_s) {
    plan.horizon_s = plan_horizon_s(scenario);
  }
  for (const PlanCandidate& c : candidates) {
    const core::Scenario one = candidate_scenario(scenario, c);
    systems.push_back(factory(plan.horizon_s ? ending_at(one, *plan.horizon_s) : one));
    views.push_back(systems.back().get());
  }
  if (options.branch) {
    plan.branched_at_s = plan_branch_time(candidates, views, plan.branching);
  } else {
    plan.branching = "full runs: branching switched off";
  }
  std::vector<std::optional<lincov::LinCovResults>> runs(candidates.size());
  if (plan.branched_at_s) {
    const lincov::LinCovCheckpoint shared =
        lincov::run_lincov_until(*views.front(), *plan.branched_at_s, options.lincov);
    plan.branch_points_s.push_back(*plan.branched_at_s);
    std::vector<std::size_t> all(candidates.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    split_and_run(all, shared, candidates, views, runs, plan.branch_points_s);
    if (plan.branch_points_s.size() > 1) {
      std::string later;
      for (std::size_t i = 1; i < plan.branch_points_s.size(); ++i) {
        later += fmt::format("{}{:g}", i > 1 ? ", " : "", plan.branch_points_s[i]);
      }
      plan.branching +=
          "; then the options that share more of it branch again, at t = " + later + " s";
    }
  } else {
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      runs[i] = lincov::run_lincov(*views[i], options.lincov);
    }
  }
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    plan.lincov.push_back(std::move(*runs[i]));
    plan.options.push_back(option_figures(candidates[i], plan.lincov.back(), m.name, m.arrival_t_s,
                                          options.position_block, plan.requirement_sigma3_m,
                                          scenario.source_path));
  }
  plan.timing_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  plan.arrival_key_time = first_key_time_at(plan.lincov.front(), plan.arrival_t_s)->name;
  plan.selected = select_option(plan.options);
  return plan;
}

ordered_json plan_json(const PlanResult& plan) {
  ordered_json doc;
  doc["format"] = "lincov-mc/plan";
  doc["format_version"] = kPlanJsonVersion;
  doc["scenario"] = plan.scenario;
  doc["maneuver"] = plan.maneuver;
  doc["arrival_key_time"] = plan.arrival_key_time;
  doc["arrival_t_s"] = plan.arrival_t_s;
  doc["position_block"] = plan.position_block;
  doc["requirement"] = {
      {"arrival_position_sigma3_m", plan.requirement_sigma3_m},
      {"text", fmt::format("arrival position dispersion (D_true) within ±{:g} m 3σ on each LVLH "
                           "axis at '{}'",
                           plan.requirement_sigma3_m, plan.arrival_key_time)}};
  doc["definitions"] = {
      {"maneuver_dv_sigma3_m_s",
       "a burn's 3σ Δv cost: deterministic burn (reference |Δv| >= its first-order magnitude "
       "3σ): dv_magnitude_sigma3_m_s = 3·sqrt(uᵀPu), u the reference Δv direction; statistical "
       "burn: dv_rss_sigma3_m_s = 3·sqrt(trace P); P the applied Δv covariance"},
      {"midcourse_dv_sigma3_m_s", "the planned maneuver's 3σ Δv cost; 0 without a midcourse"},
      {"total_dv_sigma3_m_s",
       "sum of every maneuver's 3σ Δv cost: the budget covering each burn at its 3σ, an upper "
       "bound of the 3σ of the summed Δv magnitudes whatever the correlation between burns"},
      {"selection", "least total_dv_sigma3_m_s among the options that meet the requirement"}};
  ordered_json options = ordered_json::array();
  for (const PlanOptionResult& o : plan.options) {
    ordered_json maneuvers = ordered_json::array();
    for (const PlanManeuverDv& m : o.maneuvers) {
      maneuvers.push_back({{"name", m.name},
                           {"t_s", m.t_s},
                           {"dv_reference_m_s", m.dv_reference_m_s},
                           {"kind", m.deterministic ? "deterministic" : "statistical"},
                           {"dv_sigma3_m_s", m.dv_sigma3_m_s},
                           {"dv_rss_sigma3_m_s", m.dv_rss_sigma3_m_s},
                           {"dv_magnitude_sigma3_m_s",
                            m.dv_magnitude_sigma3_m_s ? ordered_json(*m.dv_magnitude_sigma3_m_s)
                                                      : ordered_json()}});
    }
    options.push_back(
        {{"name", o.name},
         {"midcourse_t_s", o.midcourse_t_s ? ordered_json(*o.midcourse_t_s) : ordered_json()},
         {"arrival_sigma3_m", axes_json(o.arrival_sigma3_m)},
         {"arrival_ellipse_sigma3_m",
          {{"semi_axes_m",
            {o.ellipse_semi_axes_sigma3_m(0), o.ellipse_semi_axes_sigma3_m(1),
             o.ellipse_semi_axes_sigma3_m(2)}},
           {"axes_lvlh", matrix_json(o.ellipse_axes_lvlh.transpose())}}},
         {"arrival_cov_lvlh_m2", matrix_json(o.arrival_cov_m2)},
         {"midcourse_dv_sigma3_m_s", o.midcourse_dv_sigma3_m_s},
         {"total_dv_sigma3_m_s", o.total_dv_sigma3_m_s},
         {"maneuvers", std::move(maneuvers)},
         {"meets_requirement", o.meets_requirement},
         {"lincov_time_s", o.lincov_time_s}});
    if (o.validity) {
      const PlanValidity& v = *o.validity;
      options.back()["validity"] = {
          {"max_index", v.max_index},
          {"event", v.event.empty() ? ordered_json() : ordered_json(v.event)},
          {"event_t_s", v.event.empty() ? ordered_json() : ordered_json(v.event_t_s)},
          {"arrival_predicted_ratio", axes_json(v.arrival_predicted_ratio)},
          {"arrival_sigma3_second_order_m", axes_json(v.arrival_sigma3_second_order_m)},
          {"midcourse_dv_predicted_ratio", v.midcourse_dv_predicted_ratio},
          {"meets_with_second_order", v.meets_with_second_order}};
    }
  }
  doc["options"] = std::move(options);
  doc["selected"] =
      plan.selected ? ordered_json(plan.options[*plan.selected].name) : ordered_json();
  doc["timing_s"] = plan.timing_s;
  doc["horizon_s"] = plan.horizon_s ? ordered_json(*plan.horizon_s) : ordered_json();
  doc["branched_at_s"] = plan.branched_at_s ? ordered_json(*plan.branched_at_s) : ordered_json();
  doc["branch_points_s"] = plan.branch_points_s;
  doc["branching"] = plan.branching;
  return doc;
}

std::string plan_table(const PlanResult& plan) {
  std::ostringstream t;
  t << fmt::format(
      "plan: {} — place '{}'; requirement: arrival position within ±{:g} m 3σ per LVLH axis at "
      "'{}' (t = {:g} s)\n",
      plan.scenario, plan.maneuver, plan.requirement_sigma3_m, plan.arrival_key_time,
      plan.arrival_t_s);
  t << fmt::format("{:<10} {:>10} | {:>9} {:>10} {:>9} | {:>23} | {:>12} {:>11} | {}\n", "option",
                   "burn t [s]", "downrange", "crosstrack", "altitude", "3σ ellipse semi-axes",
                   "midcourse Δv", "total Δv", "meets");
  t << fmt::format("{:<10} {:>10} | {:>30} | {:>23} | {:>24} |\n", "", "", "arrival 3σ [m]", "[m]",
                   "3σ [m/s]");
  for (std::size_t i = 0; i < plan.options.size(); ++i) {
    const PlanOptionResult& o = plan.options[i];
    const bool chosen = plan.selected && *plan.selected == i;
    t << fmt::format(
        "{:<10} {:>10} | {:>9.3f} {:>10.3f} {:>9.3f} | {:>7.3f} {:>7.3f} {:>7.3f} | {:>12.4f} "
        "{:>11.4f} | {}{}\n",
        o.name, o.midcourse_t_s ? fmt::format("{:g}", *o.midcourse_t_s) : std::string("—"),
        o.arrival_sigma3_m(0), o.arrival_sigma3_m(1), o.arrival_sigma3_m(2),
        o.ellipse_semi_axes_sigma3_m(0), o.ellipse_semi_axes_sigma3_m(1),
        o.ellipse_semi_axes_sigma3_m(2), o.midcourse_dv_sigma3_m_s, o.total_dv_sigma3_m_s,
        o.meets_requirement ? "yes" : "NO", chosen ? "  <- selected" : "");
  }
  if (!plan.options.empty() && plan.options.front().validity) {
    t << fmt::format(
        "validity (second-order terms, docs/validity.md; the selection uses the first-order "
        "figures above):\n{:<10} | {:>30} | {:>12} | {:>10} | {}\n",
        "option", "arrival 3σ with them [m]", "Δv σ ratio", "meets", "largest index (event)");
    for (const PlanOptionResult& o : plan.options) {
      const PlanValidity& v = *o.validity;
      t << fmt::format(
          "{:<10} | {:>9.3f} {:>10.3f} {:>9.3f} | {:>12.4f} | {:>10} | {:.3g}{}\n", o.name,
          v.arrival_sigma3_second_order_m(0), v.arrival_sigma3_second_order_m(1),
          v.arrival_sigma3_second_order_m(2), v.midcourse_dv_predicted_ratio,
          v.meets_with_second_order ? "yes" : "NO", v.max_index,
          v.event.empty() ? std::string() : fmt::format(" ({} at {:g} s)", v.event, v.event_t_s));
    }
  }
  if (plan.selected) {
    t << "selected: " << plan.options[*plan.selected].name
      << " (the least total Δv 3σ among the options that meet the requirement)\n";
  } else {
    t << "selected: none — no option meets the requirement\n";
  }
  return t.str();
}

}  // namespace lincov_mc::studies
