#include "lincov_mc/core/discretization.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "lincov_mc/core/kalman.hpp"

namespace lincov_mc::core {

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

namespace {

using Eigen::Index;
using Eigen::MatrixXd;

std::size_t at(Index i) { return static_cast<std::size_t>(i); }

/// True if one of the 4 doubles at p is nonzero (±0 are zero, a NaN is not: as x != 0.0). Sparse
/// matrices are mostly zero, so 4 entries are tested with one branch.
bool any_nonzero4(const double* p) {
  std::uint64_t b[4];
  std::memcpy(b, p, sizeof b);
  return ((b[0] | b[1] | b[2] | b[3]) << 1) != 0;
}

/// Calls f(i, j, A_ij) for every nonzero of A, column by column.
template <typename Fn>
void for_each_nonzero(const MatrixXd& A, Fn f) {
  const Index n = A.rows();
  for (Index j = 0; j < A.cols(); ++j) {
    const double* c = A.col(j).data();
    Index i = 0;
    for (; i + 4 <= n; i += 4) {
      if (!any_nonzero4(c + i)) continue;
      for (Index r = i; r < i + 4; ++r) {
        if (c[r] != 0.0) f(r, j, c[r]);
      }
    }
    for (; i < n; ++i) {
      if (c[i] != 0.0) f(i, j, c[i]);
    }
  }
}

struct Entry {
  int row, col;
  double value;
};

/// The nonzeros of A, column by column, into e (its storage reused).
void entries_into(const MatrixXd& A, std::vector<Entry>& e) {
  e.clear();
  e.reserve(static_cast<std::size_t>(4 * A.cols()));
  for_each_nonzero(A, [&e](Index i, Index j, double v) {
    e.push_back({static_cast<int>(i), static_cast<int>(j), v});
  });
}

std::vector<Entry> entries(const MatrixXd& A) {
  std::vector<Entry> e;
  entries_into(A, e);
  return e;
}

/// The rows of an n-row matrix from its entries (any order; within a row in the given order),
/// into r, with `next` as work space (the storage of both reused).
void rows_of_into(Index n, const std::vector<Entry>& e, SparseRows& r, std::vector<int>& next) {
  r.start.assign(at(n) + 1, 0);
  for (const Entry& x : e) ++r.start[static_cast<std::size_t>(x.row) + 1];
  for (Index i = 0; i < n; ++i) r.start[at(i) + 1] += r.start[at(i)];
  r.col.resize(e.size());
  r.value.resize(e.size());
  next.assign(r.start.begin(), r.start.end() - 1);
  for (const Entry& x : e) {
    const std::size_t k = static_cast<std::size_t>(next[static_cast<std::size_t>(x.row)]++);
    r.col[k] = x.col;
    r.value[k] = x.value;
  }
}

SparseRows rows_of(Index n, const std::vector<Entry>& e) {
  SparseRows r;
  std::vector<int> next;
  rows_of_into(n, e, r, next);
  return r;
}

/// Groups of states, flat: group g is members[start[g] .. start[g + 1]), ascending.
struct Groups {
  std::vector<int> members;
  std::vector<int> start;
  std::vector<int> parent, group_of_root, size;  // groups_of_into()'s work space
  std::size_t count() const { return start.empty() ? 0 : start.size() - 1; }
  std::size_t size_of(std::size_t g) const { return at(start[g + 1] - start[g]); }
  const int* begin(std::size_t g) const { return members.data() + start[g]; }
  const int* end(std::size_t g) const { return members.data() + start[g + 1]; }
  std::vector<int> list(std::size_t g) const { return {begin(g), end(g)}; }
};

/// coupled_groups() from the entries of F and Q_c (union-find), into `out` (its storage reused):
/// the groups in the order of their smallest state.
void groups_of_into(Index n, const std::vector<Entry>& F, const std::vector<Entry>& Q,
                    Groups& out) {
  std::vector<int>& parent = out.parent;
  parent.resize(at(n));
  for (Index i = 0; i < n; ++i) parent[at(i)] = static_cast<int>(i);
  auto find = [&parent](int i) {
    while (parent[static_cast<std::size_t>(i)] != i) {
      parent[static_cast<std::size_t>(i)] =
          parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
      i = parent[static_cast<std::size_t>(i)];
    }
    return i;
  };
  for (const std::vector<Entry>* e : {&F, &Q}) {
    for (const Entry& x : *e) {
      if (x.row == x.col) continue;
      const int a = find(x.row);
      const int b = find(x.col);
      if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  }
  // Each state's group (numbered by first appearance), then the members group by group.
  std::vector<int>& group_of_root = out.group_of_root;
  std::vector<int>& size = out.size;
  group_of_root.assign(at(n), -1);
  size.clear();
  for (Index i = 0; i < n; ++i) {
    int& g = group_of_root[static_cast<std::size_t>(find(static_cast<int>(i)))];
    if (g < 0) {
      g = static_cast<int>(size.size());
      size.push_back(0);
    }
    ++size[static_cast<std::size_t>(g)];
  }
  out.start.assign(size.size() + 1, 0);
  for (std::size_t g = 0; g < size.size(); ++g) out.start[g + 1] = out.start[g] + size[g];
  out.members.resize(at(n));
  size.assign(size.size(), 0);  // now the members placed so far
  for (Index i = 0; i < n; ++i) {
    const std::size_t g = static_cast<std::size_t>(
        group_of_root[static_cast<std::size_t>(find(static_cast<int>(i)))]);
    out.members[static_cast<std::size_t>(out.start[g] + size[g]++)] = static_cast<int>(i);
  }
}

/// One block of B rows of combine_columns(), at row r.
template <int B>
void combine_block(const double* X, Index ld, const int* l, const double* v, int m, double c,
                   Index r, double* w, double* sum, Eigen::Array<double, B, 1>& w_max,
                   Eigen::Array<double, B, 1>& sum_max) {
  using Block = Eigen::Array<double, B, 1>;
  Block acc = v[0] * Eigen::Map<const Block>(X + static_cast<Index>(l[0]) * ld + r);
  for (int k = 1; k < m; ++k) {
    acc += v[k] * Eigen::Map<const Block>(X + static_cast<Index>(l[k]) * ld + r);
  }
  acc *= c;
  Eigen::Map<Block>(w + r) = acc;
  if (sum != nullptr) {
    Eigen::Map<Block> s(sum + r);
    s += acc;
    w_max = w_max.max(acc.abs());
    sum_max = sum_max.max(s.abs());
  }
}

/// w(r) = c·Σ_k v_k·X(r, l_k) for r in [r0, r1), X column-major with leading dimension ld, in
/// register blocks of 16, 8 and 4 rows: each block of w is written once (a column axpy per term
/// would load and store w m times). With `sum`: also sum(r) += w(r), and *w_max, *sum_max the
/// largest |w(r)|, |sum(r)| over the range (one pass instead of three).
void combine_columns(const double* X, Index ld, const int* l, const double* v, int m, double c,
                     Index r0, Index r1, double* w, double* sum = nullptr, double* w_max = nullptr,
                     double* sum_max = nullptr) {
  Eigen::Array<double, 16, 1> wm16 = Eigen::Array<double, 16, 1>::Zero(), sm16 = wm16;
  Eigen::Array<double, 8, 1> wm8 = Eigen::Array<double, 8, 1>::Zero(), sm8 = wm8;
  Eigen::Array<double, 4, 1> wm4 = Eigen::Array<double, 4, 1>::Zero(), sm4 = wm4;
  Index r = r0;
  for (; r + 16 <= r1; r += 16) combine_block<16>(X, ld, l, v, m, c, r, w, sum, wm16, sm16);
  if (r + 8 <= r1) {
    combine_block<8>(X, ld, l, v, m, c, r, w, sum, wm8, sm8);
    r += 8;
  }
  if (r + 4 <= r1) {
    combine_block<4>(X, ld, l, v, m, c, r, w, sum, wm4, sm4);
    r += 4;
  }
  double wm = 0.0, sm = 0.0;
  for (; r < r1; ++r) {
    double acc = v[0] * X[static_cast<Index>(l[0]) * ld + r];
    for (int k = 1; k < m; ++k) acc += v[k] * X[static_cast<Index>(l[k]) * ld + r];
    acc *= c;
    w[r] = acc;
    if (sum != nullptr) {
      sum[r] += acc;
      wm = std::max(wm, std::abs(acc));
      sm = std::max(sm, std::abs(sum[r]));
    }
  }
  if (sum != nullptr) {
    *w_max = std::max({wm, wm16.maxCoeff(), wm8.maxCoeff(), wm4.maxCoeff()});
    *sum_max = std::max({sm, sm16.maxCoeff(), sm8.maxCoeff(), sm4.maxCoeff()});
  }
}

/// Marks every row downstream (`down`: l → i wherever F_il ≠ 0) of the rows on `stack`, which
/// are marked already; empties the stack.
void mark_downstream(const SparseRows& down, std::vector<char>& mark, std::vector<int>& stack) {
  while (!stack.empty()) {
    const int l = stack.back();
    stack.pop_back();
    for (int k = down.start[static_cast<std::size_t>(l)];
         k < down.start[static_cast<std::size_t>(l) + 1]; ++k) {
      const int i = down.col[static_cast<std::size_t>(k)];
      if (mark[static_cast<std::size_t>(i)] == 0) {
        mark[static_cast<std::size_t>(i)] = 1;
        stack.push_back(i);
      }
    }
  }
}

/// The rows of a series still summed. Row i of a term of either series is c·Σ_l F_il·(row l of
/// the previous term) (for T_k also the transposed product, on the same pattern), so the rows
/// upstream of i (every l with a path l → … → i through nonzeros of F) form a closed system with
/// i: once none of them has a new term above the tolerance, the tail of that system's series is
/// below it too (the terms fall as (‖F‖Δt)^k/k!) and row i is final. The active rows are the
/// rows downstream of one whose last term was above the tolerance; a row that leaves does not
/// return. `rows()` is F restricted to them, rebuilt when they change.
class ActiveRows {
 public:
  ActiveRows() = default;
  /// @param down the downstream adjacency of F: l → i wherever F_il ≠ 0, i ≠ l.
  ActiveRows(const SparseRows& F, const SparseRows& down) { reset(F, down); }
  /// Every row of F active again, as constructed (the storage reused).
  void reset(const SparseRows& F, const SparseRows& down) {
    F_ = &F;
    down_ = &down;
    mark_.assign(F.start.size() - 1, 1);
    rows_ = F;
    list_.clear();
    for (std::size_t i = 0; i + 1 < F.start.size(); ++i) list_.push_back(static_cast<int>(i));
  }
  const std::vector<int>& list() const { return list_; }
  const SparseRows& rows() const { return rows_; }
  bool empty() const { return list_.empty(); }

  /// Keeps exactly the rows of `rows` (a subset of list(), as an earlier update() left it);
  /// dropped(i) for every row that leaves.
  template <typename Dropped>
  void set(const std::vector<int>& rows, Dropped dropped) {
    keep_.assign(mark_.size(), 0);
    for (const int i : rows) keep_[static_cast<std::size_t>(i)] = 1;
    apply(dropped);
  }

  /// Keeps the rows downstream of those with term_max > tol; dropped(i) for every row that leaves.
  template <typename Dropped>
  void update(const std::vector<double>& term_max, double tol, Dropped dropped) {
    std::vector<char>& keep = keep_;
    std::vector<int>& stack = stack_;
    keep.assign(mark_.size(), 0);
    for (const int i : list_) {
      if (term_max[static_cast<std::size_t>(i)] > tol) {
        keep[static_cast<std::size_t>(i)] = 1;
        stack.push_back(i);
      }
    }
    mark_downstream(*down_, keep, stack);
    apply(dropped);
  }

 private:
  /// Leaves the rows keep_ marks; dropped(i) for the others.
  template <typename Dropped>
  void apply(Dropped dropped) {
    const std::vector<char>& keep = keep_;
    std::size_t m = 0;
    for (const int i : list_) {
      if (keep[static_cast<std::size_t>(i)] != 0) {
        list_[m++] = i;
      } else {
        mark_[static_cast<std::size_t>(i)] = 0;
        dropped(i);
      }
    }
    if (m == list_.size()) return;
    list_.resize(m);
    // F restricted to the active rows and columns.
    std::fill(rows_.start.begin(), rows_.start.end(), 0);
    rows_.col.clear();
    rows_.value.clear();
    const SparseRows& F = *F_;
    for (std::size_t i = 0; i + 1 < F.start.size(); ++i) {
      if (mark_[i] != 0) {
        for (int k = F.start[i]; k < F.start[i + 1]; ++k) {
          const int l = F.col[static_cast<std::size_t>(k)];
          if (mark_[static_cast<std::size_t>(l)] == 0) continue;
          rows_.col.push_back(l);
          rows_.value.push_back(F.value[static_cast<std::size_t>(k)]);
        }
      }
      rows_.start[i + 1] = static_cast<int>(rows_.col.size());
    }
  }

  const SparseRows* F_ = nullptr;
  const SparseRows* down_ = nullptr;
  std::vector<char> mark_;
  std::vector<int> list_;
  SparseRows rows_;
  std::vector<char> keep_;  // update()'s work space
  std::vector<int> stack_;
};

/// W.col(i)(r) = c·Σ_l F_il X(r, l) for the active rows i and r in [lo_i, hi_i) (the whole
/// column without ranges): W = c·X Fᵀ on those columns, F restricted to the active rows. With
/// `sum`: also sum.col(i) += W.col(i) on the range, and w_max[i], sum_max[i] their largest
/// magnitudes there.
void times_transpose_active(const MatrixXd& X, const ActiveRows& active, double c,
                            const std::vector<int>* lo, const std::vector<int>* hi, MatrixXd& W,
                            MatrixXd* sum = nullptr, std::vector<double>* w_max = nullptr,
                            std::vector<double>* sum_max = nullptr) {
  const SparseRows& F = active.rows();
  for (const int i : active.list()) {
    const std::size_t iu = static_cast<std::size_t>(i);
    const Index r0 = lo == nullptr ? 0 : (*lo)[iu];
    const Index r1 = hi == nullptr ? X.rows() : (*hi)[iu];
    const int k0 = F.start[iu];
    const int m = F.start[iu + 1] - k0;
    if (m == 0) {
      W.col(i).segment(r0, r1 - r0).setZero();
      if (sum != nullptr) (*w_max)[iu] = 0.0;
    } else {
      combine_columns(X.data(), X.rows(), F.col.data() + k0, F.value.data() + k0, m, c, r0, r1,
                      W.col(i).data(), sum == nullptr ? nullptr : sum->col(i).data(),
                      sum == nullptr ? nullptr : &(*w_max)[iu],
                      sum == nullptr ? nullptr : &(*sum_max)[iu]);
    }
  }
}

/// out = A.row(i)ᵀ (a strided gather, unrolled).
void gather_row(const MatrixXd& A, Index i, double* out) {
  const Index n = A.cols();
  const Index ld = A.rows();
  const double* a = A.data() + i;
  Index r = 0;
  for (; r + 4 <= n; r += 4) {
    const double x0 = a[r * ld], x1 = a[(r + 1) * ld], x2 = a[(r + 2) * ld], x3 = a[(r + 3) * ld];
    out[r] = x0;
    out[r + 1] = x1;
    out[r + 2] = x2;
    out[r + 3] = x3;
  }
  for (; r < n; ++r) out[r] = a[r * ld];
}

/// t = c·(a + b), sum += t over n entries; t_max, sum_max their largest magnitudes.
void sum_terms(double c, const double* a, const double* b, Index n, double* t, double* sum,
               double& t_max, double& sum_max) {
  using Block = Eigen::Array<double, 4, 1>;
  Block tm = Block::Zero(), sm = Block::Zero();
  Index r = 0;
  for (; r + 4 <= n; r += 4) {
    const Block x = c * (Eigen::Map<const Block>(a + r) + Eigen::Map<const Block>(b + r));
    Eigen::Map<Block>(t + r) = x;
    Eigen::Map<Block> s(sum + r);
    s += x;
    tm = tm.max(x.abs());
    sm = sm.max(s.abs());
  }
  t_max = tm.maxCoeff();
  sum_max = sm.maxCoeff();
  for (; r < n; ++r) {
    t[r] = c * (a[r] + b[r]);
    sum[r] += t[r];
    t_max = std::max(t_max, std::abs(t[r]));
    sum_max = std::max(sum_max, std::abs(sum[r]));
  }
}

double max_of(const std::vector<double>& v) {
  double m = 0.0;
  for (const double x : v) m = std::max(m, x);
  return m;
}

/// taylor_discretize_sparse() with F by rows (n states) and Q_c dense.
/// The downstream adjacency of F (n×n by nonzeros): l → i wherever F_il ≠ 0, i ≠ l.
/// Into `down`, with `entries` and `next` as work space (the storage of all three reused).
void downstream_of_into(const SparseRows& F, Index n, SparseRows& down, std::vector<Entry>& entries,
                        std::vector<int>& next) {
  entries.clear();
  for (Index i = 0; i < n; ++i) {
    for (int k = F.start[at(i)]; k < F.start[at(i) + 1]; ++k) {
      const int l = F.col[static_cast<std::size_t>(k)];
      if (l != i) entries.push_back({l, static_cast<int>(i), 1.0});
    }
  }
  rows_of_into(n, entries, down, next);
}

SparseRows downstream_of(const SparseRows& F, Index n) {
  SparseRows down;
  std::vector<Entry> entries;
  std::vector<int> next;
  downstream_of_into(F, n, down, entries, next);
  return down;
}

/// taylor_series()'s work space: kept by a thread across steps, so a step allocates nothing
/// once the buffers have the sizes of the largest group.
struct SeriesScratch {
  SparseRows down;
  std::vector<Entry> down_entries;
  std::vector<int> next, lo, hi;
  std::vector<double> term_max, sum_max;
  MatrixXd R, W, Phi_t, T;
  Eigen::VectorXd w_row;
  ActiveRows p_rows, q_rows;
};

constexpr int kMaxSeriesTerms = 40;
constexpr double kSeriesRelTol = 1e-17;

/// The Φ half of taylor_series(), on the n states of F by nonzeros (ws.down its downstream
/// adjacency, downstream_of_into()). false: it did not converge.
bool phi_series(const SparseRows& F, Index n, double dt_s, MatrixXd& Phi, SeriesScratch& ws) {
  constexpr int kMaxTerms = kMaxSeriesTerms;
  constexpr double kRelTol = kSeriesRelTol;
  const SparseRows& down = ws.down;
  // Row i of P_k lies in the columns upstream of i; their index range [lo_i, hi_i) by fixpoint.
  std::vector<int>& lo = ws.lo;
  std::vector<int>& hi = ws.hi;
  lo.resize(at(n));
  hi.resize(at(n));
  for (Index i = 0; i < n; ++i) {
    lo[at(i)] = static_cast<int>(i);
    hi[at(i)] = static_cast<int>(i) + 1;
  }
  for (bool changed = true; changed;) {
    changed = false;
    for (Index i = 0; i < n; ++i) {
      for (int k = F.start[at(i)]; k < F.start[at(i) + 1]; ++k) {
        const std::size_t l = static_cast<std::size_t>(F.col[static_cast<std::size_t>(k)]);
        if (lo[l] < lo[at(i)] || hi[l] > hi[at(i)]) {
          lo[at(i)] = std::min(lo[at(i)], lo[l]);
          hi[at(i)] = std::max(hi[at(i)], hi[l]);
          changed = true;
        }
      }
    }
  }
  // Widened to multiples of 8 (inside [0, n)) for whole register blocks: the extra entries are
  // exact zeros.
  for (Index i = 0; i < n; ++i) {
    lo[at(i)] = lo[at(i)] / 8 * 8;
    hi[at(i)] = static_cast<int>(std::min<Index>(n, (hi[at(i)] + 7) / 8 * 8));
  }
  std::vector<double>& term_max = ws.term_max;
  std::vector<double>& sum_max = ws.sum_max;
  term_max.assign(at(n), 0.0);
  sum_max.assign(at(n), 1.0);

  // Φᵀ = Σ R_k with R_k = P_kᵀ, R_{k+1} = Δt/(k+1)·R_k Fᵀ: column i of R_k is row i of P_k,
  // zero outside [lo_i, hi_i) (both buffers start zero there and are written only inside).
  MatrixXd& R = ws.R;
  MatrixXd& W = ws.W;
  MatrixXd& Phi_t = ws.Phi_t;
  R.setIdentity(n, n);
  W.setZero(n, n);
  Phi_t = R;
  ActiveRows& p_rows = ws.p_rows;
  p_rows.reset(F, down);
  for (int k = 0; k < kMaxTerms && !p_rows.empty(); ++k) {
    times_transpose_active(R, p_rows, dt_s / static_cast<double>(k + 1), &lo, &hi, W, &Phi_t,
                           &term_max, &sum_max);
    R.swap(W);  // inactive columns of R are never read again
    p_rows.update(term_max, kRelTol * max_of(sum_max), [](int) {});
  }
  if (!p_rows.empty() || !Phi_t.allFinite()) return false;
  Phi = Phi_t.transpose();
  return true;
}

/// The Q_d half of taylor_series() (ws.down as for phi_series()); with `active`, the rows summed
/// at each term after the first (NoisePlan::active). false: it did not converge.
bool noise_series(const SparseRows& F, const MatrixXd& Q_c, double dt_s, MatrixXd& Q_d,
                  SeriesScratch& ws, std::vector<std::vector<int>>* active) {
  constexpr int kMaxTerms = kMaxSeriesTerms;
  constexpr double kRelTol = kSeriesRelTol;
  const Index n = Q_c.rows();
  const SparseRows& down = ws.down;
  // Each row's term_max is set at a term before update() reads it; sum_max is set here.
  std::vector<double>& term_max = ws.term_max;
  std::vector<double>& sum_max = ws.sum_max;
  term_max.assign(at(n), 0.0);
  sum_max.resize(at(n));
  // T_k symmetric, so F T_k + T_k Fᵀ = Wᵀ + W with W = T_k Fᵀ. Rows and columns of T and W of
  // the rows dropped are set to zero, so whole columns can be used.
  MatrixXd& T = ws.T;
  MatrixXd& W = ws.W;
  T = Q_c * dt_s;
  Q_d = T;
  for (Index i = 0; i < n; ++i) sum_max[at(i)] = Q_d.col(i).cwiseAbs().maxCoeff();
  W.setZero(n, n);
  ActiveRows& q_rows = ws.q_rows;
  q_rows.reset(F, down);
  Eigen::VectorXd& w_row = ws.w_row;
  w_row.resize(n);
  auto drop = [&T, &W](int i) {
    T.col(i).setZero();
    T.row(i).setZero();
    W.col(i).setZero();
  };
  if (active != nullptr) active->clear();
  for (int k = 0; k < kMaxTerms && !q_rows.empty(); ++k) {
    if (active != nullptr) active->push_back(q_rows.list());
    times_transpose_active(T, q_rows, 1.0, nullptr, nullptr, W);
    const double cq = dt_s / static_cast<double>(k + 2);
    for (const int i : q_rows.list()) {
      // T.col(i) = cq·(W.col(i) + W.row(i)ᵀ), added to Q_d, maxima on the way: the row
      // gathered first, then one vectorised pass.
      gather_row(W, i, w_row.data());
      sum_terms(cq, W.col(i).data(), w_row.data(), n, T.col(i).data(), Q_d.col(i).data(),
                term_max[static_cast<std::size_t>(i)], sum_max[static_cast<std::size_t>(i)]);
    }
    q_rows.update(term_max, kRelTol * max_of(sum_max), drop);
  }
  return q_rows.empty() && Q_d.allFinite();
}

/// taylor_discretize_sparse() on F by nonzeros: phi_series(), then noise_series() (`active` as
/// there).
bool taylor_series(const SparseRows& F, const MatrixXd& Q_c, double dt_s, MatrixXd& Phi,
                   MatrixXd& Q_d, SeriesScratch& ws,
                   std::vector<std::vector<int>>* active = nullptr) {
  const Index n = Q_c.rows();
  downstream_of_into(F, n, ws.down, ws.down_entries, ws.next);
  return phi_series(F, n, dt_s, Phi, ws) && noise_series(F, Q_c, dt_s, Q_d, ws, active);
}

/// The Q_d series of taylor_series() for another Q_c, summing at each term the rows `active`
/// gives (a recorded run of the same F and Δt): the same operations on another input.
MatrixXd replay_noise_series(const SparseRows& F, const MatrixXd& Q_c, double dt_s,
                             const std::vector<std::vector<int>>& active) {
  const Index n = Q_c.rows();
  const SparseRows down = downstream_of(F, n);
  MatrixXd T = Q_c * dt_s;
  MatrixXd Q_d = T;
  MatrixXd W = MatrixXd::Zero(n, n);
  ActiveRows q_rows(F, down);
  Eigen::VectorXd w_row(n);
  auto drop = [&T, &W](int i) {
    T.col(i).setZero();
    T.row(i).setZero();
    W.col(i).setZero();
  };
  double term_max = 0.0;
  double sum_max = 0.0;
  for (std::size_t k = 0; k < active.size(); ++k) {
    if (k > 0) q_rows.set(active[k], drop);
    times_transpose_active(T, q_rows, 1.0, nullptr, nullptr, W);
    const double cq = dt_s / static_cast<double>(k + 2);
    for (const int i : q_rows.list()) {
      gather_row(W, i, w_row.data());
      sum_terms(cq, W.col(i).data(), w_row.data(), n, T.col(i).data(), Q_d.col(i).data(), term_max,
                sum_max);
    }
  }
  return Q_d;
}

/// replay_noise_series() of k noise PSDs at once: T (k·m × m) holds their terms stacked, block
/// g in rows [g·m, (g+1)·m); each block sees exactly the operations replay_noise_series() does
/// on it. @return Q_d stacked likewise.
MatrixXd replay_noise_series_stacked(const SparseRows& F, MatrixXd T, Index k, double dt_s,
                                     const std::vector<std::vector<int>>& active) {
  const Index m = T.cols();
  const SparseRows down = downstream_of(F, m);
  MatrixXd Q_d = T;
  MatrixXd W = MatrixXd::Zero(T.rows(), m);
  ActiveRows q_rows(F, down);
  auto drop = [&T, &W, k, m](int i) {
    T.col(i).setZero();
    for (Index g = 0; g < k; ++g) T.row(g * m + i).setZero();
    W.col(i).setZero();
  };
  Eigen::ArrayXd w_row(m);
  for (std::size_t term = 0; term < active.size(); ++term) {
    if (term > 0) q_rows.set(active[term], drop);
    times_transpose_active(T, q_rows, 1.0, nullptr, nullptr, W);
    const double cq = dt_s / static_cast<double>(term + 2);
    for (const int i : q_rows.list()) {
      for (Index g = 0; g < k; ++g) {
        // sum_terms()'s t = c·(a + b), sum += t, without its maxima (the replay needs none).
        gather_row(W, g * m + i, w_row.data());
        auto t = T.col(i).segment(g * m, m).array();
        t = cq * (W.col(i).segment(g * m, m).array() + w_row);
        Q_d.col(i).segment(g * m, m).array() += t;
      }
    }
  }
  return Q_d;
}

}  // namespace

SparseRows SparseRows::of(const Eigen::MatrixXd& A) { return rows_of(A.rows(), entries(A)); }

std::vector<std::vector<int>> coupled_groups(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q_c) {
  Groups groups;
  groups_of_into(F.rows(), entries(F), entries(Q_c), groups);
  std::vector<std::vector<int>> out;
  for (std::size_t g = 0; g < groups.count(); ++g) out.push_back(groups.list(g));
  return out;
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

bool taylor_discretize_sparse(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q_c, double dt_s,
                              Eigen::MatrixXd& Phi, Eigen::MatrixXd& Q_d) {
  SeriesScratch ws;
  return taylor_series(SparseRows::of(F), Q_c, dt_s, Phi, Q_d, ws);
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

namespace {
/// discretize_structured()'s work space, one per thread (the Monte Carlo's workers, the budget's
/// helper): a step allocates nothing once its buffers have the sizes of the largest step's.
struct DiscretizeScratch {
  std::vector<Entry> F_entries, Q_entries;
  Groups groups;
  std::vector<int> group_of, local, coupled_of;
  std::vector<std::vector<Entry>> F_g, Q_g;
  /// Per coupled group (Eigen's matrices reallocate whenever their size changes, so each group
  /// keeps its own).
  struct Group {
    MatrixXd Phi_g, Q_d_g, Q_c_g;
    SeriesScratch series;
  };
  std::vector<Group> group;
  NoisePlan plan;  // the plan of a step that keeps none
  std::vector<Entry> phi_entries;
  std::vector<int> next;
};
}  // namespace

void discretize_structured(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q_c, double dt_s,
                           StructuredStep& out, bool keep_plans, bool defer_noise) {
  if (keep_plans && defer_noise) {
    throw std::invalid_argument("discretize_structured(): keep_plans needs the noise series now");
  }
  thread_local DiscretizeScratch ws;
  const Index n = F.rows();
  entries_into(F, ws.F_entries);
  entries_into(Q_c, ws.Q_entries);
  const std::vector<Entry>& F_entries = ws.F_entries;
  const std::vector<Entry>& Q_entries = ws.Q_entries;
  groups_of_into(n, F_entries, Q_entries, ws.groups);
  const Groups& groups = ws.groups;
  const std::size_t n_groups = groups.count();
  out.dt_s = dt_s;
  out.groups = static_cast<int>(n_groups);
  out.pade_groups = 0;
  out.coupled.clear();
  out.single.clear();
  // Each state's group and its index inside the group.
  std::vector<int>& group_of = ws.group_of;
  std::vector<int>& local = ws.local;
  group_of.resize(at(n));
  local.resize(at(n));
  for (std::size_t g = 0; g < n_groups; ++g) {
    std::vector<int>& to = groups.size_of(g) > 1 ? out.coupled : out.single;
    to.insert(to.end(), groups.begin(g), groups.end(g));
    for (std::size_t k = 0; k < groups.size_of(g); ++k) {
      group_of[static_cast<std::size_t>(groups.begin(g)[k])] = static_cast<int>(g);
      local[static_cast<std::size_t>(groups.begin(g)[k])] = static_cast<int>(k);
    }
  }
  // Every entry of F and Q_c lies inside one group (that is what a group is); those of the
  // coupled groups, in group coordinates.
  std::vector<int>& coupled_of = ws.coupled_of;
  coupled_of.assign(n_groups, -1);
  int n_coupled = 0;
  for (std::size_t g = 0; g < n_groups; ++g) {
    if (groups.size_of(g) > 1) coupled_of[g] = n_coupled++;
  }
  std::vector<std::vector<Entry>>& F_g = ws.F_g;
  std::vector<std::vector<Entry>>& Q_g = ws.Q_g;
  if (F_g.size() < static_cast<std::size_t>(n_coupled)) {
    F_g.resize(static_cast<std::size_t>(n_coupled));
    Q_g.resize(static_cast<std::size_t>(n_coupled));
  }
  for (int g = 0; g < n_coupled; ++g) {
    F_g[static_cast<std::size_t>(g)].clear();
    Q_g[static_cast<std::size_t>(g)].clear();
  }
  auto to_group = [&](const std::vector<Entry>& from, std::vector<std::vector<Entry>>& to) {
    for (const Entry& x : from) {
      const int g = coupled_of[static_cast<std::size_t>(group_of[static_cast<std::size_t>(x.row)])];
      if (g < 0) continue;
      to[static_cast<std::size_t>(g)].push_back({local[static_cast<std::size_t>(x.row)],
                                                 local[static_cast<std::size_t>(x.col)], x.value});
    }
  };
  to_group(F_entries, F_g);
  to_group(Q_entries, Q_g);
  const Index nc = static_cast<Index>(out.coupled.size());
  if (n_coupled != 1) {
    out.Phi_c.setZero(nc, nc);
    out.Q_d_c.setZero(nc, nc);
  }
  if (ws.group.size() < static_cast<std::size_t>(n_coupled)) {
    ws.group.resize(static_cast<std::size_t>(n_coupled));
  }
  Index pos = 0;
  out.plans.clear();
  out.deferred.clear();
  for (std::size_t g = 0; g < n_groups; ++g) {
    const int cg = coupled_of[g];
    if (cg < 0) continue;
    const Index m = static_cast<Index>(groups.size_of(g));
    DiscretizeScratch::Group& gs = ws.group[static_cast<std::size_t>(cg)];
    MatrixXd& Phi_g = gs.Phi_g;
    MatrixXd& Q_d_g = gs.Q_d_g;
    MatrixXd& Q_c_g = gs.Q_c_g;
    Q_c_g.setZero(m, m);
    for (const Entry& x : Q_g[static_cast<std::size_t>(cg)]) Q_c_g(x.row, x.col) = x.value;
    // One coupled group (Example A): straight into the step.
    MatrixXd& Phi_to = n_coupled == 1 ? out.Phi_c : Phi_g;
    MatrixXd& Q_d_to = n_coupled == 1 ? out.Q_d_c : Q_d_g;
    NoisePlan kept;
    NoisePlan& plan = keep_plans ? kept : ws.plan;
    rows_of_into(m, F_g[static_cast<std::size_t>(cg)], plan.F, ws.next);
    if (keep_plans) plan.states = groups.list(g);
    if (defer_noise) {
      downstream_of_into(plan.F, m, gs.series.down, gs.series.down_entries, ws.next);
      if (phi_series(plan.F, m, dt_s, Phi_to, gs.series)) {
        out.deferred.push_back({pos, plan.F, Q_c_g});
        if (n_coupled == 1) {
          out.Q_d_c.setZero(m, m);
        } else {
          out.Phi_c.block(pos, pos, m, m) = Phi_g;  // Q_d_c's block stays zero
        }
        pos += m;
        continue;
      }
    }
    if (defer_noise || !taylor_series(plan.F, Q_c_g, dt_s, Phi_to, Q_d_to, gs.series,
                                      keep_plans ? &plan.active : nullptr)) {
      const std::vector<int> states = groups.list(g);
      van_loan(F(states, states), Q_c_g, dt_s, Phi_to, Q_d_to);
      ++out.pade_groups;
      plan.pade = true;
    }
    if (keep_plans) out.plans.push_back(std::move(plan));
    if (n_coupled != 1) {
      out.Phi_c.block(pos, pos, m, m) = Phi_g;
      out.Q_d_c.block(pos, pos, m, m) = Q_d_g;
    }
    pos += m;
  }
  entries_into(out.Phi_c, ws.phi_entries);
  rows_of_into(out.Phi_c.rows(), ws.phi_entries, out.Phi_c_rows, ws.next);
  const Index ns = static_cast<Index>(out.single.size());
  out.phi_s.resize(ns);
  out.q_d_s.resize(ns);
  out.q_factor_s.resize(ns);
  for (Index i = 0; i < ns; ++i) {
    const int s = out.single[at(i)];
    const double f = F(s, s);
    const double q = Q_c(s, s);
    out.phi_s(i) = std::exp(f * dt_s);
    // First-order Markov state (docs/numerics.md): q_d = q (e^{2fΔt} − 1)/(2f), q Δt for f = 0.
    out.q_factor_s(i) = f == 0.0 ? dt_s : std::expm1(2.0 * f * dt_s) / (2.0 * f);
    out.q_d_s(i) = f == 0.0 ? q * dt_s : q * std::expm1(2.0 * f * dt_s) / (2.0 * f);
  }
}

void finish_noise(StructuredStep& step) {
  if (step.deferred.empty()) return;
  thread_local SeriesScratch ws;
  thread_local std::vector<int> next;
  thread_local MatrixXd Q_d_g, Phi_g, F_g;
  bool fell_back = false;
  for (const StructuredStep::DeferredNoise& d : step.deferred) {
    const Index m = d.Q_c.rows();
    downstream_of_into(d.F, m, ws.down, ws.down_entries, next);
    if (!noise_series(d.F, d.Q_c, step.dt_s, Q_d_g, ws, nullptr)) {
      // As discretize_structured() does when the series does not converge: the group by
      // van_loan(), its F the dense form of the same nonzeros.
      F_g.setZero(m, m);
      for (Index i = 0; i < m; ++i) {
        for (int k = d.F.start[at(i)]; k < d.F.start[at(i) + 1]; ++k) {
          F_g(i, d.F.col[static_cast<std::size_t>(k)]) = d.F.value[static_cast<std::size_t>(k)];
        }
      }
      van_loan(F_g, d.Q_c, step.dt_s, Phi_g, Q_d_g);
      step.Phi_c.block(d.offset, d.offset, m, m) = Phi_g;
      ++step.pade_groups;
      fell_back = true;
    }
    step.Q_d_c.block(d.offset, d.offset, m, m) = Q_d_g;
  }
  step.deferred.clear();
  if (fell_back) {
    thread_local std::vector<Entry> phi_entries;
    entries_into(step.Phi_c, phi_entries);
    rows_of_into(step.Phi_c.rows(), phi_entries, step.Phi_c_rows, next);
  }
}

namespace {
/// A group's Q_d for the noise Q_c_g over its states when its series fell back to van_loan().
MatrixXd step_noise_pade(const NoisePlan& plan, const MatrixXd& Q_c_g, double dt_s) {
  MatrixXd F_g = MatrixXd::Zero(Q_c_g.rows(), Q_c_g.cols());
  for (Index i = 0; i < F_g.rows(); ++i) {
    for (int k = plan.F.start[at(i)]; k < plan.F.start[at(i) + 1]; ++k) {
      F_g(i, plan.F.col[at(k)]) = plan.F.value[at(k)];
    }
  }
  MatrixXd Phi_unused, Q_d_g;
  van_loan(F_g, Q_c_g, dt_s, Phi_unused, Q_d_g);
  return Q_d_g;
}
}  // namespace

Eigen::MatrixXd step_noise(const StructuredStep& step, const Eigen::MatrixXd& Q_c) {
  const Index n = Q_c.rows();
  MatrixXd Q_d = MatrixXd::Zero(n, n);
  MatrixXd Q_d_g;
  for (const NoisePlan& plan : step.plans) {
    const MatrixXd Q_c_g = Q_c(plan.states, plan.states);
    if (plan.pade) {
      Q_d_g = step_noise_pade(plan, Q_c_g, step.dt_s);
    } else {
      Q_d_g = replay_noise_series(plan.F, Q_c_g, step.dt_s, plan.active);
    }
    Q_d(plan.states, plan.states) = Q_d_g;
  }
  for (std::size_t i = 0; i < step.single.size(); ++i) {
    const int s = step.single[i];
    Q_d(s, s) = Q_c(s, s) * step.q_factor_s(static_cast<Index>(i));
  }
  return Q_d;
}

namespace {
/// The states of a group that a noise's series can reach: the group rows where Q_c (over
/// `states`) is nonzero, closed under F's couplings (l → i wherever F_il ≠ 0). Every term of
/// the series, T_{k+1} = Δt/(k+2)·(F T_k + T_k Fᵀ), lies on these rows and columns (ascending,
/// local to the group).
std::vector<int> noise_reach(const SparseRows& down, const MatrixXd& Q,
                             const std::vector<int>& states) {
  const Index m = static_cast<Index>(states.size());
  std::vector<char> in(at(m), 0);
  std::vector<int> stack;
  for (Index j = 0; j < m; ++j) {
    const double* q = Q.col(states[at(j)]).data();
    for (Index i = 0; i < m; ++i) {
      if (q[states[at(i)]] != 0.0) {
        in[at(j)] = 1;
        stack.push_back(static_cast<int>(j));
        break;
      }
    }
  }
  mark_downstream(down, in, stack);
  std::vector<int> reach;
  for (Index i = 0; i < m; ++i) {
    if (in[at(i)] != 0) reach.push_back(static_cast<int>(i));
  }
  return reach;
}

/// replay_noise_series() of a noise over the group rows `reach` only (noise_reach()): F and the
/// rows summed at each term restricted to them. The terms left out multiply exact zeros, so the
/// entries computed get the same bits; the others are zero. @return Q_d over `reach`.
MatrixXd replay_noise_series_on(const NoisePlan& plan, const std::vector<int>& reach,
                                const MatrixXd& Q, double dt_s) {
  const Index m = static_cast<Index>(plan.states.size());
  std::vector<int> pos(at(m), -1);
  for (std::size_t a = 0; a < reach.size(); ++a) pos[at(reach[a])] = static_cast<int>(a);
  std::vector<Entry> F_entries;
  for (const int i : reach) {
    for (int k = plan.F.start[static_cast<std::size_t>(i)];
         k < plan.F.start[static_cast<std::size_t>(i) + 1]; ++k) {
      const int l = pos[static_cast<std::size_t>(plan.F.col[static_cast<std::size_t>(k)])];
      if (l >= 0) {
        F_entries.push_back(
            {pos[static_cast<std::size_t>(i)], l, plan.F.value[static_cast<std::size_t>(k)]});
      }
    }
  }
  std::vector<std::vector<int>> active(plan.active.size());
  for (std::size_t t = 0; t < plan.active.size(); ++t) {
    for (const int i : plan.active[t]) {
      if (pos[static_cast<std::size_t>(i)] >= 0)
        active[t].push_back(pos[static_cast<std::size_t>(i)]);
    }
  }
  std::vector<int> states(reach.size());
  for (std::size_t a = 0; a < reach.size(); ++a) states[a] = plan.states[at(reach[a])];
  const Index r = static_cast<Index>(reach.size());
  return replay_noise_series(rows_of(r, F_entries), Q(states, states), dt_s, active);
}
}  // namespace

void add_step_noise(const StructuredStep& step, const std::vector<const Eigen::MatrixXd*>& Q_c,
                    const std::vector<Eigen::MatrixXd*>& C) {
  const Index k = static_cast<Index>(Q_c.size());
  if (k == 0) return;
  for (const NoisePlan& plan : step.plans) {
    const Index m = static_cast<Index>(plan.states.size());
    if (plan.pade) {
      for (Index g = 0; g < k; ++g) {
        const MatrixXd Q =
            step_noise_pade(plan, (*Q_c[at(g)])(plan.states, plan.states), step.dt_s);
        (*C[at(g)])(plan.states, plan.states) += Q;
      }
      continue;
    }
    // A noise whose series reaches only part of the group (noise_reach()) is replayed there
    // alone; a noise that is zero on the group is left out (its series is zero, exactly); the
    // others' terms are stacked.
    const SparseRows down = downstream_of(plan.F, m);
    std::vector<Index> in;
    for (Index g = 0; g < k; ++g) {
      const std::vector<int> reach = noise_reach(down, *Q_c[at(g)], plan.states);
      if (reach.empty()) continue;
      if (static_cast<Index>(reach.size()) == m) {
        in.push_back(g);
        continue;
      }
      const MatrixXd Q_d = replay_noise_series_on(plan, reach, *Q_c[at(g)], step.dt_s);
      MatrixXd& Cg = *C[at(g)];
      for (std::size_t b = 0; b < reach.size(); ++b) {
        const double* q = Q_d.col(static_cast<Index>(b)).data();
        double* c = Cg.col(plan.states[at(reach[b])]).data();
        for (std::size_t a = 0; a < reach.size(); ++a) c[plan.states[at(reach[a])]] += q[a];
      }
    }
    if (in.empty()) continue;
    const Index kin = static_cast<Index>(in.size());
    MatrixXd T(kin * m, m);
    for (Index b = 0; b < kin; ++b) {
      const MatrixXd& Q = *Q_c[at(in[at(b)])];
      for (Index j = 0; j < m; ++j) {
        const double* q = Q.col(plan.states[at(j)]).data();
        double* t = T.col(j).data() + b * m;
        for (Index i = 0; i < m; ++i) t[i] = q[plan.states[at(i)]] * step.dt_s;
      }
    }
    const MatrixXd Q_d =
        replay_noise_series_stacked(plan.F, std::move(T), kin, step.dt_s, plan.active);
    for (Index b = 0; b < kin; ++b) {
      MatrixXd& Cg = *C[at(in[at(b)])];
      for (Index j = 0; j < m; ++j) {
        const double* q = Q_d.col(j).data() + b * m;
        double* c = Cg.col(plan.states[at(j)]).data();
        for (Index i = 0; i < m; ++i) c[plan.states[at(i)]] += q[i];
      }
    }
  }
  for (Index g = 0; g < k; ++g) {
    for (std::size_t i = 0; i < step.single.size(); ++i) {
      const int s = step.single[i];
      (*C[at(g)])(s, s) += (*Q_c[at(g)])(s, s) * step.q_factor_s(static_cast<Index>(i));
    }
  }
}

namespace {
/// W = X(:, coupled) Φ_cᵀ (rows of X × coupled), Φ_c by its nonzeros (Phi_c_rows); c_col is
/// work space.
void times_phi_c_transpose(const StructuredStep& step, const MatrixXd& X, MatrixXd& W,
                           std::vector<int>& c_col) {
  const std::vector<int>& c = step.coupled;
  const Index rows = X.rows();
  const Index nc = static_cast<Index>(c.size());
  const SparseRows& Phi = step.Phi_c_rows;
  // Φ_c's column indices as columns of X.
  c_col.resize(Phi.col.size());
  for (std::size_t k = 0; k < c_col.size(); ++k) {
    c_col[k] = c[static_cast<std::size_t>(Phi.col[k])];
  }
  W.resize(rows, nc);
  for (Index i = 0; i < nc; ++i) {
    const int k0 = Phi.start[at(i)];
    const int m = Phi.start[at(i) + 1] - k0;
    if (m == 0) {
      W.col(i).setZero();
    } else {
      combine_columns(X.data(), rows, c_col.data() + k0, Phi.value.data() + k0, m, 1.0, 0, rows,
                      W.col(i).data());
    }
  }
}

/// propagate_structured()'s and propagate_factor()'s work space, one per thread.
struct PropagateScratch {
  MatrixXd W, V, C_cc;
  std::vector<int> c_col;
};
}  // namespace

void propagate_structured(const StructuredStep& step, Eigen::MatrixXd& C) {
  const std::vector<int>& c = step.coupled;
  const std::vector<int>& s = step.single;
  const Index nc = static_cast<Index>(c.size());
  const Index ns = static_cast<Index>(s.size());
  const SparseRows& Phi = step.Phi_c_rows;
  thread_local PropagateScratch ws;
  // W = C(:, c) Φ_cᵀ: rows c are C_cc Φ_cᵀ, rows s are C_sc Φ_cᵀ = (Φ_c C_cs)ᵀ.
  MatrixXd& W = ws.W;
  times_phi_c_transpose(step, C, W, ws.c_col);
  // Φ_c C_cc Φ_cᵀ = V Φ_cᵀ with V = Φ_c C_cc = (C_cc Φ_cᵀ)ᵀ (C_cc symmetric); the lower
  // triangle only (column i from row i), mirrored: exactly symmetric.
  MatrixXd& V = ws.V;
  V.resize(nc, nc);
  for (Index j = 0; j < nc; ++j) {
    for (Index i = 0; i < nc; ++i) V(i, j) = W(c[at(j)], i);
  }
  MatrixXd& C_cc = ws.C_cc;
  C_cc.resize(nc, nc);
  for (Index i = 0; i < nc; ++i) {
    const int k0 = Phi.start[at(i)];
    const int m = Phi.start[at(i) + 1] - k0;
    if (m == 0) {
      C_cc.col(i).tail(nc - i).setZero();
    } else {
      combine_columns(V.data(), nc, Phi.col.data() + k0, Phi.value.data() + k0, m, 1.0, i, nc,
                      C_cc.col(i).data());
    }
  }
  C_cc.triangularView<Eigen::Lower>() += step.Q_d_c;
  // Write back: C_cc, C_sc = diag(φ) (Φ_c C_cs)ᵀ, C_ss = diag(φ) C_ss diag(φ) (lower, mirrored).
  for (Index j = 0; j < nc; ++j) {
    for (Index i = j; i < nc; ++i) {
      const double x = C_cc(i, j);
      C(c[at(i)], c[at(j)]) = x;
      C(c[at(j)], c[at(i)]) = x;
    }
  }
  for (Index j = 0; j < nc; ++j) {
    for (Index i = 0; i < ns; ++i) {
      const double x = step.phi_s(i) * W(s[at(i)], j);
      C(s[at(i)], c[at(j)]) = x;
      C(c[at(j)], s[at(i)]) = x;
    }
  }
  for (Index j = 0; j < ns; ++j) {
    for (Index i = j; i < ns; ++i) {
      double x = step.phi_s(i) * C(s[at(i)], s[at(j)]) * step.phi_s(j);
      if (i == j) x += step.q_d_s(i);
      C(s[at(i)], s[at(j)]) = x;
      C(s[at(j)], s[at(i)]) = x;
    }
  }
}

void propagate_factor(const StructuredStep& step, Eigen::MatrixXd& U) {
  if (U.rows() == 0) return;
  const std::vector<int>& c = step.coupled;
  const std::vector<int>& s = step.single;
  // The new coupled columns from the old ones, then written back.
  thread_local PropagateScratch ws;
  MatrixXd& W = ws.W;
  times_phi_c_transpose(step, U, W, ws.c_col);
  for (Index i = 0; i < static_cast<Index>(c.size()); ++i) U.col(c[at(i)]) = W.col(i);
  for (std::size_t i = 0; i < s.size(); ++i) U.col(s[i]) *= step.phi_s(static_cast<Index>(i));
}

}  // namespace lincov_mc::core
