// Tests of truth/gravity.hpp and truth/rigid_body.hpp: J2 acceleration against its potential,
// the gravity gradient (symmetric, traceless), the gravity-gradient torque's equilibrium, and
// Euler's equation and the attitude kinematics. Their Jacobians are checked against autodiff by
// the library (truth::check_truth_jacobians, jacobian_checks_test.cpp).

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <lincov_mc/truth/gravity.hpp>
#include <lincov_mc/truth/rigid_body.hpp>

#include "truth_test_util.hpp"

namespace lincov_mc::truth {
namespace {

using core::StateLayout;
using testing::kPoints;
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
