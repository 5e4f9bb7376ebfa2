#include "lincov_mc/montecarlo/replay.hpp"

#include <cmath>

#include "lincov_mc/core/eigen_json.hpp"
#include "lincov_mc/montecarlo/monte_carlo.hpp"

namespace lincov_mc::montecarlo {

namespace {

using Json = nlohmann::ordered_json;

using core::sigma_json;
using core::vector_json;

std::string name_of(const std::vector<std::string>& names, int id) {
  return id >= 0 && static_cast<std::size_t>(id) < names.size()
             ? names[static_cast<std::size_t>(id)]
             : std::to_string(id);
}

/// Records every step and event of one flight.
class HistoryObserver final : public core::FlightObserver {
 public:
  HistoryObserver(const core::EventTimeline& timeline, Json& history)
      : timeline_(timeline), history_(history) {}
  void after_step(const core::ClosedLoopState& s, double /*t_start_s*/) override {
    history_.push_back(entry(s, "step", ""));
  }
  void before_measurement(const core::ClosedLoopState& s, int /*sensor*/) override { before_ = s; }
  void after_measurement(const core::ClosedLoopState& s, int sensor) override {
    Json e = entry(s, "measurement", name_of(timeline_.sensor_names, sensor));
    e["x_hat_before"] = vector_json(before_.x_hat);
    e["P_hat_sigma_before"] = sigma_json(before_.P_hat);
    e["discrete_before"] = vector_json(before_.discrete);
    history_.push_back(std::move(e));
  }
  void after_maneuver(const core::ClosedLoopState& s, int maneuver,
                      const core::ManeuverResult& result) override {
    Json e = entry(s, "maneuver", name_of(timeline_.maneuver_names, maneuver));
    e["dv_commanded"] = vector_json(result.dv_commanded);
    e["dv_applied"] = vector_json(result.dv_applied);
    history_.push_back(std::move(e));
  }
  void at_key_time(const core::ClosedLoopState& s, int key) override {
    history_.push_back(entry(s, "key_time", name_of(timeline_.key_time_names, key)));
  }
  void at_grid(const core::ClosedLoopState& s, int grid_index) override {
    history_.push_back(entry(s, "grid", std::to_string(grid_index)));
  }

 private:
  static Json entry(const core::ClosedLoopState& s, const char* event, const std::string& name) {
    Json e;
    e["t_s"] = s.t_s;
    e["event"] = event;
    e["name"] = name;
    e["x"] = vector_json(s.x);
    e["x_hat"] = vector_json(s.x_hat);
    e["P_hat_sigma"] = sigma_json(s.P_hat);
    e["discrete"] = vector_json(s.discrete);
    return e;
  }
  const core::EventTimeline& timeline_;
  Json& history_;
  core::ClosedLoopState before_;
};

Json blocks(const core::StateLayout& layout) {
  Json a = Json::array();
  for (const core::StateBlock& b : layout.blocks()) {
    a.push_back({{"name", b.name}, {"offset", b.offset}, {"size", b.size}});
  }
  return a;
}

}  // namespace

nlohmann::ordered_json replay_sample(const core::ClosedLoopSystem& system, std::uint64_t seed,
                                     long index) {
  Json history = Json::array();
  MonteCarloOptions options;
  options.seed = seed;
  options.first_sample = index;
  options.end_sample = index + 1;
  options.threads = 1;
  options.kept_samples = 1;
  options.kept_grid_samples = 1;
  options.sample_observer = [&](long /*sample*/) {
    return std::make_unique<HistoryObserver>(system.timeline(), history);
  };
  const MonteCarloRun run = run_monte_carlo(system, options);
  Json j;
  j["format"] = "lincov_mc.replay/1";
  j["system"] = system.name();
  j["seed"] = seed;
  j["sample"] = index;
  j["truth_layout"] = blocks(system.truth_layout());
  j["nav_layout"] = blocks(system.nav_layout());
  j["counter_names"] = system.counter_names();
  if (!run.samples.empty()) {
    const SampleRecord& r = run.samples.front();
    Json keys = Json::array();
    for (std::size_t k = 0; k < r.key_times.size(); ++k) {
      const KeyTimeSample& v = r.key_times[k];
      keys.push_back({{"name", run.reference.key_names[k]},
                      {"dx", vector_json(v.dx)},
                      {"dx_hat", vector_json(v.dx_hat)},
                      {"de", vector_json(v.de)},
                      {"report_dx", vector_json(v.report_dx)},
                      {"report_dx_hat", vector_json(v.report_dx_hat)},
                      {"report_de", vector_json(v.report_de)}});
    }
    Json maneuvers = Json::array();
    for (const ManeuverSample& m : r.maneuvers) {
      maneuvers.push_back({{"dv_commanded", vector_json(m.dv_commanded)},
                           {"dv_applied", vector_json(m.dv_applied)}});
    }
    j["record"] = {{"dx0", vector_json(r.dx0)},
                   {"de0", vector_json(r.de0)},
                   {"key_times", std::move(keys)},
                   {"maneuvers", std::move(maneuvers)},
                   {"counters", vector_json(r.counters)}};
  } else if (!run.sums.failures.empty()) {
    const SampleFailure& f = run.sums.failures.front();
    j["failure"] = {{"t_s", f.t_s}, {"reason", f.reason}};
  }
  j["history"] = std::move(history);
  return j;
}

}  // namespace lincov_mc::montecarlo
