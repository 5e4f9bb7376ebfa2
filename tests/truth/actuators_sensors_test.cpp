// Tests of truth/actuators.hpp and truth/sensors.hpp: every hand-written Jacobian against
// autodiff in error coordinates, a few identities, and two deliberately wrong Jacobians that the
// checker must reject.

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
using testing::check;
using testing::kPoints;
using testing::Passed;
using testing::Rng;

TEST(Actuators, WheelTorqueJacobiansMatchAutodiff) {
  Rng rng(301);
  StateLayout in;
  in.add_vector("T_com", 3).add_vector("p_torque", 9);
  StateLayout out;
  out.add_vector("T_wheel", 3);
  core::JacobianCheckResult total;
  for (int k = 0; k < kPoints; ++k) {
    Eigen::VectorXd x(12);
    x << rng.box(1.0), random_smb(rng, k, 0.01, 1e-3, 1e-3);
    auto f = [](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(wheel_torque_c(Vec3<T>(xx.template head<3>()),
                                    ScaleMisalignBias<T>::from_vector(xx.template segment<9>(3))));
    };
    const auto J = wheel_torque_jacobians(Eigen::Vector3d(x.head<3>()),
                                          ScaleMisalignBias<double>::from_vector(x.segment<9>(3)));
    Eigen::MatrixXd J_hand(3, 12);
    J_hand << J.J_torque_com, J.J_torque_p;
    core::accumulate(total, check("J_torque_wheel", "(Eq. 70)", f, in, out, x, J_hand));
  }
  EXPECT_TRUE(Passed(total));
}

template <typename T>
VecX<T> dv_model(const VecX<T>& xx) {
  return VecX<T>(impulsive_dv_i(Vec3<T>(xx.template head<3>()), Quat<T>(xx.template segment<4>(3)),
                                ScaleMisalignBias<T>::from_vector(xx.template segment<9>(7)),
                                Vec3<T>(xx.template segment<3>(16))));
}

TEST(Actuators, ImpulsiveDvJacobiansMatchAutodiff) {
  Rng rng(302);
  const StateLayout in = dv_input_layout();
  StateLayout out;
  out.add_vector("dv_i", 3);
  core::JacobianCheckResult total;
  for (int k = 0; k < kPoints; ++k) {
    const Eigen::VectorXd x = random_dv_point(rng, k);
    auto f = [](const auto& xx) { return dv_model(xx); };
    const auto J = impulsive_dv_jacobians(
        Eigen::Vector3d(x.head<3>()), Eigen::Vector4d(x.segment<4>(3)),
        ScaleMisalignBias<double>::from_vector(x.segment<9>(7)), Eigen::Vector3d(x.segment<3>(16)));
    Eigen::MatrixXd J_hand(3, 18);
    J_hand << J.J_dv_com, J.J_dv_theta, J.J_dv_p, J.J_dv_noise;
    core::accumulate(total, check("J_dv", "(Eqs. 71, A16-A17)", f, in, out, x, J_hand));
  }
  EXPECT_TRUE(Passed(total));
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

TEST(Sensors, GyroJacobiansMatchAutodiff) {
  Rng rng(304);
  StateLayout in;
  in.add_vector("omega", 3).add_vector("p_gyro", 9);
  StateLayout out;
  out.add_vector("omega_meas", 3);
  core::JacobianCheckResult total;
  for (int k = 0; k < kPoints; ++k) {
    Eigen::VectorXd x(12);
    x << rng.body_rate(), random_smb(rng, k, 1e-3, 1e-3, 1e-5);
    auto f = [](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(gyro_rate_c(Vec3<T>(xx.template head<3>()),
                                 ScaleMisalignBias<T>::from_vector(xx.template segment<9>(3))));
    };
    const auto J = gyro_rate_jacobians(Eigen::Vector3d(x.head<3>()),
                                       ScaleMisalignBias<double>::from_vector(x.segment<9>(3)));
    Eigen::MatrixXd J_hand(3, 12);
    J_hand << J.J_meas_omega, J.J_meas_p;
    core::accumulate(total, check("J_gyro", "(Eqs. 74, A2)", f, in, out, x, J_hand));
  }
  EXPECT_TRUE(Passed(total));
}

TEST(Sensors, StarCameraJacobiansMatchAutodiff) {
  Rng rng(305);
  StateLayout in;
  in.add_attitude("theta_c").add_vector("eps_sc", 3).add_vector("nu", 3);
  StateLayout out;
  out.add_attitude("theta_sc");
  core::JacobianCheckResult total;
  for (int k = 0; k < kPoints; ++k) {
    const Eigen::Vector4d q_sc_c = rng.quaternion();
    Eigen::VectorXd x(10);
    x << rng.quaternion(), rng.parameter(k, 1e-3), rng.parameter(k + 1, 1e-4);
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(star_camera_quat(Quat<T>(xx.template head<4>()), q_sc_c,
                                      Vec3<T>(xx.template segment<3>(4)),
                                      Vec3<T>(xx.template segment<3>(7))));
    };
    const auto J =
        star_camera_jacobians(Eigen::Vector4d(x.head<4>()), q_sc_c,
                              Eigen::Vector3d(x.segment<3>(4)), Eigen::Vector3d(x.segment<3>(7)));
    Eigen::MatrixXd J_hand(3, 9);
    J_hand << J.J_meas_theta, J.J_meas_eps, J.J_meas_nu;
    core::accumulate(total, check("J_starcam", "(Eqs. 76, A10)", f, in, out, x, J_hand));
  }
  EXPECT_TRUE(Passed(total));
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

TEST(Sensors, OpticalLineOfSightJacobiansMatchAutodiff) {
  Rng rng(306);
  const StateLayout in = camera_input_layout();
  StateLayout out;
  out.add_vector("l", 3);
  core::JacobianCheckResult total;
  for (int k = 0; k < kPoints; ++k) {
    const CameraPoint p = random_camera_point(rng, k);
    auto f = [&](const auto& xx) {
      return VecX<typename std::decay_t<decltype(xx)>::Scalar>(los_model(xx, p.mount));
    };
    core::accumulate(total,
                     check("J_los", "(Eqs. 79, A13)", f, in, out, p.x, stack(los_jacobians(p))));
  }
  EXPECT_TRUE(Passed(total));
}

TEST(Sensors, OpticalFocalPlaneJacobiansMatchAutodiff) {
  Rng rng(307);
  const StateLayout in = camera_input_layout();
  StateLayout out;
  out.add_vector("z", 2);
  core::JacobianCheckResult total;
  for (int k = 0; k < kPoints; ++k) {
    const CameraPoint p = random_camera_point(rng, k);
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(focal_plane(los_model(xx, p.mount)));
    };
    const Eigen::VectorXd& x = p.x;
    const auto J = optical_camera_jacobians(
        Eigen::Vector3d(x.segment<3>(0)), Eigen::Vector4d(x.segment<4>(3)),
        Eigen::Vector3d(x.segment<3>(7)), Eigen::Vector4d(x.segment<4>(10)),
        Eigen::Vector3d(x.segment<3>(14)), Eigen::Vector3d(x.segment<3>(17)), p.mount);
    core::accumulate(total, check("J_z", "(Eqs. 78, A12-A13)", f, in, out, x, stack(J)));
    // The measurement equals the focal-plane projection of the line of sight.
    const Eigen::Vector3d l = los_model(Eigen::VectorXd(x), p.mount);
    const Eigen::Vector2d z = optical_camera_measurement(
        Eigen::Vector3d(x.segment<3>(0)), Eigen::Vector4d(x.segment<4>(3)),
        Eigen::Vector3d(x.segment<3>(7)), Eigen::Vector4d(x.segment<4>(10)),
        Eigen::Vector3d(x.segment<3>(14)), Eigen::Vector3d(x.segment<3>(17)), p.mount);
    EXPECT_NEAR(z(0), l(0) / l(2), 1e-15);
    EXPECT_NEAR(z(1), l(1) / l(2), 1e-15);
  }
  EXPECT_TRUE(Passed(total));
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

TEST(JacobianCheckCatchesBugs, DvAttitudeJacobianWithWrongSign) {
  // The classic sign error: ∂Δv_i/∂δθ_c = +T_c_iᵀ [Δv_c×] instead of −T_c_iᵀ [Δv_c×].
  Rng rng(310);
  const StateLayout in = dv_input_layout();
  StateLayout out;
  out.add_vector("dv_i", 3);
  for (int k = 0; k < kPoints; ++k) {
    const Eigen::VectorXd x = random_dv_point(rng, k);
    auto J = impulsive_dv_jacobians(Eigen::Vector3d(x.head<3>()), Eigen::Vector4d(x.segment<4>(3)),
                                    ScaleMisalignBias<double>::from_vector(x.segment<9>(7)),
                                    Eigen::Vector3d(x.segment<3>(16)));
    J.J_dv_theta = -J.J_dv_theta;  // wrong
    Eigen::MatrixXd J_hand(3, 18);
    J_hand << J.J_dv_com, J.J_dv_theta, J.J_dv_p, J.J_dv_noise;
    auto f = [](const auto& xx) { return dv_model(xx); };
    const core::JacobianCheckResult r =
        core::check_jacobian("wrong J_dv_theta", f, in, out, x, J_hand);
    EXPECT_FALSE(r.pass) << core::format_jacobian_check_line(r);
    EXPECT_GT(r.max_rel_error, 1.0);
  }
}

}  // namespace
}  // namespace lincov_mc::truth
