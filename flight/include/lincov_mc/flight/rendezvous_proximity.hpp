#pragma once

/// @file
/// Proximity translation control of the 6-DOF rendezvous flight software (paper Sec. IV.B,
/// Eqs. 113–116; docs/models/flight.md, "Proximity translation control"): a PD law on the
/// chaser's inertial position and velocity that tracks a desired trajectory of the chaser's attach
/// point relative to a docking port on the object, and the Δv command of Eq. 116 (Eq. 112's
/// compensation, dv_command_from_inertial()), with its partial ΔĜ_x̂ = ∂Δv̂_com/∂δx̂.
///
/// Sign of Eq. 113: the law is implemented as printed, Δv_req = K_r(r̂_c − r̂_des) +
/// K_v(v̂_c − v̂_des), and the Δv is *added* to the chaser's velocity (Eqs. 103–104). A stabilising
/// law therefore has NEGATIVE definite K_r and K_v (as K̂_ω of Eq. 117 in rendezvous_control.hpp);
/// proximity_pd_gains() returns such gains.

#include <Eigen/Core>
#include <utility>

#include "lincov_mc/flight/rendezvous_guidance.hpp"
#include "lincov_mc/flight/rendezvous_nav.hpp"

namespace lincov_mc::flight {

/// Geometry and gains of the proximity controller (constant over a proximity phase).
struct ProximityControlParams {
  /// K_r (Eq. 113), inertial axes [1/s]: negative definite for a stabilising law (file comment).
  Eigen::Matrix3d k_r = Eigen::Matrix3d::Zero();
  /// K_v (Eq. 113), inertial axes [-]: negative definite, −I < K_v ≤ 0 for an impulsive law.
  Eigen::Matrix3d k_v = Eigen::Matrix3d::Zero();
  Eigen::Vector3d r_dock_o = Eigen::Vector3d::Zero();    ///< R̂_dock^o, docking port [m]
  Eigen::Matrix3d T_o_d = Eigen::Matrix3d::Identity();   ///< T(q̄_o^d): docking → object axes
  Eigen::Vector3d r_attach_c = Eigen::Vector3d::Zero();  ///< R̂_attach^c, chaser attach point [m]
  /// true: the commanded attitude and rate are those of attitude matching, q̂_com = q̂_des^o ⊗ q̂_o
  /// and ω̂_com^c = T(q̂_des^o)ω̂_o (Eqs. 120, 122), so they depend on x̂; false: q_com_i and
  /// w_com_c below are given inputs (e.g. from a separate attitude planner), constant in x̂.
  bool attitude_from_object = true;
  Quat<double> q_des_o = Quat<double>(0, 0, 0, 1);    ///< q̂_des^o (Eq. 120)
  Quat<double> q_com_i = Quat<double>(0, 0, 0, 1);    ///< q_com_i when !attitude_from_object
  Eigen::Vector3d w_com_c = Eigen::Vector3d::Zero();  ///< ω_com^c when !attitude_from_object
};

/// One point of the desired relative trajectory, docking-frame axes (Eqs. 114–115).
struct ProximityTrajectoryPoint {
  Eigen::Vector3d r_des_d = Eigen::Vector3d::Zero();  ///< R_des^d(t) [m]
  Eigen::Vector3d v_des_d = Eigen::Vector3d::Zero();  ///< V_des^d(t) = dR_des^d/dt [m/s]
};

/// Scalar gains of proximity_pd_gains().
struct ProximityGains {
  double k_r = 0.0;  ///< [1/s]
  double k_v = 0.0;  ///< [-]
};

/// Diagonal gains K_r = k_r I, K_v = k_v I of Eq. 113 for impulses every dt that place the poles
/// of the sampled error loop (a double integrator between impulses) at z = exp(s dt),
/// s² + 2ζω_n s + ω_n² = 0: K_v = e^{−2ζω_n dt} − 1, K_r = (z₁ + z₂ − 1 − e^{−2ζω_n dt})/dt
/// (docs/models/flight.md). Both come out negative. @pre omega_n > 0, zeta > 0, dt > 0.
ProximityGains proximity_pd_gains(double omega_n, double zeta, double dt);

/// Commanded chaser attitude q̂_com_i (Eq. 120, or the given one) and rate ω̂_com^c (Eq. 122).
template <typename T>
std::pair<Quat<T>, Vec3<T>> proximity_commanded_attitude(const VecX<T>& xh,
                                                         const ProximityControlParams& c) {
  using I = NavIndex;
  if (!c.attitude_from_object) {
    return {Quat<T>(c.q_com_i.cast<T>()), Vec3<T>(c.w_com_c.cast<T>())};
  }
  return {
      core::quat_multiply(Quat<T>(c.q_des_o.cast<T>()), Quat<T>(xh.template segment<4>(I::kOq))),
      Vec3<T>(core::quat_to_dcm(Quat<T>(c.q_des_o.cast<T>())) *
              Vec3<T>(xh.template segment<3>(I::kOw)))};
}

/// Desired chaser position and velocity, inertial (Eqs. 114–115):
/// r̂_des = r̂_o + T_oᵀ[R_dock + T_od R_des] − T_comᵀR_attach,
/// v̂_des = v̂_o + T_oᵀ{T_od V_des + ω̂_o × [R_dock + T_od R_des]} − T_comᵀ(ω̂_com × R_attach).
template <typename T>
std::pair<Vec3<T>, Vec3<T>> proximity_desired_state(const VecX<T>& xh,
                                                    const ProximityTrajectoryPoint& d,
                                                    const ProximityControlParams& c) {
  using I = NavIndex;
  const Mat3<T> T_o = core::quat_to_dcm(Quat<T>(xh.template segment<4>(I::kOq)));
  const auto [q_com, w_com] = proximity_commanded_attitude<T>(xh, c);
  const Mat3<T> T_com = core::quat_to_dcm(q_com);
  const Vec3<T> rho_o = (c.r_dock_o + c.T_o_d * d.r_des_d).cast<T>();
  const Vec3<T> R_att = c.r_attach_c.cast<T>();
  const Vec3<T> u_o = Vec3<T>((c.T_o_d * d.v_des_d).cast<T>()) +
                      Vec3<T>(xh.template segment<3>(I::kOw)).cross(rho_o);
  const Vec3<T> r_des =
      Vec3<T>(xh.template segment<3>(I::kOr)) + T_o.transpose() * rho_o - T_com.transpose() * R_att;
  const Vec3<T> v_des = Vec3<T>(xh.template segment<3>(I::kOv)) + T_o.transpose() * u_o -
                        T_com.transpose() * w_com.cross(R_att);
  return {r_des, v_des};
}

/// Eq. 113: Δv̂_req^i = K_r(r̂_c − r̂_des) + K_v(v̂_c − v̂_des), inertial [m/s].
template <typename T>
Vec3<T> proximity_required_dv(const VecX<T>& xh, const ProximityTrajectoryPoint& d,
                              const ProximityControlParams& c) {
  using I = NavIndex;
  const auto [r_des, v_des] = proximity_desired_state<T>(xh, d, c);
  return Vec3<T>(c.k_r.cast<T>() * (Vec3<T>(xh.template segment<3>(I::kCr)) - r_des) +
                 c.k_v.cast<T>() * (Vec3<T>(xh.template segment<3>(I::kCv)) - v_des));
}

/// Δĝ(x̂, t) of the proximity controller (Eqs. 113–116): the Δv command, chaser axes [m/s].
template <typename T>
Vec3<T> proximity_dv_command(const VecX<T>& xh, const ProximityTrajectoryPoint& d,
                             const ProximityControlParams& c) {
  return dv_command_from_inertial<T>(xh, proximity_required_dv<T>(xh, d, c));
}

/// ΔĜ_x̂ of proximity_dv_command() (3×45), derived in docs/models/flight.md.
Eigen::MatrixXd proximity_dv_command_jacobian(const Eigen::VectorXd& xh,
                                              const ProximityTrajectoryPoint& d,
                                              const ProximityControlParams& c);

}  // namespace lincov_mc::flight
