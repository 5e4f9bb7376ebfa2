#pragma once

/// @file
/// Gravity (Sec. III.A, Eqs. 48, 52): the point mass + J2 field (core/gravity.hpp, shared with the
/// flight computer's model, re-exported here) and the point-mass gravity-gradient torque
/// (Eqs. 50, 54). Random higher-order accelerations w_g (Eq. 59) are added by the caller.
/// Derivations: docs/models/truth.md.

#include <cmath>
#include <lincov_mc/truth/error_models.hpp>

#include "lincov_mc/core/gravity.hpp"

namespace lincov_mc::truth {

using core::gravity_accel_i;
using core::gravity_accel_jacobian_r;
using core::gravity_potential;
using core::GravityModel;
using core::kEarthJ2;
using core::kEarthMu;
using core::kEarthRadius;

/// Gravity-gradient torque in the body frame (Eqs. 50, 54; point mass, ref. 17) [N m]:
///   T_gg_b = 3 μ/|r|⁵ (r_b × I_b r_b),  r_b = T(q_b_i) r_i.
/// @param r_i position of the body's centre of mass, inertial [m]
/// @param q_b_i attitude of the body frame with respect to inertial
/// @param inertia_b inertia about the centre of mass, body frame [kg m²]
/// @param mu gravitational parameter [m³/s²]
template <typename T>
Vec3<T> gravity_gradient_torque_b(const Vec3<T>& r_i, const Mat3<T>& T_b_i,
                                  const Eigen::Matrix3d& inertia_b, double mu) {
  using std::sqrt;
  const Vec3<T> r_b = T_b_i * r_i;
  const T r2 = r_i.squaredNorm();
  const T r5 = r2 * r2 * sqrt(r2);
  const Vec3<T> i_r = inertia_b.cast<T>() * r_b;
  return (T(3) * mu / r5) * r_b.cross(i_r);
}

/// gravity_gradient_torque_b() with T_b_i = T(q_b_i) formed here.
template <typename T>
Vec3<T> gravity_gradient_torque_b(const Vec3<T>& r_i, const Quat<T>& q_b_i,
                                  const Eigen::Matrix3d& inertia_b, double mu) {
  return gravity_gradient_torque_b(r_i, Mat3<T>(core::quat_to_dcm(q_b_i)), inertia_b, mu);
}

/// Jacobians of gravity_gradient_torque_b() in error coordinates.
template <typename T>
struct GravityGradientTorqueJacobians {
  Mat3<T> J_torque_r;      ///< ∂T_gg_b/∂r_i [N]
  Mat3<T> J_torque_theta;  ///< ∂T_gg_b/∂δθ_b [N m/rad], q = δq(δθ) ⊗ q̄
};

/// With g = 3μ/r⁵, c = r_b × I r_b, ∂c/∂r_b = [r_b×] I − [(I r_b)×]:
///   J_torque_r     = −(15 μ/r⁷) c r_iᵀ + g (∂c/∂r_b) T_b_i;
///   J_torque_theta = g (∂c/∂r_b) [r_b×]        (r_b = δT(δθ) r̄_b ≈ r̄_b + [r̄_b×] δθ).
template <typename T>
GravityGradientTorqueJacobians<T> gravity_gradient_torque_jacobians(
    const Vec3<T>& r_i, const Quat<T>& q_b_i, const Eigen::Matrix3d& inertia_b, double mu) {
  using std::sqrt;
  const Mat3<T> T_b_i = core::quat_to_dcm(q_b_i);
  const Vec3<T> r_b = T_b_i * r_i;
  const T r2 = r_i.squaredNorm();
  const T r = sqrt(r2);
  const T r5 = r2 * r2 * r;
  const T r7 = r5 * r2;
  const Mat3<T> inertia = inertia_b.cast<T>();
  const Vec3<T> i_r = inertia * r_b;
  const Vec3<T> c = r_b.cross(i_r);
  const T g = T(3) * mu / r5;
  const Mat3<T> J_c_rb = core::cross_matrix(r_b) * inertia - core::cross_matrix(i_r);
  GravityGradientTorqueJacobians<T> J;
  J.J_torque_r = (T(-15) * mu / r7) * (c * r_i.transpose()) + g * J_c_rb * T_b_i;
  J.J_torque_theta = g * J_c_rb * core::cross_matrix(r_b);
  return J;
}

extern template Vec3<double> gravity_gradient_torque_b<double>(const Vec3<double>&,
                                                               const Quat<double>&,
                                                               const Eigen::Matrix3d&, double);
extern template GravityGradientTorqueJacobians<double> gravity_gradient_torque_jacobians<double>(
    const Vec3<double>&, const Quat<double>&, const Eigen::Matrix3d&, double);

}  // namespace lincov_mc::truth
