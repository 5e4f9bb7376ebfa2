// Tests of the counter-based random streams (montecarlo/random_streams.hpp).
//
// Moment bounds: for N independent draws an estimator with standard deviation s_N is within 5 s_N
// of its expectation with probability 1 − 5.7e-7 (normal approximation, N = 1e6 makes it exact
// enough); the seeds are fixed, so the tests are deterministic and the bound says how unlikely a
// correct generator is to fail on a new seed. Standard normal: mean s_N = 1/√N, variance
// √(2/N), skewness √(6/N), excess kurtosis √(24/N), tail fraction P(|z| > 3) = 0.0027 with
// √(p(1−p)/N). Uniform on (0, 1]: mean √(1/12)/√N, variance √((1/80 − 1/144)/N).

#include "lincov_mc/montecarlo/random_streams.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <vector>

namespace lincov_mc::montecarlo {
namespace {

constexpr std::uint64_t kSeed = 20260314;
constexpr int kMillion = 1000000;

TEST(RandomStreams, NormalMomentsOfAMillionDraws) {
  SampleDraws draws(kSeed, 7);
  const Eigen::VectorXd z = draws.normal(0, kMillion);
  const double n = static_cast<double>(z.size());
  const double mean = z.mean();
  const Eigen::ArrayXd d = z.array() - mean;
  const double var = d.square().sum() / (n - 1.0);
  const double skew = d.cube().sum() / n / std::pow(var, 1.5);
  const double kurt = d.square().square().sum() / n / (var * var);
  const double tail = static_cast<double>((z.array().abs() > 3.0).count()) / n;
  const double p3 = 0.0026997960632601866;  // P(|z| > 3)
  EXPECT_LT(std::abs(mean), 5.0 / std::sqrt(n)) << mean;
  EXPECT_LT(std::abs(var - 1.0), 5.0 * std::sqrt(2.0 / n)) << var;
  EXPECT_LT(std::abs(skew), 5.0 * std::sqrt(6.0 / n)) << skew;
  EXPECT_LT(std::abs(kurt - 3.0), 5.0 * std::sqrt(24.0 / n)) << kurt;
  EXPECT_LT(std::abs(tail - p3), 5.0 * std::sqrt(p3 * (1.0 - p3) / n)) << tail;
  EXPECT_TRUE(z.allFinite());
  std::printf("normal: mean %.6f var %.6f skew %.6f kurt %.6f tail3 %.6f\n", mean, var, skew, kurt,
              tail);
}

// The shape of the distribution, tails included: Pearson's χ² of a million draws in 100 bins of
// probability 1/100 each, the two outer ones split at |z| = 3, 3.44, 3.8 and 4.2 (expected counts
// down to 13). Under a correct generator the statistic is χ² with (bins − 1) degrees of freedom;
// the bound is its 1 − 1e-6 quantile, so a correct generator fails on a new seed with probability
// 1e-6. The moments above miss a generator wrong in a narrow band or beyond 3.8 σ (each such bin
// is then off by far more than its √count): clamping every |z| > 3.8 to 3.5 moves the kurtosis by
// 0.014, inside its bound (0.024), and fails this test.
TEST(RandomStreams, NormalShapeOfAMillionDrawsIncludingTheTails) {
  SampleDraws draws(kSeed, 8);
  const Eigen::VectorXd z = draws.normal(3, kMillion);
  const boost::math::normal unit;
  std::vector<double> edges;  // ascending, inner edges only
  for (const double t : {-4.2, -3.8, -3.44, -3.0}) edges.push_back(t);
  for (int k = 1; k < 100; ++k) edges.push_back(boost::math::quantile(unit, k / 100.0));
  for (const double t : {3.0, 3.44, 3.8, 4.2}) edges.push_back(t);
  std::sort(edges.begin(), edges.end());
  std::vector<double> count(edges.size() + 1, 0.0);
  for (Eigen::Index i = 0; i < z.size(); ++i) {
    const auto bin = std::upper_bound(edges.begin(), edges.end(), z(i)) - edges.begin();
    count[static_cast<std::size_t>(bin)] += 1.0;
  }
  const double n = static_cast<double>(z.size());
  double chi2 = 0.0;
  double smallest_expected = n;
  for (std::size_t b = 0; b < count.size(); ++b) {
    const double lo = b == 0 ? 0.0 : boost::math::cdf(unit, edges[b - 1]);
    const double hi = b == edges.size() ? 1.0 : boost::math::cdf(unit, edges[b]);
    const double expected = n * (hi - lo);
    smallest_expected = std::min(smallest_expected, expected);
    chi2 += (count[b] - expected) * (count[b] - expected) / expected;
  }
  const double dof = static_cast<double>(count.size() - 1);
  const double bound =
      boost::math::quantile(boost::math::complement(boost::math::chi_squared(dof), 1e-6));
  std::printf("normal shape: chi2 %.1f in %zu bins (bound %.1f, smallest expected count %.1f)\n",
              chi2, count.size(), bound, smallest_expected);
  EXPECT_GT(smallest_expected, 5.0);
  EXPECT_LT(chi2, bound);
}

TEST(RandomStreams, UniformMomentsOfAMillionDraws) {
  SampleDraws draws(kSeed, 7);
  const Eigen::VectorXd u = draws.uniform(0, kMillion);
  const double n = static_cast<double>(u.size());
  EXPECT_GT(u.minCoeff(), 0.0);
  EXPECT_LE(u.maxCoeff(), 1.0);
  const double mean = u.mean();
  const double var = (u.array() - mean).square().sum() / (n - 1.0);
  EXPECT_LT(std::abs(mean - 0.5), 5.0 * std::sqrt(1.0 / 12.0 / n)) << mean;
  EXPECT_LT(std::abs(var - 1.0 / 12.0), 5.0 * std::sqrt((1.0 / 80.0 - 1.0 / 144.0) / n)) << var;
  std::printf("uniform: mean %.6f var %.6f (1/12 = %.6f)\n", mean, var, 1.0 / 12.0);
}

TEST(RandomStreams, DrawIsAPureFunctionOfSeedSampleStreamIndex) {
  SampleDraws a(kSeed, 3);
  SampleDraws b(kSeed, 3);
  const Eigen::VectorXd za = a.normal(2, 37);
  EXPECT_TRUE(za == b.normal(2, 37));
  for (int k = 0; k < 37; ++k) {
    EXPECT_EQ(za(k), normal_draw(kSeed, 3, 2, static_cast<std::uint64_t>(k))) << k;
  }
  EXPECT_EQ(a.normals_used(2), 37u);
  // Chunking does not matter: 5 + 1 + 31 draws equal one request of 37.
  SampleDraws c(kSeed, 3);
  Eigen::VectorXd chunked(37);
  chunked << c.normal(2, 5), c.normal(2, 1), c.normal(2, 31);
  EXPECT_TRUE(chunked == za);
  // normal_into() (the Monte Carlo's step loop) gives the same draws, in chunks of every offset
  // within a block, into a dynamic segment and into a fixed-size vector.
  SampleDraws d(kSeed, 3);
  Eigen::VectorXd into = Eigen::VectorXd::Zero(37);
  d.normal_into(2, into.segment(0, 2));
  d.normal_into(2, into.segment(2, 7));
  Eigen::Vector3d three;
  d.normal_into(2, three);
  into.segment<3>(9) = three;
  d.normal_into(2, into.segment(12, 25));
  EXPECT_TRUE(into == za);
  EXPECT_EQ(d.normals_used(2), 37u);
  // The interface's default normal_into() copies normal(): the same values.
  struct Wrapped final : core::RandomDraws {
    SampleDraws inner{kSeed, 3};
    Eigen::VectorXd normal(int stream, int n) override { return inner.normal(stream, n); }
  } w;
  Eigen::VectorXd via_default(37);
  w.core::RandomDraws::normal_into(2, via_default);
  EXPECT_TRUE(via_default == za);
  // normal_into_needed() (the process noise, whose random constants' draws are unused): every
  // needed draw equal to normal_into()'s at its index, the others 0, the stream advanced alike,
  // with chunks that start at every offset of a block and pairs of a block needed in part, whole
  // or not at all; the draws after it unmoved.
  SampleDraws e(kSeed, 3);
  std::vector<char> needed(37, 0);
  for (const int k : {0, 3, 4, 5, 9, 10, 11, 17, 22, 23, 30, 36})
    needed[static_cast<std::size_t>(k)] = 1;
  Eigen::VectorXd sel = Eigen::VectorXd::Constant(37, 99.0);
  const std::vector<char> first(needed.begin(), needed.begin() + 5);
  const std::vector<char> second(needed.begin() + 5, needed.begin() + 13);
  const std::vector<char> rest(needed.begin() + 13, needed.end());
  e.normal_into_needed(2, sel.segment(0, 5), first);
  e.normal_into_needed(2, sel.segment(5, 8), second);
  e.normal_into_needed(2, sel.segment(13, 24), rest);
  EXPECT_EQ(e.normals_used(2), 37u);
  for (int k = 0; k < 37; ++k) {
    EXPECT_EQ(sel(k), needed[static_cast<std::size_t>(k)] != 0 ? za(k) : 0.0) << "draw " << k;
  }
  EXPECT_EQ(e.normal(2, 1)(0), normal_draw(kSeed, 3, 2, 37));
  EXPECT_THROW(e.normal_into_needed(2, sel.segment(0, 3), first), std::invalid_argument);
  // The interface's default draws them all.
  Eigen::VectorXd default_needed(5);
  w.inner = SampleDraws(kSeed, 3);
  w.core::RandomDraws::normal_into_needed(2, default_needed, first);
  EXPECT_TRUE(default_needed == za.head(5));
  // Different sample, seed or stream: different draws.
  EXPECT_NE(normal_draw(kSeed, 4, 2, 0), za(0));
  EXPECT_NE(normal_draw(kSeed + 1, 3, 2, 0), za(0));
  EXPECT_NE(normal_draw(kSeed, 3, 1, 0), za(0));
  const Eigen::VectorXd u = SampleDraws(kSeed, 3).uniform(2, 9);
  for (int k = 0; k < 9; ++k)
    EXPECT_EQ(u(k), uniform_draw(kSeed, 3, 2, static_cast<std::uint64_t>(k)));
}

TEST(RandomStreams, AddingAStreamLeavesTheOthersUnchanged) {
  SampleDraws alone(kSeed, 11);
  const Eigen::VectorXd s0 = alone.normal(0, 100);
  const Eigen::VectorXd s1 = alone.normal(1, 100);
  // The same streams read interleaved with a new stream (5) and the engine's initial-state
  // streams.
  SampleDraws mixed(kSeed, 11);
  Eigen::VectorXd m0(100);
  Eigen::VectorXd m1(100);
  for (int k = 0; k < 100; ++k) {
    mixed.normal(5, 3);
    m1(k) = mixed.normal(1, 1)(0);
    mixed.normal(kStreamInitialDispersion, 2);
    m0(k) = mixed.normal(0, 1)(0);
    mixed.uniform(0, 1);
  }
  EXPECT_TRUE(m0 == s0);
  EXPECT_TRUE(m1 == s1);
}

TEST(RandomStreams, StreamsAndSamplesAreUncorrelated) {
  // Sample correlation of independent streams: |r| < 5/√N (N = 2e5).
  const int n = 200000;
  SampleDraws draws(kSeed, 0);
  const Eigen::VectorXd a = draws.normal(0, n);
  const Eigen::VectorXd b = draws.normal(1, n);
  const Eigen::VectorXd c = SampleDraws(kSeed, 1).normal(0, n);
  const Eigen::VectorXd d = draws.normal(kStreamInitialKnowledge, n);
  auto corr = [](const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
    const Eigen::ArrayXd dx = x.array() - x.mean();
    const Eigen::ArrayXd dy = y.array() - y.mean();
    return (dx * dy).sum() / std::sqrt(dx.square().sum() * dy.square().sum());
  };
  const double bound = 5.0 / std::sqrt(static_cast<double>(n));
  EXPECT_LT(std::abs(corr(a, b)), bound);
  EXPECT_LT(std::abs(corr(a, c)), bound);
  EXPECT_LT(std::abs(corr(a, d)), bound);
  // Lag-1 correlation within a stream (adjacent draws share a Philox block).
  EXPECT_LT(std::abs(corr(a.head(n - 1), a.tail(n - 1))), bound);
}

TEST(RandomStreams, OneSampleReplaysAlone) {
  // Sample 41's draws are the same whether samples 0..99 are drawn in a loop or 41 alone.
  Eigen::VectorXd in_loop;
  for (std::uint64_t i = 0; i < 100; ++i) {
    SampleDraws draws(kSeed, i);
    const Eigen::VectorXd z = draws.normal(kStreamInitialDispersion, 7);
    if (i == 41) in_loop = z;
  }
  SampleDraws alone(kSeed, 41);
  EXPECT_TRUE(alone.normal(kStreamInitialDispersion, 7) == in_loop);
}

TEST(RandomStreams, RejectsNegativeStreamsAndCounts) {
  SampleDraws draws(kSeed, 0);
  EXPECT_THROW(draws.normal(-1, 1), std::invalid_argument);
  EXPECT_THROW(draws.normal(0, -1), std::invalid_argument);
  EXPECT_THROW(normal_draw(kSeed, 0, -2, 0), std::invalid_argument);
  EXPECT_EQ(draws.normal(0, 0).size(), 0);
}

}  // namespace
}  // namespace lincov_mc::montecarlo
