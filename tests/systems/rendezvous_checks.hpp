#pragma once

// Shared by the 6-DOF rendezvous system tests (Examples A and B): a reference-flight recorder,
// the hand-written vs autodiff check of every Jacobian struct the engines read, and Example A cut
// short for the CI runs.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "lincov_mc/core/closed_loop_driver.hpp"
#include "lincov_mc/core/jacobian_check.hpp"
#include "lincov_mc/systems/event_timeline.hpp"
#include "lincov_mc/systems/rendezvous_system.hpp"

namespace lincov_mc::systems::test {

/// `o` (Example A) cut to its first `duration_s`, with the transfer burn moved to `burn_s` (same
/// aim point and 20-min transfer) and no other maneuver: the short case of the CI tests.
inline RendezvousOptions cut_short(RendezvousOptions o, double duration_s, double burn_s) {
  o.duration_s = duration_s;
  RendezvousManeuverOptions transfer = o.maneuvers.front();
  transfer.t_s = burn_s;
  transfer.t_arrival_s = burn_s + 1200.0;
  o.maneuvers = {transfer};
  return o;
}

/// Records reference states: every `stride`-th step start, two of every 30 measurements, every
/// `maneuver_stride`-th maneuver and every key time; and the reference navigation error at every
/// event.
class Recorder final : public core::FlightObserver {
 public:
  Recorder(const core::ClosedLoopSystem& sys, int stride, int maneuver_stride = 1)
      : sys_(sys), stride_(stride), maneuver_stride_(maneuver_stride) {}
  void before_step(const core::ClosedLoopState& s, double /*t_end*/) override {
    if (step_++ % stride_ == 0) steps.push_back(s);
  }
  void before_measurement(const core::ClosedLoopState& s, int sensor) override {
    if (meas_++ % 30 < 2) measurements.push_back({s, sensor});
    note(s);
  }
  void before_maneuver(const core::ClosedLoopState& s, int m) override {
    if (burn_++ % maneuver_stride_ == 0) maneuvers.push_back({s, m});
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
  long burns() const { return burn_; }

 private:
  /// Navigation error x̂ ⊖ m(x) of the relative report (position, velocity, attitude).
  void note(const core::ClosedLoopState& s) {
    const Eigen::VectorXd e =
        sys_.report_layout().minus(sys_.report_nav(s.x_hat), sys_.report_truth(s.x));
    max_nav_r_m = std::max(max_nav_r_m, e.head<3>().norm());
    max_nav_v_m_per_s = std::max(max_nav_v_m_per_s, e.segment<3>(3).norm());
    max_nav_theta_rad = std::max(max_nav_theta_rad, e.tail<3>().norm());
    ++events;
  }
  const core::ClosedLoopSystem& sys_;
  int stride_;
  int maneuver_stride_;
  long step_ = 0;
  long meas_ = 0;
  long burn_ = 0;
};

/// Every Jacobian block the engines read at the recorded states, hand-written against the ones
/// core derives from the system's closed-loop functions (core/closed_loop_functions.hpp; error
/// coordinates, core's norm, relative 1e-9), with the worst relative error per matrix printed
/// under `tag`. Both are exact derivatives of the same functions and differ by rounding (at most
/// 3e-10 measured, Example B's proximity command); 1e-9 leaves room for other reference points
/// while a missing or wrong term fails by orders of magnitude. Maneuver rows are named by the
/// maneuver's family (its name without a trailing "_<index>"), so the proximity burns of Example B
/// are one row. The noise matrices (not Jacobians) must be equal.
inline void expect_jacobian_structs_agree(const core::ClosedLoopSystem& sys, const Recorder& rec,
                                          const char* tag) {
  core::JacobianCheckOptions opt;
  opt.rel_tol = 1e-9;
  core::JacobianCheckResult total;
  std::map<std::string, double> worst;
  auto cmp = [&](const std::string& what, const Eigen::MatrixXd& a, const Eigen::MatrixXd& h) {
    ASSERT_EQ(a.rows(), h.rows()) << what;
    ASSERT_EQ(a.cols(), h.cols()) << what;
    if (a.size() == 0) return;
    const core::JacobianCheckResult r = core::compare_jacobians(what, a, h, opt);
    EXPECT_TRUE(r.pass) << core::format_jacobian_check_line(r);
    worst[what] = std::max(worst[what], r.max_rel_error);
    core::accumulate(total, r);
  };
  const auto H = core::JacobianSource::kHandWritten;
  const auto A = core::JacobianSource::kAutodiff;
  for (const core::ClosedLoopState& r : rec.steps) {
    const core::ContinuousJacobians a = sys.continuous_jacobians(r, A);
    const core::ContinuousJacobians h = sys.continuous_jacobians(r, H);
    cmp("F_x", a.F_x, h.F_x);
    cmp("F_u", a.F_u, h.F_u);
    cmp("G_hat_xhat", a.G_hat_xhat, h.G_hat_xhat);
    cmp("F_hat_xhat", a.F_hat_xhat, h.F_hat_xhat);
    cmp("F_hat_u", a.F_hat_u, h.F_hat_u);
    cmp("F_hat_y", a.F_hat_y, h.F_hat_y);
    cmp("C_x", a.C_x, h.C_x);
    EXPECT_EQ(a.S_w, h.S_w);
    EXPECT_EQ(a.S_eta, h.S_eta);
    EXPECT_EQ(a.C_hat_xhat, h.C_hat_xhat);
    EXPECT_EQ(a.S_hat_w, h.S_hat_w);
    EXPECT_EQ(a.S_hat_eta, h.S_hat_eta);
    cmp("M_x", sys.nav_map_jacobian(r, A), sys.nav_map_jacobian(r, H));
    const core::ReportJacobians ra = sys.report_jacobians(r, A);
    const core::ReportJacobians rh = sys.report_jacobians(r, H);
    cmp("R_x", ra.R_x, rh.R_x);
    cmp("R_hat_xhat", ra.R_hat_xhat, rh.R_hat_xhat);
  }
  for (const auto& [r, sensor] : rec.measurements) {
    const core::MeasurementJacobians a = sys.measurement_jacobians(r, sensor, A);
    const core::MeasurementJacobians h = sys.measurement_jacobians(r, sensor, H);
    const std::string name = sys.timeline().sensor_names[static_cast<std::size_t>(sensor)];
    cmp("H_x " + name, a.H_x, h.H_x);
    cmp("H_hat_xhat " + name, a.H_hat_xhat, h.H_hat_xhat);
    EXPECT_EQ(a.R_nu, h.R_nu);
    EXPECT_EQ(a.R_hat_nu, h.R_hat_nu);
  }
  for (const auto& [r, m] : rec.maneuvers) {
    const core::ManeuverJacobians a = sys.maneuver_jacobians(r, m, A);
    const core::ManeuverJacobians h = sys.maneuver_jacobians(r, m, H);
    const std::string family =
        maneuver_family(sys.timeline().maneuver_names[static_cast<std::size_t>(m)]);
    cmp("D_x", a.D_x, h.D_x);
    cmp("D_du", a.D_du, h.D_du);
    cmp("DeltaG_hat_xhat " + family, a.DeltaG_hat_xhat, h.DeltaG_hat_xhat);
    cmp("D_hat_xhat", a.D_hat_xhat, h.D_hat_xhat);
    cmp("D_hat_du", a.D_hat_du, h.D_hat_du);
    cmp("D_hat_dy", a.D_hat_dy, h.D_hat_dy);
    cmp("DeltaC_x", a.DeltaC_x, h.DeltaC_x);
    cmp("S_deta", a.S_deta, h.S_deta);
    cmp("dv_com_xhat", a.dv_com_xhat, h.dv_com_xhat);
    cmp("S_dw", a.S_dw, h.S_dw);
    cmp("dv_app_x", a.dv_app_x, h.dv_app_x);
    cmp("dv_app_xhat", a.dv_app_xhat, h.dv_app_xhat);
    cmp("dv_app_noise", a.dv_app_noise, h.dv_app_noise);
  }
  for (const auto& [name, e] : worst) std::printf("[ %s ]   %-28s %.2e\n", tag, name.c_str(), e);
  std::printf("[ %s ] hand vs autodiff: %d matrices, max rel error %.2e\n", tag, total.points,
              total.max_rel_error);
}

}  // namespace lincov_mc::systems::test
