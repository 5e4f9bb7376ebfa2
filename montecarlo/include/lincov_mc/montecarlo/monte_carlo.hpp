#pragma once

/// @file
/// The Monte Carlo engine (docs/montecarlo.md; paper Eq. 1): N nonlinear closed-loop runs of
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
/// then core::fly() with the draws. At each key time it records (the error maps of
/// docs/architecture.md)
///   δx = x ⊖ x̄,  δx̂ = x̂ ⊖ m(x̄),  δe = x̂ ⊖ m(x),
/// the report dispersions δr = r(x) ⊖ r(x̄), δr̂ = r̂(x̂) ⊖ r(x̄), δr_e = r̂(x̂) ⊖ r(x) (report layout
/// ⊖, r = report_truth, r̂ = report_nav), and P̂ and R̂ P̂ R̂ᵀ (R̂ = report_jacobians(s).R_hat_xhat at
/// the sample's own state) into exact sums; at each maneuver δΔv = Δv − Δv̄ (commanded and applied);
/// at each grid point the three report dispersions and R̂ P̂ R̂ᵀ.
///
/// Statistics (reduce_statistics(), run_sums.hpp): every quantity goes, as its sample finishes,
/// into exact running sums Σv and Σvvᵀ (and Σ P̂); m = (1/N) Σv and S = (Σvvᵀ − m Σvᵀ)/(N − 1)
/// are rounded once from them, so the bits do not depend on threads, shards, MPI ranks or an
/// interruption and resume, and no sample is kept to compute them: memory is flat in N.
///
/// Samples run in blocks (MonteCarloOptions::block_samples): the samples of a block in
/// parallel, then, on the calling thread, the block's records in sample order to the
/// RunObserver (the sample store, the checkpoint), which may end the run (a signal).
/// A sample whose flight fails — a non-finite state, an exception from a model — is recorded
/// (SampleFailure) and left out of the statistics; the run goes on (max_failures).
///
/// Filter consistency (consistency.hpp): per sample and key time the NEES of δe against the
/// sample's own P̂ (whole state and per navigation block) goes into exact sums; the NIS comes
/// from the system's "nis_sum.<sensor>"/"nis_dof.<sensor>" counters; samples beyond the
/// divergence threshold are listed and kept in every statistic.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "lincov_mc/core/closed_loop_driver.hpp"
#include "lincov_mc/core/closed_loop_system.hpp"
#include "lincov_mc/core/engine_results.hpp"
#include "lincov_mc/core/provenance.hpp"
#include "lincov_mc/montecarlo/consistency.hpp"
#include "lincov_mc/montecarlo/exact_sum.hpp"
#include "lincov_mc/montecarlo/run_sums.hpp"
#include "lincov_mc/montecarlo/sample_record.hpp"

namespace lincov_mc::montecarlo {

struct MonteCarloCheckpoint;
struct MonteCarloRun;
class RunObserver;

/// How to run a Monte Carlo campaign or one shard of it.
struct MonteCarloOptions {
  std::uint64_t seed = 1;  ///< master seed (the Philox key's first word)
  long first_sample = 0;   ///< shard [first_sample, end_sample)
  long end_sample = 100;
  int threads = 1;        ///< worker threads; ≤ 0: all cores (oneTBB's default)
  bool progress = false;  ///< progress lines on stderr, at most one per second
  /// The records of the first `kept_samples` completed samples stay in MonteCarloRun::samples
  /// (the report's scatter plots and histograms); the others leave memory after their block.
  long kept_samples = 300;
  /// Of the kept samples, the first `kept_grid_samples` keep their grid values (the report's
  /// sample trajectories); the rest keep key times, maneuvers and counters only.
  long kept_grid_samples = 20;
  /// Samples per block; ≤ 0: max(16, 8 × threads). The results do not depend on it.
  long block_samples = 0;
  /// The run stops after the block in which more than this many samples have failed
  /// (MonteCarloRun::complete false); < 0: never.
  long max_failures = -1;
  /// Continue a run from this state (a checkpoint of the same system, seed and range):
  /// samples [first_sample, resume->next_sample) are taken as done.
  const MonteCarloCheckpoint* resume = nullptr;
  /// Told of every block, in sample order; may stop the run. nullptr: none.
  RunObserver* observer = nullptr;
  /// Diagnostic hook (replay): an observer of one sample's flight, called beside the Monte
  /// Carlo's own at every step and event. Empty: none.
  std::function<std::unique_ptr<core::FlightObserver>(long sample)> sample_observer;
  /// Test hook: makes the random draws of one sample. Empty (the default):
  /// SampleDraws(seed, sample). Used to inject faults (e.g. a dropped dispersion) in tests.
  std::function<std::unique_ptr<core::RandomDraws>(std::uint64_t seed, long sample)> draws_factory;
};

/// The state of a run between blocks: everything needed to continue it.
struct MonteCarloCheckpoint {
  long next_sample = 0;            ///< samples [first_sample, next_sample) are done
  RunSums sums;                    ///< over the completed samples of those, and the failures
  std::vector<SampleRecord> kept;  ///< the kept records so far (MonteCarloOptions::kept_samples)
};

/// Told of the progress of a run, on the thread that called run_monte_carlo().
class RunObserver {
 public:
  virtual ~RunObserver() = default;
  /// Once the reference is flown, before any sample: the run's skeleton (layouts, reference
  /// events, no statistics).
  virtual void on_start(const MonteCarloRun& /*run*/) {}
  /// Then the state the run starts from (zero sums, or the resumed checkpoint).
  virtual void at_start_state(const MonteCarloCheckpoint& /*state*/) {}
  /// After each block: `block` holds its completed samples' records in index order (grid
  /// included), `state` the run so far (next_sample is the block's end).
  virtual void after_block(const std::vector<SampleRecord>& /*block*/,
                           const MonteCarloCheckpoint& /*state*/) {}
  /// Asked after each block: true ends the run there (MonteCarloRun::complete false).
  virtual bool stop_requested() { return false; }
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
using BlockInfo = core::ResultBlock;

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
  core::Provenance provenance;  ///< how the run was made (set by the caller; written to outputs)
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
  /// The kept records (MonteCarloOptions::kept_samples), sorted by index.
  std::vector<SampleRecord> samples;
  RunSums sums;          ///< exact sums over the completed samples; sums.failures: the failed ones
  long next_sample = 0;  ///< samples [first_sample, next_sample) were flown
  bool complete = true;  ///< next_sample == end_sample
  std::string stop_reason;      ///< why an incomplete run stopped
  core::EngineResults results;  ///< engine "montecarlo"
  std::vector<DrawCheckRow> draw_check;
  std::vector<std::string> counter_names;  ///< the system's counters (counter_names())
  std::vector<CounterSummary> counters;    ///< per counter, from the samples (reduce_statistics)
  /// NEES per key time, NIS per sensor, diverged samples (consistency.hpp; reduce_statistics)
  ConsistencySummary consistency;

  /// Samples of the range, flown or not.
  long sample_count() const { return end_sample - first_sample; }
  /// Samples whose statistics were taken (N − F of a complete run).
  long completed_samples() const { return sums.samples; }
  long failed_samples() const { return static_cast<long>(sums.failures.size()); }
  /// Every row of draw_check inside its interval.
  bool draws_consistent() const;
};

/// Runs samples [first_sample, end_sample) of `system` (see the file comment), or what is left
/// of them after options.resume.
/// @throws std::invalid_argument on an empty or negative range, or initial covariances of the
///   wrong size or not positive semi-definite; std::runtime_error if a sample's flight does not
///   visit the reference's key times, maneuvers and grid points.
MonteCarloRun run_monte_carlo(const core::ClosedLoopSystem& system,
                              const MonteCarloOptions& options);

/// Merges shards of one campaign: sorted by first sample, they must have the same system, seed,
/// layouts, initial covariances and reference, be complete, disjoint and contiguous. Their sums
/// add exactly, so the statistics equal the whole run's to the bit; the kept records are the
/// first `kept_samples` of theirs. threads is the first shard's; timing_s the sum.
/// @throws std::invalid_argument naming the first mismatch, gap or overlap.
MonteCarloRun merge_monte_carlo(std::vector<MonteCarloRun> shards, long kept_samples = 300);

/// Adds `shard` to `merged` (merge_monte_carlo() one shard at a time, so a merge holds one
/// shard in memory): the same checks against `merged`, which must end where `shard` starts.
/// @throws std::invalid_argument naming the first mismatch, gap or overlap.
void merge_into(MonteCarloRun& merged, const MonteCarloRun& shard, long kept_samples = 300);

/// Recomputes run.results, run.counters, run.consistency and run.draw_check from run.sums.
void reduce_statistics(MonteCarloRun& run);

/// The zero sums of `run`'s shape (its layouts, navigation blocks, reference events and
/// counters).
RunSums zero_sums(const MonteCarloRun& run);

/// The check of what was drawn for one quantity (see DrawCheckRow); `family_size` rows share the
/// 99.73 % (0: this quantity's own rows).
std::vector<DrawCheckRow> check_draws(const std::string& quantity,
                                      const std::vector<BlockInfo>& blocks,
                                      const Eigen::MatrixXd& expected_cov,
                                      const Eigen::MatrixXd& sample_cov, long samples,
                                      int family_size = 0);

}  // namespace lincov_mc::montecarlo
