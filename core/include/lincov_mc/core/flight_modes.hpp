#pragma once

/// @file
/// The two choices of the flight software that scenarios name and flight/ takes: the filter's
/// linearization and the guidance law of an impulsive maneuver (core/scenario.hpp reads them).

namespace lincov_mc::core {

/// How the flight software's navigation filter is linearized (`scenario.filter`, `--filter`); the
/// one enum every system's filter takes (docs/numerics.md, "What a small independent
/// computation showed", for why both exist).
enum class FilterMode {
  kEkf,  ///< "ekf": extended Kalman filter, partials and predicted measurement at x̂
  /// "reference": linearized Kalman filter along the stored reference x̂̄: ĥ(x̂̄) + Ĥ(x̂̄)(x̂ ⊖ x̂̄),
  /// every partial at x̂̄, the update applied to the deviation, x̂⁺ = x̂̄ ⊕ ((x̂ ⊖ x̂̄) + K r).
  kReference,
  /// "iekf": iterated extended Kalman filter: the EKF's propagation, and a measurement update of
  /// `scenario.iekf_iterations` Gauss–Newton iterations in error coordinates (relinearized at each
  /// iterate; flight/measurement_update.hpp iterated_update()). One iteration is the EKF.
  kIekf,
};

/// `scenario.iekf_iterations` when the file leaves it out (docs/defaults.md), and its range.
inline constexpr int kDefaultIekfIterations = 3;
inline constexpr int kMaxIekfIterations = 20;

/// The kind of an impulsive maneuver (`maneuvers[i].kind`); the flight software's CW guidance
/// takes it as well (flight/translational_nav.hpp).
enum class ManeuverKind {
  /// "cw_target": CW targeting to an aim point at an arrival time (Eq. 111):
  /// Δv = Φrv⁻¹(t_f)[r_aim − Φrr(t_f) r̂] − v̂, t_f = t_arrival − t.
  kCwTarget,
  kCwMidcourse,   ///< "cw_midcourse": re-targets its cw_target's aim point and arrival time
  kNullVelocity,  ///< "null_velocity": Δv = −v̂, nulls the LVLH relative velocity at arrival
};

}  // namespace lincov_mc::core
