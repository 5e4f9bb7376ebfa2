#pragma once

/// @file
/// The closed-loop systems that can be built from a scenario: one entry per system, the one
/// place that lists them. An entry gives the system's scenario schema (its sections, read by
/// load_scenario below) and builds the system from a scenario. A new system adds its entry here
/// (docs/adding_a_model.md); nothing above this layer names a system.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "lincov_mc/core/closed_loop_system.hpp"
#include "lincov_mc/core/jacobian_check.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/core/scenario_error_keys.hpp"

namespace lincov_mc::systems {

/// One buildable system.
struct SystemEntry {
  /// `scenario.system` as written in files, e.g. "rendezvous_6dof".
  std::string_view name;
  /// Its scenario schema (its own sections, their checks and description).
  const core::SystemSchema& (*schema)();
  /// Builds it from a validated scenario of that system. `filter` is `--filter` (replaces
  /// `scenario.filter` when given); `error_scale` is `--error-scale K`: every input error scaled
  /// by K in the system both engines fly, the reference unchanged.
  std::unique_ptr<core::ClosedLoopSystem> (*make)(const core::Scenario& scenario,
                                                  std::optional<core::FilterMode> filter,
                                                  double error_scale);
  /// `check-jacobians SCENARIO`: the system's own assembled-model checks beyond the closed loop's
  /// (the 6-DOF truth model's F_x ... D_w at `points` random states of the scenario's model);
  /// empty where the closed-loop check covers the model.
  std::vector<core::JacobianCheckResult> (*check_model_jacobians)(const core::Scenario& scenario,
                                                                  int points, std::uint64_t seed);
};

/// Every buildable system, in a fixed order.
std::span<const SystemEntry> system_registry();

/// The entry named `name`, or nullptr.
const SystemEntry* find_system(std::string_view name);

/// Every entry's schema, in the registry's order (what core::load_scenario is given).
core::SystemSchemas system_schemas();

/// core::load_scenario() with every registered system: reads and fully validates a scenario
/// file, with numeric values replaced by `overrides` before validation.
/// @throws core::InputError for the first problem found, naming file, line, column and key
core::Scenario load_scenario(const std::filesystem::path& path,
                             std::span<const core::ScenarioOverride> overrides = {});

/// load_scenario() of a file's text already in memory (the fuzzer's entry, tests/fuzz).
core::Scenario load_scenario_text(std::string_view text, const std::filesystem::path& shown);

/// The names of the systems a scenario may name in `scenario.system`.
std::vector<std::string> known_systems();

/// Every key (full dotted path, arrays of tables as `name[]`) that a scenario for `system` may
/// contain, in schema order; tables appear as their own entries. For docs and tooling.
/// @throws std::invalid_argument for an unknown system
std::vector<std::string> scenario_keys(std::string_view system);

/// Every error key of a system's sections (core::scenario_error_keys).
/// @throws std::invalid_argument for an unknown system
std::vector<core::ErrorKey> scenario_error_keys(std::string_view system);

}  // namespace lincov_mc::systems
