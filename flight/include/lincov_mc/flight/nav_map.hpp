#pragma once

/// @file
/// The map m(x) from the true state to the navigation state (Eq. 14) and its partial M_x
/// (Eqs. 39–42), for the 6-DOF rendezvous (docs/models/flight.md, "M_x").
///
/// The truth layout is being built in truth/ separately; this map is defined against a documented
/// ordering (Eq. 43–46), rendezvous_truth_layout_for_nav_map(), and works with any truth layout
/// that has blocks of these names and sizes, whatever their order:
///
///   object.r 3, object.v 3, object.q (attitude), object.w 3,
///   chaser.r 3, chaser.v 3, chaser.q (attitude), chaser.w 3,
///   p.gyro 9 (f, ε, b), p.starcam 3, p.optrk 3, p.torque 9, p.dv 9 (f, ε, b), p.atm 2,
///   p.aero_o 11, p.aero_c 11, then (Example B) p.featr<k> 3 per tracked feature
///
/// (81 error states without features). m(x) selects: nav object ← truth object (all four
/// blocks), nav chaser r, v, q ← truth chaser r, v, q (the chaser rate is not a navigation state:
/// model replacement), nav gyro/starcam/optrk/dv parameters ← the truth groups. Attitude blocks
/// map to attitude blocks with the same ⊕ (q = δq(δθ) ⊗ q̄), so M_x is a 0/1 selection matrix.

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "lincov_mc/core/state_layout.hpp"
#include "lincov_mc/flight/rendezvous_nav.hpp"

namespace lincov_mc::flight {

/// The documented truth ordering above, with `features` feature-position blocks "p.featr<k>".
core::StateLayout rendezvous_truth_layout_for_nav_map(int features = 0);

/// m(x) and M_x for a given truth layout, looked up by block name once at construction.
class NavMap {
 public:
  /// @throws std::out_of_range if a needed truth block is missing, std::invalid_argument if its
  ///         size or kind differs from the navigation block it maps to.
  explicit NavMap(const core::StateLayout& truth_layout);

  /// m(x): the navigation state (47 values) of the true state x (truth_layout().size() values).
  template <typename T>
  VecX<T> operator()(const VecX<T>& x) const {
    VecX<T> xn(NavIndex::kSize);
    for (const Pair& p : pairs_) xn.segment(p.nav_value, p.size) = x.segment(p.truth_value, p.size);
    return xn;
  }

  /// M_x = ∂[m(x̄ ⊕ δ) ⊖ m(x̄)]/∂δ, 45 × truth_layout().error_size().
  Eigen::MatrixXd jacobian() const;

  const core::StateLayout& truth_layout() const { return truth_; }

 private:
  struct Pair {
    int nav_value, truth_value, size;        // value ranges
    int nav_error, truth_error, error_size;  // error ranges
  };
  core::StateLayout truth_;
  std::vector<Pair> pairs_;
};

}  // namespace lincov_mc::flight
