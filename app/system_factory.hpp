#pragma once

/// @file
/// Builds the closed-loop system a scenario names (`scenario.system`) from the systems' registry
/// (systems/registry.hpp), with the command line's choices; an unknown system is bad input.

#include <memory>
#include <optional>
#include <string>

#include "lincov_mc/core/closed_loop_system.hpp"
#include "lincov_mc/core/scenario.hpp"

namespace lincov_mc::app {

/// Command-line choices that change how a system is built.
struct SystemRequest {
  /// `--filter ekf|reference|iekf`: overrides `scenario.filter`.
  std::optional<core::FilterMode> filter;
  /// `--error-scale K`: every input error (initial, parameter, noise) scaled by K in the system
  /// both engines fly; the reference is unchanged (the nonlinearity diagnostic).
  double error_scale = 1.0;
  /// `--only-source NAME`: the system with only that error source in its truth, its flight
  /// software as in the full run (core::ClosedLoopSystem::only_source()); "": every source.
  std::string only_source;
};

/// The system for `scenario`.
/// @throws core::InputError naming `scenario.system` (file and line) when no closed-loop
///         implementation of that system exists yet.
std::unique_ptr<core::ClosedLoopSystem> make_system(const core::Scenario& scenario,
                                                    const SystemRequest& request);

/// Names of the systems make_system() can build.
std::vector<std::string> buildable_systems();

}  // namespace lincov_mc::app
