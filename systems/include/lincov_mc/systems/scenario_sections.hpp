#pragma once

/// @file
/// The scenario sections both closed-loop systems of this layer read in the same shape: the
/// initial errors, the disturbances, the impulsive thrusters. Typed as in core/scenario.hpp (SI,
/// 1σ, fractions; the units in the field names), read by each system's schema
/// (rendezvous_sections.hpp, translational_sections.hpp).

#include <Eigen/Core>
#include <string_view>

namespace lincov_mc::systems {

/// How the translational disturbance input "σ m/rev downrange" becomes a white-acceleration PSD.
enum class TranslationalDisturbanceModel {
  kCwDownrange,       ///< "cw_downrange": q with CW downrange σ after one period = the input
  kDoubleIntegrator,  ///< "double_integrator": q with q P³/3 = σ² (units.hpp)
};

/// `[errors.initial_knowledge]`: 1σ of the flight computer's initial navigation errors. Vectors
/// are per LVLH axis [downrange, crosstrack, altitude]. The chaser has no angular-velocity
/// navigation state (model replacement by the gyro), so no chaser-rate knowledge error.
struct InitialKnowledge {
  Eigen::Vector3d relative_position_sigma_m = Eigen::Vector3d::Zero();        ///< [m]
  Eigen::Vector3d relative_velocity_sigma_m_per_s = Eigen::Vector3d::Zero();  ///< [m/s]
  Eigen::Vector3d object_position_sigma_m = Eigen::Vector3d::Zero();  ///< object, inertial [m]
  Eigen::Vector3d object_velocity_sigma_m_per_s = Eigen::Vector3d::Zero();  ///< [m/s]
  double object_attitude_sigma_rad = 0.0;                                   ///< per axis [rad]
  double object_rate_sigma_rad_per_s = 0.0;                                 ///< per axis [rad/s]
  double chaser_attitude_sigma_rad = 0.0;                                   ///< per axis [rad]
};

/// `[errors.initial_dispersion]`: 1σ of the true state about the nominal at t = 0; the same
/// blocks as the knowledge plus the chaser's angular velocity.
struct InitialDispersion : InitialKnowledge {
  double chaser_rate_sigma_rad_per_s = 0.0;  ///< per axis [rad/s]
};

/// `[errors.disturbances]`: unmodeled disturbances, inputs and the PSDs derived from them.
struct Disturbances {
  TranslationalDisturbanceModel translational_model = TranslationalDisturbanceModel::kCwDownrange;
  double translational_downrange_sigma_m_per_rev = 0.0;  ///< 1σ input [m]
  /// Derived: white acceleration PSD of the *relative* motion, per LVLH axis [m²/s³].
  double relative_accel_psd_m2_per_s3 = 0.0;
  /// Derived: each vehicle's gravity-disturbance PSD S_w_grav (Eq. 59), per axis:
  /// half the relative one, since the two vehicles' disturbances are independent (Eq. 60).
  double vehicle_accel_psd_m2_per_s3 = 0.0;
  double rotational_sigma_rad_per_rev = 0.0;  ///< 1σ input [rad]
  /// Derived: white angular-acceleration PSD q per axis, q P³/3 = σ² [rad²/s³].
  double angular_accel_psd_rad2_per_s3 = 0.0;
  /// Derived: object disturbance-torque PSD I_o I_oᵀ q [N²·m²·s].
  Eigen::Matrix3d object_torque_psd_n2_m2_s = Eigen::Matrix3d::Zero();
  /// Derived: chaser disturbance-torque PSD I_c I_cᵀ q (the w_torque of Eq. 72 adds to it).
  Eigen::Matrix3d chaser_torque_psd_n2_m2_s = Eigen::Matrix3d::Zero();
};

/// `[errors]`.
struct Errors {
  InitialDispersion initial_dispersion;
  InitialKnowledge initial_knowledge;
  Disturbances disturbances;
};

/// `[actuators.thrusters]`: impulsive Δv execution errors, p_Δv = (f, ε, b) (Eqs. 71, 73).
struct Thrusters {
  double direction_sigma_rad = 0.0;        ///< ε_Δv per axis [rad]
  double bias_sigma_m_per_s = 0.0;         ///< b_Δv per axis [m/s]
  double scale_factor_sigma = 0.0;         ///< f_Δv per axis [-]
  double noise_sigma_m_per_s = 0.0;        ///< Δw_Δv per axis, per burn [m/s]
  double parameter_time_constant_s = 0.0;  ///< Markov τ of p_Δv [s]
};

/// "cw_downrange", "double_integrator": the spelling used in scenario files.
std::string_view to_string(TranslationalDisturbanceModel model);

}  // namespace lincov_mc::systems
