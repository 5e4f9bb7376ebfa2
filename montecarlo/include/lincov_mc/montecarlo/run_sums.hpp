#pragma once

/// @file
/// Streaming statistics of a Monte Carlo run (docs/montecarlo.md, "Statistics"): for every
/// recorded quantity v the exact sums Σv and Σvvᵀ over the completed samples, so a run keeps no
/// samples to compute its statistics, memory is flat in N, and shards, threads, MPI ranks and
/// resumed runs combine by adding sums. Each product vᵢvⱼ is rounded once (the same bits in any
/// process); the sums are exact (exact_sum.hpp), so the result depends only on which samples
/// were added, never on the order. From the sums, with N samples,
///
///   m = (Σv)/N,   S = (Σvvᵀ − m (Σv)ᵀ)/(N − 1),
///
/// each element of S rounded once from its exact value (the product m·Σv is taken exactly, by
/// std::fma, so only m's own rounding enters: an error of about ε·|m|²/σ² relative to σ², far
/// below any sampling band for dispersions about the reference).

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "lincov_mc/montecarlo/exact_sum.hpp"
#include "lincov_mc/montecarlo/sample_record.hpp"

namespace lincov_mc::montecarlo {

/// Exact Σv and Σvvᵀ (upper triangle) of vectors of one size.
class MomentSums {
 public:
  MomentSums() = default;
  explicit MomentSums(Eigen::Index dim);
  Eigen::Index dim() const { return dim_; }
  /// Adds v. @throws std::invalid_argument on a size mismatch.
  void add(const Eigen::VectorXd& v);
  /// Adds another set of sums. @throws std::invalid_argument on a size mismatch.
  void add(const MomentSums& other);
  /// Mean and covariance (N − 1) of the `n` vectors added (see the file comment); n < 2 gives a
  /// zero covariance, n = 0 a zero mean.
  void mean_cov(long n, Eigen::VectorXd& mean, Eigen::MatrixXd& cov) const;
  /// Back to zero, keeping the storage.
  void clear();
  void write(BinaryWriter& w) const;
  static MomentSums read(BinaryReader& r);

 private:
  Eigen::Index dim_ = 0;
  std::vector<ExactSum> s1_;  ///< Σvᵢ
  std::vector<ExactSum> s2_;  ///< Σvᵢvⱼ, i ≤ j, row-major upper triangle
};

/// The NEES of one key time over the samples (consistency.hpp): Σε_i exact, Σn_i and the
/// samples beyond the divergence threshold (integers: exact in any order).
struct NeesSums {
  ExactSum nees;
  long dof = 0;
  long beyond_threshold = 0;
};

/// The sums at one key time.
struct KeyTimeSums {
  MomentSums dx, dx_hat, de, report_dx, report_dx_hat, report_de;
  ExactSumMatrix P_hat, report_P_hat;
  NeesSums nees;                      ///< δe against the sample's P̂, whole navigation state
  std::vector<NeesSums> nees_blocks;  ///< per navigation block (RunSums::nav_blocks)
};

/// The sums at one maneuver.
struct ManeuverSums {
  MomentSums commanded, applied;
};

/// The sums at one output-grid point.
struct GridSums {
  MomentSums report_dx, report_dx_hat, report_de;
  ExactSumMatrix report_P_hat;
};

/// One event counter over the samples. Counters may be non-integer (a NIS sum), so the total is
/// an exact sum; samples_with_any and max are exact in any order.
struct CounterSums {
  ExactSum total;
  long samples_with_any = 0;
  double max = 0.0;
};

/// Every sum of a run, over its completed samples, and the failed samples.
struct RunSums {
  long samples = 0;  ///< completed samples added
  MomentSums dx0, de0;
  std::vector<KeyTimeSums> key_times;
  std::vector<ManeuverSums> maneuvers;
  std::vector<GridSums> grid;
  std::vector<CounterSums> counters;
  std::vector<SampleFailure> failures;  ///< sorted by index after add(RunSums) / sort_failures()
  /// Completed samples whose NEES exceeded divergence_threshold() at some key time (indices,
  /// sorted after add(RunSums) / sort_failures()); they stay in every sum.
  std::vector<long> diverged;
  /// The navigation blocks the per-block NEES is taken over: (error offset, error size).
  std::vector<std::pair<Eigen::Index, Eigen::Index>> nav_blocks;

  /// Zero sums of the given shape.
  static RunSums zero(Eigen::Index n, Eigen::Index n_nav, Eigen::Index n_report,
                      std::size_t key_times, const std::vector<Eigen::Index>& dv_sizes,
                      std::size_t grid_points, std::size_t counters,
                      std::vector<std::pair<Eigen::Index, Eigen::Index>> nav_blocks = {});
  /// Adds one completed sample (its covariances included). @throws std::invalid_argument if its
  /// shape is not the sums'.
  void add(const SampleRecord& r);
  /// Adds another run's sums (a shard, a thread's part) and its failures.
  /// @throws std::invalid_argument if the shapes differ.
  void add(const RunSums& other);
  void sort_failures();
  /// Back to zero sums of the same shape and no failures, keeping the storage.
  void clear();
  /// Whether `other` has the shape of these sums (the same key times, sizes, ...).
  bool same_shape(const RunSums& other) const;
  /// Encoding (sums.bin). read() checks the magic and the format version.
  void write(BinaryWriter& w) const;
  static RunSums read(BinaryReader& r);
};

}  // namespace lincov_mc::montecarlo
