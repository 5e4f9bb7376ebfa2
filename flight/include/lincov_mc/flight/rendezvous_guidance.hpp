#pragma once

/// @file
/// Maneuver targeting of the 6-DOF rendezvous flight software (paper Sec. IV.B,
/// docs/models/flight.md): CW targeting from the navigation state (Eqs. 107–111) and the Δv
/// command sent to the thrusters with compensation of the known actuator errors (Eq. 112),
/// with its partial ΔĜ_x̂ = ∂Δv̂_com/∂δx̂.

#include <Eigen/Core>

#include "lincov_mc/core/cw.hpp"
#include "lincov_mc/core/frames.hpp"
#include "lincov_mc/flight/rendezvous_nav.hpp"

namespace lincov_mc::flight {

/// One CW-targeted maneuver: aim point and arrival time; n is the guidance's fixed mean motion
/// (of the object's nominal orbit), not recomputed from x̂.
struct CwTargeting {
  double mean_motion = 0.0;                              ///< n [rad/s]
  double t_arrival_s = 0.0;                              ///< t_f [s]
  Eigen::Vector3d aim_lvlh_m = Eigen::Vector3d::Zero();  ///< R̂_des^lvlh [m]
};

/// Eq. 111: Δv̂_req^lvlh = Φrv⁻¹[R̂_des − Φrr R̂] − V̂, with R̂, V̂ of Eqs. 108–110 from x̂ (core's
/// LVLH frame, ω_orb = r × v/r²; see docs/conventions.md on Eq. 110's sign) [m/s].
template <typename T>
Vec3<T> cw_required_dv_lvlh(const VecX<T>& xh, double t_s, const CwTargeting& g) {
  using I = NavIndex;
  const core::RelativeStateLvlh<T> rel = core::relative_state_lvlh(
      Vec3<T>(xh.template segment<3>(I::kOr)), Vec3<T>(xh.template segment<3>(I::kOv)),
      Vec3<T>(xh.template segment<3>(I::kCr)), Vec3<T>(xh.template segment<3>(I::kCv)));
  return core::cw_targeting_dv<T>(T(g.mean_motion), T(g.t_arrival_s - t_s), rel.r_lvlh, rel.v_lvlh,
                                  Vec3<T>(g.aim_lvlh_m.cast<T>()));
}

/// Eq. 112 for a required Δv given in inertial axes (also Eq. 116):
/// Δv̂_com^c = δT(−ε̂_Δv)[I − Diag(f̂_Δv)] T(q̂_c_i) Δv_req^i − b̂_Δv [m/s], chaser axes.
template <typename T>
Vec3<T> dv_command_from_inertial(const VecX<T>& xh, const Vec3<T>& dv_req_i) {
  using I = NavIndex;
  const Mat3<T> T_c = core::quat_to_dcm(Quat<T>(xh.template segment<4>(I::kCq)));
  const Vec3<T> s = T_c * dv_req_i;
  const Vec3<T> f = xh.template segment<3>(I::kDvF);
  const Vec3<T> m = s - f.cwiseProduct(s);
  return core::delta_dcm(Vec3<T>(-xh.template segment<3>(I::kDvEps))) * m -
         Vec3<T>(xh.template segment<3>(I::kDvB));
}

/// Δĝ(x̂, t) of a CW-targeted burn (Eqs. 111–112): the Δv command, chaser axes [m/s].
template <typename T>
Vec3<T> cw_dv_command(const VecX<T>& xh, double t_s, const CwTargeting& g) {
  using I = NavIndex;
  const Mat3<T> T_lvlh_i = core::dcm_lvlh_from_inertial(Vec3<T>(xh.template segment<3>(I::kOr)),
                                                        Vec3<T>(xh.template segment<3>(I::kOv)));
  return dv_command_from_inertial<T>(
      xh, Vec3<T>(T_lvlh_i.transpose() * cw_required_dv_lvlh<T>(xh, t_s, g)));
}

/// ∂(R^lvlh, V^lvlh)/∂(r_o, v_o, r_c, v_c) of Eqs. 108–110 (6×12), derived in
/// docs/models/flight.md ("LVLH partials").
Eigen::Matrix<double, 6, 12> relative_state_lvlh_jacobian(const Eigen::Vector3d& r_o,
                                                          const Eigen::Vector3d& v_o,
                                                          const Eigen::Vector3d& r_c,
                                                          const Eigen::Vector3d& v_c);

/// ∂(T_lvlh_iᵀ w)/∂(r_o, v_o) for a fixed LVLH vector w (3×6).
Eigen::Matrix<double, 3, 6> lvlh_to_inertial_jacobian(const Eigen::Vector3d& r_o,
                                                      const Eigen::Vector3d& v_o,
                                                      const Eigen::Vector3d& w_lvlh);

/// ∂Δv̂_com/∂δx̂ of dv_command_from_inertial() for a fixed Δv_req^i: the chaser.q and dv.* columns
/// (3×45).
Eigen::MatrixXd dv_command_jacobian_fixed_request(const Eigen::VectorXd& xh,
                                                  const Eigen::Vector3d& dv_req_i);

/// ∂Δv̂_com/∂Δv_req^i of dv_command_from_inertial() (Eqs. 112, 116):
/// δT(−ε̂_Δv)[I − Diag(f̂_Δv)]T(q̂_c_i) (3×3).
Eigen::Matrix3d dv_command_request_jacobian(const Eigen::VectorXd& xh);

/// ΔĜ_x̂ of cw_dv_command() (3×45).
Eigen::MatrixXd cw_dv_command_jacobian(const Eigen::VectorXd& xh, double t_s, const CwTargeting& g);

}  // namespace lincov_mc::flight
