#pragma once

/// @file
/// Exponential atmosphere with the uncertain parameters p_atm = (b_hs, b_ρ0) of Sec. III.A:
///
///   ρ(h) = ρ̄0 (1 + b_ρ0) exp(−(h − h0) / (h̄s (1 + b_hs))),   h = |r_i| − R_e,
///
/// b_ρ0 and b_hs are relative (fractional) errors of the reference density and of the scale
/// height. The Earth is a sphere of radius R_e for the altitude (an oblate Earth moves h by up to
/// 21 km; the bias b_ρ0 covers such a modelling error far better than it would be resolved here).

#include <cmath>
#include <lincov_mc/core/gravity.hpp>
#include <lincov_mc/truth/error_models.hpp>

namespace lincov_mc::truth {

/// Nominal exponential atmosphere. Defaults: a 400 km reference (ρ ≈ 3e-12 kg/m³, H ≈ 60 km;
/// moderate solar activity), for altitudes 300–800 km.
struct AtmosphereModel {
  double rho0 = 3.0e-12;                     ///< reference density ρ̄0 at h0 [kg/m³]
  double h0 = 400.0e3;                       ///< reference altitude [m]
  double scale_height = 60.0e3;              ///< nominal scale height h̄s [m]
  double earth_radius = core::kEarthRadius;  ///< spherical-Earth radius R_e [m]
  /// Earth's rotation rate about inertial z; the atmosphere co-rotates with the Earth [rad/s].
  double earth_rate = 7.2921150e-5;
};

/// p_atm = (b_hs, b_ρ0) (Sec. III.A), both relative [-].
template <typename T>
struct AtmosphereParams {
  static constexpr int kSize = 2;
  static constexpr int kBhs = 0;
  static constexpr int kBrho0 = 1;
  T b_hs = T(0);    ///< relative scale-height error [-]
  T b_rho0 = T(0);  ///< relative reference-density error [-]

  template <typename Derived>
  static AtmosphereParams from_vector(const Eigen::MatrixBase<Derived>& p) {
    AtmosphereParams a;
    a.b_hs = p(kBhs);
    a.b_rho0 = p(kBrho0);
    return a;
  }
};

/// Density at position r_i [kg/m³].
template <typename T>
T atmosphere_density(const Vec3<T>& r_i, const AtmosphereParams<T>& p, const AtmosphereModel& m) {
  using std::exp;
  using std::sqrt;
  const T h = sqrt(r_i.squaredNorm()) - m.earth_radius;
  const T hs = m.scale_height * (T(1) + p.b_hs);
  return m.rho0 * (T(1) + p.b_rho0) * exp(-(h - m.h0) / hs);
}

/// Jacobians of atmosphere_density().
template <typename T>
struct AtmosphereJacobians {
  Eigen::Matrix<T, 1, 3> J_rho_r;     ///< ∂ρ/∂r_i = −ρ/h_s r̂ᵀ [kg/m⁴]
  Eigen::Matrix<T, 1, 2> J_rho_patm;  ///< (∂ρ/∂b_hs, ∂ρ/∂b_ρ0) [kg/m³]
};

/// With h_s = h̄s (1 + b_hs):
///   ∂ρ/∂r = −(ρ/h_s) r̂ᵀ;  ∂ρ/∂b_hs = ρ (h − h0) / (h̄s (1 + b_hs)²);  ∂ρ/∂b_ρ0 = ρ/(1 + b_ρ0).
template <typename T>
AtmosphereJacobians<T> atmosphere_density_jacobians(const Vec3<T>& r_i,
                                                    const AtmosphereParams<T>& p,
                                                    const AtmosphereModel& m) {
  using std::exp;
  using std::sqrt;
  const T r = sqrt(r_i.squaredNorm());
  const T h = r - m.earth_radius;
  const T hs = m.scale_height * (T(1) + p.b_hs);
  const T rho = atmosphere_density(r_i, p, m);
  AtmosphereJacobians<T> J;
  J.J_rho_r = (-rho / (hs * r)) * r_i.transpose();
  J.J_rho_patm(0, AtmosphereParams<T>::kBhs) = rho * (h - m.h0) / (hs * (T(1) + p.b_hs));
  J.J_rho_patm(0, AtmosphereParams<T>::kBrho0) = m.rho0 * exp(-(h - m.h0) / hs);  // ρ/(1 + b_ρ0)
  return J;
}

extern template double atmosphere_density<double>(const Vec3<double>&,
                                                  const AtmosphereParams<double>&,
                                                  const AtmosphereModel&);
extern template AtmosphereJacobians<double> atmosphere_density_jacobians<double>(
    const Vec3<double>&, const AtmosphereParams<double>&, const AtmosphereModel&);

}  // namespace lincov_mc::truth
