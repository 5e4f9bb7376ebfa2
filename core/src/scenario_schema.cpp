// The scenario schema: key specifications, the section and system registries, and the section
// readers that fill the typed Scenario (docs/scenarios.md), on the generic validating reader of
// lincov_mc/core/schema.hpp (schema.cpp).

#include "scenario_schema.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "lincov_mc/core/cw.hpp"
#include "lincov_mc/core/scenario_error_keys.hpp"
#include "lincov_mc/core/text_escape.hpp"
#include "lincov_mc/core/units.hpp"

namespace lincov_mc::core {

// ---------------------------------------------------------------------------------------------
// Enumerations

namespace {

constexpr std::string_view kSystemChoices[] = {"rendezvous_6dof", "translational_3dof"};
constexpr std::string_view kFilterChoices[] = {"ekf", "reference", "iekf"};
constexpr std::string_view kSideChoices[] = {"before", "after"};
constexpr std::string_view kManeuverKindChoices[] = {"cw_target", "cw_midcourse", "null_velocity"};
constexpr std::string_view kTrackingChoices[] = {"center", "features"};
constexpr std::string_view kTranslationalModelChoices[] = {"cw_downrange", "double_integrator"};
constexpr std::string_view kTruthDynamicsChoices[] = {"two_body_j2", "cw"};

}  // namespace

std::string_view to_string(SystemKind kind) {
  switch (kind) {
    case SystemKind::kRendezvous6Dof:
      return kSystemChoices[0];
    case SystemKind::kTranslational3Dof:
      return kSystemChoices[1];
  }
  return "?";
}

std::string_view to_string(FilterMode mode) {
  switch (mode) {
    case FilterMode::kEkf:
      return kFilterChoices[0];
    case FilterMode::kReference:
      return kFilterChoices[1];
    case FilterMode::kIekf:
      return kFilterChoices[2];
  }
  return "?";
}

std::string_view to_string(EventSide side) {
  switch (side) {
    case EventSide::kBefore:
      return kSideChoices[0];
    case EventSide::kAfter:
      return kSideChoices[1];
    case EventSide::kNone:
      return "at";
  }
  return "?";
}

std::string_view to_string(ManeuverKind kind) {
  return kManeuverKindChoices[static_cast<int>(kind)];
}

std::string_view to_string(TrackingMode mode) {
  return kTrackingChoices[mode == TrackingMode::kCenter ? 0 : 1];
}

std::string_view to_string(TruthDynamics dynamics) {
  return kTruthDynamicsChoices[dynamics == TruthDynamics::kTwoBodyJ2 ? 0 : 1];
}

std::string_view to_string(TranslationalDisturbanceModel model) {
  return kTranslationalModelChoices[model == TranslationalDisturbanceModel::kCwDownrange ? 0 : 1];
}

// ---------------------------------------------------------------------------------------------
// Disturbance conversion that needs the CW process noise

double cw_downrange_accel_psd(double sigma_m, double mean_motion_rad_per_s) {
  if (!(sigma_m >= 0.0) || !std::isfinite(sigma_m)) {
    throw std::invalid_argument(fmt::format("cw_downrange_accel_psd: sigma_m = {} < 0", sigma_m));
  }
  if (!(mean_motion_rad_per_s > 0.0) || !std::isfinite(mean_motion_rad_per_s)) {
    throw std::invalid_argument(fmt::format(
        "cw_downrange_accel_psd: mean motion {} rad/s is not > 0", mean_motion_rad_per_s));
  }
  const double period_s = units::orbit_period_s(mean_motion_rad_per_s);
  const Eigen::Matrix<double, 6, 6> qd =
      cw_process_noise(mean_motion_rad_per_s, period_s, Eigen::Vector3d::Ones());
  return sigma_m * sigma_m / qd(0, 0);
}

namespace schema {

std::span<const std::string_view> system_choices() { return kSystemChoices; }
std::span<const std::string_view> filter_choices() { return kFilterChoices; }
std::span<const std::string_view> side_choices() { return kSideChoices; }
std::span<const std::string_view> maneuver_kind_choices() { return kManeuverKindChoices; }
std::span<const std::string_view> tracking_choices() { return kTrackingChoices; }
std::span<const std::string_view> translational_model_choices() {
  return kTranslationalModelChoices;
}
std::span<const std::string_view> truth_dynamics_choices() { return kTruthDynamicsChoices; }

// ---------------------------------------------------------------------------------------------
// Key specifications

namespace {

// Every number has a physical range: docs/scenarios.md, "Physical ranges", gives each bound
// and its reason. The bounds are named here once per class of key.
constexpr double kMaxDuration_s = 864000.0;      // 10 days
constexpr double kMinStep_s = 1e-4;              // 0.1 ms
constexpr double kMaxTau_s = 1e9;                // ~32 years (inf: a random constant)
constexpr double kMinTau_s = 1.0;                // faster than 1 s is noise, not a parameter
constexpr double kMaxAngleSigma3_mrad = 1000.0;  // 1 rad 3σ: the small-angle error model
constexpr double kMaxAngleSigma3_rad = 1.0;
constexpr double kMaxPpm = 1e5;                 // 10 % scale factor 3σ
constexpr double kMaxPercent = 300.0;           // a 100 % 1σ relative error
constexpr double kMaxRelativePosition_m = 1e6;  // CW relative motion: ≪ orbit radius
constexpr double kMaxRelativeVelocity_m_per_s = 1e3;
constexpr double kMaxBodyOffset_m = 100.0;  // points on a vehicle's body
constexpr double kMaxAngleDeg = 360.0;      // orbit angles, one turn either way

constexpr KeySpec Num(std::string_view name, std::string_view unit, double lo, double hi) {
  return KeySpec{.name = name,
                 .type = Type::kNumber,
                 .unit = unit,
                 .check = Check::kRange,
                 .lo = lo,
                 .hi = hi};
}
// A 3σ error (scaled by --error-scale K): 0 ≤ x ≤ hi.
constexpr KeySpec Sigma(std::string_view name, std::string_view unit, double hi) {
  return KeySpec{.name = name,
                 .type = Type::kNumber,
                 .unit = unit,
                 .check = Check::kNonNegative,
                 .lo = 0.0,
                 .hi = hi,
                 .error_power = 1};
}
// A noise density (scaled by K²): 0 ≤ x ≤ hi.
constexpr KeySpec Psd(std::string_view name, std::string_view unit, double hi) {
  KeySpec s = Sigma(name, unit, hi);
  s.error_power = 2;
  return s;
}
// A non-negative quantity that is not an error: 0 ≤ x ≤ hi.
constexpr KeySpec NonNegative(std::string_view name, std::string_view unit, double hi) {
  KeySpec s = Sigma(name, unit, hi);
  s.error_power = 0;
  return s;
}
// A strictly positive quantity: 0 < lo ≤ x ≤ hi.
constexpr KeySpec Positive(std::string_view name, std::string_view unit, double lo, double hi) {
  return KeySpec{.name = name,
                 .type = Type::kNumber,
                 .unit = unit,
                 .check = Check::kPositive,
                 .lo = lo,
                 .hi = hi};
}
// A Markov time constant: kMinTau_s ≤ τ ≤ kMaxTau_s, or inf (a random constant).
constexpr KeySpec Tau(std::string_view name) {
  return KeySpec{.name = name,
                 .type = Type::kNumber,
                 .unit = "s",
                 .check = Check::kPositiveOrInf,
                 .lo = kMinTau_s,
                 .hi = kMaxTau_s};
}
constexpr KeySpec Range(std::string_view name, std::string_view unit, double lo, double hi) {
  return Num(name, unit, lo, hi);
}
// A time within the longest duration.
constexpr KeySpec Time(std::string_view name) { return Num(name, "s", 0.0, kMaxDuration_s); }
// A vector whose elements lie in [lo, hi].
constexpr KeySpec Vec(std::string_view name, std::string_view unit, double lo, double hi) {
  return KeySpec{
      .name = name, .type = Type::kVec3, .unit = unit, .check = Check::kRange, .lo = lo, .hi = hi};
}
// A vector of 3σ errors per axis (scaled by K): elements in [0, hi].
constexpr KeySpec SigmaVec(std::string_view name, std::string_view unit, double hi) {
  KeySpec s = Vec(name, unit, 0.0, hi);
  s.check = Check::kNonNegative;
  s.error_power = 1;
  return s;
}
constexpr KeySpec Rotvec(std::string_view name) {
  return KeySpec{.name = name,
                 .type = Type::kVec3,
                 .unit = "deg",
                 .check = Check::kRotationVector,
                 .lo = -180.0,
                 .hi = 180.0};
}
constexpr KeySpec UnitVec(std::string_view name) {
  return KeySpec{.name = name,
                 .type = Type::kVec3,
                 .unit = "-",
                 .check = Check::kUnitVector,
                 .lo = -1.0 - 1e-6,
                 .hi = 1.0 + 1e-6};
}
// An inertia: elements in [-hi, hi], the smallest principal moment ≥ lo.
constexpr KeySpec Inertia(std::string_view name, double lo, double hi) {
  return KeySpec{.name = name,
                 .type = Type::kMat3,
                 .unit = "kg·m²",
                 .check = Check::kInertia,
                 .lo = lo,
                 .hi = hi};
}
constexpr KeySpec Str(std::string_view name) {
  return KeySpec{.name = name, .type = Type::kString};
}
constexpr KeySpec Name(std::string_view name) { return KeySpec{.name = name, .type = Type::kName}; }
constexpr KeySpec Enum(std::string_view name, std::span<const std::string_view> choices) {
  return KeySpec{.name = name, .type = Type::kEnum, .choices = choices};
}
constexpr KeySpec List(std::string_view name, std::string_view unit, Check check, double lo,
                       double hi) {
  return KeySpec{
      .name = name, .type = Type::kNumberList, .unit = unit, .check = check, .lo = lo, .hi = hi};
}
constexpr KeySpec Tables(std::string_view name) {
  return KeySpec{.name = name, .type = Type::kArrayOfTables};
}
constexpr KeySpec Optional(KeySpec s) {
  s.required = false;
  return s;
}

const KeySpec kRootKeys[] = {Optional(Tables("maneuvers"))};

const KeySpec kScenarioKeys[] = {
    Name("name"),
    Str("description"),
    Enum("system", kSystemChoices),
    Enum("filter", kFilterChoices),
    Optional(Positive("iekf_iterations", "-", 1.0, kMaxIekfIterations)),
};

const KeySpec kTimelineKeys[] = {
    Positive("duration_s", "s", 1e-3, kMaxDuration_s),
    Positive("output_interval_s", "s", 1e-3, kMaxDuration_s),
    Optional(Tables("key_times")),
};

const KeySpec kKeyTimeKeys[] = {
    Name("name"),
    Optional(Time("t_s")),
    Optional(Name("event")),
    Optional(Enum("side", kSideChoices)),
};

const KeySpec kSimulationKeys[] = {
    Positive("integration_step_s", "s", kMinStep_s, 1e3),
    Positive("covariance_step_s", "s", kMinStep_s, 1e4),
};

const KeySpec kOrbitKeys[] = {
    Positive("altitude_km", "km", 100.0, 4e5),
    Range("eccentricity", "-", 0.0, 0.1),
    Range("inclination_deg", "deg", 0.0, 180.0),
    Num("raan_deg", "deg", -kMaxAngleDeg, kMaxAngleDeg),
    Num("arg_perigee_deg", "deg", -kMaxAngleDeg, kMaxAngleDeg),
    Num("arg_latitude_deg", "deg", -kMaxAngleDeg, kMaxAngleDeg),
};

const KeySpec kEnvironmentKeys[] = {
    Positive("mu_m3_per_s2", "m³/s²", 1e9, 1e18),
    Positive("earth_radius_m", "m", 1e4, 1e8),
    NonNegative("j2", "-", 0.1),
};

const KeySpec kAtmosphereKeys[] = {
    NonNegative("reference_altitude_km", "km", 4e5),
    NonNegative("reference_density_kg_per_m3", "kg/m³", 2.0),
    Positive("scale_height_km", "km", 1.0, 1e4),
    Sigma("density_sigma3_percent", "%", kMaxPercent),
    Sigma("scale_height_sigma3_percent", "%", kMaxPercent),
    Tau("time_constant_s"),
};

const KeySpec kVehicleKeys[] = {
    Positive("mass_kg", "kg", 1.0, 1e6),
    Inertia("inertia_kg_m2", 1e-3, 1e9),
    NonNegative("drag_coefficient", "-", 10.0),
    NonNegative("drag_area_m2", "m²", 1e4),
    Vec("center_of_pressure_body_m", "m", -kMaxBodyOffset_m, kMaxBodyOffset_m),
    Sigma("drag_coefficient_sigma3_percent", "%", kMaxPercent),
    Sigma("drag_area_sigma3_percent", "%", kMaxPercent),
    Sigma("cp_scale_factor_sigma3_percent", "%", kMaxPercent),
    Sigma("cp_direction_sigma3_mrad", "mrad", kMaxAngleSigma3_mrad),
    Sigma("cp_bias_sigma3_m", "m", kMaxBodyOffset_m),
    Tau("aero_time_constant_s"),
    Psd("unmodeled_aero_accel_psd_m2_per_s3", "m²/s³", 1e-6),
};

const KeySpec kInitialKeys[] = {
    Vec("position_lvlh_m", "m", -kMaxRelativePosition_m, kMaxRelativePosition_m),
    Vec("velocity_lvlh_m_per_s", "m/s", -kMaxRelativeVelocity_m_per_s,
        kMaxRelativeVelocity_m_per_s),
    Rotvec("object_attitude_lvlh_rotvec_deg"),
    Vec("object_rate_wrt_lvlh_deg_per_s", "deg/s", -10.0, 10.0),
};

const KeySpec kKnowledgeKeys[] = {
    SigmaVec("relative_position_sigma3_m", "m", 1e5),
    SigmaVec("relative_velocity_sigma3_m_per_s", "m/s", 100.0),
    SigmaVec("object_position_sigma3_m", "m", 1e6),
    SigmaVec("object_velocity_sigma3_m_per_s", "m/s", 1e3),
    Sigma("object_attitude_sigma3_rad", "rad", kMaxAngleSigma3_rad),
    Sigma("object_rate_sigma3_mrad_per_s", "mrad/s", 100.0),
    Sigma("chaser_attitude_sigma3_rad", "rad", kMaxAngleSigma3_rad),
};

const KeySpec kDispersionKeys[] = {
    SigmaVec("relative_position_sigma3_m", "m", 1e5),
    SigmaVec("relative_velocity_sigma3_m_per_s", "m/s", 100.0),
    SigmaVec("object_position_sigma3_m", "m", 1e6),
    SigmaVec("object_velocity_sigma3_m_per_s", "m/s", 1e3),
    Sigma("object_attitude_sigma3_rad", "rad", kMaxAngleSigma3_rad),
    Sigma("object_rate_sigma3_mrad_per_s", "mrad/s", 100.0),
    Sigma("chaser_attitude_sigma3_rad", "rad", kMaxAngleSigma3_rad),
    Sigma("chaser_rate_sigma3_mrad_per_s", "mrad/s", 100.0),
};

const KeySpec kDisturbanceKeys[] = {
    Enum("translational_model", kTranslationalModelChoices),
    Sigma("translational_downrange_sigma3_m_per_rev", "m/rev", 1e5),
    Sigma("rotational_sigma3_rad_per_rev", "rad/rev", 10.0),
};

const KeySpec kGyroKeys[] = {
    Sigma("bias_sigma3_deg_per_hr", "deg/h", 3600.0),
    Sigma("scale_factor_sigma3_ppm", "ppm", kMaxPpm),
    Sigma("misalignment_sigma3_mrad", "mrad", kMaxAngleSigma3_mrad),
    Sigma("random_walk_sigma3_mrad_per_sqrt_s", "mrad/√s", 100.0),
    Tau("parameter_time_constant_s"),
};

const KeySpec kStarCameraKeys[] = {
    Positive("interval_s", "s", kMinStep_s, kMaxDuration_s),
    Sigma("noise_sigma3_mrad", "mrad", kMaxAngleSigma3_mrad),
    Sigma("misalignment_sigma3_mrad", "mrad", kMaxAngleSigma3_mrad),
    Rotvec("mounting_rotvec_deg"),
    Tau("parameter_time_constant_s"),
};

const KeySpec kOpticalCameraKeys[] = {
    Positive("interval_s", "s", kMinStep_s, kMaxDuration_s),
    Sigma("noise_sigma3_mrad", "mrad", kMaxAngleSigma3_mrad),
    Sigma("misalignment_sigma3_mrad", "mrad", kMaxAngleSigma3_mrad),
    Vec("position_body_m", "m", -kMaxBodyOffset_m, kMaxBodyOffset_m),
    Rotvec("mounting_rotvec_deg"),
    Tau("parameter_time_constant_s"),
    Enum("tracking", kTrackingChoices),
    Optional(Sigma("feature_knowledge_sigma3_m", "m", kMaxBodyOffset_m)),
    Optional(Tables("features")),
};

// translational_3dof variants and sections (docs/models/translational.md).

const KeySpec kTranslationalSimulationKeys[] = {
    Positive("integration_step_s", "s", kMinStep_s, 1e3),
};

const KeySpec kCircularOrbitKeys[] = {
    Positive("altitude_km", "km", 100.0, 4e5),
    Range("inclination_deg", "deg", 0.0, 180.0),
    Num("raan_deg", "deg", -kMaxAngleDeg, kMaxAngleDeg),
    Num("arg_latitude_deg", "deg", -kMaxAngleDeg, kMaxAngleDeg),
};

const KeySpec kTruthKeys[] = {
    Enum("dynamics", kTruthDynamicsChoices),
};

const KeySpec kTranslationalInitialKeys[] = {
    Vec("position_lvlh_m", "m", -kMaxRelativePosition_m, kMaxRelativePosition_m),
    Vec("velocity_lvlh_m_per_s", "m/s", -kMaxRelativeVelocity_m_per_s,
        kMaxRelativeVelocity_m_per_s),
};

const KeySpec kTranslationalKnowledgeKeys[] = {
    SigmaVec("relative_position_sigma3_m", "m", 1e5),
    SigmaVec("relative_velocity_sigma3_m_per_s", "m/s", 100.0),
};

const KeySpec kTranslationalDispersionKeys[] = {
    SigmaVec("relative_position_sigma3_m", "m", 1e5),
    SigmaVec("relative_velocity_sigma3_m_per_s", "m/s", 100.0),
    SigmaVec("object_position_sigma3_m", "m", 1e6),
    SigmaVec("object_velocity_sigma3_m_per_s", "m/s", 1e3),
};

const KeySpec kTranslationalDisturbanceKeys[] = {
    Enum("translational_model", kTranslationalModelChoices),
    Sigma("translational_downrange_sigma3_m_per_rev", "m/rev", 1e5),
};

const KeySpec kRangeCameraKeys[] = {
    Positive("interval_s", "s", kMinStep_s, kMaxDuration_s),
    Sigma("range_noise_sigma3_m", "m", 1e5),
    Sigma("range_bias_sigma3_m", "m", 1e5),
    Tau("range_bias_time_constant_s"),
    Sigma("angle_noise_sigma3_mrad", "mrad", kMaxAngleSigma3_mrad),
    Sigma("angle_bias_sigma3_mrad", "mrad", kMaxAngleSigma3_mrad),
    Tau("angle_bias_time_constant_s"),
    KeySpec{.name = "residual_gate_sigma",
            .type = Type::kNumber,
            .unit = "σ",
            .check = Check::kPositiveOrInf,
            .lo = 1.0,
            .hi = 1e6},
};

const KeySpec kFeatureKeys[] = {
    Name("name"),
    Vec("position_object_m", "m", -kMaxBodyOffset_m, kMaxBodyOffset_m),
};

const KeySpec kThrusterKeys[] = {
    Sigma("direction_sigma3_mrad", "mrad", kMaxAngleSigma3_mrad),
    Sigma("bias_sigma3_mm_per_s", "mm/s", 1e4),
    Sigma("scale_factor_sigma3_ppm", "ppm", kMaxPpm),
    Sigma("noise_sigma3_mm_per_s", "mm/s", 1e4),
    Tau("parameter_time_constant_s"),
};

const KeySpec kWheelKeys[] = {
    Sigma("direction_sigma3_mrad", "mrad", kMaxAngleSigma3_mrad),
    Sigma("bias_sigma3_mN_m", "mN·m", 1e4),
    Sigma("scale_factor_sigma3_ppm", "ppm", kMaxPpm),
    Sigma("noise_sigma3_mN_m_sqrt_s", "mN·m·√s", 1e4),
    Tau("parameter_time_constant_s"),
};

const KeySpec kAttitudeControlKeys[] = {
    Positive("natural_frequency_rad_per_s", "rad/s", 1e-4, 10.0),
    Positive("damping_ratio", "-", 1e-3, 10.0),
    NonNegative("pointing_range_m", "m", kMaxRelativePosition_m),
    Rotvec("desired_offset_object_rotvec_deg"),
};

const KeySpec kTranslationControlKeys[] = {
    Positive("interval_s", "s", kMinStep_s, kMaxDuration_s),
    Positive("position_gain_per_s", "1/s", 1e-9, 100.0),
    Positive("velocity_gain", "-", 1e-9, 2.0),
};

const KeySpec kProximityKeys[] = {
    Time("start_t_s"),
    Positive("start_range_m", "m", 1e-3, kMaxRelativePosition_m),
    Positive("end_range_m", "m", 1e-3, kMaxRelativePosition_m),
    Positive("approach_speed_m_per_s", "m/s", 1e-6, 100.0),
    Vec("docking_port_object_m", "m", -kMaxBodyOffset_m, kMaxBodyOffset_m),
    UnitVec("approach_axis_object"),
    Vec("attach_point_chaser_m", "m", -kMaxBodyOffset_m, kMaxBodyOffset_m),
};

const KeySpec kManeuverCommonKeys[] = {
    Name("name"),
    Enum("kind", kManeuverKindChoices),
};

const KeySpec kCwTargetKeys[] = {
    Name("name"),        Enum("kind", kManeuverKindChoices),
    Time("t_s"),         Vec("aim_lvlh_m", "m", -kMaxRelativePosition_m, kMaxRelativePosition_m),
    Time("arrival_t_s"),
};

const KeySpec kCwMidcourseKeys[] = {
    Name("name"),
    Enum("kind", kManeuverKindChoices),
    Time("t_s"),
    Name("targeting"),
};

const KeySpec kNullVelocityKeys[] = {
    Name("name"),
    Enum("kind", kManeuverKindChoices),
    Name("targeting"),
};

const KeySpec kPlanningKeys[] = {
    Name("maneuver"),
    List("midcourse_options_min_before_arrival", "min", Check::kPositive, 1e-3,
         kMaxDuration_s / 60.0),
    Positive("arrival_position_dispersion_sigma3_m", "m", 1e-6, kMaxRelativePosition_m),
};

// Each value is then checked against the range of the key it replaces (check_study).
const KeySpec kStudyKeys[] = {
    Str("description"),
    Name("key"),
    List("values", "the unit of the key", Check::kRange, -1e300, 1e300),
};

// ---------------------------------------------------------------------------------------------
// Section readers: file units and 3σ → SI and 1σ.

using units::sigma3_to_sigma;

template <typename E>
E choice(const TableReader& t, std::string_view key, std::span<const std::string_view> choices) {
  const std::string value = t.string(key);
  for (std::size_t i = 0; i < choices.size(); ++i) {
    if (choices[i] == value) return static_cast<E>(i);
  }
  throw std::logic_error("scenario schema: enum value passed validation but is unknown");
}

double percent_sigma(const TableReader& t, std::string_view key) {
  return units::percent_to_fraction(sigma3_to_sigma(t.number(key)));
}
double ppm_sigma(const TableReader& t, std::string_view key) {
  return units::ppm_to_fraction(sigma3_to_sigma(t.number(key)));
}
double mrad_sigma(const TableReader& t, std::string_view key) {
  return units::mrad_to_rad(sigma3_to_sigma(t.number(key)));
}
Eigen::Vector3d rotvec_rad(const TableReader& t, std::string_view key) {
  return t.vec3(key) * units::deg_to_rad(1.0);
}

void read_timeline(const TableReader& t, Scenario& out) {
  out.timeline.duration_s = t.number("duration_s");
  out.timeline.output_interval_s = t.number("output_interval_s");
  out.timeline.key_times.clear();
  for (const TableReader& k : t.tables("key_times", kKeyTimeKeys)) {
    KeyTime kt;
    kt.name = k.string("name");
    const bool has_t = k.has("t_s");
    const bool has_event = k.has("event");
    const bool has_side = k.has("side");
    if (has_t && (has_event || has_side)) {
      k.fail_key(has_event ? "event" : "side", "either t_s, or event and side (not both)",
                 "t_s as well",
                 fmt::format("key '{}': a key time has either t_s, or event and side, not both",
                             k.key_path(has_event ? "event" : "side")));
    }
    if (has_t) {
      kt.t_s = k.number("t_s");
      kt.side = EventSide::kNone;
    } else {
      if (!has_event) k.fail_missing("event", "a maneuver name (or give t_s instead)");
      if (!has_side) k.fail_missing("side", "one of \"before\" or \"after\"");
      kt.event = k.string("event");
      kt.side = k.string("side") == kSideChoices[0] ? EventSide::kBefore : EventSide::kAfter;
    }
    out.timeline.key_times.push_back(std::move(kt));
  }
}

void read_simulation(const TableReader& t, Scenario& out) {
  out.simulation.integration_step_s = t.number("integration_step_s");
  out.simulation.covariance_step_s = t.number("covariance_step_s");
}

void read_orbit(const TableReader& t, Scenario& out) {
  out.orbit.altitude_m = units::km_to_m(t.number("altitude_km"));
  out.orbit.eccentricity = t.number("eccentricity");
  out.orbit.inclination_rad = units::deg_to_rad(t.number("inclination_deg"));
  out.orbit.raan_rad = units::deg_to_rad(t.number("raan_deg"));
  out.orbit.arg_perigee_rad = units::deg_to_rad(t.number("arg_perigee_deg"));
  out.orbit.arg_latitude_rad = units::deg_to_rad(t.number("arg_latitude_deg"));
}

void read_environment(const TableReader& t, Scenario& out) {
  out.environment.mu_m3_per_s2 = t.number("mu_m3_per_s2");
  out.environment.earth_radius_m = t.number("earth_radius_m");
  out.environment.j2 = t.number("j2");
}

void read_atmosphere(const TableReader& t, Scenario& out) {
  Atmosphere& a = out.environment.atmosphere;
  a.reference_altitude_m = units::km_to_m(t.number("reference_altitude_km"));
  a.reference_density_kg_per_m3 = t.number("reference_density_kg_per_m3");
  a.scale_height_m = units::km_to_m(t.number("scale_height_km"));
  a.density_sigma = percent_sigma(t, "density_sigma3_percent");
  a.scale_height_sigma = percent_sigma(t, "scale_height_sigma3_percent");
  a.time_constant_s = t.number("time_constant_s");
}

void read_vehicle(const TableReader& t, Vehicle& v) {
  v.mass_kg = t.number("mass_kg");
  v.inertia_kg_m2 = t.mat3("inertia_kg_m2");
  v.drag_coefficient = t.number("drag_coefficient");
  v.drag_area_m2 = t.number("drag_area_m2");
  v.center_of_pressure_body_m = t.vec3("center_of_pressure_body_m");
  v.aero.drag_coefficient_sigma = percent_sigma(t, "drag_coefficient_sigma3_percent");
  v.aero.drag_area_sigma = percent_sigma(t, "drag_area_sigma3_percent");
  v.aero.cp_scale_factor_sigma = percent_sigma(t, "cp_scale_factor_sigma3_percent");
  v.aero.cp_direction_sigma_rad = mrad_sigma(t, "cp_direction_sigma3_mrad");
  v.aero.cp_bias_sigma_m = sigma3_to_sigma(t.number("cp_bias_sigma3_m"));
  v.aero.time_constant_s = t.number("aero_time_constant_s");
  v.aero.unmodeled_accel_psd_m2_per_s3 = t.number("unmodeled_aero_accel_psd_m2_per_s3");
}

void read_initial(const TableReader& t, Scenario& out) {
  out.initial.position_lvlh_m = t.vec3("position_lvlh_m");
  out.initial.velocity_lvlh_m_per_s = t.vec3("velocity_lvlh_m_per_s");
  out.initial.object_attitude_lvlh_rotvec_rad = rotvec_rad(t, "object_attitude_lvlh_rotvec_deg");
  out.initial.object_rate_wrt_lvlh_rad_per_s =
      t.vec3("object_rate_wrt_lvlh_deg_per_s") * units::deg_to_rad(1.0);
}

void read_knowledge_common(const TableReader& t, InitialKnowledge& k) {
  k.relative_position_sigma_m = t.vec3("relative_position_sigma3_m") / 3.0;
  k.relative_velocity_sigma_m_per_s = t.vec3("relative_velocity_sigma3_m_per_s") / 3.0;
  k.object_position_sigma_m = t.vec3("object_position_sigma3_m") / 3.0;
  k.object_velocity_sigma_m_per_s = t.vec3("object_velocity_sigma3_m_per_s") / 3.0;
  k.object_attitude_sigma_rad = sigma3_to_sigma(t.number("object_attitude_sigma3_rad"));
  k.object_rate_sigma_rad_per_s =
      units::mrad_per_s_to_rad_per_s(sigma3_to_sigma(t.number("object_rate_sigma3_mrad_per_s")));
  k.chaser_attitude_sigma_rad = sigma3_to_sigma(t.number("chaser_attitude_sigma3_rad"));
}

void read_dispersion(const TableReader& t, Scenario& out) {
  InitialDispersion& d = out.errors.initial_dispersion;
  read_knowledge_common(t, d);
  d.chaser_rate_sigma_rad_per_s =
      units::mrad_per_s_to_rad_per_s(sigma3_to_sigma(t.number("chaser_rate_sigma3_mrad_per_s")));
}

void read_translational_simulation(const TableReader& t, Scenario& out) {
  // One driver step for both engines (the system's max step): the LinCov step is the same.
  out.simulation.integration_step_s = t.number("integration_step_s");
  out.simulation.covariance_step_s = out.simulation.integration_step_s;
}

void read_circular_orbit(const TableReader& t, Scenario& out) {
  out.orbit.altitude_m = units::km_to_m(t.number("altitude_km"));
  out.orbit.eccentricity = 0.0;
  out.orbit.inclination_rad = units::deg_to_rad(t.number("inclination_deg"));
  out.orbit.raan_rad = units::deg_to_rad(t.number("raan_deg"));
  out.orbit.arg_perigee_rad = 0.0;
  out.orbit.arg_latitude_rad = units::deg_to_rad(t.number("arg_latitude_deg"));
}

void read_truth(const TableReader& t, Scenario& out) {
  out.truth = TruthModel{choice<TruthDynamics>(t, "dynamics", kTruthDynamicsChoices)};
}

void read_translational_initial(const TableReader& t, Scenario& out) {
  out.initial = InitialState{};
  out.initial.position_lvlh_m = t.vec3("position_lvlh_m");
  out.initial.velocity_lvlh_m_per_s = t.vec3("velocity_lvlh_m_per_s");
}

void read_translational_dispersion(const TableReader& t, Scenario& out) {
  InitialDispersion& d = out.errors.initial_dispersion;
  d = InitialDispersion{};
  d.relative_position_sigma_m = t.vec3("relative_position_sigma3_m") / 3.0;
  d.relative_velocity_sigma_m_per_s = t.vec3("relative_velocity_sigma3_m_per_s") / 3.0;
  d.object_position_sigma_m = t.vec3("object_position_sigma3_m") / 3.0;
  d.object_velocity_sigma_m_per_s = t.vec3("object_velocity_sigma3_m_per_s") / 3.0;
}

void read_translational_knowledge(const TableReader& t, Scenario& out) {
  InitialKnowledge& k = out.errors.initial_knowledge;
  k = InitialKnowledge{};
  k.relative_position_sigma_m = t.vec3("relative_position_sigma3_m") / 3.0;
  k.relative_velocity_sigma_m_per_s = t.vec3("relative_velocity_sigma3_m_per_s") / 3.0;
}

void read_translational_disturbances(const TableReader& t, Scenario& out) {
  Disturbances& d = out.errors.disturbances;
  d.translational_model =
      choice<TranslationalDisturbanceModel>(t, "translational_model", kTranslationalModelChoices);
  d.translational_downrange_sigma_m_per_rev =
      sigma3_to_sigma(t.number("translational_downrange_sigma3_m_per_rev"));
  d.rotational_sigma_rad_per_rev = 0.0;
}

void read_range_camera(const TableReader& t, Scenario& out) {
  RangeCamera c;
  c.interval_s = t.number("interval_s");
  c.range_noise_sigma_m = sigma3_to_sigma(t.number("range_noise_sigma3_m"));
  c.range_bias_sigma_m = sigma3_to_sigma(t.number("range_bias_sigma3_m"));
  c.range_bias_time_constant_s = t.number("range_bias_time_constant_s");
  c.angle_noise_sigma_rad = mrad_sigma(t, "angle_noise_sigma3_mrad");
  c.angle_bias_sigma_rad = mrad_sigma(t, "angle_bias_sigma3_mrad");
  c.angle_bias_time_constant_s = t.number("angle_bias_time_constant_s");
  c.residual_gate_sigma = t.number("residual_gate_sigma");
  out.sensors.range_camera = c;
}

void read_knowledge(const TableReader& t, Scenario& out) {
  read_knowledge_common(t, out.errors.initial_knowledge);
}

void read_disturbances(const TableReader& t, Scenario& out) {
  Disturbances& d = out.errors.disturbances;
  d.translational_model =
      choice<TranslationalDisturbanceModel>(t, "translational_model", kTranslationalModelChoices);
  d.translational_downrange_sigma_m_per_rev =
      sigma3_to_sigma(t.number("translational_downrange_sigma3_m_per_rev"));
  d.rotational_sigma_rad_per_rev = sigma3_to_sigma(t.number("rotational_sigma3_rad_per_rev"));
}

void read_gyro(const TableReader& t, Scenario& out) {
  Gyro g;
  g.bias_sigma_rad_per_s =
      units::deg_per_hr_to_rad_per_s(sigma3_to_sigma(t.number("bias_sigma3_deg_per_hr")));
  g.scale_factor_sigma = ppm_sigma(t, "scale_factor_sigma3_ppm");
  g.misalignment_sigma_rad = mrad_sigma(t, "misalignment_sigma3_mrad");
  g.random_walk_sigma_rad_per_sqrt_s = units::mrad_per_sqrt_s_to_rad_per_sqrt_s(
      sigma3_to_sigma(t.number("random_walk_sigma3_mrad_per_sqrt_s")));
  g.random_walk_psd_rad2_per_s =
      g.random_walk_sigma_rad_per_sqrt_s * g.random_walk_sigma_rad_per_sqrt_s;
  g.parameter_time_constant_s = t.number("parameter_time_constant_s");
  out.sensors.gyro = g;
}

void read_star_camera(const TableReader& t, Scenario& out) {
  StarCamera c;
  c.interval_s = t.number("interval_s");
  c.noise_sigma_rad = mrad_sigma(t, "noise_sigma3_mrad");
  c.misalignment_sigma_rad = mrad_sigma(t, "misalignment_sigma3_mrad");
  c.mounting_rotvec_rad = rotvec_rad(t, "mounting_rotvec_deg");
  c.parameter_time_constant_s = t.number("parameter_time_constant_s");
  out.sensors.star_camera = c;
}

void read_optical_camera(const TableReader& t, Scenario& out) {
  OpticalCamera c;
  c.interval_s = t.number("interval_s");
  c.noise_sigma_rad = mrad_sigma(t, "noise_sigma3_mrad");
  c.misalignment_sigma_rad = mrad_sigma(t, "misalignment_sigma3_mrad");
  c.position_body_m = t.vec3("position_body_m");
  c.mounting_rotvec_rad = rotvec_rad(t, "mounting_rotvec_deg");
  c.parameter_time_constant_s = t.number("parameter_time_constant_s");
  c.tracking = choice<TrackingMode>(t, "tracking", kTrackingChoices);
  if (c.tracking == TrackingMode::kCenter) {
    for (const std::string_view key : {"feature_knowledge_sigma3_m", "features"}) {
      if (t.has(key)) {
        t.fail_key(key, "no such key with tracking = \"center\"", "a value",
                   fmt::format("key '{}' is used only with tracking = \"features\" (tracking is "
                               "\"center\")",
                               t.key_path(key)));
      }
    }
    c.feature_knowledge_sigma_m = 0.0;
  } else {
    if (!t.has("feature_knowledge_sigma3_m")) {
      t.fail_missing("feature_knowledge_sigma3_m",
                     "a non-negative number [m] (required with tracking = \"features\")");
    }
    if (!t.has("features")) {
      t.fail_missing("features",
                     "[[sensors.optical_camera.features]] entries (tracking = \"features\")");
    }
    c.feature_knowledge_sigma_m = sigma3_to_sigma(t.number("feature_knowledge_sigma3_m"));
    for (const TableReader& f : t.tables("features", kFeatureKeys)) {
      Feature feature;
      feature.name = f.string("name");
      for (const Feature& earlier : c.features) {
        if (earlier.name == feature.name) {
          f.fail_key("name", "a feature name not used by an earlier feature",
                     fmt::format("\"{}\"", feature.name));
        }
      }
      feature.position_object_m = f.vec3("position_object_m");
      c.features.push_back(std::move(feature));
    }
  }
  out.sensors.optical_camera = std::move(c);
}

void read_thrusters(const TableReader& t, Scenario& out) {
  Thrusters th;
  th.direction_sigma_rad = mrad_sigma(t, "direction_sigma3_mrad");
  th.bias_sigma_m_per_s =
      units::mm_per_s_to_m_per_s(sigma3_to_sigma(t.number("bias_sigma3_mm_per_s")));
  th.scale_factor_sigma = ppm_sigma(t, "scale_factor_sigma3_ppm");
  th.noise_sigma_m_per_s =
      units::mm_per_s_to_m_per_s(sigma3_to_sigma(t.number("noise_sigma3_mm_per_s")));
  th.parameter_time_constant_s = t.number("parameter_time_constant_s");
  out.actuators.thrusters = th;
}

void read_wheels(const TableReader& t, Scenario& out) {
  Wheels w;
  w.direction_sigma_rad = mrad_sigma(t, "direction_sigma3_mrad");
  w.bias_sigma_n_m = units::mn_m_to_n_m(sigma3_to_sigma(t.number("bias_sigma3_mN_m")));
  w.scale_factor_sigma = ppm_sigma(t, "scale_factor_sigma3_ppm");
  w.noise_sigma_n_m_sqrt_s =
      units::mn_m_sqrt_s_to_n_m_sqrt_s(sigma3_to_sigma(t.number("noise_sigma3_mN_m_sqrt_s")));
  w.noise_psd_n2_m2_s = w.noise_sigma_n_m_sqrt_s * w.noise_sigma_n_m_sqrt_s;
  w.parameter_time_constant_s = t.number("parameter_time_constant_s");
  out.actuators.wheels = w;
}

void read_attitude_control(const TableReader& t, Scenario& out) {
  AttitudeControl a;
  a.natural_frequency_rad_per_s = t.number("natural_frequency_rad_per_s");
  a.damping_ratio = t.number("damping_ratio");
  a.pointing_range_m = t.number("pointing_range_m");
  a.desired_offset_object_rotvec_rad = rotvec_rad(t, "desired_offset_object_rotvec_deg");
  out.control.attitude = a;
}

void read_translation_control(const TableReader& t, Scenario& out) {
  TranslationControl c;
  c.interval_s = t.number("interval_s");
  c.position_gain_per_s = t.number("position_gain_per_s");
  c.velocity_gain = t.number("velocity_gain");
  out.control.translation = c;
}

void read_proximity(const TableReader& t, Scenario& out) {
  Proximity p;
  p.start_t_s = t.number("start_t_s");
  p.start_range_m = t.number("start_range_m");
  p.end_range_m = t.number("end_range_m");
  p.approach_speed_m_per_s = t.number("approach_speed_m_per_s");
  p.docking_port_object_m = t.vec3("docking_port_object_m");
  p.approach_axis_object = t.vec3("approach_axis_object");
  p.attach_point_chaser_m = t.vec3("attach_point_chaser_m");
  if (!(p.end_range_m < p.start_range_m)) {
    t.fail_key("end_range_m", fmt::format("a range below start_range_m = {} [m]", p.start_range_m),
               fmt::format("{}", p.end_range_m));
  }
  out.proximity = p;
}

void read_planning(const TableReader& t, Scenario& out) {
  Planning p;
  p.maneuver = t.string("maneuver");
  const std::vector<double> options = t.number_list("midcourse_options_min_before_arrival");
  for (std::size_t i = 0; i < options.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (options[j] == options[i]) {
        t.context().fail(
            fmt::format("{}[{}]", t.key_path("midcourse_options_min_before_arrival"), i),
            "a value not listed before", fmt::format("{}", options[i]),
            fmt::format("key '{}' element [{}]: expected a value not listed before, "
                        "found {} again",
                        t.key_path("midcourse_options_min_before_arrival"), i, options[i]));
      }
    }
    p.options_before_arrival_s.push_back(units::min_to_s(options[i]));
  }
  p.arrival_position_dispersion_sigma_m =
      sigma3_to_sigma(t.number("arrival_position_dispersion_sigma3_m"));
  out.planning = p;
}

void read_study(const TableReader& t, Scenario& out) {
  Study s;
  s.description = t.string("description");
  s.key = t.string("key");
  s.values = t.number_list("values");
  out.study = s;
}

// ---------------------------------------------------------------------------------------------
// Registries

const SectionDef kSections[] = {
    {"scenario", kScenarioKeys, nullptr},  // read first, by read_scenario_info()
    {"timeline", kTimelineKeys, &read_timeline},
    {"simulation", kSimulationKeys, &read_simulation},
    {"orbit", kOrbitKeys, &read_orbit},
    {"environment", kEnvironmentKeys, &read_environment},
    {"environment.atmosphere", kAtmosphereKeys, &read_atmosphere},
    {"object", kVehicleKeys, [](const TableReader& t, Scenario& s) { read_vehicle(t, s.object); }},
    {"chaser", kVehicleKeys, [](const TableReader& t, Scenario& s) { read_vehicle(t, s.chaser); }},
    {"initial", kInitialKeys, &read_initial},
    {"errors", {}, nullptr},
    {"errors.initial_dispersion", kDispersionKeys, &read_dispersion},
    {"errors.initial_knowledge", kKnowledgeKeys, &read_knowledge},
    {"errors.disturbances", kDisturbanceKeys, &read_disturbances},
    {"sensors", {}, nullptr},
    {"sensors.gyro", kGyroKeys, &read_gyro},
    {"sensors.star_camera", kStarCameraKeys, &read_star_camera},
    {"sensors.optical_camera", kOpticalCameraKeys, &read_optical_camera},
    {"actuators", {}, nullptr},
    {"actuators.thrusters", kThrusterKeys, &read_thrusters},
    {"actuators.wheels", kWheelKeys, &read_wheels},
    {"control", {}, nullptr},
    {"control.attitude", kAttitudeControlKeys, &read_attitude_control},
    {"control.translation", kTranslationControlKeys, &read_translation_control},
    {"proximity", kProximityKeys, &read_proximity},
    {"planning", kPlanningKeys, &read_planning},
    {"study", kStudyKeys, &read_study},
    // translational_3dof: its own sections, and variants of shared ones with fewer keys.
    {"simulation", kTranslationalSimulationKeys, &read_translational_simulation, "translational",
     "both engines share one driver step, integration_step_s"},
    {"orbit", kCircularOrbitKeys, &read_circular_orbit, "circular",
     "the translational system's orbit is circular"},
    {"truth", kTruthKeys, &read_truth},
    {"initial", kTranslationalInitialKeys, &read_translational_initial, "translational",
     "a translation-only system has no attitude"},
    {"errors.initial_dispersion", kTranslationalDispersionKeys, &read_translational_dispersion,
     "translational", "a translation-only system has no attitude"},
    {"errors.initial_knowledge", kTranslationalKnowledgeKeys, &read_translational_knowledge,
     "translational",
     "the translational filter estimates the relative state and sensor biases only"},
    {"errors.disturbances", kTranslationalDisturbanceKeys, &read_translational_disturbances,
     "translational", "a translation-only system has no rotational disturbance"},
    {"sensors.range_camera", kRangeCameraKeys, &read_range_camera},
};

constexpr Presence kReq = Presence::kRequired;
constexpr Presence kOpt = Presence::kOptional;

const SectionUse kRendezvous6DofSections[] = {
    {"scenario", kReq},
    {"timeline", kReq},
    {"simulation", kReq},
    {"orbit", kReq},
    {"environment", kReq},
    {"environment.atmosphere", kReq},
    {"object", kReq},
    {"chaser", kReq},
    {"initial", kReq},
    {"errors", kReq},
    {"errors.initial_dispersion", kReq},
    {"errors.initial_knowledge", kReq},
    {"errors.disturbances", kReq},
    {"sensors", kReq},
    {"sensors.gyro", kReq},
    {"sensors.star_camera", kReq},
    {"sensors.optical_camera", kReq},
    {"actuators", kReq},
    {"actuators.thrusters", kReq},
    {"actuators.wheels", kReq},
    {"control", kReq},
    {"control.attitude", kReq},
    {"control.translation", kOpt},
    {"proximity", kOpt},
    {"planning", kOpt},
    {"study", kOpt},
};

constexpr std::string_view kTr = "translational";

const SectionUse kTranslational3DofSections[] = {
    {"scenario", kReq},
    {"timeline", kReq},
    {"simulation", kReq, kTr},
    {"orbit", kReq, "circular"},
    {"environment", kReq},
    {"truth", kReq},
    {"initial", kReq, kTr},
    {"errors", kReq},
    {"errors.initial_dispersion", kReq, kTr},
    {"errors.initial_knowledge", kReq, kTr},
    {"errors.disturbances", kReq, kTr},
    {"sensors", kReq},
    {"sensors.range_camera", kReq},
    {"actuators", kReq},
    {"actuators.thrusters", kReq},
    {"study", kOpt},
};

const SystemDef kSystems[] = {
    {"rendezvous_6dof",
     "two-vehicle 6-DOF rendezvous: gyro, star camera, optical tracking camera, impulsive "
     "thrusters, momentum wheels (Geller 2006, Secs. III-IV)",
     SystemKind::kRendezvous6Dof, kRendezvous6DofSections},
    {"translational_3dof",
     "chaser relative to a passive object, translation only: range + focal-plane-angle sensor, "
     "impulsive thrusters, CW-targeted maneuvers (docs/models/translational.md)",
     SystemKind::kTranslational3Dof, kTranslational3DofSections},
};

}  // namespace

std::span<const SectionDef> all_sections() { return kSections; }

const SectionDef* find_section(std::string_view path, std::string_view variant) {
  for (const SectionDef& s : kSections) {
    if (s.path == path && s.variant == variant) return &s;
  }
  return nullptr;
}

std::span<const SystemDef> all_systems() { return kSystems; }

const SystemDef* find_system(std::string_view name) {
  for (const SystemDef& s : kSystems) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

std::span<const KeySpec> root_keys() { return kRootKeys; }
std::span<const KeySpec> scenario_section_keys() { return kScenarioKeys; }
std::span<const KeySpec> key_time_keys() { return kKeyTimeKeys; }
std::span<const KeySpec> feature_keys() { return kFeatureKeys; }
std::span<const KeySpec> maneuver_common_keys() { return kManeuverCommonKeys; }

std::span<const KeySpec> maneuver_keys(ManeuverKind kind) {
  switch (kind) {
    case ManeuverKind::kCwTarget:
      return kCwTargetKeys;
    case ManeuverKind::kCwMidcourse:
      return kCwMidcourseKeys;
    case ManeuverKind::kNullVelocity:
      return kNullVelocityKeys;
  }
  return kManeuverCommonKeys;
}

void read_scenario_info(const TableReader& t, Scenario& out) {
  out.info.name = t.string("name");
  out.info.description = t.string("description");
  out.info.system_name = t.string("system");
  out.info.system = find_system(out.info.system_name)->kind;
  out.info.filter = choice<FilterMode>(t, "filter", kFilterChoices);
  out.info.iekf_iterations = kDefaultIekfIterations;
  if (t.has("iekf_iterations")) {
    const double n = t.number("iekf_iterations");
    if (n != std::floor(n)) {
      t.fail_key("iekf_iterations",
                 fmt::format("an integer number of iterations, 1 to {}", kMaxIekfIterations),
                 fmt::format("{:g}", n));
    }
    out.info.iekf_iterations = static_cast<int>(n);
  }
}

void read_maneuvers(const TableReader& root, Scenario& out) {
  out.maneuvers.clear();
  for (TableReader m : root.tables("maneuvers", kManeuverCommonKeys, /*check_keys=*/false)) {
    // The kind decides the key set: validate it first, then check the keys against its set.
    Maneuver man;
    man.kind = choice<ManeuverKind>(m, "kind", kManeuverKindChoices);
    m.check_keys(maneuver_keys(man.kind));
    man.name = m.string("name");
    switch (man.kind) {
      case ManeuverKind::kCwTarget:
        man.t_s = m.number("t_s");
        man.aim_lvlh_m = m.vec3("aim_lvlh_m");
        man.arrival_t_s = m.number("arrival_t_s");
        man.targeting = man.name;
        break;
      case ManeuverKind::kCwMidcourse:
        man.t_s = m.number("t_s");
        man.targeting = m.string("targeting");
        break;
      case ManeuverKind::kNullVelocity:
        man.targeting = m.string("targeting");
        break;
    }
    out.maneuvers.push_back(std::move(man));
  }
}

}  // namespace schema

// ---------------------------------------------------------------------------------------------
// Public registry queries

std::vector<std::string> known_systems() {
  std::vector<std::string> out;
  for (const schema::SystemDef& s : schema::all_systems()) out.emplace_back(s.name);
  return out;
}

std::vector<std::string> scenario_keys(std::string_view system) {
  const schema::SystemDef* sys = schema::find_system(system);
  if (sys == nullptr) {
    throw std::invalid_argument(fmt::format("scenario_keys: unknown system '{}'", system));
  }
  std::vector<std::string> out;
  const auto add_keys = [&out](const std::string& prefix, std::span<const schema::KeySpec> keys) {
    for (const schema::KeySpec& k : keys) {
      const std::string full =
          prefix.empty() ? std::string(k.name) : prefix + "." + std::string(k.name);
      out.push_back(full);
      if (full == "timeline.key_times") {
        for (const schema::KeySpec& e : schema::key_time_keys()) {
          out.push_back(full + "[]." + std::string(e.name));
        }
      } else if (full == "sensors.optical_camera.features") {
        for (const schema::KeySpec& e : schema::feature_keys()) {
          out.push_back(full + "[]." + std::string(e.name));
        }
      } else if (full == "maneuvers") {
        for (const ManeuverKind kind :
             {ManeuverKind::kCwTarget, ManeuverKind::kCwMidcourse, ManeuverKind::kNullVelocity}) {
          for (const schema::KeySpec& e : schema::maneuver_keys(kind)) {
            const std::string entry = full + "[]." + std::string(e.name);
            if (std::find(out.begin(), out.end(), entry) == out.end()) out.push_back(entry);
          }
        }
      }
    }
  };
  // In the system's reading order (parents before children), each use's definition.
  for (const schema::SectionUse& u : sys->sections) {
    const schema::SectionDef* s = schema::find_section(u.path, u.variant);
    out.emplace_back(s->path);
    add_keys(std::string(s->path), s->keys);
  }
  add_keys("", schema::root_keys());
  return out;
}

std::vector<ErrorKey> scenario_error_keys(std::string_view system) {
  const schema::SystemDef* sys = schema::find_system(system);
  if (sys == nullptr) {
    throw std::invalid_argument(fmt::format("scenario_error_keys: unknown system '{}'", system));
  }
  std::vector<ErrorKey> out;
  for (const schema::SectionUse& u : sys->sections) {
    const schema::SectionDef* s = schema::find_section(u.path, u.variant);
    for (const schema::KeySpec& k : s->keys) {
      if (k.error_power > 0) {
        out.push_back(ErrorKey{.key = std::string(s->path) + "." + std::string(k.name),
                               .power = k.error_power,
                               .hi = k.hi,
                               .required = k.required,
                               .components = k.type == schema::Type::kVec3 ? 3 : 1});
      }
    }
  }
  return out;
}

}  // namespace lincov_mc::core
