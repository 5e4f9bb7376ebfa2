#pragma once

/// @file
/// Second derivatives of a scalar-templated model in error coordinates, for LinCov's validity
/// index (docs/validity.md).
///
/// For y = f(x) with input layout L_in and output layout L_out, the function LinCov linearizes is
///
///     g(δ) = f(x̄ ⊕ δ) ⊖ f(x̄),   g(δ) = J δ + ½ [δᵀ H_i δ]_i + O(|δ|³),
///
/// and error_hessian() returns the symmetric H_i (one per output error component) on the input
/// columns f depends on. Each column j of H is the central difference of the exact (Jet)
/// Jacobian of g at δ = ±h_j e_j,
///
///     H_{·j} = [∂g/∂δ(h_j e_j) − ∂g/∂δ(−h_j e_j)] / (h_j⁺ + h_j⁻),
///
/// symmetrized. The Jacobians are exact (ceres::Jet), so the difference has only the truncation
/// error (h_j²/6)·∂³g and the rounding of the Jacobians over 2h_j; h_j⁺ and h_j⁻ are the steps
/// actually taken, (x̄ ⊕ ±h_j e_j) ⊖ x̄ in double, so a large value (an inertial position of
/// 7e6 m) does not bias the step. Nested Jets would give H exactly but Ceres 2.1's Jet mixes
/// with a plain double only at the outer level (`Jet<Jet<double>> * 2.0` does not compile), and
/// the project's models use double literals throughout.
///
/// Columns: only those with step_j > 0 (a state with zero variance adds nothing to a quadratic
/// form under the covariance) and on which f depends, found from the Jacobian at δ = 0 and at one
/// more point (a column zero at both is taken as not an input of f).

#include <ceres/jet.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "lincov_mc/core/closed_loop_system.hpp"
#include "lincov_mc/core/jacobian_check.hpp"
#include "lincov_mc/core/state_layout.hpp"

namespace lincov_mc::core {

/// Second-order terms of g(δ) on the columns `active` (input error indices, increasing):
/// hessians[i] is |active|×|active|, symmetric, for output error component i.
struct ErrorHessian {
  std::vector<int> active;
  std::vector<Eigen::MatrixXd> hessians;
};

/// The SecondOrderTerms of `h` for `argument` (what a system's measurement_second_order() and
/// maneuver_second_order() return).
inline SecondOrderTerms second_order_terms(SecondOrderArgument argument, ErrorHessian h) {
  SecondOrderTerms t;
  t.argument = argument;
  t.active = std::move(h.active);
  t.hessians = std::move(h.hessians);
  return t;
}

/// Jacobian ∂g/∂δ at δ0 of g(δ) = f(x̄ ⊕ δ) ⊖ ȳ (file comment), columns `cols` only
/// (out.error_size() × cols.size()).
template <typename F>
Eigen::MatrixXd error_jacobian_at(F&& f, const StateLayout& in, const StateLayout& out,
                                  const Eigen::VectorXd& x_bar, const Eigen::VectorXd& y_bar,
                                  const Eigen::VectorXd& delta0, const std::vector<int>& cols) {
  using Jet = JacobianJet;
  const int n_in = in.error_size();
  const int n_out = out.error_size();
  const int nc = static_cast<int>(cols.size());
  Eigen::MatrixXd jac(n_out, nc);
  VecX<Jet> delta(n_in);
  for (int c0 = 0; c0 < nc; c0 += kJacobianChunk) {
    const int width = std::min(kJacobianChunk, nc - c0);
    for (int i = 0; i < n_in; ++i) delta(i) = Jet(delta0(i));
    for (int k = 0; k < width; ++k) delta(cols[c0 + k]) = Jet(delta0(cols[c0 + k]), k);
    const VecX<Jet> x = in.plus(x_bar, delta);
    const VecX<Jet> y = f(x);
    internal::check_jacobian_size("error_jacobian_at", "f(x).size() with Jets", y.size(),
                                  out.size());
    const VecX<Jet> e = out.minus(y, y_bar);
    for (int i = 0; i < n_out; ++i) {
      for (int k = 0; k < width; ++k) jac(i, c0 + k) = e(i).v[k];
    }
  }
  return jac;
}

/// H_i of g (file comment) with central-difference steps `step` (one per input error
/// component; ≤ 0 leaves the column out).
/// @throws std::invalid_argument on a size mismatch (x_bar, step, f's output).
template <typename F>
ErrorHessian error_hessian(F&& f, const StateLayout& in, const StateLayout& out,
                           const Eigen::VectorXd& x_bar, const Eigen::VectorXd& step) {
  internal::check_jacobian_size("error_hessian", "x_bar.size()", x_bar.size(), in.size());
  internal::check_jacobian_size("error_hessian", "step.size()", step.size(), in.error_size());
  const Eigen::VectorXd y_bar = f(VecX<double>(x_bar));
  internal::check_jacobian_size("error_hessian", "f(x_bar).size()", y_bar.size(), out.size());
  const int n_in = in.error_size();
  const int n_out = out.error_size();
  std::vector<int> candidates;
  for (int j = 0; j < n_in; ++j) {
    if (step(j) > 0.0) candidates.push_back(j);
  }
  ErrorHessian result;
  if (candidates.empty()) {
    result.hessians.assign(static_cast<std::size_t>(n_out), Eigen::MatrixXd(0, 0));
    return result;
  }
  // Dependence: the Jacobian at 0 and at a second point (each column moved by a fraction of its
  // step that differs from column to column, so no symmetry of f hides a dependence).
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n_in);
  Eigen::VectorXd probe = Eigen::VectorXd::Zero(n_in);
  for (int j : candidates) probe(j) = step(j) * (0.3 + 0.4 * std::fmod(0.618034 * (j + 1), 1.0));
  const Eigen::MatrixXd J0 = error_jacobian_at(f, in, out, x_bar, y_bar, zero, candidates);
  const Eigen::MatrixXd J1 = error_jacobian_at(f, in, out, x_bar, y_bar, probe, candidates);
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const auto k = static_cast<Eigen::Index>(c);
    if (J0.col(k).cwiseAbs().maxCoeff() > 0.0 || J1.col(k).cwiseAbs().maxCoeff() > 0.0) {
      result.active.push_back(candidates[c]);
    }
  }
  const int na = static_cast<int>(result.active.size());
  std::vector<Eigen::MatrixXd> H(static_cast<std::size_t>(n_out), Eigen::MatrixXd::Zero(na, na));
  for (int a = 0; a < na; ++a) {
    const int j = result.active[static_cast<std::size_t>(a)];
    Eigen::VectorXd dp = zero;
    Eigen::VectorXd dm = zero;
    dp(j) = step(j);
    dm(j) = -step(j);
    // The steps actually taken (exact differences for an additive block: Sterbenz).
    const double hp = in.minus(in.plus(x_bar, dp), x_bar)(j);
    const double hm = -in.minus(in.plus(x_bar, dm), x_bar)(j);
    const Eigen::MatrixXd Jp = error_jacobian_at(f, in, out, x_bar, y_bar, dp, result.active);
    const Eigen::MatrixXd Jm = error_jacobian_at(f, in, out, x_bar, y_bar, dm, result.active);
    const Eigen::MatrixXd d = (Jp - Jm) / (hp + hm);  // row i: ∂²g_i/∂δ_j∂δ_·
    for (int i = 0; i < n_out; ++i) H[static_cast<std::size_t>(i)].col(a) = d.row(i).transpose();
  }
  for (Eigen::MatrixXd& h : H) h = (0.5 * (h + h.transpose())).eval();
  result.hessians = std::move(H);
  return result;
}

/// error_hessian() for a purely additive function (x_bar.size() inputs, out_size outputs).
template <typename F>
ErrorHessian error_hessian(F&& f, int out_size, const Eigen::VectorXd& x_bar,
                           const Eigen::VectorXd& step) {
  return error_hessian(std::forward<F>(f),
                       internal::additive_layout(static_cast<int>(x_bar.size())),
                       internal::additive_layout(out_size), x_bar, step);
}

}  // namespace lincov_mc::core
