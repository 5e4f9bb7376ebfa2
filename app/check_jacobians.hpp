#pragma once

/// @file
/// What `lincov-mc check-jacobians` checks, beyond the truth layer's own checks: every
/// JacobianSource::kHandWritten Jacobian of a closed-loop system against its
/// JacobianSource::kAutodiff one, along the system's reference run (the app links systems/;
/// truth/ cannot).

#include <string>
#include <vector>

#include "lincov_mc/core/closed_loop_system.hpp"
#include "lincov_mc/core/jacobian_check.hpp"

namespace lincov_mc::app {

/// Flies `system`'s reference (no errors, no noise) and, at `points` output-grid times spread
/// over the run, compares the hand-written continuous Jacobians (F_x, F_hat_xhat) and M_x with
/// autodiff; at up to `points` measurement times per sensor, H_x and H_hat_xhat; at every
/// maneuver, D_x, D_du, DeltaG_hat_xhat and dv_app_x. Results are named
/// "<prefix>.<matrix>[_<sensor>]"; core::compare_jacobians' norm (rel_tol 1e-8) with one column
/// group per row, as tests/systems compare the two sources (see compare() for why not per block).
/// @pre points >= 1
std::vector<core::JacobianCheckResult> check_system_jacobians(const core::ClosedLoopSystem& system,
                                                              const std::string& prefix,
                                                              int points);

}  // namespace lincov_mc::app
