// The closed-loop 6-DOF rendezvous system (systems/rendezvous_system.hpp) from
// scenarios/example_a.toml: the reference flight, the reference navigation error, hand-written vs
// autodiff Jacobian structs along the reference, and a short small-N compare of both engines.

#include "lincov_mc/systems/rendezvous_system.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "lincov_mc/core/closed_loop_driver.hpp"
#include "lincov_mc/core/jacobian_check.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/montecarlo/monte_carlo.hpp"
#include "lincov_mc/systems/rendezvous_scenario.hpp"
#include "lincov_mc/validation/comparison.hpp"

namespace lincov_mc::systems {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

RendezvousOptions example_a() {
  const core::Scenario s = core::load_scenario(std::filesystem::path(LINCOV_MC_SOURCE_DIR) /
                                               "scenarios" / "example_a.toml");
  return rendezvous_options_from_scenario(s);
}

/// Example A cut to its first `duration_s`, with the transfer burn moved to `burn_s` (same aim
/// point and 20-min transfer): the short case of the CI tests.
RendezvousOptions short_example_a(double duration_s, double burn_s) {
  RendezvousOptions o = example_a();
  o.duration_s = duration_s;
  RendezvousManeuverOptions transfer = o.maneuvers.front();
  transfer.t_s = burn_s;
  transfer.t_arrival_s = burn_s + 1200.0;
  o.maneuvers = {transfer};
  return o;
}

/// Records reference states: every `stride`-th step start, measurement, every maneuver and key.
class Recorder final : public core::FlightObserver {
 public:
  Recorder(const core::ClosedLoopSystem& sys, int stride) : sys_(sys), stride_(stride) {}
  void before_step(const core::ClosedLoopState& s, double /*t_end*/) override {
    if (step_++ % stride_ == 0) steps.push_back(s);
  }
  void before_measurement(const core::ClosedLoopState& s, int sensor) override {
    if (meas_++ % stride_ < 2) measurements.push_back({s, sensor});
    note(s);
  }
  void before_maneuver(const core::ClosedLoopState& s, int m) override {
    maneuvers.push_back({s, m});
    note(s);
  }
  void at_key_time(const core::ClosedLoopState& s, int key) override {
    keys[sys_.timeline().key_time_names[static_cast<std::size_t>(key)]] = s;
  }
  std::vector<core::ClosedLoopState> steps;
  std::vector<std::pair<core::ClosedLoopState, int>> measurements, maneuvers;
  std::map<std::string, core::ClosedLoopState> keys;
  double max_nav_r_m = 0.0, max_nav_v_m_per_s = 0.0, max_nav_theta_rad = 0.0;
  int events = 0;

 private:
  /// Navigation error x̂ ⊖ m(x) of the relative report (position, velocity, attitude).
  void note(const core::ClosedLoopState& s) {
    const VectorXd e = sys_.report_layout().minus(sys_.report_nav(s.x_hat), sys_.report_truth(s.x));
    max_nav_r_m = std::max(max_nav_r_m, e.head<3>().norm());
    max_nav_v_m_per_s = std::max(max_nav_v_m_per_s, e.segment<3>(3).norm());
    max_nav_theta_rad = std::max(max_nav_theta_rad, e.tail<3>().norm());
    ++events;
  }
  const core::ClosedLoopSystem& sys_;
  int stride_;
  long step_ = 0;
  long meas_ = 0;
};

TEST(RendezvousSystem, ExampleAReferenceFlightArrivesAtTheAimPointWithNavErrorAtRounding) {
  const auto t0 = std::chrono::steady_clock::now();
  const RendezvousSystem sys(example_a());
  core::ClosedLoopState s = sys.reference_initial_state();
  Recorder rec(sys, 1000000);
  core::fly(sys, s, nullptr, rec);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(rec.keys.count("arrival-"));
  const VectorXd rel = sys.report_truth(rec.keys["arrival-"].x);
  const Vector3d miss = rel.head<3>() - Vector3d(-10.0, 0.0, 0.0);
  const VectorXd end = sys.report_truth(rec.keys["end"].x);
  std::printf(
      "[ rendezvous ] reference (%.1f s wall): arrival miss (%.3f, %.3f, %.3f) m, |v| after null "
      "%.2e m/s, end offset %.3f m, rejected %g\n",
      wall, miss(0), miss(1), miss(2),
      sys.report_truth(rec.keys["arrival+"].x).segment<3>(3).norm(),
      (end.head<3>() - Vector3d(-10.0, 0.0, 0.0)).norm(), s.discrete(0));
  std::printf("[ rendezvous ] reference nav error over %d events: %.2e m, %.2e m/s, %.2e rad\n",
              rec.events, rec.max_nav_r_m, rec.max_nav_v_m_per_s, rec.max_nav_theta_rad);
  EXPECT_EQ(rec.maneuvers.size(), 3u);
  EXPECT_EQ(s.discrete(0), 0.0);  // no measurement gated out on the reference
  // A CW-targeted 1.3-km transfer flown against J2 truth misses by metres without the midcourse
  // (tests/flight: 4.6 m); the T−5 min midcourse re-targets from 1/4 of the way.
  EXPECT_LT(miss.norm(), 1.0);
  EXPECT_LT(sys.report_truth(rec.keys["arrival+"].x).segment<3>(3).norm(), 1e-3);
  // The flight models reproduce the truth on the reference (file comment of rendezvous_system.hpp).
  EXPECT_LT(rec.max_nav_r_m, 1e-6);
  EXPECT_LT(rec.max_nav_v_m_per_s, 1e-8);
  EXPECT_LT(rec.max_nav_theta_rad, 1e-10);
}

}  // namespace
}  // namespace lincov_mc::systems
