#pragma once

/// @file
/// Library entry point of the flight software's Jacobian checks (for `lincov-mc check-jacobians`
/// and tests/flight): every hand-written partial of rendezvous_nav.hpp, rendezvous_guidance.hpp,
/// rendezvous_proximity.hpp, rendezvous_control.hpp and nav_map.hpp against Ceres autodiff in error
/// coordinates (core/jacobian_check.hpp), at random points of rendezvous conditions
/// (docs/models/flight.md, "Jacobian checks"). One core::JacobianCheckResult per partial, named
/// "flight.<partial>", its columns judged block by block of the input layout
/// (core::compare_jacobians with a layout).

#include <cstdint>
#include <vector>

#include "lincov_mc/core/jacobian_check.hpp"

namespace lincov_mc::flight {

/// Checks F̂_x̂, Ĉ_x̂, F̂_ỹ, the Eq. 94 dynamics matrix, Ĥ_x̂ (star camera, optical camera of the
/// centre and of a feature), D̂_x̂, ΔĜ_x̂ (CW targeting), Ĝ_x̂ and Ĝ_ỹ (pointing and attitude
/// matching), M_x and ΔĜ_x̂ of the proximity control (commanded attitude from the object by
/// Eqs. 120/122, and given) at `points` points each, drawn from a generator seeded with seed + i
/// for the i-th partial. Parameters are zero at every 4th point (the reference), 3σ-sized at two of
/// four and large (0.3 rad / 0.3) at the fourth.
/// @throws std::invalid_argument if points < 1.
std::vector<core::JacobianCheckResult> check_flight_jacobians(
    int points, std::uint64_t seed, const core::JacobianCheckOptions& options = {});

}  // namespace lincov_mc::flight
