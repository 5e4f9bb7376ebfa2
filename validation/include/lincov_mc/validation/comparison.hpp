#pragma once

/// @file
/// LinCov vs Monte Carlo comparison (docs/validation.md).
///
/// compare() takes what both engines report (core::EngineResults) and compares, at every key
/// time and for every selected block, the LinCov σ of each component with the Monte Carlo sample
/// σ, the correlations inside each block, the whole block (likelihood ratio) and the sample
/// means, each against its sampling distribution for N samples. The verdict is family-wise:
/// Bonferroni at α = 1 % over the m compared rows, so a correct LinCov passes with probability
/// ≥ 99 % (docs/validation.md, "The family-wise rule").

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "lincov_mc/core/engine_results.hpp"
#include "lincov_mc/core/state_layout.hpp"
#include "lincov_mc/core/statistic.hpp"
#include "lincov_mc/lincov/validity.hpp"
#include "lincov_mc/validation/statistics.hpp"

namespace lincov_mc::core {
class ClosedLoopSystem;
}

namespace lincov_mc::validation {

/// The verdict of a comparison (family-wise over its rows; docs/validation.md).
enum class Verdict { kAgree, kDisagree };

/// "agree", "disagree".
constexpr std::string_view to_string(Verdict v) {
  return v == Verdict::kAgree ? "agree" : "disagree";
}

NLOHMANN_JSON_SERIALIZE_ENUM(Verdict,
                             {{Verdict::kAgree, "agree"}, {Verdict::kDisagree, "disagree"}})
inline std::ostream& operator<<(std::ostream& out, Verdict v) { return out << to_string(v); }

/// kAgree iff `agree`.
constexpr Verdict verdict_of(bool agree) { return agree ? Verdict::kAgree : Verdict::kDisagree; }

/// The verdict named `name` (to_string()'s names), or none.
constexpr std::optional<Verdict> verdict_from_string(std::string_view name) {
  if (name == "agree") return Verdict::kAgree;
  if (name == "disagree") return Verdict::kDisagree;
  return std::nullopt;
}

/// One block of one matrix to compare.
struct BlockSelection {
  core::Statistic matrix = core::Statistic::kDTrue;  ///< D_true, D_nav or P_true (P̂ and Δv
                                                     ///< are no sample covariance of a block)
  std::string block;  ///< block name in the report layout (or the state layout)
  /// kReport: report_* matrices and report layout; kState: the state matrices with the truth
  /// layout (D_true) or nav layout (others); the row's block is then written "state:<name>".
  core::Space space = core::Space::kReport;
};

/// What to compare and the setup it is reported with.
struct ComparisonSetup {
  core::StateLayout truth_layout;      ///< layout of D_true (state space)
  core::StateLayout nav_layout;        ///< layout of D_nav, P_true, P̂ (state space)
  core::StateLayout report_layout;     ///< layout of the report_* matrices
  std::vector<std::string> dv_labels;  ///< Δv component labels (indices if empty)
  int samples = 0;                     ///< N, the Monte Carlo sample count (≥ 4)
  std::uint64_t seed = 0;
  std::string scenario;
  double lincov_time_s = 0.0;      ///< wall time of the LinCov run (EngineResults has none)
  double montecarlo_time_s = 0.0;  ///< wall time of the Monte Carlo run
  /// Blocks to compare; empty: every report block of D_true, D_nav and P_true.
  std::vector<BlockSelection> blocks;
  /// Key times to compare, by name; empty: every key time of the LinCov results.
  std::vector<std::string> key_times;
  bool compare_dv_applied = true;    ///< every maneuver's applied Δv components
  bool compare_dv_commanded = true;  ///< every maneuver's commanded Δv components
  double family_alpha = 0.01;        ///< family-wise α of each verdict (Bonferroni)
  /// A component is excluded when its LinCov σ is 0, not finite, or ≤ zero_sigma_rel × the (over
  /// all key times) largest LinCov σ of its block (a component that is exactly zero by
  /// construction). 1e-6: LinCov's rounding residue of a block the dynamics null exactly (a
  /// velocity nulled by a burn) is ~1e-7 of the block's scale over the key times.
  double zero_sigma_rel = 1e-6;
};

/// The setup of a system: its three layouts and Δv labels, default selections.
ComparisonSetup make_setup(const core::ClosedLoopSystem& system, int samples, std::uint64_t seed,
                           std::string scenario);

/// One compared σ.
struct ComparisonRow {
  std::string key_time;  ///< key-time name, or the maneuver name for Δv rows
  double t_s = 0.0;      ///< [s]
  core::Statistic matrix = core::Statistic::kDTrue;  ///< D_true, D_nav, P_true or Δv
  std::string block;  ///< block name; "applied" / "commanded" for Δv rows
  int component = 0;  ///< index inside the block
  std::string label;  ///< Δv label for Δv rows; empty for block rows (the index is the name)
  double lincov_sigma = 0.0;
  double mc_sigma = 0.0;
  double ratio = 0.0;      ///< mc_sigma / lincov_sigma
  Interval interval_95;    ///< 95 % interval of the ratio (χ², N − 1 dof)
  Interval interval_997;   ///< 99.73 % interval
  bool inside = false;     ///< inside the family-wise interval (false if excluded)
  bool inside_95 = false;  ///< inside interval_95
  std::string excluded;    ///< empty if compared; else why it is left out
  /// Empty, or the earlier row this one measures again (counted once in the 95 % share): the same
  /// σ at a key time of the same instant (a burn that leaves position unchanged), or a D_nav
  /// component whose LinCov correlation with the D_true one is ≥ 0.99 (the navigation error is
  /// small against the dispersion, so both sample variances are nearly the same statistic).
  std::string same_as;
  /// annotate_validity(): the largest LinCov validity index at or before t_s (−1: not computed)
  /// and the event it is from ("optical_camera at 480 s").
  double validity_index = -1.0;
  std::string validity_event;
  /// annotate_second_order(): the σ ratio LinCov's second-order terms predict for this row,
  /// √((C + ΔC)_ii / C_ii) (LinCovResults::second_order; −1: not computed), and whether it lies
  /// outside the family-wise interval the row is judged by (the row is *predicted outside*).
  double predicted_ratio = -1.0;
  bool predicted_outside = false;
};

/// Sample-mean check of one component: |mean_mc − mean_lincov| < z·σ_lincov/√N.
struct MeanCheck {
  int component = 0;
  double lincov_mean = 0.0;
  double mc_mean = 0.0;
  double lincov_sigma = 0.0;  ///< σ of the hypothesis (the LinCov σ of the component)
  double bound = 0.0;         ///< z·σ_lincov/√N at the family-wise level of the mean checks
  bool inside = false;
  std::string excluded;
};

/// Whole-block test of one block at one key time (and the block's mean checks).
struct BlockTest {
  std::string key_time;
  double t_s = 0.0;
  core::Statistic matrix = core::Statistic::kDTrue;
  std::string block;
  std::vector<int> components;  ///< the components tested (those not excluded)
  LikelihoodRatioResult lr;     ///< covariance_likelihood_ratio()
  bool inside = false;          ///< p_value ≥ α/m_blocks
  std::string excluded;
  std::vector<MeanCheck> means;
};

/// Correlation of one off-diagonal pair inside a block.
struct CorrelationCheck {
  std::string key_time;
  double t_s = 0.0;
  core::Statistic matrix = core::Statistic::kDTrue;
  std::string block;
  int i = 0;
  int j = 0;
  double lincov_rho = 0.0;
  double mc_rho = 0.0;
  double z = 0.0;      ///< fisher_z_statistic(mc_rho, lincov_rho, N)
  double bound = 0.0;  ///< two-sided z at the family-wise level (compare |z| with it)
  bool inside = false;
  std::string excluded;
};

/// The whole comparison.
struct Comparison {
  std::string scenario;
  int samples = 0;
  std::uint64_t seed = 0;
  double lincov_time_s = 0.0;
  double montecarlo_time_s = 0.0;
  std::vector<std::string> dv_labels;

  // Rows (the verdict).
  std::vector<ComparisonRow> rows;
  double family_alpha = 0.01;
  int rows_compared = 0;        ///< m, rows not excluded
  double row_confidence = 0.0;  ///< 1 − α/m
  Interval family_interval;     ///< interval of the ratio at row_confidence
  int rows_outside_family = 0;
  /// The 95 % share, over the m_d distinct compared rows (same_as empty): a row that repeats an
  /// earlier one would count one chance event twice and break the binomial's independence.
  int rows_distinct = 0;             ///< m_d
  int outside_95 = 0;                ///< distinct rows outside their 95 % interval
  double expected_outside_95 = 0.0;  ///< 0.05·m_d
  double binomial_p = 1.0;           ///< P(X ≥ outside_95), X ~ Binomial(m_d, 0.05)
  bool rows_agree = false;           ///< m > 0 and every compared row inside

  // Whole blocks and means (stated separately, same family-wise α).
  std::vector<BlockTest> blocks;
  int blocks_compared = 0;
  bool blocks_agree = true;
  int means_compared = 0;
  double mean_z = 0.0;  ///< two-sided z of the mean checks at 1 − α/means_compared
  bool means_agree = true;

  // Correlations (stated separately, same family-wise α).
  std::vector<CorrelationCheck> correlations;
  int correlations_compared = 0;
  double correlation_z = 0.0;
  bool correlations_agree = true;

  /// kAgree iff rows_agree.
  Verdict verdict() const { return verdict_of(rows_agree); }
};

/// Compares LinCov with Monte Carlo results (see the file comment and docs/validation.md).
///
/// Key times are matched by name (their times must agree to 1e-9 relative), maneuvers by name.
/// Rows are σ = √diag of each selected block, at every key time, then Δv applied and commanded
/// of every maneuver. Each compared row passes when mc/lincov is inside the χ²(N − 1) interval at
/// confidence 1 − α/m (Bonferroni over the m compared rows).
/// @throws std::invalid_argument on N < 4, a key time or maneuver missing from the Monte Carlo, a
///   time mismatch, an unknown block or matrix name, or a matrix of the wrong size.
Comparison compare(const core::EngineResults& lincov, const core::EngineResults& mc,
                   const ComparisonSetup& setup);

/// Sets every row's validity_index and validity_event from LinCov's validity events (the
/// largest index at or before the row's time; docs/validity.md). Nothing when `events` is empty.
void annotate_validity(Comparison& comparison, const std::vector<lincov::ValidityEvent>& events);

/// Sets every row's predicted_ratio and predicted_outside from LinCov's second-order covariance
/// `second_order` (LinCovResults::second_order, the same key times and maneuvers as `lincov`):
/// the rows of compare(lincov, lincov + second_order, setup) are the predicted ratios, each judged
/// by `comparison`'s family-wise interval (docs/validity.md "Predicted σ ratio"). Nothing when
/// `second_order` has no key times.
/// @throws std::invalid_argument if `second_order` does not match `lincov`'s key times or
///   maneuvers.
void annotate_second_order(Comparison& comparison, const core::EngineResults& lincov,
                           const core::EngineResults& second_order, const ComparisonSetup& setup);

}  // namespace lincov_mc::validation
