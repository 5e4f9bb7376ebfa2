#pragma once

/// @file
/// Attitude control and pointing of the 6-DOF rendezvous flight software (paper Sec. IV.C,
/// docs/models/flight.md): the PD torque command (Eq. 117) with camera pointing beyond the switch
/// range (Eqs. 118–119) and attitude matching inside it (Eqs. 120–122), and its partials
/// Ĝ_x̂ = ∂T̂_com/∂δx̂ and Ĝ_ỹ = ∂T̂_com/∂ω̃ (the torque also uses the compensated gyro rate).

#include <Eigen/Core>

#include "lincov_mc/flight/rendezvous_nav.hpp"

namespace lincov_mc::flight {

/// Gains and geometry of the attitude controller.
struct AttitudeControlParams {
  /// K̂_θ (Eq. 117) [N m/rad]: positive definite (turns the chaser toward the command).
  Eigen::Matrix3d k_theta = Eigen::Matrix3d::Identity();
  /// K̂_ω (Eq. 117) [N m s/rad]: Eq. 117 adds K̂_ω(ω̂_c − ω̂_com), so a damping gain is NEGATIVE
  /// definite (e.g. −2ζω_n Î_c).
  Eigen::Matrix3d k_omega = -Eigen::Matrix3d::Identity();
  double switch_range_m = 100.0;  ///< pointing beyond, attitude matching inside [m]
  /// Camera boresight in chaser axes (Eq. 118's R̂_optrk^c/|R̂_optrk^c|, read as the boresight).
  Eigen::Vector3d boresight_c = Eigen::Vector3d::UnitZ();
  Quat<double> q_des_o = Quat<double>(0, 0, 0, 1);  ///< q̂_des^o: chaser w.r.t. object (Eq. 120)
};

/// Commanded attitude error and rate (Eqs. 118–122), chaser axes.
template <typename T>
struct AttitudeCommand {
  Vec3<T> dtheta;  ///< Δθ̂_com^c [rad]
  Vec3<T> omega;   ///< ω̂_com^c [rad/s]
  bool pointing;   ///< true: camera pointing (range > switch), false: attitude matching
};

/// Eqs. 118–122 from the navigation state.
template <typename T>
AttitudeCommand<T> attitude_command(const VecX<T>& xh, const AttitudeControlParams& c) {
  using I = NavIndex;
  using std::sqrt;
  const Vec3<T> rho = Vec3<T>(xh.template segment<3>(I::kOr)) - xh.template segment<3>(I::kCr);
  const Vec3<T> rho_dot = Vec3<T>(xh.template segment<3>(I::kOv)) - xh.template segment<3>(I::kCv);
  const T range2 = rho.squaredNorm();
  AttitudeCommand<T> out;
  out.pointing = range2 > T(c.switch_range_m * c.switch_range_m);
  if (out.pointing) {
    const Mat3<T> T_c = core::quat_to_dcm(Quat<T>(xh.template segment<4>(I::kCq)));
    const Vec3<T> los_c = T_c * rho / sqrt(range2);  // Eq. 118
    out.dtheta = c.boresight_c.normalized().cast<T>().cross(los_c);
    out.omega = T_c * (rho.cross(rho_dot) / range2);  // Eq. 119
  } else {
    const Quat<T> q_com = core::quat_multiply(Quat<T>(c.q_des_o.cast<T>()),  // Eq. 120
                                              Quat<T>(xh.template segment<4>(I::kOq)));
    out.dtheta = core::quat_to_rotvec(  // Eq. 121
        core::quat_multiply(q_com, core::quat_conjugate(Quat<T>(xh.template segment<4>(I::kCq)))));
    out.omega = core::quat_to_dcm(Quat<T>(c.q_des_o.cast<T>())) *  // Eq. 122
                Vec3<T>(xh.template segment<3>(I::kOw));
  }
  return out;
}

/// ĝ(x̂, ω̃) (Eq. 117): T̂_com^c = K̂_θ Δθ̂_com + K̂_ω(ω̂_c − ω̂_com), ω̂_c the compensated gyro
/// rate (Eq. 91) [N m].
template <typename T>
Vec3<T> attitude_torque_command(const VecX<T>& xh, const Vec3<T>& omega_meas,
                                const AttitudeControlParams& c) {
  const AttitudeCommand<T> cmd = attitude_command<T>(xh, c);
  return c.k_theta.cast<T>() * cmd.dtheta +
         c.k_omega.cast<T>() * (compensated_rate<T>(xh, omega_meas) - cmd.omega);
}

/// Ĝ_x̂ = ∂T̂_com/∂δx̂ (3×45), in the mode attitude_command() selects at xh.
Eigen::MatrixXd attitude_torque_jacobian(const Eigen::VectorXd& xh,
                                         const Eigen::Vector3d& omega_meas,
                                         const AttitudeControlParams& c);

/// Ĝ_ỹ = ∂T̂_com/∂ω̃ = K̂_ω (I + [ε̂×] − Diag(f̂)) (3×3).
Eigen::Matrix3d attitude_torque_rate_jacobian(const Eigen::VectorXd& xh,
                                              const AttitudeControlParams& c);

}  // namespace lincov_mc::flight
