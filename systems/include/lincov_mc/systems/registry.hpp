#pragma once

/// @file
/// The closed-loop systems that can be built from a scenario: one entry per system. An entry
/// gives the system's scenario schema (one of system_schemas(), scenario_schemas.hpp: what
/// load_scenario reads files with) and builds the system from a scenario. A new system adds its
/// schema there and its entry here, in the same order (test Registry.EverySchemaHasItsSystem;
/// docs/adding_a_model.md); nothing above this layer names a system.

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
#include "lincov_mc/systems/scenario_schemas.hpp"

namespace lincov_mc::systems {

/// One buildable system.
struct SystemEntry {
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
  /// `scenario.system` as written in files, e.g. "rendezvous_6dof" (the schema's name).
  std::string_view name() const { return schema().name; }
};

/// Every buildable system, in a fixed order.
std::span<const SystemEntry> system_registry();

/// The entry named `name`, or nullptr.
const SystemEntry* find_system(std::string_view name);

}  // namespace lincov_mc::systems
