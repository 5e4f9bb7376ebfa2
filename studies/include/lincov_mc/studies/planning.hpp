#pragma once

/// @file
/// The planning loop (docs/planning.md; paper Sec. V.A, Figs. 3–5): LinCov of each
/// candidate placement of one midcourse maneuver, and the choice of the least-Δv candidate that
/// meets an arrival position dispersion requirement.
///
/// The candidates come from the scenario's `[planning]` table: "none" (the maneuver removed) and
/// the maneuver at each `midcourse_options_min_before_arrival` time before its arrival. Each
/// candidate is a copy of the scenario with that maneuver's `t_s` changed (or the maneuver
/// removed), built into a closed-loop system by a factory the caller passes — this module knows
/// only core's system interface and scenario, never a particular system.
///
/// Figures of a candidate (docs/planning.md has the definitions and why):
/// - the arrival key time: the first LinCov key time at the arrival time of the planned
///   maneuver's cw_target (in event order: before any maneuver there, e.g. "arrival-");
/// - arrival position dispersion: D_true of the report block `position_block` (relative position
///   in LVLH) there, its 3σ per axis and its 3σ ellipsoid (principal semi-axes and directions);
/// - each maneuver's 3σ Δv (PlanManeuverDv::dv_sigma3_m_s), from the applied Δv covariance
///   (execution errors included: the applied Δv is what the propellant pays for): the
///   first-order 3σ of |Δv| for a deterministic burn (nominal above its dispersion), the RSS
///   3σ = 3·√trace for a statistical one;
/// - the midcourse 3σ Δv: that of the planned maneuver (0 for "none");
/// - the total 3σ Δv: the sum of the maneuvers' 3σ Δv — the propellant budget that covers every
///   burn at its own 3σ, and an upper bound of the 3σ of the summed Δv magnitudes whatever the
///   correlation between burns (σ of a sum ≤ sum of σ).
///
/// A candidate meets the requirement when its arrival 3σ is within the required 3σ on every
/// axis; the selected candidate is the one with the least total 3σ Δv among those that meet it
/// (the first in candidate order on a tie), or none.

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "lincov_mc/core/closed_loop_system.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/lincov/lincov.hpp"

namespace lincov_mc::studies {

/// Version of the plan.json format (bumped on any incompatible change).
inline constexpr int kPlanJsonVersion = 1;

/// One candidate placement of the planned maneuver.
struct PlanCandidate {
  std::string name;                     ///< "none", "T-5 min", ...
  std::optional<double> midcourse_t_s;  ///< burn time on the scenario's clock [s]; none: removed
};

/// The candidates of `scenario.planning`: "none" first, then each option in file order, named
/// "T-<minutes> min".
/// @throws core::InputError naming the file and key `planning` if the scenario has no
///   `[planning]` table.
std::vector<PlanCandidate> plan_candidates(const core::Scenario& scenario);

/// The scenario of one candidate, loaded and validated from `scenario.source_path` with the
/// scenario's own overrides plus the candidate's (core::ScenarioOverride): the planned
/// maneuver's `t_s` at `candidate.midcourse_t_s`, or the maneuver and the key times of its events
/// removed; the [planning] table removed (the candidate is one plan, not a planning problem).
/// The scenario itself is not edited.
/// @pre scenario.planning is set (plan_candidates() checks it)
/// @throws core::InputError if the candidate's file does not validate
core::Scenario candidate_scenario(const core::Scenario& scenario, const PlanCandidate& candidate);

/// The plan horizon [s]: the latest of the planned maneuver's arrival and every maneuver's time
/// (every figure of a plan is at or before it).
/// @pre scenario.planning is set.
double plan_horizon_s(const core::Scenario& scenario);

/// `scenario` ending at `t_end_s` (at most its duration, and not before any maneuver): the
/// duration cut and the key times at fixed times after it removed.
core::Scenario ending_at(const core::Scenario& scenario, double t_end_s);

/// One maneuver's Δv in a candidate.
struct PlanManeuverDv {
  std::string name;
  double t_s = 0.0;                ///< [s]
  double dv_reference_m_s = 0.0;   ///< |Δv̄|, applied on the reference trajectory [m/s]
  double dv_rss_sigma3_m_s = 0.0;  ///< 3·√trace of the applied Δv covariance (RSS 3σ) [m/s]
  /// First-order 3σ of |Δv|, 3·√(ûᵀ P û) with û = Δv̄/|Δv̄| [m/s]: blind to dispersions
  /// perpendicular to the burn (among them the rotation of Δv̄ by attitude dispersions when Δv
  /// is reported in the chaser frame), which change |Δv| only at second order; nullopt when
  /// Δv̄ = 0.
  std::optional<double> dv_magnitude_sigma3_m_s;
  /// Deterministic burn: |Δv̄| ≥ its first-order magnitude 3σ (the 3σ spread does not reach
  /// zero magnitude, so |Δv| is near-linear in the dispersion). Else statistical (a correction
  /// whose nominal is below its own dispersion).
  bool deterministic = false;
  /// The burn's 3σ Δv cost: dv_magnitude_sigma3_m_s if deterministic, else dv_rss_sigma3_m_s
  /// (a zero-mean Δv's magnitude has RMS √trace) [m/s].
  double dv_sigma3_m_s = 0.0;
};

/// The figures of one candidate.
/// With the validity index (PlanOptions::lincov.validity, `plan --validity`): how far one
/// option's first-order figures are to be trusted (docs/validity.md, docs/planning.md).
struct PlanValidity {
  double max_index = 0.0;  ///< the largest validity index of any event up to the arrival
  std::string event;       ///< its event's name ("" if none)
  double event_t_s = 0.0;  ///< [s]
  /// √((D + ΔD)_ii / D_ii) of the arrival position per LVLH axis
  /// (lincov::LinCovResults::second_order).
  Eigen::Vector3d arrival_predicted_ratio = Eigen::Vector3d::Ones();
  /// arrival_sigma3_m × arrival_predicted_ratio: the arrival 3σ with the second-order terms [m].
  Eigen::Vector3d arrival_sigma3_second_order_m = Eigen::Vector3d::Zero();
  /// The largest predicted σ ratio of the planned burn's applied Δv components (1: no midcourse).
  double midcourse_dv_predicted_ratio = 1.0;
  bool meets_with_second_order = false;  ///< arrival_sigma3_second_order_m meets the requirement
};

struct PlanOptionResult {
  std::string name;
  std::optional<double> midcourse_t_s;  ///< [s]; none: no midcourse
  /// D_true of the relative position at the arrival key time, LVLH [m²].
  Eigen::Matrix3d arrival_cov_m2 = Eigen::Matrix3d::Zero();
  /// 3σ per LVLH axis (downrange, crosstrack, altitude) [m].
  Eigen::Vector3d arrival_sigma3_m = Eigen::Vector3d::Zero();
  /// 3σ ellipsoid: principal semi-axes 3√λ, largest first [m] ...
  Eigen::Vector3d ellipse_semi_axes_sigma3_m = Eigen::Vector3d::Zero();
  /// ... and their unit directions in LVLH, one per column, in the same order.
  Eigen::Matrix3d ellipse_axes_lvlh = Eigen::Matrix3d::Identity();
  double midcourse_dv_sigma3_m_s = 0.0;   ///< the planned maneuver's 3σ Δv (0 for none) [m/s]
  double total_dv_sigma3_m_s = 0.0;       ///< Σ of the maneuvers' 3σ Δv [m/s]
  std::vector<PlanManeuverDv> maneuvers;  ///< every maneuver of the candidate, in time order
  bool meets_requirement = false;
  double lincov_time_s = 0.0;            ///< wall time of this candidate's LinCov [s]
  std::optional<PlanValidity> validity;  ///< with PlanOptions::lincov.validity only
};

/// What run_plan() returns.
struct PlanResult {
  std::string scenario;                   ///< scenario name
  std::string maneuver;                   ///< the planned maneuver's name
  std::string arrival_key_time;           ///< e.g. "arrival-"
  double arrival_t_s = 0.0;               ///< [s]
  std::string position_block;             ///< report block of the arrival position, e.g. "rel.r"
  double requirement_sigma3_m = 0.0;      ///< required arrival 3σ per LVLH axis [m]
  std::vector<PlanOptionResult> options;  ///< in candidate order
  std::optional<std::size_t> selected;    ///< index into options; none: no option meets
  double timing_s = 0.0;                  ///< wall time of all candidates' LinCov [s]
  /// Where every option's run ended (PlanOptions::end_at_horizon, plan_horizon_s()); nullopt:
  /// at the scenario's end.
  std::optional<double> horizon_s;
  /// The branch time: the options' shared flight before it was flown once and each option
  /// resumed from it (lincov::run_lincov_until(), lincov::resume_lincov()); nullopt: full runs.
  std::optional<double> branched_at_s;
  /// Every branch point flown, branched_at_s first: after it, the options that share more of
  /// their flight with each other (e.g. "none", T−2 and T−5 up to T−5's burn) fly it once more
  /// and branch again. Empty: full runs.
  std::vector<double> branch_points_s;
  /// Why the options branched where they did, or why they did not (full runs).
  std::string branching;
  /// The LinCov results of each option (same order), for the report.
  std::vector<lincov::LinCovResults> lincov;
};

/// Builds the closed-loop system of a (candidate) scenario.
using SystemFactory =
    std::function<std::unique_ptr<core::ClosedLoopSystem>(const core::Scenario& scenario)>;

/// Options of run_plan().
struct PlanOptions {
  lincov::LinCovOptions lincov;          ///< for every candidate's run
  std::string position_block = "rel.r";  ///< report block of the arrival position (LVLH, 3)
  /// Fly the options' shared flight once (up to the latest stop of every option's timeline at or
  /// before the earliest candidate burn, before which the timelines agree) and resume each option
  /// from it; false, or no such time: one full LinCov run per option. Same results either way.
  bool branch = true;
  /// End every option's run at the plan horizon (plan_horizon_s(): the arrival, or a later
  /// maneuver): what comes after it enters no figure of the plan. false: to the scenario's end.
  bool end_at_horizon = true;
};

/// Whether an arrival 3σ meets the requirement: every axis ≤ `requirement_sigma3_m`.
bool meets_requirement(const Eigen::Vector3d& arrival_sigma3_m, double requirement_sigma3_m);

/// The option with the least total_dv_sigma3_m_s among those with meets_requirement (the first
/// on a tie); nullopt if none meets it.
std::optional<std::size_t> select_option(const std::vector<PlanOptionResult>& options);

/// The figures of one candidate from its LinCov results (see the file comment).
/// @throws std::out_of_range if `position_block` is not a report block, std::invalid_argument if
///   it has not 3 components
/// @throws core::InputError (key `planning.maneuver`) if no key time is at `arrival_t_s`
PlanOptionResult option_figures(const PlanCandidate& candidate, const lincov::LinCovResults& lincov,
                                const std::string& maneuver, double arrival_t_s,
                                const std::string& position_block, double requirement_sigma3_m,
                                const std::filesystem::path& scenario_file);

/// The branch time of the candidates' systems (same order as `candidates`): the latest time at
/// or before the earliest candidate burn that is a stop of every system's timeline and before
/// which the timelines agree (core::latest_branch_time()), with the systems' layouts equal;
/// nullopt if there is none (after the start) or only one candidate. `why` says which.
std::optional<double> plan_branch_time(const std::vector<PlanCandidate>& candidates,
                                       const std::vector<const core::ClosedLoopSystem*>& systems,
                                       std::string& why);

/// Runs LinCov on every candidate of `scenario.planning` and selects one (file comment). With
/// PlanOptions::branch, the flight before plan_branch_time() is flown once, and from there each
/// set of options that still agree shares its flight again up to its own branch time, down to
/// one option (PlanResult::branch_points_s).
/// @throws core::InputError if the scenario has no `[planning]` or no key time at the arrival;
///   what the factory and lincov::run_lincov() throw passes through.
PlanResult run_plan(const core::Scenario& scenario, const SystemFactory& factory,
                    const PlanOptions& options = {});

/// The plan.json document (docs/outputs.md): `options` (each `name`, `midcourse_t_s` — null for
/// none —, `arrival_sigma3_m` {`downrange`, `crosstrack`, `altitude`}, `midcourse_dv_sigma3_m_s`,
/// `meets_requirement`, and `total_dv_sigma3_m_s`, the ellipse, per-maneuver Δv, covariance) and
/// `selected` (a name or null), with the requirement and definitions.
nlohmann::ordered_json plan_json(const PlanResult& plan);

/// The table `plan` prints: one row per option, then the selection.
std::string plan_table(const PlanResult& plan);

}  // namespace lincov_mc::studies
