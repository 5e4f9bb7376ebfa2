#pragma once

/// @file
/// The one event loop both engines fly a closed-loop system with: propagate in steps of at most
/// EventTimeline::max_step_s to the next event, then process the event (measurement update,
/// maneuver, key time) in the timeline's fixed order. The Monte Carlo calls it with random draws;
/// LinCov calls it with none (the reference trajectory) and hooks its covariance propagation,
/// update and correction onto the observer calls, so both see exactly the same steps and events.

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

}  // namespace lincov_mc::core
