#pragma once

/// @file
/// The translational 3-DOF system built from a scenario file (`system = "translational_3dof"`,
/// docs/scenarios.md "Systems"; scenarios/translational.toml is the Example-A-like default).
///
/// Mapping (file → TranslationalOptions; the parser has already converted 3σ to 1σ and file units
/// to SI, core/scenario.hpp):
/// - `[truth] dynamics` → dynamics; `[scenario] filter` → filter (ekf / reference);
/// - `[environment]` → μ, R_e, J2; `[orbit]` (circular) → altitude, inclination, RAAN, u;
/// - `[initial]` → r0_lvlh_m, v0_lvlh_m_per_s;
/// - `[timeline]` → duration_s, output_interval_s; `[simulation] integration_step_s` →
///   max_step_s (the one driver step of both engines);
/// - `[errors.initial_dispersion]` relative → sigma_rel_*, object → sigma_object_*;
///   `[errors.initial_knowledge]` → sigma_knowledge_*;
/// - `[errors.disturbances]`: the derived *relative* white-acceleration PSD q_rel (per LVLH axis)
///   → filter_accel_psd_rel = q_rel and accel_psd_per_vehicle = q_rel / 2 (the two vehicles'
///   disturbances are independent, Eq. 60);
/// - `[actuators.thrusters]` → Δv execution σ (scale, misalignment, bias, noise) and τ_Δv;
/// - `[sensors.range_camera]` → measurement interval, range / angle noise and bias σ and τ,
///   residual gate;
/// - `[[maneuvers]]` → the plan: cw_target / cw_midcourse (CW targeting, Eq. 111, to the
///   resolved aim point and arrival time) and null_velocity, at the resolved burn times.

#include <memory>
#include <optional>

#include "lincov_mc/core/closed_loop_system.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/systems/translational_system.hpp"

namespace lincov_mc::systems {

/// The options of a translational_3dof scenario (see the file comment for the mapping).
/// @throws std::invalid_argument if `scenario.info.system` is not kTranslational3Dof
TranslationalOptions translational_options_from_scenario(const core::Scenario& scenario);

/// The closed-loop system of a translational_3dof scenario.
/// @param filter_override `--filter`: replaces `scenario.filter` when given
/// @param error_scale `--error-scale K`: every input error scaled by K (scale_errors()), the
///        reference unchanged — the nonlinearity diagnostic
/// @throws std::invalid_argument as translational_options_from_scenario() and as the
///         TranslationalSystem constructor
std::unique_ptr<core::ClosedLoopSystem> make_translational_system(
    const core::Scenario& scenario, std::optional<core::FilterMode> filter_override,
    double error_scale = 1.0);

}  // namespace lincov_mc::systems
