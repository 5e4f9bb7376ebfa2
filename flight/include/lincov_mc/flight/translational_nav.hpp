#pragma once

/// @file
/// Flight software of the translational 3-DOF rendezvous (docs/models/translational.md):
/// navigation models (two-body + J2 motion of the object and of the chaser relative to it, Markov
/// sensor biases, range + focal-plane measurement) and CW guidance (Eq. 111). Includes nothing
/// from truth/; the gravity field is core's (core/gravity.hpp), as the paper's flight computer
/// models the same field as the truth (Eqs. 85–87).
///
/// Navigation state x̂ (TranslationalNavIndex, all vectors, 15 error states):
///   object.r, object.v (inertial) | rel.r, rel.v (chaser minus object, inertial axes)
///   | sensor.range_bias (1) | sensor.angle_bias (2).
/// The object's state is the paper's (Eq. 82); carrying the relative state directly, not the
/// chaser's, keeps the millimetre relative covariance free of cancellation against the object's
/// hundreds of metres. With the truth's own dynamics the filter's estimate on the reference is the
/// reference truth, as LinCov assumes (Eq. 37 linearizes about x̂̄ = M x̄).
/// The filter does NOT model the Δv execution errors (scale factor, misalignment, bias): it
/// inflates P̂ at each burn with their covariance instead (Eqs. 105–106), so P_true ≠ P̂.

#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "lincov_mc/core/cw.hpp"
#include "lincov_mc/core/flight_modes.hpp"
#include "lincov_mc/core/frames.hpp"
#include "lincov_mc/core/gravity.hpp"
#include "lincov_mc/core/rotation.hpp"

namespace lincov_mc::flight {

using core::Mat3;
using core::Vec3;
using core::VecX;

/// Offsets of the navigation state's blocks.
struct TranslationalNavIndex {
  static constexpr int kObjectR = 0;
  static constexpr int kObjectV = 3;
  static constexpr int kRelR = 6;
  static constexpr int kRelV = 9;
  static constexpr int kRangeBias = 12;
  static constexpr int kAngleBias = 13;
  static constexpr int kSize = 15;
};

/// Constants of the flight computer's models.
struct TranslationalNavParams {
  core::GravityModel gravity;  ///< the flight computer's two-body + J2 field
  double mean_motion = 0.0;    ///< n of the object's nominal circular orbit, for CW guidance
  double tau_range_bias_s = std::numeric_limits<double>::infinity();  ///< [s]
  double tau_angle_bias_s = std::numeric_limits<double>::infinity();  ///< [s]
};

/// Navigation rate f̂(x̂) (Eqs. 12, 85–87): ṙ_o = v_o, v̇_o = g(r_o); Δṙ = Δv,
/// Δv̇ = g(r_o + Δr) − g(r_o); biases ḃ = −b/τ.
template <typename T>
VecX<T> nav_rate(const VecX<T>& xh, const TranslationalNavParams& p) {
  using I = TranslationalNavIndex;
  VecX<T> d = VecX<T>::Zero(I::kSize);
  const Vec3<T> r_o = xh.template segment<3>(I::kObjectR);
  const Vec3<T> g_o = core::gravity_accel_i(r_o, p.gravity);
  d.template segment<3>(I::kObjectR) = xh.template segment<3>(I::kObjectV);
  d.template segment<3>(I::kObjectV) = g_o;
  d.template segment<3>(I::kRelR) = xh.template segment<3>(I::kRelV);
  d.template segment<3>(I::kRelV) =
      core::gravity_accel_i(Vec3<T>(r_o + xh.template segment<3>(I::kRelR)), p.gravity) - g_o;
  const double a_r = std::isinf(p.tau_range_bias_s) ? 0.0 : -1.0 / p.tau_range_bias_s;
  const double a_a = std::isinf(p.tau_angle_bias_s) ? 0.0 : -1.0 / p.tau_angle_bias_s;
  d(I::kRangeBias) = T(a_r) * xh(I::kRangeBias);
  d(I::kAngleBias) = T(a_a) * xh(I::kAngleBias);
  d(I::kAngleBias + 1) = T(a_a) * xh(I::kAngleBias + 1);
  return d;
}

/// F̂_x̂ (Eq. 23), 15×15: with G(r) the gravity gradient,
///   [0 I 0 0; G(r_o) 0 0 0; 0 0 0 I; G(r_c) − G(r_o) 0 G(r_c) 0], r_c = r_o + Δr; −1/τ on biases.
Eigen::MatrixXd nav_rate_jacobian(const Eigen::VectorXd& xh, const TranslationalNavParams& p);

/// The flight computer's discrete propagation over dt: x̂ by one RK4 step of nav_rate() (the
/// integrator the truth uses, so the reference estimate stays the reference truth); the
/// transition Φ̂ = exp(F̂ dt) and the process noise Q̂ = ∫ e^{F̂τ} Ŝ e^{F̂ᵀτ} dτ to third order in
/// dt with F̂ at the step's start (dt ≤ 1 s: |F̂| dt ~ 1e-6, the neglected terms ~1e-12).
struct NavStep {
  Eigen::VectorXd x_hat;
  Eigen::MatrixXd Phi;
  Eigen::MatrixXd Qd;
};
NavStep nav_step(const Eigen::VectorXd& xh, double dt_s, const Eigen::MatrixXd& S_hat,
                 const TranslationalNavParams& p);

/// The chaser's state relative to the object in LVLH, [ρ; ρ̇] (Eqs. 108–109), from x̂.
template <typename T>
Eigen::Matrix<T, 6, 1> nav_relative_lvlh(const VecX<T>& xh) {
  using I = TranslationalNavIndex;
  const Vec3<T> r_o = xh.template segment<3>(I::kObjectR);
  const Vec3<T> v_o = xh.template segment<3>(I::kObjectV);
  const core::RelativeStateLvlh<T> s =
      core::relative_state_lvlh(r_o, v_o, Vec3<T>(r_o + xh.template segment<3>(I::kRelR)),
                                Vec3<T>(v_o + xh.template segment<3>(I::kRelV)));
  Eigen::Matrix<T, 6, 1> rel;
  rel << s.r_lvlh, s.v_lvlh;
  return rel;
}

/// ∂[ρ; ρ̇]/∂x̂, 6×15 (core::relative_state_lvlh_jacobian with r_c = r_o + Δr, v_c = v_o + Δv).
Eigen::MatrixXd nav_relative_lvlh_jacobian(const Eigen::VectorXd& xh);

/// The flight computer's measurement model ĥ(x̂) (range and focal-plane coordinates):
///   [ |ρ̂| + b̂_ρ ;  (l_x/l_z, l_y/l_z) + b̂_angle ],  l = T_cam_lvlh (−ρ̂),  ρ̂ = T_lvlh_i(r̂_o, v̂_o)
///   Δr̂.
template <typename T>
VecX<T> nav_measurement(const VecX<T>& xh, const Eigen::Matrix3d& T_cam_lvlh) {
  using I = TranslationalNavIndex;
  using std::sqrt;
  const Vec3<T> rho = core::dcm_lvlh_from_inertial(xh.template segment<3>(I::kObjectR),
                                                   xh.template segment<3>(I::kObjectV)) *
                      Vec3<T>(xh.template segment<3>(I::kRelR));
  const Vec3<T> los = -(T_cam_lvlh.cast<T>() * rho);
  VecX<T> z(3);
  z(0) = sqrt(rho.squaredNorm()) + xh(I::kRangeBias);
  z(1) = los(0) / los(2) + xh(I::kAngleBias);
  z(2) = los(1) / los(2) + xh(I::kAngleBias + 1);
  return z;
}

/// Ĥ_x̂ = ∂ĥ/∂x̂, 3×15.
Eigen::MatrixXd nav_measurement_jacobian(const Eigen::VectorXd& xh,
                                         const Eigen::Matrix3d& T_cam_lvlh);

/// A camera frame whose +z (boresight) is `boresight_lvlh` (any nonzero vector): rows of the
/// returned T_cam_lvlh are the camera axes in LVLH; x_cam ⟂ crosstrack unless the boresight is
/// near crosstrack.
Eigen::Matrix3d camera_frame_from_boresight(const Eigen::Vector3d& boresight_lvlh);

/// One guidance law instance.
struct TranslationalGuidance {
  core::ManeuverKind kind = core::ManeuverKind::kCwTarget;
  Eigen::Vector3d aim_lvlh_m = Eigen::Vector3d::Zero();  ///< r_aim [m]
  double t_arrival_s = 0.0;                              ///< arrival time [s]
};

/// Δĝ(x̂, t) (Eq. 21): the commanded Δv, LVLH [m/s], from the LVLH relative state of x̂.
template <typename T>
Vec3<T> guidance_dv(const VecX<T>& xh, double t_s, const TranslationalGuidance& g,
                    const TranslationalNavParams& p) {
  const Eigen::Matrix<T, 6, 1> rel = nav_relative_lvlh(xh);
  const Vec3<T> r = rel.template head<3>();
  const Vec3<T> v = rel.template tail<3>();
  if (g.kind == core::ManeuverKind::kNullVelocity) return Vec3<T>(-v);
  return core::cw_targeting_dv<T>(T(p.mean_motion), T(g.t_arrival_s - t_s), r, v,
                                  Vec3<T>(g.aim_lvlh_m.cast<T>()));
}

/// ΔĜ_x̂ = ∂Δĝ/∂x̂, 3×15: [−Φrv⁻¹Φrr, −I] (CW targeting) or [0, −I] (nulling) times
/// nav_relative_lvlh_jacobian().
Eigen::MatrixXd guidance_dv_jacobian(const Eigen::VectorXd& xh, double t_s,
                                     const TranslationalGuidance& g,
                                     const TranslationalNavParams& p);

/// The flight computer's correction at a burn (Eq. 27, d̂): the commanded LVLH Δv rotated to
/// inertial with its own LVLH frame, added to Δv̂. Returns the increment (15 entries).
template <typename T>
VecX<T> nav_burn(const VecX<T>& xh, const Vec3<T>& dv_com_lvlh) {
  using I = TranslationalNavIndex;
  VecX<T> d = VecX<T>::Zero(I::kSize);
  d.template segment<3>(I::kRelV) =
      core::dcm_lvlh_from_inertial(xh.template segment<3>(I::kObjectR),
                                   xh.template segment<3>(I::kObjectV))
          .transpose() *
      dv_com_lvlh;
  return d;
}

/// D̂_x̂ = ∂d̂/∂x̂ (15×15, the frame's rotation with the object's state) and D̂_Δu = ∂d̂/∂Δû
/// (15×3, T_lvlh_iᵀ on the rel.v rows) of nav_burn().
struct NavBurnJacobians {
  Eigen::MatrixXd D_hat_xhat;
  Eigen::MatrixXd D_hat_du;
};
NavBurnJacobians nav_burn_jacobians(const Eigen::VectorXd& xh, const Eigen::Vector3d& dv_com_lvlh);

/// Covariance the filter adds to its velocity block at a burn (Eqs. 105–106, first order):
///   Q = σ_f² Diag(Δv)² + σ_ε² [Δv×][Δv×]ᵀ + (σ_b² + σ_w²) I   (LVLH, m²/s²),
/// for scale-factor σ_f, misalignment σ_ε [rad], bias σ_b and noise σ_w [m/s] (1σ, per axis).
Eigen::Matrix3d burn_execution_covariance(const Eigen::Vector3d& dv_com_lvlh, double sigma_scale,
                                          double sigma_misalign_rad, double sigma_bias_m_per_s,
                                          double sigma_noise_m_per_s);

}  // namespace lincov_mc::flight
