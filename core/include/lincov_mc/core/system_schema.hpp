#pragma once

/// @file
/// What a closed-loop system tells the scenario reader about its own part of a scenario file
/// (docs/adding_a_model.md, docs/scenarios.md "Extending the schema"). core/ reads the shared
/// sections — [scenario], [timeline], [simulation], [orbit], [environment], the [[maneuvers]],
/// [planning], [study] — and checks everything that spans them; each system (systems/) gives a
/// `SystemSchema`: its sections' key tables and readers, the typed section they fill, the values
/// it derives, its cross-checks and its part of `describe()`. `load_scenario` is passed the
/// schemas of every system it may meet (systems::load_scenario passes the registry's).
///
/// The key-specification constructors below (Sigma, Tau, Vec, ...) and the physical-range
/// bounds are the ones every section uses, so a system's keys obey the same rules as core's
/// (docs/scenarios.md, "Physical ranges").

#include <Eigen/Core>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "lincov_mc/core/scenario_error_keys.hpp"
#include "lincov_mc/core/schema.hpp"
#include "lincov_mc/core/units.hpp"

namespace lincov_mc::core {

struct Scenario;
class SystemSection;

namespace schema {

// ---------------------------------------------------------------------------------------------
// Physical ranges: docs/scenarios.md, "Physical ranges", gives each bound and its reason.

inline constexpr double kMaxDuration_s = 864000.0;      // 10 days
inline constexpr double kMinStep_s = 1e-4;              // 0.1 ms
inline constexpr double kMaxTau_s = 1e9;                // ~32 years (inf: a random constant)
inline constexpr double kMinTau_s = 1.0;                // faster than 1 s is noise, not a parameter
inline constexpr double kMaxAngleSigma3_mrad = 1000.0;  // 1 rad 3σ: the small-angle error model
inline constexpr double kMaxAngleSigma3_rad = 1.0;
inline constexpr double kMaxPpm = 1e5;                 // 10 % scale factor 3σ
inline constexpr double kMaxPercent = 300.0;           // a 100 % 1σ relative error
inline constexpr double kMaxRelativePosition_m = 1e6;  // CW relative motion: ≪ orbit radius
inline constexpr double kMaxRelativeVelocity_m_per_s = 1e3;
inline constexpr double kMaxBodyOffset_m = 100.0;  // points on a vehicle's body
inline constexpr double kMaxAngleDeg = 360.0;      // orbit angles, one turn either way

// ---------------------------------------------------------------------------------------------
// Key specifications

constexpr KeySpec Num(std::string_view name, std::string_view unit, double lo, double hi) {
  return KeySpec{.name = name,
                 .type = Type::kNumber,
                 .unit = unit,
                 .check = Check::kRange,
                 .lo = lo,
                 .hi = hi};
}
/// A 3σ error (scaled by --error-scale K): 0 ≤ x ≤ hi.
constexpr KeySpec Sigma(std::string_view name, std::string_view unit, double hi) {
  return KeySpec{.name = name,
                 .type = Type::kNumber,
                 .unit = unit,
                 .check = Check::kNonNegative,
                 .lo = 0.0,
                 .hi = hi,
                 .error_power = 1};
}
/// A noise density (scaled by K²): 0 ≤ x ≤ hi.
constexpr KeySpec Psd(std::string_view name, std::string_view unit, double hi) {
  KeySpec s = Sigma(name, unit, hi);
  s.error_power = 2;
  return s;
}
/// A non-negative quantity that is not an error: 0 ≤ x ≤ hi.
constexpr KeySpec NonNegative(std::string_view name, std::string_view unit, double hi) {
  KeySpec s = Sigma(name, unit, hi);
  s.error_power = 0;
  return s;
}
/// A strictly positive quantity: 0 < lo ≤ x ≤ hi.
constexpr KeySpec Positive(std::string_view name, std::string_view unit, double lo, double hi) {
  return KeySpec{.name = name,
                 .type = Type::kNumber,
                 .unit = unit,
                 .check = Check::kPositive,
                 .lo = lo,
                 .hi = hi};
}
/// A Markov time constant: kMinTau_s ≤ τ ≤ kMaxTau_s, or inf (a random constant).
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
/// A time within the longest duration.
constexpr KeySpec Time(std::string_view name) { return Num(name, "s", 0.0, kMaxDuration_s); }
/// A vector whose elements lie in [lo, hi].
constexpr KeySpec Vec(std::string_view name, std::string_view unit, double lo, double hi) {
  return KeySpec{
      .name = name, .type = Type::kVec3, .unit = unit, .check = Check::kRange, .lo = lo, .hi = hi};
}
/// A vector of 3σ errors per axis (scaled by K): elements in [0, hi].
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
/// An inertia: elements in [-hi, hi], the smallest principal moment ≥ lo.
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

// ---------------------------------------------------------------------------------------------
// Sections

/// Whether a section must or may appear in a system's files.
enum class Presence { kRequired, kOptional };

/// The keys of one entry of an array of tables `key` of a section ([[timeline.key_times]]).
struct ArrayKeys {
  std::string_view key;
  std::span<const KeySpec> element_keys;
};

/// A table of the schema: its dotted path, keys, and the function that reads it into the
/// scenario (nullptr for a group such as [sensors] that holds only sub-tables).
///
/// A system may give its own definition of a shared section's path (translational_3dof's
/// [simulation] has no covariance_step_s). `refused` lists keys that the section has elsewhere
/// (another system's or core's definition) and that this one rejects with the reason `without`:
/// "key '...': expected no such key with system = \"...\" (<without>), found ..."; any other
/// unknown key gets the usual "unknown key ..., did you mean ...?".
struct SectionDef {
  std::string_view path;
  std::span<const KeySpec> keys;
  void (*read)(const TableReader& table, Scenario& out);
  std::span<const std::string_view> refused = {};
  std::string_view without = {};
  /// The entries' keys of each array of tables among `keys` (for scenario_keys()).
  std::span<const ArrayKeys> arrays = {};
};

/// One section of a system's files, in reading order (parents before children).
struct SectionUse {
  std::string_view path;
  Presence presence;
};

/// The memory one output-grid point costs a run, and each kept Monte Carlo sample per point
/// [bytes] (docs/scenarios.md, "Derived checks"), measured per system.
struct PointCost {
  double fixed_bytes = 0.0;
  double per_sample_bytes = 0.0;
};

// ---------------------------------------------------------------------------------------------
// Reading and showing values in file units

/// The value of an enumeration key, as the index of its spelling in `choices`.
template <typename E>
E choice(const TableReader& t, std::string_view key, std::span<const std::string_view> choices) {
  const std::string value = t.string(key);
  for (std::size_t i = 0; i < choices.size(); ++i) {
    if (choices[i] == value) return static_cast<E>(i);
  }
  throw std::logic_error("scenario schema: enum value passed validation but is unknown");
}
/// 1σ as a fraction of a 3σ key in percent / ppm; 1σ [rad] of a 3σ key in mrad.
double percent_sigma(const TableReader& t, std::string_view key);
double ppm_sigma(const TableReader& t, std::string_view key);
double mrad_sigma(const TableReader& t, std::string_view key);
/// A rotation vector key in degrees, in radians.
Eigen::Vector3d rotvec_rad(const TableReader& t, std::string_view key);

/// The SI value of one file unit (`KeySpec::unit`): "mrad" → 1e-3, "deg/h" → π/(180·3600), ...,
/// from the conversions of units.hpp that the readers use.
/// @throws std::logic_error for a unit the table does not list
double si_per_file_unit(std::string_view unit);

/// An SI value shown in the unit of the key `name` of `keys`, as written in files: a 3σ key
/// (`*_sigma3_*`) shows 3 × the 1σ value. For describe().
/// @throws std::logic_error if `keys` has no key `name`
double in_file_unit(std::span<const KeySpec> keys, std::string_view name, double si);
/// The unit of the key `name` of `keys` ("mrad", "ppm", ...).
std::string_view unit_of(std::span<const KeySpec> keys, std::string_view name);

/// Texts describe() uses: a vector (components below 1e-12 of the largest shown as 0, after
/// multiplying by `scale`), a 3×3 matrix, a time, a time with minutes, a Markov τ.
std::string vec_text(const Eigen::Vector3d& v, double scale = 1.0);
std::string mat_text(const Eigen::Matrix3d& m);
std::string seconds_text(double t_s);
std::string time_text(double t_s);
std::string tau_text(double t_s);

}  // namespace schema

/// A closed-loop system's own part of the scenario: what its sections were read into. Each
/// system derives its section type from `SystemSectionOf<T>` (systems/).
class SystemSection {
 public:
  virtual ~SystemSection() = default;
  virtual std::unique_ptr<SystemSection> clone() const = 0;
};

/// CRTP base giving a section type its clone() and the maker a SystemSchema points at.
template <typename Derived>
class SystemSectionOf : public SystemSection {
 public:
  std::unique_ptr<SystemSection> clone() const override {
    return std::make_unique<Derived>(static_cast<const Derived&>(*this));
  }
  static std::unique_ptr<SystemSection> make() { return std::make_unique<Derived>(); }
};

/// A system's scenario schema: the sections its files have, how they are read, derived,
/// checked and described.
struct SystemSchema {
  std::string_view name;     ///< `scenario.system` as written, e.g. "rendezvous_6dof"
  std::string_view summary;  ///< one line for describe() and `validate`
  /// Every section of the system's files in reading order: core's shared paths ("timeline",
  /// "orbit", ...) and the system's own. A path is read with the system's own definition of it
  /// when `own_sections` has one, else with core's.
  std::span<const schema::SectionUse> sections;
  std::span<const schema::SectionDef> own_sections;
  /// A new, empty section of the system's type; the readers fill it.
  std::unique_ptr<SystemSection> (*make_section)();
  /// Values derived from several sections, after the orbit's (its mean motion is known).
  void (*derive)(const schema::Context& ctx, Scenario& s);
  /// The discrete intervals the integration step must resolve, with their keys.
  void (*intervals)(const Scenario& s, std::vector<std::pair<std::string, double>>& out);
  /// The system's cross-checks, after the maneuvers' and key times'.
  void (*check)(const schema::Context& ctx, const Scenario& s);
  /// describe(): the models (after the environment) and the phases (after the maneuvers).
  void (*describe_models)(std::string& out, const Scenario& s);
  void (*describe_phases)(std::string& out, const Scenario& s);
  schema::PointCost point_cost;
  /// The key that sets the LinCov step (messages about it): "simulation.covariance_step_s",
  /// or the integration step's key where one step serves both engines.
  std::string_view covariance_step_key;
};

/// Every key (full dotted path, arrays of tables as `name[]`) that a scenario for the system may
/// contain, in schema order; tables appear as their own entries.
std::vector<std::string> scenario_keys(const SystemSchema& system);

/// Every error key (KeySpec::error_power > 0) of the system's sections, in schema order.
std::vector<ErrorKey> scenario_error_keys(const SystemSchema& system);

}  // namespace lincov_mc::core
