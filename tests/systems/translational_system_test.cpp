// The translational 3-DOF closed-loop system: its methods, its Jacobian structs (hand-written vs
// autodiff), an exact CW covariance check, and Monte Carlo vs LinCov agreement.

#include "lincov_mc/systems/translational_system.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "../support/forwarding_system.hpp"
#include "compare_runs.hpp"
#include "lincov_mc/core/closed_loop_driver.hpp"
#include "lincov_mc/core/jacobian_check.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/montecarlo/monte_carlo.hpp"
#include "lincov_mc/validation/comparison.hpp"
#include "lincov_mc/validation/statistics.hpp"
#include "test_support.hpp"

namespace lincov_mc::systems {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

/// Records the reference states the engines linearize about.
class Recorder final : public core::FlightObserver {
 public:
  explicit Recorder(const core::ClosedLoopSystem& sys) : sys_(sys) {}
  void before_step(const core::ClosedLoopState& s, double /*t_end*/) override {
    if (step_++ % 97 == 0) steps.push_back(s);
  }
  void before_measurement(const core::ClosedLoopState& s, int /*sensor*/) override {
    if (meas_++ % 9 == 0) measurements.push_back(s);
  }
  void before_maneuver(const core::ClosedLoopState& s, int m) override {
    maneuvers.push_back(s);
    maneuver_ids.push_back(m);
  }
  void at_key_time(const core::ClosedLoopState& s, int key) override {
    keys[sys_.timeline().key_time_names[static_cast<std::size_t>(key)]] = s;
  }
  std::vector<core::ClosedLoopState> steps, measurements, maneuvers;
  std::vector<int> maneuver_ids;
  std::map<std::string, core::ClosedLoopState> keys;

 private:
  const core::ClosedLoopSystem& sys_;
  long step_ = 0;
  long meas_ = 0;
};

TEST(TranslationalSystem, ReferenceFlightLandsAtTheAimPoint) {
  for (truth::TranslationalDynamics dyn :
       {truth::TranslationalDynamics::kTwoBodyJ2, truth::TranslationalDynamics::kCw}) {
    TranslationalOptions o = translational_example_a_options();
    o.dynamics = dyn;
    const TranslationalSystem sys(o);
    core::ClosedLoopState s = sys.reference_initial_state();
    Recorder rec(sys);
    core::fly(sys, s, nullptr, rec);
    ASSERT_TRUE(rec.keys.count("arrival-"));
    const VectorXd rel = sys.report_truth(rec.keys["arrival-"].x);
    const double miss = (rel.head<3>() - Vector3d(-10.0, 0.0, 0.0)).norm();
    const VectorXd rel_end = sys.report_truth(rec.keys["end"].x);
    std::printf(
        "[ translational ] %s reference: arrival miss %.4f m, |v| after null %.2e m/s,"
        " rejected %g\n",
        dyn == truth::TranslationalDynamics::kCw ? "CW" : "J2", miss,
        sys.report_truth(rec.keys["arrival+"].x).tail<3>().norm(), s.discrete(0));
    EXPECT_EQ(rec.maneuvers.size(), 3u);
    EXPECT_EQ(s.discrete(0), 0.0);  // no residual rejected on the reference
    // CW targeting flown by a two-body + J2 filter against two-body + J2 (or CW) truth, with a
    // midcourse 5 min out: the CW targeting error of a 1.3-km transfer is decimetres.
    EXPECT_LT(miss, 1.0);
    EXPECT_LT((rel_end.head<3>() - Vector3d(-10.0, 0.0, 0.0)).norm(), 5.0);
  }
}

/// Records x̂ − M(x) at every measurement and maneuver of a flight.
class NavErrorRecorder final : public core::FlightObserver {
 public:
  explicit NavErrorRecorder(const core::ClosedLoopSystem& sys) : sys_(sys) {}
  void before_measurement(const core::ClosedLoopState& s, int /*sensor*/) override { note(s); }
  void before_maneuver(const core::ClosedLoopState& s, int /*m*/) override { note(s); }
  double max_rel_r_m = 0.0;
  double max_rel_v_m_per_s = 0.0;
  int count = 0;

 private:
  void note(const core::ClosedLoopState& s) {
    const VectorXd e = sys_.report_nav(s.x_hat) - sys_.report_truth(s.x);
    max_rel_r_m = std::max(max_rel_r_m, e.head<3>().norm());
    max_rel_v_m_per_s = std::max(max_rel_v_m_per_s, e.tail<3>().norm());
    ++count;
  }
  const core::ClosedLoopSystem& sys_;
};

// LinCov linearizes about a reference on which the filter's estimate IS the truth (x̂̄ = M x̄,
// Eq. 37): with the truth's own two-body + J2 model and RK4 step, the flight computer's error on
// the noise-free reference stays at rounding (1e-9 m of 6.8e6 m coordinates), not the decimetres a
// CW filter would leave (docs/models/translational.md).
TEST(TranslationalSystem, ReferenceNavigationErrorIsRounding) {
  const TranslationalSystem sys;
  core::ClosedLoopState s = sys.reference_initial_state();
  NavErrorRecorder rec(sys);
  core::fly(sys, s, nullptr, rec);
  std::printf("[ translational ] reference nav error: %.2e m, %.2e m/s over %d events\n",
              rec.max_rel_r_m, rec.max_rel_v_m_per_s, rec.count);
  EXPECT_GT(rec.count, 180);
  EXPECT_LT(rec.max_rel_r_m, 1e-6);
  EXPECT_LT(rec.max_rel_v_m_per_s, 1e-8);
}

TEST(TranslationalSystem, HandWrittenAndAutodiffJacobianStructsAgree) {
  const TranslationalSystem sys;
  core::ClosedLoopState s = sys.reference_initial_state();
  Recorder rec(sys);
  core::fly(sys, s, nullptr, rec);
  core::JacobianCheckOptions opt;
  opt.rel_tol = 1e-9;
  core::JacobianCheckResult total;
  auto cmp = [&](const std::string& what, const MatrixXd& a, const MatrixXd& h) {
    ASSERT_EQ(a.rows(), h.rows()) << what;
    ASSERT_EQ(a.cols(), h.cols()) << what;
    if (a.size() == 0) return;
    const core::JacobianCheckResult r = core::compare_jacobians(what, a, h, opt);
    EXPECT_TRUE(r.pass) << core::format_jacobian_check_line(r);
    core::accumulate(total, r);
  };
  const auto H = core::JacobianSource::kHandWritten;
  const auto A = core::JacobianSource::kAutodiff;
  ASSERT_GE(rec.steps.size(), 19u);
  for (const core::ClosedLoopState& r : rec.steps) {
    const core::ContinuousJacobians a = sys.continuous_jacobians(r, A);
    const core::ContinuousJacobians h = sys.continuous_jacobians(r, H);
    cmp("F_x", a.F_x, h.F_x);
    cmp("F_hat_xhat", a.F_hat_xhat, h.F_hat_xhat);
    // n_u = n_y = 0: empty, of the same shape (cmp() checks the shape first).
    cmp("F_u", a.F_u, h.F_u);
    cmp("G_hat_xhat", a.G_hat_xhat, h.G_hat_xhat);
    cmp("F_hat_u", a.F_hat_u, h.F_hat_u);
    cmp("F_hat_y", a.F_hat_y, h.F_hat_y);
    cmp("C_x", a.C_x, h.C_x);
    EXPECT_EQ(a.S_w, h.S_w);
    EXPECT_EQ(a.S_hat_w, h.S_hat_w);
    cmp("M_x", sys.nav_map_jacobian(r, A), sys.nav_map_jacobian(r, H));
    cmp("R_x", sys.report_jacobians(r, A).R_x, sys.report_jacobians(r, H).R_x);
    cmp("R_hat_xhat", sys.report_jacobians(r, A).R_hat_xhat, sys.report_jacobians(r, H).R_hat_xhat);
  }
  ASSERT_GE(rec.measurements.size(), 20u);
  for (const core::ClosedLoopState& r : rec.measurements) {
    const core::MeasurementJacobians a = sys.measurement_jacobians(r, 0, A);
    const core::MeasurementJacobians h = sys.measurement_jacobians(r, 0, H);
    cmp("H_x", a.H_x, h.H_x);
    cmp("H_hat_xhat", a.H_hat_xhat, h.H_hat_xhat);
    // K̂ is not a Jacobian but derived from Ĥ and P̂: K̂ = P̂Ĥᵀ(ĤP̂Ĥᵀ + R)⁻¹ amplifies Ĥ's
    // 1e-16 rounding difference by the condition of ĤP̂Ĥᵀ + R (range variance 0.1 m² beside
    // angle variances ~1e-8, and the object's 1e5 m² prior): 1e-9 is reached, 1e-7 bounds it.
    core::JacobianCheckOptions gain_opt = opt;
    gain_opt.rel_tol = 1e-7;
    const core::JacobianCheckResult g =
        core::compare_jacobians("K_hat", a.K_hat, h.K_hat, gain_opt);
    EXPECT_TRUE(g.pass) << core::format_jacobian_check_line(g);
  }
  for (std::size_t i = 0; i < rec.maneuvers.size(); ++i) {
    const core::ManeuverJacobians a =
        sys.maneuver_jacobians(rec.maneuvers[i], rec.maneuver_ids[i], A);
    const core::ManeuverJacobians h =
        sys.maneuver_jacobians(rec.maneuvers[i], rec.maneuver_ids[i], H);
    cmp("D_x", a.D_x, h.D_x);
    cmp("D_du", a.D_du, h.D_du);
    cmp("DeltaG_hat_xhat", a.DeltaG_hat_xhat, h.DeltaG_hat_xhat);
    cmp("D_hat_xhat", a.D_hat_xhat, h.D_hat_xhat);
    cmp("D_hat_du", a.D_hat_du, h.D_hat_du);
    cmp("D_hat_dy", a.D_hat_dy, h.D_hat_dy);
    cmp("DeltaC_x", a.DeltaC_x, h.DeltaC_x);
    cmp("S_deta", a.S_deta, h.S_deta);
    cmp("dv_com_xhat", a.dv_com_xhat, h.dv_com_xhat);
    cmp("S_dw", a.S_dw, h.S_dw);
    cmp("dv_app_x", a.dv_app_x, h.dv_app_x);
    cmp("dv_app_xhat", a.dv_app_xhat, h.dv_app_xhat);
    cmp("dv_app_noise", a.dv_app_noise, h.dv_app_noise);
  }
  std::printf("[ translational ] hand vs autodiff: %d matrices, max rel error %.2e\n", total.points,
              total.max_rel_error);
}

// No navigation, no maneuvers, CW truth: LinCov's D_true of the relative state must be
// Φ(T) D₀ Φ(T)ᵀ + Qd(T) with Qd the closed-form CW process-noise integral (relative PSD 2q).
TEST(TranslationalSystem, CwNoNavigationMatchesClosedFormCovariance) {
  TranslationalOptions o = translational_example_a_options();
  o.dynamics = truth::TranslationalDynamics::kCw;
  o.measurement_interval_s = 0.0;
  o.maneuvers.clear();
  o.accel_psd_per_vehicle = 1e-8;  // large, so the noise term matters at 1e-8
  const TranslationalSystem sys(o);
  const lincov::LinCovResults lc = lincov::run_lincov(sys);
  const core::KeyTimeResult* end = nullptr;
  for (const core::KeyTimeResult& k : lc.key_times) {
    if (k.name == "end") end = &k;
  }
  ASSERT_NE(end, nullptr);
  const double T = o.duration_s;
  const double n = sys.mean_motion();
  const Eigen::Matrix<double, 6, 6> Phi = core::cw_stm(n, T);
  Eigen::Matrix<double, 6, 6> D0 = Eigen::Matrix<double, 6, 6>::Zero();
  D0.diagonal() << o.sigma_rel_r_m.cwiseAbs2(), o.sigma_rel_v_m_per_s.cwiseAbs2();
  const MatrixXd expected =
      Phi * D0 * Phi.transpose() +
      core::cw_process_noise(n, T, Vector3d::Constant(2.0 * o.accel_psd_per_vehicle));
  EXPECT_TRUE(testing::CompareMatrices(end->stats.report_D_true, expected, 1e-8,
                                       testing::MatrixCompareType::kNormRelative));
  // Per diagonal entry, relative.
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(end->stats.report_D_true(i, i) / expected(i, i), 1.0, 1e-8) << i;
  }
}

/// s/σ interval for a sample σ about the sample mean (N−1 dof) at two-sided level 1 − alpha.
std::pair<double, double> sigma_ratio_interval(long n, double alpha) {
  const boost::math::chi_squared chi(static_cast<double>(n - 1));
  return {std::sqrt(boost::math::quantile(chi, alpha / 2) / (n - 1)),
          std::sqrt(boost::math::quantile(chi, 1 - alpha / 2) / (n - 1))};
}

// Monte Carlo (EKF, two-body + J2 truth) against LinCov on the same system.
// Bound: every diagonal σ of report D_true and P_true at 4 key times (48 rows) and of the applied
// Δv of 3 maneuvers (9 rows) must have s/σ inside its chi-square interval for N samples (N − 1
// dof, about the sample mean), at a family-wise level of 1 % split over the 57 rows (Bonferroni).
/// Runs both engines; checks the diagonal σ of report D_true (always), P_true (at the key times
/// in `p_true_keys`) and the applied Δv of each maneuver.
void expect_monte_carlo_agrees(const TranslationalOptions& options,
                               const std::vector<std::string>& p_true_keys) {
  const TranslationalSystem sys(options);
  const lincov::LinCovResults lc = lincov::run_lincov(sys);
  montecarlo::MonteCarloOptions mo;
  mo.seed = 20261214;
  mo.end_sample = 300;
  mo.threads = 2;
  mo.kept_samples = 0;
  const montecarlo::MonteCarloRun mc = montecarlo::run_monte_carlo(sys, mo);
  const long N = mc.sample_count();
  const int rows = 4 * 6 + static_cast<int>(p_true_keys.size()) * 6 + 9;
  const auto [lo, hi] = sigma_ratio_interval(N, 0.01 / rows);
  std::printf(
      "[ translational ] N = %ld, s/sigma interval [%.3f, %.3f], MC %.1f s, LinCov %.3f s\n", N, lo,
      hi, mc.timing_s, lc.timing_s);
  int checked = 0;
  double worst = 1.0;
  auto check = [&](const std::string& what, double var_lc, double var_mc) {
    const double ratio = std::sqrt(var_mc / var_lc);
    ++checked;
    if (std::abs(std::log(ratio)) > std::abs(std::log(worst))) worst = ratio;
    EXPECT_TRUE(ratio >= lo && ratio <= hi)
        << what << ": LinCov sigma " << std::sqrt(var_lc) << ", MC sigma " << std::sqrt(var_mc)
        << ", ratio " << ratio << " outside [" << lo << ", " << hi << "]";
  };
  const char* labels[6] = {"r.x", "r.y", "r.z", "v.x", "v.y", "v.z"};
  for (const std::string key : {"transfer-", "midcourse-", "arrival-", "end"}) {
    const core::KeyTimeResult* a = nullptr;
    const core::KeyTimeResult* b = nullptr;
    for (const auto& k : lc.key_times)
      if (k.name == key) a = &k;
    for (const auto& k : mc.results.key_times)
      if (k.name == key) b = &k;
    ASSERT_TRUE(a && b) << key;
    for (int i = 0; i < 6; ++i) {
      check(key + " D_true " + labels[i], a->stats.report_D_true(i, i),
            b->stats.report_D_true(i, i));
      if (std::find(p_true_keys.begin(), p_true_keys.end(), key) != p_true_keys.end()) {
        check(key + " P_true " + labels[i], a->stats.report_P_true(i, i),
              b->stats.report_P_true(i, i));
      }
    }
    std::printf(
        "[ translational ] %-10s 3sigma D_true r (LinCov | MC): %.3f %.3f %.3f | %.3f %.3f %.3f m;"
        " P_true r: %.3f %.3f %.3f | %.3f %.3f %.3f m\n",
        key.c_str(), 3 * std::sqrt(a->stats.report_D_true(0, 0)),
        3 * std::sqrt(a->stats.report_D_true(1, 1)), 3 * std::sqrt(a->stats.report_D_true(2, 2)),
        3 * std::sqrt(b->stats.report_D_true(0, 0)), 3 * std::sqrt(b->stats.report_D_true(1, 1)),
        3 * std::sqrt(b->stats.report_D_true(2, 2)), 3 * std::sqrt(a->stats.report_P_true(0, 0)),
        3 * std::sqrt(a->stats.report_P_true(1, 1)), 3 * std::sqrt(a->stats.report_P_true(2, 2)),
        3 * std::sqrt(b->stats.report_P_true(0, 0)), 3 * std::sqrt(b->stats.report_P_true(1, 1)),
        3 * std::sqrt(b->stats.report_P_true(2, 2)));
  }
  ASSERT_EQ(lc.maneuvers.size(), 3u);
  ASSERT_EQ(mc.results.maneuvers.size(), 3u);
  for (std::size_t m = 0; m < 3; ++m) {
    const auto& a = lc.maneuvers[m];
    const auto& b = mc.results.maneuvers[m];
    for (int i = 0; i < 3; ++i) {
      check(a.name + " dv_applied " + std::to_string(i), a.dv_applied_cov(i, i),
            b.dv_applied_cov(i, i));
    }
    std::printf(
        "[ translational ] %-10s 3sigma dv applied (LinCov | MC): %.4f %.4f %.4f | %.4f %.4f %.4f "
        "m/s\n",
        a.name.c_str(), 3 * std::sqrt(a.dv_applied_cov(0, 0)),
        3 * std::sqrt(a.dv_applied_cov(1, 1)), 3 * std::sqrt(a.dv_applied_cov(2, 2)),
        3 * std::sqrt(b.dv_applied_cov(0, 0)), 3 * std::sqrt(b.dv_applied_cov(1, 1)),
        3 * std::sqrt(b.dv_applied_cov(2, 2)));
  }
  EXPECT_EQ(checked, rows);
  std::printf("[ translational ] worst s/sigma %.4f over %d rows\n", worst, checked);
}

// Two-body + J2 truth and filter, EKF, Table-1 execution and sensor errors (initial relative
// errors scaled, docs/models/translational.md): D_true, P_true and Δv at every key time, N = 300
// (the fast check; the N = 2000 campaign over seeds is CompareOnTheScenario... below).
TEST(TranslationalSystem, MonteCarloEkfAgreesWithLinCov) {
  expect_monte_carlo_agrees(translational_example_a_options(),
                            {"transfer-", "midcourse-", "arrival-", "end"});
}

/// A system that is `base` in everything but one thing LinCov is told: the truth's sensor noise
/// covariance R_ν scaled by `r_scale` (the "noise scaling" bug the comparison must catch).
class MisreportedNoiseSystem final : public ::lincov_mc::test::ForwardingSystem {
 public:
  MisreportedNoiseSystem(const core::ClosedLoopSystem& base, double r_scale)
      : ForwardingSystem(base), r_scale_(r_scale) {}
  core::MeasurementJacobians measurement_jacobians(const core::ClosedLoopState& r, int k,
                                                   core::JacobianSource j) const override {
    core::MeasurementJacobians J = base().measurement_jacobians(r, k, j);
    J.R_nu *= r_scale_;
    return J;
  }

 private:
  double r_scale_;
};

validation::Comparison compare_runs(const core::ClosedLoopSystem& sys,
                                    const lincov::LinCovResults& lc,
                                    const montecarlo::MonteCarloRun& mc, std::uint64_t seed,
                                    const char* what) {
  return test::compare_runs(sys, lc, mc, seed, "translational", "translational", what);
}

// The campaign, as the scenario file runs it (translational.toml is exactly
// translational_example_a_options(), TranslationalScenario test): N = 2000 for three seeds.
// Each verdict is Bonferroni at 1 % over its ~150 rows, so a correct LinCov passes a seed with
// probability ≥ 0.99. The 95 % share is counted over the distinct rows (ComparisonRow::same_as)
// and pooled over the seeds (independent samples): P(X ≥ pooled count) < 0.001 under
// Binomial(pooled rows, 0.05) would be a 0.1 % event for independent rows. Rows of one seed stay
// correlated (a dispersion at two key times, applied and commanded Δv), which widens the count's
// spread beyond the binomial's — measured per seed: 5, 1 and 14 of 91 (expected 4.5) — so the
// per-seed binomial P is printed, not bounded.
// Then LinCov told a sensor noise variance ×0.5 (σ ×0.71) must fail against the same samples.
TEST(TranslationalSystem, CompareAgreesForSeveralSeedsAndCatchesAWrongNoise) {
  const TranslationalSystem sys;
  const lincov::LinCovResults lc = lincov::run_lincov(sys);
  int pooled_outside = 0;
  int pooled_rows = 0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const montecarlo::MonteCarloRun mc = test::run_mc(sys, 2000, seed);
    const validation::Comparison c = compare_runs(sys, lc, mc, seed, "EKF");
    EXPECT_EQ(c.verdict(), validation::Verdict::kAgree) << "seed " << seed;
    EXPECT_GT(c.rows_distinct, c.rows_compared / 3);
    pooled_outside += c.outside_95;
    pooled_rows += c.rows_distinct;
    if (seed == 1) {
      const MisreportedNoiseSystem wrong(sys, 0.5);
      const validation::Comparison w =
          compare_runs(sys, lincov::run_lincov(wrong), mc, seed, "R x 0.5 in LinCov");
      EXPECT_EQ(w.verdict(), validation::Verdict::kDisagree);
    }
  }
  const double pooled_p = validation::binomial_upper_tail(pooled_outside, pooled_rows, 0.05);
  std::printf(
      "[ translational ] pooled: %d of %d distinct rows outside 95 %% (expected %.1f), "
      "binomial P = %.3g\n",
      pooled_outside, pooled_rows, 0.05 * pooled_rows, pooled_p);
  EXPECT_GT(pooled_p, 1e-3);
}

// translational_coast.toml: 100 s on station 10 m from the object after the arrival. At the
// scenario's errors the navigation error across the line of sight at `end` picks up range error
// × line-of-sight dispersion (second order, as large as the first-order 3 mm) and the Monte Carlo
// σ exceeds LinCov's beyond the family-wise band; with every error ×0.1 the second-order term
// falls 10× against the first-order one and every row agrees: a nonlinearity, not a bug
// (docs/results.md). N = 1000 each.
// LinCov's own prediction (validity.md "Predicted σ ratio") is checked on the same runs: at K = 1
// the row outside is predicted outside and at most 2 of the ~158 rows inside are (measured: 1,
// the cross-track velocity at `end`); at K = 0.1 no row is predicted outside. Broken once (ΔC not
// propagated through the steps): rows inside were predicted outside at both K and it failed.
TEST(TranslationalSystem, CoastNonlinearityShrinksWithTheErrors) {
  TranslationalOptions o = translational_example_a_options();
  o.duration_s = 1900.0;
  lincov::LinCovOptions lo;
  lo.validity = true;
  for (double k : {1.0, 0.1}) {
    const TranslationalSystem sys(scale_errors(o, k));
    const lincov::LinCovResults lc = lincov::run_lincov(sys, lo);
    const montecarlo::MonteCarloRun mc = test::run_mc(sys, 1000, 7);
    validation::Comparison c =
        compare_runs(sys, lc, mc, 7, k == 1.0 ? "coast, errors x1" : "coast, errors x0.1");
    validation::annotate_second_order(
        c, lc, lc.second_order,
        validation::make_setup(sys, static_cast<int>(mc.sample_count()), 7, "translational"));
    double end_cross_los = 0.0;
    bool end_cross_los_predicted = false;
    int inside_predicted_outside = 0;
    int predicted_outside = 0;
    for (const auto& r : c.rows) {
      if (r.key_time == "end" && r.matrix == core::Statistic::kPTrue && r.block == "rel.r" &&
          r.component == 2) {
        end_cross_los = r.ratio;
        end_cross_los_predicted = r.predicted_outside;
      }
      predicted_outside += r.predicted_outside ? 1 : 0;
      if (r.excluded.empty() && r.inside && r.predicted_outside) ++inside_predicted_outside;
    }
    std::printf("[ coast ] K = %g: %d rows predicted outside, %d of them inside\n", k,
                predicted_outside, inside_predicted_outside);
    if (k == 1.0) {
      EXPECT_GT(end_cross_los, c.family_interval.hi);
      EXPECT_TRUE(end_cross_los_predicted);
      EXPECT_LE(inside_predicted_outside, 2);
    } else {
      EXPECT_EQ(c.verdict(), validation::Verdict::kAgree);
      EXPECT_EQ(predicted_outside, 0);
    }
  }
}

}  // namespace
}  // namespace lincov_mc::systems

namespace lincov_mc::systems {
namespace {

// Table 1's initial relative errors unscaled ([300, 300, 30] m, [0.03, 0.3, 0.3] m/s 3σ), for the
// record in docs/models/translational.md (run with --gtest_also_run_disabled_tests).
TEST(TranslationalSystem, DISABLED_MonteCarloEkfTable1InitialErrors) {
  TranslationalOptions o = translational_example_a_options();
  o.sigma_rel_r_m = o.sigma_knowledge_r_m = Vector3d(300.0, 300.0, 30.0) / 3.0;
  o.sigma_rel_v_m_per_s = o.sigma_knowledge_v_m_per_s = Vector3d(0.03, 0.3, 0.3) / 3.0;
  expect_monte_carlo_agrees(o, {"transfer-", "midcourse-"});
}

// The same without residual editing: the 5σ gate, not the EKF alone, is what locks the filter out
// with Table 1's prior (docs/models/translational.md).
TEST(TranslationalSystem, DISABLED_MonteCarloEkfTable1InitialErrorsNoGate) {
  TranslationalOptions o = translational_example_a_options();
  o.sigma_rel_r_m = o.sigma_knowledge_r_m = Vector3d(300.0, 300.0, 30.0) / 3.0;
  o.sigma_rel_v_m_per_s = o.sigma_knowledge_v_m_per_s = Vector3d(0.03, 0.3, 0.3) / 3.0;
  o.residual_gate_sigma = 1e9;
  expect_monte_carlo_agrees(o, {"transfer-", "midcourse-"});
}

}  // namespace
}  // namespace lincov_mc::systems
