#pragma once

/// @file
/// Filter consistency of a Monte Carlo run (docs/montecarlo.md, "Filter consistency"): is the
/// flight computer's P̂ honest about its own navigation error?
///
/// NEES. Per sample i and key time k, with δe = x̂ ⊖ m(x) and the sample's own P̂,
///   ε_i = δeᵀ P̂⁺ δe,  n_i = rank used,
/// restricted to the states with P̂ⱼⱼ > 0 and, of those, the eigen-directions of the correlation
/// matrix above a relative 1e-12 (normalized_error_squared()). Under consistency ε_i ~ χ²(n_i),
/// independent over samples, so Σε_i ~ χ²(Σn_i) and the average ε̄ = Σε_i/N lies in the
/// two-sided 99 % band [χ²⁻¹(0.005; Σn_i)/N, χ²⁻¹(0.995; Σn_i)/N] (mean_chi2_band()).
/// The same per navigation-state block (its own sub-vector and sub-block of P̂).
///
/// NIS. A system that counts "nis_sum.<sensor>" (core::kNisSumCounterPrefix) (Σ νᵀS⁻¹ν over the
/// sensor's updates, gated out or not) and "nis_dof.<sensor>" (Σ dim ν) among its counters gets,
/// per sensor, the NIS per degree of freedom Σν/Σm, in the band [χ²⁻¹(0.005; M)/M, χ²⁻¹(0.995;
/// M)/M], M = Σm (the innovations of a consistent filter are white: independent over updates and
/// samples).
///
/// Divergence. A sample diverged if at any key time ε_i > χ²⁻¹(1 − 10⁻⁶; n_i) (about a 4.9σ
/// error for n = 1): a consistent filter crosses it with probability 10⁻⁶ per sample and key
/// time. Diverged samples are counted and listed, never dropped from the statistics.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace lincov_mc::montecarlo {

/// Confidence of the two-sided NEES and NIS bands.
inline constexpr double kConsistencyConfidence = 0.99;
/// Per sample and key time: P(ε > threshold) for a consistent filter (divergence_threshold()).
inline constexpr double kDivergenceTailProbability = 1e-6;

/// A normalized error squared and the dimension it was taken over.
struct NormalizedError {
  double value = 0.0;  ///< δeᵀ P⁺ δe
  int dof = 0;         ///< rank used (0: P has no positive variance)
};

/// δeᵀ P⁺ δe, robust to a singular P: states with Pⱼⱼ ≤ 0 are left out (their error cannot be
/// normalized; they do not count in dof); of the others, with D = diag(P)^½ and C = D⁻¹PD⁻¹,
/// the eigen-directions u of C with λ > 1e-12·λ_max give Σ (uᵀD⁻¹δe)²/λ, dof = their count.
/// Deterministic for given bits (no threads inside). A non-finite input gives +∞ with dof of
/// the positive-variance states.
/// @throws std::invalid_argument on a size mismatch.
NormalizedError normalized_error_squared(const Eigen::VectorXd& e, const Eigen::MatrixXd& P);

/// χ²⁻¹(1 − kDivergenceTailProbability; dof); +∞ for dof ≤ 0.
double divergence_threshold(int dof);

/// The band of the mean of `count` values whose sum is χ²(total_dof) at kConsistencyConfidence:
/// [χ²⁻¹(0.005; total_dof), χ²⁻¹(0.995; total_dof)] / count. {0, 0} if either is ≤ 0.
struct ConsistencyBand {
  double low = 0.0;
  double high = 0.0;
  bool operator==(const ConsistencyBand&) const = default;
};
ConsistencyBand mean_chi2_band(double total_dof, double count);

/// The verdict of a mean NEES or NIS against its band.
enum class Consistency {
  kConsistent,   ///< inside the band
  kOptimistic,   ///< above it: P̂ or S smaller than the errors (or NaN)
  kPessimistic,  ///< below it
  kNoData,       ///< an empty band
};

/// "consistent", "optimistic", "pessimistic", "no data".
constexpr std::string_view to_string(Consistency c) {
  switch (c) {
    case Consistency::kConsistent:
      return "consistent";
    case Consistency::kOptimistic:
      return "optimistic";
    case Consistency::kPessimistic:
      return "pessimistic";
    case Consistency::kNoData:
      return "no data";
  }
  return "?";
}
NLOHMANN_JSON_SERIALIZE_ENUM(Consistency, {{Consistency::kConsistent, "consistent"},
                                           {Consistency::kOptimistic, "optimistic"},
                                           {Consistency::kPessimistic, "pessimistic"},
                                           {Consistency::kNoData, "no data"}})
inline std::ostream& operator<<(std::ostream& out, Consistency c) { return out << to_string(c); }

/// The verdict named `name` (to_string()'s names), or none.
std::optional<Consistency> consistency_from_string(std::string_view name);

/// Whether a verdict passes: consistent, or no data to judge.
constexpr bool passes(Consistency c) {
  return c == Consistency::kConsistent || c == Consistency::kNoData;
}

/// kConsistent inside the band, kOptimistic above it, kPessimistic below it, kNoData for an
/// empty band.
Consistency consistency_verdict(double mean, const ConsistencyBand& band);

/// The average NEES of one key time, over the whole navigation state or one block.
struct NeesRow {
  std::string block;                           ///< "" for the whole navigation state
  double mean = 0.0;                           ///< ε̄ = Σε_i / N
  long dof_total = 0;                          ///< Σn_i
  double mean_dof = 0.0;                       ///< Σn_i / N (the expected ε̄)
  ConsistencyBand band;                        ///< mean_chi2_band(Σn_i, N)
  Consistency verdict = Consistency::kNoData;  ///< consistency_verdict()
  long beyond_threshold = 0;                   ///< samples with ε_i > divergence_threshold(n_i)
  bool operator==(const NeesRow&) const = default;
};

struct NeesKeyTime {
  std::string name;
  double t_s = 0.0;
  NeesRow all;                  ///< the whole navigation state
  std::vector<NeesRow> blocks;  ///< per navigation-state block
  bool operator==(const NeesKeyTime&) const = default;
};

/// The NIS of one sensor over the samples and its updates.
struct NisRow {
  std::string sensor;
  double nis_sum = 0.0;       ///< Σ νᵀS⁻¹ν
  double dof_sum = 0.0;       ///< Σ dim ν
  double mean_per_dof = 0.0;  ///< Σν / Σm
  ConsistencyBand band;       ///< mean_chi2_band(Σm, Σm)
  Consistency verdict = Consistency::kNoData;
  bool operator==(const NisRow&) const = default;
};

/// Everything the run says about its filter's consistency (reduce_statistics()).
struct ConsistencySummary {
  std::vector<NeesKeyTime> nees;       ///< per key-time occurrence
  std::vector<NisRow> nis;             ///< per sensor with NIS counters
  std::vector<long> diverged_samples;  ///< indices, sorted (kept in every statistic)
  /// Every NEES (whole state) and NIS row "consistent", and no diverged sample.
  bool consistent() const;
  bool operator==(const ConsistencySummary&) const = default;
};

}  // namespace lincov_mc::montecarlo
