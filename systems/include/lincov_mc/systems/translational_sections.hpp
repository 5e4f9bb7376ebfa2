#pragma once

/// @file
/// The translational_3dof system's own scenario sections (docs/models/translational.md): the
/// truth model, the initial relative state, the errors, the range camera and the thrusters, as
/// `TranslationalSection`. Read, derived, checked and described by `translational_schema()`.

#include <Eigen/Core>
#include <string_view>

#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/systems/scenario_sections.hpp"

namespace lincov_mc::systems {

/// The truth dynamics of the translational 3-DOF system (`truth.dynamics`).
enum class TruthDynamics {
  kTwoBodyJ2,  ///< "two_body_j2": both vehicles inertial, point mass + J2 (Eq. 2)
  kCw,         ///< "cw": the chaser's relative LVLH state by Clohessy-Wiltshire (exact tests)
};

/// `[truth]` (translational_3dof only): which truth model the Monte Carlo flies.
struct TruthModel {
  TruthDynamics dynamics = TruthDynamics::kTwoBodyJ2;
};

/// `[initial]` of translational_3dof: the chaser's relative state at t = 0.
struct TranslationalInitial {
  Eigen::Vector3d position_lvlh_m = Eigen::Vector3d::Zero();        ///< chaser rel. object [m]
  Eigen::Vector3d velocity_lvlh_m_per_s = Eigen::Vector3d::Zero();  ///< in rotating LVLH [m/s]
};

/// `[sensors.range_camera]` (translational_3dof): range |ρ| and focal-plane angles
/// (l_x/l_z, l_y/l_z) of the line of sight, z = [|ρ| + b_ρ; l_x/l_z + b_x; l_y/l_z + b_y] + ν
/// (Eq. 6; docs/models/translational.md), with Markov biases (Eq. 56) and residual editing.
struct RangeCamera {
  double interval_s = 0.0;                  ///< measurement every interval_s, from t = interval_s
  double range_noise_sigma_m = 0.0;         ///< ν_ρ [m]
  double range_bias_sigma_m = 0.0;          ///< b_ρ steady-state [m]
  double range_bias_time_constant_s = 0.0;  ///< Markov τ of b_ρ [s] (+∞: constant)
  double angle_noise_sigma_rad = 0.0;       ///< ν per focal-plane axis [rad] (tangent units)
  double angle_bias_sigma_rad = 0.0;        ///< b per focal-plane axis, steady-state [rad]
  double angle_bias_time_constant_s = 0.0;  ///< Markov τ of the angle bias [s] (+∞: constant)
  /// A measurement is rejected when any normalized innovation |r_i|/√S_ii exceeds this
  /// (+∞: no editing) [σ].
  double residual_gate_sigma = 0.0;
};

/// Every translational_3dof section of a scenario.
struct TranslationalSection : core::SystemSectionOf<TranslationalSection> {
  static constexpr std::string_view kSystem = "translational_3dof";
  TruthModel truth;
  TranslationalInitial initial;
  Errors errors;  ///< knowledge: relative state only; no rotational disturbance
  RangeCamera range_camera;
  Thrusters thrusters;
};

/// The translational_3dof schema (its entry in the registry).
const core::SystemSchema& translational_schema();

/// The scenario's translational_3dof sections (core::system_section).
/// @throws std::invalid_argument if the scenario is another system's
inline const TranslationalSection& translational_section(const core::Scenario& scenario) {
  return core::system_section<TranslationalSection>(scenario);
}
/// The same, to edit (tests and tools; the scenario is not re-validated).
inline TranslationalSection& translational_section(core::Scenario& scenario) {
  return core::system_section<TranslationalSection>(scenario);
}

/// "two_body_j2", "cw": the spelling used in scenario files.
std::string_view to_string(TruthDynamics dynamics);

}  // namespace lincov_mc::systems
