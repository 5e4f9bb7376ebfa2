// The scenario schema's shared part: the key specifications and readers of the sections every
// system has (docs/scenarios.md), the value conversions readers and describe() use, and the
// schema queries. Each system's own sections are its SystemSchema's (systems/).

#include "scenario_schema.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "lincov_mc/core/cw.hpp"
#include "lincov_mc/core/scenario_error_keys.hpp"
#include "lincov_mc/core/units.hpp"

namespace lincov_mc::core {

// ---------------------------------------------------------------------------------------------
// Enumerations

namespace {

constexpr std::string_view kFilterChoices[] = {"ekf", "reference", "iekf"};
constexpr std::string_view kSideChoices[] = {"before", "after"};
constexpr std::string_view kManeuverKindChoices[] = {"cw_target", "cw_midcourse", "null_velocity"};

}  // namespace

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

std::span<const std::string_view> filter_choices() { return kFilterChoices; }
std::span<const std::string_view> side_choices() { return kSideChoices; }
std::span<const std::string_view> maneuver_kind_choices() { return kManeuverKindChoices; }

// ---------------------------------------------------------------------------------------------
// Key specifications of the shared sections

namespace {

const KeySpec kRootKeys[] = {Optional(Tables("maneuvers"))};

// [scenario]; `system`'s choices are the systems load_scenario is given (scenario.cpp).
const KeySpec kScenarioKeys[] = {
    Name("name"),
    Str("description"),
    Enum("system", {}),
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

const ArrayKeys kTimelineArrays[] = {{"key_times", kKeyTimeKeys}};

// ---------------------------------------------------------------------------------------------
// Section readers: file units and 3σ → SI and 1σ.

using units::sigma3_to_sigma;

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
  Atmosphere a;
  a.reference_altitude_m = units::km_to_m(t.number("reference_altitude_km"));
  a.reference_density_kg_per_m3 = t.number("reference_density_kg_per_m3");
  a.scale_height_m = units::km_to_m(t.number("scale_height_km"));
  a.density_sigma = percent_sigma(t, "density_sigma3_percent");
  a.scale_height_sigma = percent_sigma(t, "scale_height_sigma3_percent");
  a.time_constant_s = t.number("time_constant_s");
  out.environment.atmosphere = a;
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
// The shared sections

const SectionDef kSharedSections[] = {
    {"scenario", kScenarioKeys, nullptr},  // read first, by read_scenario_info()
    {"timeline", kTimelineKeys, &read_timeline, {}, {}, kTimelineArrays},
    {"simulation", kSimulationKeys, &read_simulation},
    {"orbit", kOrbitKeys, &read_orbit},
    {"environment", kEnvironmentKeys, &read_environment},
    {"environment.atmosphere", kAtmosphereKeys, &read_atmosphere},
    {"planning", kPlanningKeys, &read_planning},
    {"study", kStudyKeys, &read_study},
};

}  // namespace

std::span<const SectionDef> shared_sections() { return kSharedSections; }

const SectionDef* find_section(const SystemSchema& system, std::string_view path) {
  for (const SectionDef& s : system.own_sections) {
    if (s.path == path) return &s;
  }
  for (const SectionDef& s : kSharedSections) {
    if (s.path == path) return &s;
  }
  return nullptr;
}

const SectionDef* find_shared_section(std::string_view path) {
  for (const SectionDef& s : kSharedSections) {
    if (s.path == path) return &s;
  }
  return nullptr;
}

std::span<const KeySpec> root_keys() { return kRootKeys; }
std::span<const KeySpec> scenario_section_keys() { return kScenarioKeys; }
std::span<const KeySpec> key_time_keys() { return kKeyTimeKeys; }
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

// ---------------------------------------------------------------------------------------------
// Values in file units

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

double si_per_file_unit(std::string_view unit) {
  // The conversions of units.hpp, applied to one file unit.
  static const std::pair<std::string_view, double> kUnits[] = {
      {"-", 1.0},
      {"m", 1.0},
      {"s", 1.0},
      {"m/s", 1.0},
      {"rad", 1.0},
      {"m/rev", 1.0},
      {"rad/rev", 1.0},
      {"m²/s³", 1.0},
      {"km", units::km_to_m(1.0)},
      {"min", units::min_to_s(1.0)},
      {"deg", units::deg_to_rad(1.0)},
      {"deg/s", units::deg_per_s_to_rad_per_s(1.0)},
      {"deg/h", units::deg_per_hr_to_rad_per_s(1.0)},
      {"mrad", units::mrad_to_rad(1.0)},
      {"mrad/s", units::mrad_per_s_to_rad_per_s(1.0)},
      {"mrad/√s", units::mrad_per_sqrt_s_to_rad_per_sqrt_s(1.0)},
      {"mm/s", units::mm_per_s_to_m_per_s(1.0)},
      {"mN·m", units::mn_m_to_n_m(1.0)},
      {"mN·m·√s", units::mn_m_sqrt_s_to_n_m_sqrt_s(1.0)},
      {"%", units::percent_to_fraction(1.0)},
      {"ppm", units::ppm_to_fraction(1.0)},
  };
  for (const auto& [name, si] : kUnits) {
    if (name == unit) return si;
  }
  throw std::logic_error(fmt::format("scenario schema: no SI conversion for unit '{}'", unit));
}

namespace {
const KeySpec& key_of(std::span<const KeySpec> keys, std::string_view name) {
  for (const KeySpec& k : keys) {
    if (k.name == name) return k;
  }
  throw std::logic_error(fmt::format("scenario schema: no key '{}' in the section", name));
}
}  // namespace

double in_file_unit(std::span<const KeySpec> keys, std::string_view name, double si) {
  const KeySpec& k = key_of(keys, name);
  const double value = si / si_per_file_unit(k.unit);
  return k.name.find("sigma3") != std::string_view::npos ? units::sigma_to_sigma3(value) : value;
}

std::string_view unit_of(std::span<const KeySpec> keys, std::string_view name) {
  return key_of(keys, name).unit;
}

std::string vec_text(const Eigen::Vector3d& v, double scale) {
  const Eigen::Vector3d w = v * scale;
  const double big = w.cwiseAbs().maxCoeff();
  const auto c = [big](double x) { return std::abs(x) <= 1e-12 * big ? 0.0 : x; };
  return fmt::format("[{:g}, {:g}, {:g}]", c(w(0)), c(w(1)), c(w(2)));
}

std::string mat_text(const Eigen::Matrix3d& m) {
  return fmt::format("[{}, {}, {}]", vec_text(m.row(0).transpose()), vec_text(m.row(1).transpose()),
                     vec_text(m.row(2).transpose()));
}

std::string seconds_text(double t_s) { return fmt::format("{:g} s", t_s); }

std::string time_text(double t_s) { return fmt::format("{:g} s ({:g} min)", t_s, t_s / 60.0); }

std::string tau_text(double t_s) {
  return std::isinf(t_s) ? std::string("inf (constant)") : seconds_text(t_s);
}

}  // namespace schema

// ---------------------------------------------------------------------------------------------
// Schema queries

std::vector<std::string> scenario_keys(const SystemSchema& system) {
  std::vector<std::string> out;
  const auto add_keys = [&out](const std::string& prefix, std::span<const schema::KeySpec> keys,
                               std::span<const schema::ArrayKeys> arrays) {
    for (const schema::KeySpec& k : keys) {
      const std::string full =
          prefix.empty() ? std::string(k.name) : prefix + "." + std::string(k.name);
      out.push_back(full);
      for (const schema::ArrayKeys& a : arrays) {
        if (a.key != k.name) continue;
        for (const schema::KeySpec& e : a.element_keys) {
          out.push_back(full + "[]." + std::string(e.name));
        }
      }
      if (full == "maneuvers") {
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
  for (const schema::SectionUse& u : system.sections) {
    const schema::SectionDef* s = schema::find_section(system, u.path);
    out.emplace_back(s->path);
    add_keys(std::string(s->path), s->keys, s->arrays);
  }
  add_keys("", schema::root_keys(), {});
  return out;
}

std::vector<ErrorKey> scenario_error_keys(const SystemSchema& system) {
  std::vector<ErrorKey> out;
  for (const schema::SectionUse& u : system.sections) {
    const schema::SectionDef* s = schema::find_section(system, u.path);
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
