#pragma once

/// @file
/// Gravity (Sec. III.A, Eqs. 48, 52): point mass + J2 acceleration in the inertial frame, with
/// Earth's J2 (symmetry) axis along inertial z, and the point-mass gravity-gradient torque
/// (Eqs. 50, 54). Random higher-order accelerations w_g (Eq. 59) are added by the caller.
/// Derivations: docs/models/truth.md.

#include <cmath>
#include <lincov_mc/truth/error_models.hpp>

namespace lincov_mc::truth {

/// Earth's gravitational parameter (EGM96/WGS-84) [m³/s²].
inline constexpr double kEarthMu = 3.986004418e14;
/// Earth's equatorial radius (WGS-84) [m].
inline constexpr double kEarthRadius = 6378137.0;
/// Earth's unnormalized J2 (EGM96) [-].
inline constexpr double kEarthJ2 = 1.08262668e-3;

/// Constants of the point-mass + J2 model. Set j2 = 0 for point mass alone.
struct GravityModel {
  double mu = kEarthMu;          ///< gravitational parameter [m³/s²]
  double radius = kEarthRadius;  ///< reference (equatorial) radius R_e [m]
  double j2 = kEarthJ2;          ///< second zonal harmonic [-]
};

/// Gravitational potential (positive convention, a = ∇U):
///   U = μ/r − (μ J2 R_e² / 2) (3 z²/r⁵ − 1/r³),  r = |r_i|, z = r_i(2).  [m²/s²]
/// Used by the tests as the independent witness of gravity_accel_i().
/// @pre |r_i| > 0.
template <typename T>
T gravity_potential(const Vec3<T>& r_i, const GravityModel& g) {
  using std::sqrt;
  const T r2 = r_i.squaredNorm();
  const T r = sqrt(r2);
  const T r3 = r2 * r;
  const T z = r_i(2);
  return g.mu / r -
         0.5 * g.mu * g.j2 * g.radius * g.radius * (T(3) * z * z / (r3 * r2) - T(1) / r3);
}

/// Point mass + J2 acceleration (Eqs. 48, 52, F_grav/m) [m/s²]:
///   a = −μ r/|r|³ + k [r⁻⁵ D r − 5 z² r⁻⁷ r],  D = Diag(1, 1, 3),  k = −(3/2) μ J2 R_e²,
/// i.e. the familiar a_J2 = k/r⁵ (x(1 − 5z²/r²), y(1 − 5z²/r²), z(3 − 5z²/r²)).
/// @param r_i position in the inertial frame [m]
/// @pre |r_i| > 0.
template <typename T>
Vec3<T> gravity_accel_i(const Vec3<T>& r_i, const GravityModel& g) {
  using std::sqrt;
  const T r2 = r_i.squaredNorm();
  const T r = sqrt(r2);
  const T r3 = r2 * r;
  const T r5 = r3 * r2;
  const T z = r_i(2);
  const double k = -1.5 * g.mu * g.j2 * g.radius * g.radius;
  Vec3<T> d_r = r_i;  // D r
  d_r(2) *= T(3);
  return (-g.mu / r3) * r_i + T(k) * (d_r / r5 - (T(5) * z * z / (r5 * r2)) * r_i);
}

/// Gravity gradient J_accel_r = ∂a/∂r_i (Eq. 48 and A8, m⁻¹ ∂F_grav/∂r) [1/s²], written out:
///   point mass: −μ/r³ (I − 3 r̂ r̂ᵀ);
///   J2: k [r⁻⁵ D − 5 r⁻⁷ (D r) rᵀ − 5 z² r⁻⁷ I − 10 z r⁻⁷ r e_zᵀ + 35 z² r⁻⁹ r rᵀ].
/// Symmetric, and traceless (both potentials are harmonic outside the Earth).
template <typename T>
Mat3<T> gravity_accel_jacobian_r(const Vec3<T>& r_i, const GravityModel& g) {
  using std::sqrt;
  const T r2 = r_i.squaredNorm();
  const T r = sqrt(r2);
  const T r3 = r2 * r;
  const T r5 = r3 * r2;
  const T r7 = r5 * r2;
  const T r9 = r7 * r2;
  const T z = r_i(2);
  const double k = -1.5 * g.mu * g.j2 * g.radius * g.radius;
  const Mat3<T> eye = Mat3<T>::Identity();
  const Mat3<T> rrt = r_i * r_i.transpose();
  Mat3<T> d = eye;
  d(2, 2) = T(3);
  Vec3<T> d_r = r_i;
  d_r(2) *= T(3);
  Vec3<T> e_z = Vec3<T>::Zero();
  e_z(2) = T(1);
  const Mat3<T> J_pm = (-g.mu / r3) * (eye - (T(3) / r2) * rrt);
  const Mat3<T> J_j2 = d / r5 - (T(5) / r7) * (d_r * r_i.transpose()) - (T(5) * z * z / r7) * eye -
                       (T(10) * z / r7) * (r_i * e_z.transpose()) + (T(35) * z * z / r9) * rrt;
  return J_pm + T(k) * J_j2;
}

/// Gravity-gradient torque in the body frame (Eqs. 50, 54; point mass, ref. 17) [N m]:
///   T_gg_b = 3 μ/|r|⁵ (r_b × I_b r_b),  r_b = T(q_b_i) r_i.
/// @param r_i position of the body's centre of mass, inertial [m]
/// @param q_b_i attitude of the body frame with respect to inertial
/// @param inertia_b inertia about the centre of mass, body frame [kg m²]
/// @param mu gravitational parameter [m³/s²]
template <typename T>
Vec3<T> gravity_gradient_torque_b(const Vec3<T>& r_i, const Quat<T>& q_b_i,
                                  const Eigen::Matrix3d& inertia_b, double mu) {
  using std::sqrt;
  const Vec3<T> r_b = core::quat_to_dcm(q_b_i) * r_i;
  const T r2 = r_i.squaredNorm();
  const T r5 = r2 * r2 * sqrt(r2);
  const Vec3<T> i_r = inertia_b.cast<T>() * r_b;
  return (T(3) * mu / r5) * r_b.cross(i_r);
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

extern template double gravity_potential<double>(const Vec3<double>&, const GravityModel&);
extern template Vec3<double> gravity_accel_i<double>(const Vec3<double>&, const GravityModel&);
extern template Mat3<double> gravity_accel_jacobian_r<double>(const Vec3<double>&,
                                                              const GravityModel&);
extern template Vec3<double> gravity_gradient_torque_b<double>(const Vec3<double>&,
                                                               const Quat<double>&,
                                                               const Eigen::Matrix3d&, double);
extern template GravityGradientTorqueJacobians<double> gravity_gradient_torque_jacobians<double>(
    const Vec3<double>&, const Quat<double>&, const Eigen::Matrix3d&, double);

}  // namespace lincov_mc::truth
