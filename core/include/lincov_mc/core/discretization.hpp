#pragma once

/// @file
/// Discretisation of one covariance propagation step — LinCov's augmented system and the flight
/// filter's P̂ (flight/rendezvous_nav.hpp) alike — Ẏ = F Y + w with w white of PSD Q_c, into
/// Y(t+Δt) = Φ Y(t) + w_d, Q_d = E[w_d w_dᵀ] = ∫₀^Δt Φ(s) Q_c Φ(s)ᵀ ds (docs/numerics.md
/// "Covariance propagation"), and the covariance step C ← Φ C Φᵀ + Q_d.
///
/// Dense forms (van_loan(), van_loan_taylor()) take the exponential of the whole 2N×2N Van Loan
/// matrix. The structured form (discretize_structured(), propagate_structured()) uses what the
/// augmented rendezvous system looks like (docs/lincov.md "Cost"): most states are parameters
/// that nothing couples (Φ, Q_d scalars in closed form), the coupled states' F is sparse (a few
/// hundred nonzeros in 72×72), so Φ and Q_d of the coupled groups come from sparse Taylor series,
/// and Φ C Φᵀ is taken block by block. Both give the same Φ, Q_d and C to round-off.

#include <Eigen/Core>
#include <vector>

namespace lincov_mc::core {

/// Van Loan's method (docs/numerics.md): with M = [[−F, Q_c], [0, Fᵀ]]·Δt, Φ = ((e^M)₂₂)ᵀ and
/// Q_d = Φ·(e^M)₁₂ = ∫₀^Δt Φ(s) Q_c Φ(s)ᵀ ds (symmetrised). Exact for constant F and Q_c.
/// e^M by van_loan_taylor() when its series converges, else Eigen's Padé.
void van_loan(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q_c, double dt_s,
              Eigen::MatrixXd& Phi, Eigen::MatrixXd& Q_d);

/// van_loan() by the Taylor series of e^M, using its block-triangular structure
/// (M^k = [[a^k, X_k], [0, c^k]], X_{k+1} = a X_k + b c^k): at most 24 terms, stopping when the
/// next terms are below 1e-17 of the sums (max-abs). @return false (outputs unspecified) if it
/// did not converge — the caller then uses Padé.
bool van_loan_taylor(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q_c, double dt_s,
                     Eigen::MatrixXd& Phi, Eigen::MatrixXd& Q_d);

/// The groups of states that F and Q_c couple: the connected components of the graph with an
/// edge i–j wherever F_ij, F_ji or Q_c,ij is nonzero, each listed in ascending order, groups in
/// the order of their smallest state.
std::vector<std::vector<int>> coupled_groups(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q_c);

/// Van Loan's method applied separately to every group of coupled_groups(). Φ and Q_d are
/// block-diagonal under that grouping, so the result is van_loan()'s (to round-off) at a cost of
/// Σ(2n_k)³ instead of (2N)³.
/// @return the number of groups.
int van_loan_decoupled(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q_c, double dt_s,
                       Eigen::MatrixXd& Phi, Eigen::MatrixXd& Q_d);

/// Φ = e^{FΔt} and Q_d = ∫₀^Δt e^{Fs} Q_c e^{Fᵀs} ds by their own Taylor series with F sparse:
/// Φ = Σ P_k, P_0 = I, P_{k+1} = Δt/(k+1)·F P_k; Q_d = Σ T_k, T_0 = Q_cΔt,
/// T_{k+1} = Δt/(k+2)·(F T_k + T_k Fᵀ) (the k-th derivative of e^{Fs}Q_c e^{Fᵀs} at 0 obeys
/// S_{k+1} = F S_k + S_k Fᵀ, and T_k = Δt^{k+1}/(k+1)!·S_k). Each term is one product of the
/// sparse F with a dense matrix per series, none dense, taken row by row of the term: row i of
/// P_k or T_k depends only on the rows upstream of i (a path of nonzeros of F into i), so a
/// row stops when none of its upstream rows has a new term above 1e-17 of the series' sum
/// (max-abs), the rule of van_loan_taylor() applied to each closed set of rows instead of to the
/// whole matrix (one-way couplings — position into attitude, say — let the fast rows stop after a
/// few terms while a slow block goes on). Row i of P_k lies in the columns upstream of i: only
/// that range is computed. At most 40 terms; finiteness checked once, on the sums.
/// @return false (outputs unspecified) if it did not converge.
bool taylor_discretize_sparse(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q_c, double dt_s,
                              Eigen::MatrixXd& Phi, Eigen::MatrixXd& Q_d);

/// A matrix by its nonzeros, row by row: row i holds (col[k], value[k]) for k in
/// [start[i], start[i + 1]), columns ascending.
struct SparseRows {
  std::vector<int> start;  ///< rows + 1 offsets
  std::vector<int> col;
  std::vector<double> value;
  static SparseRows of(const Eigen::MatrixXd& A);
};

/// How one coupled group's Q_d series was summed (StructuredStep::plans): the group's states,
/// its F by nonzeros, and the rows still summed at each term — what step_noise() replays.
struct NoisePlan {
  std::vector<int> states;               ///< the group's states (indices of the N×N system)
  SparseRows F;                          ///< F over `states`
  std::vector<std::vector<int>> active;  ///< per term k ≥ 1: the group rows summed (local)
  bool pade = false;                     ///< the series did not converge: van_loan() was used
};

/// One step's Φ and Q_d, block-diagonal over coupled_groups(F, Q_c).
struct StructuredStep {
  double dt_s = 0.0;
  std::vector<int> coupled;  ///< states of groups of two or more, group after group
  std::vector<int> single;   ///< states nothing couples (ascending)
  Eigen::MatrixXd Phi_c;     ///< Φ over `coupled` (block-diagonal by group)
  Eigen::MatrixXd Q_d_c;     ///< Q_d over `coupled` (block-diagonal by group)
  SparseRows Phi_c_rows;     ///< the nonzeros of Phi_c (the products of propagate_structured())
  Eigen::VectorXd phi_s;     ///< Φ_ii over `single`: e^{F_ii Δt}
  Eigen::VectorXd q_d_s;     ///< Q_d,ii over `single`: Q_c,ii (e^{2F_ii Δt} − 1)/(2F_ii)
  int groups = 0;            ///< number of groups, singletons included
  int pade_groups = 0;       ///< coupled groups whose series did not converge (van_loan() used)
  /// One per coupled group, in the order of `coupled` (discretize_structured()'s keep_plans).
  std::vector<NoisePlan> plans;
  /// Q_d,ii / Q_c,ii over `single`: (e^{2F_ii Δt} − 1)/(2F_ii), or Δt for F_ii = 0.
  Eigen::VectorXd q_factor_s;
  /// One coupled group whose Q_d series is still to be summed (discretize_structured() with
  /// `defer_noise`; finish_noise()): its place in `coupled`, its F and its Q_c.
  struct DeferredNoise {
    Eigen::Index offset = 0;
    SparseRows F;
    Eigen::MatrixXd Q_c;
  };
  /// Empty once Q_d_c is complete; until then its blocks of these groups are zero.
  std::vector<DeferredNoise> deferred;

  /// The full N×N Φ and Q_d (for tests and diagnostics).
  Eigen::MatrixXd dense_Phi() const;
  Eigen::MatrixXd dense_Q_d() const;
};

/// Φ and Q_d of the step, structured: each coupled group by taylor_discretize_sparse() (van_loan()
/// if that does not converge), each singleton by the scalar closed form φ = e^{fΔt},
/// q_d = q·expm1(2fΔt)/(2f) (q·Δt for f = 0).
/// With `keep_plans`, also each coupled group's NoisePlan (StructuredStep::plans; step_noise()).
/// With `defer_noise` (not with keep_plans), each coupled group's Q_d series is left to
/// finish_noise() (StructuredStep::deferred): Φ and the singles are complete.
void discretize_structured(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q_c, double dt_s,
                           StructuredStep& out, bool keep_plans = false, bool defer_noise = false);

/// Sums the Q_d series discretize_structured() deferred, into step.Q_d_c — or, for a group whose
/// series does not converge, van_loan() of the group for its Φ and Q_d both. The same operations
/// on the same inputs as without deferring: the same bits, on any thread.
void finish_noise(StructuredStep& step);

/// Q_d of another noise PSD Q_c over the same step: the step's groups, the rows of each group's
/// series summed at each term as they were for the step's own Q_c (NoisePlan), the singles'
/// factors. Linear in Q_c term by term, so Σ_g step_noise(step, Q_c,g) equals the step's own
/// Q_d to round-off whenever Σ_g Q_c,g is its Q_c (LinCov's error budget; a group that fell back
/// to van_loan() is recomputed by it, equal to round-off only). Q_c's nonzeros must lie inside
/// the step's groups, and `step` must have its plans. @return the N×N Q_d.
Eigen::MatrixXd step_noise(const StructuredStep& step, const Eigen::MatrixXd& Q_c);

/// C_g += step_noise(step, *Q_c[g]) for every g, each C_g with the bits step_noise() gives it.
/// A noise whose series reaches only part of a group (the rows where Q_c,g is nonzero, closed
/// under the group's couplings) is replayed on those rows alone: the terms left out multiply
/// exact zeros. The noises that reach the whole group are replayed in one pass, their terms
/// stacked (the same operations on each). Q_c and C of equal length.
void add_step_noise(const StructuredStep& step, const std::vector<const Eigen::MatrixXd*>& Q_c,
                    const std::vector<Eigen::MatrixXd*>& C);

/// C ← Φ C Φᵀ + Q_d with Φ, Q_d of `step`, block by block, with Φ_c by its nonzeros
/// (Phi_c_rows): W = C(:, c) Φ_cᵀ (one sparse product over all rows of C), then the coupled block
/// Φ_c C_cc Φ_cᵀ = Wᵀ_c Φ_cᵀ (C_cc symmetric; lower triangle only, mirrored: exactly symmetric),
/// the single-coupled block diag(φ) W_s, the single block diag(φ) C diag(φ) (lower, mirrored).
/// `C` is N×N, symmetric; it stays exactly symmetric.
void propagate_structured(const StructuredStep& step, Eigen::MatrixXd& C);

/// U ← U Φᵀ with Φ of `step` block by block, for a factor U (r × N) of a covariance C = Uᵀ U
/// carried without noise: Uᵀ U is then Φ C Φᵀ (propagate_structured() without Q_d, to
/// round-off). Column c_i of U becomes Σ_l Φ_c,il U(:, c_l) (Φ_c by its nonzeros, Phi_c_rows),
/// column s_i becomes φ_i U(:, s_i). O(r · nnz(Φ)); the factors of several covariances stacked
/// in U are stepped in one pass.
void propagate_factor(const StructuredStep& step, Eigen::MatrixXd& U);

}  // namespace lincov_mc::core
