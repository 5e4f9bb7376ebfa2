#pragma once

/// @file
/// Checking hand-written Jacobians against automatic differentiation (ceres::Jet, header-only) in
/// error coordinates (docs/architecture.md).
///
/// For a model y = f(x) with input layout L_in and output layout L_out (state_layout.hpp), the
/// error-coordinate Jacobian at x̄ is
///
///     J = ∂/∂δ [ f(x̄ ⊕ δ) ⊖ f(x̄) ] at δ = 0        (out.error_size() × in.error_size()),
///
/// with ⊕/⊖ of the layouts (additive for vectors; q = δq(δθ) ⊗ q̄ and δθ = Log(q ⊗ q̄*) for
/// attitudes). autodiff_jacobian() evaluates exactly this with δ a `ceres::Jet<double, 8>` at zero,
/// sweeping the input columns 8 at a time, so any input size works.
///
/// The model is any callable, generic in its scalar, taking `const VecX<T>&` of length
/// `in.size()` and returning something convertible to `VecX<T>` of length `out.size()`; it is
/// called with T = double and T = JacobianJet, e.g.
///
///     auto f = [](const auto& x) {
///       using T = typename std::decay_t<decltype(x)>::Scalar;
///       ...
///       return VecX<T>(...);
///     };
///
/// Relative-error norm used for the verdict (compare_jacobians()), per entry, A the autodiff
/// Jacobian (the oracle) and H the hand-written one. The columns are split into groups: the blocks
/// of the input layout (all columns of a block share units: J_v_r, J_v_v, J_v_θ are judged each
/// against its own scale), or a single group for the plain-size overloads. For row i and the group
/// B holding column j:
///
///     floor_iB = row_floor_fraction · max_{k∈B} |A_ik| + abs_floor
///     rel_ij   = |H_ij − A_ij| / max(|A_ij|, floor_iB)
///     max_rel_error = max_ij rel_ij,  max_abs_error = max_ij |H_ij − A_ij|
///     pass ⇔ max_rel_error ≤ rel_tol   (any non-finite entry in A or H: rel = ∞, fail)
///
/// Defaults: rel_tol = 1e-8, row_floor_fraction = 1e-5, abs_floor = 1e-12 (in the Jacobian's
/// units). An entry at least 1e-5 of the largest in its row and block is compared relatively (a
/// wrong sign or factor anywhere fails by orders of magnitude); a smaller entry is compared
/// against 1e-13 of that largest, which leaves room for rounding (~450 ulps of the block's scale)
/// without false failures on entries that are zero analytically, and still catches a wrong sign on
/// an entry down to ~1e-13 of its block's scale. abs_floor only matters where a row's block is
/// below ~1e-7 in magnitude or identically zero. worst_row/worst_col/worst_input_block say where
/// the worst entry is.

#include <ceres/jet.h>

#include <Eigen/Core>
#include <algorithm>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "lincov_mc/core/rotation.hpp"
#include "lincov_mc/core/state_layout.hpp"

namespace lincov_mc::core {

/// Number of derivative components per Jet pass.
inline constexpr int kJacobianChunk = 8;
/// The Jet type autodiff_jacobian() calls models with.
using JacobianJet = ceres::Jet<double, kJacobianChunk>;

/// Tolerances of compare_jacobians() (see the file comment for the norm).
struct JacobianCheckOptions {
  double rel_tol = 1e-8;             ///< pass threshold on max_rel_error
  double row_floor_fraction = 1e-5;  ///< floor_i = this · max_j |A_ij| + abs_floor
  double abs_floor = 1e-12;          ///< absolute part of the floor, in the Jacobian's units
};

/// Result of checking one Jacobian at one or more points.
struct JacobianCheckResult {
  std::string function;            ///< name of the Jacobian, e.g. "F_x chaser translation"
  int points = 0;                  ///< number of points checked
  Eigen::MatrixXd worst_autodiff;  ///< autodiff Jacobian at the point with the largest rel error
  Eigen::MatrixXd worst_hand;      ///< hand-written Jacobian at that point
  double max_abs_error = 0.0;      ///< max over points and entries of |H − A|
  double max_rel_error = 0.0;      ///< max over points and entries of rel_ij (file comment)
  bool pass = false;               ///< every point passed (false when no point was checked)
  double rel_tol = 1e-8;           ///< the tolerance the verdict used
  int worst_point = -1;            ///< 0-based index, in checking order, of the worst point
  int worst_row = -1;              ///< row of the worst entry at that point
  int worst_col = -1;              ///< column of the worst entry at that point
  std::string worst_input_block;   ///< input block holding worst_col (empty without a layout)
};

/// Error-coordinate Jacobian of f at x_bar by Jets (file comment):
/// `J = ∂[f(x̄ ⊕ δ) ⊖ f(x̄)]/∂δ` at δ = 0, size out.error_size() × in.error_size().
/// @throws std::invalid_argument if x_bar.size() != in.size() or f's output size != out.size().
template <typename F>
Eigen::MatrixXd autodiff_jacobian(F&& f, const StateLayout& in, const StateLayout& out,
                                  const Eigen::VectorXd& x_bar);

/// autodiff_jacobian() for a purely additive function of x_bar.size() inputs and out_size
/// outputs (plain ∂f/∂x).
template <typename F>
Eigen::MatrixXd autodiff_jacobian(F&& f, int in_size, int out_size, const Eigen::VectorXd& x_bar);

/// Compares a hand-written Jacobian with an autodiff one by the norm in the file comment, all
/// columns in one group; the result has points = 1 and worst_* = the two matrices.
/// @throws std::invalid_argument if the sizes differ.
JacobianCheckResult compare_jacobians(std::string function, const Eigen::MatrixXd& j_autodiff,
                                      const Eigen::MatrixXd& j_hand,
                                      const JacobianCheckOptions& options = {});

/// compare_jacobians() with the columns grouped by the blocks of the input layout
/// (j_*.cols() == in.error_size()).
/// @throws std::invalid_argument if the sizes differ.
JacobianCheckResult compare_jacobians(std::string function, const Eigen::MatrixXd& j_autodiff,
                                      const Eigen::MatrixXd& j_hand, const StateLayout& in,
                                      const JacobianCheckOptions& options = {});

/// Per-entry rel_ij of compare_jacobians(), one column group (for diagnosis).
Eigen::MatrixXd jacobian_relative_errors(const Eigen::MatrixXd& j_autodiff,
                                         const Eigen::MatrixXd& j_hand,
                                         const JacobianCheckOptions& options = {});

/// Per-entry rel_ij with the columns grouped by the blocks of the input layout.
Eigen::MatrixXd jacobian_relative_errors(const Eigen::MatrixXd& j_autodiff,
                                         const Eigen::MatrixXd& j_hand, const StateLayout& in,
                                         const JacobianCheckOptions& options = {});

/// Checks the hand-written error-coordinate Jacobian j_hand of f at x_bar (columns grouped by
/// the blocks of `in`).
/// @throws std::invalid_argument on a size mismatch (x_bar, f's output, j_hand).
template <typename F>
JacobianCheckResult check_jacobian(std::string function, F&& f, const StateLayout& in,
                                   const StateLayout& out, const Eigen::VectorXd& x_bar,
                                   const Eigen::MatrixXd& j_hand,
                                   const JacobianCheckOptions& options = {});

/// check_jacobian() for a purely additive function (x_bar.size() inputs, out_size outputs).
template <typename F>
JacobianCheckResult check_jacobian(std::string function, F&& f, int in_size, int out_size,
                                   const Eigen::VectorXd& x_bar, const Eigen::MatrixXd& j_hand,
                                   const JacobianCheckOptions& options = {});

/// Merges the result of more points of the same function into `total`: points add up, the
/// maxima are kept, worst_* come from the worse of the two (by max_rel_error), pass is the
/// conjunction. An empty total (points == 0) becomes `more` (keeping total.function if set).
void accumulate(JacobianCheckResult& total, const JacobianCheckResult& more);

/// Value form of accumulate().
JacobianCheckResult merge(JacobianCheckResult a, const JacobianCheckResult& b);

/// Width of the function-name column used by default in the formatted lines.
inline constexpr int kJacobianCheckNameWidth = 40;

/// Column titles matching format_jacobian_check_line().
std::string format_jacobian_check_header(int name_width = kJacobianCheckNameWidth);

/// One line: function, points, max abs error, max rel error, verdict (PASS/FAIL, or NO POINTS)
/// and, for a failure, the tolerance and the worst entry, e.g.
/// `F_x chaser translation          12    3.100e-16    4.200e-13  PASS`.
/// A name longer than name_width widens its own line.
std::string format_jacobian_check_line(const JacobianCheckResult& result,
                                       int name_width = kJacobianCheckNameWidth);

/// Header and one line per result, the name column as wide as the longest name (at least
/// kJacobianCheckNameWidth), lines separated by '\n' (with a trailing one).
std::string format_jacobian_check_table(const std::vector<JacobianCheckResult>& results);

// --- implementation ---------------------------------------------------------------------------

namespace internal {

/// @throws std::invalid_argument "<what>: <quantity> is <got>, expected <expected>".
void check_jacobian_size(const char* what, const char* quantity, long got, long expected);

/// A layout with one vector block "x" of n components.
StateLayout additive_layout(int n);

}  // namespace internal

template <typename F>
Eigen::MatrixXd autodiff_jacobian(F&& f, const StateLayout& in, const StateLayout& out,
                                  const Eigen::VectorXd& x_bar) {
  using Jet = JacobianJet;
  internal::check_jacobian_size("autodiff_jacobian", "x_bar.size()", x_bar.size(), in.size());
  const VecX<double> y_bar = f(VecX<double>(x_bar));
  internal::check_jacobian_size("autodiff_jacobian", "f(x_bar).size()", y_bar.size(), out.size());
  const int n_in = in.error_size();
  const int n_out = out.error_size();
  Eigen::MatrixXd jac(n_out, n_in);
  VecX<Jet> delta(n_in);
  for (int c0 = 0; c0 < n_in; c0 += kJacobianChunk) {
    const int width = std::min(kJacobianChunk, n_in - c0);
    for (int i = 0; i < n_in; ++i) {
      delta(i) = Jet(0.0);
    }
    for (int k = 0; k < width; ++k) {
      delta(c0 + k) = Jet(0.0, k);
    }
    const VecX<Jet> x = in.plus(x_bar, delta);
    const VecX<Jet> y = f(x);
    internal::check_jacobian_size("autodiff_jacobian", "f(x).size() with Jets", y.size(),
                                  out.size());
    const VecX<Jet> e = out.minus(y, y_bar);
    for (int i = 0; i < n_out; ++i) {
      for (int k = 0; k < width; ++k) {
        jac(i, c0 + k) = e(i).v[k];
      }
    }
  }
  return jac;
}

template <typename F>
Eigen::MatrixXd autodiff_jacobian(F&& f, int in_size, int out_size, const Eigen::VectorXd& x_bar) {
  return autodiff_jacobian(std::forward<F>(f), internal::additive_layout(in_size),
                           internal::additive_layout(out_size), x_bar);
}

template <typename F>
JacobianCheckResult check_jacobian(std::string function, F&& f, const StateLayout& in,
                                   const StateLayout& out, const Eigen::VectorXd& x_bar,
                                   const Eigen::MatrixXd& j_hand,
                                   const JacobianCheckOptions& options) {
  internal::check_jacobian_size("check_jacobian", "j_hand.rows()", j_hand.rows(), out.error_size());
  internal::check_jacobian_size("check_jacobian", "j_hand.cols()", j_hand.cols(), in.error_size());
  const Eigen::MatrixXd j_ad = autodiff_jacobian(std::forward<F>(f), in, out, x_bar);
  return compare_jacobians(std::move(function), j_ad, j_hand, in, options);
}

template <typename F>
JacobianCheckResult check_jacobian(std::string function, F&& f, int in_size, int out_size,
                                   const Eigen::VectorXd& x_bar, const Eigen::MatrixXd& j_hand,
                                   const JacobianCheckOptions& options) {
  return check_jacobian(std::move(function), std::forward<F>(f), internal::additive_layout(in_size),
                        internal::additive_layout(out_size), x_bar, j_hand, options);
}

}  // namespace lincov_mc::core
