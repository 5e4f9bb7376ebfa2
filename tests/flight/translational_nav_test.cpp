// Flight models of the translational 3-DOF system against autodiff and closed forms.

#include "lincov_mc/flight/translational_nav.hpp"

#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>

#include "lincov_mc/core/jacobian_check.hpp"
#include "test_support.hpp"

namespace lincov_mc::flight {
namespace {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using I = TranslationalNavIndex;

TranslationalNavParams params() {
  TranslationalNavParams p;
  p.mean_motion = 0.0011313;
  p.tau_range_bias_s = 1800.0;
  p.tau_angle_bias_s = 3600.0;
  return p;
}

/// x̂ with the object on a 400-km, 51.6° orbit at argument of latitude u and the chaser on the
/// 1-km coelliptic CW approach (perturbed), biases random.
VectorXd nav_point(double u_rad, const Eigen::Matrix<double, 6, 1>& rel_lvlh,
                   testing::TestRng& rng) {
  const core::InertialState<double> o =
      core::circular_orbit_state(core::kEarthMu, core::kEarthRadius + 400e3, 0.9, 0.3, u_rad);
  const core::InertialState<double> c =
      core::chaser_from_relative_lvlh(o.r_i, o.v_i, rel_lvlh.head<3>(), rel_lvlh.tail<3>());
  VectorXd xh = VectorXd::Zero(I::kSize);
  xh << o.r_i, o.v_i, c.r_i - o.r_i, c.v_i - o.v_i, rng.uniform(-1, 1), rng.uniform(-1e-3, 1e-3),
      rng.uniform(-1e-3, 1e-3);
  return xh;
}

std::vector<VectorXd> nav_points() {
  testing::TestRng rng(99);
  std::vector<VectorXd> pts;
  const TranslationalNavParams p = params();
  Eigen::Matrix<double, 6, 1> rel0;
  rel0 << -2318.23, 0.0, -1000.0, 1.697, 0.0, 0.0;
  for (int k = 0; k < 24; ++k) {
    const double t = 1800.0 * k / 23.0;
    Eigen::Matrix<double, 6, 1> rel = core::cw_stm(p.mean_motion, t) * rel0;
    rel.head<3>() += rng.vector3(-20.0, 20.0);
    rel.tail<3>() += rng.vector3(-0.05, 0.05);
    pts.push_back(nav_point(0.27 * k, rel, rng));
  }
  return pts;
}

/// Exact discrete process noise ∫ e^{Fτ} S e^{Fᵀτ} dτ over dt (Van Loan).
MatrixXd van_loan_qd(const MatrixXd& F, const MatrixXd& S, double dt) {
  const int n = static_cast<int>(F.rows());
  MatrixXd A = MatrixXd::Zero(2 * n, 2 * n);
  A.topLeftCorner(n, n) = -F;
  A.topRightCorner(n, n) = S;
  A.bottomRightCorner(n, n) = F.transpose();
  const MatrixXd E = (A * dt).exp();
  const MatrixXd Phi = E.bottomRightCorner(n, n).transpose();
  return Phi * E.topRightCorner(n, n);
}

TEST(TranslationalNav, RateJacobianMatchesAutodiff) {
  const TranslationalNavParams p = params();
  core::JacobianCheckResult total;
  for (const VectorXd& xh : nav_points()) {
    auto f = [&p](const auto& v) { return nav_rate(v, p); };
    core::accumulate(
        total, core::check_jacobian("F_hat", f, I::kSize, I::kSize, xh, nav_rate_jacobian(xh, p)));
  }
  EXPECT_EQ(total.points, 24);
  EXPECT_TRUE(total.pass) << core::format_jacobian_check_line(total);
}

// The flight computer's step: Φ̂ against exp(F̂ dt) and Q̂ against Van Loan, with F̂ at the step's
// start. Bounds from the neglected orders: the largest |F̂| dt here is the range bias's
// dt/τ = 1/1800 (gravity gradients give ~1e-6): (dt/τ)⁵/120 ~ 1e-19 for Φ̂ (1e-13 is rounding),
// (dt/τ)³/12 ~ 1.5e-11 relative for Q̂ (bound 1e-10).
TEST(TranslationalNav, StepTransitionAndNoiseMatchTheirExactForms) {
  const TranslationalNavParams p = params();
  MatrixXd S = MatrixXd::Zero(I::kSize, I::kSize);
  S.block<3, 3>(I::kObjectV, I::kObjectV) = 8e-10 * Matrix3d::Identity();
  S.block<3, 3>(I::kRelV, I::kRelV) = 1.6e-9 * Matrix3d::Identity();
  S.block<3, 3>(I::kRelV, I::kObjectV) = -8e-10 * Matrix3d::Identity();
  S.block<3, 3>(I::kObjectV, I::kRelV) = -8e-10 * Matrix3d::Identity();
  S(I::kRangeBias, I::kRangeBias) = 2.0 * 0.1 / 1800.0;
  for (const VectorXd& xh : nav_points()) {
    const NavStep step = nav_step(xh, 1.0, S, p);
    const MatrixXd F = nav_rate_jacobian(xh, p);
    EXPECT_TRUE(testing::CompareMatrices(step.Phi, F.exp(), 1e-13,
                                         testing::MatrixCompareType::kNormRelative));
    EXPECT_TRUE(testing::CompareMatrices(step.Qd, van_loan_qd(F, S, 1.0), 1e-10,
                                         testing::MatrixCompareType::kNormRelative));
  }
}

TEST(TranslationalNav, RelativeLvlhAndMeasurementJacobiansMatchAutodiff) {
  core::JacobianCheckResult rel;
  core::JacobianCheckResult meas;
  for (const VectorXd& xh : nav_points()) {
    auto r = [](const auto& v) {
      using T = typename std::decay_t<decltype(v)>::Scalar;
      return VecX<T>(nav_relative_lvlh(v));
    };
    core::accumulate(rel, core::check_jacobian("nav_relative_lvlh", r, I::kSize, 6, xh,
                                               nav_relative_lvlh_jacobian(xh)));
    const Vector3d rho = nav_relative_lvlh<double>(xh).head<3>();
    const Matrix3d T_cam = camera_frame_from_boresight(-rho + Vector3d(5.0, 1.0, -2.0));
    auto h = [&T_cam](const auto& v) { return nav_measurement(v, T_cam); };
    core::accumulate(meas, core::check_jacobian("H_hat", h, I::kSize, 3, xh,
                                                nav_measurement_jacobian(xh, T_cam)));
  }
  EXPECT_EQ(meas.points, 24);
  EXPECT_TRUE(rel.pass) << core::format_jacobian_check_line(rel);
  EXPECT_TRUE(meas.pass) << core::format_jacobian_check_line(meas);
}

TEST(TranslationalNav, GuidanceAndBurnJacobiansMatchAutodiff) {
  const TranslationalNavParams p = params();
  for (core::ManeuverKind kind :
       {core::ManeuverKind::kCwTarget, core::ManeuverKind::kNullVelocity}) {
    TranslationalGuidance g;
    g.kind = kind;
    g.aim_lvlh_m = Vector3d(-10.0, 0.0, 0.0);
    g.t_arrival_s = 1800.0;
    core::JacobianCheckResult total;
    int k = 0;
    for (const VectorXd& xh : nav_points()) {
      const double t = 600.0 + 40.0 * k++;  // 600 … 1520 s: t_f from 1200 s to 280 s
      auto f = [&p, &g, t](const auto& v) {
        using T = typename std::decay_t<decltype(v)>::Scalar;
        return VecX<T>(guidance_dv(v, t, g, p));
      };
      core::accumulate(total, core::check_jacobian("DeltaG_hat", f, I::kSize, 3, xh,
                                                   guidance_dv_jacobian(xh, t, g, p)));
    }
    EXPECT_TRUE(total.pass) << core::format_jacobian_check_line(total);
  }
  core::JacobianCheckResult dx;
  core::JacobianCheckResult du;
  const Vector3d dv(0.3, -0.02, 0.11);
  for (const VectorXd& xh : nav_points()) {
    const NavBurnJacobians B = nav_burn_jacobians(xh, dv);
    auto fx = [&dv](const auto& v) {
      using T = typename std::decay_t<decltype(v)>::Scalar;
      return nav_burn(v, Vec3<T>(dv.cast<T>()));
    };
    core::accumulate(dx,
                     core::check_jacobian("D_hat_xhat", fx, I::kSize, I::kSize, xh, B.D_hat_xhat));
    auto fu = [&xh](const auto& u) {
      using T = typename std::decay_t<decltype(u)>::Scalar;
      return nav_burn(VecX<T>(xh.cast<T>()), Vec3<T>(u));
    };
    core::accumulate(du, core::check_jacobian("D_hat_du", fu, 3, I::kSize, dv, B.D_hat_du));
  }
  EXPECT_TRUE(dx.pass) << core::format_jacobian_check_line(dx);
  EXPECT_TRUE(du.pass) << core::format_jacobian_check_line(du);
}

// On a near-circular orbit the CW targeting from x̂'s LVLH relative state reaches the aim point
// under the CW model (Eq. 111 inverted exactly).
TEST(TranslationalNav, TargetingReachesTheAimPointUnderCw) {
  const TranslationalNavParams p = params();
  TranslationalGuidance g;
  g.aim_lvlh_m = Vector3d(-10.0, 0.0, 0.0);
  g.t_arrival_s = 1800.0;
  testing::TestRng rng(5);
  Eigen::Matrix<double, 6, 1> rel;
  rel << -1300.0, 0.0, -1000.0, 1.697, 0.0, 0.0;
  const VectorXd xh = nav_point(0.4, rel, rng);
  const Vector3d dv = guidance_dv<double>(xh, 600.0, g, p);
  Eigen::Matrix<double, 6, 1> rel_now = nav_relative_lvlh<double>(xh);
  EXPECT_LT((rel_now - rel).norm(), 1e-9);
  rel_now.tail<3>() += dv;
  const Eigen::Matrix<double, 6, 1> end = core::cw_stm(p.mean_motion, 1200.0) * rel_now;
  EXPECT_LT((end.head<3>() - g.aim_lvlh_m).norm(), 1e-9);
}

TEST(TranslationalNav, CameraFrameIsOrthonormalWithBoresightAlongZ) {
  for (const Vector3d& b : {Vector3d(0.1, 0.0, 1.0), Vector3d(1.0, 0.0, 0.0),
                            Vector3d(0.0, 1.0, 0.01), Vector3d(-3.0, 0.2, -1.0)}) {
    const Matrix3d T = camera_frame_from_boresight(b);
    EXPECT_TRUE(testing::CompareMatrices(T * T.transpose(), Matrix3d::Identity(), 1e-14));
    EXPECT_NEAR(T.determinant(), 1.0, 1e-14);
    EXPECT_TRUE(testing::CompareMatrices(T.row(2).transpose(), b.normalized(), 1e-14));
  }
}

}  // namespace
}  // namespace lincov_mc::flight
