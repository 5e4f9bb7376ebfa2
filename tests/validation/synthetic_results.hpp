#pragma once

/// @file
/// Synthetic engine results for the validation tests: a LinCov covariance Σ per key time,
/// matrix and maneuver, and "Monte Carlo" sample statistics of N Gaussian samples drawn from Σ
/// (or from a deliberately perturbed Σ) with the test's own Box–Muller on a local seeded
/// std::mt19937_64 (never std::normal_distribution, whose output is implementation-defined).

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "lincov_mc/core/engine_results.hpp"
#include "lincov_mc/montecarlo/monte_carlo.hpp"
#include "lincov_mc/validation/comparison.hpp"

namespace lincov_mc::validation::test {

/// Standard normal draws: uniforms from the top 53 bits of mt19937_64, Box–Muller pairs.
class Gauss {
 public:
  explicit Gauss(std::uint64_t seed) : engine_(seed) {}

  /// Uniform on [0, 1).
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - uniform();  // (0, 1]: log is finite
    const double u2 = uniform();
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double theta = 2.0 * std::numbers::pi * u2;
    spare_ = r * std::sin(theta);
    has_spare_ = true;
    return r * std::cos(theta);
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// Sample mean and covariance (divisor N − 1) of N draws from N(0, Σ), Σ = A Aᵀ with A from
/// the eigen-decomposition (so a positive semi-definite Σ with zero components works).
struct SampleStats {
  Eigen::VectorXd mean;
  Eigen::MatrixXd cov;
};

inline SampleStats draw_sample_stats(const Eigen::MatrixXd& sigma, int n, Gauss& g) {
  const long p = sigma.rows();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(sigma);
  const Eigen::MatrixXd a =
      eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  Eigen::MatrixXd x(p, n);
  Eigen::VectorXd z(p);
  for (int i = 0; i < n; ++i) {
    for (long k = 0; k < p; ++k) z(k) = g.normal();
    x.col(i) = a * z;
  }
  SampleStats s;
  s.mean = x.rowwise().mean();
  const Eigen::MatrixXd c = x.colwise() - s.mean;
  s.cov = (c * c.transpose()) / (n - 1.0);
  return s;
}

/// A fixed positive-definite p×p covariance with standard deviations `sigmas` and correlations
/// from a seeded random matrix.
inline Eigen::MatrixXd make_covariance(const Eigen::VectorXd& sigmas, std::uint64_t seed) {
  const long p = sigmas.size();
  Gauss g(seed);
  Eigen::MatrixXd b(p, p);
  for (long i = 0; i < p; ++i) {
    for (long j = 0; j < p; ++j) b(i, j) = g.normal();
  }
  Eigen::MatrixXd r = b * b.transpose() + Eigen::MatrixXd::Identity(p, p) * p;
  const Eigen::VectorXd d = r.diagonal().cwiseSqrt().cwiseInverse();
  r = d.asDiagonal() * r * d.asDiagonal();
  return sigmas.asDiagonal() * r * sigmas.asDiagonal();
}

/// Changes the covariance the Monte Carlo draws from: (key time or maneuver, matrix, Σ).
using Perturbation =
    std::function<void(const std::string& where, const std::string& matrix, Eigen::MatrixXd&)>;

struct Synthetic {
  core::EngineResults lincov;
  core::EngineResults mc;
  ComparisonSetup setup;
};

/// Report layout r(3), v(3); key times start, mid, burn-, end; maneuvers burn1, burn2 with
/// 3-component Δv; a 25-point grid. D_true, D_nav, P_true differ at every key time.
inline Synthetic make_synthetic(int n, std::uint64_t seed, const Perturbation& perturb = {}) {
  Synthetic s;
  s.setup.report_layout.add_vector("r", 3).add_vector("v", 3);
  s.setup.truth_layout = s.setup.report_layout;
  s.setup.nav_layout = s.setup.report_layout;
  s.setup.dv_labels = {"downrange", "crosstrack", "altitude"};
  s.setup.samples = n;
  s.setup.seed = seed;
  s.setup.scenario = "synthetic";
  s.setup.lincov_time_s = 0.25;
  s.setup.montecarlo_time_s = 40.0;
  s.lincov.engine = "lincov";
  s.mc.engine = "montecarlo";
  Gauss g(seed);

  const std::vector<std::string> keys = {"start", "mid", "burn-", "end"};
  const std::vector<double> times = {0.0, 300.0, 600.0, 1200.0};
  std::uint64_t shape = 1000;
  const auto sample = [&](const std::string& where, const std::string& matrix,
                          const Eigen::MatrixXd& sigma) {
    Eigen::MatrixXd drawn = sigma;
    if (perturb) perturb(where, matrix, drawn);
    return draw_sample_stats(drawn, n, g);
  };
  for (std::size_t k = 0; k < keys.size(); ++k) {
    core::KeyTimeResult lin{keys[k], times[k], {}};
    core::KeyTimeResult mc{keys[k], times[k], {}};
    const double grow = 1.0 + times[k] / 600.0;
    Eigen::VectorXd sig(6);
    sig << 10.0 * grow, 4.0 * grow, 6.0 * grow, 0.02 * grow, 0.01 * grow, 0.015 * grow;
    const Eigen::MatrixXd d_true = make_covariance(sig, ++shape);
    const Eigen::MatrixXd d_nav = make_covariance(0.9 * sig, ++shape);
    const Eigen::MatrixXd p_true = make_covariance(0.1 * sig, ++shape);
    lin.stats.report_D_true = d_true;
    lin.stats.report_D_nav = d_nav;
    lin.stats.report_P_true = p_true;
    lin.stats.report_mean_dx = lin.stats.report_mean_dx_hat = lin.stats.report_mean_de =
        Eigen::VectorXd::Zero(6);
    const SampleStats a = sample(keys[k], "D_true", d_true);
    const SampleStats b = sample(keys[k], "D_nav", d_nav);
    const SampleStats c = sample(keys[k], "P_true", p_true);
    mc.stats.report_D_true = a.cov;
    mc.stats.report_D_nav = b.cov;
    mc.stats.report_P_true = c.cov;
    mc.stats.report_mean_dx = a.mean;
    mc.stats.report_mean_dx_hat = b.mean;
    mc.stats.report_mean_de = c.mean;
    s.lincov.key_times.push_back(lin);
    s.mc.key_times.push_back(mc);
  }

  const std::vector<std::string> burns = {"burn1", "burn2"};
  for (std::size_t m = 0; m < burns.size(); ++m) {
    core::ManeuverResultStats lin;
    lin.name = burns[m];
    lin.t_s = 600.0 + 300.0 * m;
    const Eigen::Vector3d sig_app(0.05, 0.02, 0.03);
    lin.dv_applied_cov = make_covariance(sig_app, ++shape);
    lin.dv_commanded_cov = make_covariance(0.8 * sig_app, ++shape);
    lin.dv_applied_mean = lin.dv_commanded_mean = Eigen::VectorXd::Zero(3);
    core::ManeuverResultStats mc = lin;
    const SampleStats a = sample(burns[m], "dv_applied", lin.dv_applied_cov);
    const SampleStats c = sample(burns[m], "dv_commanded", lin.dv_commanded_cov);
    mc.dv_applied_cov = a.cov;
    mc.dv_applied_mean = a.mean;
    mc.dv_commanded_cov = c.cov;
    mc.dv_commanded_mean = c.mean;
    s.lincov.maneuvers.push_back(lin);
    s.mc.maneuvers.push_back(mc);
  }

  // Time histories from N samples per grid point.
  const Eigen::MatrixXd base =
      make_covariance((Eigen::VectorXd(6) << 10.0, 4.0, 6.0, 0.02, 0.01, 0.015).finished(), 77);
  for (int i = 0; i < 25; ++i) {
    const double t = 50.0 * i;
    const double f = (1.0 + t / 600.0) * (1.0 + t / 600.0);
    core::GridPointResult lin;
    lin.t_s = t;
    lin.report_D_true = f * base;
    lin.report_D_nav = 0.81 * f * base;
    lin.report_P_true = 0.01 * f * base;
    lin.report_P_hat = lin.report_P_true;
    core::GridPointResult mc = lin;
    mc.report_D_true = draw_sample_stats(lin.report_D_true, n, g).cov;
    mc.report_D_nav = draw_sample_stats(lin.report_D_nav, n, g).cov;
    mc.report_P_true = draw_sample_stats(lin.report_P_true, n, g).cov;
    s.lincov.grid.push_back(lin);
    s.mc.grid.push_back(mc);
  }
  return s;
}

/// Scales component `c` of Σ by `f` in σ (variance by f²), keeping the correlations.
inline void scale_component(Eigen::MatrixXd& sigma, int c, double f) {
  sigma.row(c) *= f;
  sigma.col(c) *= f;
}

/// A factor A with A Aᵀ = Σ (eigen-decomposition, so a singular Σ works).
inline Eigen::MatrixXd covariance_factor(const Eigen::MatrixXd& sigma) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(sigma);
  return eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

/// Per-sample records shaped like a Monte Carlo's for `s` — one KeyTimeSample per key time, one
/// ManeuverSample per maneuver, one GridSample per grid point — with `count` samples drawn from
/// the LinCov covariances. For the report's pictures (trajectories, scatter, histograms): the
/// "Monte Carlo" statistics of make_synthetic() are drawn separately, not from these.
inline std::vector<montecarlo::SampleRecord> make_sample_records(const Synthetic& s, int count,
                                                                 std::uint64_t seed) {
  Gauss g(seed);
  const auto draw = [&g](const Eigen::MatrixXd& a) {
    Eigen::VectorXd z(a.cols());
    for (long k = 0; k < z.size(); ++k) z(k) = g.normal();
    return Eigen::VectorXd(a * z);
  };
  std::vector<std::array<Eigen::MatrixXd, 3>> key, grid;
  for (const auto& k : s.lincov.key_times) {
    key.push_back({covariance_factor(k.stats.report_D_true),
                   covariance_factor(k.stats.report_D_nav),
                   covariance_factor(k.stats.report_P_true)});
  }
  for (const auto& p : s.lincov.grid) {
    grid.push_back({covariance_factor(p.report_D_true), covariance_factor(p.report_D_nav),
                    covariance_factor(p.report_P_true)});
  }
  std::vector<Eigen::MatrixXd> dv;
  for (const auto& m : s.lincov.maneuvers) dv.push_back(covariance_factor(m.dv_applied_cov));
  std::vector<montecarlo::SampleRecord> out(count);
  for (int i = 0; i < count; ++i) {
    auto& r = out[i];
    r.index = i;
    for (const auto& a : key)
      r.key_times.push_back({{}, {}, {}, draw(a[0]), draw(a[1]), draw(a[2])});
    for (const auto& a : dv) r.maneuvers.push_back({draw(a), draw(a)});
    for (const auto& a : grid) r.grid.push_back({draw(a[0]), draw(a[1]), draw(a[2])});
  }
  return out;
}

}  // namespace lincov_mc::validation::test
