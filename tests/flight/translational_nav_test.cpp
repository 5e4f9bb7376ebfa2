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

std::vector<VectorXd> nav_points() {
  testing::TestRng rng(99);
  std::vector<VectorXd> pts;
  const TranslationalNavParams p = params();
  Eigen::Matrix<double, 6, 1> rel0;
  rel0 << -2318.23, 0.0, -1000.0, 1.697, 0.0, 0.0;
  for (int k = 0; k < 24; ++k) {
    const double t = 1800.0 * k / 23.0;
    VectorXd xh = VectorXd::Zero(I::kSize);
    xh.head<6>() = core::cw_stm(p.mean_motion, t) * rel0;
    xh(I::kRangeBias) = rng.uniform(-1, 1);
    xh(I::kAngleBias) = rng.uniform(-1e-3, 1e-3);
    xh(I::kAngleBias + 1) = rng.uniform(-1e-3, 1e-3);
    xh.head<3>() += rng.vector3(-20.0, 20.0);
    pts.push_back(xh);
  }
  return pts;
}

TEST(TranslationalNav, RateJacobianMatchesAutodiffAndTransitionIsItsExponential) {
  const TranslationalNavParams p = params();
  core::JacobianCheckResult total;
  for (const VectorXd& xh : nav_points()) {
    auto f = [&p](const auto& v) { return nav_rate(v, p); };
    core::accumulate(
        total, core::check_jacobian("F_hat", f, I::kSize, I::kSize, xh, nav_rate_jacobian(p)));
  }
  EXPECT_TRUE(total.pass) << core::format_jacobian_check_line(total);
  const MatrixXd F = nav_rate_jacobian(p);
  EXPECT_TRUE(testing::CompareMatrices(nav_transition(p, 7.5), (F * 7.5).exp(), 1e-12,
                                       testing::MatrixCompareType::kNormRelative));
}

TEST(TranslationalNav, MeasurementJacobianMatchesAutodiff) {
  core::JacobianCheckResult total;
  for (const VectorXd& xh : nav_points()) {
    const Matrix3d T_cam = camera_frame_from_boresight(-xh.head<3>() + Vector3d(5.0, 1.0, -2.0));
    auto h = [&T_cam](const auto& v) { return nav_measurement(v, T_cam); };
    core::accumulate(total, core::check_jacobian("H_hat", h, I::kSize, 3, xh,
                                                 nav_measurement_jacobian(xh, T_cam)));
  }
  EXPECT_EQ(total.points, 24);
  EXPECT_TRUE(total.pass) << core::format_jacobian_check_line(total);
}

TEST(TranslationalNav, GuidanceJacobianMatchesAutodiff) {
  const TranslationalNavParams p = params();
  for (TranslationalManeuverKind kind :
       {TranslationalManeuverKind::kCwTarget, TranslationalManeuverKind::kNullVelocity}) {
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
                                                   guidance_dv_jacobian(t, g, p)));
    }
    EXPECT_TRUE(total.pass) << core::format_jacobian_check_line(total);
  }
}

TEST(TranslationalNav, TargetingReachesTheAimPointUnderCw) {
  const TranslationalNavParams p = params();
  TranslationalGuidance g;
  g.aim_lvlh_m = Vector3d(-10.0, 0.0, 0.0);
  g.t_arrival_s = 1800.0;
  VectorXd xh = VectorXd::Zero(I::kSize);
  xh.head<6>() << -1300.0, 0.0, -1000.0, 1.697, 0.0, 0.0;
  const Vector3d dv = guidance_dv<double>(xh, 600.0, g, p);
  Eigen::Matrix<double, 6, 1> rel = xh.head<6>();
  rel.tail<3>() += dv;
  const Eigen::Matrix<double, 6, 1> end = core::cw_stm(p.mean_motion, 1200.0) * rel;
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
