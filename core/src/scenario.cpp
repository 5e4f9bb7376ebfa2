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
  toml::array* in_entries = nullptr;  // an array of tables `node` is an entry of (by name)
  for (const PathStep& step : *steps) {
    in_table = nullptr;
    in_array = nullptr;
    in_entries = nullptr;
    if (toml::table* t = node->as_table()) {
      node = t->get(step.name);
      in_table = t;
      key = step.name;
    } else if (toml::array* a = node->as_array(); a != nullptr && a->is_array_of_tables()) {
      toml::node* found = nullptr;
      for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::node* n = a->get(i)->as_table()->get("name");
        if (n != nullptr && n->value<std::string>() == step.name) {
          found = a->get(i);
          element = i;
        }
      }
      if (found == nullptr) {
        override_error(
            o, shown, "a number in the file", "no such entry",
            fmt::format("expected a number in the file, found no entry named '{}' in '{}' "
                        "(entries: {})",
                        step.name, at, entry_names(*a)));
      }
      node = found;
      in_entries = a;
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
  if (o.remove) {
    // A table of a table, or an entry of an array of tables.
    if (in_entries != nullptr) {
      in_entries->erase(in_entries->cbegin() + static_cast<std::ptrdiff_t>(element));
    } else if (in_table != nullptr && node->is_table()) {
      in_table->erase(key);
    } else {
      override_error(o, shown, "a table or an entry of an array of tables",
                     schema::describe_node(*node),
                     fmt::format("expected a table or a named entry to remove, found {}",
                                 schema::describe_node(*node)));
    }
    return;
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
std::vector<std::string> children_of(const SystemSchema& sys, std::string_view parent) {
  std::vector<std::string> out;
  for (const schema::SectionUse& u : sys.sections) {
    const std::size_t dot = u.path.rfind('.');
    const std::string_view up =
        dot == std::string_view::npos ? std::string_view() : u.path.substr(0, dot);
    if (up == parent) out.emplace_back(u.path.substr(dot == std::string_view::npos ? 0 : dot + 1));
  }
  return out;
}

// A key the section refuses (SectionDef::refused: a key of this path in another system's or
// core's definition) is rejected with the reason, before the reader's unknown-key check (which
// would call it unknown). The first such key in file order.
void reject_refused_keys(Context& ctx, const toml::table& table, const schema::SectionDef& def,
                         const SystemSchema& sys) {
  if (def.refused.empty()) return;
  const toml::key* first = nullptr;
  for (const auto& [k, v] : table) {
    if (std::find(def.refused.begin(), def.refused.end(), k.str()) == def.refused.end()) continue;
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

// Bytes one output-grid point costs a run, and each kept Monte Carlo sample per point: each
// system's SystemSchema::point_cost (docs/scenarios.md, "Derived checks").
schema::PointCost point_cost(const Scenario& s) { return s.system_schema->point_cost; }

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
  if (!s.environment.atmosphere) return;
  const Atmosphere& a = *s.environment.atmosphere;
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
    ctx.fail(std::string(s.system_schema->covariance_step_key),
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

// Whether the system's files have the section `path`.
bool uses(const SystemSchema& sys, std::string_view path) {
  return std::any_of(sys.sections.begin(), sys.sections.end(),
                     [&](const schema::SectionUse& u) { return u.path == path; });
}

void derive(const Context& ctx, Scenario& s) {
  if (uses(*s.system_schema, "orbit")) {
    Orbit& o = s.orbit;
    o.semi_major_axis_m = s.environment.earth_radius_m + o.altitude_m;
    o.mean_motion_rad_per_s = mean_motion(s.environment.mu_m3_per_s2, o.semi_major_axis_m);
    o.period_s = units::orbit_period_s(o.mean_motion_rad_per_s);
    check_orbit(ctx, s);  // before the disturbance densities, which need a valid mean motion
  }
  s.system_schema->derive(ctx, s);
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
  s.system_schema->intervals(s, intervals);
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
  SystemSchemas systems;
  bool check_study = true;
};

Scenario build(Context& ctx, const toml::table& root, const std::filesystem::path& path,
               const std::vector<ScenarioOverride>& base_overrides, BuildOptions options);

void check_study(Context& ctx, Scenario& s, const toml::table& root,
                 const std::filesystem::path& path,
                 const std::vector<ScenarioOverride>& base_overrides,
                 const BuildOptions& base_options) {
  if (!s.study) return;
  const Study& study = *s.study;
  const std::vector<std::string> keys = scenario_keys(*s.system_schema);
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
          build(inner, copy, path, overrides,
                BuildOptions{.systems = base_options.systems, .check_study = false});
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
  // `system` names one of the systems given.
  std::vector<std::string_view> names;
  for (const SystemSchema* sys : options.systems) names.push_back(sys->name);
  std::vector<schema::KeySpec> info_keys(schema::scenario_section_keys().begin(),
                                         schema::scenario_section_keys().end());
  for (schema::KeySpec& k : info_keys) {
    if (k.name == "system") k.choices = names;
  }
  const TableReader info_reader(ctx, *info->as_table(), "scenario", info_keys);
  schema::read_scenario_info(info_reader, s);
  const SystemSchema& sys =
      **std::find_if(options.systems.begin(), options.systems.end(),
                     [&](const SystemSchema* x) { return x->name == s.info.system_name; });
  s.system_schema = &sys;
  s.system_section = SystemSectionSlot(sys.make_section());

  std::vector<std::vector<std::string>> children;  // kept alive for the readers' spans
  children.reserve(sys.sections.size() + 1);
  children.push_back(children_of(sys, ""));
  const TableReader root_reader(ctx, root, "", schema::root_keys(), children.back());

  for (const schema::SectionUse& use : sys.sections) {
    if (use.path == "scenario") continue;
    const schema::SectionDef* def = schema::find_section(sys, use.path);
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
    reject_refused_keys(ctx, *n->as_table(), *def, sys);
    const TableReader reader(ctx, *n->as_table(), std::string(use.path), def->keys,
                             children.back());
    if (def->read != nullptr) def->read(reader, s);
  }
  schema::read_maneuvers(root_reader, s);
  if (!s.maneuvers.empty() && !uses(sys, "orbit")) {
    // The [[maneuvers]] are CW-targeted (cw.hpp): they need the orbit's mean motion.
    ctx.fail(mkey(0, "kind"),
             fmt::format("no [[maneuvers]] with system = \"{}\" (its files have no [orbit] for "
                         "CW targeting)",
                         sys.name),
             fmt::format("\"{}\"", to_string(s.maneuvers[0].kind)));
  }

  derive(ctx, s);
  check_sizes(ctx, s);
  check_atmosphere(ctx, s);
  check_intervals(ctx, s);
  check_maneuvers(ctx, s);
  check_key_times(ctx, s);
  sys.check(ctx, s);
  check_planning(ctx, s);
  s.error_scale_limit = ctx.error_scale_limit();
  s.error_scale_limit_key = ctx.error_scale_limit_key();
  if (options.check_study) check_study(ctx, s, root, path, base_overrides, options);
  return s;
}

}  // namespace

Scenario load_scenario(const std::filesystem::path& path, SystemSchemas systems,
                       std::span<const ScenarioOverride> overrides) {
  const std::string shown = path.string();
  const std::string text = read_text(path, shown);
  toml::table root = parse_toml(text, shown);
  const std::vector<ScenarioOverride> list(overrides.begin(), overrides.end());
  for (const ScenarioOverride& o : list) apply_override(root, o, shown);
  Context ctx(shown);
  Scenario s = build(ctx, root, path, list, BuildOptions{.systems = systems});
  s.overrides = list;
  return s;
}

double estimated_run_bytes(const Scenario& s, double samples) {
  const schema::PointCost c = point_cost(s);
  const double points = s.output_points + static_cast<double>(s.timeline.key_times.size());
  return points * (c.fixed_bytes + c.per_sample_bytes * samples);
}

Scenario load_scenario_text(std::string_view text, const std::filesystem::path& shown,
                            SystemSchemas systems) {
  const std::string name = shown.string();
  const toml::table root = parse_toml(std::string(text), name);
  Context ctx(name);
  return build(ctx, root, shown, {}, BuildOptions{.systems = systems});
}

// ---------------------------------------------------------------------------------------------
// describe()

std::string describe(const Scenario& s) {
  using schema::in_file_unit;
  using schema::seconds_text;
  using schema::time_text;
  using units::rad_to_deg;
  const SystemSchema& sys = *s.system_schema;
  std::string out;
  out += fmt::format("Scenario '{}': {}\n", escape_terminal(s.info.name),
                     escape_terminal(s.info.description));
  out += fmt::format("  file     {}\n", escape_terminal(s.source_path.string()));
  out += fmt::format("  system   {} — {}\n", s.info.system_name, sys.summary);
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
      time_text(tl.duration_s), seconds_text(tl.output_interval_s),
      seconds_text(s.simulation.integration_step_s), seconds_text(s.simulation.covariance_step_s));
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
  const auto orbit_keys = schema::find_shared_section("orbit")->keys;
  out += fmt::format(
      "Orbit (object, t = 0): altitude {:g} km (a = {:.3f} km), e = {:g}, i = {:g} deg, RAAN {:g} "
      "deg, ω {:g} deg, u {:g} deg\n",
      in_file_unit(orbit_keys, "altitude_km", o.altitude_m),
      in_file_unit(orbit_keys, "altitude_km", o.semi_major_axis_m), o.eccentricity,
      rad_to_deg(o.inclination_rad), rad_to_deg(o.raan_rad), rad_to_deg(o.arg_perigee_rad),
      rad_to_deg(o.arg_latitude_rad));
  out += fmt::format("  mean motion {:.6e} rad/s, period {:.2f} s ({:.2f} min)\n",
                     o.mean_motion_rad_per_s, o.period_s, o.period_s / units::kSecondsPerMinute);

  const Environment& e = s.environment;
  out += fmt::format("Environment: μ {:.10g} m³/s², R_e {:.10g} m, J2 {:.10g}\n", e.mu_m3_per_s2,
                     e.earth_radius_m, e.j2);
  if (e.atmosphere) {
    const Atmosphere& a = *e.atmosphere;
    const auto keys = schema::find_shared_section("environment.atmosphere")->keys;
    out += fmt::format(
        "  atmosphere: exponential, ρ0 {:g} kg/m³ at {:g} km, scale height {:g} km; 3σ density "
        "{:g} %, scale height {:g} %, τ {}\n",
        a.reference_density_kg_per_m3,
        in_file_unit(keys, "reference_altitude_km", a.reference_altitude_m),
        in_file_unit(keys, "scale_height_km", a.scale_height_m),
        in_file_unit(keys, "density_sigma3_percent", a.density_sigma),
        in_file_unit(keys, "scale_height_sigma3_percent", a.scale_height_sigma),
        schema::tau_text(a.time_constant_s));
  }
  sys.describe_models(out, s);

  out += "Maneuvers:\n";
  if (s.maneuvers.empty()) out += "  none\n";
  for (const Maneuver& m : s.maneuvers) {
    const double transfer_min = (m.arrival_t_s - m.t_s) / units::kSecondsPerMinute;
    switch (m.kind) {
      case ManeuverKind::kCwTarget:
        out += fmt::format(
            "  {:<12} t = {:<22} cw_target: aim {} m LVLH at t = {} ({:g} min transfer)\n", m.name,
            time_text(m.t_s), schema::vec_text(m.aim_lvlh_m), seconds_text(m.arrival_t_s),
            transfer_min);
        break;
      case ManeuverKind::kCwMidcourse:
        out += fmt::format(
            "  {:<12} t = {:<22} cw_midcourse: re-targets '{}' (T−{:g} min) to {} m\n", m.name,
            time_text(m.t_s), m.targeting, transfer_min, schema::vec_text(m.aim_lvlh_m));
        break;
      case ManeuverKind::kNullVelocity:
        out += fmt::format(
            "  {:<12} t = {:<22} null_velocity: nulls the LVLH relative velocity at the arrival "
            "of '{}'\n",
            m.name, time_text(m.t_s), m.targeting);
        break;
    }
  }
  sys.describe_phases(out, s);
  if (s.planning) {
    const Planning& p = *s.planning;
    const auto keys = schema::find_shared_section("planning")->keys;
    std::string options;
    for (const double dt : p.options_before_arrival_s) {
      options += fmt::format("T−{:g} min, ",
                             in_file_unit(keys, "midcourse_options_min_before_arrival", dt));
    }
    out += fmt::format(
        "Planning: place '{}' at {}or none; least 3σ Δv with relative position dispersion at "
        "the arrival within {:g} m 3σ per axis\n",
        p.maneuver, options,
        in_file_unit(keys, "arrival_position_dispersion_sigma3_m",
                     p.arrival_position_dispersion_sigma_m));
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
      out += fmt::format("  {:<16} t = {}\n", kt.name, seconds_text(kt.t_s));
    } else {
      out += fmt::format("  {:<16} t = {} ({} '{}')\n", kt.name, seconds_text(kt.t_s),
                         to_string(kt.side), kt.event);
    }
  }
  return out;
}

}  // namespace lincov_mc::core
