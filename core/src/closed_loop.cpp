#include <algorithm>
#include <cmath>
#include <cstddef>
#include <tuple>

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

}  // namespace

void fly(const ClosedLoopSystem& system, ClosedLoopState& s, RandomDraws* draws,
         FlightObserver& observer) {
  const EventTimeline& timeline = system.timeline();
  const std::vector<double>& grid = timeline.output_grid_s;
  std::size_t next_grid = 0;
  std::size_t next_event = 0;
  const auto& events = timeline.events;
  while (true) {
    // The next stop is the earlier of the next event and the next grid time.
    const double t_event =
        next_event < events.size() ? events[next_event].t_s : timeline.duration_s;
    const double t_grid = next_grid < grid.size() ? grid[next_grid] : timeline.duration_s;
    const double t_stop = std::min({t_event, t_grid, timeline.duration_s});
    propagate_to(system, s, t_stop, timeline.max_step_s, draws, observer);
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

}  // namespace lincov_mc::core
