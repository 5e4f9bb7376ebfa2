// The translational_3dof system's scenario schema (translational_sections.hpp): its sections'
// keys and readers, the values it derives and its part of describe().

#include <fmt/format.h>

#include <stdexcept>

#include "lincov_mc/core/units.hpp"
#include "lincov_mc/systems/translational_sections.hpp"
#include "section_io.hpp"

namespace lincov_mc::systems {

namespace {

namespace schema = core::schema;
using core::Scenario;
using units::sigma3_to_sigma;
using namespace core::schema;  // the key constructors and bounds, readers, texts

constexpr std::string_view kTruthDynamicsChoices[] = {"two_body_j2", "cw"};

// ---------------------------------------------------------------------------------------------
// Keys: the system's own sections, and its own definitions of [simulation] and [orbit], which
// refuse the keys core's definitions have and this system does not use.

const KeySpec kSimulationKeys[] = {
    Positive("integration_step_s", "s", kMinStep_s, 1e3),
};
constexpr std::string_view kSimulationRefused[] = {"covariance_step_s"};

const KeySpec kCircularOrbitKeys[] = {
    Positive("altitude_km", "km", 100.0, 4e5),
    Range("inclination_deg", "deg", 0.0, 180.0),
    Num("raan_deg", "deg", -kMaxAngleDeg, kMaxAngleDeg),
    Num("arg_latitude_deg", "deg", -kMaxAngleDeg, kMaxAngleDeg),
};
constexpr std::string_view kOrbitRefused[] = {"eccentricity", "arg_perigee_deg"};

const KeySpec kTruthKeys[] = {
    Enum("dynamics", kTruthDynamicsChoices),
};

const KeySpec kInitialKeys[] = {
    Vec("position_lvlh_m", "m", -kMaxRelativePosition_m, kMaxRelativePosition_m),
    Vec("velocity_lvlh_m_per_s", "m/s", -kMaxRelativeVelocity_m_per_s,
        kMaxRelativeVelocity_m_per_s),
};
constexpr std::string_view kInitialRefused[] = {"object_attitude_lvlh_rotvec_deg",
                                                "object_rate_wrt_lvlh_deg_per_s"};

const KeySpec kKnowledgeKeys[] = {
    SigmaVec("relative_position_sigma3_m", "m", 1e5),
    SigmaVec("relative_velocity_sigma3_m_per_s", "m/s", 100.0),
};
constexpr std::string_view kKnowledgeRefused[] = {
    "object_position_sigma3_m", "object_velocity_sigma3_m_per_s", "object_attitude_sigma3_rad",
    "object_rate_sigma3_mrad_per_s", "chaser_attitude_sigma3_rad"};

const KeySpec kDispersionKeys[] = {
    SigmaVec("relative_position_sigma3_m", "m", 1e5),
    SigmaVec("relative_velocity_sigma3_m_per_s", "m/s", 100.0),
    SigmaVec("object_position_sigma3_m", "m", 1e6),
    SigmaVec("object_velocity_sigma3_m_per_s", "m/s", 1e3),
};
constexpr std::string_view kDispersionRefused[] = {
    "object_attitude_sigma3_rad", "object_rate_sigma3_mrad_per_s", "chaser_attitude_sigma3_rad",
    "chaser_rate_sigma3_mrad_per_s"};

const KeySpec kDisturbanceKeys[] = {
    Enum("translational_model", section_io::translational_model_choices()),
    Sigma("translational_downrange_sigma3_m_per_rev", "m/rev", 1e5),
};
constexpr std::string_view kDisturbanceRefused[] = {"rotational_sigma3_rad_per_rev"};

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

// ---------------------------------------------------------------------------------------------
// Readers

TranslationalSection& own(Scenario& s) { return translational_section(s); }

void read_simulation(const TableReader& t, Scenario& s) {
  // One driver step for both engines (the system's max step): the LinCov step is the same.
  s.simulation.integration_step_s = t.number("integration_step_s");
  s.simulation.covariance_step_s = s.simulation.integration_step_s;
}

void read_circular_orbit(const TableReader& t, Scenario& s) {
  s.orbit.altitude_m = units::km_to_m(t.number("altitude_km"));
  s.orbit.eccentricity = 0.0;
  s.orbit.inclination_rad = units::deg_to_rad(t.number("inclination_deg"));
  s.orbit.raan_rad = units::deg_to_rad(t.number("raan_deg"));
  s.orbit.arg_perigee_rad = 0.0;
  s.orbit.arg_latitude_rad = units::deg_to_rad(t.number("arg_latitude_deg"));
}

void read_truth(const TableReader& t, Scenario& s) {
  own(s).truth = TruthModel{choice<TruthDynamics>(t, "dynamics", kTruthDynamicsChoices)};
}

void read_initial(const TableReader& t, Scenario& s) {
  own(s).initial.position_lvlh_m = t.vec3("position_lvlh_m");
  own(s).initial.velocity_lvlh_m_per_s = t.vec3("velocity_lvlh_m_per_s");
}

void read_dispersion(const TableReader& t, Scenario& s) {
  InitialDispersion& d = own(s).errors.initial_dispersion;
  d = InitialDispersion{};
  d.relative_position_sigma_m = t.vec3("relative_position_sigma3_m") / 3.0;
  d.relative_velocity_sigma_m_per_s = t.vec3("relative_velocity_sigma3_m_per_s") / 3.0;
  d.object_position_sigma_m = t.vec3("object_position_sigma3_m") / 3.0;
  d.object_velocity_sigma_m_per_s = t.vec3("object_velocity_sigma3_m_per_s") / 3.0;
}

void read_knowledge(const TableReader& t, Scenario& s) {
  InitialKnowledge& k = own(s).errors.initial_knowledge;
  k = InitialKnowledge{};
  k.relative_position_sigma_m = t.vec3("relative_position_sigma3_m") / 3.0;
  k.relative_velocity_sigma_m_per_s = t.vec3("relative_velocity_sigma3_m_per_s") / 3.0;
}

void read_disturbances(const TableReader& t, Scenario& s) {
  own(s).errors.disturbances = section_io::read_disturbances(t, /*rotational=*/false);
}

void read_range_camera(const TableReader& t, Scenario& s) {
  RangeCamera& c = own(s).range_camera;
  c.interval_s = t.number("interval_s");
  c.range_noise_sigma_m = sigma3_to_sigma(t.number("range_noise_sigma3_m"));
  c.range_bias_sigma_m = sigma3_to_sigma(t.number("range_bias_sigma3_m"));
  c.range_bias_time_constant_s = t.number("range_bias_time_constant_s");
  c.angle_noise_sigma_rad = mrad_sigma(t, "angle_noise_sigma3_mrad");
  c.angle_bias_sigma_rad = mrad_sigma(t, "angle_bias_sigma3_mrad");
  c.angle_bias_time_constant_s = t.number("angle_bias_time_constant_s");
  c.residual_gate_sigma = t.number("residual_gate_sigma");
}

void read_thrusters(const TableReader& t, Scenario& s) {
  own(s).thrusters = section_io::read_thrusters(t);
}

constexpr std::string_view kNoAttitude = "a translation-only system has no attitude";

const SectionDef kSections[] = {
    {"simulation", kSimulationKeys, &read_simulation, kSimulationRefused,
     "both engines share one driver step, integration_step_s"},
    {"orbit", kCircularOrbitKeys, &read_circular_orbit, kOrbitRefused,
     "the translational system's orbit is circular"},
    {"truth", kTruthKeys, &read_truth},
    {"initial", kInitialKeys, &read_initial, kInitialRefused, kNoAttitude},
    {"errors", {}, nullptr},
    {"errors.initial_dispersion", kDispersionKeys, &read_dispersion, kDispersionRefused,
     kNoAttitude},
    {"errors.initial_knowledge", kKnowledgeKeys, &read_knowledge, kKnowledgeRefused,
     "the translational filter estimates the relative state and sensor biases only"},
    {"errors.disturbances", kDisturbanceKeys, &read_disturbances, kDisturbanceRefused,
     "a translation-only system has no rotational disturbance"},
    {"sensors", {}, nullptr},
    {"sensors.range_camera", kRangeCameraKeys, &read_range_camera},
    {"actuators", {}, nullptr},
    {"actuators.thrusters", section_io::thruster_keys(), &read_thrusters},
};

constexpr Presence kReq = Presence::kRequired;
constexpr Presence kOpt = Presence::kOptional;

const SectionUse kUses[] = {
    {"scenario", kReq},
    {"timeline", kReq},
    {"simulation", kReq},
    {"orbit", kReq},
    {"environment", kReq},
    {"truth", kReq},
    {"initial", kReq},
    {"errors", kReq},
    {"errors.initial_dispersion", kReq},
    {"errors.initial_knowledge", kReq},
    {"errors.disturbances", kReq},
    {"sensors", kReq},
    {"sensors.range_camera", kReq},
    {"actuators", kReq},
    {"actuators.thrusters", kReq},
    {"study", kOpt},
};

// ---------------------------------------------------------------------------------------------
// Derived values, checks, describe()

void derive(const Context& /*ctx*/, Scenario& s) {
  section_io::derive_translational_disturbance(s.orbit, own(s).errors.disturbances);
}

void intervals(const Scenario& s, std::vector<std::pair<std::string, double>>& out) {
  out.emplace_back("sensors.range_camera.interval_s",
                   translational_section(s).range_camera.interval_s);
}

void check(const Context& /*ctx*/, const Scenario& /*s*/) {}

void describe_models(std::string& out, const Scenario& s) {
  const TranslationalSection& t = translational_section(s);
  out += fmt::format("Truth dynamics: {} ({})\n", to_string(t.truth.dynamics),
                     t.truth.dynamics == TruthDynamics::kTwoBodyJ2
                         ? "both vehicles inertial, point mass + J2"
                         : "chaser relative state by Clohessy-Wiltshire");
  out += "Initial state (t = 0; LVLH [downrange, crosstrack, altitude]):\n";
  out += fmt::format("  chaser position {} m (range {:.1f} m), velocity {} m/s\n",
                     vec_text(t.initial.position_lvlh_m), t.initial.position_lvlh_m.norm(),
                     vec_text(t.initial.velocity_lvlh_m_per_s));
  section_io::describe_initial_errors(out, t.errors, kDispersionKeys);
  out += "  (the object's inertial knowledge is not a navigation state of this system)\n";
  section_io::describe_translational_disturbance(out, t.errors.disturbances, kDisturbanceKeys);

  out += "Sensors (3σ):\n";
  const RangeCamera& c = t.range_camera;
  const std::span<const KeySpec> k = kRangeCameraKeys;
  out += fmt::format(
      "  range + focal-plane-angle camera, every {}: range noise {:g} m, bias {:g} m (τ {}); "
      "angle noise {:g} mrad, bias {:g} mrad (τ {}); residual gate {:g}σ\n",
      seconds_text(c.interval_s), in_file_unit(k, "range_noise_sigma3_m", c.range_noise_sigma_m),
      in_file_unit(k, "range_bias_sigma3_m", c.range_bias_sigma_m),
      tau_text(c.range_bias_time_constant_s),
      in_file_unit(k, "angle_noise_sigma3_mrad", c.angle_noise_sigma_rad),
      in_file_unit(k, "angle_bias_sigma3_mrad", c.angle_bias_sigma_rad),
      tau_text(c.angle_bias_time_constant_s), c.residual_gate_sigma);
  out += "Actuators (3σ):\n";
  section_io::describe_thrusters(out, t.thrusters);
}

void describe_phases(std::string& /*out*/, const Scenario& /*s*/) {}

// Bytes per output-grid point and per kept sample and point: 36 KB + 1.9 KB·N measured as for
// rendezvous_6dof with N = 5, 20 and 40 (translational.toml), doubled for margin.
const core::SystemSchema kSchema{
    .name = "translational_3dof",
    .summary =
        "chaser relative to a passive object, translation only: range + focal-plane-angle "
        "sensor, impulsive thrusters, CW-targeted maneuvers (docs/models/translational.md)",
    .sections = kUses,
    .own_sections = kSections,
    .make_section = &TranslationalSection::make,
    .derive = &derive,
    .intervals = &intervals,
    .check = &check,
    .describe_models = &describe_models,
    .describe_phases = &describe_phases,
    .point_cost = {72e3, 3.8e3},
    // One step serves both engines: the integration step's key sets the LinCov step.
    .covariance_step_key = "simulation.integration_step_s",
};

}  // namespace

const core::SystemSchema& translational_schema() { return kSchema; }

std::string_view to_string(TruthDynamics dynamics) {
  return kTruthDynamicsChoices[static_cast<int>(dynamics)];
}

}  // namespace lincov_mc::systems
