#pragma once

/// @file
/// The event timeline of a closed-loop system with periodic sensors and impulsive maneuvers
/// (core::EventTimeline), built the one way the systems of this folder share: key time "start"
/// at 0; sensor i's measurements at k·interval_i, k ≥ 1, up to the duration; each maneuver's burn
/// with its key times "<name>-" (before) and "<name>+" (after) unless it is one of a periodic
/// series (the proximity Δv every control interval: no key times of its own); the named key
/// times given at fixed times (the scenario's `t_s` key times, after every event at that time);
/// "end" at the duration; the output grid at k·output_interval, k ≥ 1; sorted in core's order.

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
  bool key_times = true;  ///< add "<name>-" and "<name>+"
};

/// A named output time.
struct NamedTime {
  std::string name;
  double t_s = 0.0;
};

/// The family of a maneuver name: the name without a trailing "_<index>" ("proximity_12" →
/// "proximity"; "transfer" → "transfer"), for rows that group a periodic series of burns.
std::string maneuver_family(const std::string& name);

/// The timeline of the file comment.
/// @param who the system's name, for messages
/// @throws std::invalid_argument if duration_s or max_step_s is not > 0 or a burn or key time
///         is outside (0, duration_s] ([0, duration_s] for a key time)
core::EventTimeline make_event_timeline(const std::string& who, double duration_s,
                                        double max_step_s, double output_interval_s,
                                        const std::vector<PeriodicSensor>& sensors,
                                        const std::vector<TimedManeuver>& maneuvers,
                                        const std::vector<NamedTime>& key_times = {});

}  // namespace lincov_mc::systems
