#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "lincov_mc/core/closed_loop_driver.hpp"
#include "lincov_mc/core/closed_loop_system.hpp"

namespace lincov_mc::core {

void sort_events(std::vector<Event>& events) {
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) {
    return std::tie(a.t_s, a.order, a.id) < std::tie(b.t_s, b.order, b.id);
  });
}

namespace {

/// Propagates s to t_end_s in equal steps of at most max_step_s.
void propagate_to(const ClosedLoopSystem& system, ClosedLoopState& s, double t_end_s,
                  double max_step_s, RandomDraws* draws, FlightObserver& observer) {
  const double span = t_end_s - s.t_s;
  if (!(span > 0.0)) return;
  const long steps = std::max(1L, static_cast<long>(std::ceil(span / max_step_s - 1e-9)));
  const double t0 = s.t_s;
  for (long i = 1; i <= steps; ++i) {
    // Step ends are computed from the segment start, so rounding never accumulates and the
    // last step lands exactly on t_end_s.
    const double t_next =
        (i == steps) ? t_end_s : t0 + span * static_cast<double>(i) / static_cast<double>(steps);
    const double t_start = s.t_s;
    observer.before_step(s, t_next);
    system.propagate(s, t_next, draws);
    s.t_s = t_next;
    observer.after_step(s, t_start);
  }
}

/// fly()'s event loop from the cursor (next_event, next_grid: everything before it done) to the
/// end of the timeline, or until the propagation reaches t_until_s (its events and grid points
/// left undone).
void fly_from(const ClosedLoopSystem& system, ClosedLoopState& s, RandomDraws* draws,
              FlightObserver& observer, std::size_t next_event, std::size_t next_grid,
              double t_until_s) {
  const EventTimeline& timeline = system.timeline();
  const std::vector<double>& grid = timeline.output_grid_s;
  const auto& events = timeline.events;
  while (true) {
    // The next stop is the earlier of the next event and the next grid time.
    const double t_event =
        next_event < events.size() ? events[next_event].t_s : timeline.duration_s;
    const double t_grid = next_grid < grid.size() ? grid[next_grid] : timeline.duration_s;
    const double t_stop = std::min({t_event, t_grid, timeline.duration_s});
    propagate_to(system, s, std::min(t_stop, t_until_s), timeline.max_step_s, draws, observer);
    if (t_stop >= t_until_s) return;  // fly_until(): t_until_s is a stop, so t_stop == t_until_s
    while (next_event < events.size() && events[next_event].t_s <= t_stop) {
      const Event& e = events[next_event++];
      switch (e.kind) {
        case EventKind::kMeasurement:
          observer.before_measurement(s, e.id);
          system.measure_and_update(s, e.id, draws);
          observer.after_measurement(s, e.id);
          break;
        case EventKind::kManeuver: {
          observer.before_maneuver(s, e.id);
          const ManeuverResult result = system.maneuver(s, e.id, draws);
          observer.after_maneuver(s, e.id, result);
          break;
        }
        case EventKind::kKeyTime:
          observer.at_key_time(s, e.id);
          break;
      }
    }
    while (next_grid < grid.size() && grid[next_grid] <= t_stop) {
      observer.at_grid(s, static_cast<int>(next_grid++));
    }
    if (t_stop >= timeline.duration_s && next_event >= events.size() && next_grid >= grid.size()) {
      break;
    }
    if (t_stop >= timeline.duration_s) {
      // Events or grid points past the duration are a timeline error the system should have
      // rejected; do not loop forever on them.
      break;
    }
  }
}

std::string seconds(double t_s) {
  std::ostringstream out;
  out.precision(17);
  out << t_s << " s";
  return out.str();
}

/// The name an event's id stands for ("" if out of range).
const std::string& event_name(const EventTimeline& timeline, const Event& e) {
  static const std::string kNone;
  const std::vector<std::string>& names = e.kind == EventKind::kMeasurement ? timeline.sensor_names
                                          : e.kind == EventKind::kManeuver
                                              ? timeline.maneuver_names
                                              : timeline.key_time_names;
  return e.id >= 0 && static_cast<std::size_t>(e.id) < names.size() ? names[e.id] : kNone;
}

bool same_event(const EventTimeline& ta, const Event& a, const EventTimeline& tb, const Event& b) {
  return a.t_s == b.t_s && a.kind == b.kind && a.id == b.id && a.order == b.order &&
         event_name(ta, a) == event_name(tb, b);
}

/// Throws unless t_until_s is a stop at or after the state's time (fly_until(), resume_fly()).
void check_until(const char* where, const EventTimeline& timeline, const ClosedLoopState& s,
                 double t_until_s) {
  if (t_until_s == std::numeric_limits<double>::infinity()) return;
  if (!(t_until_s >= s.t_s) || !is_stop(timeline, t_until_s)) {
    throw std::invalid_argument(
        std::string(where) + ": t = " + seconds(t_until_s) +
        " is not a stop of the timeline at or after the state's t = " + seconds(s.t_s) +
        " (an event time, a grid time or the duration): a flight broken "
        "there would not take fly()'s steps");
  }
}

}  // namespace

void fly(const ClosedLoopSystem& system, ClosedLoopState& s, RandomDraws* draws,
         FlightObserver& observer) {
  fly_from(system, s, draws, observer, 0, 0, std::numeric_limits<double>::infinity());
}

bool is_stop(const EventTimeline& timeline, double t_s) {
  if (t_s == timeline.duration_s) return true;
  const auto& e = timeline.events;
  const auto& g = timeline.output_grid_s;
  return std::any_of(e.begin(), e.end(), [&](const Event& x) { return x.t_s == t_s; }) ||
         std::find(g.begin(), g.end(), t_s) != g.end();
}

void fly_until(const ClosedLoopSystem& system, ClosedLoopState& s, double t_until_s,
               RandomDraws* draws, FlightObserver& observer) {
  check_until("fly_until", system.timeline(), s, t_until_s);
  fly_from(system, s, draws, observer, 0, 0, t_until_s);
}

void resume_fly(const ClosedLoopSystem& system, ClosedLoopState& s, RandomDraws* draws,
                FlightObserver& observer, double t_until_s) {
  const EventTimeline& timeline = system.timeline();
  if (!is_stop(timeline, s.t_s)) {
    throw std::invalid_argument("resume_fly: t = " + seconds(s.t_s) +
                                " is not a stop of the system's timeline (an event time, a grid "
                                "time or the duration): its steps from there would not be fly()'s");
  }
  check_until("resume_fly", timeline, s, t_until_s);
  // Everything before s.t_s was flown; the events and grid points at s.t_s were not.
  const auto& events = timeline.events;
  const std::size_t next_event =
      static_cast<std::size_t>(std::partition_point(events.begin(), events.end(),
                                                    [&](const Event& e) { return e.t_s < s.t_s; }) -
                               events.begin());
  const auto& grid = timeline.output_grid_s;
  const std::size_t next_grid =
      static_cast<std::size_t>(std::lower_bound(grid.begin(), grid.end(), s.t_s) - grid.begin());
  fly_from(system, s, draws, observer, next_event, next_grid, t_until_s);
}

double first_difference_s(const EventTimeline& a, const EventTimeline& b) {
  if (a.max_step_s != b.max_step_s) return 0.0;
  double t = a.duration_s == b.duration_s ? std::numeric_limits<double>::infinity()
                                          : std::min(a.duration_s, b.duration_s);
  const std::size_t ne = std::min(a.events.size(), b.events.size());
  std::size_t i = 0;
  while (i < ne && same_event(a, a.events[i], b, b.events[i])) ++i;
  if (i < ne) {
    t = std::min({t, a.events[i].t_s, b.events[i].t_s});
  } else if (a.events.size() != b.events.size()) {
    t = std::min(t, (a.events.size() > ne ? a.events : b.events)[ne].t_s);
  }
  const std::vector<double>& ga = a.output_grid_s;
  const std::vector<double>& gb = b.output_grid_s;
  const std::size_t ng = std::min(ga.size(), gb.size());
  std::size_t j = 0;
  while (j < ng && ga[j] == gb[j]) ++j;
  if (j < ng) {
    t = std::min({t, ga[j], gb[j]});
  } else if (ga.size() != gb.size()) {
    t = std::min(t, (ga.size() > ng ? ga : gb)[ng]);
  }
  return t;
}

std::string branch_mismatch(const EventTimeline& a, const EventTimeline& b, double t_s) {
  if (a.max_step_s != b.max_step_s) {
    return "the largest steps differ (" + seconds(a.max_step_s) + " and " + seconds(b.max_step_s) +
           ")";
  }
  const double t_diff = first_difference_s(a, b);
  if (t_diff < t_s) {
    return "the timelines differ at t = " + seconds(t_diff) + ", before the branch time " +
           seconds(t_s);
  }
  if (!is_stop(a, t_s) || !is_stop(b, t_s)) {
    return "t = " + seconds(t_s) +
           " is not a stop (event, grid time or duration) of both timelines";
  }
  return {};
}

std::optional<double> latest_branch_time(const std::vector<const EventTimeline*>& timelines,
                                         double t_max_s) {
  if (timelines.empty()) return std::nullopt;
  const EventTimeline& first = *timelines.front();
  double limit = t_max_s;
  for (const EventTimeline* t : timelines) limit = std::min(limit, first_difference_s(first, *t));
  // Candidates: the stops of the first timeline at or before the limit, latest first.
  std::vector<double> stops = first.output_grid_s;
  for (const Event& e : first.events) stops.push_back(e.t_s);
  stops.push_back(first.duration_s);
  std::sort(stops.begin(), stops.end(), std::greater<>());
  for (const double t : stops) {
    if (!(t <= limit)) continue;
    if (!(t > 0.0)) break;
    // t ≤ limit: every timeline agrees with the first before t; it must be a stop of each.
    if (std::all_of(timelines.begin(), timelines.end(),
                    [&](const EventTimeline* x) { return is_stop(*x, t); })) {
      return t;
    }
  }
  return std::nullopt;
}

}  // namespace lincov_mc::core
