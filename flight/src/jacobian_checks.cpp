// Every flight-software partial against autodiff (jacobian_checks.hpp). The one TU that
// instantiates the flight models with Jets outside the tests (compile time).

#include "lincov_mc/flight/jacobian_checks.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "lincov_mc/core/check_points.hpp"
#include "lincov_mc/core/frames.hpp"
#include "lincov_mc/flight/nav_map.hpp"
#include "lincov_mc/flight/rendezvous_control.hpp"
#include "lincov_mc/flight/rendezvous_guidance.hpp"
#include "lincov_mc/flight/rendezvous_nav.hpp"
#include "lincov_mc/flight/rendezvous_proximity.hpp"

namespace lincov_mc::flight {
namespace {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using I = NavIndex;
using core::check_points::kDeg;

using Rng = core::CheckPointRng;

RendezvousNavParams random_params(Rng& rng) {
  RendezvousNavParams p;
  Matrix3d A = Matrix3d::Identity() * rng.uniform(500.0, 5000.0);
  const Vector3d off = rng.box(0.2) * A(0, 0);
  A(0, 1) = A(1, 0) = off(0);
  A(0, 2) = A(2, 0) = off(1);
  A(1, 2) = A(2, 1) = off(2);
  A += Matrix3d(rng.box(0.3).cwiseAbs().asDiagonal()) * A(0, 0);
  p.inertia_o = A;
  for (std::size_t i = 0; i < 24; ++i) {
    p.tau_s[i] = (i % 3 == 0) ? std::numeric_limits<double>::infinity() : rng.uniform(100, 1e4);
    p.sigma[i] = 1e-4;
  }
  p.q_sc_c = rng.quaternion();
  p.T_optrk_c = core::quat_to_dcm(rng.quaternion());
  p.r_optrk_c = rng.box(0.5);
  return p;
}

/// A navigation state of rendezvous conditions; the chaser's camera roughly on the object (within
/// ±10° of the boresight) so that l_z > 0; range log-uniform in [range_lo, range_hi].
VectorXd random_nav_state(Rng& rng, int k, const RendezvousNavParams& p, double range_lo,
                          double range_hi = 20e3) {
  VectorXd x(I::kSize);
  const Vector3d r_o = (core::kEarthRadius + rng.uniform(300e3, 800e3)) * rng.unit_vector();
  const Vector3d along = r_o.cross(rng.unit_vector()).normalized();
  const Vector3d v_o = std::sqrt(p.mu / r_o.norm()) * rng.uniform(0.99, 1.01) * along + rng.box(5);
  const double range = std::exp(rng.uniform(std::log(range_lo), std::log(range_hi)));
  const Vector3d rho = range * rng.unit_vector();  // object relative to chaser
  const Vector3d r_c = r_o - rho;
  const Vector3d v_c = v_o + rng.box(2.0);
  // camera axes: z within 10° of ρ, random roll; T_c_i = T_optrk_cᵀ T_cam_i
  const Vector3d z =
      (rho.normalized() + std::tan(10 * kDeg) * rng.uniform() * rng.unit_vector()).normalized();
  const Vector3d xax = z.cross(rng.unit_vector()).normalized();
  Matrix3d T_cam_i;
  T_cam_i.row(0) = xax.transpose();
  T_cam_i.row(1) = z.cross(xax).transpose();
  T_cam_i.row(2) = z.transpose();
  const Matrix3d T_c_i = p.T_optrk_c.transpose() * T_cam_i;
  x.segment<3>(I::kOr) = r_o;
  x.segment<3>(I::kOv) = v_o;
  x.segment<4>(I::kOq) = rng.quaternion();
  x.segment<3>(I::kOw) = rng.uniform(0.0, 2.0) * kDeg * rng.unit_vector();
  x.segment<3>(I::kCr) = r_c;
  x.segment<3>(I::kCv) = v_c;
  x.segment<4>(I::kCq) = core::dcm_to_quat(T_c_i);
  x.segment<3>(I::kGyroF) = rng.parameter(k, 1e-3);
  x.segment<3>(I::kGyroEps) = rng.parameter(k, 1e-3);
  x.segment<3>(I::kGyroB) = 1e-2 * rng.parameter(k, 1e-3);
  x.segment<3>(I::kScEps) = rng.parameter(k, 1e-3);
  x.segment<3>(I::kOptEps) = rng.parameter(k, 1e-3);
  x.segment<3>(I::kDvF) = rng.parameter(k, 1e-2);
  x.segment<3>(I::kDvEps) = rng.parameter(k, 1e-3);
  x.segment<3>(I::kDvB) = rng.parameter(k, 1e-2);
  return x;
}

core::StateLayout additive(int n) {
  core::StateLayout l;
  l.add_vector("x", n);
  return l;
}

class Collector {
 public:
  Collector(const core::JacobianCheckOptions& o) : options_(o) {}
  template <typename F>
  void check(int slot, const std::string& name, F&& f, const core::StateLayout& in,
             const core::StateLayout& out, const VectorXd& x, const MatrixXd& j_hand) {
    if (static_cast<int>(results_.size()) <= slot) results_.resize(slot + 1);
    if (results_[slot].function.empty()) results_[slot].function = name;
    core::accumulate(results_[slot],
                     core::check_jacobian(name, std::forward<F>(f), in, out, x, j_hand, options_));
  }
  std::vector<core::JacobianCheckResult> take() { return std::move(results_); }

 private:
  core::JacobianCheckOptions options_;
  std::vector<core::JacobianCheckResult> results_;
};

void check_propagation(Collector& c, int n, std::uint64_t seed) {
  Rng rng(seed);
  const core::StateLayout& nav = rendezvous_nav_layout();
  const core::StateLayout out45 = additive(I::kErrorSize);
  for (int k = 0; k < n; ++k) {
    const RendezvousNavParams p = random_params(rng);
    const VectorXd x = random_nav_state(rng, k, p, 1.0);
    const Vector3d w_meas = rng.uniform(0.0, 10.0) * kDeg * rng.unit_vector();
    const Vector3d w_hat = compensated_rate<double>(x, w_meas);
    const VectorXd rate_bar = nav_tangent_rate<double>(x, w_meas, p);
    auto f_held = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      const VecX<T> rate = nav_tangent_rate_given_rate<T>(xx, Vec3<T>(w_hat.cast<T>()), p);
      return nav_error_rate<T>(xx, rate, x, rate_bar);
    };
    c.check(0, "flight.F_xhat (A5, A8, A9)", f_held, nav, out45, x,
            nav_rate_jacobian(x, w_meas, p));
    auto f_gyro = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(compensated_rate<T>(xx, Vec3<T>(w_meas.cast<T>())));
    };
    c.check(1, "flight.C_xhat (A2)", f_gyro, nav, additive(3), x, gyro_rate_jacobian(x, w_meas));
    auto f_total = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      const VecX<T> rate = nav_tangent_rate<T>(xx, Vec3<T>(w_meas.cast<T>()), p);
      return nav_error_rate<T>(xx, rate, x, rate_bar);
    };
    c.check(2, "flight.F_xhat+F_w*C_xhat (Eq. 94)", f_total, nav, out45, x,
            nav_dynamics_matrix(x, w_meas, p));
    auto f_meas = [&](const auto& ww) {
      using T = typename std::decay_t<decltype(ww)>::Scalar;
      const VecX<T> xx = x.cast<T>();
      const VecX<T> rate = nav_tangent_rate<T>(xx, Vec3<T>(ww), p);
      return nav_error_rate<T>(xx, rate, x, rate_bar);
    };
    c.check(3, "flight.F_ytilde (A3)", f_meas, additive(3), out45, w_meas,
            nav_rate_measurement_jacobian(x));
  }
}

void check_measurements(Collector& c, int n, std::uint64_t seed) {
  Rng rng(seed);
  const core::StateLayout& nav = rendezvous_nav_layout();
  core::StateLayout att;
  att.add_attitude("q");
  for (int k = 0; k < n; ++k) {
    const RendezvousNavParams p = random_params(rng);
    const VectorXd x = random_nav_state(rng, k, p, 5.0);
    auto f_sc = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(star_camera_prediction<T>(xx, p));
    };
    c.check(4, "flight.H_starcam (A10)", f_sc, nav, att, x, star_camera_jacobian(x, p));
    for (const bool feature : {false, true}) {
      const Vector3d r_f = feature ? rng.box(1.0) : Vector3d::Zero();
      auto f_opt = [&](const auto& xx) {
        using T = typename std::decay_t<decltype(xx)>::Scalar;
        return VecX<T>(optical_prediction<T>(xx, r_f, p));
      };
      c.check(feature ? 6 : 5,
              feature ? "flight.H_optrk feature (A12-A13)" : "flight.H_optrk centre (A12-A13)",
              f_opt, nav, additive(2), x, optical_jacobian(x, r_f, p));
    }
  }
}

void check_correction_and_guidance(Collector& c, int n, std::uint64_t seed) {
  Rng rng(seed);
  const core::StateLayout& nav = rendezvous_nav_layout();
  for (int k = 0; k < n; ++k) {
    const RendezvousNavParams p = random_params(rng);
    const VectorXd x = random_nav_state(rng, k, p, 100.0);
    const Vector3d dv = rng.uniform(0.01, 2.0) * rng.unit_vector();
    auto f_d = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return nav_dv_correction<T>(xx, dv);
    };
    c.check(7, "flight.I+D_xhat (A15-A17)", f_d, nav, nav, x,
            MatrixXd::Identity(I::kErrorSize, I::kErrorSize) + dv_correction_jacobian(x, dv));
    CwTargeting g;
    g.mean_motion = std::sqrt(p.mu / std::pow(x.segment<3>(I::kOr).norm(), 3));
    g.t_arrival_s = rng.uniform(300.0, 2400.0);
    g.aim_lvlh_m = rng.box(20.0);
    const double t = rng.uniform(0.0, 100.0);
    auto f_g = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(cw_dv_command<T>(xx, t, g));
    };
    c.check(8, "flight.DeltaG_xhat CW targeting (Eqs. 111-112)", f_g, nav, additive(3), x,
            cw_dv_command_jacobian(x, t, g));
  }
}

void check_control(Collector& c, int n, std::uint64_t seed) {
  Rng rng(seed);
  const core::StateLayout& nav = rendezvous_nav_layout();
  for (int k = 0; k < n; ++k) {
    const RendezvousNavParams p = random_params(rng);
    AttitudeControlParams ctl;
    ctl.k_theta = Matrix3d(rng.box(1.0).cwiseAbs().asDiagonal()) + Matrix3d::Identity();
    ctl.k_omega = -(Matrix3d(rng.box(5.0).cwiseAbs().asDiagonal()) + Matrix3d::Identity());
    ctl.boresight_c = p.T_optrk_c.transpose() * Vector3d::UnitZ();
    ctl.q_des_o = rng.quaternion();
    const Vector3d w_meas = rng.uniform(0.0, 10.0) * kDeg * rng.unit_vector();
    for (const bool pointing : {true, false}) {
      ctl.switch_range_m = pointing ? 0.5 : 1e9;
      const VectorXd x = random_nav_state(rng, k, p, 1.0);
      auto f_t = [&](const auto& xx) {
        using T = typename std::decay_t<decltype(xx)>::Scalar;
        return VecX<T>(attitude_torque_command<T>(xx, Vec3<T>(w_meas.cast<T>()), ctl));
      };
      c.check(pointing ? 9 : 10,
              pointing ? "flight.G_xhat pointing (Eqs. 117-119)"
                       : "flight.G_xhat matching (Eqs. 117, 120-122)",
              f_t, nav, additive(3), x, attitude_torque_jacobian(x, w_meas, ctl));
      auto f_w = [&](const auto& ww) {
        using T = typename std::decay_t<decltype(ww)>::Scalar;
        return VecX<T>(attitude_torque_command<T>(VecX<T>(x.cast<T>()), Vec3<T>(ww), ctl));
      };
      c.check(11, "flight.G_ytilde (Eq. 117)", f_w, additive(3), additive(3), w_meas,
              attitude_torque_rate_jacobian(x, ctl));
    }
  }
}

/// A gain matrix −(s·I + a full random part of size s/3): negative definite, not symmetric.
Matrix3d random_negative_gain(Rng& rng, double s) {
  Matrix3d K;
  for (int j = 0; j < 3; ++j) K.col(j) = rng.box(s / 3.0);
  return -(s * Matrix3d::Identity() + K);
}

void check_proximity(Collector& c, int n, std::uint64_t seed) {
  Rng rng(seed);
  const core::StateLayout& nav = rendezvous_nav_layout();
  for (int k = 0; k < n; ++k) {
    const RendezvousNavParams p = random_params(rng);
    ProximityControlParams ctl;
    ctl.k_r = random_negative_gain(rng, rng.uniform(1e-3, 5e-2));
    ctl.k_v = random_negative_gain(rng, rng.uniform(0.05, 0.8));
    ctl.r_dock_o = rng.box(3.0);
    ctl.T_o_d = core::quat_to_dcm(rng.quaternion());
    ctl.r_attach_c = rng.box(2.0);
    ctl.q_des_o = rng.quaternion();
    ctl.q_com_i = rng.quaternion();
    ctl.w_com_c = rng.uniform(0.0, 2.0) * kDeg * rng.unit_vector();
    ProximityTrajectoryPoint d;
    d.r_des_d = rng.box(100.0);
    d.v_des_d = rng.box(0.5);
    for (const bool from_object : {true, false}) {
      ctl.attitude_from_object = from_object;
      const VectorXd x = random_nav_state(rng, k, p, 0.5, 100.0);
      auto f = [&](const auto& xx) {
        using T = typename std::decay_t<decltype(xx)>::Scalar;
        return VecX<T>(proximity_dv_command<T>(xx, d, ctl));
      };
      c.check(from_object ? 13 : 14,
              from_object ? "flight.DeltaG_xhat proximity (Eqs. 113-116, 120, 122)"
                          : "flight.DeltaG_xhat proximity, given q_com (Eqs. 113-116)",
              f, nav, additive(3), x, proximity_dv_command_jacobian(x, d, ctl));
    }
  }
}

void check_nav_map(Collector& c, int n, std::uint64_t seed) {
  Rng rng(seed);
  const core::StateLayout truth = rendezvous_truth_layout_for_nav_map(2);
  const NavMap m(truth);
  for (int k = 0; k < n; ++k) {
    VectorXd x(truth.size());
    for (int i = 0; i < x.size(); ++i) x(i) = rng.normal();
    for (const core::StateBlock& b : truth.blocks()) {
      if (b.kind == core::BlockKind::kAttitude) x.segment<4>(b.offset) = rng.quaternion();
    }
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return m(VecX<T>(xx));
    };
    c.check(12, "flight.M_x (Eq. 14)", f, truth, rendezvous_nav_layout(), x, m.jacobian());
  }
}

}  // namespace

std::vector<core::JacobianCheckResult> check_flight_jacobians(
    int points, std::uint64_t seed, const core::JacobianCheckOptions& options) {
  if (points < 1) throw std::invalid_argument("check_flight_jacobians: points must be >= 1");
  Collector c(options);
  check_propagation(c, points, seed + 0);
  check_measurements(c, points, seed + 1);
  check_correction_and_guidance(c, points, seed + 2);
  check_control(c, points, seed + 3);
  check_nav_map(c, points, seed + 4);
  check_proximity(c, points, seed + 5);
  return c.take();
}

}  // namespace lincov_mc::flight
