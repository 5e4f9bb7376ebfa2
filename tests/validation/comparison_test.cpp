#include "lincov_mc/validation/comparison.hpp"

#include <gtest/gtest.h>

#include <boost/math/distributions/binomial.hpp>
#include <cmath>
#include <cstdio>

#include "linear_toy_system.hpp"
#include "synthetic_results.hpp"

namespace lincov_mc::validation {
namespace {

constexpr int kSamples = 2000;

// Rows: 4 key times × 3 matrices × 6 components + 2 maneuvers × 2 kinds × 3 = 84.
constexpr int kRows = 84;

// Perfect agreement: the "Monte Carlo" is N = 2000 samples of the LinCov Σ itself. The verdict
// is family-wise at α = 1 % (Bonferroni over the 84 rows), so each seed passes with probability
// ≥ 99 %; the same holds for the block, mean and correlation families. Across the 5 seeds the
// 420 rows' count outside their 95 % interval must lie inside the central 99.9 % interval of
// Binomial(420, 0.05) (rows of one key time are independent across matrices; components inside
// a block are correlated, which widens the spread a little: 99.9 % leaves room for it).
TEST(Compare, PerfectAgreementAgreesForFixedSeeds) {
  const std::uint64_t seeds[] = {101, 202, 303, 404, 505};
  int total_outside = 0;
  int total_rows = 0;
  for (std::uint64_t seed : seeds) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const test::Synthetic s = test::make_synthetic(kSamples, seed);
    const Comparison c = compare(s.lincov, s.mc, s.setup);
    ASSERT_EQ(static_cast<int>(c.rows.size()), kRows);
    EXPECT_EQ(c.rows_compared, kRows);
    EXPECT_EQ(c.verdict(), validation::Verdict::kAgree);
    EXPECT_TRUE(c.blocks_agree);
    EXPECT_TRUE(c.means_agree);
    EXPECT_TRUE(c.correlations_agree);
    EXPECT_EQ(c.blocks_compared, 4 * 3 * 2 + 2 * 2);
    EXPECT_EQ(c.correlations_compared, (4 * 3 * 2 + 2 * 2) * 3);
    EXPECT_NEAR(c.row_confidence, 1.0 - 0.01 / kRows, 1e-15);
    EXPECT_DOUBLE_EQ(c.expected_outside_95, 0.05 * c.rows_distinct);
    EXPECT_LE(c.rows_distinct, c.rows_compared);
    double worst = 0.0;
    for (const auto& r : c.rows) worst = std::max(worst, std::abs(r.ratio - 1.0));
    std::printf(
        "seed %3llu: outside 95 %% = %2d of %d (expected %.1f, binomial p = %.3f), "
        "worst |ratio - 1| = %.4f, family interval %.4f-%.4f\n",
        static_cast<unsigned long long>(seed), c.outside_95, c.rows_distinct, c.expected_outside_95,
        c.binomial_p, worst, c.family_interval.lo, c.family_interval.hi);
    total_outside += c.outside_95;
    total_rows += c.rows_distinct;
  }
  const boost::math::binomial_distribution<double> b(total_rows, 0.05);
  EXPECT_GE(total_outside, boost::math::quantile(b, 0.0005));
  EXPECT_LE(total_outside, boost::math::quantile(boost::math::complement(b, 0.0005)));
  std::printf("all seeds: %d of %d outside 95 %%\n", total_outside, total_rows);
}

// Σ_mc = 1.15² Σ on one component (D_true, key time "mid", v component 1): the sample ratio is
// 1.15 ± 0.016 (1σ at N = 2000), far outside the family-wise interval ≈ 1 ± 0.061.
TEST(Compare, ScaledComponentDisagreesAndOnlyThatRowIsOutside) {
  const auto perturb = [](const std::string& where, const std::string& matrix,
                          Eigen::MatrixXd& sigma) {
    if (where == "mid" && matrix == "D_true") test::scale_component(sigma, 4, 1.15);
  };
  const test::Synthetic s = test::make_synthetic(kSamples, 101, perturb);
  const Comparison c = compare(s.lincov, s.mc, s.setup);
  EXPECT_EQ(c.verdict(), validation::Verdict::kDisagree);
  EXPECT_EQ(c.rows_outside_family, 1);
  int found = 0;
  for (const auto& r : c.rows) {
    const bool target = r.key_time == "mid" && r.matrix == core::Statistic::kDTrue &&
                        r.block == "v" && r.component == 1;
    if (target) {
      ++found;
      EXPECT_FALSE(r.inside);
      EXPECT_FALSE(r.inside_95);
      EXPECT_NEAR(r.ratio, 1.15, 4.0 * 1.15 / std::sqrt(2.0 * (kSamples - 1)));
      std::printf("scaled row: ratio %.4f, family interval %.4f-%.4f\n", r.ratio,
                  c.family_interval.lo, c.family_interval.hi);
    } else {
      EXPECT_TRUE(r.inside) << r.key_time << " " << r.matrix << " " << r.block << " " << r.component
                            << " ratio " << r.ratio;
    }
  }
  EXPECT_EQ(found, 1);
  // The whole-block test of that block fails too.
  for (const auto& b : c.blocks) {
    if (b.key_time == "mid" && b.matrix == core::Statistic::kDTrue && b.block == "v") {
      EXPECT_FALSE(b.inside);
      EXPECT_LT(b.lr.p_value, 1e-6);
      std::printf("scaled block: lambda %.1f (dof %d), p = %.3g\n", b.lr.statistic, b.lr.dof,
                  b.lr.p_value);
    }
  }
  EXPECT_FALSE(c.blocks_agree);
}

TEST(Compare, ScaledDvComponentDisagrees) {
  const auto perturb = [](const std::string& where, const std::string& matrix,
                          Eigen::MatrixXd& sigma) {
    if (where == "burn2" && matrix == "dv_applied") test::scale_component(sigma, 2, 1.15);
  };
  const test::Synthetic s = test::make_synthetic(kSamples, 202, perturb);
  const Comparison c = compare(s.lincov, s.mc, s.setup);
  EXPECT_EQ(c.verdict(), validation::Verdict::kDisagree);
  ASSERT_EQ(c.rows_outside_family, 1);
  for (const auto& r : c.rows) {
    if (!r.inside) {
      EXPECT_EQ(r.key_time, "burn2");
      EXPECT_EQ(r.matrix, core::Statistic::kDv);
      EXPECT_EQ(r.block, "applied");
      EXPECT_EQ(r.label, "altitude");
    }
  }
}

// A component that is exactly zero in LinCov (and the Monte Carlo) is reported but left out of
// the verdict, with a reason; m drops by one and the family-wise level follows it.
TEST(Compare, ZeroSigmaComponentIsExcludedWithReason) {
  test::Synthetic s = test::make_synthetic(kSamples, 303);
  for (core::EngineResults* r : {&s.lincov, &s.mc}) {
    Eigen::MatrixXd& m = r->key_times[2].stats.report_P_true;
    m.row(5).setZero();
    m.col(5).setZero();
  }
  const Comparison c = compare(s.lincov, s.mc, s.setup);
  EXPECT_EQ(c.rows_compared, kRows - 1);
  EXPECT_NEAR(c.row_confidence, 1.0 - 0.01 / (kRows - 1), 1e-15);
  EXPECT_EQ(c.verdict(), validation::Verdict::kAgree);
  int excluded = 0;
  for (const auto& r : c.rows) {
    if (r.excluded.empty()) continue;
    ++excluded;
    EXPECT_EQ(r.key_time, "burn-");
    EXPECT_EQ(r.matrix, core::Statistic::kPTrue);
    EXPECT_EQ(r.block, "v");
    EXPECT_EQ(r.component, 2);
    EXPECT_FALSE(r.inside);
    EXPECT_NE(r.excluded.find("zero"), std::string::npos) << r.excluded;
  }
  EXPECT_EQ(excluded, 1);
  // The block test runs on the two remaining components; the pairs with the zero one are out.
  for (const auto& b : c.blocks) {
    if (b.key_time == "burn-" && b.matrix == core::Statistic::kPTrue && b.block == "v") {
      EXPECT_EQ(b.components, (std::vector<int>{0, 1}));
      EXPECT_EQ(b.lr.dof, 3);
      EXPECT_TRUE(b.excluded.empty());
    }
  }
  int pairs_excluded = 0;
  for (const auto& k : c.correlations) pairs_excluded += k.excluded.empty() ? 0 : 1;
  EXPECT_EQ(pairs_excluded, 2);
}

TEST(Compare, SelectionsAndKeyTimes) {
  const test::Synthetic s0 = test::make_synthetic(kSamples, 404);
  ComparisonSetup setup = s0.setup;
  setup.blocks = {{core::Statistic::kPTrue, "r"}};
  setup.key_times = {"end"};
  setup.compare_dv_commanded = false;
  const Comparison c = compare(s0.lincov, s0.mc, setup);
  ASSERT_EQ(c.rows.size(), 3u + 2u * 3u);
  EXPECT_EQ(c.rows[0].key_time, "end");
  EXPECT_EQ(c.rows[0].matrix, core::Statistic::kPTrue);
  EXPECT_EQ(c.rows[3].block, "applied");
  EXPECT_EQ(c.rows[3].label, "downrange");
}

TEST(Compare, BadInputThrows) {
  const test::Synthetic s = test::make_synthetic(100, 505);
  {
    core::EngineResults mc = s.mc;
    mc.key_times.pop_back();
    EXPECT_THROW(compare(s.lincov, mc, s.setup), std::invalid_argument);
  }
  {
    core::EngineResults mc = s.mc;
    mc.key_times[1].t_s += 1.0;
    EXPECT_THROW(compare(s.lincov, mc, s.setup), std::invalid_argument);
  }
  {
    core::EngineResults mc = s.mc;
    mc.key_times[0].stats.report_D_nav = Eigen::MatrixXd::Zero(5, 5);
    EXPECT_THROW(compare(s.lincov, mc, s.setup), std::invalid_argument);
  }
  {
    core::EngineResults mc = s.mc;
    mc.maneuvers.pop_back();
    EXPECT_THROW(compare(s.lincov, mc, s.setup), std::invalid_argument);
  }
  ComparisonSetup setup = s.setup;
  setup.blocks = {{core::Statistic::kDTrue, "no_such_block"}};
  EXPECT_THROW(compare(s.lincov, s.mc, setup), std::out_of_range);
  setup.blocks = {{core::Statistic::kDv, "r"}};  // Δv is compared per maneuver, not as a block
  EXPECT_THROW(compare(s.lincov, s.mc, setup), std::invalid_argument);
  setup.blocks = {
      {core::Statistic::kPHat, "r"}};  // not a sample covariance: no χ² interval applies
  EXPECT_THROW(compare(s.lincov, s.mc, setup), std::invalid_argument);
  setup = s.setup;
  setup.samples = 3;
  EXPECT_THROW(compare(s.lincov, s.mc, setup), std::invalid_argument);
}

// The setup of the linear toy system: its layouts and Δv labels; state-space selections use the
// truth layout for D_true (p, v, b) and the nav layout (p, v) for the others. Σ is the toy's
// initial dispersion covariance D₀ (LinCov is exact for this system at t = 0).
TEST(Compare, LinearToySystemStateSpace) {
  const testing::LinearToySystem toy;
  ComparisonSetup setup = make_setup(toy, kSamples, 7, "linear_toy");
  EXPECT_EQ(setup.report_layout, toy.report_layout());
  EXPECT_EQ(setup.dv_labels, std::vector<std::string>{"x"});
  setup.blocks = {{core::Statistic::kDTrue, "b", core::Space::kState},
                  {core::Statistic::kDTrue, "p", core::Space::kState},
                  {core::Statistic::kDNav, "v", core::Space::kState}};
  const Eigen::MatrixXd d0 = toy.initial_dispersion_covariance();
  const Eigen::MatrixXd p0 = toy.initial_knowledge_covariance();
  test::Gauss g(7);
  core::EngineResults lin, mc;
  core::KeyTimeResult kl{"initial", 0.0, {}};
  kl.stats.D_true = d0;
  kl.stats.D_nav = p0;  // any n̂×n̂ covariance will do for the test of the plumbing
  core::KeyTimeResult km = kl;
  const test::SampleStats a = test::draw_sample_stats(d0, kSamples, g);
  const test::SampleStats b = test::draw_sample_stats(p0, kSamples, g);
  km.stats.D_true = a.cov;
  km.stats.mean_dx = a.mean;
  km.stats.D_nav = b.cov;
  km.stats.mean_dx_hat = b.mean;
  lin.key_times.push_back(kl);
  mc.key_times.push_back(km);
  core::ManeuverResultStats ml;
  ml.name = "burn";
  ml.t_s = 60.0;
  ml.dv_applied_cov = Eigen::MatrixXd::Constant(1, 1, 1e-4);
  ml.dv_commanded_cov = Eigen::MatrixXd::Constant(1, 1, 4e-4);
  core::ManeuverResultStats mm = ml;
  mm.dv_applied_cov = test::draw_sample_stats(ml.dv_applied_cov, kSamples, g).cov;
  mm.dv_commanded_cov = test::draw_sample_stats(ml.dv_commanded_cov, kSamples, g).cov;
  lin.maneuvers.push_back(ml);
  mc.maneuvers.push_back(mm);
  const Comparison c = compare(lin, mc, setup);
  ASSERT_EQ(c.rows.size(), 5u);
  EXPECT_EQ(c.rows[0].block, "state:b");
  EXPECT_EQ(c.rows[3].label, "x");
  EXPECT_EQ(c.verdict(), validation::Verdict::kAgree);
  EXPECT_EQ(c.means_compared, 3);
  EXPECT_TRUE(c.means_agree);
}

}  // namespace
}  // namespace lincov_mc::validation
