// The iterated EKF (filter = kIekf) in both systems and both engines: with one iteration it is
// the EKF to the bit (Monte Carlo statistics and LinCov); LinCov of iekf is the EKF's linear
// model for any number of iterations (to rounding, docs/lincov.md); the Monte Carlo flies the
// iterations; and short compares agree where the EKF's do.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <utility>

#include "compare_runs.hpp"
#include "lincov_mc/core/engine_results.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/montecarlo/monte_carlo.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/systems/rendezvous_scenario.hpp"
#include "lincov_mc/systems/rendezvous_system.hpp"
#include "lincov_mc/systems/translational_system.hpp"
#include "rendezvous_checks.hpp"

namespace lincov_mc::systems {
namespace {

/// Example A cut to 160 s with the transfer burn at 80 s (the CI case of rendezvous_system_test).
RendezvousOptions short_example_a() {
  return test::cut_short(
      rendezvous_options_from_scenario(systems::load_scenario(
          std::filesystem::path(LINCOV_MC_SOURCE_DIR) / "scenarios" / "example_a.toml")),
      160.0, 80.0);
}

template <typename Options>
Options with_filter(Options o, core::FilterMode filter, int iterations) {
  o.filter = filter;
  o.iekf_iterations = iterations;
  return o;
}

/// N samples, seed 5, two threads: the per-sample results do not depend on the thread count.
montecarlo::MonteCarloRun run_mc(const core::ClosedLoopSystem& sys, long n) {
  montecarlo::MonteCarloOptions mo;
  mo.seed = 5;
  mo.end_sample = n;
  mo.threads = 2;
  mo.kept_samples = 0;
  return montecarlo::run_monte_carlo(sys, mo);
}

/// The largest difference between two covariances, entry (i, j) relative to √(a_ii a_jj), each
/// variance floored at 1e-8 of the largest (σ at 1e-4 of the largest σ): a report quantity of
/// zero variance holds rounding on both sides (the translational system's: ±1e-16 m²/s² against
/// 0.26 m²), which no relative measure can compare.
double covariance_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  double worst = 0.0;
  const double floor = 1e-8 * a.diagonal().cwiseAbs().maxCoeff();
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      const double scale =
          std::sqrt(std::max(std::abs(a(i, i)), floor) * std::max(std::abs(a(j, j)), floor));
      const double d = std::abs(a(i, j) - b(i, j));
      if (d > 0.0) worst = std::max(worst, scale > 0.0 ? d / scale : INFINITY);
    }
  }
  return worst;
}

/// covariance_difference() over every covariance two LinCov results hold (key times: the four
/// covariances and their report maps; maneuvers: the Δv covariances; the grid), and the reference
/// Δv relative to its norm.
double results_difference(const core::EngineResults& a, const core::EngineResults& b) {
  double worst = 0.0;
  EXPECT_EQ(a.key_times.size(), b.key_times.size());
  EXPECT_EQ(a.maneuvers.size(), b.maneuvers.size());
  EXPECT_EQ(a.grid.size(), b.grid.size());
  for (std::size_t k = 0; k < a.key_times.size(); ++k) {
    const core::CovarianceSet& x = a.key_times[k].stats;
    const core::CovarianceSet& y = b.key_times[k].stats;
    for (const auto& [u, v] : {std::pair{&x.D_true, &y.D_true},
                               {&x.D_nav, &y.D_nav},
                               {&x.P_true, &y.P_true},
                               {&x.P_hat, &y.P_hat},
                               {&x.report_D_true, &y.report_D_true},
                               {&x.report_D_nav, &y.report_D_nav},
                               {&x.report_P_true, &y.report_P_true},
                               {&x.report_P_hat, &y.report_P_hat}}) {
      worst = std::max(worst, covariance_difference(*u, *v));
    }
  }
  for (std::size_t k = 0; k < a.maneuvers.size(); ++k) {
    const core::ManeuverResultStats& x = a.maneuvers[k];
    const core::ManeuverResultStats& y = b.maneuvers[k];
    worst = std::max(worst, covariance_difference(x.dv_commanded_cov, y.dv_commanded_cov));
    worst = std::max(worst, covariance_difference(x.dv_applied_cov, y.dv_applied_cov));
    worst = std::max(worst, (x.dv_commanded_reference - y.dv_commanded_reference).norm() /
                                x.dv_commanded_reference.norm());
  }
  for (std::size_t k = 0; k < a.grid.size(); ++k) {
    worst =
        std::max(worst, covariance_difference(a.grid[k].report_P_true, b.grid[k].report_P_true));
    worst =
        std::max(worst, covariance_difference(a.grid[k].report_D_true, b.grid[k].report_D_true));
    worst = std::max(worst, covariance_difference(a.grid[k].report_P_hat, b.grid[k].report_P_hat));
  }
  return worst;
}

/// Both engines of `System` built from `base` with the EKF, iekf with 1 iteration and iekf with
/// `iterations`: iekf(1) ≡ EKF in both engines, iekf(n) = EKF in LinCov to rounding, ≠ EKF in the
/// Monte Carlo.
/// The bound on iekf(n)'s LinCov against the EKF's (measured below, set after the first run).
constexpr double kRounding = 1e-6;

template <typename System, typename Options>
void expect_iekf_engines(const Options& base, long samples, int iterations, const char* tag) {
  const System ekf(with_filter(base, core::FilterMode::kEkf, 1));
  const System one(with_filter(base, core::FilterMode::kIekf, 1));
  const System many(with_filter(base, core::FilterMode::kIekf, iterations));
  const lincov::LinCovResults lc_ekf = lincov::run_lincov(ekf);
  EXPECT_TRUE(core::results_identical(lc_ekf, lincov::run_lincov(one))) << tag;
  // iekf(n): LinCov linearizes about the reference the IEKF itself flies, where the residuals
  // are rounding (x̂ = m(x) to rounding, no noise), so its iterates move x̂ by K r ≈ rounding and
  // its partials, gains and P̂ are the EKF's to rounding: the same linear model, not the same bits.
  const double d = results_difference(lc_ekf, lincov::run_lincov(many));
  std::printf(
      "[ iekf ] %s: LinCov of iekf(%d) against the EKF's: largest difference %.3g of "
      "sqrt(a_ii a_jj)\n",
      tag, iterations, d);
  EXPECT_LT(d, kRounding) << tag;
  const montecarlo::MonteCarloRun mc_ekf = run_mc(ekf, samples);
  const montecarlo::MonteCarloRun mc_one = run_mc(one, samples);
  const montecarlo::MonteCarloRun mc_many = run_mc(many, samples);
  EXPECT_TRUE(core::results_identical(mc_ekf.results, mc_one.results)) << tag;
  EXPECT_FALSE(core::results_identical(mc_ekf.results, mc_many.results)) << tag;
  const auto& a = mc_ekf.results.key_times.back().stats.report_P_true;
  const auto& b = mc_many.results.key_times.back().stats.report_P_true;
  std::printf(
      "[ iekf ] %s, N = %ld: %s P_true position 3sigma ekf %.4g %.4g %.4g | iekf(%d) %.4g "
      "%.4g %.4g\n",
      tag, samples, mc_ekf.results.key_times.back().name.c_str(), 3 * std::sqrt(a(0, 0)),
      3 * std::sqrt(a(1, 1)), 3 * std::sqrt(a(2, 2)), iterations, 3 * std::sqrt(b(0, 0)),
      3 * std::sqrt(b(1, 1)), 3 * std::sqrt(b(2, 2)));
}

// Bounds: iekf(1) equal to the bit in both engines: iterated_update() with one iteration is
// gated_update() on the EKF's r(x̂⁻), H(x̂⁻), and the systems' iekf branch forms r and H at x̂
// with the EKF's arithmetic. iekf(3) in LinCov: LinCov never calls the update in its
// propagation; it takes the partials and gain at the reference, which the IEKF flies itself with
// residuals at rounding, so its iterates are x̂ to rounding and every partial the EKF's to
// rounding: kRounding (1e-6 of √(a_ii a_jj)) is far below any first-order change (a changed
// partial moves the covariances by its own relative size) and far above the measured rounding
// (printed). The Monte Carlo with 3 iterations must differ (the iterations are flown).
TEST(Iekf, OneIterationIsTheEkfAndLinCovIsTheEkfsTranslational) {
  expect_iekf_engines<TranslationalSystem>(translational_example_a_options(), 40, 3,
                                           "translational");
}

TEST(Iekf, OneIterationIsTheEkfAndLinCovIsTheEkfsRendezvous) {
  expect_iekf_engines<RendezvousSystem>(short_example_a(), 6, 3, "rendezvous short A");
}

// translational.toml's case (N = 2000, seed 1), where the EKF's compare agrees
// (TranslationalSystem.CompareAgreesForSeveralSeedsAndCatchesAWrongNoise): the IEKF with the
// default 3 iterations must agree too. Bound: the family-wise chi-square band, Bonferroni at 1 %
// over all rows (validation/): a correct LinCov passes with probability ≥ 0.99; for this seed
// it does. LinCov is the EKF's linear model (the iterations change second-order terms only).
TEST(Iekf, CompareTranslationalAgreesWhereTheEkfAgrees) {
  const TranslationalSystem sys(with_filter(translational_example_a_options(),
                                            core::FilterMode::kIekf, core::kDefaultIekfIterations));
  const montecarlo::MonteCarloRun mc = test::run_mc(sys, 2000, 1);
  const validation::Comparison c =
      test::compare_runs(sys, lincov::run_lincov(sys), mc, 1, "translational", "iekf", "IEKF(3)");
  EXPECT_EQ(c.verdict(), validation::Verdict::kAgree);
  EXPECT_GT(c.rows_compared, 100);
}

// The 6-DOF CI case (short Example A, every error ×0.01, N = 200, seed 11) with the IEKF: the
// EKF's compare of it agrees (printed alongside), and so must the IEKF's. Same bound.
TEST(Iekf, CompareRendezvousShortAgreesWhereTheEkfAgrees) {
  const RendezvousOptions base = scale_errors(short_example_a(), 0.01);
  for (const core::FilterMode f : {core::FilterMode::kEkf, core::FilterMode::kIekf}) {
    const RendezvousSystem sys(with_filter(base, f, core::kDefaultIekfIterations));
    const montecarlo::MonteCarloRun mc = test::run_mc(sys, 200, 11);
    const validation::Comparison c =
        test::compare_runs(sys, lincov::run_lincov(sys), mc, 11, "short_example_a", "iekf",
                           f == core::FilterMode::kEkf ? "EKF x0.01" : "IEKF(3) x0.01", 8);
    EXPECT_EQ(c.verdict(), validation::Verdict::kAgree) << core::to_string(f);
    EXPECT_GT(c.rows_compared, 100);
  }
}

}  // namespace
}  // namespace lincov_mc::systems
