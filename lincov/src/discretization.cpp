#include "lincov_mc/lincov/discretization.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "lincov_mc/core/kalman.hpp"

namespace lincov_mc::lincov {

bool van_loan_taylor(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q_c, double dt_s,
                     Eigen::MatrixXd& Phi, Eigen::MatrixXd& Q_d) {
  // e^M for M = [[a, b], [0, c]], a = −FΔt, b = Q_cΔt, c = FᵀΔt: M^k = [[a^k, X_k], [0, c^k]],
  // X_1 = b, X_{k+1} = a X_k + b c^k. Sum until both new terms are below 1e-17 of their sums.
  constexpr int kMaxTerms = 24;
  constexpr double kRelTol = 1e-17;
  const Eigen::MatrixXd a = -F * dt_s;
  const Eigen::MatrixXd b = Q_c * dt_s;
  const Eigen::MatrixXd c = F.transpose() * dt_s;
  Eigen::MatrixXd X = b;                                                    // X_k
  Eigen::MatrixXd C = c;                                                    // c^k
  Eigen::MatrixXd E12 = b;                                                  // Σ X_k / k!
  Eigen::MatrixXd E22 = Eigen::MatrixXd::Identity(F.rows(), F.cols()) + c;  // Σ c^k / k!
  double inv_fact = 1.0;                                                    // 1/k!
  for (int k = 1; k < kMaxTerms; ++k) {
    X = a * X + b * C;  // X_{k+1}
    C = C * c;          // c^{k+1}
    inv_fact /= static_cast<double>(k + 1);
    const double t12 = inv_fact * X.cwiseAbs().maxCoeff();
    const double t22 = inv_fact * C.cwiseAbs().maxCoeff();
    E12 += inv_fact * X;
    E22 += inv_fact * C;
    if (!std::isfinite(t12) || !std::isfinite(t22)) return false;
    const double s12 = E12.cwiseAbs().maxCoeff();
    const double s22 = E22.cwiseAbs().maxCoeff();
    if (t12 <= kRelTol * s12 && t22 <= kRelTol * s22) {
      Phi = E22.transpose();
      Q_d = Phi * E12;
      core::symmetrize(Q_d);
      return true;
    }
  }
  return false;
}

void van_loan(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q_c, double dt_s,
              Eigen::MatrixXd& Phi, Eigen::MatrixXd& Q_d) {
  // The Taylor series converges in a few terms for a step short against the dynamics (position-
  // velocity blocks are nilpotent, gravity gradients ~n²Δt²): ~3× cheaper than Padé on the
  // 2n×2n matrix. Padé (scaling and squaring) otherwise.
  if (van_loan_taylor(F, Q_c, dt_s, Phi, Q_d)) return;
  const long n = F.rows();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  M.topLeftCorner(n, n) = -F * dt_s;
  M.topRightCorner(n, n) = Q_c * dt_s;
  M.bottomRightCorner(n, n) = F.transpose() * dt_s;
  const Eigen::MatrixXd E = M.exp();
  Phi = E.bottomRightCorner(n, n).transpose();
  Q_d = Phi * E.topRightCorner(n, n);
  core::symmetrize(Q_d);
}

std::vector<std::vector<int>> coupled_groups(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q_c) {
  const int n = static_cast<int>(F.rows());
  // Union-find over the states, an edge wherever F or Q_c couples two of them.
  std::vector<int> parent(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) parent[static_cast<std::size_t>(i)] = i;
  auto find = [&parent](int i) {
    while (parent[static_cast<std::size_t>(i)] != i) {
      parent[static_cast<std::size_t>(i)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
      i = parent[static_cast<std::size_t>(i)];
    }
    return i;
  };
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      if (i != j && (F(i, j) != 0.0 || Q_c(i, j) != 0.0)) {
        const int a = find(i);
        const int b = find(j);
        if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
      }
    }
  }
  std::vector<std::vector<int>> groups;
  std::vector<int> group_of_root(static_cast<std::size_t>(n), -1);
  for (int i = 0; i < n; ++i) {
    const int r = find(i);
    int& g = group_of_root[static_cast<std::size_t>(r)];
    if (g < 0) {
      g = static_cast<int>(groups.size());
      groups.emplace_back();
    }
    groups[static_cast<std::size_t>(g)].push_back(i);
  }
  return groups;
}

int van_loan_decoupled(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q_c, double dt_s,
                       Eigen::MatrixXd& Phi, Eigen::MatrixXd& Q_d) {
  const int n = static_cast<int>(F.rows());
  const std::vector<std::vector<int>> groups = coupled_groups(F, Q_c);
  if (groups.size() <= 1) {
    van_loan(F, Q_c, dt_s, Phi, Q_d);
    return static_cast<int>(groups.size());
  }
  Phi = Eigen::MatrixXd::Zero(n, n);
  Q_d = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd Phis, Qds;
  for (const std::vector<int>& g : groups) {
    van_loan(F(g, g), Q_c(g, g), dt_s, Phis, Qds);
    Phi(g, g) = Phis;
    Q_d(g, g) = Qds;
  }
  return static_cast<int>(groups.size());
}

namespace {

/// The nonzeros of a matrix, for products with it.
struct Nonzero {
  long row, col;
  double value;
};

std::vector<Nonzero> nonzeros(const Eigen::MatrixXd& A) {
  std::vector<Nonzero> nz;
  for (long j = 0; j < A.cols(); ++j) {
    for (long i = 0; i < A.rows(); ++i) {
      if (A(i, j) != 0.0) nz.push_back({i, j, A(i, j)});
    }
  }
  return nz;
}

/// W = X Aᵀ for A given by its nonzeros: W.col(i) = Σ_j A_ij X.col(j), column axpys (contiguous in
/// Eigen's column-major storage; Eigen's own sparse-dense product is ~6x slower here).
void times_transpose(const Eigen::MatrixXd& X, const std::vector<Nonzero>& A, Eigen::MatrixXd& W) {
  W.setZero(X.rows(), X.rows());
  for (const Nonzero& e : A) W.col(e.row) += e.value * X.col(e.col);
}

}  // namespace

bool taylor_discretize_sparse(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q_c, double dt_s,
                              Eigen::MatrixXd& Phi, Eigen::MatrixXd& Q_d) {
  constexpr int kMaxTerms = 40;
  constexpr double kRelTol = 1e-17;
  const long n = F.rows();
  const std::vector<Nonzero> nz = nonzeros(F);
  // Φᵀ = Σ R_k with R_k = P_kᵀ, R_{k+1} = Δt/(k+1)·R_k Fᵀ; T_k symmetric, so
  // F T_k + T_k Fᵀ = Wᵀ + W with W = T_k Fᵀ.
  Eigen::MatrixXd R = Eigen::MatrixXd::Identity(n, n);
  Eigen::MatrixXd T = Q_c * dt_s;
  Eigen::MatrixXd W(n, n);
  Eigen::MatrixXd Phi_t = R;
  Q_d = T;
  // The sums' max-abs only moves a little after the first terms: refreshed when the test passes
  // against the value last computed, so the stopping rule is the exact one.
  double sum_p = 1.0;
  double sum_q = Q_d.cwiseAbs().maxCoeff();
  for (int k = 0; k < kMaxTerms; ++k) {
    // R ← Δt/(k+1)·R Fᵀ, added to Φᵀ, its max-abs on the way (one pass).
    times_transpose(R, nz, W);
    const double cp = dt_s / static_cast<double>(k + 1);
    double tp = 0.0;
    bool finite = true;  // (std::max drops a NaN, so finiteness is tracked apart)
    for (long i = 0; i < n * n; ++i) {
      const double r = cp * W.data()[i];
      R.data()[i] = r;
      Phi_t.data()[i] += r;
      tp = std::max(tp, std::abs(r));
      finite &= std::isfinite(r);
    }
    // T ← Δt/(k+2)·(W + Wᵀ) with W = T Fᵀ, added to Q_d, likewise.
    times_transpose(T, nz, W);
    const double cq = dt_s / static_cast<double>(k + 2);
    double tq = 0.0;
    for (long j = 0; j < n; ++j) {
      for (long i = 0; i < n; ++i) {
        const double t = cq * (W(i, j) + W(j, i));
        T(i, j) = t;
        Q_d(i, j) += t;
        tq = std::max(tq, std::abs(t));
        finite &= std::isfinite(t);
      }
    }
    if (!finite) return false;
    if (tp <= kRelTol * sum_p && tq <= kRelTol * sum_q) {
      sum_p = Phi_t.cwiseAbs().maxCoeff();
      sum_q = Q_d.cwiseAbs().maxCoeff();
      if (tp <= kRelTol * sum_p && tq <= kRelTol * sum_q) {
        Phi = Phi_t.transpose();
        return true;
      }
    }
  }
  return false;
}

namespace {
/// The N×N matrix with `block` over `coupled` and `diagonal` over `single`, zero elsewhere.
Eigen::MatrixXd expand(const std::vector<int>& coupled, const std::vector<int>& single,
                       const Eigen::MatrixXd& block, const Eigen::VectorXd& diagonal) {
  const long n = static_cast<long>(coupled.size() + single.size());
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(n, n);
  out(coupled, coupled) = block;
  for (std::size_t i = 0; i < single.size(); ++i) {
    out(single[i], single[i]) = diagonal(static_cast<long>(i));
  }
  return out;
}
}  // namespace

Eigen::MatrixXd StructuredStep::dense_Phi() const { return expand(coupled, single, Phi_c, phi_s); }

Eigen::MatrixXd StructuredStep::dense_Q_d() const { return expand(coupled, single, Q_d_c, q_d_s); }

void discretize_structured(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q_c, double dt_s,
                           StructuredStep& out) {
  const std::vector<std::vector<int>> groups = coupled_groups(F, Q_c);
  out.dt_s = dt_s;
  out.groups = static_cast<int>(groups.size());
  out.pade_groups = 0;
  out.coupled.clear();
  out.single.clear();
  for (const std::vector<int>& g : groups) {
    std::vector<int>& to = g.size() > 1 ? out.coupled : out.single;
    to.insert(to.end(), g.begin(), g.end());
  }
  const long nc = static_cast<long>(out.coupled.size());
  out.Phi_c = Eigen::MatrixXd::Zero(nc, nc);
  out.Q_d_c = Eigen::MatrixXd::Zero(nc, nc);
  Eigen::MatrixXd Phi_g, Q_d_g;
  long at = 0;
  for (const std::vector<int>& g : groups) {
    if (g.size() < 2) continue;
    const long k = static_cast<long>(g.size());
    const Eigen::MatrixXd F_g = F(g, g);
    const Eigen::MatrixXd Q_g = Q_c(g, g);
    if (!taylor_discretize_sparse(F_g, Q_g, dt_s, Phi_g, Q_d_g)) {
      van_loan(F_g, Q_g, dt_s, Phi_g, Q_d_g);
      ++out.pade_groups;
    }
    out.Phi_c.block(at, at, k, k) = Phi_g;
    out.Q_d_c.block(at, at, k, k) = Q_d_g;
    at += k;
  }
  const long ns = static_cast<long>(out.single.size());
  out.phi_s.resize(ns);
  out.q_d_s.resize(ns);
  for (long i = 0; i < ns; ++i) {
    const int s = out.single[static_cast<std::size_t>(i)];
    const double f = F(s, s);
    const double q = Q_c(s, s);
    out.phi_s(i) = std::exp(f * dt_s);
    // First-order Markov state (NUMERICS.md): q_d = q (e^{2fΔt} − 1)/(2f), q Δt for f = 0.
    out.q_d_s(i) = f == 0.0 ? q * dt_s : q * std::expm1(2.0 * f * dt_s) / (2.0 * f);
  }
}

void propagate_structured(const StructuredStep& step, Eigen::MatrixXd& C) {
  const std::vector<int>& c = step.coupled;
  const std::vector<int>& s = step.single;
  const auto phi = step.phi_s.asDiagonal();
  // Coupled block: Φ_c C_cc Φ_cᵀ + Q_d, the lower triangle by a triangular product, mirrored.
  const Eigen::MatrixXd PhiC = step.Phi_c * C(c, c);
  Eigen::MatrixXd C_cc = step.Q_d_c;
  C_cc.triangularView<Eigen::Lower>() += PhiC * step.Phi_c.transpose();
  C_cc.triangularView<Eigen::StrictlyUpper>() = C_cc.transpose();
  const Eigen::MatrixXd C_cs = (step.Phi_c * C(c, s)) * phi;
  Eigen::MatrixXd C_ss = phi * C(s, s) * phi;
  C_ss.diagonal() += step.q_d_s;
  C(c, c) = C_cc;
  C(c, s) = C_cs;
  C(s, c) = C_cs.transpose();
  C(s, s) = C_ss;
  core::symmetrize(C);  // the single block: φ_i C_ij φ_j and φ_j C_ji φ_i round differently
}

}  // namespace lincov_mc::lincov
