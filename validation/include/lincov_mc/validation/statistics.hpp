#pragma once

/// @file
/// Sampling statistics for comparing a Monte Carlo sample covariance with a LinCov covariance
/// (docs/numerics.md, "Agreement statistics"; docs/validation.md). All functions are pure and take
/// the number of Monte Carlo samples N; the sample covariance S is the usual unbiased one about the
/// sample mean (divisor N − 1), so (N − 1)·S ~ Wishart(Σ, N − 1) for Gaussian samples.

#include <Eigen/Core>

namespace lincov_mc::validation {

/// A closed interval [lo, hi].
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  /// lo ≤ x ≤ hi (false for NaN).
  bool contains(double x) const { return x >= lo && x <= hi; }
};

/// Two-sided confidence interval of the ratio s/σ of a sample standard deviation s (mean
/// removed, N − 1 degrees of freedom) to the true σ:
///   (N − 1)s²/σ² ~ χ²(N − 1)  ⇒  s/σ ∈ [√(χ²_{α/2}/(N − 1)), √(χ²_{1−α/2}/(N − 1))]
/// with probability `confidence` = 1 − α (boost::math::chi_squared quantiles).
/// Example: N = 1000 gives 0.956–1.044 at 95 % and 0.933–1.068 at 99.73 %.
/// @throws std::invalid_argument if samples < 2 or confidence ∉ (0, 1).
Interval sigma_ratio_interval(int samples, double confidence);

/// The two-sided standard normal quantile z with P(|Z| ≤ z) = confidence (1.96 at 95 %).
/// @throws std::invalid_argument if confidence ∉ (0, 1).
double two_sided_normal_z(double confidence);

/// Bonferroni: the per-test confidence 1 − α/m that makes m tests hold together with
/// probability ≥ 1 − α. Returns 1 − α when m < 1.
double bonferroni_confidence(double family_alpha, int tests);

/// Fisher's z statistic of a sample correlation r against the hypothesised ρ:
///   ζ = (atanh(r) − atanh(ρ))·√(N − 3),  approximately N(0, 1).
/// @pre |r| < 1, |ρ| < 1, samples > 3 (returns NaN otherwise).
double fisher_z_statistic(double r, double rho, int samples);

/// Result of the whole-block likelihood-ratio test.
struct LikelihoodRatioResult {
  double statistic = 0.0;  ///< λ = n·tr(Σ₀⁻¹S) − n·ln|Σ₀⁻¹S| − n·p, n = N − 1
  int dof = 0;             ///< p(p + 1)/2
  double p_value = 1.0;    ///< P(χ²(dof) ≥ λ)
  bool valid = false;      ///< false if Σ₀ is not positive definite (then the rest is unset)
};

/// Likelihood-ratio test of H₀: Cov = Σ₀ for a p×p sample covariance S of N samples
/// (Mardia, Kent & Bibby 1979, §5.2.1; docs/numerics.md "Agreement statistics"):
///   λ = n·Σᵢ(λᵢ − ln λᵢ − 1),  λᵢ the eigenvalues of L⁻¹SL⁻ᵀ, Σ₀ = LLᵀ, n = N − 1,
/// asymptotically χ² with p(p + 1)/2 degrees of freedom (needs p ≪ N). A singular S gives λ = ∞
/// and p = 0.
/// @pre sigma0 and S are p×p, symmetric.
LikelihoodRatioResult covariance_likelihood_ratio(const Eigen::MatrixXd& sigma0,
                                                  const Eigen::MatrixXd& S, int samples);

/// Upper binomial tail P(X ≥ count) for X ~ Binomial(trials, p); 1 for count ≤ 0.
double binomial_upper_tail(int count, int trials, double p);

}  // namespace lincov_mc::validation
