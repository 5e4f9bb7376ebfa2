#pragma once

/// @file
/// The scenario description: a TOML file (docs/scenarios.md) parsed into a typed, fully
/// validated `Scenario`. core/ holds the sections every system shares (the timeline, the orbit,
/// the environment, the maneuvers, [planning] and [study]); each system's own sections (its
/// vehicles, sensors, actuators, control, errors) are read by the system's `SystemSchema`
/// (system_schema.hpp) into its own `SystemSection` type, held by `Scenario::system_section`.
/// systems::load_scenario() reads a file with every registered system's schema.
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
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "lincov_mc/core/flight_modes.hpp"
#include "lincov_mc/core/input_error.hpp"
#include "lincov_mc/core/system_schema.hpp"

namespace lincov_mc::core {

/// Which side of an event a key time sits on (docs/architecture.md, "Events").
enum class EventSide {
  kNone,    ///< a key time given by `t_s`: after every event at that time
  kBefore,  ///< just before the maneuver (`maneuver−`)
  kAfter,   ///< just after the maneuver (`maneuver+`)
};

/// `[scenario]`: what the file is.
struct ScenarioInfo {
  std::string name;                      ///< short identifier, used in output names
  std::string description;               ///< one-paragraph description for reports
  std::string system_name;               ///< `system` as written, e.g. "rendezvous_6dof"
  FilterMode filter = FilterMode::kEkf;  ///< navigation filter linearization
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
  /// Present when the system's files have [environment.atmosphere] (rendezvous_6dof).
  std::optional<Atmosphere> atmosphere;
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

/// Replaces one numeric value of the file before validation (used for [study] sweeps, `sweep` and
/// by tools): `key` is a full dotted path to a number present in the file, `value` in the key's
/// file unit. A step of the path is a key of a table or, in an array of tables, the `name` of
/// an entry (`maneuvers.midcourse.t_s`, `timeline.key_times.end.t_s`); `[i]` after a step picks
/// element i of an array (`maneuvers[1].t_s`, `planning.midcourse_options_min_before_arrival[0]`).
///
/// With `remove`, the key names a table or an entry of an array of tables instead of a number,
/// and it is removed before validation (`planning`, `maneuvers.midcourse`,
/// `timeline.key_times.midcourse-`): how the plan composes its candidates from the file.
struct ScenarioOverride {
  std::string key;
  double value = 0.0;
  bool remove = false;
};

/// Holds a system's section with value semantics (a copy of the scenario copies it).
class SystemSectionSlot {
 public:
  SystemSectionSlot() = default;
  explicit SystemSectionSlot(std::unique_ptr<SystemSection> section)
      : section_(std::move(section)) {}
  SystemSectionSlot(const SystemSectionSlot& other)
      : section_(other.section_ ? other.section_->clone() : nullptr) {}
  SystemSectionSlot& operator=(const SystemSectionSlot& other) {
    if (this != &other) section_ = other.section_ ? other.section_->clone() : nullptr;
    return *this;
  }
  SystemSectionSlot(SystemSectionSlot&&) noexcept = default;
  SystemSectionSlot& operator=(SystemSectionSlot&&) noexcept = default;

  /// The section as the system's type, or nullptr if it is another system's (or none).
  template <typename T>
  const T* get() const {
    return dynamic_cast<const T*>(section_.get());
  }
  template <typename T>
  T* get() {
    return dynamic_cast<T*>(section_.get());
  }

 private:
  std::unique_ptr<SystemSection> section_;
};

/// A validated scenario.
struct Scenario {
  std::filesystem::path source_path;  ///< the file it was read from, as given
  /// The schema of the system it was read with (static storage; never null after loading).
  const SystemSchema* system_schema = nullptr;
  ScenarioInfo info;
  Timeline timeline;
  Simulation simulation;
  Orbit orbit;
  Environment environment;
  std::vector<Maneuver> maneuvers;  ///< in strictly increasing time
  std::optional<Planning> planning;
  std::optional<Study> study;
  /// The system's own sections (systems/: e.g. systems::RendezvousSection).
  SystemSectionSlot system_section;
  /// The overrides applied to the file before validation, in order (load_scenario's): loading
  /// `source_path` with them gives this scenario again.
  std::vector<ScenarioOverride> overrides;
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

/// The scenario's own sections as system T's type (T::kSystem names the system).
/// @throws std::invalid_argument if the scenario is another system's
template <typename T>
const T& system_section(const Scenario& s) {
  const T* section = s.system_section.get<T>();
  if (section == nullptr) {
    throw std::invalid_argument("scenario '" + s.source_path.string() + "' is for system '" +
                                s.info.system_name + "', expected '" + std::string(T::kSystem) +
                                "'");
  }
  return *section;
}
/// The same, to edit (tests and tools that vary one input; the scenario is not re-validated).
template <typename T>
T& system_section(Scenario& s) {
  return const_cast<T&>(system_section<T>(std::as_const(s)));
}

/// The schemas of the systems a scenario file may name (systems::system_schemas()).
using SystemSchemas = std::span<const SystemSchema* const>;

/// Reads and fully validates a scenario file: TOML syntax, every key known for its table and
/// system, every required key present, types, units, ranges, non-finite values, rotations,
/// inertias, and the timeline (docs/scenarios.md lists every rule), with numeric values
/// replaced by `overrides` before validation.
/// @param path the file; messages name it as given
/// @param systems the systems `scenario.system` may name
/// @throws InputError for the first problem found, naming file, line, column and key (also if
/// an override's key is not a number in the file)
Scenario load_scenario(const std::filesystem::path& path, SystemSchemas systems,
                       std::span<const ScenarioOverride> overrides = {});

/// load_scenario() of a file's text already in memory (the fuzzer's entry, tests/fuzz).
/// @param shown the file name messages use
/// @throws InputError for the first problem found
Scenario load_scenario_text(std::string_view text, const std::filesystem::path& shown,
                            SystemSchemas systems);

/// The most memory one run may need (docs/scenarios.md, "Derived checks"): `validate` checks a
/// LinCov run, montecarlo and compare their sample count.
inline constexpr double kMaxRunBytes = 4.0 * 1024.0 * 1024.0 * 1024.0;  // 4 GiB

/// The estimated peak memory of one run's histories [bytes]: (output points + key times) ×
/// (a fixed cost per point + a cost per kept Monte Carlo sample and point), both measured per
/// system. `samples` = 0: LinCov and the Monte Carlo's sums alone.
double estimated_run_bytes(const Scenario& s, double samples);

/// A readable multi-line summary for a GN&C analyst: system, filter, orbit (altitude, period,
/// mean motion), the system's models (vehicles, sensors with rates, actuators, error sources as
/// 3σ in file units, derived noise densities), maneuvers with times and aim points, key times,
/// duration.
std::string describe(const Scenario& scenario);

/// The "cw_downrange" reading of a translational disturbance given as a downrange 1σ growth per
/// revolution: the PSD q [m²/s³] of an isotropic white acceleration (each LVLH axis) such that
/// the CW downrange 1σ, starting from zero, is `sigma_m` after one period:
/// `q = σ² / [cw_process_noise(n, P, [1, 1, 1])](0, 0)`, P = 2π/n (about 0.084× the
/// double-integrator q = 3σ²/P³).
/// @param sigma_m 1σ downrange growth over one revolution [m], @pre ≥ 0
/// @param mean_motion_rad_per_s n [rad/s], @pre > 0
double cw_downrange_accel_psd(double sigma_m, double mean_motion_rad_per_s);

/// "ekf", "before", "cw_target", ...: the spelling used in scenario files.
std::string_view to_string(FilterMode mode);
std::string_view to_string(EventSide side);
std::string_view to_string(ManeuverKind kind);

}  // namespace lincov_mc::core
