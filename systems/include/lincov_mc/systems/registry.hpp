#pragma once

/// @file
/// The closed-loop systems that can be built from a scenario: one entry per system, the one
/// place that lists them. A new system adds its entry here (docs/adding_a_model.md); nothing
/// above this layer names a system.

#include <memory>
#include <optional>
#include <span>
#include <string_view>

#include "lincov_mc/core/closed_loop_system.hpp"
#include "lincov_mc/core/scenario.hpp"

namespace lincov_mc::systems {

/// One buildable system.
struct SystemEntry {
  /// `scenario.system` as written in files, e.g. "rendezvous_6dof".
  std::string_view name;
  /// Builds it from a validated scenario of that system. `filter` is `--filter` (replaces
  /// `scenario.filter` when given); `error_scale` is `--error-scale K`: every input error scaled
  /// by K in the system both engines fly, the reference unchanged.
  std::unique_ptr<core::ClosedLoopSystem> (*make)(const core::Scenario& scenario,
                                                  std::optional<core::FilterMode> filter,
                                                  double error_scale);
};

/// Every buildable system, in a fixed order.
std::span<const SystemEntry> system_registry();

/// The entry named `name`, or nullptr.
const SystemEntry* find_system(std::string_view name);

}  // namespace lincov_mc::systems
