#pragma once

/// @file
/// Point mass + J2 gravity (Sec. III.A, Eqs. 48, 52; the flight computer's Eqs. 85–87 use the same
/// field): acceleration and its gradient in the inertial frame, Earth's J2 (symmetry) axis along
/// inertial z. Shared physics: truth/ (with the gravity-gradient torque, truth/gravity.hpp) and
/// flight/ both model it. Derivations: docs/models/truth.md.

#include <cmath>

#include "lincov_mc/core/rotation.hpp"

namespace lincov_mc::core {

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

}  // namespace lincov_mc::core
