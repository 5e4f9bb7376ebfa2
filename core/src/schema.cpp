// The generic validating reader (lincov_mc/core/schema.hpp): InputError's message, the
// expectation and found-value texts, the did-you-mean match, Context and TableReader.

#include "lincov_mc/core/schema.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "lincov_mc/core/text_escape.hpp"
#include "lincov_mc/core/units.hpp"

namespace lincov_mc::core {

// ---------------------------------------------------------------------------------------------
// InputError

namespace {

std::string one_line(std::string text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else {
      out += c;
    }
  }
  return out;
}

std::string compose_message(const SourceLocation& where, const std::string& key,
                            const std::string& expected, const std::string& found,
                            const std::string& message) {
  std::string text = message;
  if (text.empty()) {
    text = fmt::format("key '{}': expected {}, found {}", key, expected, found);
  }
  std::string prefix = where.file.empty() ? std::string("<input>") : where.file;
  if (where.line > 0) {
    prefix += fmt::format(":{}:{}", where.line, std::max(where.column, 1));
  }
  return escape_terminal(one_line(prefix + ": " + text));
}

}  // namespace

InputError::InputError(SourceLocation where, std::string key, std::string expected,
                       std::string found, std::string message)
    : std::runtime_error(compose_message(where, key, expected, found, message)),
      where_(std::move(where)),
      key_(std::move(key)),
      expected_(std::move(expected)),
      found_(std::move(found)),
      message_(message.empty()
                   ? fmt::format("key '{}': expected {}, found {}", key_, expected_, found_)
                   : std::move(message)) {}

namespace schema {

// ---------------------------------------------------------------------------------------------
// Messages

namespace {

std::string with_unit(std::string text, std::string_view unit) {
  if (!unit.empty() && unit != "-") {
    text += fmt::format(" [{}]", unit);
  }
  return text;
}

std::string number_expectation(Check check, double lo, double hi, std::string_view unit) {
  switch (check) {
    case Check::kNonNegative:
      return with_unit(fmt::format("a non-negative number ≤ {:g}", hi), unit);
    case Check::kPositiveOrInf:
      return with_unit(fmt::format("a number in [{:g}, {:g}] or inf", lo, hi), unit);
    case Check::kPositive:
    case Check::kRange:
    case Check::kRotationVector:
    case Check::kInertia:
      return with_unit(fmt::format("a number in [{:g}, {:g}]", lo, hi), unit);
    case Check::kUnitVector:
      break;
  }
  return with_unit("a finite number", unit);
}

std::string quoted_list(std::span<const std::string_view> choices) {
  std::string out;
  for (std::size_t i = 0; i < choices.size(); ++i) {
    if (i > 0) out += i + 1 == choices.size() ? " or " : ", ";
    out += fmt::format("\"{}\"", choices[i]);
  }
  return out;
}

std::string escaped(std::string_view s) {
  std::string out;
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}

}  // namespace

std::string expectation(const KeySpec& spec) {
  switch (spec.type) {
    case Type::kNumber:
      return number_expectation(spec.check, spec.lo, spec.hi, spec.unit);
    case Type::kString:
      return "a string";
    case Type::kName:
      return "a non-empty name (letters, digits, '_', '-', '+', '.')";
    case Type::kEnum:
      return "one of " + quoted_list(spec.choices);
    case Type::kVec3:
      if (spec.check == Check::kRotationVector) {
        return with_unit("an array of 3 numbers, a rotation vector of at most 180 deg", spec.unit);
      }
      if (spec.check == Check::kUnitVector) return "an array of 3 numbers of unit length";
      if (spec.check == Check::kNonNegative) {
        return with_unit(fmt::format("an array of 3 non-negative numbers ≤ {:g}", spec.hi),
                         spec.unit);
      }
      return with_unit(fmt::format("an array of 3 numbers in [{:g}, {:g}]", spec.lo, spec.hi),
                       spec.unit);
    case Type::kMat3:
      return with_unit(
          fmt::format("a 3×3 array of arrays of numbers in [{:g}, {:g}]: a symmetric "
                      "positive-definite inertia whose smallest principal moment is ≥ {:g} and "
                      "whose principal moments satisfy the triangle inequality",
                      -spec.hi, spec.hi, spec.lo),
          spec.unit);
    case Type::kNumberList:
      return fmt::format("a non-empty array, each element {}",
                         number_expectation(spec.check, spec.lo, spec.hi, spec.unit));
    case Type::kArrayOfTables:
      return "an array of tables ([[...]])";
  }
  return "?";
}

std::string describe_node(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array: {
      const toml::array& a = *node.as_array();
      if (a.is_array_of_tables() && !a.empty()) {
        return fmt::format("an array of {} table{}", a.size(), a.size() == 1 ? "" : "s");
      }
      return fmt::format("an array of {} element{}", a.size(), a.size() == 1 ? "" : "s");
    }
    case toml::node_type::string:
      return fmt::format("\"{}\"", escaped(node.as_string()->get()));
    case toml::node_type::floating_point: {
      std::ostringstream os;
      os << *node.as_floating_point();
      return os.str();
    }
    case toml::node_type::integer: {
      std::ostringstream os;
      os << *node.as_integer();
      return os.str();
    }
    case toml::node_type::boolean:
      return node.as_boolean()->get() ? "true" : "false";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

namespace {

// Optimal string alignment distance (Levenshtein plus adjacent transpositions), ASCII
// case-insensitive.
std::size_t edit_distance(std::string_view a, std::string_view b) {
  const auto lower = [](char c) {
    return static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  };
  const std::size_t n = a.size();
  const std::size_t m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1, 0));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) &&
          lower(a[i - 2]) == lower(b[j - 1])) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
}

}  // namespace

std::string closest_match(std::string_view word, std::span<const std::string> candidates) {
  std::string best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const std::string& c : candidates) {
    const std::size_t dist = edit_distance(word, c);
    if (dist < best_distance) {
      best_distance = dist;
      best = c;
    }
  }
  // A plausible typo: a few edits, relative to the length of the word.
  const std::size_t limit = std::max<std::size_t>(2, std::max(word.size(), best.size()) / 3);
  return best_distance <= limit ? best : std::string();
}

// ---------------------------------------------------------------------------------------------
// Context

SourceLocation Context::at(const toml::source_region& region) const {
  return SourceLocation{file_, static_cast<int>(region.begin.line),
                        static_cast<int>(region.begin.column)};
}

void Context::remember(const std::string& key, SourceLocation where) {
  locations_.insert_or_assign(key, std::move(where));
}

SourceLocation Context::location_of(const std::string& key) const {
  const auto it = locations_.find(key);
  if (it != locations_.end()) return it->second;
  return SourceLocation{file_, 0, 0};
}

void Context::note_error(const std::string& key, double value, double hi, int power) {
  if (!(value > 0.0)) return;
  const double limit = power == 2 ? std::sqrt(hi / value) : hi / value;
  if (limit < error_scale_limit_) {
    error_scale_limit_ = limit;
    error_scale_limit_key_ = key;
  }
}

void Context::fail(const std::string& key, std::string expected, std::string found,
                   std::string message) const {
  throw InputError(location_of(key), key, std::move(expected), std::move(found),
                   std::move(message));
}

// ---------------------------------------------------------------------------------------------
// TableReader

namespace {

bool is_valid_name(std::string_view s) {
  if (s.empty()) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '+' ||
           c == '.';
  });
}

bool is_number(const toml::node& n) { return n.is_floating_point() || n.is_integer(); }

double as_double(const toml::node& n) { return n.value<double>().value(); }

bool passes(Check check, double x, double lo, double hi) {
  switch (check) {
    case Check::kPositiveOrInf:
      return x == std::numeric_limits<double>::infinity() || (x >= lo && x <= hi);
    case Check::kNonNegative:
    case Check::kPositive:
    case Check::kRange:
    case Check::kRotationVector:
    case Check::kInertia:
      return std::isfinite(x) && x >= lo && x <= hi;
    case Check::kUnitVector:
      return std::isfinite(x);
  }
  return false;
}

// The check applied to each element of a vector or matrix, and its bounds.
Check element_check(Check check) {
  switch (check) {
    case Check::kRotationVector:
    case Check::kInertia:
      return Check::kRange;
    default:
      return check;
  }
}
double element_lo(const KeySpec& s) { return s.check == Check::kInertia ? -s.hi : s.lo; }

}  // namespace

TableReader::TableReader(Context& ctx, const toml::table& table, std::string path,
                         std::span<const KeySpec> keys, std::span<const std::string> children,
                         bool check_keys)
    : ctx_(&ctx),
      table_(&table),
      path_(std::move(path)),
      location_(ctx.at(table.source())),
      keys_(keys),
      children_(children) {
  if (location_.line == 0) location_ = SourceLocation{ctx.file(), 1, 1};
  if (!path_.empty()) ctx.remember(path_, location_);
  for (const auto& [k, v] : table) {
    const std::string full = key_path(k.str());
    // A sub-table starts at its header; a key-value at its key.
    const bool header_table = v.is_table() || v.is_array_of_tables();
    SourceLocation where = ctx.at(header_table ? v.source() : k.source());
    if (where.line == 0) where = ctx.at(k.source());
    ctx.remember(full, where);
  }
  if (check_keys) check_unknown(keys_);
}

void TableReader::check_keys(std::span<const KeySpec> keys) {
  keys_ = keys;
  check_unknown(keys_);
}

void TableReader::check_unknown(std::span<const KeySpec> keys) const {
  const toml::key* first = nullptr;
  for (const auto& [k, v] : *table_) {
    const std::string_view name = k.str();
    const bool known =
        std::any_of(keys.begin(), keys.end(), [&](const KeySpec& s) { return s.name == name; }) ||
        std::any_of(children_.begin(), children_.end(),
                    [&](const std::string& c) { return c == name; });
    if (known) continue;
    const auto& src = k.source().begin;
    if (first == nullptr || src.line < first->source().begin.line ||
        (src.line == first->source().begin.line && src.column < first->source().begin.column)) {
      first = &k;
    }
  }
  if (first == nullptr) return;
  std::vector<std::string> valid;
  for (const KeySpec& s : keys) valid.emplace_back(s.name);
  for (const std::string& c : children_) valid.push_back(c);
  const std::string full = key_path(first->str());
  const std::string where_text =
      path_.empty() ? std::string("at the top level") : fmt::format("in [{}]", path_);
  const std::string suggestion = closest_match(first->str(), valid);
  std::string list;
  for (std::size_t i = 0; i < valid.size(); ++i) list += (i ? ", " : "") + valid[i];
  const std::string message =
      suggestion.empty()
          ? fmt::format("unknown key '{}' {}; valid keys: {}", full, where_text, list)
          : fmt::format("unknown key '{}' {}, did you mean '{}'?", full, where_text, suggestion);
  throw InputError(ctx_->location_of(full), full, "one of the keys valid " + where_text,
                   std::string(first->str()), message);
}

std::string TableReader::key_path(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

bool TableReader::has(std::string_view key) const { return table_->contains(key); }

const KeySpec& TableReader::spec(std::string_view key) const {
  for (const KeySpec& s : keys_) {
    if (s.name == key) return s;
  }
  throw std::logic_error(fmt::format("scenario schema: no key '{}' in [{}]", key, path_));
}

void TableReader::fail_key(std::string_view key, std::string expected, std::string found,
                           std::string message) const {
  ctx_->fail(key_path(key), std::move(expected), std::move(found), std::move(message));
}

void TableReader::fail_missing(std::string_view key, std::string expected) const {
  const std::string full = key_path(key);
  const std::string table_name =
      path_.empty() ? std::string("the top level") : fmt::format("table [{}]", path_);
  throw InputError(location_, full, expected, "nothing",
                   fmt::format("missing key '{}' in {}: expected {}", full, table_name, expected));
}

const toml::node* TableReader::node(const KeySpec& s) const {
  const toml::node* n = table_->get(s.name);
  if (n == nullptr && s.required) fail_missing(s.name, expectation(s));
  return n;
}

double TableReader::checked_number(const KeySpec& s, const toml::node& value,
                                   const std::string& where, SourceLocation loc) const {
  const Check check = element_check(s.check);
  const double lo = element_lo(s);
  if (!is_number(value) || !passes(check, as_double(value), lo, s.hi)) {
    const std::string expected = number_expectation(check, lo, s.hi, s.unit);
    const std::string found = describe_node(value);
    const std::string key = key_path(s.name);
    std::string message;
    if (where != key) {
      message = fmt::format("key '{}'{}: expected {}, found {}", key, where.substr(key.size()),
                            expected, found);
    }
    throw InputError(loc, key, expected, found, message);
  }
  const double x = as_double(value);
  if (s.error_power > 0) ctx_->note_error(where, x, s.hi, s.error_power);
  return x;
}

double TableReader::number(std::string_view key) const {
  const KeySpec& s = spec(key);
  const toml::node* n = node(s);
  if (n == nullptr) return std::numeric_limits<double>::quiet_NaN();
  const std::string full = key_path(key);
  return checked_number(s, *n, full, ctx_->location_of(full));
}

std::string TableReader::string(std::string_view key) const {
  const KeySpec& s = spec(key);
  const toml::node* n = node(s);
  if (n == nullptr) return {};
  const std::string full = key_path(key);
  if (!n->is_string()) fail_key(key, expectation(s), describe_node(*n));
  std::string value = n->as_string()->get();
  if (s.type == Type::kName && !is_valid_name(value)) {
    fail_key(key, expectation(s), describe_node(*n));
  }
  if (s.type == Type::kEnum) {
    const bool ok = std::any_of(s.choices.begin(), s.choices.end(),
                                [&](std::string_view c) { return c == value; });
    if (!ok) {
      std::vector<std::string> options(s.choices.begin(), s.choices.end());
      const std::string suggestion = closest_match(value, options);
      std::string message =
          fmt::format("key '{}': expected {}, found {}", full, expectation(s), describe_node(*n));
      if (!suggestion.empty()) message += fmt::format(", did you mean \"{}\"?", suggestion);
      fail_key(key, expectation(s), describe_node(*n), message);
    }
  }
  return value;
}

Eigen::Vector3d TableReader::vec3(std::string_view key) const {
  const KeySpec& s = spec(key);
  const toml::node* n = node(s);
  if (n == nullptr) return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  const std::string full = key_path(key);
  const toml::array* a = n->as_array();
  if (a == nullptr || a->size() != 3) fail_key(key, expectation(s), describe_node(*n));
  Eigen::Vector3d v;
  for (std::size_t i = 0; i < 3; ++i) {
    const toml::node& e = *a->get(i);
    SourceLocation loc = ctx_->at(e.source());
    if (loc.line == 0) loc = ctx_->location_of(full);
    v(static_cast<Eigen::Index>(i)) =
        checked_number(s, e, fmt::format("{} element [{}]", full, i), loc);
  }
  if (s.check == Check::kRotationVector && v.norm() > 180.0 * (1.0 + 1e-12)) {
    fail_key(key, expectation(s),
             fmt::format("{} (|θ| = {:.6g} {})", describe_node(*n), v.norm(), s.unit));
  }
  if (s.check == Check::kUnitVector && std::abs(v.norm() - 1.0) > 1e-6) {
    fail_key(key, expectation(s), fmt::format("{} (length {:.9g})", describe_node(*n), v.norm()));
  }
  return v;
}

Eigen::Matrix3d TableReader::mat3(std::string_view key) const {
  const KeySpec& s = spec(key);
  const toml::node* n = node(s);
  if (n == nullptr) return Eigen::Matrix3d::Constant(std::numeric_limits<double>::quiet_NaN());
  const std::string full = key_path(key);
  const toml::array* a = n->as_array();
  if (a == nullptr || a->size() != 3) fail_key(key, expectation(s), describe_node(*n));
  Eigen::Matrix3d m;
  for (std::size_t i = 0; i < 3; ++i) {
    const toml::array* row = a->get(i)->as_array();
    if (row == nullptr || row->size() != 3) {
      fail_key(key, expectation(s), fmt::format("row [{}] {}", i, describe_node(*a->get(i))));
    }
    for (std::size_t j = 0; j < 3; ++j) {
      const toml::node& e = *row->get(j);
      SourceLocation loc = ctx_->at(e.source());
      if (loc.line == 0) loc = ctx_->location_of(full);
      m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
          checked_number(s, e, fmt::format("{} element [{}][{}]", full, i, j), loc);
    }
  }
  if (s.check == Check::kInertia) {
    const double scale = m.cwiseAbs().maxCoeff();
    const bool symmetric = (m - m.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * scale;
    bool ok = symmetric && scale > 0.0;
    std::string why = symmetric ? "" : "not symmetric";
    if (ok) {
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m);
      const Eigen::Vector3d p = eig.eigenvalues();  // ascending
      if (!(p(0) > 0.0)) {
        ok = false;
        why = fmt::format("principal moments {:.6g}, {:.6g}, {:.6g}: not positive-definite", p(0),
                          p(1), p(2));
      } else if (p(0) < s.lo) {
        ok = false;
        why = fmt::format("principal moments {:.6g}, {:.6g}, {:.6g}: the smallest is below {:g}",
                          p(0), p(1), p(2), s.lo);
      } else if (p(2) > (p(0) + p(1)) * (1.0 + 1e-9)) {
        ok = false;
        why = fmt::format(
            "principal moments {:.6g}, {:.6g}, {:.6g}: the largest exceeds the sum of the others",
            p(0), p(1), p(2));
      }
    } else if (scale == 0.0) {
      why = "all zero";
    }
    if (!ok) fail_key(key, expectation(s), why);
  }
  return m;
}

std::vector<double> TableReader::number_list(std::string_view key) const {
  const KeySpec& s = spec(key);
  const toml::node* n = node(s);
  if (n == nullptr) return {};
  const std::string full = key_path(key);
  const toml::array* a = n->as_array();
  if (a == nullptr || a->empty()) fail_key(key, expectation(s), describe_node(*n));
  std::vector<double> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    SourceLocation loc = ctx_->at(e.source());
    if (loc.line == 0) loc = ctx_->location_of(full);
    out.push_back(checked_number(s, e, fmt::format("{} element [{}]", full, i), loc));
    ctx_->remember(fmt::format("{}[{}]", full, i), loc);
  }
  return out;
}

std::vector<TableReader> TableReader::tables(std::string_view key,
                                             std::span<const KeySpec> element_keys,
                                             bool check_keys) const {
  const KeySpec& s = spec(key);
  const toml::node* n = node(s);
  std::vector<TableReader> out;
  if (n == nullptr) return out;
  const toml::array* a = n->as_array();
  if (a == nullptr || !a->is_array_of_tables()) {
    fail_key(key, fmt::format("an array of tables ([[{}]] entries)", key_path(key)),
             describe_node(*n));
  }
  for (std::size_t i = 0; i < a->size(); ++i) {
    out.emplace_back(*ctx_, *a->get(i)->as_table(), fmt::format("{}[{}]", key_path(key), i),
                     element_keys, std::span<const std::string>{}, check_keys);
  }
  return out;
}

TableReader TableReader::child(std::string_view name, std::span<const KeySpec> keys,
                               std::span<const std::string> children) const {
  const toml::node* n = table_->get(name);
  if (n == nullptr) {
    fail_missing(name, "a table");
  }
  if (!n->is_table()) fail_key(name, "a table", describe_node(*n));
  return TableReader(*ctx_, *n->as_table(), key_path(name), keys, children);
}

}  // namespace schema
}  // namespace lincov_mc::core
