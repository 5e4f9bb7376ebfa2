#pragma once

/// @file
/// Exact (order-independent) summation of doubles, for the sample mean of the flight computer's
/// P̂: its per-sample values are not kept (n̂² numbers per key time per sample would dominate a
/// shard's output), so its sum must come out the same to the bit for any thread count and any
/// split into shards. The sum is carried exactly as Shewchuk's non-overlapping partials
/// (Shewchuk 1997, "Adaptive precision floating-point arithmetic"; the algorithm of Python's
/// math.fsum) and rounded once, correctly, by value(): the result depends on the multiset of
/// addends only, never on their order. Requires IEEE double arithmetic without FMA contraction or
/// fast-math (the project builds with -ffp-contract=off).

#include <Eigen/Core>
#include <boost/container/small_vector.hpp>
#include <vector>

namespace lincov_mc::montecarlo {

/// An exact running sum of doubles.
class ExactSum {
 public:
  /// Adds x exactly (non-finite addends are summed apart and make value() non-finite).
  void add(double x);
  /// Adds another exact sum exactly.
  void add(const ExactSum& other);
  /// Back to zero, keeping the storage (a thread's part of a run, reused after each block).
  void clear() {
    partials_.clear();
    special_ = 0.0;
  }
  /// The exact sum rounded to the nearest double (ties to even).
  double value() const;
  /// A canonical representation of the exact value: t₀ = value(), t₁ = the rounded remainder,
  /// ... until the remainder is zero. Equal exact sums give equal terms (what the JSON stores).
  std::vector<double> canonical_terms() const;
  /// The sum of the given terms (exact).
  static ExactSum from_terms(const std::vector<double>& terms);
  /// The plain sum of the non-finite addends (0 if there are none).
  double special() const { return special_; }
  /// A sum from non-overlapping partials and a sum of non-finite addends (a checkpoint's):
  /// the partials are added exactly, so any list of doubles gives a valid sum.
  static ExactSum from_raw(std::vector<double> partials, double special);

 private:
  /// Non-overlapping, increasing magnitude; a run's sums hold a few, inline (a run keeps one sum
  /// per moment and P̂ element per key time: growing each on the heap took 4 % of a short run).
  boost::container::small_vector<double, 4> partials_;
  double special_ = 0.0;  ///< plain sum of non-finite addends
};

/// An exact running sum of equally sized matrices, element by element.
class ExactSumMatrix {
 public:
  ExactSumMatrix() = default;
  ExactSumMatrix(Eigen::Index rows, Eigen::Index cols)
      : rows_(rows), cols_(cols), sums_(static_cast<std::size_t>(rows * cols)) {}

  Eigen::Index rows() const { return rows_; }
  Eigen::Index cols() const { return cols_; }
  /// Adds m exactly. @throws std::invalid_argument on a size mismatch.
  void add(const Eigen::MatrixXd& m);
  /// Adds another exact sum. @throws std::invalid_argument on a size mismatch.
  void add(const ExactSumMatrix& other);
  /// Every element back to zero, keeping the storage.
  void clear() {
    for (ExactSum& s : sums_) s.clear();
  }
  /// The correctly rounded sum of every element.
  Eigen::MatrixXd value() const;
  /// Element (i, j)'s exact sum (column-major index i + j·rows in `element(k)`).
  const ExactSum& element(Eigen::Index k) const { return sums_[static_cast<std::size_t>(k)]; }
  ExactSum& element(Eigen::Index k) { return sums_[static_cast<std::size_t>(k)]; }

 private:
  Eigen::Index rows_ = 0;
  Eigen::Index cols_ = 0;
  std::vector<ExactSum> sums_;
};

}  // namespace lincov_mc::montecarlo
