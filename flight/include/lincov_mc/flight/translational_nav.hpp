#pragma once

/// @file
/// Flight software of the translational 3-DOF rendezvous (docs/models/translational.md):
/// navigation models (CW relative motion, Markov sensor biases, range + focal-plane measurement)
/// and CW guidance (Eq. 111). Includes nothing from truth/.
///
/// Navigation state x̂ (TranslationalNavIndex, all vectors, 9 error states):
///   rel.r, rel.v (chaser relative to object, LVLH) | sensor.range_bias (1) | sensor.angle_bias
///   (2).
/// The filter does NOT model the Δv execution errors (scale factor, misalignment, bias): it
/// inflates P̂ at each burn with their covariance instead (Eqs. 105–106), so P_true ≠ P̂.

#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "lincov_mc/core/cw.hpp"
#include "lincov_mc/core/rotation.hpp"

namespace lincov_mc::flight {

using core::Mat3;
using core::Vec3;
using core::VecX;

/// Offsets of the navigation state's blocks.
struct TranslationalNavIndex {
  static constexpr int kRelR = 0;
  static constexpr int kRelV = 3;
  static constexpr int kRangeBias = 6;
  static constexpr int kAngleBias = 7;
  static constexpr int kSize = 9;
};

/// Constants of the flight computer's models.
struct TranslationalNavParams {
  double mean_motion = 0.0;  ///< n of the object's nominal circular orbit [rad/s]
  double tau_range_bias_s = std::numeric_limits<double>::infinity();  ///< [s]
  double tau_angle_bias_s = std::numeric_limits<double>::infinity();  ///< [s]
};

/// Navigation rate f̂(x̂) (Eq. 12): CW relative motion ẍ = −2nż, ÿ = −n²y, z̈ = 2nẋ + 3n²z,
/// biases ḃ = −b/τ.
template <typename T>
VecX<T> nav_rate(const VecX<T>& xh, const TranslationalNavParams& p) {
  using I = TranslationalNavIndex;
  const double n = p.mean_motion;
  VecX<T> d = VecX<T>::Zero(I::kSize);
  d.template segment<3>(I::kRelR) = xh.template segment<3>(I::kRelV);
  d(I::kRelV + 0) = T(-2.0 * n) * xh(I::kRelV + 2);
  d(I::kRelV + 1) = T(-n * n) * xh(I::kRelR + 1);
  d(I::kRelV + 2) = T(2.0 * n) * xh(I::kRelV + 0) + T(3.0 * n * n) * xh(I::kRelR + 2);
  const double a_r = std::isinf(p.tau_range_bias_s) ? 0.0 : -1.0 / p.tau_range_bias_s;
  const double a_a = std::isinf(p.tau_angle_bias_s) ? 0.0 : -1.0 / p.tau_angle_bias_s;
  d(I::kRangeBias) = T(a_r) * xh(I::kRangeBias);
  d(I::kAngleBias) = T(a_a) * xh(I::kAngleBias);
  d(I::kAngleBias + 1) = T(a_a) * xh(I::kAngleBias + 1);
  return d;
}

/// F̂_x̂ (Eq. 23): blockdiag(CW dynamics matrix, −1/τ_ρ, −1/τ_a, −1/τ_a). 9×9.
Eigen::MatrixXd nav_rate_jacobian(const TranslationalNavParams& p);

/// Exact discrete transition of nav_rate() over dt: blockdiag(Φ_CW(dt), e^(−dt/τ)...). 9×9.
Eigen::MatrixXd nav_transition(const TranslationalNavParams& p, double dt_s);

/// Exact discrete process noise over dt of white relative acceleration of PSD accel_psd on each
/// LVLH axis (core::cw_process_noise) and Markov biases of steady-state σ (σ²(1 − e^(−2dt/τ))).
Eigen::MatrixXd nav_process_noise(const TranslationalNavParams& p, double dt_s,
                                  double accel_psd_m2_per_s3, double sigma_range_bias_m,
                                  double sigma_angle_bias);

/// The flight computer's measurement model ĥ(x̂) (range and focal-plane coordinates):
///   [ |r̂| + b̂_ρ ;  (l_x/l_z, l_y/l_z) + b̂_angle ],  l = T_cam_lvlh (−r̂).
template <typename T>
VecX<T> nav_measurement(const VecX<T>& xh, const Eigen::Matrix3d& T_cam_lvlh) {
  using I = TranslationalNavIndex;
  using std::sqrt;
  const Vec3<T> rho = xh.template segment<3>(I::kRelR);
  const Vec3<T> los = -(T_cam_lvlh.cast<T>() * rho);
  VecX<T> z(3);
  z(0) = sqrt(rho.squaredNorm()) + xh(I::kRangeBias);
  z(1) = los(0) / los(2) + xh(I::kAngleBias);
  z(2) = los(1) / los(2) + xh(I::kAngleBias + 1);
  return z;
}

/// Ĥ_x̂ = ∂ĥ/∂x̂, 3×9.
Eigen::MatrixXd nav_measurement_jacobian(const Eigen::VectorXd& xh,
                                         const Eigen::Matrix3d& T_cam_lvlh);

/// A camera frame whose +z (boresight) is `boresight_lvlh` (any nonzero vector): rows of the
/// returned T_cam_lvlh are the camera axes in LVLH; x_cam ⟂ crosstrack unless the boresight is
/// near crosstrack.
Eigen::Matrix3d camera_frame_from_boresight(const Eigen::Vector3d& boresight_lvlh);

/// The kinds of impulsive maneuver the guidance computes.
enum class TranslationalManeuverKind {
  kCwTarget,  ///< Eq. 111: Δv = Φrv⁻¹(t_f)[r_aim − Φrr(t_f) r̂] − v̂, t_f = t_arrival − t
  kCwMidcourse,   ///< the same, re-targeting the same aim and arrival time
  kNullVelocity,  ///< Δv = −v̂ (arrival: null the relative velocity)
};

/// One guidance law instance.
struct TranslationalGuidance {
  TranslationalManeuverKind kind = TranslationalManeuverKind::kCwTarget;
  Eigen::Vector3d aim_lvlh_m = Eigen::Vector3d::Zero();  ///< r_aim [m]
  double t_arrival_s = 0.0;                              ///< arrival time [s]
};

/// Δĝ(x̂, t) (Eq. 21): the commanded Δv, LVLH [m/s].
template <typename T>
Vec3<T> guidance_dv(const VecX<T>& xh, double t_s, const TranslationalGuidance& g,
                    const TranslationalNavParams& p) {
  using I = TranslationalNavIndex;
  const Vec3<T> r = xh.template segment<3>(I::kRelR);
  const Vec3<T> v = xh.template segment<3>(I::kRelV);
  if (g.kind == TranslationalManeuverKind::kNullVelocity) return Vec3<T>(-v);
  return core::cw_targeting_dv<T>(T(p.mean_motion), T(g.t_arrival_s - t_s), r, v,
                                  Vec3<T>(g.aim_lvlh_m.cast<T>()));
}

/// ΔĜ_x̂ = ∂Δĝ/∂x̂, 3×9: [−Φrv⁻¹Φrr, −I, 0] for CW targeting, [0, −I, 0] for nulling.
Eigen::MatrixXd guidance_dv_jacobian(double t_s, const TranslationalGuidance& g,
                                     const TranslationalNavParams& p);

/// Covariance the filter adds to its velocity block at a burn (Eqs. 105–106, first order):
///   Q = σ_f² Diag(Δv)² + σ_ε² [Δv×][Δv×]ᵀ + (σ_b² + σ_w²) I   (LVLH, m²/s²),
/// for scale-factor σ_f, misalignment σ_ε [rad], bias σ_b and noise σ_w [m/s] (1σ, per axis).
Eigen::Matrix3d burn_execution_covariance(const Eigen::Vector3d& dv_com_lvlh, double sigma_scale,
                                          double sigma_misalign_rad, double sigma_bias_m_per_s,
                                          double sigma_noise_m_per_s);

}  // namespace lincov_mc::flight
