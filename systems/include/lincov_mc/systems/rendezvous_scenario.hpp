#pragma once

/// @file
/// The 6-DOF rendezvous system built from a scenario file (`system = "rendezvous_6dof"`,
/// docs/scenarios.md; scenarios/example_a.toml, example_b.toml). Mapping
/// (docs/models/rendezvous_system.md, "From the scenario"):
/// - the truth model: rendezvous_truth_options() (every truth constant);
/// - the flight computer's constants: matched_nav_params() — the paper's filter is tuned to the
///   truth's statistics, so its gravity, object inertia, parameter σ and τ, noise PSDs, camera
///   mounts and noise are the truth's (Table 1);
/// - `[control.attitude]` → K_θ, K_ω, the switch range, q_des^o; the boresight is the optical
///   camera's +z in chaser axes (T̄_optrk^cᵀ e_z);
/// - `[orbit]`, `[initial]`, `[timeline]`, `[simulation]` (integration_step_s → the control /
///   gyro period, covariance_step_s → the propagation step of both engines),
///   `[sensors.*] interval_s`, `[[maneuvers]]` (cw_target and cw_midcourse → CW targeting to the
///   resolved aim point and arrival; null_velocity), `[errors.initial_*]`.

#include <memory>
#include <optional>

#include "lincov_mc/core/closed_loop_system.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/systems/rendezvous_system.hpp"

namespace lincov_mc::systems {

/// Every constant of the truth model from a rendezvous_6dof scenario (docs/models/truth.md,
/// "From the scenario").
/// @throws std::invalid_argument if the scenario is not a rendezvous_6dof one or lacks a sensor
///         or actuator section the truth model needs.
truth::RendezvousTruthOptions rendezvous_truth_options(const core::Scenario& s);

/// The flight computer's constants equal to the truth model's (file comment).
flight::RendezvousNavParams matched_nav_params(const truth::RendezvousTruth& truth);

/// The options of a rendezvous_6dof scenario.
/// @throws std::invalid_argument if the scenario is not a rendezvous_6dof one or lacks a section.
RendezvousOptions rendezvous_options_from_scenario(const core::Scenario& scenario);

/// The closed-loop system of a rendezvous_6dof scenario; `filter_override` is `--filter`,
/// `error_scale` is `--error-scale K` (scale_errors()).
std::unique_ptr<core::ClosedLoopSystem> make_rendezvous_system(
    const core::Scenario& scenario, std::optional<core::FilterMode> filter_override,
    double error_scale = 1.0);

}  // namespace lincov_mc::systems
