#pragma once

/// @file
/// Rigid-body rotational dynamics (Sec. III.A): Euler's equation (Eqs. 50, 54–55) and the
/// attitude kinematics (Eqs. 49, 53) with their Jacobians in error coordinates (A8's θ and ω rows).
/// Derivations: docs/models/truth.md.

#include <Eigen/LU>  // Matrix3d::inverse
#include <cmath>
#include <lincov_mc/truth/error_models.hpp>

namespace lincov_mc::truth {

/// Euler's equation, body frame (Eqs. 50, 55) [rad/s²]:
///   ω̇_b = I_b⁻¹ [T_b − ω_b × I_b ω_b].
/// @param omega_b angular velocity of the body w.r.t. inertial, body frame [rad/s]
/// @param inertia_b inertia about the centre of mass, body frame [kg m²]
/// @param inertia_inv_b its inverse I_b⁻¹ (constant: callers on a step loop keep it) [1/(kg m²)]
/// @param torque_b total external torque, body frame [N m]
template <typename T>
Vec3<T> euler_rate_b(const Vec3<T>& omega_b, const Eigen::Matrix3d& inertia_b,
                     const Eigen::Matrix3d& inertia_inv_b, const Vec3<T>& torque_b) {
  const Mat3<T> inertia = inertia_b.cast<T>();
  const Vec3<T> rhs = torque_b - omega_b.cross(Vec3<T>(inertia * omega_b));
  return Mat3<T>(inertia_inv_b.cast<T>()) * rhs;
}

/// euler_rate_b() with I_b⁻¹ = inertia_b.inverse() formed here.
template <typename T>
Vec3<T> euler_rate_b(const Vec3<T>& omega_b, const Eigen::Matrix3d& inertia_b,
                     const Vec3<T>& torque_b) {
  return euler_rate_b(omega_b, inertia_b, Eigen::Matrix3d(inertia_b.inverse()), torque_b);
}

/// Jacobians of euler_rate_b().
template <typename T>
struct EulerRateJacobians {
  Mat3<T> J_omegadot_omega;   ///< I⁻¹ {[(I ω)×] − [ω×] I}  (A8) [1/s]
  Mat3<T> J_omegadot_torque;  ///< I⁻¹ [1/(kg m²)]
};

/// ∂(ω × Iω)/∂ω = [ω×] I − [(Iω)×], so ∂ω̇/∂ω = I⁻¹ {[(Iω)×] − [ω×] I}.
template <typename T>
EulerRateJacobians<T> euler_rate_jacobians(const Vec3<T>& omega_b,
                                           const Eigen::Matrix3d& inertia_b) {
  const Mat3<T> inertia = inertia_b.cast<T>();
  const Mat3<T> inv = inertia_b.inverse().cast<T>();
  EulerRateJacobians<T> J;
  J.J_omegadot_omega = inv * (core::cross_matrix(Vec3<T>(inertia * omega_b)) -
                              core::cross_matrix(omega_b) * inertia);
  J.J_omegadot_torque = inv;
  return J;
}

/// Continuous attitude-error kinematics (the linearized Eq. 49, A8's θ row). With
/// q = δq(δθ) ⊗ q̄, q̇ = ½ ω ⊗ q, q̄̇ = ½ ω̄ ⊗ q̄ and ω = ω̄ + δω (body frame):
///   δθ̇ = −[ω̄×] δθ + δω,
/// i.e. J_thetadot_theta = −[ω̄×], J_thetadot_omega = I.
template <typename T>
struct AttitudeErrorRateJacobians {
  Mat3<T> J_thetadot_theta;  ///< −[ω×] [1/s]
  Mat3<T> J_thetadot_omega;  ///< I [-]
};

template <typename T>
AttitudeErrorRateJacobians<T> attitude_error_rate_jacobians(const Vec3<T>& omega_b) {
  return AttitudeErrorRateJacobians<T>{Mat3<T>(-core::cross_matrix(omega_b)),
                                       Mat3<T>(Mat3<T>::Identity())};
}

/// Exact attitude propagation over dt at constant body rate (solution of Eq. 49):
///   q(t + dt) = δq(ω dt) ⊗ q(t)      (Ṫ = −[ω×] T ⇒ T(t + dt) = δT(ω dt) T(t)).
template <typename T>
Quat<T> attitude_step(const Quat<T>& q_b_i, const Vec3<T>& omega_b, double dt) {
  return core::quat_multiply(core::delta_quat(Vec3<T>(omega_b * dt)), q_b_i);
}

/// Jacobians of attitude_step() in error coordinates (input and output q = δq(δθ) ⊗ q̄).
template <typename T>
struct AttitudeStepJacobians {
  Mat3<T> J_theta_theta;  ///< δT(ω dt) = I − [ω×] dt + O(dt²): the STM of J_thetadot_theta
  Mat3<T> J_theta_omega;  ///< dt J(−ω dt) = I dt + O(dt²) [s]
};

/// δq(ω dt) ⊗ δq(δθ) = δq(δT(ω dt) δθ) ⊗ δq(ω dt), and δq((ω + dω) dt) = δq(J(−ω dt) dω dt) ⊗
/// δq(ω dt) (docs/models/truth.md, "Exact misalignment Jacobian").
template <typename T>
AttitudeStepJacobians<T> attitude_step_jacobians(const Vec3<T>& omega_b, double dt) {
  const Vec3<T> phi = omega_b * dt;
  return AttitudeStepJacobians<T>{core::delta_dcm(phi),
                                  Mat3<T>(core::delta_dcm_right_jacobian(Vec3<T>(-phi)) * dt)};
}

extern template Vec3<double> euler_rate_b<double>(const Vec3<double>&, const Eigen::Matrix3d&,
                                                  const Vec3<double>&);
extern template EulerRateJacobians<double> euler_rate_jacobians<double>(const Vec3<double>&,
                                                                        const Eigen::Matrix3d&);
extern template AttitudeErrorRateJacobians<double> attitude_error_rate_jacobians<double>(
    const Vec3<double>&);
extern template Quat<double> attitude_step<double>(const Quat<double>&, const Vec3<double>&,
                                                   double);
extern template AttitudeStepJacobians<double> attitude_step_jacobians<double>(const Vec3<double>&,
                                                                              double);

}  // namespace lincov_mc::truth
