#pragma once

/// @file
/// LinCov's second-order validity index (docs/validity.md): at each measurement update and each
/// maneuver, how large the second-order term the first-order model leaves out is against the
/// noise it is compared with.
///
/// For an event whose output y (a measurement, a commanded Δv) the system expands to second
/// order in an argument δ (core::SecondOrderTerms: (δx̂, δe) for an EKF's measurement, the
/// dispersion δx for a reference-linearized filter's, the navigation dispersion δx̂ for a Δv
/// command), with δ ~ N(0, C) under LinCov's covariance just before the event, component i's
/// second-order term q_i = ½ δᵀ H_i δ (for the EKF, ½ δᵀ [[0, H_i], [H_i, H_i]] δ) has
/// (Isserlis)
///
///     E[q_i] = ½ tr(H_i C),   var[q_i] = ½ tr((H_i C)²),
///
/// and the index is index_i = √var[q_i] / σ_i, σ_i the noise standard deviation of component i
/// for a measurement (the sensor's R_ν), the first-order σ of the commanded Δv component for a
/// maneuver. bias_i = E[q_i] / σ_i. Both are exactly
/// proportional to the error scale K when every input error is scaled by K (C ∝ K², σ ∝ K).

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "lincov_mc/core/closed_loop_system.hpp"

namespace lincov_mc::lincov {

/// The threshold the report marks (docs/validity.md "Threshold"): an unmodelled residual term of
/// standard deviation 0.3 σ adds 9 % to the residual variance, the half-width of the Monte Carlo's
/// family-wise band at N = 1000 (0.910–1.092).
inline constexpr double kValidityThreshold = 0.3;

/// The index at one event.
struct ValidityEvent {
  enum class Kind { kMeasurement, kManeuver, kPropagation };
  Kind kind = Kind::kMeasurement;
  double t_s = 0.0;  ///< [s]
  int id = 0;        ///< sensor or maneuver index (−1 for a propagation step)
  std::string name;  ///< sensor or maneuver name, "propagation" for a step
  core::SecondOrderArgument argument = core::SecondOrderArgument::kTruthDispersion;
  Eigen::VectorXd index;     ///< per output component, √var[q_i] / σ_i
  Eigen::VectorXd bias;      ///< per output component, E[q_i] / σ_i
  Eigen::VectorXd variance;  ///< per output component, var[q_i] (the noise LinCov's
                             ///< second-order covariance adds at this event, lincov.hpp)
  Eigen::VectorXd sigma;     ///< σ_i the index divides by (noise units of the component)
  double max_index = 0.0;    ///< max_i index_i
  int max_component = -1;    ///< the i of max_index (−1: no component)
};

/// "measurement", "maneuver" or "propagation".
std::string to_string(ValidityEvent::Kind kind);
/// "truth_dispersion", "navigation_dispersion", "navigation_error" or "ekf_update".
std::string to_string(core::SecondOrderArgument argument);

/// The argument standard deviations at an event from the carried covariance C (n + n̂ square),
/// with M_T the carried coordinates' map (M_x in Y = [δx; δe], 0 in X = [δx; δx̂]) and M_x the
/// current ∂m/∂x: δx = Y₁, δx̂ = Y₂ + M_T Y₁, δe = Y₂ + (M_T − M_x) Y₁.
core::ArgumentSigmas argument_sigmas(const Eigen::MatrixXd& C, const Eigen::MatrixXd& M_T,
                                     const Eigen::MatrixXd& M_x);

/// The index of `terms` (file comment) with noise covariance `noise` (its diagonal is used).
/// @throws std::invalid_argument if the terms' sizes do not match the noise or the layouts.
ValidityEvent validity_of(const core::SecondOrderTerms& terms, const Eigen::MatrixXd& noise,
                          const Eigen::MatrixXd& C, const Eigen::MatrixXd& M_T,
                          const Eigen::MatrixXd& M_x);

/// The index of sensor `sensor`'s update at `ref` (nullopt when the system gives no terms).
std::optional<ValidityEvent> measurement_validity(const core::ClosedLoopSystem& system,
                                                  const core::ClosedLoopState& ref, int sensor,
                                                  const Eigen::MatrixXd& R_nu,
                                                  const Eigen::MatrixXd& C,
                                                  const Eigen::MatrixXd& M_T,
                                                  const Eigen::MatrixXd& M_x);

/// The index of maneuver `maneuver`'s command at `ref` against the first-order standard
/// deviation of the commanded Δv, `dv_commanded_cov` (LinCov's own Δv covariance: the index says
/// how far the Δv rows' Gaussian, first-order σ is to be trusted; the white execution noise is
/// too small in the rendezvous system to be a useful yardstick, docs/validity.md).
std::optional<ValidityEvent> maneuver_validity(const core::ClosedLoopSystem& system,
                                               const core::ClosedLoopState& ref, int maneuver,
                                               const Eigen::MatrixXd& dv_commanded_cov,
                                               const Eigen::MatrixXd& C, const Eigen::MatrixXd& M_T,
                                               const Eigen::MatrixXd& M_x);

/// The index of a propagation step from `ref`: the second-order term of the truth's error rate
/// (ClosedLoopSystem::propagation_second_order(), argument δx under D_true) against the rate's
/// first-order part, σ_i = √((F_x D_true F_xᵀ)_ii) (index_i = √var[q_i] / σ_i: the share of the
/// dispersion's rate of change the linear model leaves out, independent of the step length;
/// docs/validity.md "Propagation steps"). Components whose first-order rate is zero get index 0.
/// nullopt when the system gives no terms.
std::optional<ValidityEvent> propagation_validity(const core::ClosedLoopSystem& system,
                                                  const core::ClosedLoopState& ref,
                                                  const Eigen::MatrixXd& F_x,
                                                  const Eigen::MatrixXd& C,
                                                  const Eigen::MatrixXd& M_T,
                                                  const Eigen::MatrixXd& M_x);

/// The largest index of `events` at or before t_s (optionally only one kind / id), or nullptr.
const ValidityEvent* largest_before(const std::vector<ValidityEvent>& events, double t_s);

}  // namespace lincov_mc::lincov
