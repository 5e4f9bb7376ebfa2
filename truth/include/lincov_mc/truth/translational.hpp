#pragma once

/// @file
/// Truth models of the translational 3-DOF rendezvous (docs/models/translational.md): two vehicles
/// (object, chaser) in near-circular LEO, translation only.
///
/// Truth state x (all vector blocks, value = error coordinates), TranslationalTruthIndex:
///   object.r, object.v (inertial) | chaser.r, chaser.v | dv.scale, dv.misalign, dv.bias (Eq. 69)
///   | sensor.range_bias (1) | sensor.angle_bias (2)                                  → 24 states.
///
/// Dynamics (Eq. 2), TranslationalDynamics:
/// - kTwoBodyJ2: both vehicles inertial, ṙ = v, v̇ = g(r) (point mass + J2, gravity.hpp); the
///   chaser blocks are inertial.
/// - kCw (for exact tests): the object as above, but the chaser blocks hold the chaser's state
///   relative to the object in LVLH, propagated by the CW equations (cw.hpp) with mean motion n.
/// Parameters: first-order Markov ṗ = −p/τ (+ white noise), τ = ∞ a random constant (Eq. 56).
///
/// Every function is templated on the scalar (double and ceres::Jet); the hand-written Jacobians
/// are checked against autodiff in tests/truth/translational_test.cpp.

#include <Eigen/Core>
#include <cmath>

#include "lincov_mc/core/cw.hpp"
#include "lincov_mc/core/frames.hpp"
#include "lincov_mc/core/rotation.hpp"
#include "lincov_mc/truth/error_models.hpp"
#include "lincov_mc/truth/gravity.hpp"
#include "lincov_mc/truth/markov.hpp"

namespace lincov_mc::truth {

/// Offsets of the truth state's blocks (value and error coordinates coincide: all vectors).
struct TranslationalTruthIndex {
  static constexpr int kObjectR = 0;
  static constexpr int kObjectV = 3;
  static constexpr int kChaserR = 6;
  static constexpr int kChaserV = 9;
  static constexpr int kDvScale = 12;
  static constexpr int kDvMisalign = 15;
  static constexpr int kDvBias = 18;
  static constexpr int kRangeBias = 21;
  static constexpr int kAngleBias = 22;
  static constexpr int kSize = 24;
};

/// Which truth dynamics the vehicles follow (file comment).
enum class TranslationalDynamics { kTwoBodyJ2, kCw };

/// Constants of the translational truth model.
struct TranslationalTruthParams {
  TranslationalDynamics dynamics = TranslationalDynamics::kTwoBodyJ2;
  GravityModel gravity;                       ///< two-body + J2 constants
  double mean_motion = 0.0;                   ///< n for kCw [rad/s]
  double tau_dv_s = kRandomConstant;          ///< Δv execution parameters' time constant [s]
  double tau_range_bias_s = kRandomConstant;  ///< [s]
  double tau_angle_bias_s = kRandomConstant;  ///< [s]
};

template <typename T>
using Vec6 = Eigen::Matrix<T, 6, 1>;

/// Deterministic truth rate ẋ = f(x) (Eq. 2, noise excluded), 24 entries.
template <typename T>
VecX<T> translational_truth_rate(const VecX<T>& x, const TranslationalTruthParams& p) {
  using I = TranslationalTruthIndex;
  VecX<T> xd = VecX<T>::Zero(I::kSize);
  const Vec3<T> r_o = x.template segment<3>(I::kObjectR);
  xd.template segment<3>(I::kObjectR) = x.template segment<3>(I::kObjectV);
  xd.template segment<3>(I::kObjectV) = gravity_accel_i(r_o, p.gravity);
  xd.template segment<3>(I::kChaserR) = x.template segment<3>(I::kChaserV);
  if (p.dynamics == TranslationalDynamics::kTwoBodyJ2) {
    const Vec3<T> r_c = x.template segment<3>(I::kChaserR);
    xd.template segment<3>(I::kChaserV) = gravity_accel_i(r_c, p.gravity);
  } else {
    // ẍ = −2n ż, ÿ = −n² y, z̈ = 2n ẋ + 3n² z (cw.hpp).
    const double n = p.mean_motion;
    xd(I::kChaserV + 0) = T(-2.0 * n) * x(I::kChaserV + 2);
    xd(I::kChaserV + 1) = T(-n * n) * x(I::kChaserR + 1);
    xd(I::kChaserV + 2) = T(2.0 * n) * x(I::kChaserV + 0) + T(3.0 * n * n) * x(I::kChaserR + 2);
  }
  for (int i = 0; i < 9; ++i) xd(I::kDvScale + i) = markov_rate(x(I::kDvScale + i), p.tau_dv_s);
  xd(I::kRangeBias) = markov_rate(x(I::kRangeBias), p.tau_range_bias_s);
  for (int i = 0; i < 2; ++i) {
    xd(I::kAngleBias + i) = markov_rate(x(I::kAngleBias + i), p.tau_angle_bias_s);
  }
  return xd;
}

/// F_x = ∂f/∂x (Eq. 22), hand-written: gravity gradients on the vehicle blocks (Eq. A8-like),
/// the CW dynamics matrix for kCw, −1/τ on the parameters. 24×24.
Eigen::MatrixXd translational_truth_rate_jacobian(const Eigen::VectorXd& x,
                                                  const TranslationalTruthParams& p);

/// The chaser's state relative to the object in LVLH, [r_lvlh; v_lvlh] (Eqs. 108–109):
/// relative_state_lvlh() of the inertial blocks (kTwoBodyJ2), the chaser blocks (kCw).
template <typename T>
Vec6<T> truth_relative_lvlh(const VecX<T>& x, const TranslationalTruthParams& p) {
  using I = TranslationalTruthIndex;
  Vec6<T> rel;
  if (p.dynamics == TranslationalDynamics::kCw) {
    rel = x.template segment<6>(I::kChaserR);
    return rel;
  }
  const core::RelativeStateLvlh<T> s = core::relative_state_lvlh(
      x.template segment<3>(I::kObjectR), x.template segment<3>(I::kObjectV),
      x.template segment<3>(I::kChaserR), x.template segment<3>(I::kChaserV));
  rel << s.r_lvlh, s.v_lvlh;
  return rel;
}

/// ∂[r_lvlh; v_lvlh]/∂x, 6×24, hand-written (derivation in docs/models/translational.md: the
/// partials of the LVLH axes with respect to the object's r and v, and of ω_orb = r×v/|r|²).
Eigen::MatrixXd truth_relative_lvlh_jacobian(const Eigen::VectorXd& x,
                                             const TranslationalTruthParams& p);

/// Range and focal-plane measurement (Eq. 6, noise excluded), 3 entries:
///   z = [ |ρ| + b_ρ ;  (l_x/l_z, l_y/l_z) + b_angle ],  l = T_cam_lvlh (−ρ),
/// ρ = r_lvlh the chaser's position relative to the object, l the line of sight from the chaser
/// to the object in a camera frame whose +z (boresight) is the reference line of sight.
/// @pre l_z ≠ 0 and ρ ≠ 0.
template <typename T>
VecX<T> translational_measurement(const VecX<T>& x, const Eigen::Matrix3d& T_cam_lvlh,
                                  const TranslationalTruthParams& p) {
  using I = TranslationalTruthIndex;
  using std::sqrt;
  const Vec6<T> rel = truth_relative_lvlh(x, p);
  const Vec3<T> rho = rel.template head<3>();
  const Vec3<T> los = -(T_cam_lvlh.cast<T>() * rho);
  VecX<T> z(3);
  z(0) = sqrt(rho.squaredNorm()) + x(I::kRangeBias);
  z(1) = los(0) / los(2) + x(I::kAngleBias);
  z(2) = los(1) / los(2) + x(I::kAngleBias + 1);
  return z;
}

/// H_x = ∂h/∂x, 3×24, hand-written (chain rule through truth_relative_lvlh_jacobian()).
Eigen::MatrixXd translational_measurement_jacobian(const Eigen::VectorXd& x,
                                                   const Eigen::Matrix3d& T_cam_lvlh,
                                                   const TranslationalTruthParams& p);

/// Applied Δv in LVLH (Eq. 71 without attitude): Δv_app = δT(ε){[I + Diag f] Δv_com + b + w}.
template <typename T>
Vec3<T> translational_applied_dv(const VecX<T>& x, const Vec3<T>& dv_com_lvlh,
                                 const Vec3<T>& w_lvlh) {
  using I = TranslationalTruthIndex;
  const Vec3<T> f = x.template segment<3>(I::kDvScale);
  const Vec3<T> eps = x.template segment<3>(I::kDvMisalign);
  const Vec3<T> b = x.template segment<3>(I::kDvBias);
  return scale_misalign(dv_com_lvlh, f, eps, Vec3<T>(b + w_lvlh));
}

/// The impulsive correction d(x, Δu) of Eq. 10 (x⁺ = x + d), 24 entries: the applied Δv added
/// to the chaser's velocity, rotated to inertial with the object's LVLH frame at the burn
/// (kTwoBodyJ2), or added to the LVLH relative velocity (kCw).
template <typename T>
VecX<T> translational_burn(const VecX<T>& x, const Vec3<T>& dv_com_lvlh, const Vec3<T>& w_lvlh,
                           const TranslationalTruthParams& p) {
  using I = TranslationalTruthIndex;
  VecX<T> d = VecX<T>::Zero(I::kSize);
  const Vec3<T> dv_app = translational_applied_dv(x, dv_com_lvlh, w_lvlh);
  if (p.dynamics == TranslationalDynamics::kCw) {
    d.template segment<3>(I::kChaserV) = dv_app;
  } else {
    const Mat3<T> T_lvlh_i = core::dcm_lvlh_from_inertial(x.template segment<3>(I::kObjectR),
                                                          x.template segment<3>(I::kObjectV));
    d.template segment<3>(I::kChaserV) = T_lvlh_i.transpose() * dv_app;
  }
  return d;
}

/// Hand-written Jacobians of the burn at (x, Δv_com) with w = 0 (Eqs. 26, 71).
struct TranslationalBurnJacobians {
  Eigen::MatrixXd D_x;        ///< ∂d/∂x, 24×24
  Eigen::MatrixXd D_du;       ///< ∂d/∂Δv_com, 24×3
  Eigen::MatrixXd D_w;        ///< ∂d/∂w, 24×3
  Eigen::MatrixXd dv_app_x;   ///< ∂Δv_app/∂x, 3×24
  Eigen::Matrix3d dv_app_du;  ///< ∂Δv_app/∂Δv_com
  Eigen::Matrix3d dv_app_w;   ///< ∂Δv_app/∂w
};
TranslationalBurnJacobians translational_burn_jacobians(const Eigen::VectorXd& x,
                                                        const Eigen::Vector3d& dv_com_lvlh,
                                                        const TranslationalTruthParams& p);

using core::lvlh_axes_jacobians;
using core::LvlhAxesJacobians;

}  // namespace lincov_mc::truth
