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

#include "lincov_mc/core/closed_loop_driver.hpp"
#include "lincov_mc/core/jacobian_check.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/montecarlo/monte_carlo.hpp"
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
    if (dyn == truth::TranslationalDynamics::kCw) {
      EXPECT_LT(miss, 1e-6);  // the filter's CW model is the truth: exact
    } else {
      EXPECT_LT(miss, 2.0);  // CW targeting against two-body + J2 truth, with a midcourse
    }
    EXPECT_LT((rel_end.head<3>() - Vector3d(-10.0, 0.0, 0.0)).norm(), 5.0);
  }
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
    cmp("M_x", sys.nav_map_jacobian(r, A), sys.nav_map_jacobian(r, H));
    cmp("R_x", sys.report_jacobians(r, A).R_x, sys.report_jacobians(r, H).R_x);
  }
  ASSERT_GE(rec.measurements.size(), 20u);
  for (const core::ClosedLoopState& r : rec.measurements) {
    const core::MeasurementJacobians a = sys.measurement_jacobians(r, 0, A);
    const core::MeasurementJacobians h = sys.measurement_jacobians(r, 0, H);
    cmp("H_x", a.H_x, h.H_x);
    cmp("H_hat_xhat", a.H_hat_xhat, h.H_hat_xhat);
    cmp("K_hat", a.K_hat, h.K_hat);
  }
  for (std::size_t i = 0; i < rec.maneuvers.size(); ++i) {
    const core::ManeuverJacobians a =
        sys.maneuver_jacobians(rec.maneuvers[i], rec.maneuver_ids[i], A);
    const core::ManeuverJacobians h =
        sys.maneuver_jacobians(rec.maneuvers[i], rec.maneuver_ids[i], H);
    cmp("D_x", a.D_x, h.D_x);
    cmp("D_du", a.D_du, h.D_du);
    cmp("DeltaG_hat_xhat", a.DeltaG_hat_xhat, h.DeltaG_hat_xhat);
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
  mo.keep_samples = false;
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

// Two-body + J2 truth, EKF, Table-1 execution and sensor errors (initial relative errors scaled,
// docs/models/translational.md): D_true and Δv at every key time, P_true up to the midcourse.
// P_true at arrival (millimetres) is left out: the filter's CW model differs from the J2 truth,
// so the reference residual r̄ = h(x̄) − ĥ(x̂̄) is not zero, and the EKF's gain and Ĥ(x̂) vary
// to first order with the state (δK r̄), a term the paper's LinCov (Eq. 37) does not carry.
// Measured ratios 0.31–1.57 that do NOT shrink when every error is scaled ×0.1 (0.25–1.5) —
// a linear, not a nonlinear, effect; with CW truth (r̄ = 0) the same rows agree (tests below).
TEST(TranslationalSystem, MonteCarloEkfAgreesWithLinCov) {
  expect_monte_carlo_agrees(translational_example_a_options(), {"transfer-", "midcourse-"});
}

// CW truth: the filter's model is the truth's, so the reference residual is zero and the paper's
// LinCov is the EKF's exact linearization. P_true after the arrival burn ("end": 100 s on
// station 10 m from the object) is left out: measured ratio 1.31 here, 0.88–1.1 at ×0.1 scaling
// below, i.e. a nonlinearity of the 10-m geometry, not a bug.
TEST(TranslationalSystem, MonteCarloEkfAgreesWithLinCovOnCwTruth) {
  TranslationalOptions o = translational_example_a_options();
  o.dynamics = truth::TranslationalDynamics::kCw;
  expect_monte_carlo_agrees(o, {"transfer-", "midcourse-", "arrival-"});
}

// CW truth, every error ×0.1 (scale_errors()): every row, P_true at every key time included.
TEST(TranslationalSystem, MonteCarloEkfAgreesWithLinCovOnCwTruthScaled) {
  TranslationalOptions o = scale_errors(translational_example_a_options(), 0.1);
  o.dynamics = truth::TranslationalDynamics::kCw;
  expect_monte_carlo_agrees(o, {"transfer-", "midcourse-", "arrival-", "end"});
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
