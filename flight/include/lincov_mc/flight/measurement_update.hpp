#pragma once

/// @file
/// The flight software's measurement update, one design for every system's filter: the residual
/// gate on the normalised innovation squared (NIS), the Kalman gain and the Joseph update
/// (Eqs. 15–17, 95–98; docs/models/flight.md, "Updates"). Systems form the residual r, the
/// sensitivity Ĥ and the noise R̂ of their sensors and call gated_update().

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "lincov_mc/core/state_layout.hpp"

namespace lincov_mc::flight {

/// Outcome of one measurement update.
struct UpdateOutcome {
  bool accepted = false;  ///< false: residual gated out (or innovation not positive definite)
  double nis = 0.0;       ///< rᵀ(ĤP̂Ĥᵀ + R̂)⁻¹r
  int dof = 0;            ///< dim r when the NIS was formed (0: innovation not positive definite)
  double gate = 0.0;      ///< the χ² threshold it was compared with
};

/// χ²(m) quantile of the gate probability (boost::math); +∞ when the probability is ≥ 1.
double residual_gate(int m, double probability);

/// The gate probability of a "k σ" gate: P(|N(0, 1)| ≤ k) = erf(k/√2) (1 for k = +∞). With m = 1
/// the NIS gate at this probability is exactly |r| ≤ k √S.
double gate_probability_of_sigma(double k_sigma);

/// The update of x̂ (in `nav`'s coordinates) and P̂ with residual r, sensitivity H and noise R:
/// the NIS is compared with residual_gate(dim r, gate_probability); if it passes, the gain by
/// core::kalman_gain (LDLT, never an inverse), P̂ by core::joseph_update, and δx̂ = K r applied
/// with `nav`'s ⊕ (additive for vectors, multiplicative for attitudes, Eqs. 96–98). Nothing
/// changes when the gate rejects the residual or the innovation is not positive definite.
UpdateOutcome gated_update(const core::StateLayout& nav, Eigen::VectorXd& xh, Eigen::MatrixXd& P,
                           const Eigen::VectorXd& r, const Eigen::MatrixXd& H,
                           const Eigen::MatrixXd& R, double gate_probability);

/// A measurement seen from a state x of `nav`'s layout, for the iterated update: fills the
/// residual r(x) = z ⊖ ĥ(x) (z − ĥ(x) for a vector measurement, Log(q̃ ⊗ ĥ(x)*) for the star
/// camera) and the sensitivity H(x) = ∂ĥ(x ⊕ ε)/∂ε at ε = 0, the EKF's Ĥ at x.
using MeasurementAt =
    std::function<void(const Eigen::VectorXd& x, Eigen::VectorXd& r, Eigen::MatrixXd& H)>;

/// The iterated EKF's update (docs/models/flight.md, "Iterated update"): `iterations`
/// Gauss–Newton iterations in error coordinates about the prior x̂⁻, P̂⁻ (x_0 = x̂⁻):
///
///   x_{i+1} = x̂⁻ ⊕ δ_{i+1},  δ_{i+1} = K_i [r(x_i) − H_i (x̂⁻ ⊖ x_i)],
///   K_i = P̂⁻H_iᵀ(H_i P̂⁻ H_iᵀ + R̂)⁻¹,  H_i = H(x_i),
///
/// x̂⁺ = x_n and P̂⁺ the Joseph update of P̂⁻ with the last iteration's K_{n−1}, H_{n−1}. For an
/// attitude block x̂⁻ ⊖ x_i = Log(q̂⁻ ⊗ q_i*) = −δ_i exactly, a perturbation at x_i (where H_i is
/// taken). The gate is the EKF's: the NIS of the first iteration's residual r(x̂⁻) against
/// H_0 P̂⁻ H_0ᵀ + R̂ (UpdateOutcome holds it); a rejected residual changes nothing. An iteration
/// whose innovation is not positive definite ends the iterations at the iterate before it. With
/// iterations = 1 this is gated_update() on r(x̂⁻), H(x̂⁻), bit for bit.
/// @throws std::invalid_argument if iterations < 1.
UpdateOutcome iterated_update(const core::StateLayout& nav, Eigen::VectorXd& xh, Eigen::MatrixXd& P,
                              const MeasurementAt& measurement, const Eigen::MatrixXd& R,
                              double gate_probability, int iterations);

/// The update counters a system keeps in ClosedLoopState::discrete: (0) measurements the gate
/// rejected (or whose innovation was not positive definite), then per sensor i (timeline
/// sensor id) (1 + 2i) Σ NIS and (2 + 2i) Σ dim r over its updates, gated out or not: the
/// Monte Carlo's NIS check (montecarlo/consistency.hpp). Names for counter_names():
/// "measurements_gated", core::kNisSumCounterPrefix + sensor, core::kNisDofCounterPrefix + sensor.
std::vector<std::string> update_counter_names(const std::vector<std::string>& sensor_names);
/// Zero counters for `sensors` sensors (1 + 2·sensors entries).
Eigen::VectorXd zero_update_counters(std::size_t sensors);
/// Counts one update of `sensor` into `discrete` (sized by zero_update_counters()).
/// @throws std::out_of_range if `discrete` has no entries for the sensor.
void count_update(Eigen::VectorXd& discrete, int sensor, const UpdateOutcome& out);

}  // namespace lincov_mc::flight
