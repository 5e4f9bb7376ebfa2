#pragma once

/// @file
/// Library entry point of the truth models' Jacobian checks (for `lincov-mc check-jacobians`):
/// every hand-written truth-model Jacobian against Ceres autodiff in error coordinates
/// (core/jacobian_check.hpp), at random points along rendezvous conditions (check_points.hpp),
/// exactly as tests/truth checks them.
///
/// For a model y = f(x) with input layout L_in = (B_1, …, B_m) the error-coordinate Jacobian
///
///     J = ∂/∂δ [ f(x̄ ⊕ δ) ⊖ f(x̄) ] at δ = 0
///
/// is computed by autodiff once per point and compared, block by block of L_in, with the
/// hand-written one (each partial ∂y/∂B_j judged against its own scale). One result per
/// function × input block, named "<model>.<jacobian>_<block>", e.g. "gravity.J_accel_r",
/// "aero.J_force_p_aero", "sensors.J_focal_plane_theta_c".

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "lincov_mc/core/jacobian_check.hpp"

namespace lincov_mc::truth {

/// Checks every truth-model Jacobian (error models, atmosphere, aero, gravity, rigid body,
/// actuators, sensors) at `points` random points each, drawn from Rng(seed + i) for the i-th
/// model (i = 0, 1, …), with the generators of check_points.hpp.
/// The default options are the core ones (rel_tol 1e-8 = checks::kJacobianRelTol, as the tests).
/// @returns one result per function × input block, in a fixed order, each with
///          result.points == points; pass iff every point passed.
/// @throws std::invalid_argument if points < 1.
std::vector<core::JacobianCheckResult> check_truth_jacobians(
    int points, std::uint64_t seed, const core::JacobianCheckOptions& options = {});

/// The per-block check check_truth_jacobians() makes at each point: A = autodiff of f at x̄
/// (once), then for every block B of `in` the result named "<name>_<B.name>" of `results` (appended
/// if absent, in first-checked order) accumulates compare_jacobians(A_B, H_B) (core::accumulate).
/// Exposed so that a caller (or a test, with a deliberately wrong j_hand) checks the same way.
/// @throws std::invalid_argument on a size mismatch (x_bar, f's output, j_hand).
template <typename F>
void accumulate_block_checks(std::vector<core::JacobianCheckResult>& results,
                             const std::string& name, F&& f, const core::StateLayout& in,
                             const core::StateLayout& out, const Eigen::VectorXd& x_bar,
                             const Eigen::MatrixXd& j_hand,
                             const core::JacobianCheckOptions& options = {}) {
  core::internal::check_jacobian_size("accumulate_block_checks", "j_hand.rows()", j_hand.rows(),
                                      out.error_size());
  core::internal::check_jacobian_size("accumulate_block_checks", "j_hand.cols()", j_hand.cols(),
                                      in.error_size());
  const Eigen::MatrixXd j_ad = core::autodiff_jacobian(std::forward<F>(f), in, out, x_bar);
  for (const core::StateBlock& b : in.blocks()) {
    const std::string function = name + "_" + b.name;
    const core::JacobianCheckResult r =
        core::compare_jacobians(function, j_ad.middleCols(b.error_offset, b.error_size),
                                j_hand.middleCols(b.error_offset, b.error_size), options);
    auto it = std::find_if(results.begin(), results.end(), [&](const core::JacobianCheckResult& x) {
      return x.function == function;
    });
    if (it == results.end()) {
      results.emplace_back();
      results.back().function = function;
      it = results.end() - 1;
    }
    core::accumulate(*it, r);
  }
}

}  // namespace lincov_mc::truth
