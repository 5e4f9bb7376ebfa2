// Hand-written Jacobians of the translational truth models (truth/translational.hpp) against
// Ceres autodiff of the same functions, at points along and around an Example-A-like approach.

#include "lincov_mc/truth/translational.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "lincov_mc/core/frames.hpp"
#include "lincov_mc/core/jacobian_check.hpp"
#include "test_support.hpp"

namespace lincov_mc::truth {
namespace {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using I = TranslationalTruthIndex;

constexpr int kPoints = 24;

TranslationalTruthParams params(TranslationalDynamics dyn) {
  TranslationalTruthParams p;
  p.dynamics = dyn;
  p.mean_motion = core::mean_motion(p.gravity.mu, p.gravity.radius + 400e3);
  p.tau_dv_s = 3600.0;
  p.tau_range_bias_s = 1800.0;
  return p;
}

/// Points along a CW approach from (−2318, 0, −1000) m, with the object on a 400-km circular
/// orbit at 51.6°, perturbed by seeded random relative offsets and nonzero parameters.
std::vector<VectorXd> approach_points(const TranslationalTruthParams& p) {
  testing::TestRng rng(20260417);
  std::vector<VectorXd> pts;
  const double n = p.mean_motion;
  Eigen::Matrix<double, 6, 1> rel0;
  rel0 << -2318.23, 0.0, -1000.0, 1.697, 0.0, 0.0;
  for (int k = 0; k < kPoints; ++k) {
    const double t = 1900.0 * k / (kPoints - 1);
    const core::InertialState<double> o =
        core::circular_orbit_state(p.gravity.mu, p.gravity.radius + 400e3, 0.9, 0.3, n * t);
    Eigen::Matrix<double, 6, 1> rel = core::cw_stm(n, t) * rel0;
    rel.head<3>() += rng.vector3(-50.0, 50.0);
    rel.tail<3>() += rng.vector3(-0.05, 0.05);
    VectorXd x = VectorXd::Zero(I::kSize);
    x.segment<3>(I::kObjectR) = o.r_i + rng.vector3(-300.0, 300.0);
    x.segment<3>(I::kObjectV) = o.v_i + rng.vector3(-0.3, 0.3);
    if (p.dynamics == TranslationalDynamics::kCw) {
      x.segment<6>(I::kChaserR) = rel;
    } else {
      const core::InertialState<double> c = core::chaser_from_relative_lvlh(
          Vector3d(x.segment<3>(I::kObjectR)), Vector3d(x.segment<3>(I::kObjectV)),
          Vector3d(rel.head<3>()), Vector3d(rel.tail<3>()));
      x.segment<3>(I::kChaserR) = c.r_i;
      x.segment<3>(I::kChaserV) = c.v_i;
    }
    x.segment<3>(I::kDvScale) = rng.vector3(-1e-3, 1e-3);
    x.segment<3>(I::kDvMisalign) = rng.vector3(-1e-3, 1e-3);
    x.segment<3>(I::kDvBias) = rng.vector3(-1e-3, 1e-3);
    x(I::kRangeBias) = rng.uniform(-1.0, 1.0);
    x.segment<2>(I::kAngleBias) = rng.vector(2, -1e-3, 1e-3);
    pts.push_back(x);
  }
  return pts;
}

Matrix3d camera_for(const VectorXd& x, const TranslationalTruthParams& p) {
  // Boresight along the line of sight, slightly off (as the reference boresight is).
  const Vector3d los = -truth_relative_lvlh<double>(x, p).head<3>() + Vector3d(3.0, -2.0, 1.0);
  const Vector3d z = los.normalized();
  Vector3d xa = Vector3d::UnitY().cross(z).normalized();
  Matrix3d T;
  T.row(0) = xa.transpose();
  T.row(1) = z.cross(xa).transpose();
  T.row(2) = z.transpose();
  return T;
}

class TranslationalTruthJacobians : public ::testing::TestWithParam<TranslationalDynamics> {};

TEST_P(TranslationalTruthJacobians, RateJacobianMatchesAutodiff) {
  const TranslationalTruthParams p = params(GetParam());
  core::JacobianCheckResult total;
  for (const VectorXd& x : approach_points(p)) {
    auto f = [&p](const auto& v) { return translational_truth_rate(v, p); };
    core::accumulate(total, core::check_jacobian("F_x", f, I::kSize, I::kSize, x,
                                                 translational_truth_rate_jacobian(x, p)));
  }
  EXPECT_EQ(total.points, kPoints);
  EXPECT_TRUE(total.pass) << core::format_jacobian_check_line(total);
}

TEST_P(TranslationalTruthJacobians, RelativeStateJacobianMatchesAutodiff) {
  const TranslationalTruthParams p = params(GetParam());
  core::JacobianCheckResult total;
  for (const VectorXd& x : approach_points(p)) {
    auto f = [&p](const auto& v) {
      using T = typename std::decay_t<decltype(v)>::Scalar;
      return VecX<T>(truth_relative_lvlh(v, p));
    };
    core::accumulate(total, core::check_jacobian("M_x rel", f, I::kSize, 6, x,
                                                 truth_relative_lvlh_jacobian(x, p)));
  }
  EXPECT_TRUE(total.pass) << core::format_jacobian_check_line(total);
}

TEST_P(TranslationalTruthJacobians, MeasurementJacobianMatchesAutodiff) {
  const TranslationalTruthParams p = params(GetParam());
  core::JacobianCheckResult total;
  for (const VectorXd& x : approach_points(p)) {
    const Matrix3d T_cam = camera_for(x, p);
    auto h = [&p, &T_cam](const auto& v) { return translational_measurement(v, T_cam, p); };
    core::accumulate(total, core::check_jacobian("H_x", h, I::kSize, 3, x,
                                                 translational_measurement_jacobian(x, T_cam, p)));
  }
  EXPECT_TRUE(total.pass) << core::format_jacobian_check_line(total);
}

TEST_P(TranslationalTruthJacobians, BurnJacobiansMatchAutodiff) {
  const TranslationalTruthParams p = params(GetParam());
  testing::TestRng rng(7);
  core::JacobianCheckResult dx, du, dw, ax;
  for (const VectorXd& x : approach_points(p)) {
    const Vector3d dv = rng.vector3(-1.0, 1.0);
    const TranslationalBurnJacobians B = translational_burn_jacobians(x, dv, p);
    auto fx = [&p, &dv](const auto& v) {
      using T = typename std::decay_t<decltype(v)>::Scalar;
      return translational_burn(v, Vec3<T>(dv.cast<T>()), Vec3<T>::Zero().eval(), p);
    };
    core::accumulate(dx, core::check_jacobian("D_x", fx, I::kSize, I::kSize, x, B.D_x));
    auto fu = [&p, &x](const auto& u) {
      using T = typename std::decay_t<decltype(u)>::Scalar;
      return translational_burn(VecX<T>(x.cast<T>()), Vec3<T>(u), Vec3<T>::Zero().eval(), p);
    };
    core::accumulate(du, core::check_jacobian("D_du", fu, 3, I::kSize, dv, B.D_du));
    auto fw = [&p, &x, &dv](const auto& w) {
      using T = typename std::decay_t<decltype(w)>::Scalar;
      return translational_burn(VecX<T>(x.cast<T>()), Vec3<T>(dv.cast<T>()), Vec3<T>(w), p);
    };
    core::accumulate(dw, core::check_jacobian("D_w", fw, 3, I::kSize, Vector3d::Zero(), B.D_w));
    auto fa = [&dv](const auto& v) {
      using T = typename std::decay_t<decltype(v)>::Scalar;
      return VecX<T>(translational_applied_dv(v, Vec3<T>(dv.cast<T>()), Vec3<T>::Zero().eval()));
    };
    core::accumulate(ax, core::check_jacobian("dv_app_x", fa, I::kSize, 3, x, B.dv_app_x));
  }
  EXPECT_TRUE(dx.pass) << core::format_jacobian_check_line(dx);
  EXPECT_TRUE(du.pass) << core::format_jacobian_check_line(du);
  EXPECT_TRUE(dw.pass) << core::format_jacobian_check_line(dw);
  EXPECT_TRUE(ax.pass) << core::format_jacobian_check_line(ax);
}

INSTANTIATE_TEST_SUITE_P(Dynamics, TranslationalTruthJacobians,
                         ::testing::Values(TranslationalDynamics::kTwoBodyJ2,
                                           TranslationalDynamics::kCw));

// The check must catch a wrong partial: drop the ∂T/∂r_o term of the relative position (the
// easiest one to forget: the LVLH frame turns with the object's position).
TEST(TranslationalTruthJacobianCheck, DeliberatelyBrokenJacobianFails) {
  const TranslationalTruthParams p = params(TranslationalDynamics::kTwoBodyJ2);
  const VectorXd x = approach_points(p).front();
  MatrixXd J = truth_relative_lvlh_jacobian(x, p);
  const Matrix3d T = core::dcm_lvlh_from_inertial(Vector3d(x.segment<3>(I::kObjectR)),
                                                  Vector3d(x.segment<3>(I::kObjectV)));
  J.block<3, 3>(0, I::kObjectR) = -T;  // broken: frame-rotation term missing
  auto f = [&p](const auto& v) {
    using T2 = typename std::decay_t<decltype(v)>::Scalar;
    return VecX<T2>(truth_relative_lvlh(v, p));
  };
  const core::JacobianCheckResult r = core::check_jacobian("M_x broken", f, I::kSize, 6, x, J);
  EXPECT_FALSE(r.pass);
  EXPECT_GT(r.max_rel_error, 1e-6);
}

}  // namespace
}  // namespace lincov_mc::truth
