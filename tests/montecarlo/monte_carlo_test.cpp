// Tests of the Monte Carlo runner, shards/merge and montecarlo.json on the exact linear toy
// system (tests/support/linear_toy_system.hpp).

#include "lincov_mc/montecarlo/monte_carlo.hpp"

#include <gtest/gtest.h>

#include <boost/math/distributions/binomial.hpp>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "lincov_mc/montecarlo/exact_sum.hpp"
#include "lincov_mc/montecarlo/montecarlo_json.hpp"
#include "lincov_mc/montecarlo/random_streams.hpp"
#include "linear_toy_system.hpp"

namespace lincov_mc::montecarlo {
namespace {

using testing::LinearToySystem;

constexpr std::uint64_t kSeed = 424242;

MonteCarloOptions options(long first, long end, int threads) {
  MonteCarloOptions o;
  o.seed = kSeed;
  o.first_sample = first;
  o.end_sample = end;
  o.threads = threads;
  o.kept_samples = 100000;  // every record (tests compare them)
  o.kept_grid_samples = 100000;
  return o;
}

/// The JSON text without the two fields that may differ (threads, timing_s).
std::string result_text(const MonteCarloRun& run) {
  nlohmann::ordered_json j = monte_carlo_to_json(run);
  j.erase("threads");
  j.erase("timing_s");
  return j.dump(1);
}

void expect_same_results(const core::EngineResults& a, const core::EngineResults& b) {
  ASSERT_EQ(a.key_times.size(), b.key_times.size());
  for (std::size_t k = 0; k < a.key_times.size(); ++k) {
    const core::CovarianceSet& x = a.key_times[k].stats;
    const core::CovarianceSet& y = b.key_times[k].stats;
    EXPECT_TRUE(x.D_true == y.D_true) << k;
    EXPECT_TRUE(x.D_nav == y.D_nav) << k;
    EXPECT_TRUE(x.P_true == y.P_true) << k;
    EXPECT_TRUE(x.P_hat == y.P_hat) << k;
    EXPECT_TRUE(x.mean_dx == y.mean_dx) << k;
    EXPECT_TRUE(x.report_D_true == y.report_D_true) << k;
    EXPECT_TRUE(x.report_P_hat == y.report_P_hat) << k;
  }
  ASSERT_EQ(a.maneuvers.size(), b.maneuvers.size());
  for (std::size_t k = 0; k < a.maneuvers.size(); ++k) {
    EXPECT_TRUE(a.maneuvers[k].dv_applied_cov == b.maneuvers[k].dv_applied_cov);
    EXPECT_TRUE(a.maneuvers[k].dv_commanded_mean == b.maneuvers[k].dv_commanded_mean);
  }
  ASSERT_EQ(a.grid.size(), b.grid.size());
  for (std::size_t k = 0; k < a.grid.size(); ++k) {
    EXPECT_TRUE(a.grid[k].report_D_true == b.grid[k].report_D_true);
    EXPECT_TRUE(a.grid[k].report_P_hat == b.grid[k].report_P_hat);
  }
}

/// Exact text equality; on failure shows only the first difference (gtest's own diff of two long
/// texts is quadratic in their length).
::testing::AssertionResult SameText(const std::string& a, const std::string& b) {
  if (a == b) return ::testing::AssertionSuccess();
  std::size_t i = 0;
  while (i < a.size() && i < b.size() && a[i] == b[i]) ++i;
  const std::size_t from = i > 80 ? i - 80 : 0;
  return ::testing::AssertionFailure()
         << "texts differ at character " << i << " (lengths " << a.size() << ", " << b.size()
         << "):\n  a: ..." << a.substr(from, 160) << "\n  b: ..." << b.substr(from, 160);
}

std::filesystem::path temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("lincov_mc_mc_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// (a) The thread count never changes a bit of the result.
TEST(MonteCarlo, ThreadCountDoesNotChangeTheBits) {
  const LinearToySystem toy;
  const MonteCarloRun one = run_monte_carlo(toy, options(0, 300, 1));
  const MonteCarloRun two = run_monte_carlo(toy, options(0, 300, 2));
  const MonteCarloRun four = run_monte_carlo(toy, options(0, 300, 4));
  EXPECT_EQ(one.threads, 1);
  EXPECT_EQ(four.threads, 4);
  expect_same_results(one.results, two.results);
  expect_same_results(one.results, four.results);
  const std::string text = result_text(one);
  EXPECT_TRUE(SameText(text, result_text(two)));
  EXPECT_TRUE(SameText(text, result_text(four)));
  EXPECT_TRUE(one.samples == four.samples);
}

// (b) Two shards merged equal the whole run to the bit (through their output files).
TEST(MonteCarlo, ShardsMergeToTheWholeRunExactly) {
  const LinearToySystem toy;
  const auto dir = temp_dir("merge");
  const MonteCarloRun whole = run_monte_carlo(toy, options(0, 600, 2));
  std::filesystem::create_directories(dir / "a");
  std::filesystem::create_directories(dir / "b");
  write_monte_carlo_outputs(run_monte_carlo(toy, options(300, 600, 2)), dir / "b");
  write_monte_carlo_outputs(run_monte_carlo(toy, options(0, 300, 1)), dir / "a");
  std::vector<MonteCarloRun> shards;
  shards.push_back(read_monte_carlo_outputs(dir / "b"));  // out of order on purpose
  shards.push_back(read_monte_carlo_outputs(dir / "a"));
  const MonteCarloRun merged = merge_monte_carlo(shards);
  EXPECT_EQ(merged.first_sample, 0);
  EXPECT_EQ(merged.end_sample, 600);
  expect_same_results(whole.results, merged.results);
  EXPECT_TRUE(SameText(result_text(whole), result_text(merged)));
  // No temporary file is left behind by the atomic writes.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir / "a")) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 2);  // montecarlo.json, sums.bin

  // Gaps, overlaps and different seeds are refused.
  EXPECT_EQ(merge_monte_carlo({shards[1]}).end_sample, 300);  // one shard merges to itself
  EXPECT_THROW(merge_monte_carlo({}), std::invalid_argument);
  const MonteCarloRun c = run_monte_carlo(toy, options(250, 350, 1));
  EXPECT_THROW(merge_monte_carlo({shards[1], c}), std::invalid_argument);  // overlap
  const MonteCarloRun d = run_monte_carlo(toy, options(310, 320, 1));
  EXPECT_THROW(merge_monte_carlo({shards[1], d}), std::invalid_argument);  // gap
  MonteCarloOptions other_seed = options(300, 310, 1);
  other_seed.seed = kSeed + 1;
  EXPECT_THROW(merge_monte_carlo({shards[1], run_monte_carlo(toy, other_seed)}),
               std::invalid_argument);
  // A shard needs no per-sample records: its sums merge.
  MonteCarloOptions no_samples = options(300, 600, 1);
  no_samples.kept_samples = 0;
  const MonteCarloRun merged_without =
      merge_monte_carlo({shards[1], run_monte_carlo(toy, no_samples)});
  expect_same_results(whole.results, merged_without.results);
  // Another shard's sums.bin (same shape and count) no longer gives its partner's statistics,
  // and a truncated one does not read: both refused.
  std::filesystem::copy_file(dir / "b" / "sums.bin", dir / "a" / "sums.bin",
                             std::filesystem::copy_options::overwrite_existing);
  EXPECT_THROW(read_monte_carlo_outputs(dir / "a"), std::invalid_argument);
  std::filesystem::resize_file(dir / "a" / "sums.bin", 1000);
  EXPECT_THROW(read_monte_carlo_outputs(dir / "a"), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

// (c) Any sample replays alone with the same per-sample values.
TEST(MonteCarlo, OneSampleReplaysAlone) {
  const LinearToySystem toy;
  const MonteCarloRun run = run_monte_carlo(toy, options(0, 40, 2));
  const MonteCarloRun alone = run_monte_carlo(toy, options(17, 18, 1));
  ASSERT_EQ(alone.samples.size(), 1u);
  EXPECT_EQ(alone.samples[0].index, 17);
  EXPECT_TRUE(alone.samples[0] == run.samples[17]);
  EXPECT_FALSE(run.samples[16] == run.samples[17]);
  EXPECT_TRUE(alone.draw_check.empty());  // no statistics of one sample
}

/// The exact covariance of the toy's augmented state y = [p, v, b, p̂, v̂], propagated by hand with
/// the toy's Φ and Qd over the same 0.5 s steps, measurement updates with the filter's gain, and
/// the burn — an independent calculation (no LinCov engine, no closed-loop driver).
struct ToyExact {
  std::vector<Eigen::MatrixXd> C;      // per key time (burn-, burn+, end), 5×5
  std::vector<Eigen::MatrixXd> P_hat;  // per key time, 2×2
  double dv_com_var = 0.0;
  double dv_app_var = 0.0;
};

ToyExact toy_exact(const testing::LinearToyOptions& o) {
  ToyExact out;
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(5, 5);
  const Eigen::Vector3d d0(o.sigma_p0_m * o.sigma_p0_m, o.sigma_v0_m_per_s * o.sigma_v0_m_per_s,
                           o.sigma_b_m * o.sigma_b_m);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2, 3);
  M(0, 0) = M(1, 1) = 1.0;
  const Eigen::MatrixXd D0 = d0.asDiagonal();
  const Eigen::MatrixXd P0 = d0.head<2>().asDiagonal();
  C.topLeftCorner(3, 3) = D0;
  C.block(0, 3, 3, 2) = D0 * M.transpose();
  C.block(3, 0, 2, 3) = M * D0;
  C.bottomRightCorner(2, 2) = M * D0 * M.transpose() + P0;
  Eigen::Matrix2d P = P0;
  const double dt = o.max_step_s;
  const int steps_per_interval = static_cast<int>(std::lround(o.measurement_interval_s / dt));
  const int intervals = static_cast<int>(std::lround(o.duration_s / o.measurement_interval_s));
  const int burn_interval =
      static_cast<int>(std::lround(o.maneuver_t_s / o.measurement_interval_s));
  Eigen::Matrix2d phi;
  phi << 1.0, dt, 0.0, 1.0;
  Eigen::Matrix2d qd;
  qd << dt * dt * dt / 3.0, dt * dt / 2.0, dt * dt / 2.0, dt;
  const double phi_b = std::exp(-dt / o.tau_b_s);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(5, 5);
  A.topLeftCorner(2, 2) = phi;
  A(2, 2) = phi_b;
  A.bottomRightCorner(2, 2) = phi;
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(5, 5);
  Q.topLeftCorner(2, 2) = o.q_a * qd;
  Q(2, 2) = o.sigma_b_m * o.sigma_b_m * (1.0 - phi_b * phi_b);
  for (int k = 1; k <= intervals; ++k) {
    for (int s = 0; s < steps_per_interval; ++s) {
      C = A * C * A.transpose() + Q;
      P = phi * P * phi.transpose() + o.q_a_hat * qd;
    }
    // Update: x̂⁺ = x̂ + K (p + b + ν − p̂), K from the filter's own P̂ and R̂.
    const Eigen::Vector2d K = P.col(0) / (P(0, 0) + o.R_hat_m2);
    Eigen::MatrixXd U = Eigen::MatrixXd::Identity(5, 5);
    U.block(3, 0, 2, 1) += K;
    U.block(3, 2, 2, 1) += K;
    U.block(3, 3, 2, 1) -= K;
    C = U * C * U.transpose();
    C.bottomRightCorner(2, 2) += K * o.R_m2 * K.transpose();
    const Eigen::Matrix2d IKH = Eigen::Matrix2d::Identity() - K * Eigen::RowVector2d(1.0, 0.0);
    P = IKH * P * IKH.transpose() + K * o.R_hat_m2 * K.transpose();
    if (k == burn_interval) {
      out.C.push_back(C);
      out.P_hat.push_back(P);
      // Δv = g x̂, g = [−1/t_go, −1]; truth v += Δv + w, nav v̂ += Δv.
      const Eigen::RowVector2d g(-1.0 / o.t_go_s, -1.0);
      out.dv_com_var = g * C.bottomRightCorner(2, 2) * g.transpose();
      out.dv_app_var = out.dv_com_var + o.sigma_dv_m_per_s * o.sigma_dv_m_per_s;
      Eigen::MatrixXd B = Eigen::MatrixXd::Identity(5, 5);
      B.block(1, 3, 1, 2) += g;
      B.block(4, 3, 1, 2) += g;
      C = B * C * B.transpose();
      C(1, 1) += o.sigma_dv_m_per_s * o.sigma_dv_m_per_s;
      out.C.push_back(C);
      out.P_hat.push_back(P);
    }
  }
  out.C.push_back(C);
  out.P_hat.push_back(P);
  return out;
}

// (d) Monte Carlo σ agree with the exact covariance within chi-square bounds.
//
// With N = 2000 samples about the sample mean, (N−1)s²/σ² ~ χ²(N−1). The test checks
// m = 23 σ's (D_true 3 + D_nav 2 + P_true 2 at each of 3 key times, and the commanded and applied
// Δv) and 23 means, so each uses a Bonferroni-adjusted two-sided level α = 0.0027/m: the
// family-wise false-alarm probability is at most 0.27 % per family (σ's, means). s/σ interval
// = [0.9396, 1.0614]; means within z·σ/√N, z = 3.85. The toy is linear and every noise is applied
// as its exact discrete equivalent, so only sampling error remains.
TEST(MonteCarlo, AgreesWithTheExactCovarianceOfTheLinearToy) {
  const LinearToySystem toy;
  const long N = 2000;
  const MonteCarloRun run = run_monte_carlo(toy, options(0, N, 2));
  const ToyExact exact = toy_exact(toy.options());
  ASSERT_EQ(run.results.key_times.size(), 3u);
  const int m = 23;
  const double alpha = 0.0027 / m;
  const double dof = static_cast<double>(N - 1);
  const boost::math::chi_squared chi2(dof);
  const double lo = std::sqrt(boost::math::quantile(chi2, alpha / 2.0) / dof);
  const double hi = std::sqrt(boost::math::quantile(chi2, 1.0 - alpha / 2.0) / dof);
  const double z = boost::math::quantile(boost::math::normal(), 1.0 - alpha / 2.0);
  std::printf(
      "N = %ld, Bonferroni m = %d: s/sigma interval [%.4f, %.4f], mean bound %.3f sigma/sqrt(N)\n",
      N, m, lo, hi, z);
  int checked = 0;
  auto check = [&](const char* what, double s2, double sigma2, double mean) {
    const double ratio = std::sqrt(s2 / sigma2);
    std::printf("  %-28s sigma exact %.6g  MC %.6g  ratio %.4f  mean/(sigma/sqrtN) %+.2f\n", what,
                std::sqrt(sigma2), std::sqrt(s2), ratio,
                mean / std::sqrt(sigma2 / static_cast<double>(N)));
    EXPECT_GE(ratio, lo) << what;
    EXPECT_LE(ratio, hi) << what;
    EXPECT_LT(std::abs(mean), z * std::sqrt(sigma2 / static_cast<double>(N))) << what;
    ++checked;
  };
  const char* comp_truth[] = {"p", "v", "b"};
  const char* comp_nav[] = {"p", "v"};
  for (std::size_t k = 0; k < 3; ++k) {
    const core::CovarianceSet& c = run.results.key_times[k].stats;
    const Eigen::MatrixXd& C = exact.C[k];
    // P_true = [−M I] C [−M I]ᵀ.
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(2, 5);
    T(0, 0) = T(1, 1) = -1.0;
    T(0, 3) = T(1, 4) = 1.0;
    const Eigen::MatrixXd P_true = T * C * T.transpose();
    const std::string key = run.results.key_times[k].name;
    for (int i = 0; i < 3; ++i) {
      check((key + " D_true." + comp_truth[i]).c_str(), c.D_true(i, i), C(i, i), c.mean_dx(i));
    }
    for (int i = 0; i < 2; ++i) {
      check((key + " D_nav." + comp_nav[i]).c_str(), c.D_nav(i, i), C(3 + i, 3 + i),
            c.mean_dx_hat(i));
      check((key + " P_true." + comp_nav[i]).c_str(), c.P_true(i, i), P_true(i, i), c.mean_de(i));
    }
    // The filter's P̂ is the same in every sample of a linear system: mean P̂ = the exact P̂.
    EXPECT_LT((c.P_hat - exact.P_hat[k]).norm(), 1e-12 * exact.P_hat[k].norm()) << key;
    // The report quantities of the toy are (p, v): the same statistics again.
    EXPECT_TRUE(c.report_D_true == c.D_true.topLeftCorner(2, 2)) << key;
    EXPECT_LT((c.report_P_hat - c.P_hat).norm(), 1e-14 * c.P_hat.norm()) << key;
  }
  const core::ManeuverResultStats& burn = run.results.maneuvers.at(0);
  check("burn dv_commanded", burn.dv_commanded_cov(0, 0), exact.dv_com_var,
        burn.dv_commanded_mean(0));
  check("burn dv_applied", burn.dv_applied_cov(0, 0), exact.dv_app_var, burn.dv_applied_mean(0));
  EXPECT_EQ(checked, m);
  // The grid at the end time holds the same D_true as the "end" key time.
  EXPECT_TRUE(run.results.grid.back().report_D_true ==
              run.results.key_times[2].stats.report_D_true);
}

/// Draws for a sample whose initial-dispersion draw of component `dropped` is zeroed: a
/// dispersion silently not applied.
class DroppingDraws final : public core::RandomDraws {
 public:
  DroppingDraws(std::uint64_t seed, long sample, int dropped)
      : inner_(seed, static_cast<std::uint64_t>(sample)), dropped_(dropped) {}
  Eigen::VectorXd normal(int stream, int n) override {
    Eigen::VectorXd z = inner_.normal(stream, n);
    if (stream == kStreamInitialDispersion && dropped_ < n) z(dropped_) = 0.0;
    return z;
  }

 private:
  SampleDraws inner_;
  int dropped_;
};

// (e) The drawn-value check passes, and flags a dropped dispersion.
TEST(MonteCarlo, DrawCheckPassesAndFlagsADroppedDispersion) {
  const LinearToySystem toy;
  const MonteCarloRun good = run_monte_carlo(toy, options(0, 1000, 2));
  ASSERT_EQ(good.draw_check.size(), 5u);  // 3 truth + 2 nav components
  for (const DrawCheckRow& r : good.draw_check) {
    std::printf("  %-18s %-2s[%d] expected %.5g sample %.5g ratio %.4f in [%.4f, %.4f] %s\n",
                r.quantity.c_str(), r.block.c_str(), r.component, r.expected_sigma, r.sample_sigma,
                r.sample_sigma / r.expected_sigma, r.ratio_low, r.ratio_high,
                r.inside ? "inside" : "OUTSIDE");
    EXPECT_TRUE(r.inside) << r.quantity << " " << r.block;
  }
  EXPECT_TRUE(good.draws_consistent());

  MonteCarloOptions broken = options(0, 1000, 2);
  broken.draws_factory = [](std::uint64_t seed, long sample) {
    return std::make_unique<DroppingDraws>(seed, sample, 2);  // the bias b
  };
  const MonteCarloRun bad = run_monte_carlo(toy, broken);
  EXPECT_FALSE(bad.draws_consistent());
  for (const DrawCheckRow& r : bad.draw_check) {
    const bool is_bias = r.quantity == "initial_dispersion" && r.block == "b";
    EXPECT_EQ(r.inside, !is_bias) << r.quantity << " " << r.block << " sample σ " << r.sample_sigma;
  }
}

// The system's event counters (ClosedLoopSystem::counter_names) reach the run: per sample, in
// total, through the JSON and a merge. The toy counts updates whose residual exceeds 3σ of its
// predicted variance. With a negligible bias and no execution noise its filter is exact, so each
// residual is N(0, ĤP̂Ĥᵀ + R̂) and exceeds 3σ with p = 0.0027: over N = 500 samples of 120 updates
// the total is Binomial(60000, p), and it must lie in that distribution's central 99.9 %. A filter
// told R̂ = R/4 (overconfident) must exceed the interval.
TEST(MonteCarlo, CountersReachTheRunAndCountWhatTheySay) {
  testing::LinearToyOptions t;
  t.sigma_b_m = 1e-6;
  t.sigma_dv_m_per_s = 0.0;
  const LinearToySystem toy(t);
  long updates = 0;
  for (const core::Event& e : toy.timeline().events)
    updates += e.kind == core::EventKind::kMeasurement;
  const long N = 500;
  const MonteCarloRun run = run_monte_carlo(toy, options(0, N, 2));
  ASSERT_EQ(run.counter_names,
            (std::vector<std::string>{"residuals_beyond_3sigma", "nis_sum.position_sensor",
                                      "nis_dof.position_sensor"}));
  ASSERT_EQ(run.counters.size(), 3u);
  const CounterSummary& c = run.counters.front();
  double sum = 0.0, max = 0.0;
  long with_any = 0;
  for (const SampleRecord& r : run.samples) {
    ASSERT_EQ(r.counters.size(), 3);
    sum += r.counters(0);
    max = std::max(max, r.counters(0));
    with_any += r.counters(0) > 0.0;
  }
  EXPECT_EQ(c.total, sum);
  EXPECT_EQ(c.max, max);
  EXPECT_EQ(c.samples_with_any, with_any);
  const double p = 2.0 * boost::math::cdf(boost::math::complement(boost::math::normal(), 3.0));
  const boost::math::binomial_distribution<> binomial(static_cast<double>(N * updates), p);
  const double lo = boost::math::quantile(binomial, 0.0005);
  const double hi = boost::math::quantile(boost::math::complement(binomial, 0.0005));
  std::printf(
      "  %ld updates per sample: %g residuals beyond 3σ in %ld of %ld samples (99.9 %% "
      "interval [%g, %g])\n",
      updates, c.total, c.samples_with_any, N, lo, hi);
  EXPECT_GE(updates, 100);
  EXPECT_GE(c.total, lo);
  EXPECT_LE(c.total, hi);

  const MonteCarloRun back = monte_carlo_from_json(monte_carlo_to_json(run));
  EXPECT_EQ(back.counters, run.counters);
  const MonteCarloRun merged = merge_monte_carlo(
      {run_monte_carlo(toy, options(0, 200, 1)), run_monte_carlo(toy, options(200, N, 2))});
  EXPECT_EQ(merged.counters, run.counters);

  testing::LinearToyOptions overconfident = t;
  overconfident.R_hat_m2 = 0.25 * t.R_m2;
  const MonteCarloRun bad = run_monte_carlo(LinearToySystem(overconfident), options(0, N, 2));
  std::printf("  filter told R/4: %g residuals beyond 3σ\n", bad.counters.front().total);
  EXPECT_GT(bad.counters.front().total, hi);
}

TEST(MonteCarlo, JsonRoundTripIsExact) {
  const LinearToySystem toy;
  const auto dir = temp_dir("json");
  MonteCarloOptions o = options(5, 55, 2);
  const MonteCarloRun run = run_monte_carlo(toy, o);
  write_monte_carlo_outputs(run, dir);
  const MonteCarloRun back = read_monte_carlo_outputs(dir);
  EXPECT_TRUE(SameText(monte_carlo_json_text(run), monte_carlo_json_text(back)));
  expect_same_results(run.results, back.results);
  EXPECT_TRUE(core::results_identical(run.results,
                                      monte_carlo_from_json(monte_carlo_to_json(run)).results));
  EXPECT_EQ(run.draw_check, back.draw_check);
  const nlohmann::ordered_json j = monte_carlo_to_json(run);
  EXPECT_EQ(j.at("samples"), 50);
  EXPECT_EQ(j.at("sample_range"), nlohmann::ordered_json({5, 55}));
  EXPECT_EQ(j.at("seed"), kSeed);
  EXPECT_EQ(j.at("system"), "linear_toy");
  EXPECT_TRUE(j.at("key_times").at(0).at("D_true").at("blocks").contains("b"));
  EXPECT_EQ(j.at("maneuvers").at(0).at("labels"), nlohmann::ordered_json({"x"}));
  EXPECT_FALSE(j.contains("per_sample"));  // statistics and provenance only: flat in N
  EXPECT_EQ(j.at("format"), kMonteCarloFormat);
  EXPECT_THROW(read_monte_carlo_json(dir / "missing.json"), std::runtime_error);
  nlohmann::ordered_json foreign = j;
  foreign["format"] = "lincov_mc.montecarlo/1";
  EXPECT_THROW(monte_carlo_from_json(foreign), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

TEST(MonteCarlo, ProgressGoesToStderr) {
  const LinearToySystem toy;
  MonteCarloOptions o = options(0, 20, 2);
  o.progress = true;
  o.kept_samples = 0;
  ::testing::internal::CaptureStderr();
  const MonteCarloRun run = run_monte_carlo(toy, o);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("20/20 samples"), std::string::npos) << err;
  EXPECT_NE(err.find("samples/s"), std::string::npos) << err;
  EXPECT_TRUE(run.samples.empty());
  EXPECT_EQ(run.results.key_times.size(), 3u);
}

TEST(MonteCarlo, RejectsBadRanges) {
  const LinearToySystem toy;
  EXPECT_THROW(run_monte_carlo(toy, options(10, 10, 1)), std::invalid_argument);
  EXPECT_THROW(run_monte_carlo(toy, options(-1, 10, 1)), std::invalid_argument);
}

TEST(ExactSum, IsIndependentOfOrder) {
  // 1e16 + 1 − 1e16 loses the 1 in plain summation; the exact sum keeps it, in any order.
  const std::vector<double> xs = {1e16, 1.0, -1e16, 3.5e-17, 0.1, 0.2, -0.3, 1e-300};
  ExactSum forward;
  for (double x : xs) forward.add(x);
  ExactSum backward;
  for (auto it = xs.rbegin(); it != xs.rend(); ++it) backward.add(*it);
  EXPECT_EQ(forward.value(), backward.value());
  EXPECT_EQ(forward.canonical_terms(), backward.canonical_terms());
  ExactSum a;
  ExactSum b;
  for (std::size_t i = 0; i < xs.size(); ++i) (i % 3 == 0 ? a : b).add(xs[i]);
  a.add(b);
  EXPECT_EQ(a.value(), forward.value());
  EXPECT_EQ(ExactSum::from_terms(forward.canonical_terms()).value(), forward.value());
  EXPECT_NEAR(forward.value(), 1.0 + 3.5e-17 + (0.1 + 0.2 - 0.3), 1e-15);
}

}  // namespace
}  // namespace lincov_mc::montecarlo
