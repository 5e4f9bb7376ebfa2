#pragma once

/// @file
/// The generic validating reader of the project's TOML inputs (scenarios, campaigns): key
/// specifications (type, unit, range, error power), a reader over one toml++ table that checks
/// every key against them and records where each key is, the did-you-mean suggestion, and the
/// file:line:col InputError every bad value throws. core's scenario schema (the shared sections
/// and the systems' registries, core/src/scenario_schema.hpp) and any section a system reads are
/// built on it.

#include <toml++/toml.h>

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "lincov_mc/core/input_error.hpp"

namespace lincov_mc::core::schema {

/// The TOML shape a key must have.
enum class Type {
  kNumber,         // a float or an integer
  kString,         // any string
  kName,           // a non-empty string of letters, digits, '_', '-', '+', '.'
  kEnum,           // one of KeySpec::choices
  kVec3,           // an array of 3 numbers
  kMat3,           // an array of 3 arrays of 3 numbers
  kNumberList,     // a non-empty array of numbers
  kArrayOfTables,  // [[name]] entries (read with TableReader::tables)
};

/// The range check of a number (applied to each element of a vector, matrix or list). Every
/// check but kUnitVector bounds the number by KeySpec::lo and KeySpec::hi (inclusive): every
/// number of a scenario has a physical range (docs/scenarios.md, "Physical ranges").
enum class Check {
  kNonNegative,     // 0 = lo ≤ x ≤ hi
  kPositive,        // 0 < lo ≤ x ≤ hi
  kPositiveOrInf,   // 0 < lo ≤ x ≤ hi, or +inf (Markov time constants: inf = random constant)
  kRange,           // lo ≤ x ≤ hi
  kRotationVector,  // kVec3 only: elements in [lo, hi], |θ| ≤ 180 [deg]
  kUnitVector,      // kVec3 only: finite, |v| = 1 within 1e-6
  kInertia,         // kMat3 only: elements in [−hi, hi], symmetric positive-definite, the
                    // smallest principal moment ≥ lo, principal moments obey the triangle
                    // inequality
};

/// One key of a table.
struct KeySpec {
  std::string_view name;
  Type type = Type::kNumber;
  std::string_view unit = {};  // shown in messages as " [unit]"
  Check check = Check::kRange;
  double lo = 0.0;  // bounds, inclusive (see Check)
  double hi = 0.0;
  std::span<const std::string_view> choices = {};  // kEnum
  bool required = true;
  /// An input error that `--error-scale K` scales: 1 for a σ (×K), 2 for a noise density
  /// (×K²), 0 for anything else. Context::error_scale_limit() follows these.
  int error_power = 0;
};

/// What a key expects, in words: "a non-negative number [deg/h]".
std::string expectation(const KeySpec& spec);

/// A short rendering of what a node holds, for "found ...": `-3.0`, `nan`, `"text"`,
/// `an array of 2 elements`, `a table`.
std::string describe_node(const toml::node& node);

/// The candidate closest to `word` by edit distance (optimal string alignment, case-insensitive)
/// if it is close enough to be a plausible typo, else "".
std::string closest_match(std::string_view word, std::span<const std::string> candidates);

/// Shared state of one load: the file name, and where each key was found.
class Context {
 public:
  explicit Context(std::string file) : file_(std::move(file)) {}

  const std::string& file() const { return file_; }
  SourceLocation at(const toml::source_region& region) const;
  /// Records (or looks up) the location of a full key path such as "maneuvers[2].t_s".
  void remember(const std::string& key, SourceLocation where);
  /// The recorded location of a key; the file with line 0 if it was never seen.
  SourceLocation location_of(const std::string& key) const;

  /// Throws InputError at the recorded location of `key`.
  [[noreturn]] void fail(const std::string& key, std::string expected, std::string found,
                         std::string message = {}) const;

  /// Records an error input of `key` (value > 0, upper bound hi, scaled by K^power): the
  /// largest K that keeps it within range is (hi/value)^(1/power).
  void note_error(const std::string& key, double value, double hi, int power);
  /// The largest K over every error input noted (inf if none is nonzero), and its key.
  double error_scale_limit() const { return error_scale_limit_; }
  const std::string& error_scale_limit_key() const { return error_scale_limit_key_; }

 private:
  std::string file_;
  double error_scale_limit_ = std::numeric_limits<double>::infinity();
  std::string error_scale_limit_key_;
  std::unordered_map<std::string, SourceLocation> locations_;
};

/// A validating view of one table. The constructor checks that every key of the table is one of
/// `keys` or one of `children` (sub-table names) and throws "unknown key ..., did you mean ...?"
/// for the first one (in file order) that is not. The getters check presence, type and range
/// against the KeySpec of that name, convert nothing, and throw InputError naming the key.
class TableReader {
 public:
  /// @param path full dotted path of the table ("" for the root, "maneuvers[1]" for an element)
  /// @param check_keys false to defer the unknown-key check to check_keys() (tables whose key
  ///        set depends on one of their values, such as a maneuver's kind)
  TableReader(Context& ctx, const toml::table& table, std::string path,
              std::span<const KeySpec> keys, std::span<const std::string> children = {},
              bool check_keys = true);

  /// Re-checks the table's keys against another key set (and the children given at
  /// construction); later getters use these specs. @throws InputError for an unknown key.
  void check_keys(std::span<const KeySpec> keys);

  const std::string& path() const { return path_; }
  const toml::table& table() const { return *table_; }
  /// "path.key" (or "key" at the root).
  std::string key_path(std::string_view key) const;
  /// Where the table starts (its header line).
  SourceLocation location() const { return location_; }
  bool has(std::string_view key) const;

  double number(std::string_view key) const;
  std::string string(std::string_view key) const;
  Eigen::Vector3d vec3(std::string_view key) const;
  Eigen::Matrix3d mat3(std::string_view key) const;
  std::vector<double> number_list(std::string_view key) const;
  /// The tables of an array of tables, with paths "key[0]", "key[1]", ...; empty if an optional
  /// key is absent. Each is checked against `element_keys` (unless check_keys is false).
  std::vector<TableReader> tables(std::string_view key, std::span<const KeySpec> element_keys,
                                  bool check_keys = true) const;

  /// A sub-table (a child section), checked like the root of a new reader.
  TableReader child(std::string_view name, std::span<const KeySpec> keys,
                    std::span<const std::string> children) const;
  /// Throws for a present key that cannot be used together with the current values (for
  /// example `features` with tracking = "center").
  [[noreturn]] void fail_key(std::string_view key, std::string expected, std::string found,
                             std::string message = {}) const;
  /// Throws "missing key 'path.key'" at the table's location.
  [[noreturn]] void fail_missing(std::string_view key, std::string expected) const;

  Context& context() const { return *ctx_; }

 private:
  const KeySpec& spec(std::string_view key) const;
  /// The node of a required key (throws if missing), or nullptr for an absent optional key.
  const toml::node* node(const KeySpec& spec) const;
  double checked_number(const KeySpec& spec, const toml::node& value, const std::string& where,
                        SourceLocation loc) const;
  void check_unknown(std::span<const KeySpec> keys) const;

  Context* ctx_;
  const toml::table* table_;
  std::string path_;
  SourceLocation location_;
  std::span<const KeySpec> keys_;
  std::span<const std::string> children_;
};

}  // namespace lincov_mc::core::schema
