// Tests of the Monte Carlo's filter-consistency check (montecarlo/consistency.hpp): NEES per key
// time against its χ² band, NIS per sensor, diverged samples, and their exact sums through
// shards, merge, resume and sums.bin — on the linear toy (tests/support/linear_toy_system.hpp).

#include "lincov_mc/montecarlo/consistency.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "lincov_mc/montecarlo/binary_io.hpp"
#include "lincov_mc/montecarlo/monte_carlo.hpp"
#include "lincov_mc/montecarlo/montecarlo_json.hpp"
#include "linear_toy_system.hpp"

namespace lincov_mc::montecarlo {
namespace {

using testing::LinearToyOptions;
using testing::LinearToySystem;

constexpr std::uint64_t kSeed = 20261220;
constexpr long kSamples = 500;

MonteCarloOptions options(long first, long end, int threads, long block = 0) {
  MonteCarloOptions o;
  o.seed = kSeed;
  o.first_sample = first;
  o.end_sample = end;
  o.threads = threads;
  o.block_samples = block;
  return o;
}

/// The toy with an exactly consistent filter: the filter's model is the truth's (q̂ = q, R̂ = R),
/// its P̂₀ is the covariance δe₀ is drawn from, the bias is negligible (10⁻⁶ m against a 1 m
/// noise) and the Δv is executed exactly. Then δe ~ N(0, P̂) at every key time.
LinearToyOptions consistent_toy() {
  LinearToyOptions t;
  t.sigma_b_m = 1e-6;
  t.sigma_dv_m_per_s = 0.0;
  return t;
}

std::string sums_bytes(const RunSums& s) {
  BinaryWriter w;
  s.write(w);
  return w.take();
}

void print(const char* what, const MonteCarloRun& run) {
  for (const NeesKeyTime& k : run.consistency.nees) {
    std::printf("  %s: NEES at %-6s %.3f (expected %.1f), band [%.3f, %.3f]: %s\n", what,
                k.name.c_str(), k.all.mean, k.all.mean_dof, k.all.band.low, k.all.band.high,
                std::string(to_string(k.all.verdict)).c_str());
  }
  for (const NisRow& r : run.consistency.nis) {
    std::printf("  %s: NIS/dof of %s %.4f, band [%.4f, %.4f]: %s\n", what, r.sensor.c_str(),
                r.mean_per_dof, r.band.low, r.band.high, std::string(to_string(r.verdict)).c_str());
  }
  std::printf("  %s: %zu diverged samples\n", what, run.consistency.diverged_samples.size());
}

TEST(NormalizedErrorSquared, FullRankIsTheQuadraticForm) {
  Eigen::MatrixXd P(3, 3);
  P << 4.0, 1.0, 0.5, 1.0, 2.0, 0.3, 0.5, 0.3, 1.0;
  const Eigen::Vector3d e(1.0, -2.0, 0.5);
  const NormalizedError n = normalized_error_squared(e, P);
  EXPECT_EQ(n.dof, 3);
  EXPECT_NEAR(n.value, e.dot(P.llt().solve(e)), 1e-12);
}

TEST(NormalizedErrorSquared, DegenerateDimensionsAreLeftOut) {
  // A state with zero variance: left out (its error cannot be normalized), dof 2.
  Eigen::MatrixXd P = Eigen::Vector3d(4.0, 0.0, 1.0).asDiagonal();
  const NormalizedError zero_var = normalized_error_squared(Eigen::Vector3d(2.0, 7.0, 1.0), P);
  EXPECT_EQ(zero_var.dof, 2);
  EXPECT_NEAR(zero_var.value, 1.0 + 1.0, 1e-12);
  // Two perfectly correlated states: one direction, dof 1; the error along it counts once.
  Eigen::MatrixXd Q(2, 2);
  Q << 1.0, 2.0, 2.0, 4.0;  // (1, 2) σ = 1 direction
  const NormalizedError rank1 = normalized_error_squared(Eigen::Vector2d(1.0, 2.0), Q);
  EXPECT_EQ(rank1.dof, 1);
  EXPECT_NEAR(rank1.value, 1.0, 1e-9);
  EXPECT_EQ(normalized_error_squared(Eigen::Vector2d(1.0, 1.0), Eigen::Matrix2d::Zero()).dof, 0);
  EXPECT_THROW(normalized_error_squared(Eigen::Vector2d(1.0, 1.0), Eigen::Matrix3d::Identity()),
               std::invalid_argument);
}

TEST(ConsistencyBand, IsTheChiSquaredQuantilesOverTheCount) {
  const ConsistencyBand b = mean_chi2_band(1000.0, 500.0);
  const boost::math::chi_squared chi2(1000.0);
  EXPECT_DOUBLE_EQ(b.low, boost::math::quantile(chi2, 0.005) / 500.0);
  EXPECT_DOUBLE_EQ(b.high, boost::math::quantile(boost::math::complement(chi2, 0.005)) / 500.0);
  EXPECT_LT(b.low, 2.0);
  EXPECT_GT(b.high, 2.0);
  EXPECT_EQ(consistency_verdict(2.0, b), Consistency::kConsistent);
  EXPECT_EQ(consistency_verdict(b.high * 1.01, b), Consistency::kOptimistic);
  EXPECT_EQ(consistency_verdict(b.low * 0.99, b), Consistency::kPessimistic);
  EXPECT_EQ(consistency_verdict(1.0, mean_chi2_band(0.0, 10.0)), Consistency::kNoData);
  EXPECT_NEAR(divergence_threshold(1), 4.891638 * 4.891638, 1e-4);  // the 1 − 10⁻⁶ two-sided z
}

// The consistent toy: NEES ~ χ²(2) per sample at each of the 3 key times (and χ²(1) per block),
// NIS ~ χ²(1) per update. With the fixed seed every average lies in its 99 % band (a correct
// filter misses one of the 4 whole-state checks with probability ≤ 4 % over seeds; this seed is
// fixed, so the test is deterministic), and no sample crosses the 1 − 10⁻⁶ divergence threshold
// (probability ≈ 1.5·10⁻³ over the 1500 sample-key times).
TEST(Consistency, ConsistentFilterIsInsideTheBands) {
  const LinearToySystem toy(consistent_toy());
  const MonteCarloRun run = run_monte_carlo(toy, options(0, kSamples, 2));
  print("consistent", run);
  ASSERT_EQ(run.consistency.nees.size(), 3u);
  for (const NeesKeyTime& k : run.consistency.nees) {
    EXPECT_EQ(k.all.dof_total, 2 * kSamples) << k.name;
    EXPECT_EQ(k.all.verdict, Consistency::kConsistent) << k.name << " NEES " << k.all.mean;
    EXPECT_GE(k.all.mean, k.all.band.low);
    EXPECT_LE(k.all.mean, k.all.band.high);
    ASSERT_EQ(k.blocks.size(), 2u);  // p, v
    for (const NeesRow& b : k.blocks) {
      EXPECT_EQ(b.dof_total, kSamples);
      EXPECT_EQ(b.verdict, Consistency::kConsistent)
          << k.name << " block " << b.block << " " << b.mean;
    }
  }
  ASSERT_EQ(run.consistency.nis.size(), 1u);
  const NisRow& nis = run.consistency.nis.front();
  EXPECT_EQ(nis.sensor, "position_sensor");
  long updates = 0;
  for (const core::Event& e : toy.timeline().events)
    updates += e.kind == core::EventKind::kMeasurement;
  EXPECT_EQ(nis.dof_sum, static_cast<double>(updates * kSamples));  // scalar updates
  EXPECT_EQ(nis.verdict, Consistency::kConsistent) << nis.mean_per_dof;
  EXPECT_TRUE(run.consistency.diverged_samples.empty());
  EXPECT_TRUE(run.consistency.consistent());
}

// A filter told R̂ = R/4 is overconfident: its P̂ is too small for its errors and S for its
// innovations, so NEES and NIS lie above their bands ("optimistic"); told R̂ = 4R it is
// pessimistic and the NIS lies below its band.
TEST(Consistency, MistunedFilterIsFlagged) {
  LinearToyOptions over = consistent_toy();
  over.R_hat_m2 = 0.25 * over.R_m2;
  const MonteCarloRun bad = run_monte_carlo(LinearToySystem(over), options(0, kSamples, 2));
  print("R/4", bad);
  for (const NeesKeyTime& k : bad.consistency.nees) {
    EXPECT_EQ(k.all.verdict, Consistency::kOptimistic) << k.name << " NEES " << k.all.mean;
    EXPECT_GT(k.all.mean, k.all.band.high);
  }
  ASSERT_EQ(bad.consistency.nis.size(), 1u);
  EXPECT_EQ(bad.consistency.nis.front().verdict, Consistency::kOptimistic);
  EXPECT_FALSE(bad.consistency.consistent());

  LinearToyOptions under = consistent_toy();
  under.R_hat_m2 = 4.0 * under.R_m2;
  const MonteCarloRun timid = run_monte_carlo(LinearToySystem(under), options(0, kSamples, 2));
  print("4R", timid);
  EXPECT_EQ(timid.consistency.nis.front().verdict, Consistency::kPessimistic);
  EXPECT_LT(timid.consistency.nis.front().mean_per_dof, timid.consistency.nis.front().band.low);
}

// A filter told R̂ = R/100 (σ̂ = 0.1 m against 1 m): its P̂ is about 100 times too small, the
// NEES of a typical sample is ~200 against the χ²(2) 1 − 10⁻⁶ threshold 27.6, so most samples
// diverge. They are listed, and kept in the statistics (completed_samples == N).
TEST(Consistency, DivergedSamplesAreCountedNotDropped) {
  LinearToyOptions t = consistent_toy();
  t.R_hat_m2 = 0.01 * t.R_m2;
  const MonteCarloRun run = run_monte_carlo(LinearToySystem(t), options(0, 200, 2));
  print("R/100", run);
  const std::vector<long>& d = run.consistency.diverged_samples;
  EXPECT_GT(d.size(), 100u);
  EXPECT_TRUE(std::is_sorted(d.begin(), d.end()));
  EXPECT_TRUE(std::adjacent_find(d.begin(), d.end()) == d.end());
  EXPECT_EQ(run.completed_samples(), 200);
  long beyond_max = 0;
  for (const NeesKeyTime& k : run.consistency.nees) {
    beyond_max = std::max(beyond_max, k.all.beyond_threshold);
    EXPECT_LE(k.all.beyond_threshold, static_cast<long>(d.size()));
  }
  EXPECT_GT(beyond_max, 0);
  const nlohmann::ordered_json j = monte_carlo_to_json(run);
  EXPECT_EQ(j.at("consistency").at("divergence").at("diverged_samples"), d.size());
  EXPECT_EQ(j.at("consistency").at("consistent"), false);
  EXPECT_EQ(monte_carlo_from_json(j).consistency, run.consistency);
}

// The consistency sums are exact sums: any thread count, block size, shard split or resume gives
// the same sums.bin bytes (diverged list included) and the same summary.
TEST(Consistency, ShardsMergeAndResumeAreBitIdentical) {
  LinearToyOptions t = consistent_toy();
  t.R_hat_m2 = 0.05 * t.R_m2;  // some diverged samples, so the list is exercised
  const LinearToySystem toy(t);
  const MonteCarloRun whole = run_monte_carlo(toy, options(0, 300, 1, 7));
  ASSERT_FALSE(whole.consistency.diverged_samples.empty());
  const MonteCarloRun threads = run_monte_carlo(toy, options(0, 300, 3, 32));
  EXPECT_EQ(sums_bytes(threads.sums), sums_bytes(whole.sums));
  const MonteCarloRun merged = merge_monte_carlo(
      {run_monte_carlo(toy, options(130, 300, 2)), run_monte_carlo(toy, options(0, 130, 1))});
  EXPECT_EQ(sums_bytes(merged.sums), sums_bytes(whole.sums));
  EXPECT_EQ(merged.consistency, whole.consistency);

  MonteCarloCheckpoint part;
  {
    const MonteCarloRun first = run_monte_carlo(toy, options(0, 77, 2));
    part.next_sample = 77;
    part.sums = first.sums;
    part.kept = first.samples;
  }
  MonteCarloOptions o = options(0, 300, 2);
  o.resume = &part;
  const MonteCarloRun resumed = run_monte_carlo(toy, o);
  EXPECT_EQ(sums_bytes(resumed.sums), sums_bytes(whole.sums));
  EXPECT_EQ(resumed.consistency, whole.consistency);

  // The encoding round-trips, and an encoding of another version is refused with the reason.
  const std::string bytes = sums_bytes(whole.sums);
  BinaryReader r(bytes);
  EXPECT_EQ(sums_bytes(RunSums::read(r)), bytes);
  std::string old = bytes;
  const std::uint64_t v1 = 1;
  std::memcpy(old.data() + 8, &v1, sizeof v1);  // magic, then the version
  BinaryReader ro(old);
  try {
    RunSums::read(ro);
    ADD_FAILURE() << "a version-1 sums encoding was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("older lincov-mc"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lincov_mc::montecarlo
