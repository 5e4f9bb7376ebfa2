// Tests of truth/actuators.hpp and truth/sensors.hpp: identities of the models, and a deliberately
// wrong Jacobian that the checker must reject. The Jacobians themselves are checked against
// autodiff by the library (truth::check_truth_jacobians, jacobian_checks_test.cpp), not here.

#include <gtest/gtest.h>

#include <cmath>
#include <lincov_mc/truth/actuators.hpp>
#include <lincov_mc/truth/sensors.hpp>

#include "truth_test_util.hpp"

namespace lincov_mc::truth {
namespace {

using checks::camera_input_layout;
using checks::CameraPoint;
using checks::dv_input_layout;
using checks::random_camera_point;
using checks::random_dv_point;
using checks::random_smb;
using core::StateLayout;
using core::VecX;
using testing::kPoints;
using testing::Rng;

template <typename T>
VecX<T> dv_model(const VecX<T>& xx) {
  return VecX<T>(impulsive_dv_i(Vec3<T>(xx.template head<3>()), Quat<T>(xx.template segment<4>(3)),
                                ScaleMisalignBias<T>::from_vector(xx.template segment<9>(7)),
                                Vec3<T>(xx.template segment<3>(16))));
}

TEST(Actuators, ImpulsiveDvWithoutErrorsIsTheCommandInInertialAxes) {
  Rng rng(303);
  for (int k = 0; k < kPoints; ++k) {
    const Eigen::Vector3d dv_c = rng.box(2.0);
    const Eigen::Vector4d q_c_i = rng.quaternion();
    const Eigen::Vector3d dv_i =
        impulsive_dv_i(dv_c, q_c_i, ScaleMisalignBias<double>{}, Eigen::Vector3d::Zero().eval());
    EXPECT_LT((core::quat_to_dcm(q_c_i) * dv_i - dv_c).norm(), 1e-14 * dv_c.norm());
  }
}

template <typename T>
Vec3<T> los_model(const VecX<T>& xx, const OpticalCameraMount& mount) {
  return optical_line_of_sight(
      Vec3<T>(xx.template segment<3>(0)), Quat<T>(xx.template segment<4>(3)),
      Vec3<T>(xx.template segment<3>(7)), Quat<T>(xx.template segment<4>(10)),
      Vec3<T>(xx.template segment<3>(14)), Vec3<T>(xx.template segment<3>(17)), mount);
}

template <int Rows>
Eigen::MatrixXd stack(const OpticalCameraJacobians<double, Rows>& J) {
  Eigen::MatrixXd m(Rows, 18);
  m << J.J_meas_ro, J.J_meas_theta_o, J.J_meas_rc, J.J_meas_theta_c, J.J_meas_featr, J.J_meas_eps;
  return m;
}

OpticalCameraJacobians<double, 3> los_jacobians(const CameraPoint& p) {
  const Eigen::VectorXd& x = p.x;
  return optical_line_of_sight_jacobians(
      Eigen::Vector3d(x.segment<3>(0)), Eigen::Vector4d(x.segment<4>(3)),
      Eigen::Vector3d(x.segment<3>(7)), Eigen::Vector4d(x.segment<4>(10)),
      Eigen::Vector3d(x.segment<3>(14)), Eigen::Vector3d(x.segment<3>(17)), p.mount);
}

TEST(Sensors, OpticalLineOfSightIsFeatureMinusCameraInCameraAxes) {
  Rng rng(308);
  for (int k = 0; k < kPoints; ++k) {
    const CameraPoint p = random_camera_point(rng, k);
    const Eigen::VectorXd& x = p.x;
    const Eigen::Matrix3d T_c_i = core::quat_to_dcm(Eigen::Vector4d(x.segment<4>(10)));
    const Eigen::Matrix3d T_o_i = core::quat_to_dcm(Eigen::Vector4d(x.segment<4>(3)));
    const Eigen::Vector3d feature_i = x.segment<3>(0) + T_o_i.transpose() * x.segment<3>(14);
    const Eigen::Vector3d camera_i = x.segment<3>(7) + T_c_i.transpose() * p.mount.r_optrk_c;
    const Eigen::Vector3d expected = core::delta_dcm(Eigen::Vector3d(x.segment<3>(17))) *
                                     p.mount.T_optrk_c * T_c_i * (feature_i - camera_i);
    const Eigen::Vector3d l = los_model(Eigen::VectorXd(x), p.mount);
    EXPECT_LT((l - expected).norm(), 1e-8 + 1e-12 * l.norm());  // r ~ 7e6 m: ~1e-9 m rounding
  }
}

TEST(Sensors, FocalPlaneIsTheProjectionOfTheLineOfSight) {
  Rng rng(307);
  for (int k = 0; k < kPoints; ++k) {
    const CameraPoint p = random_camera_point(rng, k);
    const Eigen::VectorXd& x = p.x;
    const Eigen::Vector3d l = los_model(Eigen::VectorXd(x), p.mount);
    const Eigen::Vector2d z = optical_camera_measurement(
        Eigen::Vector3d(x.segment<3>(0)), Eigen::Vector4d(x.segment<4>(3)),
        Eigen::Vector3d(x.segment<3>(7)), Eigen::Vector4d(x.segment<4>(10)),
        Eigen::Vector3d(x.segment<3>(14)), Eigen::Vector3d(x.segment<3>(17)), p.mount);
    EXPECT_NEAR(z(0), l(0) / l(2), 1e-15);
    EXPECT_NEAR(z(1), l(1) / l(2), 1e-15);
  }
}

// --- Deliberately wrong Jacobians: the checker must reject them. ------------------------------

TEST(JacobianCheckCatchesBugs, LineOfSightAttitudeJacobianWithCameraLeverArm) {
  // A plausible bug: ∂l/∂δθ_c = M [(w − R_optrk_c)×] (the lever arm wrongly inside the cross
  // product; it is a body-fixed vector and does not rotate with δθ_c). Off by |R_optrk|/|w| ≥
  // 0.5 m / 20 km = 2.5e-5 relative at every point, far above 1e-8.
  Rng rng(309);
  const StateLayout in = camera_input_layout();
  StateLayout out;
  out.add_vector("l", 3);
  for (int k = 0; k < kPoints; ++k) {
    const CameraPoint p = random_camera_point(rng, k);
    OpticalCameraJacobians<double, 3> J = los_jacobians(p);
    const Eigen::Vector3d l = los_model(Eigen::VectorXd(p.x), p.mount);
    const Eigen::Vector3d eps = p.x.segment<3>(17);
    const Eigen::Matrix3d M = core::delta_dcm(eps) * p.mount.T_optrk_c;
    J.J_meas_theta_c = M * core::cross_matrix(Eigen::Vector3d(M.transpose() * l));  // wrong
    auto f = [&](const auto& xx) {
      return VecX<typename std::decay_t<decltype(xx)>::Scalar>(los_model(xx, p.mount));
    };
    const core::JacobianCheckResult r =
        core::check_jacobian("wrong J_los_theta_c", f, in, out, p.x, stack(J));
    EXPECT_FALSE(r.pass) << core::format_jacobian_check_line(r);
    EXPECT_GT(r.max_rel_error, 1e-6);
  }
}

}  // namespace
}  // namespace lincov_mc::truth
