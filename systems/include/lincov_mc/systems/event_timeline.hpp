#pragma once

/// @file
/// The event timeline of a closed-loop system with periodic sensors and impulsive maneuvers
/// (core::EventTimeline), built the one way the systems of this folder share: key time "start"
/// at 0; sensor i's measurements at k·interval_i, k ≥ 1, up to the duration; each maneuver's burn
/// with its key times "<name>-" (before) and "<name>+" (after); "end" at the duration; the output
/// grid at k·output_interval, k ≥ 1; sorted in core's order.

#include <string>
#include <vector>

#include "lincov_mc/core/closed_loop_system.hpp"

namespace lincov_mc::systems {

/// A sensor measuring every interval_s (≤ 0: never).
struct PeriodicSensor {
  std::string name;
  double interval_s = 0.0;
};

/// A maneuver's name and burn time.
struct TimedManeuver {
  std::string name;
  double t_s = 0.0;
};

/// The timeline of the file comment.
/// @param who the system's name, for messages
/// @throws std::invalid_argument if duration_s or max_step_s is not > 0 or a burn is outside
///         (0, duration_s]
core::EventTimeline make_event_timeline(const std::string& who, double duration_s,
                                        double max_step_s, double output_interval_s,
                                        const std::vector<PeriodicSensor>& sensors,
                                        const std::vector<TimedManeuver>& maneuvers);

}  // namespace lincov_mc::systems
