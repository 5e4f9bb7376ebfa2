// Tests of truth/gravity.hpp and truth/rigid_body.hpp: J2 acceleration against its potential,
// the gravity gradient (symmetric, traceless, against autodiff), the gravity-gradient torque, and
// Euler's equation and the attitude kinematics with their Jacobians.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <lincov_mc/truth/gravity.hpp>
#include <lincov_mc/truth/rigid_body.hpp>

#include "truth_test_util.hpp"

namespace lincov_mc::truth {
namespace {

using core::StateLayout;
using testing::check;
using testing::kPoints;
using testing::Passed;
using testing::Rng;

TEST(Gravity, AccelerationIsGradientOfPotentialByFiniteDifference) {
  Rng rng(101);
  const GravityModel g;
  GravityModel pm = g;
  pm.j2 = 0.0;
  for (int k = 0; k < kPoints; ++k) {
    const Eigen::Vector3d r = rng.leo_position();
    // J2 part alone, so the finite difference resolves it: a_J2 = ∇(U − U_pm).
    const Eigen::Vector3d a_j2 = gravity_accel_i(r, g) - gravity_accel_i(r, pm);
    const double h = 10.0;  // [m]; truncation ~1e-10 relative, rounding ~1e-11 relative
    Eigen::Vector3d fd;
    for (int i = 0; i < 3; ++i) {
      Eigen::Vector3d rp = r;
      Eigen::Vector3d rm = r;
      rp(i) += h;
      rm(i) -= h;
      const double up = gravity_potential(rp, g) - gravity_potential(rp, pm);
      const double um = gravity_potential(rm, g) - gravity_potential(rm, pm);
      fd(i) = (up - um) / (2.0 * h);
    }
    EXPECT_LT((fd - a_j2).norm(), 1e-7 * a_j2.norm()) << "r = " << r.transpose();
  }
}

TEST(Gravity, AccelerationIsGradientOfPotentialByAutodiff) {
  Rng rng(102);
  const GravityModel g;
  for (int k = 0; k < kPoints; ++k) {
    const Eigen::Vector3d r = rng.leo_position();
    const Eigen::MatrixXd grad = core::autodiff_jacobian(
        [&](const auto& x) {
          using T = typename std::decay_t<decltype(x)>::Scalar;
          core::VecX<T> u(1);
          u(0) = gravity_potential(Vec3<T>(x), g);
          return u;
        },
        3, 1, r);
    const Eigen::Vector3d a = gravity_accel_i(r, g);
    EXPECT_LT((grad.transpose() - a).norm(), 1e-12 * a.norm());
    // Point-mass magnitude sanity: |a − μ/r²| ≤ |a_J2| ≤ 3 J2 (R_e/r)² μ/r² (its polar value).
    const double a_pm = kEarthMu / r.squaredNorm();
    const double re_r = kEarthRadius / r.norm();
    EXPECT_NEAR(a.norm(), a_pm, 3.0 * kEarthJ2 * re_r * re_r * a_pm * (1.0 + 1e-9));
  }
}

TEST(Gravity, GradientIsSymmetricAndTraceless) {
  Rng rng(103);
  GravityModel pm;
  pm.j2 = 0.0;
  const GravityModel g;
  for (int k = 0; k < kPoints; ++k) {
    const Eigen::Vector3d r = rng.leo_position();
    for (const GravityModel& model : {pm, g}) {
      const Eigen::Matrix3d G = gravity_accel_jacobian_r(r, model);
      const double scale = G.cwiseAbs().maxCoeff();  // ~2μ/r³
      EXPECT_LT((G - G.transpose()).cwiseAbs().maxCoeff(), 1e-14 * scale);
      EXPECT_LT(std::abs(G.trace()), 1e-14 * scale);
    }
    // Point mass: eigenvalues 2μ/r³ (radial) and −μ/r³ (twice).
    const Eigen::Matrix3d G = gravity_accel_jacobian_r(r, pm);
    const double n2 = kEarthMu / (r.squaredNorm() * r.norm());
    EXPECT_NEAR((G * r.normalized()).dot(r.normalized()), 2.0 * n2, 1e-14 * n2);
  }
}

TEST(Gravity, AccelerationJacobianMatchesAutodiff) {
  Rng rng(104);
  const GravityModel g;
  StateLayout in;
  in.add_vector("r", 3);
  StateLayout out;
  out.add_vector("a", 3);
  core::JacobianCheckResult total;
  for (int k = 0; k < kPoints; ++k) {
    Eigen::Vector3d r = rng.leo_position();
    if (k == 0) r = Eigen::Vector3d(0.0, 0.0, 6378137.0 + 400e3);  // over the pole
    if (k == 1) r = Eigen::Vector3d(6378137.0 + 400e3, 0.0, 0.0);  // in the equator
    auto f = [&](const auto& x) {
      using T = typename std::decay_t<decltype(x)>::Scalar;
      return core::VecX<T>(gravity_accel_i(Vec3<T>(x.template head<3>()), g));
    };
    core::accumulate(total,
                     check("J_accel", "(Eq. 48)", f, in, out, r, gravity_accel_jacobian_r(r, g)));
  }
  EXPECT_TRUE(Passed(total));
  EXPECT_GE(total.points, 20);
}

TEST(GravityGradientTorque, JacobiansMatchAutodiff) {
  Rng rng(105);
  StateLayout in;
  in.add_vector("r", 3).add_attitude("theta");
  StateLayout out;
  out.add_vector("torque", 3);
  core::JacobianCheckResult total;
  for (int k = 0; k < kPoints; ++k) {
    const Eigen::Vector3d d = rng.box(1.0);
    const Eigen::Vector3d off = rng.box(0.3);
    Eigen::Matrix3d inertia;  // positive definite, with products of inertia [kg m²]
    inertia << 1200.0 + 100.0 * d(0), 40.0 * off(0), 30.0 * off(1),  //
        40.0 * off(0), 1500.0 + 100.0 * d(1), 20.0 * off(2),         //
        30.0 * off(1), 20.0 * off(2), 900.0 + 100.0 * d(2);
    Eigen::VectorXd x(7);
    x << rng.leo_position(), rng.quaternion();
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return core::VecX<T>(gravity_gradient_torque_b(
          Vec3<T>(xx.template head<3>()), Quat<T>(xx.template segment<4>(3)), inertia, kEarthMu));
    };
    const auto J = gravity_gradient_torque_jacobians(
        Eigen::Vector3d(x.head<3>()), Eigen::Vector4d(x.segment<4>(3)), inertia, kEarthMu);
    Eigen::MatrixXd J_hand(3, 6);
    J_hand << J.J_torque_r, J.J_torque_theta;
    core::JacobianCheckResult r = check("J_torque_gg", "(Eqs. 50, A8)", f, in, out, x, J_hand);
    core::accumulate(total, r);
  }
  EXPECT_TRUE(Passed(total));
}

TEST(GravityGradientTorque, VanishesWithPrincipalAxisAlongRadius) {
  Rng rng(106);
  for (int k = 0; k < kPoints; ++k) {
    // A random inertia matrix, with its principal axes e_k.
    const Eigen::Matrix3d R = core::quat_to_dcm(Eigen::Vector4d(rng.quaternion()));
    const Eigen::Vector3d moments(1000.0 + 200.0 * rng.uniform(), 1600.0 + 200.0 * rng.uniform(),
                                  2200.0 + 200.0 * rng.uniform());
    const Eigen::Matrix3d inertia = R * moments.asDiagonal() * R.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertia);
    const Eigen::Vector3d axis = eig.eigenvectors().col(k % 3);
    const Eigen::Vector3d r_i = rng.leo_position();
    // T_b_i maps r̂_i onto the principal axis.
    const Eigen::Matrix3d T_b_i =
        Eigen::Quaterniond::FromTwoVectors(r_i.normalized(), axis).toRotationMatrix();
    const Eigen::Vector4d q_b_i = core::dcm_to_quat(Eigen::Matrix3d(T_b_i));
    const double scale = 3.0 * kEarthMu / std::pow(r_i.norm(), 3) * moments.maxCoeff();  // [N m]
    const Eigen::Vector3d torque = gravity_gradient_torque_b(r_i, q_b_i, inertia, kEarthMu);
    EXPECT_LT(torque.norm(), 1e-12 * scale) << torque.transpose();
    // Tilted 30° about another principal axis the torque is of the order of the scale.
    const Eigen::Vector3d tilt_axis = eig.eigenvectors().col((k + 1) % 3);
    const Eigen::Vector4d q_tilt = core::quat_multiply(
        core::delta_quat(Eigen::Vector3d(30.0 * testing::kDeg * tilt_axis)), q_b_i);
    EXPECT_GT(gravity_gradient_torque_b(r_i, q_tilt, inertia, kEarthMu).norm(), 0.05 * scale);
  }
}

using checks::random_inertia;

TEST(RigidBody, EulerRateJacobiansMatchAutodiff) {
  Rng rng(107);
  StateLayout in;
  in.add_vector("omega", 3).add_vector("torque", 3);
  StateLayout out;
  out.add_vector("omegadot", 3);
  core::JacobianCheckResult total;
  for (int k = 0; k < kPoints; ++k) {
    const Eigen::Matrix3d inertia = random_inertia(rng);
    Eigen::VectorXd x(6);
    x << rng.body_rate(), rng.box(1e-2);
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return core::VecX<T>(euler_rate_b(Vec3<T>(xx.template head<3>()), inertia,
                                        Vec3<T>(xx.template segment<3>(3))));
    };
    const auto J = euler_rate_jacobians(Eigen::Vector3d(x.head<3>()), inertia);
    Eigen::MatrixXd J_hand(3, 6);
    J_hand << J.J_omegadot_omega, J.J_omegadot_torque;
    core::accumulate(total, check("J_omegadot", "(Eqs. 50, 55, A8)", f, in, out, x, J_hand));
  }
  EXPECT_TRUE(Passed(total));
}

TEST(RigidBody, TorqueFreeMotionConservesEnergyAndMomentumMagnitude) {
  // d/dt(½ωᵀIω) = ωᵀ(T − ω × Iω) and d/dt|Iω|² = 2(Iω)ᵀ(T − ω × Iω): both 0 when T = 0.
  Rng rng(108);
  for (int k = 0; k < kPoints; ++k) {
    const Eigen::Matrix3d inertia = random_inertia(rng);
    const Eigen::Vector3d w = rng.body_rate();
    const Eigen::Vector3d wdot = euler_rate_b(w, inertia, Eigen::Vector3d::Zero().eval());
    EXPECT_LT(std::abs(w.dot(inertia * wdot)), 1e-13 * w.norm() * (inertia * wdot).norm() + 1e-300);
    EXPECT_LT(std::abs((inertia * w).dot(inertia * wdot)),
              1e-13 * (inertia * w).norm() * (inertia * wdot).norm() + 1e-300);
  }
}

TEST(RigidBody, AttitudeStepJacobiansMatchAutodiff) {
  Rng rng(109);
  StateLayout in;
  in.add_attitude("theta").add_vector("omega", 3);
  StateLayout out;
  out.add_attitude("theta");
  core::JacobianCheckResult total;
  for (int k = 0; k < kPoints; ++k) {
    // dt from 1e-6 s (Taylor branch of J) to 10 s (|ω| dt up to 1.7 rad).
    const double dt = rng.log_uniform(1e-6, 10.0);
    Eigen::VectorXd x(7);
    x << rng.quaternion(), rng.body_rate();
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return core::VecX<T>(
          attitude_step(Quat<T>(xx.template head<4>()), Vec3<T>(xx.template segment<3>(4)), dt));
    };
    const auto J = attitude_step_jacobians(Eigen::Vector3d(x.segment<3>(4)), dt);
    Eigen::MatrixXd J_hand(3, 6);
    J_hand << J.J_theta_theta, J.J_theta_omega;
    core::accumulate(total, check("J_attstep", "(Eq. 49 exact step)", f, in, out, x, J_hand));
  }
  EXPECT_TRUE(Passed(total));
}

TEST(RigidBody, AttitudeStepAgreesWithContinuousKinematics) {
  // The exact step's Jacobians are I + F dt + O(dt²) with F = (−[ω×], I) (A8's θ row), and its
  // quaternion moves at core::quat_derivative (Eq. 49) to first order.
  Rng rng(110);
  for (int k = 0; k < kPoints; ++k) {
    const Eigen::Vector4d q = rng.quaternion();
    const Eigen::Vector3d w = rng.body_rate();
    const double dt = 1e-3;
    const auto F = attitude_error_rate_jacobians(w);
    const auto J = attitude_step_jacobians(w, dt);
    const double wdt = w.norm() * dt;
    EXPECT_LT((J.J_theta_theta - (Eigen::Matrix3d::Identity() + F.J_thetadot_theta * dt)).norm(),
              wdt * wdt);
    EXPECT_LT((J.J_theta_omega - F.J_thetadot_omega * dt).norm(), wdt * dt);
    const Eigen::Vector4d q_dot = (attitude_step(q, w, dt) - q) / dt;
    EXPECT_LT((q_dot - core::quat_derivative(q, w)).norm(), w.squaredNorm() * dt);
  }
}

}  // namespace
}  // namespace lincov_mc::truth
