// `--error-scale K` from the systems' tables of error fields (systems/error_scaling.hpp): every
// error key of the schema (systems::scenario_error_keys()) is claimed by a field of each system
// that reads it, each key fills exactly the fields that claim it, and scaling the options by K is
// scaling every error key of the file by K^power.

#include "lincov_mc/systems/error_scaling.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "lincov_mc/core/closed_loop_system.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/core/scenario_error_keys.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/systems/rendezvous_scenario.hpp"
#include "lincov_mc/systems/translational_scenario.hpp"
#include "lincov_results_equal.hpp"

namespace lincov_mc::systems {
namespace {

/// One system: its name in the schema, a shipped scenario with every error key of the system
/// (example_b_short tracks features, so it has feature_knowledge_sigma3_m), its options from a
/// scenario and its table.
template <typename Options>
struct SystemCase {
  const char* system;
  const char* scenario;
  Options (*options)(const core::Scenario&);
  std::span<const ErrorField<Options>> (*fields)();
  std::unique_ptr<core::ClosedLoopSystem> (*build)(const Options&);
};

template <typename System, typename Options>
std::unique_ptr<core::ClosedLoopSystem> Build(const Options& o) {
  return std::make_unique<System>(o);
}

const SystemCase<RendezvousOptions> kRendezvous{
    "rendezvous_6dof", "scenarios/example_b_short.toml", &rendezvous_options_from_scenario,
    &rendezvous_error_fields, &Build<RendezvousSystem, RendezvousOptions>};
const SystemCase<TranslationalOptions> kTranslational{
    "translational_3dof", "scenarios/translational.toml", &translational_options_from_scenario,
    &translational_error_fields, &Build<TranslationalSystem, TranslationalOptions>};

std::string fmt_element(const std::string& key, int j) {
  return key + "[" + std::to_string(j) + "]";
}

/// Every double of every field, in table order.
template <typename Options>
std::vector<std::vector<double>> FieldValues(Options o, std::span<const ErrorField<Options>> t) {
  std::vector<std::vector<double>> out;
  std::vector<double*> p;
  for (const ErrorField<Options>& f : t) {
    p.clear();
    f.values(o, p);
    std::vector<double> v;
    for (const double* x : p) v.push_back(*x);
    out.push_back(std::move(v));
  }
  return out;
}

/// A value of each error key (each element of a vector key) inside its range [0, hi], and ×2
/// inside it: hi/1000, a little different for each key and element so that no two agree by
/// accident; times K^power. One group of overrides per key.
using Overrides = std::vector<std::vector<core::ScenarioOverride>>;
Overrides ErrorValues(const std::vector<core::ErrorKey>& keys, double k = 1.0) {
  Overrides out;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    std::vector<core::ScenarioOverride> group;
    for (int j = 0; j < keys[i].components; ++j) {
      const double v = keys[i].hi * 1e-3 * (1.0 + static_cast<double>(i) / 64.0 + j / 256.0);
      group.push_back({keys[i].components == 1 ? keys[i].key : fmt_element(keys[i].key, j),
                       v * std::pow(k, keys[i].power)});
    }
    out.push_back(std::move(group));
  }
  return out;
}

template <typename Options>
Options OptionsOf(const SystemCase<Options>& c, const Overrides& groups) {
  std::vector<core::ScenarioOverride> o;
  for (const auto& g : groups) o.insert(o.end(), g.begin(), g.end());
  return c.options(systems::load_scenario(c.scenario, o));
}

template <typename Options>
void ExpectEveryErrorKeyClaimed(const SystemCase<Options>& c) {
  SCOPED_TRACE(c.system);
  const std::vector<core::ErrorKey> keys = systems::scenario_error_keys(c.system);
  ASSERT_FALSE(keys.empty());
  std::set<std::string> schema_keys;
  for (const core::ErrorKey& k : keys) schema_keys.insert(k.key);
  std::set<std::string> claimed;
  for (const ErrorField<Options>& f : c.fields()) {
    EXPECT_TRUE(f.power == 1 || f.power == 2) << f.name;
    for (const std::string_view k : f.keys) {
      claimed.emplace(k);
      EXPECT_TRUE(schema_keys.count(std::string(k)) == 1)
          << "field " << f.name << " claims '" << k << "', not an error key of " << c.system;
    }
  }
  for (const core::ErrorKey& k : keys) {
    EXPECT_TRUE(claimed.count(k.key) == 1)
        << "error key '" << k.key << "' of " << c.system
        << " is claimed by no field of its error-scaling table: --error-scale would not reach it";
  }
  // No double scaled twice.
  Options o = OptionsOf(c, ErrorValues(keys));
  std::vector<double*> p;
  for (const ErrorField<Options>& f : c.fields()) f.values(o, p);
  std::vector<double*> sorted = p;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_TRUE(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end());
}

TEST(ErrorScaling, EveryErrorKeyOfTheSchemaIsClaimed) {
  ExpectEveryErrorKeyClaimed(kRendezvous);
  ExpectEveryErrorKeyClaimed(kTranslational);
}

// Doubling one error key in the file changes the fields that claim it (at least one) and no
// other: each claim is what the key fills.
template <typename Options>
void ExpectEachKeyFillsItsFields(const SystemCase<Options>& c) {
  SCOPED_TRACE(c.system);
  const std::vector<core::ErrorKey> keys = systems::scenario_error_keys(c.system);
  const Overrides base = ErrorValues(keys);
  const auto t = c.fields();
  const std::vector<std::vector<double>> v0 = FieldValues(OptionsOf(c, base), t);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    Overrides o = base;
    for (core::ScenarioOverride& e : o[i]) e.value *= 2.0;
    const std::vector<std::vector<double>> v1 = FieldValues(OptionsOf(c, o), t);
    bool changed = false;
    for (std::size_t f = 0; f < t.size(); ++f) {
      const bool claims =
          std::find(t[f].keys.begin(), t[f].keys.end(), keys[i].key) != t[f].keys.end();
      if (claims) {
        changed = changed || v1[f] != v0[f];
      } else {
        EXPECT_EQ(v1[f], v0[f]) << "'" << keys[i].key << "' changes " << t[f].name
                                << ", which does not claim it";
      }
    }
    EXPECT_TRUE(changed) << "'" << keys[i].key << "' changes none of the fields that claim it";
  }
}

TEST(ErrorScaling, EachKeyFillsTheFieldsThatClaimIt) {
  ExpectEachKeyFillsItsFields(kRendezvous);
  ExpectEachKeyFillsItsFields(kTranslational);
}

// scale_errors(options of the file, K) against the options of the file with every error key ×
// K^power: with K = 0.5 (a power of two, which commutes with rounding) bit-identical; with K = 0.1
// within 4 ulps (the file's (K·x)/3 against the options' K·(x/3)).
template <typename Options>
void ExpectScalingTheOptionsIsScalingTheFile(const SystemCase<Options>& c) {
  SCOPED_TRACE(c.system);
  const std::vector<core::ErrorKey> keys = systems::scenario_error_keys(c.system);
  const auto t = c.fields();
  const Options one = OptionsOf(c, ErrorValues(keys));
  const std::vector<std::vector<double>> v1 = FieldValues(one, t);
  for (std::size_t f = 0; f < t.size(); ++f) {
    if (t[f].keys.empty()) continue;
    EXPECT_TRUE(std::any_of(v1[f].begin(), v1[f].end(), [](double x) { return x != 0.0; }))
        << t[f].name << ": the error values fill it";
  }
  for (const double k : {0.5, 0.1}) {
    SCOPED_TRACE(k);
    const std::vector<std::vector<double>> scaled = FieldValues(scale_errors(one, k), t);
    const std::vector<std::vector<double>> file =
        FieldValues(OptionsOf(c, ErrorValues(keys, k)), t);
    for (std::size_t f = 0; f < t.size(); ++f) {
      if (t[f].keys.empty()) continue;  // no key: not in the file
      ASSERT_EQ(scaled[f].size(), file[f].size());
      for (std::size_t j = 0; j < file[f].size(); ++j) {
        if (k == 0.5) {
          EXPECT_EQ(scaled[f][j], file[f][j]) << t[f].name << "[" << j << "]";
        } else {
          EXPECT_NEAR(scaled[f][j], file[f][j], 4.0 * 2.3e-16 * std::abs(file[f][j]))
              << t[f].name << "[" << j << "]";
        }
      }
    }
  }
}

TEST(ErrorScaling, ScalingTheOptionsIsScalingTheFile) {
  ExpectScalingTheOptionsIsScalingTheFile(kRendezvous);
  ExpectScalingTheOptionsIsScalingTheFile(kTranslational);
}

// The same through the system: LinCov of scale_errors(options, 0.5) is LinCov of the file with
// every error key × 0.5^power, statistic for statistic (==). This reaches what the table does not
// list: an options field an error key fills but no table entry scales makes the runs differ.
template <typename Options>
void ExpectTheSameLinCov(const SystemCase<Options>& c) {
  SCOPED_TRACE(c.system);
  const std::vector<core::ErrorKey> keys = systems::scenario_error_keys(c.system);
  const Options scaled = scale_errors(OptionsOf(c, ErrorValues(keys)), 0.5);
  const Options file = OptionsOf(c, ErrorValues(keys, 0.5));
  EXPECT_TRUE(testing::SameLinCovResults(lincov::run_lincov(*c.build(scaled)),
                                         lincov::run_lincov(*c.build(file))));
}

TEST(ErrorScaling, ScaledOptionsFlyTheScaledFilesLinCov) {
  ExpectTheSameLinCov(kRendezvous);
  ExpectTheSameLinCov(kTranslational);
}

// The two lists agree: every schema a file may name (system_schemas(), what files are read with)
// has the registry entry that builds its system, in the same order, and every entry's schema is
// one of them. A schema added without its entry would validate files that no command can fly.
TEST(Registry, EverySchemaHasItsSystem) {
  const core::SystemSchemas schemas = system_schemas();
  const std::span<const SystemEntry> entries = system_registry();
  ASSERT_EQ(schemas.size(), entries.size());
  for (std::size_t i = 0; i < schemas.size(); ++i) {
    EXPECT_EQ(&entries[i].schema(), schemas[i]) << schemas[i]->name;
    EXPECT_EQ(find_system(schemas[i]->name), &entries[i]) << schemas[i]->name;
  }
  EXPECT_EQ(find_system("no_such_system"), nullptr);
}

}  // namespace
}  // namespace lincov_mc::systems
