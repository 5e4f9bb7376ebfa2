#pragma once

/// @file
/// The rendezvous_6dof system's own scenario sections (docs/scenarios.md, "Systems"): the two
/// vehicles, the initial state, the errors, the gyro, star camera and optical tracking camera,
/// the thrusters and wheels, the attitude and translation control and the proximity phase, as
/// `RendezvousSection` (typed as core/scenario.hpp says: SI, 1σ, fractions). Read, derived,
/// checked and described by `rendezvous_schema()`.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/systems/scenario_sections.hpp"

namespace lincov_mc::systems {

/// How the optical tracking camera tracks the object (`sensors.optical_camera.tracking`).
enum class TrackingMode {
  kCenter,    ///< "center": the object's centre of mass (R_featr = 0, Eq. 79)
  kFeatures,  ///< "features": each listed feature, every measurement time
};

/// Aerodynamic parameter uncertainties of one vehicle, p_aero (Eqs. 61–67), and its unmodeled
/// aerodynamic acceleration (Eqs. 63–64).
struct AeroErrors {
  double drag_coefficient_sigma = 0.0;         ///< 1σ of b_cd, relative [-]
  double drag_area_sigma = 0.0;                ///< 1σ of b_A, relative [-]
  double cp_scale_factor_sigma = 0.0;          ///< 1σ of f_cp per axis, relative [-]
  double cp_direction_sigma_rad = 0.0;         ///< 1σ of ε_cp per axis [rad]
  double cp_bias_sigma_m = 0.0;                ///< 1σ of b_cp per axis [m]
  double time_constant_s = 0.0;                ///< Markov τ of p_aero [s] (+∞: constant)
  double unmodeled_accel_psd_m2_per_s3 = 0.0;  ///< S_w_aero per axis [m²/s³]
};

/// `[object]` / `[chaser]`: one vehicle's mass and aerodynamic properties.
struct Vehicle {
  double mass_kg = 0.0;                                     ///< [kg]
  Eigen::Matrix3d inertia_kg_m2 = Eigen::Matrix3d::Zero();  ///< about the CoM, body [kg·m²]
  double drag_coefficient = 0.0;                            ///< C̄d [-]
  double drag_area_m2 = 0.0;                                ///< Ā [m²]
  Eigen::Vector3d center_of_pressure_body_m = Eigen::Vector3d::Zero();  ///< R̄_cp, body [m]
  AeroErrors aero;
};

/// `[initial]`: the nominal state at t = 0. The chaser's attitude is not an input: it is the
/// attitude the pointing law commands (camera boresight on the object, Eq. 118; rate Eq. 119).
struct InitialState {
  Eigen::Vector3d position_lvlh_m = Eigen::Vector3d::Zero();        ///< chaser rel. object [m]
  Eigen::Vector3d velocity_lvlh_m_per_s = Eigen::Vector3d::Zero();  ///< in rotating LVLH [m/s]
  /// Object attitude with respect to LVLH, q_o^lvlh [rad].
  Eigen::Vector3d object_attitude_lvlh_rotvec_rad = Eigen::Vector3d::Zero();
  /// Object angular velocity relative to LVLH, object body axes [rad/s]; its inertial angular
  /// velocity is this plus the orbit rate.
  Eigen::Vector3d object_rate_wrt_lvlh_rad_per_s = Eigen::Vector3d::Zero();
};

/// `[sensors.gyro]`: continuous strapdown gyros, p_gyro = (f, ε, b) (Eqs. 74–75).
struct Gyro {
  double bias_sigma_rad_per_s = 0.0;              ///< b per axis [rad/s]
  double scale_factor_sigma = 0.0;                ///< f per axis [-]
  double misalignment_sigma_rad = 0.0;            ///< ε per axis [rad]
  double random_walk_sigma_rad_per_sqrt_s = 0.0;  ///< angular random walk [rad/√s]
  double random_walk_psd_rad2_per_s = 0.0;        ///< derived: S_η = σ² per axis [rad²/s]
  double parameter_time_constant_s = 0.0;         ///< Markov τ of p_gyro [s]
};

/// `[sensors.star_camera]`: discrete attitude measurement (Eqs. 76–77).
struct StarCamera {
  double interval_s = 0.0;              ///< measurement every interval_s, from t = interval_s
  double noise_sigma_rad = 0.0;         ///< ν per axis [rad]
  double misalignment_sigma_rad = 0.0;  ///< ε_starcam per axis [rad]
  Eigen::Vector3d mounting_rotvec_rad = Eigen::Vector3d::Zero();  ///< q̄_starcam^c [rad]
  double parameter_time_constant_s = 0.0;                         ///< Markov τ of p_starcam [s]
};

/// One `[[sensors.optical_camera.features]]` entry.
struct Feature {
  std::string name;                                             ///< unique name
  Eigen::Vector3d position_object_m = Eigen::Vector3d::Zero();  ///< R_featr^o [m]
};

/// `[sensors.optical_camera]`: focal-plane measurements l_x/l_z, l_y/l_z (Eqs. 78–80).
struct OpticalCamera {
  double interval_s = 0.0;              ///< measurement every interval_s, from t = interval_s
  double noise_sigma_rad = 0.0;         ///< ν per focal-plane axis [rad] (tangent units)
  double misalignment_sigma_rad = 0.0;  ///< ε_optrk per axis [rad]
  Eigen::Vector3d position_body_m = Eigen::Vector3d::Zero();      ///< R_optrk^c [m]
  Eigen::Vector3d mounting_rotvec_rad = Eigen::Vector3d::Zero();  ///< T̄_optrk^c; boresight +z
  double parameter_time_constant_s = 0.0;                         ///< Markov τ of p_optrk [s]
  TrackingMode tracking = TrackingMode::kCenter;
  /// 1σ per axis of each feature's position knowledge error [m] (a random constant; three truth
  /// parameters per feature). 0 with tracking = center.
  double feature_knowledge_sigma_m = 0.0;
  std::vector<Feature> features;  ///< empty with tracking = center
};

/// `[actuators.wheels]`: momentum-wheel torque errors, p_torque = (f, ε, b) (Eqs. 70, 72).
struct Wheels {
  double direction_sigma_rad = 0.0;        ///< ε_torque per axis [rad]
  double bias_sigma_n_m = 0.0;             ///< b_torque per axis [N·m]
  double scale_factor_sigma = 0.0;         ///< f_torque per axis [-]
  double noise_sigma_n_m_sqrt_s = 0.0;     ///< amplitude spectral density of w_torque [N·m·√s]
  double noise_psd_n2_m2_s = 0.0;          ///< derived: S_w_torque = σ² per axis [N²·m²·s]
  double parameter_time_constant_s = 0.0;  ///< Markov τ of p_torque [s]
};

/// `[control.attitude]`: PD attitude control (Eq. 117) and the pointing logic (Eqs. 118–122).
struct AttitudeControl {
  double natural_frequency_rad_per_s = 0.0;  ///< ω_n [rad/s]
  double damping_ratio = 0.0;                ///< ζ [-]
  /// Beyond this range the camera boresight is pointed at the object (Eqs. 118–119); within it
  /// the chaser matches the object's attitude (Eqs. 120–122) [m].
  double pointing_range_m = 0.0;
  /// q̄_des^o: the chaser's orientation relative to the object when matching [rad].
  Eigen::Vector3d desired_offset_object_rotvec_rad = Eigen::Vector3d::Zero();
  /// Derived: K_θ = ω_n² I_c [N·m/rad] (Eq. 117).
  Eigen::Matrix3d attitude_gain_n_m_per_rad = Eigen::Matrix3d::Zero();
  /// Derived: K_ω = −2 ζ ω_n I_c [N·m·s/rad] (Eq. 117, with ω − ω_com, hence the sign).
  Eigen::Matrix3d rate_gain_n_m_s_per_rad = Eigen::Matrix3d::Zero();
};

/// `[control.translation]`: sampled PD translation control for proximity operations (Eq. 113),
/// Δv_req = K_r (r̂_c − r_des) + K_v (v̂_c − v_des) with K_r = −k_r I, K_v = −k_v I.
struct TranslationControl {
  double interval_s = 0.0;           ///< a Δv command every interval_s [s]
  double position_gain_per_s = 0.0;  ///< k_r [1/s]
  double velocity_gain = 0.0;        ///< k_v [-]
};

/// `[proximity]`: a straight-line approach under translation control (Eqs. 113–116). The desired
/// attach-point position relative to the docking port is R_des^o(t) = ρ(t) · approach axis, with
/// ρ(t) = start_range − speed (t − start_t), held at end_range once reached.
struct Proximity {
  double start_t_s = 0.0;               ///< [s]
  double start_range_m = 0.0;           ///< ρ at start_t_s [m]
  double end_range_m = 0.0;             ///< final ρ [m]
  double approach_speed_m_per_s = 0.0;  ///< dρ/dt magnitude [m/s]
  double end_t_s = 0.0;                 ///< derived: time ρ reaches end_range [s]
  Eigen::Vector3d docking_port_object_m = Eigen::Vector3d::Zero();  ///< R_dock^o [m]
  Eigen::Vector3d approach_axis_object = Eigen::Vector3d::Zero();   ///< unit, port → chaser
  Eigen::Vector3d attach_point_chaser_m = Eigen::Vector3d::Zero();  ///< R_attach^c [m]
};

/// `[sensors]` of rendezvous_6dof.
struct RendezvousSensors {
  Gyro gyro;
  StarCamera star_camera;
  OpticalCamera optical_camera;
};

/// `[actuators]` of rendezvous_6dof.
struct RendezvousActuators {
  Thrusters thrusters;
  Wheels wheels;
};

/// `[control]` of rendezvous_6dof; `translation` flies the optional [proximity] phase.
struct RendezvousControl {
  AttitudeControl attitude;
  std::optional<TranslationControl> translation;
};

/// Every rendezvous_6dof section of a scenario.
struct RendezvousSection : core::SystemSectionOf<RendezvousSection> {
  static constexpr std::string_view kSystem = "rendezvous_6dof";
  Vehicle object;  ///< the passive "resident space object" (the target)
  Vehicle chaser;
  InitialState initial;
  Errors errors;
  RendezvousSensors sensors;
  RendezvousActuators actuators;
  RendezvousControl control;
  std::optional<Proximity> proximity;
};

/// The rendezvous_6dof schema (its entry in the registry).
const core::SystemSchema& rendezvous_schema();

/// The scenario's rendezvous_6dof sections (core::system_section).
/// @throws std::invalid_argument if the scenario is another system's
inline const RendezvousSection& rendezvous_section(const core::Scenario& scenario) {
  return core::system_section<RendezvousSection>(scenario);
}
/// The same, to edit (tests and tools; the scenario is not re-validated).
inline RendezvousSection& rendezvous_section(core::Scenario& scenario) {
  return core::system_section<RendezvousSection>(scenario);
}

/// "center", "features": the spelling used in scenario files.
std::string_view to_string(TrackingMode mode);

}  // namespace lincov_mc::systems
