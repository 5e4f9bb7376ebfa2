#pragma once

/// @file
/// The Monte Carlo engine (DESIGN.md "Monte Carlo"; paper Eq. 1): N nonlinear closed-loop runs of
/// any core::ClosedLoopSystem, in parallel with oneTBB, reproducible to the bit for any thread
/// count, split into shards that merge exactly.
///
/// Reference: the system flown once by core::fly() with draws == nullptr from
/// reference_initial_state(), recording x̄, m(x̄) and report_truth(x̄) at every key time and grid
/// point and the reference Δv of every maneuver.
///
/// Sample i: draws from SampleDraws(seed, i) (random_streams.hpp);
///   δx₀ = L_D z,  z = normal(kStreamInitialDispersion, n),   L_D L_Dᵀ = D₀,
///   δe₀ = L_P e,  e = normal(kStreamInitialKnowledge, n̂),    L_P L_Pᵀ = P₀,
///   x₀ = x̄₀ ⊕ δx₀,  x̂₀ = m(x₀) ⊕ δe₀,  P̂₀ = the reference P̂₀,
/// then core::fly() with the draws. At each key time it records (DESIGN.md "The error maps")
///   δx = x ⊖ x̄,  δx̂ = x̂ ⊖ m(x̄),  δe = x̂ ⊖ m(x),
/// the report dispersions δr = r(x) ⊖ r(x̄), δr̂ = r̂(x̂) ⊖ r(x̄), δr_e = r̂(x̂) ⊖ r(x) (report layout
/// ⊖, r = report_truth, r̂ = report_nav), and P̂ and R̂ P̂ R̂ᵀ (R̂ = report_jacobians(s).R_hat_xhat at
/// the sample's own state) into exact sums; at each maneuver δΔv = Δv − Δv̄ (commanded and applied);
/// at each grid point the three report dispersions and R̂ P̂ R̂ᵀ.
///
/// Statistics (reduce_statistics()): for every recorded quantity the sample mean
/// m = (1/N) Σᵢ vᵢ and covariance S = 1/(N−1) Σᵢ (vᵢ − m)(vᵢ − m)ᵀ, both summed in SAMPLE ORDER
/// (i ascending), so the bits do not depend on threads or shards; mean P̂ = (exact Σ P̂ᵢ) / N.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lincov_mc/core/closed_loop_system.hpp"
#include "lincov_mc/core/engine_results.hpp"
#include "lincov_mc/montecarlo/exact_sum.hpp"

namespace lincov_mc::montecarlo {

/// How to run a Monte Carlo campaign or one shard of it.
struct MonteCarloOptions {
  std::uint64_t seed = 1;  ///< master seed (the Philox key's first word)
  long first_sample = 0;   ///< shard [first_sample, end_sample)
  long end_sample = 100;
  int threads = 1;  ///< worker threads; ≤ 0: all cores (oneTBB's default)
  /// Keep the per-sample values in the result (needed for merge, scatter plots and JSON
  /// per_sample); statistics are computed either way.
  bool keep_samples = true;
  bool progress = false;  ///< progress lines on stderr, at most one per second
  /// Test hook: makes the random draws of one sample. Empty (the default):
  /// SampleDraws(seed, sample). Used to inject faults (e.g. a dropped dispersion) in tests.
  std::function<std::unique_ptr<core::RandomDraws>(std::uint64_t seed, long sample)> draws_factory;
};

/// One sample's values at one key time (error coordinates of the layouts).
struct KeyTimeSample {
  Eigen::VectorXd dx;                                 ///< δx = x ⊖ x̄, n
  Eigen::VectorXd dx_hat;                             ///< δx̂ = x̂ ⊖ m(x̄), n̂
  Eigen::VectorXd de;                                 ///< δe = x̂ ⊖ m(x), n̂
  Eigen::VectorXd report_dx;                          ///< r(x) ⊖ r(x̄), n_r
  Eigen::VectorXd report_dx_hat;                      ///< r̂(x̂) ⊖ r(x̄), n_r
  Eigen::VectorXd report_de;                          ///< r̂(x̂) ⊖ r(x), n_r
  bool operator==(const KeyTimeSample& other) const;  ///< exact (bitwise) equality, sizes included
};

/// One sample's Δv dispersions at one maneuver (system's Δv frame).
struct ManeuverSample {
  Eigen::VectorXd dv_commanded;                        ///< Δv_com − Δv̄_com
  Eigen::VectorXd dv_applied;                          ///< Δv_app − Δv̄_app
  bool operator==(const ManeuverSample& other) const;  ///< exact (bitwise) equality, sizes included
};

/// One sample's report dispersions at one output-grid point.
struct GridSample {
  Eigen::VectorXd report_dx;
  Eigen::VectorXd report_dx_hat;
  Eigen::VectorXd report_de;
  bool operator==(const GridSample& other) const;  ///< exact (bitwise) equality, sizes included
};

/// Everything kept of one sample.
struct SampleRecord {
  long index = 0;
  Eigen::VectorXd dx0;                    ///< applied initial dispersion x₀ ⊖ x̄₀
  Eigen::VectorXd de0;                    ///< applied initial knowledge error x̂₀ ⊖ m(x₀)
  std::vector<KeyTimeSample> key_times;   ///< per key-time occurrence, in timeline order
  std::vector<ManeuverSample> maneuvers;  ///< per maneuver occurrence, in timeline order
  std::vector<GridSample> grid;           ///< per output-grid point
  Eigen::VectorXd counters;  ///< the system's counters at the end of the flight (counter_names)
  bool operator==(const SampleRecord& other) const;  ///< exact (bitwise) equality, sizes included
};

/// Exact sums of the flight computer's covariances over the samples (exact_sum.hpp).
struct CovarianceSums {
  std::vector<ExactSumMatrix> key_P_hat;          ///< Σ P̂ per key time, n̂×n̂
  std::vector<ExactSumMatrix> key_report_P_hat;   ///< Σ R̂P̂R̂ᵀ per key time, n_r×n_r
  std::vector<ExactSumMatrix> grid_report_P_hat;  ///< Σ R̂P̂R̂ᵀ per grid point
  /// Adds another set of sums of the same shape. @throws std::invalid_argument otherwise.
  void add(const CovarianceSums& other);
};

/// Family-wise confidence of the draw check: all rows of δx₀ and δe₀ together.
inline constexpr double kDrawCheckConfidence = 0.9973;

/// One row of the check of what was drawn: a diagonal element of the sample covariance of the
/// applied δx₀ (or δe₀) against D₀ (or P₀). With N samples about the sample mean,
/// (N−1)s²/σ² ~ χ²(N−1), so s/σ lies in [√(χ²_{a}/(N−1)), √(χ²_{1−a}/(N−1))] with probability
/// 1 − 2a (boost::math::chi_squared); a = 0.00135/m (Bonferroni over the m rows of the family)
/// makes a correct draw pass every row with probability ≥ 99.73 %. (With a per-row 99.73 %, the
/// 126 rows of Example A false-alarmed in about 29 % of runs.) A dispersion silently not applied
/// gives s ≈ 0.
struct DrawCheckRow {
  std::string quantity;         ///< "initial_dispersion" (δx₀ vs D₀) or "initial_knowledge"
  std::string block;            ///< layout block name
  int component = 0;            ///< component within the block
  double expected_sigma = 0.0;  ///< √(D₀)ᵢᵢ
  double sample_sigma = 0.0;    ///< √Sᵢᵢ
  double ratio_low = 0.0;       ///< interval of s/σ (family-wise 99.73 %)
  double ratio_high = 0.0;
  bool inside = false;  ///< s/σ in the interval (σ = 0: s = 0 up to rounding)
  bool operator==(const DrawCheckRow&) const = default;
};

/// One of the system's event counters over the samples (core::ClosedLoopSystem::counter_names),
/// e.g. the measurements the residual gate rejected — events LinCov does not model.
struct CounterSummary {
  std::string name;
  double total = 0.0;         ///< summed over the samples
  long samples_with_any = 0;  ///< samples in which it is > 0
  double max = 0.0;           ///< the largest in one sample
  bool operator==(const CounterSummary&) const = default;
};

/// A named error-state block (what the JSON output names blocks by).
struct BlockInfo {
  std::string name;
  int error_offset = 0;
  int error_size = 0;
  bool operator==(const BlockInfo&) const = default;
};

/// The events of the reference flight and its Δv.
struct ReferenceEvents {
  std::vector<std::string> key_names;  ///< per key-time occurrence
  std::vector<double> key_t_s;
  std::vector<std::string> maneuver_names;  ///< per maneuver occurrence
  std::vector<double> maneuver_t_s;
  std::vector<Eigen::VectorXd> dv_commanded;  ///< reference Δv per maneuver occurrence
  std::vector<Eigen::VectorXd> dv_applied;
  std::vector<double> grid_t_s;
  bool operator==(
      const ReferenceEvents& other) const;  ///< exact (bitwise) equality, sizes included
};

/// A Monte Carlo run or shard: what was run, the per-sample values, and the statistics.
struct MonteCarloRun {
  std::string system;
  std::uint64_t seed = 0;
  long first_sample = 0;
  long end_sample = 0;
  int threads = 1;        ///< threads used (not part of the result)
  double timing_s = 0.0;  ///< wall time (not part of the result)
  std::vector<BlockInfo> truth_blocks;
  std::vector<BlockInfo> nav_blocks;
  std::vector<BlockInfo> report_blocks;
  std::vector<std::string> dv_labels;
  Eigen::MatrixXd initial_dispersion_covariance;  ///< D₀ as the system states it
  Eigen::MatrixXd initial_knowledge_covariance;   ///< P₀ as the system states it
  ReferenceEvents reference;
  std::vector<SampleRecord> samples;  ///< sorted by index; empty unless keep_samples
  CovarianceSums sums;
  core::EngineResults results;  ///< engine "montecarlo"
  std::vector<DrawCheckRow> draw_check;
  std::vector<std::string> counter_names;  ///< the system's counters (counter_names())
  std::vector<CounterSummary> counters;    ///< per counter, from the samples (reduce_statistics)

  long sample_count() const { return end_sample - first_sample; }
  /// Every row of draw_check inside its interval.
  bool draws_consistent() const;
};

/// Runs samples [first_sample, end_sample) of `system` (see the file comment).
/// @throws std::invalid_argument on an empty or negative range, or initial covariances of the
///   wrong size or not positive semi-definite; std::runtime_error if a sample's flight does not
///   visit the reference's key times, maneuvers and grid points.
MonteCarloRun run_monte_carlo(const core::ClosedLoopSystem& system,
                              const MonteCarloOptions& options);

/// Merges shards of one campaign: sorted by first sample, they must have the same system, seed,
/// layouts, initial covariances and reference, keep their per-sample values, and be disjoint and
/// contiguous. The statistics are recomputed in sample order, so they equal the whole run's to
/// the bit. threads is the first shard's; timing_s the sum.
/// @throws std::invalid_argument naming the first mismatch, gap or overlap.
MonteCarloRun merge_monte_carlo(std::vector<MonteCarloRun> shards);

/// Recomputes run.results and run.draw_check from run.samples and run.sums (sample order).
/// @throws std::invalid_argument if run.samples does not hold every sample of the range.
void reduce_statistics(MonteCarloRun& run);

/// The check of what was drawn for one quantity (see DrawCheckRow); `family_size` rows share the
/// 99.73 % (0: this quantity's own rows).
std::vector<DrawCheckRow> check_draws(const std::string& quantity,
                                      const std::vector<BlockInfo>& blocks,
                                      const Eigen::MatrixXd& expected_cov,
                                      const Eigen::MatrixXd& sample_cov, long samples,
                                      int family_size = 0);

}  // namespace lincov_mc::montecarlo
