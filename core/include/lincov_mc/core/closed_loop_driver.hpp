#pragma once

/// @file
/// The one event loop both engines fly a closed-loop system with: propagate in steps of at most
/// EventTimeline::max_step_s to the next event, then process the event (measurement update,
/// maneuver, key time) in the timeline's fixed order. The Monte Carlo calls it with random draws;
/// LinCov calls it with none (the reference trajectory) and hooks its covariance propagation,
/// update and correction onto the observer calls, so both see exactly the same steps and events.

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "lincov_mc/core/closed_loop_system.hpp"

namespace lincov_mc::core {

/// Hooks called by fly(). Every default does nothing. `s` is the state at the call: before a
/// step or event, the state just before it; after, the state just after.
class FlightObserver {
 public:
  virtual ~FlightObserver() = default;
  /// About to propagate from s.t_s to t_end_s.
  virtual void before_step(const ClosedLoopState& /*s*/, double /*t_end_s*/) {}
  /// Just propagated from t_start_s to s.t_s.
  virtual void after_step(const ClosedLoopState& /*s*/, double /*t_start_s*/) {}
  virtual void before_measurement(const ClosedLoopState& /*s*/, int /*sensor*/) {}
  virtual void after_measurement(const ClosedLoopState& /*s*/, int /*sensor*/) {}
  virtual void before_maneuver(const ClosedLoopState& /*s*/, int /*maneuver*/) {}
  virtual void after_maneuver(const ClosedLoopState& /*s*/, int /*maneuver*/,
                              const ManeuverResult& /*result*/) {}
  virtual void at_key_time(const ClosedLoopState& /*s*/, int /*key*/) {}
  /// At each point of EventTimeline::output_grid_s (after every event at that time).
  virtual void at_grid(const ClosedLoopState& /*s*/, int /*grid_index*/) {}
};

/// Flies `system` from `s` (normally its reference_initial_state(), or a dispersed copy) to the
/// end of its timeline, calling `observer` at each step and event. `draws == nullptr` flies the
/// reference: every error and noise zero. Steps are split so that every event time and grid time
/// is a step end; no step exceeds EventTimeline::max_step_s.
void fly(const ClosedLoopSystem& system, ClosedLoopState& s, RandomDraws* draws,
         FlightObserver& observer);

/// Whether `t_s` is a stop of `timeline`: an event time, a grid time or the duration (exactly).
/// fly() splits the time between consecutive stops into equal steps, so a flight broken at a
/// stop (fly_until() then resume_fly()) takes the same steps as the unbroken one.
bool is_stop(const EventTimeline& timeline, double t_s);

/// Flies `system` from `s` up to `t_until_s` as fly() does — every event and grid point before
/// t_until_s, and the steps to t_until_s — and stops there: the events and grid points at
/// t_until_s are resume_fly()'s. Then `s` is the state at t_until_s, after the last step.
/// @throws std::invalid_argument if t_until_s is before s.t_s or not a stop of the timeline
///   (is_stop()): the steps before it would not be fly()'s.
void fly_until(const ClosedLoopSystem& system, ClosedLoopState& s, double t_until_s,
               RandomDraws* draws, FlightObserver& observer);

/// Continues, on `system`, a flight that fly_until() stopped at s.t_s: the events and grid
/// points at and after s.t_s, in fly()'s order, to the end of the timeline — or, given
/// `t_until_s`, up to it as fly_until() does (a branch of a branch). `system` may be another
/// system than the one flown so far (a branch: a plan option), provided the two timelines agree
/// before s.t_s (branch_mismatch()) and the system's own flight before s.t_s would have been
/// the same; fly_until() + resume_fly() on one system is fly(), call for call.
/// @throws std::invalid_argument if s.t_s is not a stop of `system`'s timeline, or t_until_s is
///   before s.t_s or not a stop.
void resume_fly(const ClosedLoopSystem& system, ClosedLoopState& s, RandomDraws* draws,
                FlightObserver& observer,
                double t_until_s = std::numeric_limits<double>::infinity());

/// The earliest time at which two timelines differ — an event (time, kind, id, order, or the
/// name its id stands for), a grid time, the duration — or, if max_step_s differs, 0; +∞ if they
/// are equal. Before it, a flight of either takes the same steps and sees the same events.
double first_difference_s(const EventTimeline& a, const EventTimeline& b);

/// Empty if flights of `a` and `b` can branch at `t_s`: the timelines agree before it
/// (first_difference_s() ≥ t_s) and t_s is a stop of both; else what is wrong, in words.
std::string branch_mismatch(const EventTimeline& a, const EventTimeline& b, double t_s);

/// The latest time t ≤ t_max_s at which flights of every timeline can branch (branch_mismatch()
/// empty for each pair with the first) — a stop of all of them, before which they agree — or
/// nullopt if there is none after the start (t > 0).
std::optional<double> latest_branch_time(const std::vector<const EventTimeline*>& timelines,
                                         double t_max_s);

}  // namespace lincov_mc::core
