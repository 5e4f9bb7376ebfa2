#pragma once

/// @file
/// Checks of the assembled rendezvous truth model's hand-written Jacobians (rendezvous_truth.hpp)
/// against Ceres autodiff of the assembled functions, in the layout's error coordinates
/// (core/jacobian_check.hpp's norm, columns grouped by the blocks of the input layout, rel_tol
/// 1e-8), at random points along and around rendezvous conditions (check_points.hpp).
///
/// The continuous rate is checked through the *error rate*: for a state x = x̄ ⊕ δ,
///
///     e(x) = d/dt [ φ_t(x) ⊖ φ_t(x̄) ] at t = 0,     F_x = ∂e/∂δ at δ = 0,
///
/// φ_t the flow. Vector blocks: e = ẋ(x) − ẋ(x̄). Attitude blocks, with φ = Log(q ⊗ q̄*) and the
/// tangent rates ω = ω(x), ω̄ = ω(x̄) (q(t) = δq(tω) ⊗ q):
///
///     e_θ = J(−φ)⁻¹ ω − J(φ)⁻¹ ω̄      (J = delta_dcm_right_jacobian; docs/models/truth.md)
///
/// whose derivative at φ = 0 is δω − [ω̄×] δθ. error_rate() (core/closed_loop_functions.hpp)
/// evaluates e with any scalar.

#include <Eigen/Core>
#include <Eigen/LU>
#include <cstdint>
#include <string>
#include <vector>

#include "lincov_mc/core/closed_loop_functions.hpp"
#include "lincov_mc/core/jacobian_check.hpp"
#include "lincov_mc/core/state_layout.hpp"
#include "lincov_mc/truth/check_points.hpp"
#include "lincov_mc/truth/error_models.hpp"
#include "lincov_mc/truth/rendezvous_truth.hpp"

namespace lincov_mc::truth {

/// The error rate e(x) of the file comment, length layout.error_size() (core's, the one formula
/// the systems' derived Jacobians use too).
using core::error_rate;

/// One check point of the assembled model: a state and the commands.
struct RendezvousCheckPoint {
  Eigen::VectorXd x;             ///< value vector, layout().size()
  Eigen::Vector3d torque_com_c;  ///< wheel torque command [N m]
  Eigen::Vector3d dv_com_c;      ///< impulsive Δv command [m/s]
};

/// Hand-written Jacobians of the assembled model at one point (what is checked). Obtained from
/// rendezvous_hand_jacobians(); a test may alter one to see the check fail.
struct RendezvousHandJacobians {
  RendezvousContinuousJacobians continuous;
  Eigen::MatrixXd C_x;
  Eigen::MatrixXd H_star_camera;
  std::vector<Eigen::MatrixXd> H_camera;  ///< one per camera target
  RendezvousImpulseJacobians impulse;
};

/// The model's hand-written Jacobians at p.
RendezvousHandJacobians rendezvous_hand_jacobians(const RendezvousTruth& model,
                                                  const RendezvousCheckPoint& p);

/// Checks `hand` against autodiff of the assembled functions at p; results accumulate by name in
/// `results` (appended if absent): "rendezvous.F_x", ".F_u", ".G_w", ".C_x", ".H_star_camera",
/// ".H_camera_<target>" (target: a feature's name, or "center"), ".D_x", ".D_du", ".D_w".
/// D_x is checked as the Jacobian of x ↦ x⁺, I + D_x.
void check_rendezvous_point(std::vector<core::JacobianCheckResult>& results,
                            const RendezvousTruth& model, const RendezvousCheckPoint& p,
                            const RendezvousHandJacobians& hand,
                            const core::JacobianCheckOptions& options = {});

/// A random point of model's state (check_points.hpp envelope): object in LEO (300–800 km),
/// attitudes uniform on the sphere, rates up to 10 deg/s, the chaser placed so that camera
/// target 0 is seen at a range log-uniform in 0.5 m – 20 km within ±11° of the boresight,
/// relative velocity up to 1 m/s per axis; parameters zero at every 4th point, 3σ-sized at two
/// of four, 0.3 per component at the fourth.
RendezvousCheckPoint random_rendezvous_point(const RendezvousTruth& model, checks::Rng& rng, int k);

/// A random model (no scenario): random masses, inertias, aero models, mounts, Markov τ finite
/// and infinite, two tracked features.
RendezvousTruthOptions random_rendezvous_options(checks::Rng& rng);

/// Every assembled-model Jacobian at `points` random points of `model`, from Rng(seed).
/// @throws std::invalid_argument if points < 1.
std::vector<core::JacobianCheckResult> check_rendezvous_truth_jacobians(
    const RendezvousTruth& model, int points, std::uint64_t seed,
    const core::JacobianCheckOptions& options = {});

/// The same, each point with its own random model (random_rendezvous_options()).
std::vector<core::JacobianCheckResult> check_rendezvous_truth_jacobians(
    int points, std::uint64_t seed, const core::JacobianCheckOptions& options = {});

}  // namespace lincov_mc::truth
