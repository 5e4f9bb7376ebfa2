#include "check_jacobians.hpp"

#include <algorithm>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "lincov_mc/core/closed_loop_driver.hpp"
#include "lincov_mc/systems/event_timeline.hpp"

namespace lincov_mc::app {

namespace {

using core::JacobianSource;

/// Collects the comparisons at the reference's grid points, measurements and maneuvers.
class SystemChecker final : public core::FlightObserver {
 public:
  SystemChecker(const core::ClosedLoopSystem& system, std::string prefix, int points)
      : system_(system), prefix_(std::move(prefix)), points_(points) {
    const core::EventTimeline& tl = system.timeline();
    const int n_grid = static_cast<int>(tl.output_grid_s.size());
    grid_stride_ = std::max(1, (n_grid + points - 1) / points);
    for (const core::Event& e : tl.events) {
      if (e.kind == core::EventKind::kMeasurement) ++measurements_[e.id];
    }
  }

  void at_grid(const core::ClosedLoopState& s, int grid_index) override {
    if (grid_index % grid_stride_ != 0) return;
    const core::ContinuousJacobians h =
        system_.continuous_jacobians(s, JacobianSource::kHandWritten);
    const core::ContinuousJacobians a = system_.continuous_jacobians(s, JacobianSource::kAutodiff);
    compare("F_x", a.F_x, h.F_x);
    compare("F_u", a.F_u, h.F_u);
    compare("G_hat_xhat", a.G_hat_xhat, h.G_hat_xhat);
    compare("F_hat_xhat", a.F_hat_xhat, h.F_hat_xhat);
    compare("F_hat_y", a.F_hat_y, h.F_hat_y);
    compare("C_x", a.C_x, h.C_x);
    compare("M_x", system_.nav_map_jacobian(s, JacobianSource::kAutodiff),
            system_.nav_map_jacobian(s, JacobianSource::kHandWritten));
  }

  void before_measurement(const core::ClosedLoopState& s, int sensor) override {
    const int stride = std::max(1, (measurements_[sensor] + points_ - 1) / points_);
    if (seen_[sensor]++ % stride != 0) return;
    const std::string name = "_" + system_.timeline().sensor_names.at(sensor);
    const core::MeasurementJacobians h =
        system_.measurement_jacobians(s, sensor, JacobianSource::kHandWritten);
    const core::MeasurementJacobians a =
        system_.measurement_jacobians(s, sensor, JacobianSource::kAutodiff);
    compare("H_x" + name, a.H_x, h.H_x);
    compare("H_hat_xhat" + name, a.H_hat_xhat, h.H_hat_xhat);
  }

  void before_maneuver(const core::ClosedLoopState& s, int maneuver) override {
    const core::ManeuverJacobians h =
        system_.maneuver_jacobians(s, maneuver, JacobianSource::kHandWritten);
    const core::ManeuverJacobians a =
        system_.maneuver_jacobians(s, maneuver, JacobianSource::kAutodiff);
    compare("D_x", a.D_x, h.D_x);
    compare("D_du", a.D_du, h.D_du);
    compare("DeltaG_hat_xhat", a.DeltaG_hat_xhat, h.DeltaG_hat_xhat);
    // and per guidance law: the maneuver's family (e.g. "proximity" for Example B's burns)
    const std::string family =
        systems::maneuver_family(system_.timeline().maneuver_names.at(maneuver));
    compare("DeltaG_hat_xhat_" + family, a.DeltaG_hat_xhat, h.DeltaG_hat_xhat);
    compare("dv_app_x", a.dv_app_x, h.dv_app_x);
    compare("D_hat_xhat", a.D_hat_xhat, h.D_hat_xhat);
    compare("D_hat_du", a.D_hat_du, h.D_hat_du);
  }

  std::vector<core::JacobianCheckResult> take() { return std::move(results_); }

 private:
  /// One column group per row (the plain compare_jacobians): a system's analytically zero blocks
  /// (e.g. ∂|ρ|/∂v_o, computed through LVLH partials of O(0.1 s) that cancel) carry ~1e-17
  /// rounding residues, which a per-block floor of 1e-12 would judge as relative errors ~1e-5.
  void compare(const std::string& matrix, const Eigen::MatrixXd& autodiff,
               const Eigen::MatrixXd& hand) {
    if (autodiff.size() == 0 && hand.size() == 0) return;  // the system has no such input
    const std::string name = prefix_ + "." + matrix;
    const core::JacobianCheckResult r = core::compare_jacobians(name, autodiff, hand);
    auto it = std::find_if(results_.begin(), results_.end(),
                           [&](const core::JacobianCheckResult& x) { return x.function == name; });
    if (it == results_.end()) {
      results_.emplace_back();
      results_.back().function = name;
      it = results_.end() - 1;
    }
    core::accumulate(*it, r);
  }

  const core::ClosedLoopSystem& system_;
  std::string prefix_;
  int points_;
  int grid_stride_ = 1;
  std::map<int, int> measurements_;
  std::map<int, int> seen_;
  std::vector<core::JacobianCheckResult> results_;
};

}  // namespace

std::vector<core::JacobianCheckResult> check_system_jacobians(const core::ClosedLoopSystem& system,
                                                              const std::string& prefix,
                                                              int points) {
  SystemChecker checker(system, prefix, points);
  core::ClosedLoopState s = system.reference_initial_state();
  core::fly(system, s, nullptr, checker);
  return checker.take();
}

}  // namespace lincov_mc::app
