// The rendezvous_6dof system's scenario schema (rendezvous_sections.hpp): its sections' keys and
// readers, the values it derives, its cross-checks and its part of describe().

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <stdexcept>

#include "lincov_mc/core/rotation.hpp"
#include "lincov_mc/core/units.hpp"
#include "lincov_mc/systems/rendezvous_sections.hpp"
#include "section_io.hpp"

namespace lincov_mc::systems {

namespace {

namespace schema = core::schema;
using core::Scenario;
using units::sigma3_to_sigma;
using namespace core::schema;  // the key constructors and bounds, readers, texts

constexpr std::string_view kTrackingChoices[] = {"center", "features"};

// ---------------------------------------------------------------------------------------------
// Keys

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
    Enum("translational_model", section_io::translational_model_choices()),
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

const KeySpec kFeatureKeys[] = {
    Name("name"),
    Vec("position_object_m", "m", -kMaxBodyOffset_m, kMaxBodyOffset_m),
};

const ArrayKeys kOpticalCameraArrays[] = {{"features", kFeatureKeys}};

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

// ---------------------------------------------------------------------------------------------
// Readers: file units and 3σ → SI and 1σ.

RendezvousSection& own(Scenario& s) { return rendezvous_section(s); }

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

void read_object(const TableReader& t, Scenario& s) { read_vehicle(t, own(s).object); }
void read_chaser(const TableReader& t, Scenario& s) { read_vehicle(t, own(s).chaser); }

void read_initial(const TableReader& t, Scenario& s) {
  InitialState& in = own(s).initial;
  in.position_lvlh_m = t.vec3("position_lvlh_m");
  in.velocity_lvlh_m_per_s = t.vec3("velocity_lvlh_m_per_s");
  in.object_attitude_lvlh_rotvec_rad = rotvec_rad(t, "object_attitude_lvlh_rotvec_deg");
  in.object_rate_wrt_lvlh_rad_per_s =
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

void read_dispersion(const TableReader& t, Scenario& s) {
  InitialDispersion& d = own(s).errors.initial_dispersion;
  read_knowledge_common(t, d);
  d.chaser_rate_sigma_rad_per_s =
      units::mrad_per_s_to_rad_per_s(sigma3_to_sigma(t.number("chaser_rate_sigma3_mrad_per_s")));
}

void read_knowledge(const TableReader& t, Scenario& s) {
  read_knowledge_common(t, own(s).errors.initial_knowledge);
}

void read_disturbances(const TableReader& t, Scenario& s) {
  own(s).errors.disturbances = section_io::read_disturbances(t, /*rotational=*/true);
}

void read_gyro(const TableReader& t, Scenario& s) {
  Gyro& g = own(s).sensors.gyro;
  g.bias_sigma_rad_per_s =
      units::deg_per_hr_to_rad_per_s(sigma3_to_sigma(t.number("bias_sigma3_deg_per_hr")));
  g.scale_factor_sigma = ppm_sigma(t, "scale_factor_sigma3_ppm");
  g.misalignment_sigma_rad = mrad_sigma(t, "misalignment_sigma3_mrad");
  g.random_walk_sigma_rad_per_sqrt_s = units::mrad_per_sqrt_s_to_rad_per_sqrt_s(
      sigma3_to_sigma(t.number("random_walk_sigma3_mrad_per_sqrt_s")));
  g.random_walk_psd_rad2_per_s =
      g.random_walk_sigma_rad_per_sqrt_s * g.random_walk_sigma_rad_per_sqrt_s;
  g.parameter_time_constant_s = t.number("parameter_time_constant_s");
}

void read_star_camera(const TableReader& t, Scenario& s) {
  StarCamera& c = own(s).sensors.star_camera;
  c.interval_s = t.number("interval_s");
  c.noise_sigma_rad = mrad_sigma(t, "noise_sigma3_mrad");
  c.misalignment_sigma_rad = mrad_sigma(t, "misalignment_sigma3_mrad");
  c.mounting_rotvec_rad = rotvec_rad(t, "mounting_rotvec_deg");
  c.parameter_time_constant_s = t.number("parameter_time_constant_s");
}

void read_optical_camera(const TableReader& t, Scenario& s) {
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
  own(s).sensors.optical_camera = std::move(c);
}

void read_thrusters(const TableReader& t, Scenario& s) {
  own(s).actuators.thrusters = section_io::read_thrusters(t);
}

void read_wheels(const TableReader& t, Scenario& s) {
  Wheels& w = own(s).actuators.wheels;
  w.direction_sigma_rad = mrad_sigma(t, "direction_sigma3_mrad");
  w.bias_sigma_n_m = units::mn_m_to_n_m(sigma3_to_sigma(t.number("bias_sigma3_mN_m")));
  w.scale_factor_sigma = ppm_sigma(t, "scale_factor_sigma3_ppm");
  w.noise_sigma_n_m_sqrt_s =
      units::mn_m_sqrt_s_to_n_m_sqrt_s(sigma3_to_sigma(t.number("noise_sigma3_mN_m_sqrt_s")));
  w.noise_psd_n2_m2_s = w.noise_sigma_n_m_sqrt_s * w.noise_sigma_n_m_sqrt_s;
  w.parameter_time_constant_s = t.number("parameter_time_constant_s");
}

void read_attitude_control(const TableReader& t, Scenario& s) {
  AttitudeControl& a = own(s).control.attitude;
  a.natural_frequency_rad_per_s = t.number("natural_frequency_rad_per_s");
  a.damping_ratio = t.number("damping_ratio");
  a.pointing_range_m = t.number("pointing_range_m");
  a.desired_offset_object_rotvec_rad = rotvec_rad(t, "desired_offset_object_rotvec_deg");
}

void read_translation_control(const TableReader& t, Scenario& s) {
  TranslationControl c;
  c.interval_s = t.number("interval_s");
  c.position_gain_per_s = t.number("position_gain_per_s");
  c.velocity_gain = t.number("velocity_gain");
  own(s).control.translation = c;
}

void read_proximity(const TableReader& t, Scenario& s) {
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
  own(s).proximity = p;
}

const SectionDef kSections[] = {
    {"object", kVehicleKeys, &read_object},
    {"chaser", kVehicleKeys, &read_chaser},
    {"initial", kInitialKeys, &read_initial},
    {"errors", {}, nullptr},
    {"errors.initial_dispersion", kDispersionKeys, &read_dispersion},
    {"errors.initial_knowledge", kKnowledgeKeys, &read_knowledge},
    {"errors.disturbances", kDisturbanceKeys, &read_disturbances},
    {"sensors", {}, nullptr},
    {"sensors.gyro", kGyroKeys, &read_gyro},
    {"sensors.star_camera", kStarCameraKeys, &read_star_camera},
    {"sensors.optical_camera",
     kOpticalCameraKeys,
     &read_optical_camera,
     {},
     {},
     kOpticalCameraArrays},
    {"actuators", {}, nullptr},
    {"actuators.thrusters", section_io::thruster_keys(), &read_thrusters},
    {"actuators.wheels", kWheelKeys, &read_wheels},
    {"control", {}, nullptr},
    {"control.attitude", kAttitudeControlKeys, &read_attitude_control},
    {"control.translation", kTranslationControlKeys, &read_translation_control},
    {"proximity", kProximityKeys, &read_proximity},
};

constexpr Presence kReq = Presence::kRequired;
constexpr Presence kOpt = Presence::kOptional;

const SectionUse kUses[] = {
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

// ---------------------------------------------------------------------------------------------
// Derived values and cross-checks

void derive(const Context& /*ctx*/, Scenario& s) {
  RendezvousSection& r = own(s);
  Disturbances& d = r.errors.disturbances;
  section_io::derive_translational_disturbance(s.orbit, d);
  d.angular_accel_psd_rad2_per_s3 = units::double_integrator_psd_from_sigma_per_rev(
      d.rotational_sigma_rad_per_rev, s.orbit.period_s);
  d.object_torque_psd_n2_m2_s =
      r.object.inertia_kg_m2 * r.object.inertia_kg_m2.transpose() * d.angular_accel_psd_rad2_per_s3;
  d.chaser_torque_psd_n2_m2_s =
      r.chaser.inertia_kg_m2 * r.chaser.inertia_kg_m2.transpose() * d.angular_accel_psd_rad2_per_s3;

  AttitudeControl& a = r.control.attitude;
  const double wn = a.natural_frequency_rad_per_s;
  a.attitude_gain_n_m_per_rad = wn * wn * r.chaser.inertia_kg_m2;
  a.rate_gain_n_m_s_per_rad = -2.0 * a.damping_ratio * wn * r.chaser.inertia_kg_m2;
  if (r.proximity) {
    Proximity& p = *r.proximity;
    p.end_t_s = p.start_t_s + (p.start_range_m - p.end_range_m) / p.approach_speed_m_per_s;
  }
}

void intervals(const Scenario& s, std::vector<std::pair<std::string, double>>& out) {
  const RendezvousSection& r = rendezvous_section(s);
  out.emplace_back("sensors.star_camera.interval_s", r.sensors.star_camera.interval_s);
  out.emplace_back("sensors.optical_camera.interval_s", r.sensors.optical_camera.interval_s);
  if (r.control.translation) {
    out.emplace_back("control.translation.interval_s", r.control.translation->interval_s);
  }
}

// The proximity phase and its translation control (Eqs. 113-116).
void check(const Context& ctx, const Scenario& s) {
  const RendezvousSection& r = rendezvous_section(s);
  if (r.proximity && !r.control.translation) {
    const core::SourceLocation where = ctx.location_of("control");
    throw core::InputError(where, "control.translation", "a table", "nothing",
                           "missing table [control.translation]: the [proximity] phase is flown "
                           "by translation control");
  }
  if (r.control.translation && !r.proximity) {
    ctx.fail("control.translation", "a [proximity] phase for the translation control to fly",
             "no [proximity] table",
             "table [control.translation] is given but no [proximity] phase uses it");
  }
  if (r.control.translation) {
    // Sampled PD on a double integrator (orbital dynamics neglected over one interval):
    // poles of [[1 − T k_r, T (1 − k_v)], [−k_r, 1 − k_v]] inside the unit circle ⇔
    // 0 < k_v < 2 and 0 < T k_r < 4 − 2 k_v (docs/defaults.md).
    const TranslationControl& c = *r.control.translation;
    if (!(c.velocity_gain < 2.0)) {
      ctx.fail("control.translation.velocity_gain",
               "a gain below 2 (a stable sampled PD loop needs 0 < k_v < 2)",
               fmt::format("{}", c.velocity_gain));
    }
    const double limit = (4.0 - 2.0 * c.velocity_gain) / c.interval_s;
    if (!(c.position_gain_per_s < limit)) {
      ctx.fail("control.translation.position_gain_per_s",
               fmt::format("a gain below (4 − 2 k_v)/interval = {:.6g} [1/s] (stable sampled PD "
                           "loop)",
                           limit),
               fmt::format("{}", c.position_gain_per_s));
    }
  }
  if (!r.proximity) return;
  const Proximity& p = *r.proximity;
  if (!(p.start_t_s < s.timeline.duration_s)) {
    ctx.fail("proximity.start_t_s",
             fmt::format("a time before the end of the scenario at {}",
                         seconds_text(s.timeline.duration_s)),
             fmt::format("{}", p.start_t_s));
  }
  if (!s.maneuvers.empty() && p.start_t_s < s.maneuvers.back().t_s) {
    ctx.fail("proximity.start_t_s",
             fmt::format("a time at or after the last maneuver '{}' at {}", s.maneuvers.back().name,
                         seconds_text(s.maneuvers.back().t_s)),
             fmt::format("{}", p.start_t_s));
  }
  if (p.end_t_s > s.timeline.duration_s * (1.0 + 1e-12)) {
    ctx.fail("proximity.end_range_m",
             fmt::format("a range reached within the duration {} (start_t_s + (start_range_m − "
                         "end_range_m)/approach_speed_m_per_s)",
                         seconds_text(s.timeline.duration_s)),
             fmt::format("{} (reached at {})", p.end_range_m, seconds_text(p.end_t_s)));
  }
}

// ---------------------------------------------------------------------------------------------
// describe(): every 3σ value in the unit of its key.

void describe_vehicle(std::string& out, std::string_view label, const Vehicle& v) {
  const std::span<const KeySpec> k = kVehicleKeys;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(v.inertia_kg_m2);
  const Eigen::Vector3d p = eig.eigenvalues();
  out += fmt::format(
      "  {:<7}{:g} kg, inertia {} kg·m² (principal {:g}, {:g}, {:g}), Cd {:g}, area {:g} m², "
      "centre of pressure {} m (body)\n",
      label, v.mass_kg, schema::mat_text(v.inertia_kg_m2), p(0), p(1), p(2), v.drag_coefficient,
      v.drag_area_m2, vec_text(v.center_of_pressure_body_m));
  out += fmt::format(
      "         aero 3σ: Cd {:g} %, area {:g} %, cp scale {:g} %, cp direction {:g} mrad, cp bias "
      "{:g} m, τ {}; unmodeled aero acceleration PSD {:g} m²/s³\n",
      in_file_unit(k, "drag_coefficient_sigma3_percent", v.aero.drag_coefficient_sigma),
      in_file_unit(k, "drag_area_sigma3_percent", v.aero.drag_area_sigma),
      in_file_unit(k, "cp_scale_factor_sigma3_percent", v.aero.cp_scale_factor_sigma),
      in_file_unit(k, "cp_direction_sigma3_mrad", v.aero.cp_direction_sigma_rad),
      in_file_unit(k, "cp_bias_sigma3_m", v.aero.cp_bias_sigma_m), tau_text(v.aero.time_constant_s),
      v.aero.unmodeled_accel_psd_m2_per_s3);
}

std::string diagonal_text(const Eigen::Matrix3d& m) {
  return fmt::format("[{:.4g}, {:.4g}, {:.4g}]", m(0, 0), m(1, 1), m(2, 2));
}

void describe_models(std::string& out, const Scenario& s) {
  using units::rad_to_deg;
  const RendezvousSection& r = rendezvous_section(s);
  out += "Vehicles:\n";
  describe_vehicle(out, "object", r.object);
  describe_vehicle(out, "chaser", r.chaser);

  const InitialState& in = r.initial;
  out += "Initial state (t = 0; LVLH [downrange, crosstrack, altitude]):\n";
  out += fmt::format("  chaser position {} m (range {:.1f} m), velocity {} m/s\n",
                     vec_text(in.position_lvlh_m), in.position_lvlh_m.norm(),
                     vec_text(in.velocity_lvlh_m_per_s));
  out += fmt::format(
      "  object attitude w.r.t. LVLH {} deg, rate w.r.t. LVLH {} deg/s (plus the orbit rate)\n",
      vec_text(in.object_attitude_lvlh_rotvec_rad, rad_to_deg(1.0)),
      vec_text(in.object_rate_wrt_lvlh_rad_per_s, rad_to_deg(1.0)));
  out += "  chaser attitude: camera boresight on the object (pointing law, Eqs. 118-119)\n";

  const InitialDispersion& d = r.errors.initial_dispersion;
  const InitialKnowledge& k = r.errors.initial_knowledge;
  section_io::describe_initial_errors(out, r.errors, kDispersionKeys);
  const std::span<const KeySpec> dk = kDispersionKeys;
  out +=
      fmt::format("  object attitude, rate [rad, mrad/s]   {:g}, {:g} | {:g}, {:g}\n",
                  in_file_unit(dk, "object_attitude_sigma3_rad", d.object_attitude_sigma_rad),
                  in_file_unit(dk, "object_rate_sigma3_mrad_per_s", d.object_rate_sigma_rad_per_s),
                  in_file_unit(dk, "object_attitude_sigma3_rad", k.object_attitude_sigma_rad),
                  in_file_unit(dk, "object_rate_sigma3_mrad_per_s", k.object_rate_sigma_rad_per_s));
  out += fmt::format(
      "  chaser attitude, rate [rad, mrad/s]   {:g}, {:g} | {:g}, (gyro: no rate state)\n",
      in_file_unit(dk, "chaser_attitude_sigma3_rad", d.chaser_attitude_sigma_rad),
      in_file_unit(dk, "chaser_rate_sigma3_mrad_per_s", d.chaser_rate_sigma_rad_per_s),
      in_file_unit(dk, "chaser_attitude_sigma3_rad", k.chaser_attitude_sigma_rad));

  const Disturbances& dist = r.errors.disturbances;
  section_io::describe_translational_disturbance(out, dist, kDisturbanceKeys);
  out += fmt::format(
      "  rotational {:g} rad/rev per axis → angular acceleration PSD {:.4g} rad²/s³; torque "
      "PSD diagonal object {}, chaser {} N²·m²·s\n",
      in_file_unit(kDisturbanceKeys, "rotational_sigma3_rad_per_rev",
                   dist.rotational_sigma_rad_per_rev),
      dist.angular_accel_psd_rad2_per_s3, diagonal_text(dist.object_torque_psd_n2_m2_s),
      diagonal_text(dist.chaser_torque_psd_n2_m2_s));

  out += "Sensors (3σ):\n";
  const Gyro& g = r.sensors.gyro;
  const std::span<const KeySpec> gk = kGyroKeys;
  out += fmt::format(
      "  gyro, continuous: bias {:g} deg/h, scale factor {:g} ppm, misalignment {:g} mrad, "
      "random walk {:g} mrad/√s (S_η {:.4g} rad²/s); τ {}\n",
      in_file_unit(gk, "bias_sigma3_deg_per_hr", g.bias_sigma_rad_per_s),
      in_file_unit(gk, "scale_factor_sigma3_ppm", g.scale_factor_sigma),
      in_file_unit(gk, "misalignment_sigma3_mrad", g.misalignment_sigma_rad),
      in_file_unit(gk, "random_walk_sigma3_mrad_per_sqrt_s", g.random_walk_sigma_rad_per_sqrt_s),
      g.random_walk_psd_rad2_per_s, tau_text(g.parameter_time_constant_s));
  const StarCamera& sc = r.sensors.star_camera;
  const std::span<const KeySpec> sk = kStarCameraKeys;
  out += fmt::format(
      "  star camera, every {}: noise {:g} mrad, misalignment {:g} mrad per axis; mounting {} "
      "deg; τ {}\n",
      seconds_text(sc.interval_s), in_file_unit(sk, "noise_sigma3_mrad", sc.noise_sigma_rad),
      in_file_unit(sk, "misalignment_sigma3_mrad", sc.misalignment_sigma_rad),
      vec_text(sc.mounting_rotvec_rad, rad_to_deg(1.0)), tau_text(sc.parameter_time_constant_s));
  const OpticalCamera& c = r.sensors.optical_camera;
  const std::span<const KeySpec> ok = kOpticalCameraKeys;
  const Eigen::Matrix3d T_cam_body = core::rotvec_to_dcm(Eigen::Vector3d(c.mounting_rotvec_rad));
  const Eigen::Vector3d boresight_body = T_cam_body.transpose() * Eigen::Vector3d::UnitZ();
  out += fmt::format(
      "  optical tracking camera, every {}: tracks {}; noise {:g} mrad, misalignment {:g} mrad "
      "per axis; at {} m (body), mounting {} deg, boresight (camera +z) {} in body; τ {}\n",
      seconds_text(c.interval_s),
      c.tracking == TrackingMode::kCenter ? std::string("the object's centre of mass")
                                          : fmt::format("{} features", c.features.size()),
      in_file_unit(ok, "noise_sigma3_mrad", c.noise_sigma_rad),
      in_file_unit(ok, "misalignment_sigma3_mrad", c.misalignment_sigma_rad),
      vec_text(c.position_body_m), vec_text(c.mounting_rotvec_rad, rad_to_deg(1.0)),
      vec_text(boresight_body), tau_text(c.parameter_time_constant_s));
  if (c.tracking == TrackingMode::kFeatures) {
    out += fmt::format("    feature position knowledge {:g} m per axis (constant)\n",
                       in_file_unit(ok, "feature_knowledge_sigma3_m", c.feature_knowledge_sigma_m));
    for (const Feature& f : c.features) {
      out += fmt::format("    feature {:<10} at {} m (object body)\n", f.name,
                         vec_text(f.position_object_m));
    }
  }

  out += "Actuators (3σ):\n";
  section_io::describe_thrusters(out, r.actuators.thrusters);
  const Wheels& w = r.actuators.wheels;
  const std::span<const KeySpec> wk = kWheelKeys;
  out += fmt::format(
      "  momentum wheels: direction {:g} mrad, bias {:g} mN·m, scale factor {:g} ppm, noise "
      "{:g} mN·m·√s (PSD {:.4g} N²·m²·s); τ {}\n",
      in_file_unit(wk, "direction_sigma3_mrad", w.direction_sigma_rad),
      in_file_unit(wk, "bias_sigma3_mN_m", w.bias_sigma_n_m),
      in_file_unit(wk, "scale_factor_sigma3_ppm", w.scale_factor_sigma),
      in_file_unit(wk, "noise_sigma3_mN_m_sqrt_s", w.noise_sigma_n_m_sqrt_s), w.noise_psd_n2_m2_s,
      tau_text(w.parameter_time_constant_s));

  out += "Control:\n";
  const AttitudeControl& a = r.control.attitude;
  out += fmt::format(
      "  attitude PD: ω_n {:g} rad/s, ζ {:g} → K_θ diag {} N·m/rad, K_ω diag {} N·m·s/rad; "
      "camera pointed at the object beyond {:g} m, object attitude matched within (offset {} "
      "deg)\n",
      a.natural_frequency_rad_per_s, a.damping_ratio,
      vec_text(a.attitude_gain_n_m_per_rad.diagonal()),
      vec_text(a.rate_gain_n_m_s_per_rad.diagonal()), a.pointing_range_m,
      vec_text(a.desired_offset_object_rotvec_rad, rad_to_deg(1.0)));
  if (r.control.translation) {
    const TranslationControl& tc = *r.control.translation;
    out += fmt::format("  translation PD: a Δv every {}, k_r {:g} 1/s, k_v {:g}\n",
                       seconds_text(tc.interval_s), tc.position_gain_per_s, tc.velocity_gain);
  }
}

void describe_phases(std::string& out, const Scenario& s) {
  const RendezvousSection& r = rendezvous_section(s);
  if (!r.proximity) return;
  const Proximity& p = *r.proximity;
  out += fmt::format(
      "Proximity approach: from t = {}, range {:g} m → {:g} m at {:g} m/s (reached at t = {}); "
      "docking port {} m (object), approach axis {}, attach point {} m (chaser)\n",
      seconds_text(p.start_t_s), p.start_range_m, p.end_range_m, p.approach_speed_m_per_s,
      seconds_text(p.end_t_s), vec_text(p.docking_port_object_m), vec_text(p.approach_axis_object),
      vec_text(p.attach_point_chaser_m));
}

// Bytes per output-grid point and per kept sample and point, measured as the growth of the peak
// resident memory between output_interval_s = 10 and 1 (1710 more points) of `lincov-mc
// montecarlo --samples N` for N = 4 and 20 (example_a.toml): 63 KB + 4.3 KB·N per point, doubled
// for margin (docs/scenarios.md, "Derived checks").
const core::SystemSchema kSchema{
    .name = "rendezvous_6dof",
    .summary =
        "two-vehicle 6-DOF rendezvous: gyro, star camera, optical tracking camera, "
        "impulsive thrusters, momentum wheels (Geller 2006, Secs. III-IV)",
    .sections = kUses,
    .own_sections = kSections,
    .make_section = &RendezvousSection::make,
    .derive = &derive,
    .intervals = &intervals,
    .check = &check,
    .describe_models = &describe_models,
    .describe_phases = &describe_phases,
    .point_cost = {126e3, 8.6e3},
    .covariance_step_key = "simulation.covariance_step_s",
};

}  // namespace

const core::SystemSchema& rendezvous_schema() { return kSchema; }

std::string_view to_string(TrackingMode mode) { return kTrackingChoices[static_cast<int>(mode)]; }

}  // namespace lincov_mc::systems
