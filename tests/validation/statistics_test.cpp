#include "lincov_mc/validation/statistics.hpp"

#include <gtest/gtest.h>

#include <boost/math/distributions/binomial.hpp>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>

#include "synthetic_results.hpp"

namespace lincov_mc::validation {
namespace {

// docs/numerics.md, "Agreement statistics": the interval of s/σ for N samples, to 3 decimals.
TEST(SigmaRatioInterval, MatchesNumericsTable) {
  struct Entry {
    int n;
    double lo95, hi95, lo997, hi997;
  };
  const Entry table[] = {{100, 0.861, 1.139, 0.792, 1.217},
                         {200, 0.902, 1.098, 0.852, 1.152},
                         {500, 0.938, 1.062, 0.906, 1.096},
                         {1000, 0.956, 1.044, 0.933, 1.068},
                         {2000, 0.969, 1.031, 0.953, 1.048}};
  for (const Entry& e : table) {
    SCOPED_TRACE("N = " + std::to_string(e.n));
    const Interval i95 = sigma_ratio_interval(e.n, 0.95);
    const Interval i997 = sigma_ratio_interval(e.n, 0.9973);
    // Half a unit in the third decimal: the table is rounded to 3 decimals.
    EXPECT_NEAR(i95.lo, e.lo95, 5e-4);
    EXPECT_NEAR(i95.hi, e.hi95, 5e-4);
    EXPECT_NEAR(i997.lo, e.lo997, 5e-4);
    EXPECT_NEAR(i997.hi, e.hi997, 5e-4);
  }
}

TEST(SigmaRatioInterval, ApproachesNormalApproximation) {
  // s/σ ≈ 1 ± z/√(2(N − 1)) for large N; the skew of χ² leaves O(1/N) differences.
  const int n = 20000;
  const Interval i = sigma_ratio_interval(n, 0.95);
  const double half = 1.959964 / std::sqrt(2.0 * (n - 1));
  EXPECT_NEAR(i.lo, 1.0 - half, 1e-4);
  EXPECT_NEAR(i.hi, 1.0 + half, 1e-4);
}

TEST(SigmaRatioInterval, RejectsBadInput) {
  EXPECT_THROW(sigma_ratio_interval(1, 0.95), std::invalid_argument);
  EXPECT_THROW(sigma_ratio_interval(100, 1.0), std::invalid_argument);
  EXPECT_THROW(sigma_ratio_interval(100, 0.0), std::invalid_argument);
}

TEST(NormalQuantiles, TwoSidedZAndBonferroni) {
  EXPECT_NEAR(two_sided_normal_z(0.95), 1.959964, 1e-6);
  EXPECT_NEAR(two_sided_normal_z(0.9973), 3.0, 1e-3);
  EXPECT_DOUBLE_EQ(bonferroni_confidence(0.01, 100), 1.0 - 1e-4);
  EXPECT_DOUBLE_EQ(bonferroni_confidence(0.01, 0), 0.99);
}

TEST(FisherZ, ZeroAtHypothesisAndKnownValue) {
  EXPECT_DOUBLE_EQ(fisher_z_statistic(0.3, 0.3, 1000), 0.0);
  EXPECT_NEAR(fisher_z_statistic(0.5, 0.0, 103), std::atanh(0.5) * 10.0, 1e-12);
  EXPECT_TRUE(std::isnan(fisher_z_statistic(1.0, 0.0, 100)));
}

TEST(BinomialUpperTail, KnownValues) {
  EXPECT_DOUBLE_EQ(binomial_upper_tail(0, 10, 0.05), 1.0);
  EXPECT_NEAR(binomial_upper_tail(1, 10, 0.05), 1.0 - std::pow(0.95, 10), 1e-12);
  EXPECT_NEAR(binomial_upper_tail(10, 10, 0.05), std::pow(0.05, 10), 1e-20);
  EXPECT_DOUBLE_EQ(binomial_upper_tail(11, 10, 0.05), 0.0);
}

TEST(LikelihoodRatio, ClosedFormCases) {
  const Eigen::Matrix3d sigma = test::make_covariance(Eigen::Vector3d(1.0, 2.0, 3.0), 5);
  const LikelihoodRatioResult same = covariance_likelihood_ratio(sigma, sigma, 1000);
  ASSERT_TRUE(same.valid);
  EXPECT_NEAR(same.statistic, 0.0, 1e-9);
  EXPECT_EQ(same.dof, 6);
  EXPECT_NEAR(same.p_value, 1.0, 1e-12);
  // p = 1: λ = n(f − ln f − 1) with f = s²/σ².
  Eigen::MatrixXd s0(1, 1), s1(1, 1);
  s0 << 4.0;
  s1 << 4.0 * 1.21;
  const LikelihoodRatioResult one = covariance_likelihood_ratio(s0, s1, 101);
  EXPECT_NEAR(one.statistic, 100.0 * (1.21 - std::log(1.21) - 1.0), 1e-10);
  EXPECT_EQ(one.dof, 1);
  // A singular hypothesis is not tested.
  EXPECT_FALSE(covariance_likelihood_ratio(Eigen::Matrix3d::Zero(), sigma, 100).valid);
}

// For Gaussian samples drawn from Σ₀ itself, λ ~ χ²(6) for a 3×3 block (asymptotically; N = 2000
// ≫ p = 3). Over R = 200 replications the mean of λ is 6 ± √(2·6/R) = 6 ± 0.245 (1σ): we allow
// 4σ. The number of replications with p < 0.05 is Binomial(200, 0.05): we require it inside the
// central 99.9 % interval of that binomial.
TEST(LikelihoodRatio, NearItsDofForAgreeingSamplesAndLargeForScaled) {
  const int n = 2000;
  const int reps = 200;
  const Eigen::MatrixXd sigma = test::make_covariance(Eigen::Vector3d(10.0, 4.0, 0.02), 9);
  Eigen::MatrixXd scaled = sigma;
  test::scale_component(scaled, 1, 1.15);
  test::Gauss g(20261214);
  double sum = 0.0;
  int below_05 = 0;
  double min_scaled_stat = 1e300;
  for (int r = 0; r < reps; ++r) {
    const LikelihoodRatioResult ok =
        covariance_likelihood_ratio(sigma, test::draw_sample_stats(sigma, n, g).cov, n);
    ASSERT_TRUE(ok.valid);
    sum += ok.statistic;
    below_05 += ok.p_value < 0.05 ? 1 : 0;
    if (r < 20) {
      const LikelihoodRatioResult bad =
          covariance_likelihood_ratio(sigma, test::draw_sample_stats(scaled, n, g).cov, n);
      min_scaled_stat = std::min(min_scaled_stat, bad.statistic);
    }
  }
  const double mean = sum / reps;
  std::printf("LR mean over %d reps: %.3f (dof 6); p<0.05 in %d; min scaled stat %.1f\n", reps,
              mean, below_05, min_scaled_stat);
  EXPECT_NEAR(mean, 6.0, 4.0 * std::sqrt(12.0 / reps));
  const boost::math::binomial_distribution<double> b(reps, 0.05);
  EXPECT_GE(below_05, boost::math::quantile(b, 0.0005));
  EXPECT_LE(below_05, boost::math::quantile(boost::math::complement(b, 0.0005)));
  // σ of one component scaled by 1.15: for a component uncorrelated with the others
  // E[λ] ≈ 6 + n(1.3225 − ln 1.3225 − 1) ≈ 92, less when it is correlated with them (this Σ:
  // about 70). Require every one of 20 replications beyond the χ²(6) quantile at 1 − 1e-6
  // (≈ 38.3).
  const boost::math::chi_squared chi2(6);
  EXPECT_GT(min_scaled_stat, boost::math::quantile(boost::math::complement(chi2, 1e-6)));
}

}  // namespace
}  // namespace lincov_mc::validation
