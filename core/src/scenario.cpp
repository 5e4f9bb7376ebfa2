// Loading a scenario file: TOML parsing, the walk over the sections its system uses, the values
// derived from several sections, the checks that span sections (the timeline above all), the
// [study] sweep check, and the analyst's summary (describe).

#include "lincov_mc/core/scenario.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

#include "lincov_mc/core/cw.hpp"
#include "lincov_mc/core/frames.hpp"
#include "lincov_mc/core/rotation.hpp"
#include "lincov_mc/core/text_escape.hpp"
#include "lincov_mc/core/units.hpp"
#include "scenario_schema.hpp"

namespace lincov_mc::core {

namespace {

using schema::Context;
using schema::TableReader;

// ---------------------------------------------------------------------------------------------
// Reading the file

std::string read_text(const std::filesystem::path& path, const std::string& shown) {
  std::error_code ec;
  const char* why = nullptr;
  if (!std::filesystem::exists(path, ec)) {
    why = "does not exist";
  } else if (!std::filesystem::is_regular_file(path, ec)) {
    why = "is not a regular file";
  }
  std::ifstream in;
  if (why == nullptr) {
    in.open(path, std::ios::binary);
    if (!in) why = "cannot be read";
  }
  if (why != nullptr) {
    throw InputError(SourceLocation{shown, 0, 0}, "", "a readable TOML scenario file", why,
                     fmt::format("cannot open the scenario file: it {}", why));
  }
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

toml::table parse_toml(const std::string& text, const std::string& shown) {
  try {
    return toml::parse(std::string_view(text), std::string_view(shown));
  } catch (const toml::parse_error& e) {
    const SourceLocation where{shown, static_cast<int>(e.source().begin.line),
                               static_cast<int>(e.source().begin.column)};
    const std::string description(e.description());
    throw InputError(where, "", "valid TOML", description,
                     fmt::format("TOML syntax error: {}", description));
  }
}

std::vector<std::string> split_path(std::string_view path) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = path.find('.', start);
    parts.emplace_back(path.substr(start, dot - start));
    if (dot == std::string_view::npos) break;
    start = dot + 1;
  }
  return parts;
}

// One step of an override path: a key, then an optional `[index]`.
struct PathStep {
  std::string name;
  std::optional<std::size_t> index;
};

// Parses an override path (ScenarioOverride): `a.b.c`, `maneuvers[1].t_s`,
// `maneuvers.midcourse.t_s`. Returns nullopt on a malformed path (an empty step, a bad or unclosed
// index).
std::optional<std::vector<PathStep>> parse_override_path(std::string_view path) {
  std::vector<PathStep> steps;
  for (const std::string& part : split_path(path)) {
    PathStep step;
    const std::size_t open = part.find('[');
    step.name = part.substr(0, open);
    if (step.name.empty()) return std::nullopt;
    if (open != std::string::npos) {
      const std::string digits = part.substr(open + 1, part.size() - open - 2);
      if (part.back() != ']' || digits.empty() ||
          digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 6) {
        return std::nullopt;
      }
      step.index = static_cast<std::size_t>(std::stoul(digits));
    }
    steps.push_back(std::move(step));
  }
  return steps;
}

// The `name` values of an array of tables, for messages ("transfer, midcourse, arrival").
std::string entry_names(const toml::array& array) {
  std::string names;
  for (const toml::node& e : array) {
    const toml::table* t = e.as_table();
    const std::optional<std::string> n = t == nullptr     ? std::nullopt
                                         : t->get("name") ? t->get("name")->value<std::string>()
                                                          : "";
    names += (names.empty() ? "" : ", ") + n.value_or("?");
  }
  return names;
}

// Replaces the number at an override path; the key itself (and so its recorded location) is
// kept. A step names a key of a table, or (in an array of tables) the entry whose `name` it is;
// `[i]` picks element i of an array. The error names the key and where the path stopped.
[[noreturn]] void override_error(const ScenarioOverride& o, const std::string& shown,
                                 const std::string& expected, const std::string& found,
                                 const std::string& why) {
  throw InputError(SourceLocation{shown, 0, 0}, o.key, expected, found,
                   fmt::format("override of key '{}': {}", o.key, why));
}

void apply_override(toml::table& root, const ScenarioOverride& o, const std::string& shown) {
  const std::optional<std::vector<PathStep>> steps = parse_override_path(o.key);
  if (!steps) {
    override_error(
        o, shown,
        "a dotted key such as 'sensors.gyro.bias_sigma3_deg_per_hr' or 'maneuvers[1].t_s'",
        "a malformed key",
        "expected a dotted key (a step may end in [index]), e.g. 'maneuvers.midcourse.t_s' or "
        "'maneuvers[1].t_s'");
  }
  toml::node* node = &root;
  std::string at;                   // the path walked so far, for messages
  toml::table* in_table = nullptr;  // where `node` sits: a table's key ...
  toml::array* in_array = nullptr;  // ... or an array's element
  std::string key;
  std::size_t element = 0;
  for (const PathStep& step : *steps) {
    in_table = nullptr;
    in_array = nullptr;
    if (toml::table* t = node->as_table()) {
      node = t->get(step.name);
      in_table = t;
      key = step.name;
    } else if (toml::array* a = node->as_array(); a != nullptr && a->is_array_of_tables()) {
      toml::node* found = nullptr;
      for (toml::node& e : *a) {
        const toml::node* n = e.as_table()->get("name");
        if (n != nullptr && n->value<std::string>() == step.name) found = &e;
      }
      if (found == nullptr) {
        override_error(
            o, shown, "a number in the file", "no such entry",
            fmt::format("expected a number in the file, found no entry named '{}' in '{}' "
                        "(entries: {})",
                        step.name, at, entry_names(*a)));
      }
      node = found;
      at += "." + step.name;
      if (step.index) {
        override_error(o, shown, "a number in the file", "a table",
                       fmt::format("'{}' is an entry (a table), not an array: [{}] picks nothing",
                                   at, *step.index));
      }
      continue;
    } else {
      node = nullptr;
    }
    if (node == nullptr) {
      override_error(
          o, shown, "a number in the file", "nothing",
          fmt::format("expected a number in the file, found no such key ('{}' has no '{}')",
                      at.empty() ? "the file" : at, step.name));
    }
    at += (at.empty() ? "" : ".") + step.name;
    if (step.index) {
      toml::array* a = node->as_array();
      if (a == nullptr) {
        override_error(o, shown, "a number in the file", schema::describe_node(*node),
                       fmt::format("'{}' is {}, not an array: [{}] picks nothing", at,
                                   schema::describe_node(*node), *step.index));
      }
      if (*step.index >= a->size()) {
        override_error(
            o, shown, "a number in the file", "nothing",
            fmt::format("expected a number in the file, found no element [{}]: '{}' has {} "
                        "element(s)",
                        *step.index, at, a->size()));
      }
      node = a->get(*step.index);
      in_table = nullptr;
      in_array = a;
      element = *step.index;
      at += fmt::format("[{}]", *step.index);
    }
  }
  if (!(node->is_floating_point() || node->is_integer())) {
    override_error(
        o, shown, "a number in the file", schema::describe_node(*node),
        fmt::format("expected a number in the file, found {}", schema::describe_node(*node)));
  }
  if (toml::value<double>* f = node->as_floating_point()) {
    f->get() = o.value;
  } else if (in_table != nullptr) {  // an integer becomes a float
    in_table->insert_or_assign(key, o.value);
  } else {
    in_array->replace(in_array->cbegin() + static_cast<std::ptrdiff_t>(element), o.value);
  }
}

// ---------------------------------------------------------------------------------------------
// The section walk

// Names of the sub-tables of `parent` that the system uses.
std::vector<std::string> children_of(const schema::SystemDef& sys, std::string_view parent) {
  std::vector<std::string> out;
  for (const schema::SectionUse& u : sys.sections) {
    const std::size_t dot = u.path.rfind('.');
    const std::string_view up =
        dot == std::string_view::npos ? std::string_view() : u.path.substr(0, dot);
    if (up == parent) out.emplace_back(u.path.substr(dot == std::string_view::npos ? 0 : dot + 1));
  }
  return out;
}

// A variant section (fewer keys than the shared definition of its path): a key that only the
// shared definition has is rejected with the reason, before the reader's unknown-key check (which
// would call it unknown). The first such key in file order.
void reject_shared_only_keys(Context& ctx, const toml::table& table, const schema::SectionDef& def,
                             const schema::SystemDef& sys) {
  const schema::SectionDef* shared = schema::find_section(def.path);
  if (shared == nullptr) return;
  const auto in = [](std::span<const schema::KeySpec> keys, std::string_view name) {
    return std::any_of(keys.begin(), keys.end(),
                       [&](const schema::KeySpec& k) { return k.name == name; });
  };
  const toml::key* first = nullptr;
  for (const auto& [k, v] : table) {
    if (in(def.keys, k.str()) || !in(shared->keys, k.str())) continue;
    const auto& src = k.source().begin;
    if (first == nullptr || src.line < first->source().begin.line ||
        (src.line == first->source().begin.line && src.column < first->source().begin.column)) {
      first = &k;
    }
  }
  if (first == nullptr) return;
  const std::string full = std::string(def.path) + "." + std::string(first->str());
  const toml::node& value = *table.get(first->str());
  ctx.remember(full, ctx.at(first->source()));
  ctx.fail(full, fmt::format("no such key with system = \"{}\" ({})", sys.name, def.without),
           schema::describe_node(value));
}

// ---------------------------------------------------------------------------------------------
// Derived values and checks that span sections

std::string seconds(double t) { return fmt::format("{:g} s", t); }

// Derived quantities: the orbit's mean motion and perigee, the step and grid counts over the
// duration, the memory of the stored histories (docs/scenarios.md "Derived checks").
constexpr double kMinMeanMotion_rad_per_s = 1e-7;  // period ≤ 2 years
constexpr double kMaxMeanMotion_rad_per_s = 1e-2;  // period ≥ 10.5 min
constexpr double kMinPerigeeAltitude_m = 1e5;      // 100 km: below it there is no orbit
constexpr double kMaxIntegrationSteps = 1e7;
constexpr double kMaxCovarianceSteps = 1e6;
constexpr double kMaxOutputPoints = 1e5;

// Bytes one output-grid point costs a run, and each kept Monte Carlo sample per point, measured
// as the growth of the peak resident memory between output_interval_s = 10 and 1 (1710 more
// points) of `lincov-mc montecarlo --samples N` for N = 4 and 20 (example_a.toml) and 5, 20 and
// 40 (translational.toml): 63 KB + 4.3 KB·N and 36 KB + 1.9 KB·N per point; doubled for margin
// (docs/scenarios.md, "Derived checks").
struct PointCost {
  double fixed_bytes;
  double per_sample_bytes;
};
PointCost point_cost(const Scenario& s) {
  if (s.info.system == SystemKind::kTranslational3Dof) return {72e3, 3.8e3};
  return {126e3, 8.6e3};
}

void check_orbit(const Context& ctx, const Scenario& s) {
  const Orbit& o = s.orbit;
  const double n = o.mean_motion_rad_per_s;
  if (!(n >= kMinMeanMotion_rad_per_s && n <= kMaxMeanMotion_rad_per_s)) {
    ctx.fail("orbit.altitude_km",
             fmt::format("an orbit whose mean motion sqrt(μ/a³) is in [{:g}, {:g}] rad/s (a "
                         "period between 10.5 min and 2 years)",
                         kMinMeanMotion_rad_per_s, kMaxMeanMotion_rad_per_s),
             fmt::format("{:g} km (a = {:g} m, n = {:g} rad/s)", o.altitude_m / 1e3,
                         o.semi_major_axis_m, n));
  }
  const double perigee_altitude_m =
      o.semi_major_axis_m * (1.0 - o.eccentricity) - s.environment.earth_radius_m;
  if (perigee_altitude_m < kMinPerigeeAltitude_m) {
    ctx.fail(
        "orbit.eccentricity",
        fmt::format("an eccentricity whose perigee a(1 − e) − R_e stays ≥ {:g} km",
                    kMinPerigeeAltitude_m / 1e3),
        fmt::format("{:g} (perigee altitude {:g} km)", o.eccentricity, perigee_altitude_m / 1e3));
  }
}

// The exponential atmosphere ρ0·exp(−(h − h0)/H) at the orbit's altitude stays within the
// range of ρ0 (a reference altitude far above the orbit would overflow it).
void check_atmosphere(const Context& ctx, const Scenario& s) {
  if (s.info.system != SystemKind::kRendezvous6Dof) return;
  const Atmosphere& a = s.environment.atmosphere;
  const double exponent = (a.reference_altitude_m - s.orbit.altitude_m) / a.scale_height_m;
  const double rho = a.reference_density_kg_per_m3 * std::exp(exponent);
  if (!(rho <= 2.0)) {
    ctx.fail("environment.atmosphere.reference_altitude_km",
             "a reference altitude and scale height giving a density ≤ 2 kg/m³ at the orbit's "
             "altitude",
             fmt::format("{:g} km (density {:g} kg/m³ at {:g} km)", a.reference_altitude_m / 1e3,
                         rho, s.orbit.altitude_m / 1e3));
  }
}

void check_sizes(const Context& ctx, Scenario& s) {
  const double duration = s.timeline.duration_s;
  s.integration_steps = std::ceil(duration / s.simulation.integration_step_s);
  s.covariance_steps = std::ceil(duration / s.simulation.covariance_step_s);
  s.output_points = std::floor(duration / s.timeline.output_interval_s) + 1.0;
  if (s.integration_steps > kMaxIntegrationSteps) {
    ctx.fail(
        "simulation.integration_step_s",
        fmt::format("a step giving at most {:g} steps over the duration {}", kMaxIntegrationSteps,
                    seconds(duration)),
        fmt::format("{:g} ({:g} steps)", s.simulation.integration_step_s, s.integration_steps));
  }
  if (s.covariance_steps > kMaxCovarianceSteps) {
    // translational_3dof: the covariance step is the integration step.
    const bool own_key = s.info.system == SystemKind::kRendezvous6Dof;
    ctx.fail(own_key ? "simulation.covariance_step_s" : "simulation.integration_step_s",
             fmt::format("a step giving at most {:g} LinCov steps over the duration {}",
                         kMaxCovarianceSteps, seconds(duration)),
             fmt::format("{:g} ({:g} steps)", s.simulation.covariance_step_s, s.covariance_steps));
  }
  if (s.output_points > kMaxOutputPoints) {
    ctx.fail("timeline.output_interval_s",
             fmt::format("an interval giving at most {:g} output points over the duration {}",
                         kMaxOutputPoints, seconds(duration)),
             fmt::format("{:g} ({:g} points)", s.timeline.output_interval_s, s.output_points));
  }
  s.estimated_history_bytes = estimated_run_bytes(s, 0.0);
  if (s.estimated_history_bytes > kMaxRunBytes) {
    ctx.fail("timeline.output_interval_s",
             fmt::format("an interval whose histories fit in {:g} GiB (estimated {:g} bytes per "
                         "output point for system {})",
                         kMaxRunBytes / (1024.0 * 1024.0 * 1024.0), point_cost(s).fixed_bytes,
                         s.info.system_name),
             fmt::format("{:g} ({:g} points, {:.3g} GiB)", s.timeline.output_interval_s,
                         s.output_points + static_cast<double>(s.timeline.key_times.size()),
                         s.estimated_history_bytes / (1024.0 * 1024.0 * 1024.0)));
  }
}

void derive(const Context& ctx, Scenario& s) {
  Orbit& o = s.orbit;
  o.semi_major_axis_m = s.environment.earth_radius_m + o.altitude_m;
  o.mean_motion_rad_per_s = mean_motion(s.environment.mu_m3_per_s2, o.semi_major_axis_m);
  o.period_s = units::orbit_period_s(o.mean_motion_rad_per_s);
  check_orbit(ctx, s);  // before the disturbance densities, which need a valid mean motion

  Disturbances& d = s.errors.disturbances;
  switch (d.translational_model) {
    case TranslationalDisturbanceModel::kCwDownrange:
      d.relative_accel_psd_m2_per_s3 = cw_downrange_accel_psd(
          d.translational_downrange_sigma_m_per_rev, o.mean_motion_rad_per_s);
      break;
    case TranslationalDisturbanceModel::kDoubleIntegrator:
      d.relative_accel_psd_m2_per_s3 = units::double_integrator_psd_from_sigma_per_rev(
          d.translational_downrange_sigma_m_per_rev, o.period_s);
      break;
  }
  d.vehicle_accel_psd_m2_per_s3 = 0.5 * d.relative_accel_psd_m2_per_s3;
  d.angular_accel_psd_rad2_per_s3 =
      units::double_integrator_psd_from_sigma_per_rev(d.rotational_sigma_rad_per_rev, o.period_s);
  d.object_torque_psd_n2_m2_s =
      s.object.inertia_kg_m2 * s.object.inertia_kg_m2.transpose() * d.angular_accel_psd_rad2_per_s3;
  d.chaser_torque_psd_n2_m2_s =
      s.chaser.inertia_kg_m2 * s.chaser.inertia_kg_m2.transpose() * d.angular_accel_psd_rad2_per_s3;

  if (s.control.attitude) {
    AttitudeControl& a = *s.control.attitude;
    const double wn = a.natural_frequency_rad_per_s;
    a.attitude_gain_n_m_per_rad = wn * wn * s.chaser.inertia_kg_m2;
    a.rate_gain_n_m_s_per_rad = -2.0 * a.damping_ratio * wn * s.chaser.inertia_kg_m2;
  }
  if (s.proximity) {
    Proximity& p = *s.proximity;
    p.end_t_s = p.start_t_s + (p.start_range_m - p.end_range_m) / p.approach_speed_m_per_s;
  }
}

// Checks that a time lies in [0, duration].
void check_within_duration(const Context& ctx, const Scenario& s, const std::string& key,
                           double t) {
  if (t < 0.0 || t > s.timeline.duration_s) {
    ctx.fail(key, fmt::format("a time within the duration [0, {}] [s]", s.timeline.duration_s),
             fmt::format("{}", t));
  }
}

// Φrv(Δt) of CW targeting must be invertible (cw.hpp: singular where n Δt is a multiple of π
// crosstrack, or where 8(1 − cos θ) = 3 θ sin θ in-plane).
void check_cw_transfer(const Context& ctx, const Scenario& s, const std::string& key, double dt,
                       const std::string& what) {
  const CwBlocks<double> b = cw_blocks(s.orbit.mean_motion_rad_per_s, dt);
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(b.rv);
  const Eigen::Vector3d sv = svd.singularValues();
  if (!(sv(2) > 1e-6 * sv(0))) {
    ctx.fail(key,
             "a transfer time for which CW targeting is not singular (Φrv invertible; n·Δt "
             "away from multiples of π)",
             fmt::format("{} with a transfer time of {} (n·Δt = {:.4f} rad)", what, seconds(dt),
                         s.orbit.mean_motion_rad_per_s * dt));
  }
}

std::string mkey(std::size_t i, std::string_view k) {
  return fmt::format("maneuvers[{}].{}", i, k);
}

// The key that carries a maneuver's time: t_s, or targeting for a null_velocity (whose time is
// its targeting's arrival).
std::string time_key(const Maneuver& m, std::size_t i) {
  return mkey(i, m.kind == ManeuverKind::kNullVelocity ? "targeting" : "t_s");
}

void check_maneuvers(const Context& ctx, Scenario& s) {
  std::vector<Maneuver>& ms = s.maneuvers;
  for (std::size_t i = 0; i < ms.size(); ++i) {
    Maneuver& m = ms[i];
    for (std::size_t j = 0; j < i; ++j) {
      if (ms[j].name == m.name) {
        ctx.fail(mkey(i, "name"), "a name not used by an earlier maneuver",
                 fmt::format("\"{}\"", m.name));
      }
    }
    // Resolve the targeting: the most recent cw_target of that name, before this maneuver.
    if (m.kind == ManeuverKind::kCwTarget) {
      m.targeting_index = i;
    } else {
      std::vector<std::string> targets;
      std::size_t found = ms.size();
      for (std::size_t j = 0; j < i; ++j) {
        if (ms[j].kind != ManeuverKind::kCwTarget) continue;
        targets.push_back(ms[j].name);
        if (ms[j].name == m.targeting) found = j;
      }
      if (found == ms.size()) {
        std::string list;
        for (const std::string& t : targets) list += (list.empty() ? "'" : ", '") + t + "'";
        const std::string expected =
            targets.empty() ? std::string("the name of an earlier cw_target maneuver (none)")
                            : "the name of an earlier cw_target maneuver (" + list + ")";
        std::string message = fmt::format("key '{}': expected {}, found \"{}\"",
                                          mkey(i, "targeting"), expected, m.targeting);
        const std::string suggestion = schema::closest_match(m.targeting, targets);
        if (!suggestion.empty()) message += fmt::format(", did you mean '{}'?", suggestion);
        ctx.fail(mkey(i, "targeting"), expected, fmt::format("\"{}\"", m.targeting), message);
      }
      // Legs do not interleave: a later cw_target replaces the plan of an earlier one.
      for (std::size_t j = found + 1; j < i; ++j) {
        if (ms[j].kind == ManeuverKind::kCwTarget) {
          ctx.fail(mkey(i, "targeting"),
                   fmt::format("the latest cw_target before this maneuver ('{}')", ms[j].name),
                   fmt::format("\"{}\"", m.targeting),
                   fmt::format("key '{}': maneuver '{}' belongs to '{}', but cw_target '{}' at "
                               "t = {} replaces that plan; expected '{}'",
                               mkey(i, "targeting"), m.name, m.targeting, ms[j].name,
                               seconds(ms[j].t_s), ms[j].name));
        }
      }
      m.targeting_index = found;
      m.aim_lvlh_m = ms[found].aim_lvlh_m;
      m.arrival_t_s = ms[found].arrival_t_s;
      if (m.kind == ManeuverKind::kNullVelocity) m.t_s = ms[found].arrival_t_s;
    }

    const std::string tkey = time_key(m, i);
    if (m.kind != ManeuverKind::kNullVelocity) check_within_duration(ctx, s, tkey, m.t_s);
    // Both engines' timelines place a maneuver after the start, in (0, duration].
    if (!(m.t_s > 0.0)) {
      ctx.fail(tkey,
               "a time after the start, in (0, duration] (a maneuver follows the first "
               "propagation)",
               fmt::format("{}", m.t_s));
    }
    if (i > 0 && !(m.t_s > ms[i - 1].t_s)) {
      const std::string what = m.kind == ManeuverKind::kNullVelocity
                                   ? fmt::format("{} (the arrival of '{}')", m.t_s, m.targeting)
                                   : fmt::format("{}", m.t_s);
      ctx.fail(tkey,
               fmt::format("a time after '{}' at {} (maneuvers in strictly increasing time)",
                           ms[i - 1].name, seconds(ms[i - 1].t_s)),
               what);
    }
    switch (m.kind) {
      case ManeuverKind::kCwTarget:
        if (!(m.arrival_t_s > m.t_s)) {
          ctx.fail(mkey(i, "arrival_t_s"),
                   fmt::format("an arrival time after the burn at t_s = {}", seconds(m.t_s)),
                   fmt::format("{}", m.arrival_t_s));
        }
        check_within_duration(ctx, s, mkey(i, "arrival_t_s"), m.arrival_t_s);
        check_cw_transfer(ctx, s, mkey(i, "arrival_t_s"), m.arrival_t_s - m.t_s,
                          fmt::format("{}", m.arrival_t_s));
        break;
      case ManeuverKind::kCwMidcourse:
        if (!(m.t_s < m.arrival_t_s)) {
          ctx.fail(tkey,
                   fmt::format("a time before the arrival of '{}' at {} (no maneuver after the "
                               "arrival of its targeting)",
                               m.targeting, seconds(m.arrival_t_s)),
                   fmt::format("{}", m.t_s));
        }
        check_cw_transfer(ctx, s, tkey, m.arrival_t_s - m.t_s, fmt::format("{}", m.t_s));
        break;
      case ManeuverKind::kNullVelocity:
        break;
    }
  }
  // No maneuver of a leg after its arrival: a cw_midcourse is checked above; a later cw_target
  // starts a new leg. A leg's null_velocity is at its arrival by construction.
}

void check_key_times(const Context& ctx, Scenario& s) {
  std::vector<KeyTime>& kts = s.timeline.key_times;
  for (std::size_t i = 0; i < kts.size(); ++i) {
    KeyTime& k = kts[i];
    const std::string base = fmt::format("timeline.key_times[{}]", i);
    for (std::size_t j = 0; j < i; ++j) {
      if (kts[j].name == k.name) {
        ctx.fail(base + ".name", "a name not used by an earlier key time",
                 fmt::format("\"{}\"", k.name));
      }
    }
    if (k.side == EventSide::kNone) {
      check_within_duration(ctx, s, base + ".t_s", k.t_s);
      continue;
    }
    std::vector<std::string> names;
    std::size_t found = s.maneuvers.size();
    for (std::size_t j = 0; j < s.maneuvers.size(); ++j) {
      names.push_back(s.maneuvers[j].name);
      if (s.maneuvers[j].name == k.event) found = j;
    }
    if (found == s.maneuvers.size()) {
      std::string list;
      for (const std::string& n : names) list += (list.empty() ? "'" : ", '") + n + "'";
      const std::string expected = names.empty()
                                       ? std::string("the name of a maneuver (there are none)")
                                       : "the name of a maneuver (" + list + ")";
      std::string message =
          fmt::format("key '{}.event': expected {}, found \"{}\"", base, expected, k.event);
      const std::string suggestion = schema::closest_match(k.event, names);
      if (!suggestion.empty()) message += fmt::format(", did you mean '{}'?", suggestion);
      ctx.fail(base + ".event", expected, fmt::format("\"{}\"", k.event), message);
    }
    k.maneuver_index = found;
    k.t_s = s.maneuvers[found].t_s;
  }
}

void check_intervals(const Context& ctx, const Scenario& s) {
  if (s.timeline.output_interval_s > s.timeline.duration_s) {
    ctx.fail(
        "timeline.output_interval_s",
        fmt::format("an interval no longer than the duration ({})", seconds(s.timeline.duration_s)),
        fmt::format("{}", s.timeline.output_interval_s));
  }
  // The integration step resolves every discrete interval.
  std::vector<std::pair<std::string, double>> intervals;
  if (s.sensors.star_camera) {
    intervals.emplace_back("sensors.star_camera.interval_s", s.sensors.star_camera->interval_s);
  }
  if (s.sensors.optical_camera) {
    intervals.emplace_back("sensors.optical_camera.interval_s",
                           s.sensors.optical_camera->interval_s);
  }
  if (s.sensors.range_camera) {
    intervals.emplace_back("sensors.range_camera.interval_s", s.sensors.range_camera->interval_s);
  }
  if (s.control.translation) {
    intervals.emplace_back("control.translation.interval_s", s.control.translation->interval_s);
  }
  intervals.emplace_back("timeline.duration_s", s.timeline.duration_s);
  for (const auto& [key, interval] : intervals) {
    if (s.simulation.integration_step_s > interval) {
      ctx.fail("simulation.integration_step_s",
               fmt::format("a step no longer than {} = {}", key, seconds(interval)),
               fmt::format("{}", s.simulation.integration_step_s));
    }
  }
  if (s.simulation.covariance_step_s > s.timeline.duration_s) {
    ctx.fail("simulation.covariance_step_s",
             fmt::format("a step no longer than the duration ({})", seconds(s.timeline.duration_s)),
             fmt::format("{}", s.simulation.covariance_step_s));
  }
}

void check_proximity(const Context& ctx, const Scenario& s) {
  if (s.proximity && !s.control.translation) {
    const SourceLocation where = ctx.location_of("control");
    throw InputError(where, "control.translation", "a table", "nothing",
                     "missing table [control.translation]: the [proximity] phase is flown by "
                     "translation control");
  }
  if (s.control.translation && !s.proximity) {
    ctx.fail("control.translation", "a [proximity] phase for the translation control to fly",
             "no [proximity] table",
             "table [control.translation] is given but no [proximity] phase uses it");
  }
  if (s.control.translation) {
    // Sampled PD on a double integrator (orbital dynamics neglected over one interval):
    // poles of [[1 − T k_r, T (1 − k_v)], [−k_r, 1 − k_v]] inside the unit circle ⇔
    // 0 < k_v < 2 and 0 < T k_r < 4 − 2 k_v (docs/defaults.md).
    const TranslationControl& c = *s.control.translation;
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
  if (!s.proximity) return;
  const Proximity& p = *s.proximity;
  if (!(p.start_t_s < s.timeline.duration_s)) {
    ctx.fail(
        "proximity.start_t_s",
        fmt::format("a time before the end of the scenario at {}", seconds(s.timeline.duration_s)),
        fmt::format("{}", p.start_t_s));
  }
  if (!s.maneuvers.empty() && p.start_t_s < s.maneuvers.back().t_s) {
    ctx.fail("proximity.start_t_s",
             fmt::format("a time at or after the last maneuver '{}' at {}", s.maneuvers.back().name,
                         seconds(s.maneuvers.back().t_s)),
             fmt::format("{}", p.start_t_s));
  }
  if (p.end_t_s > s.timeline.duration_s * (1.0 + 1e-12)) {
    ctx.fail("proximity.end_range_m",
             fmt::format("a range reached within the duration {} (start_t_s + (start_range_m − "
                         "end_range_m)/approach_speed_m_per_s)",
                         seconds(s.timeline.duration_s)),
             fmt::format("{} (reached at {})", p.end_range_m, seconds(p.end_t_s)));
  }
}

void check_planning(const Context& ctx, Scenario& s) {
  if (!s.planning) return;
  Planning& p = *s.planning;
  std::vector<std::string> midcourses;
  std::size_t found = s.maneuvers.size();
  for (std::size_t j = 0; j < s.maneuvers.size(); ++j) {
    if (s.maneuvers[j].kind != ManeuverKind::kCwMidcourse) continue;
    midcourses.push_back(s.maneuvers[j].name);
    if (s.maneuvers[j].name == p.maneuver) found = j;
  }
  if (found == s.maneuvers.size()) {
    std::string list;
    for (const std::string& n : midcourses) list += (list.empty() ? "'" : ", '") + n + "'";
    const std::string expected =
        midcourses.empty() ? std::string("the name of a cw_midcourse maneuver (there is none)")
                           : "the name of a cw_midcourse maneuver (" + list + ")";
    ctx.fail("planning.maneuver", expected, fmt::format("\"{}\"", p.maneuver));
  }
  p.maneuver_index = found;
  const Maneuver& m = s.maneuvers[found];
  // Each candidate keeps the maneuvers in strictly increasing time.
  const double earliest = s.maneuvers[found - 1].t_s;  // found > 0: a midcourse has a target
  const double latest = found + 1 < s.maneuvers.size() ? s.maneuvers[found + 1].t_s : m.arrival_t_s;
  for (std::size_t i = 0; i < p.options_before_arrival_s.size(); ++i) {
    const double dt = p.options_before_arrival_s[i];
    const double t = m.arrival_t_s - dt;
    const std::string key = fmt::format("planning.midcourse_options_min_before_arrival[{}]", i);
    if (!(t > earliest && t < latest && t < m.arrival_t_s)) {
      ctx.fail(key,
               fmt::format("a time before the arrival of '{}' at {} that falls between '{}' at {} "
                           "and the next maneuver or the arrival",
                           m.targeting, seconds(m.arrival_t_s), s.maneuvers[found - 1].name,
                           seconds(earliest)),
               fmt::format("{} min (t = {})", dt / 60.0, seconds(t)));
    }
    check_cw_transfer(ctx, s, key, dt, fmt::format("{} min", dt / 60.0));
  }
}

// ---------------------------------------------------------------------------------------------
// Building

struct BuildOptions {
  bool check_study = true;
};

Scenario build(Context& ctx, const toml::table& root, const std::filesystem::path& path,
               const std::vector<ScenarioOverride>& base_overrides, BuildOptions options);

void check_study(Context& ctx, Scenario& s, const toml::table& root,
                 const std::filesystem::path& path,
                 const std::vector<ScenarioOverride>& base_overrides) {
  if (!s.study) return;
  const Study& study = *s.study;
  const std::vector<std::string> keys = scenario_keys(s.info.system_name);
  const bool known = std::find(keys.begin(), keys.end(), study.key) != keys.end();
  const toml::node* target = known ? root.at_path(study.key).node() : nullptr;
  if (target == nullptr || !(target->is_floating_point() || target->is_integer())) {
    std::string message = fmt::format(
        "key 'study.key': expected the full dotted key of a number in this file, found \"{}\"",
        study.key);
    if (!known) {
      const std::string suggestion = schema::closest_match(study.key, keys);
      if (!suggestion.empty()) message += fmt::format(", did you mean '{}'?", suggestion);
    }
    ctx.fail("study.key", "the full dotted key of a number in this file",
             fmt::format("\"{}\"", study.key), message);
  }
  s.study->file_value = target->value<double>().value_or(0.0);
  for (std::size_t i = 0; i < study.values.size(); ++i) {
    std::vector<ScenarioOverride> overrides = base_overrides;
    overrides.push_back(ScenarioOverride{study.key, study.values[i]});
    toml::table copy = root;
    for (const ScenarioOverride& o : overrides) apply_override(copy, o, ctx.file());
    Context inner(ctx.file());
    try {
      const Scenario value =
          build(inner, copy, path, overrides, BuildOptions{.check_study = false});
      if (value.error_scale_limit < s.error_scale_limit) {
        s.error_scale_limit = value.error_scale_limit;
        s.error_scale_limit_key = fmt::format("{} (with {} = {})", value.error_scale_limit_key,
                                              study.key, study.values[i]);
      }
    } catch (const InputError& e) {
      const std::string key = fmt::format("study.values[{}]", i);
      ctx.fail(key, e.expected(), e.found(),
               fmt::format("key 'study.values' element [{}]: with {} = {}: {}", i, study.key,
                           study.values[i], e.message()));
    }
  }
}

Scenario build(Context& ctx, const toml::table& root, const std::filesystem::path& path,
               const std::vector<ScenarioOverride>& base_overrides, BuildOptions options) {
  Scenario s;
  s.source_path = path;

  // [scenario] first: it names the system, which decides the other sections.
  const toml::node* info = root.get("scenario");
  if (info == nullptr) {
    throw InputError(SourceLocation{ctx.file(), 1, 1}, "scenario", "a table", "nothing",
                     "missing table [scenario]");
  }
  if (!info->is_table()) {
    throw InputError(ctx.at(info->source()), "scenario", "a table", schema::describe_node(*info));
  }
  const TableReader info_reader(ctx, *info->as_table(), "scenario",
                                schema::scenario_section_keys());
  schema::read_scenario_info(info_reader, s);
  const schema::SystemDef& sys = *schema::find_system(s.info.system_name);

  std::vector<std::vector<std::string>> children;  // kept alive for the readers' spans
  children.reserve(sys.sections.size() + 1);
  children.push_back(children_of(sys, ""));
  const TableReader root_reader(ctx, root, "", schema::root_keys(), children.back());

  for (const schema::SectionUse& use : sys.sections) {
    if (use.path == "scenario") continue;
    const schema::SectionDef* def = schema::find_section(use.path, use.variant);
    const std::vector<std::string> parts = split_path(use.path);
    // The parent is present: parents come first, and a missing required parent has thrown.
    const toml::table* parent = &root;
    std::string parent_path;
    for (std::size_t i = 0; i + 1 < parts.size() && parent != nullptr; ++i) {
      const toml::node* n = parent->get(parts[i]);
      parent = n == nullptr ? nullptr : n->as_table();
      parent_path += (i ? "." : "") + parts[i];
    }
    if (parent == nullptr) continue;  // an optional parent that is absent
    const toml::node* n = parent->get(parts.back());
    if (n == nullptr) {
      if (use.presence == schema::Presence::kOptional) continue;
      const SourceLocation where =
          parent_path.empty() ? SourceLocation{ctx.file(), 1, 1} : ctx.location_of(parent_path);
      throw InputError(where, std::string(use.path), "a table", "nothing",
                       parent_path.empty() ? fmt::format("missing table [{}]", use.path)
                                           : fmt::format("missing table [{}] in table [{}]",
                                                         use.path, parent_path));
    }
    if (!n->is_table()) {
      ctx.fail(std::string(use.path), "a table", schema::describe_node(*n));
    }
    children.push_back(children_of(sys, use.path));
    if (!def->variant.empty()) reject_shared_only_keys(ctx, *n->as_table(), *def, sys);
    const TableReader reader(ctx, *n->as_table(), std::string(use.path), def->keys,
                             children.back());
    if (def->read != nullptr) def->read(reader, s);
  }
  schema::read_maneuvers(root_reader, s);

  derive(ctx, s);
  check_sizes(ctx, s);
  check_atmosphere(ctx, s);
  check_intervals(ctx, s);
  check_maneuvers(ctx, s);
  check_key_times(ctx, s);
  check_proximity(ctx, s);
  check_planning(ctx, s);
  s.error_scale_limit = ctx.error_scale_limit();
  s.error_scale_limit_key = ctx.error_scale_limit_key();
  if (options.check_study) check_study(ctx, s, root, path, base_overrides);
  return s;
}

}  // namespace

Scenario load_scenario(const std::filesystem::path& path) {
  return load_scenario(path, std::span<const ScenarioOverride>{});
}

Scenario load_scenario(const std::filesystem::path& path,
                       std::span<const ScenarioOverride> overrides) {
  const std::string shown = path.string();
  const std::string text = read_text(path, shown);
  toml::table root = parse_toml(text, shown);
  const std::vector<ScenarioOverride> list(overrides.begin(), overrides.end());
  for (const ScenarioOverride& o : list) apply_override(root, o, shown);
  Context ctx(shown);
  return build(ctx, root, path, list, BuildOptions{});
}

double estimated_run_bytes(const Scenario& s, double samples) {
  const PointCost c = point_cost(s);
  const double points = s.output_points + static_cast<double>(s.timeline.key_times.size());
  return points * (c.fixed_bytes + c.per_sample_bytes * samples);
}

Scenario load_scenario_text(std::string_view text, const std::filesystem::path& shown) {
  const std::string name = shown.string();
  const toml::table root = parse_toml(std::string(text), name);
  Context ctx(name);
  return build(ctx, root, shown, {}, BuildOptions{});
}

// ---------------------------------------------------------------------------------------------
// describe()

namespace {

// Components below 1e-12 of the largest are shown as 0 (rounding residue of a rotation).
std::string vec(const Eigen::Vector3d& v, double scale = 1.0) {
  const Eigen::Vector3d w = v * scale;
  const double big = w.cwiseAbs().maxCoeff();
  const auto c = [big](double x) { return std::abs(x) <= 1e-12 * big ? 0.0 : x; };
  return fmt::format("[{:g}, {:g}, {:g}]", c(w(0)), c(w(1)), c(w(2)));
}

std::string mat(const Eigen::Matrix3d& m) {
  return fmt::format("[{}, {}, {}]", vec(m.row(0).transpose()), vec(m.row(1).transpose()),
                     vec(m.row(2).transpose()));
}

std::string tau(double t) { return std::isinf(t) ? std::string("inf (constant)") : seconds(t); }

std::string time_text(double t) { return fmt::format("{:g} s ({:g} min)", t, t / 60.0); }

void describe_vehicle(std::string& out, std::string_view label, const Vehicle& v) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(v.inertia_kg_m2);
  const Eigen::Vector3d p = eig.eigenvalues();
  out += fmt::format(
      "  {:<7}{:g} kg, inertia {} kg·m² (principal {:g}, {:g}, {:g}), Cd {:g}, area {:g} m², "
      "centre of pressure {} m (body)\n",
      label, v.mass_kg, mat(v.inertia_kg_m2), p(0), p(1), p(2), v.drag_coefficient, v.drag_area_m2,
      vec(v.center_of_pressure_body_m));
  out += fmt::format(
      "         aero 3σ: Cd {:g} %, area {:g} %, cp scale {:g} %, cp direction {:g} mrad, cp bias "
      "{:g} m, τ {}; unmodeled aero acceleration PSD {:g} m²/s³\n",
      300.0 * v.aero.drag_coefficient_sigma, 300.0 * v.aero.drag_area_sigma,
      300.0 * v.aero.cp_scale_factor_sigma, 3e3 * v.aero.cp_direction_sigma_rad,
      3.0 * v.aero.cp_bias_sigma_m, tau(v.aero.time_constant_s),
      v.aero.unmodeled_accel_psd_m2_per_s3);
}

}  // namespace

std::string describe(const Scenario& s) {
  using units::rad_to_deg;
  std::string out;
  const schema::SystemDef* sys = schema::find_system(s.info.system_name);
  out += fmt::format("Scenario '{}': {}\n", escape_terminal(s.info.name),
                     escape_terminal(s.info.description));
  out += fmt::format("  file     {}\n", escape_terminal(s.source_path.string()));
  out += fmt::format("  system   {} — {}\n", s.info.system_name,
                     sys == nullptr ? std::string_view("?") : sys->summary);
  out += fmt::format(
      "  filter   {} ({})\n", to_string(s.info.filter),
      s.info.filter == FilterMode::kEkf ? std::string("extended Kalman filter: partials at the "
                                                      "current estimate")
      : s.info.filter == FilterMode::kIekf
          ? fmt::format("iterated extended Kalman filter: {} Gauss–Newton iteration{} of each "
                        "measurement update",
                        s.info.iekf_iterations, s.info.iekf_iterations == 1 ? "" : "s")
          : std::string("partials along the reference trajectory"));

  const Timeline& tl = s.timeline;
  out += fmt::format(
      "Timeline: duration {}, output every {}; Monte Carlo step {}, LinCov step at most {}\n",
      time_text(tl.duration_s), seconds(tl.output_interval_s),
      seconds(s.simulation.integration_step_s), seconds(s.simulation.covariance_step_s));
  out += fmt::format(
      "  sizes: {:g} output points, {:g} Monte Carlo steps, {:g} LinCov steps at most; memory "
      "about {:.3g} MiB + {:.3g} MiB per Monte Carlo sample; --error-scale at most {}\n",
      s.output_points, s.integration_steps, s.covariance_steps,
      s.estimated_history_bytes / (1024.0 * 1024.0),
      (estimated_run_bytes(s, 1.0) - s.estimated_history_bytes) / (1024.0 * 1024.0),
      std::isinf(s.error_scale_limit) ? std::string("unbounded (every error is zero)")
                                      : fmt::format("{:.6g} (set by {})", s.error_scale_limit,
                                                    escape_terminal(s.error_scale_limit_key)));

  const Orbit& o = s.orbit;
  out += fmt::format(
      "Orbit (object, t = 0): altitude {:g} km (a = {:.3f} km), e = {:g}, i = {:g} deg, RAAN {:g} "
      "deg, ω {:g} deg, u {:g} deg\n",
      o.altitude_m / 1e3, o.semi_major_axis_m / 1e3, o.eccentricity, rad_to_deg(o.inclination_rad),
      rad_to_deg(o.raan_rad), rad_to_deg(o.arg_perigee_rad), rad_to_deg(o.arg_latitude_rad));
  out += fmt::format("  mean motion {:.6e} rad/s, period {:.2f} s ({:.2f} min)\n",
                     o.mean_motion_rad_per_s, o.period_s, o.period_s / 60.0);

  const bool six_dof = s.info.system == SystemKind::kRendezvous6Dof;
  const Environment& e = s.environment;
  const Atmosphere& a = e.atmosphere;
  out += fmt::format("Environment: μ {:.10g} m³/s², R_e {:.10g} m, J2 {:.10g}\n", e.mu_m3_per_s2,
                     e.earth_radius_m, e.j2);
  if (s.truth) {
    out += fmt::format("Truth dynamics: {} ({})\n", to_string(s.truth->dynamics),
                       s.truth->dynamics == TruthDynamics::kTwoBodyJ2
                           ? "both vehicles inertial, point mass + J2"
                           : "chaser relative state by Clohessy-Wiltshire");
  }
  if (six_dof) {
    out += fmt::format(
        "  atmosphere: exponential, ρ0 {:g} kg/m³ at {:g} km, scale height {:g} km; 3σ density "
        "{:g} %, scale height {:g} %, τ {}\n",
        a.reference_density_kg_per_m3, a.reference_altitude_m / 1e3, a.scale_height_m / 1e3,
        300.0 * a.density_sigma, 300.0 * a.scale_height_sigma, tau(a.time_constant_s));
  }

  if (six_dof) {
    out += "Vehicles:\n";
    describe_vehicle(out, "object", s.object);
    describe_vehicle(out, "chaser", s.chaser);
  }

  const InitialState& in = s.initial;
  out += "Initial state (t = 0; LVLH [downrange, crosstrack, altitude]):\n";
  out += fmt::format("  chaser position {} m (range {:.1f} m), velocity {} m/s\n",
                     vec(in.position_lvlh_m), in.position_lvlh_m.norm(),
                     vec(in.velocity_lvlh_m_per_s));
  if (six_dof) {
    out += fmt::format(
        "  object attitude w.r.t. LVLH {} deg, rate w.r.t. LVLH {} deg/s (plus the orbit rate)\n",
        vec(in.object_attitude_lvlh_rotvec_rad, rad_to_deg(1.0)),
        vec(in.object_rate_wrt_lvlh_rad_per_s, rad_to_deg(1.0)));
    out += "  chaser attitude: camera boresight on the object (pointing law, Eqs. 118-119)\n";
  }

  const InitialDispersion& d = s.errors.initial_dispersion;
  const InitialKnowledge& k = s.errors.initial_knowledge;
  out += "Initial errors (3σ; vectors per LVLH axis):      dispersion | knowledge\n";
  out += fmt::format("  relative position [m]                 {} | {}\n",
                     vec(d.relative_position_sigma_m, 3.0), vec(k.relative_position_sigma_m, 3.0));
  out += fmt::format("  relative velocity [m/s]               {} | {}\n",
                     vec(d.relative_velocity_sigma_m_per_s, 3.0),
                     vec(k.relative_velocity_sigma_m_per_s, 3.0));
  out += fmt::format("  object inertial position [m]          {} | {}\n",
                     vec(d.object_position_sigma_m, 3.0), vec(k.object_position_sigma_m, 3.0));
  out += fmt::format("  object inertial velocity [m/s]        {} | {}\n",
                     vec(d.object_velocity_sigma_m_per_s, 3.0),
                     vec(k.object_velocity_sigma_m_per_s, 3.0));
  if (six_dof) {
    out += fmt::format("  object attitude, rate [rad, mrad/s]   {:g}, {:g} | {:g}, {:g}\n",
                       3.0 * d.object_attitude_sigma_rad, 3e3 * d.object_rate_sigma_rad_per_s,
                       3.0 * k.object_attitude_sigma_rad, 3e3 * k.object_rate_sigma_rad_per_s);
    out += fmt::format(
        "  chaser attitude, rate [rad, mrad/s]   {:g}, {:g} | {:g}, (gyro: no rate state)\n",
        3.0 * d.chaser_attitude_sigma_rad, 3e3 * d.chaser_rate_sigma_rad_per_s,
        3.0 * k.chaser_attitude_sigma_rad);
  } else {
    out += "  (the object's inertial knowledge is not a navigation state of this system)\n";
  }

  const Disturbances& dist = s.errors.disturbances;
  out += fmt::format(
      "Disturbances (3σ): translational {:g} m/rev downrange, read as {} → relative "
      "acceleration PSD {:.4g} m²/s³ per axis, per vehicle (Eq. 59) {:.4g} m²/s³\n",
      3.0 * dist.translational_downrange_sigma_m_per_rev, to_string(dist.translational_model),
      dist.relative_accel_psd_m2_per_s3, dist.vehicle_accel_psd_m2_per_s3);
  if (six_dof) {
    out += fmt::format(
        "  rotational {:g} rad/rev per axis → angular acceleration PSD {:.4g} rad²/s³; torque "
        "PSD diagonal object {}, chaser {} N²·m²·s\n",
        3.0 * dist.rotational_sigma_rad_per_rev, dist.angular_accel_psd_rad2_per_s3,
        fmt::format("[{:.4g}, {:.4g}, {:.4g}]", dist.object_torque_psd_n2_m2_s(0, 0),
                    dist.object_torque_psd_n2_m2_s(1, 1), dist.object_torque_psd_n2_m2_s(2, 2)),
        fmt::format("[{:.4g}, {:.4g}, {:.4g}]", dist.chaser_torque_psd_n2_m2_s(0, 0),
                    dist.chaser_torque_psd_n2_m2_s(1, 1), dist.chaser_torque_psd_n2_m2_s(2, 2)));
  }

  out += "Sensors (3σ):\n";
  if (s.sensors.gyro) {
    const Gyro& g = *s.sensors.gyro;
    out += fmt::format(
        "  gyro, continuous: bias {:g} deg/h, scale factor {:g} ppm, misalignment {:g} mrad, "
        "random walk {:g} mrad/√s (S_η {:.4g} rad²/s); τ {}\n",
        rad_to_deg(3.0 * g.bias_sigma_rad_per_s) * 3600.0, 3e6 * g.scale_factor_sigma,
        3e3 * g.misalignment_sigma_rad, 3e3 * g.random_walk_sigma_rad_per_sqrt_s,
        g.random_walk_psd_rad2_per_s, tau(g.parameter_time_constant_s));
  }
  if (s.sensors.star_camera) {
    const StarCamera& c = *s.sensors.star_camera;
    out += fmt::format(
        "  star camera, every {}: noise {:g} mrad, misalignment {:g} mrad per axis; mounting {} "
        "deg; τ {}\n",
        seconds(c.interval_s), 3e3 * c.noise_sigma_rad, 3e3 * c.misalignment_sigma_rad,
        vec(c.mounting_rotvec_rad, rad_to_deg(1.0)), tau(c.parameter_time_constant_s));
  }
  if (s.sensors.optical_camera) {
    const OpticalCamera& c = *s.sensors.optical_camera;
    const Eigen::Matrix3d T_cam_body = rotvec_to_dcm(Eigen::Vector3d(c.mounting_rotvec_rad));
    const Eigen::Vector3d boresight_body = T_cam_body.transpose() * Eigen::Vector3d::UnitZ();
    out += fmt::format(
        "  optical tracking camera, every {}: tracks {}; noise {:g} mrad, misalignment {:g} mrad "
        "per axis; at {} m (body), mounting {} deg, boresight (camera +z) {} in body; τ {}\n",
        seconds(c.interval_s),
        c.tracking == TrackingMode::kCenter ? std::string("the object's centre of mass")
                                            : fmt::format("{} features", c.features.size()),
        3e3 * c.noise_sigma_rad, 3e3 * c.misalignment_sigma_rad, vec(c.position_body_m),
        vec(c.mounting_rotvec_rad, rad_to_deg(1.0)), vec(boresight_body),
        tau(c.parameter_time_constant_s));
    if (c.tracking == TrackingMode::kFeatures) {
      out += fmt::format("    feature position knowledge {:g} m per axis (constant)\n",
                         3.0 * c.feature_knowledge_sigma_m);
      for (const Feature& f : c.features) {
        out += fmt::format("    feature {:<10} at {} m (object body)\n", f.name,
                           vec(f.position_object_m));
      }
    }
  }

  if (s.sensors.range_camera) {
    const RangeCamera& c = *s.sensors.range_camera;
    out += fmt::format(
        "  range + focal-plane-angle camera, every {}: range noise {:g} m, bias {:g} m (τ {}); "
        "angle noise {:g} mrad, bias {:g} mrad (τ {}); residual gate {:g}σ\n",
        seconds(c.interval_s), 3.0 * c.range_noise_sigma_m, 3.0 * c.range_bias_sigma_m,
        tau(c.range_bias_time_constant_s), 3e3 * c.angle_noise_sigma_rad,
        3e3 * c.angle_bias_sigma_rad, tau(c.angle_bias_time_constant_s), c.residual_gate_sigma);
  }

  out += "Actuators (3σ):\n";
  if (s.actuators.thrusters) {
    const Thrusters& t = *s.actuators.thrusters;
    out += fmt::format(
        "  thrusters, impulsive Δv: direction {:g} mrad, bias {:g} mm/s, scale factor {:g} ppm, "
        "noise {:g} mm/s per burn; τ {}\n",
        3e3 * t.direction_sigma_rad, 3e3 * t.bias_sigma_m_per_s, 3e6 * t.scale_factor_sigma,
        3e3 * t.noise_sigma_m_per_s, tau(t.parameter_time_constant_s));
  }
  if (s.actuators.wheels) {
    const Wheels& w = *s.actuators.wheels;
    out += fmt::format(
        "  momentum wheels: direction {:g} mrad, bias {:g} mN·m, scale factor {:g} ppm, noise "
        "{:g} mN·m·√s (PSD {:.4g} N²·m²·s); τ {}\n",
        3e3 * w.direction_sigma_rad, 3e3 * w.bias_sigma_n_m, 3e6 * w.scale_factor_sigma,
        3e3 * w.noise_sigma_n_m_sqrt_s, w.noise_psd_n2_m2_s, tau(w.parameter_time_constant_s));
  }

  if (six_dof || s.control.attitude || s.control.translation) out += "Control:\n";
  if (s.control.attitude) {
    const AttitudeControl& c = *s.control.attitude;
    out += fmt::format(
        "  attitude PD: ω_n {:g} rad/s, ζ {:g} → K_θ diag {} N·m/rad, K_ω diag {} N·m·s/rad; "
        "camera pointed at the object beyond {:g} m, object attitude matched within (offset {} "
        "deg)\n",
        c.natural_frequency_rad_per_s, c.damping_ratio, vec(c.attitude_gain_n_m_per_rad.diagonal()),
        vec(c.rate_gain_n_m_s_per_rad.diagonal()), c.pointing_range_m,
        vec(c.desired_offset_object_rotvec_rad, rad_to_deg(1.0)));
  }
  if (s.control.translation) {
    const TranslationControl& c = *s.control.translation;
    out += fmt::format("  translation PD: a Δv every {}, k_r {:g} 1/s, k_v {:g}\n",
                       seconds(c.interval_s), c.position_gain_per_s, c.velocity_gain);
  }

  out += "Maneuvers:\n";
  if (s.maneuvers.empty()) out += "  none\n";
  for (const Maneuver& m : s.maneuvers) {
    switch (m.kind) {
      case ManeuverKind::kCwTarget:
        out += fmt::format(
            "  {:<12} t = {:<22} cw_target: aim {} m LVLH at t = {} ({:g} min transfer)\n", m.name,
            time_text(m.t_s), vec(m.aim_lvlh_m), seconds(m.arrival_t_s),
            (m.arrival_t_s - m.t_s) / 60.0);
        break;
      case ManeuverKind::kCwMidcourse:
        out += fmt::format(
            "  {:<12} t = {:<22} cw_midcourse: re-targets '{}' (T−{:g} min) to {} m\n", m.name,
            time_text(m.t_s), m.targeting, (m.arrival_t_s - m.t_s) / 60.0, vec(m.aim_lvlh_m));
        break;
      case ManeuverKind::kNullVelocity:
        out += fmt::format(
            "  {:<12} t = {:<22} null_velocity: nulls the LVLH relative velocity at the arrival "
            "of '{}'\n",
            m.name, time_text(m.t_s), m.targeting);
        break;
    }
  }
  if (s.proximity) {
    const Proximity& p = *s.proximity;
    out += fmt::format(
        "Proximity approach: from t = {}, range {:g} m → {:g} m at {:g} m/s (reached at t = {}); "
        "docking port {} m (object), approach axis {}, attach point {} m (chaser)\n",
        seconds(p.start_t_s), p.start_range_m, p.end_range_m, p.approach_speed_m_per_s,
        seconds(p.end_t_s), vec(p.docking_port_object_m), vec(p.approach_axis_object),
        vec(p.attach_point_chaser_m));
  }
  if (s.planning) {
    const Planning& p = *s.planning;
    std::string options;
    for (const double dt : p.options_before_arrival_s) {
      options += fmt::format("T−{:g} min, ", dt / 60.0);
    }
    out += fmt::format(
        "Planning: place '{}' at {}or none; least 3σ Δv with relative position dispersion at "
        "the arrival within {:g} m 3σ per axis\n",
        p.maneuver, options, 3.0 * p.arrival_position_dispersion_sigma_m);
  }
  if (s.study) {
    std::string values;
    for (const double v : s.study->values)
      values += fmt::format("{}{:g}", values.empty() ? "" : ", ", v);
    out += fmt::format("Study: {} = [{}] — {}\n", escape_terminal(s.study->key), values,
                       escape_terminal(s.study->description));
  }
  out += "Key times:\n";
  if (tl.key_times.empty()) out += "  none\n";
  for (const KeyTime& kt : tl.key_times) {
    if (kt.side == EventSide::kNone) {
      out += fmt::format("  {:<16} t = {}\n", kt.name, seconds(kt.t_s));
    } else {
      out += fmt::format("  {:<16} t = {} ({} '{}')\n", kt.name, seconds(kt.t_s),
                         to_string(kt.side), kt.event);
    }
  }
  return out;
}

}  // namespace lincov_mc::core
