// The shared event timeline of the closed-loop systems (event_timeline.hpp).

#include "lincov_mc/systems/event_timeline.hpp"

#include <sstream>
#include <stdexcept>

#include "lincov_mc/core/time_tolerance.hpp"

namespace lincov_mc::systems {

std::string maneuver_family(const std::string& name) {
  const std::size_t cut = name.find_last_not_of("0123456789");
  if (cut == std::string::npos || cut + 1 == name.size() || name[cut] != '_') return name;
  return name.substr(0, cut);
}

core::EventTimeline make_event_timeline(const std::string& who, double duration_s,
                                        double max_step_s, double output_interval_s,
                                        const std::vector<PeriodicSensor>& sensors,
                                        const std::vector<TimedManeuver>& maneuvers,
                                        const std::vector<NamedTime>& key_times) {
  if (!(duration_s > 0.0) || !(max_step_s > 0.0)) {
    throw std::invalid_argument(who + ": duration_s and max_step_s must be > 0");
  }
  core::EventTimeline tl;
  tl.duration_s = duration_s;
  tl.max_step_s = max_step_s;
  tl.key_time_names = {"start"};
  tl.events.push_back({0.0, core::EventKind::kKeyTime, 0, core::kOrderKeyAfter});
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    tl.sensor_names.push_back(sensors[i].name);
    const double dt = sensors[i].interval_s;
    if (!(dt > 0.0)) continue;
    for (long k = 1; static_cast<double>(k) * dt <= duration_s + core::kTimeTolerance_s; ++k) {
      tl.events.push_back({static_cast<double>(k) * dt, core::EventKind::kMeasurement,
                           static_cast<int>(i), core::kOrderMeasurement});
    }
  }
  for (std::size_t m = 0; m < maneuvers.size(); ++m) {
    const TimedManeuver& mo = maneuvers[m];
    if (!(mo.t_s > 0.0 && mo.t_s <= duration_s)) {
      std::ostringstream msg;
      msg << who << ": maneuver '" << mo.name << "' at t_s = " << mo.t_s
          << " is outside (0, duration_s = " << duration_s << "]";
      throw std::invalid_argument(msg.str());
    }
    const int id = static_cast<int>(m);
    tl.maneuver_names.push_back(mo.name);
    tl.events.push_back({mo.t_s, core::EventKind::kManeuver, id, core::kOrderManeuver});
    if (!mo.key_times) continue;
    const int before = static_cast<int>(tl.key_time_names.size());
    tl.key_time_names.push_back(mo.name + "-");
    tl.key_time_names.push_back(mo.name + "+");
    tl.events.push_back({mo.t_s, core::EventKind::kKeyTime, before, core::kOrderKeyBefore});
    tl.events.push_back({mo.t_s, core::EventKind::kKeyTime, before + 1, core::kOrderKeyAfter});
  }
  for (const NamedTime& k : key_times) {
    if (!(k.t_s >= 0.0 && k.t_s <= duration_s)) {
      std::ostringstream msg;
      msg << who << ": key time '" << k.name << "' at t_s = " << k.t_s
          << " is outside [0, duration_s = " << duration_s << "]";
      throw std::invalid_argument(msg.str());
    }
    tl.events.push_back({k.t_s, core::EventKind::kKeyTime,
                         static_cast<int>(tl.key_time_names.size()), core::kOrderKeyAfter});
    tl.key_time_names.push_back(k.name);
  }
  tl.events.push_back({duration_s, core::EventKind::kKeyTime,
                       static_cast<int>(tl.key_time_names.size()), core::kOrderKeyAfter});
  tl.key_time_names.push_back("end");
  core::sort_events(tl.events);
  if (output_interval_s > 0.0) {
    for (long k = 1;
         static_cast<double>(k) * output_interval_s <= duration_s + core::kTimeTolerance_s; ++k) {
      tl.output_grid_s.push_back(static_cast<double>(k) * output_interval_s);
    }
  }
  return tl;
}

}  // namespace lincov_mc::systems
