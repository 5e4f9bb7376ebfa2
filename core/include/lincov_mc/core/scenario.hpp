#pragma once

/// @file
/// The scenario description: a TOML file (docs/scenarios.md) parsed into a typed, fully
/// validated `Scenario`. Every later layer — truth models, flight software, Monte Carlo, LinCov,
/// planning — reads its inputs from here.
///
/// Conventions of the typed description:
/// - SI units ([m], [s], [rad], [kg], [N·m]); the unit is the suffix of each field name.
/// - Error sources as **1σ** (the files give the paper's 3σ; units.hpp converts). A field named
///   `*_sigma*` is one standard deviation; "per axis" values apply to each of three axes.
/// - Fractions for relative errors (ppm and percent in the files).
/// - Vectors in the frame their name gives: `_lvlh` the object-centred LVLH frame (x downrange,
///   y crosstrack, z altitude; frames.hpp), `_body` / `_object` / `_chaser` a vehicle's body frame.
/// - Rotation vectors θ (`*_rotvec_rad`) in rotation.hpp's convention: the frame named first is
///   the second frame rotated by |θ| about θ/|θ|, `T = rotvec_to_dcm(θ)` maps components in the
///   second frame to the first.
/// - First-order Markov parameters (Eq. 56) are given by a steady-state σ and a time constant τ;
///   τ = +∞ (TOML `inf`) is a random constant. The driving PSD is 2σ²/τ (docs/numerics.md).
///
/// No value the analysis uses has a default in code: each comes from the file (derived values,
/// marked "derived", are computed from file values by the formula given).

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "lincov_mc/core/flight_modes.hpp"
#include "lincov_mc/core/input_error.hpp"

namespace lincov_mc::core {

/// The closed-loop system a scenario is written for (`scenario.system`). Each system has its own
/// set of required and optional sections (docs/scenarios.md, "Systems").
enum class SystemKind {
  kRendezvous6Dof,  ///< "rendezvous_6dof": the paper's two-vehicle 6-DOF system (Secs. III–IV)
  /// "translational_3dof": chaser relative to a passive object, translation only, range and
  /// focal-plane-angle sensor (docs/models/translational.md).
  kTranslational3Dof,
};

/// The truth dynamics of the translational 3-DOF system (`truth.dynamics`).
enum class TruthDynamics {
  kTwoBodyJ2,  ///< "two_body_j2": both vehicles inertial, point mass + J2 (Eq. 2)
  kCw,         ///< "cw": the chaser's relative LVLH state by Clohessy-Wiltshire (exact tests)
};

/// Which side of an event a key time sits on (docs/architecture.md, "Events").
enum class EventSide {
  kNone,    ///< a key time given by `t_s`: after every event at that time
  kBefore,  ///< just before the maneuver (`maneuver−`)
  kAfter,   ///< just after the maneuver (`maneuver+`)
};

/// How the optical tracking camera tracks the object (`sensors.optical_camera.tracking`).
enum class TrackingMode {
  kCenter,    ///< "center": the object's centre of mass (R_featr = 0, Eq. 79)
  kFeatures,  ///< "features": each listed feature, every measurement time
};

/// How the translational disturbance input "σ m/rev downrange" becomes a white-acceleration PSD.
enum class TranslationalDisturbanceModel {
  kCwDownrange,       ///< "cw_downrange": q with CW downrange σ after one period = the input
  kDoubleIntegrator,  ///< "double_integrator": q with q P³/3 = σ² (units.hpp)
};

/// `[scenario]`: what the file is.
struct ScenarioInfo {
  std::string name;                                 ///< short identifier, used in output names
  std::string description;                          ///< one-paragraph description for reports
  SystemKind system = SystemKind::kRendezvous6Dof;  ///< the closed-loop system
  std::string system_name;                          ///< `system` as written, e.g. "rendezvous_6dof"
  FilterMode filter = FilterMode::kEkf;             ///< navigation filter linearization
  /// Gauss–Newton iterations of the measurement update when `filter` is iekf (1 = the EKF's
  /// update); read with every filter, used by iekf only. 1 ≤ n ≤ kMaxIekfIterations.
  int iekf_iterations = kDefaultIekfIterations;
};

/// One `[[timeline.key_times]]` entry: a named output time.
struct KeyTime {
  std::string name;                   ///< unique name, e.g. "midcourse-"
  double t_s = 0.0;                   ///< the time [s] (derived from the event for event key times)
  EventSide side = EventSide::kNone;  ///< kNone for `t_s` entries
  std::string event;                  ///< the maneuver's name ("" for `t_s` entries)
  std::size_t maneuver_index = 0;     ///< index into Scenario::maneuvers (event entries only)
};

/// `[timeline]`.
struct Timeline {
  double duration_s = 0.0;         ///< the scenario runs over [0, duration_s] [s]
  double output_interval_s = 0.0;  ///< time-history output grid step [s]
  std::vector<KeyTime> key_times;  ///< in file order
};

/// `[simulation]`: numerical steps.
struct Simulation {
  /// Monte Carlo fixed integration step [s]; also the period of the continuous control and gyro
  /// sampling in the Monte Carlo (a zero-order hold this short looks continuous).
  double integration_step_s = 0.0;
  double covariance_step_s = 0.0;  ///< largest LinCov covariance propagation step [s]
};

/// `[orbit]`: the object's (target's) orbit at t = 0, near-circular.
struct Orbit {
  double altitude_m = 0.0;             ///< a − R_e [m]
  double semi_major_axis_m = 0.0;      ///< derived: R_e + altitude [m]
  double eccentricity = 0.0;           ///< [-]
  double inclination_rad = 0.0;        ///< [rad]
  double raan_rad = 0.0;               ///< right ascension of the ascending node [rad]
  double arg_perigee_rad = 0.0;        ///< argument of perigee ω [rad] (no effect when e = 0)
  double arg_latitude_rad = 0.0;       ///< argument of latitude u = ω + ν at t = 0 [rad]
  double mean_motion_rad_per_s = 0.0;  ///< derived: √(μ/a³) [rad/s]
  double period_s = 0.0;               ///< derived: 2π/n [s]
};

/// `[environment.atmosphere]`: exponential atmosphere ρ = ρ0 (1 + b_ρ0) exp(−(h − h0)/(H (1 +
/// b_hs))).
struct Atmosphere {
  double reference_altitude_m = 0.0;         ///< h0 [m]
  double reference_density_kg_per_m3 = 0.0;  ///< ρ0 at h0 [kg/m³]
  double scale_height_m = 0.0;               ///< H [m]
  double density_sigma = 0.0;                ///< 1σ of b_ρ0, relative [-]
  double scale_height_sigma = 0.0;           ///< 1σ of b_hs, relative [-]
  double time_constant_s = 0.0;              ///< Markov τ of p_atm [s] (+∞: constant)
};

/// `[environment]`.
struct Environment {
  double mu_m3_per_s2 = 0.0;    ///< Earth's gravitational parameter [m³/s²]
  double earth_radius_m = 0.0;  ///< equatorial radius (J2 reference, altitude) [m]
  double j2 = 0.0;              ///< second zonal harmonic [-]
  Atmosphere atmosphere;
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

/// `[truth]` (translational_3dof only): which truth model the Monte Carlo flies.
struct TruthModel {
  TruthDynamics dynamics = TruthDynamics::kTwoBodyJ2;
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

/// `[sensors.range_camera]` (translational_3dof): range |ρ| and focal-plane angles
/// (l_x/l_z, l_y/l_z) of the line of sight, z = [|ρ| + b_ρ; l_x/l_z + b_x; l_y/l_z + b_y] + ν
/// (Eq. 6; docs/models/translational.md), with Markov biases (Eq. 56) and residual editing.
struct RangeCamera {
  double interval_s = 0.0;                  ///< measurement every interval_s, from t = interval_s
  double range_noise_sigma_m = 0.0;         ///< ν_ρ [m]
  double range_bias_sigma_m = 0.0;          ///< b_ρ steady-state [m]
  double range_bias_time_constant_s = 0.0;  ///< Markov τ of b_ρ [s] (+∞: constant)
  double angle_noise_sigma_rad = 0.0;       ///< ν per focal-plane axis [rad] (tangent units)
  double angle_bias_sigma_rad = 0.0;        ///< b per focal-plane axis, steady-state [rad]
  double angle_bias_time_constant_s = 0.0;  ///< Markov τ of the angle bias [s] (+∞: constant)
  /// A measurement is rejected when any normalized innovation |r_i|/√S_ii exceeds this
  /// (+∞: no editing) [σ].
  double residual_gate_sigma = 0.0;
};

/// Sensors. The system decides which are required (docs/scenarios.md, "Systems"); a section
/// that the system does not use is absent.
struct Sensors {
  std::optional<Gyro> gyro;
  std::optional<StarCamera> star_camera;
  std::optional<OpticalCamera> optical_camera;
  std::optional<RangeCamera> range_camera;
};

/// `[actuators.thrusters]`: impulsive Δv execution errors, p_Δv = (f, ε, b) (Eqs. 71, 73).
struct Thrusters {
  double direction_sigma_rad = 0.0;        ///< ε_Δv per axis [rad]
  double bias_sigma_m_per_s = 0.0;         ///< b_Δv per axis [m/s]
  double scale_factor_sigma = 0.0;         ///< f_Δv per axis [-]
  double noise_sigma_m_per_s = 0.0;        ///< Δw_Δv per axis, per burn [m/s]
  double parameter_time_constant_s = 0.0;  ///< Markov τ of p_Δv [s]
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

/// Actuators; as for Sensors, the system decides which are present.
struct Actuators {
  std::optional<Thrusters> thrusters;
  std::optional<Wheels> wheels;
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

/// Control laws; the system decides which are present.
struct Control {
  std::optional<AttitudeControl> attitude;
  std::optional<TranslationControl> translation;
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

/// One `[[maneuvers]]` entry, with its targeting resolved.
struct Maneuver {
  std::string name;  ///< unique name; key times and planning refer to it
  ManeuverKind kind = ManeuverKind::kCwTarget;
  double t_s = 0.0;  ///< burn time [s] (null_velocity: its targeting's arrival)
  /// Aim point R_des^lvlh [m]: the cw_target's own, or its cw_target's for the other kinds.
  Eigen::Vector3d aim_lvlh_m = Eigen::Vector3d::Zero();
  double arrival_t_s = 0.0;  ///< arrival time [s] (resolved from the cw_target likewise)
  std::string targeting;     ///< the cw_target this belongs to (its own name for a cw_target)
  std::size_t targeting_index = 0;  ///< index of that cw_target in Scenario::maneuvers
};

/// `[planning]`: the onboard midcourse selection of Example A.
struct Planning {
  std::string maneuver;            ///< the cw_midcourse being placed
  std::size_t maneuver_index = 0;  ///< its index in Scenario::maneuvers
  /// Candidate midcourse times as time before the arrival [s], in file order; "no midcourse" is
  /// always evaluated as well.
  std::vector<double> options_before_arrival_s;
  /// Requirement: 1σ relative position dispersion per LVLH axis at the arrival [m].
  double arrival_position_dispersion_sigma_m = 0.0;
};

/// `[study]`: a one-key parameter sweep. Each value has been validated by loading the scenario
/// with that value (load_scenario with a ScenarioOverride).
struct Study {
  std::string description;
  std::string key;             ///< full dotted key, e.g. "sensors.optical_camera.feature_..."
  std::vector<double> values;  ///< in the key's file units (as written)
  double file_value = 0.0;     ///< the key's own value in the file (the nominal case)
};

/// A validated scenario.
struct Scenario {
  std::filesystem::path source_path;  ///< the file it was read from, as given
  ScenarioInfo info;
  Timeline timeline;
  Simulation simulation;
  Orbit orbit;
  Environment environment;
  Vehicle object;  ///< the passive "resident space object" (the target); rendezvous_6dof only
  Vehicle chaser;  ///< rendezvous_6dof only (all zero for translational_3dof)
  InitialState initial;
  std::optional<TruthModel> truth;  ///< translational_3dof only
  Errors errors;
  Sensors sensors;
  Actuators actuators;
  Control control;
  std::vector<Maneuver> maneuvers;  ///< in strictly increasing time
  std::optional<Proximity> proximity;
  std::optional<Planning> planning;
  std::optional<Study> study;
  /// The largest `--error-scale K` that keeps every error input within its range (a σ key times
  /// K, a noise-density key times K²; docs/scenarios.md "Physical ranges"), over the file and
  /// every [study] value; inf if every error is zero. `error_scale_limit_key` names the key.
  double error_scale_limit = std::numeric_limits<double>::infinity();
  std::string error_scale_limit_key;
  /// Derived sizes `validate` checks (docs/scenarios.md "Derived checks"): output-grid points,
  /// Monte Carlo integration steps and LinCov covariance steps over the duration, and the
  /// estimated memory of one run's stored histories [bytes].
  double output_points = 0.0;
  double integration_steps = 0.0;
  double covariance_steps = 0.0;
  double estimated_history_bytes = 0.0;
};

/// Replaces one numeric value of the file before validation (used for [study] sweeps, `sweep` and
/// by tools): `key` is a full dotted path to a number present in the file, `value` in the key's
/// file unit. A step of the path is a key of a table or, in an array of tables, the `name` of
/// an entry (`maneuvers.midcourse.t_s`, `timeline.key_times.end.t_s`); `[i]` after a step picks
/// element i of an array (`maneuvers[1].t_s`, `planning.midcourse_options_min_before_arrival[0]`).
struct ScenarioOverride {
  std::string key;
  double value = 0.0;
};

/// Reads and fully validates a scenario file: TOML syntax, every key known for its table and
/// system, every required key present, types, units, ranges, non-finite values, rotations,
/// inertias, and the timeline (docs/scenarios.md lists every rule).
/// @param path the file; messages name it as given
/// @throws InputError for the first problem found, naming file, line, column and key
Scenario load_scenario(const std::filesystem::path& path);

/// The most memory one run may need (docs/scenarios.md, "Derived checks"): `validate` checks a
/// LinCov run, montecarlo and compare their sample count.
inline constexpr double kMaxRunBytes = 4.0 * 1024.0 * 1024.0 * 1024.0;  // 4 GiB

/// The estimated peak memory of one run's histories [bytes]: (output points + key times) ×
/// (a fixed cost per point + a cost per kept Monte Carlo sample and point), both measured per
/// system. `samples` = 0: LinCov and the Monte Carlo's sums alone.
double estimated_run_bytes(const Scenario& s, double samples);

/// load_scenario() of a file's text already in memory (the fuzzer's entry, tests/fuzz).
/// @param shown the file name messages use
/// @throws InputError for the first problem found
Scenario load_scenario_text(std::string_view text, const std::filesystem::path& shown);

/// load_scenario() with numeric values replaced before validation.
/// @throws InputError also if an override's key is not a number in the file
Scenario load_scenario(const std::filesystem::path& path,
                       std::span<const ScenarioOverride> overrides);

/// A readable multi-line summary for a GN&C analyst: system, filter, orbit (altitude, period,
/// mean motion), vehicles, sensors with rates, actuators, error sources as 3σ in file units,
/// derived noise densities, maneuvers with times and aim points, key times, duration.
std::string describe(const Scenario& scenario);

/// The names of the systems a scenario may name in `scenario.system`.
std::vector<std::string> known_systems();

/// Every key (full dotted path, arrays of tables as `name[]`) that a scenario for `system` may
/// contain, in schema order; tables appear as their own entries. For docs and tooling.
/// @throws std::invalid_argument for an unknown system
std::vector<std::string> scenario_keys(std::string_view system);

/// The "cw_downrange" reading of a translational disturbance given as a downrange 1σ growth per
/// revolution: the PSD q [m²/s³] of an isotropic white acceleration (each LVLH axis) such that
/// the CW downrange 1σ, starting from zero, is `sigma_m` after one period:
/// `q = σ² / [cw_process_noise(n, P, [1, 1, 1])](0, 0)`, P = 2π/n (about 0.084× the
/// double-integrator q = 3σ²/P³).
/// @param sigma_m 1σ downrange growth over one revolution [m], @pre ≥ 0
/// @param mean_motion_rad_per_s n [rad/s], @pre > 0
double cw_downrange_accel_psd(double sigma_m, double mean_motion_rad_per_s);

/// "rendezvous_6dof", "ekf", "before", "cw_target", "center", "cw_downrange", ...: the spelling
/// used in scenario files.
std::string_view to_string(SystemKind kind);
std::string_view to_string(FilterMode mode);
std::string_view to_string(EventSide side);
std::string_view to_string(ManeuverKind kind);
std::string_view to_string(TrackingMode mode);
std::string_view to_string(TranslationalDisturbanceModel model);
std::string_view to_string(TruthDynamics dynamics);

}  // namespace lincov_mc::core
