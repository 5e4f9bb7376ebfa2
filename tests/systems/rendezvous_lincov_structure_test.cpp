// LinCov's structured propagation (LinCovOptions::exploit_structure: coupled groups by sparse
// Taylor series, uncoupled parameters in closed form, block-wise Φ C Φᵀ, rank-n_z measurement
// updates; docs/lincov.md "Cost") against the dense reference path (one Van Loan exponential of
// the whole 252×252 matrix per step, dense products) on a short span of Example A.
//
// Bound: every key-time standard deviation, of the states and of the report quantities, within
// 1e-8 relative. The two paths are the same algebra in a different order, so they differ by
// round-off only: measured 4.8e-10 (state) and 9.6e-11 (report) on this 160-s span (the
// covariance is ill-conditioned: inertial errors of hundreds of metres against relative ones of
// metres, docs/lincov.md "Cost"), so 1e-8 leaves a factor 20. Checked once each: q_d = qΔt
// instead of the closed form for the uncoupled Markov parameters moves a sigma by 5.3e-6, and
// dropping the (B Lᵀ)K̂ᵀ term of the rank-n_z update by 0.28; both fail.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "../support/lincov_results_equal.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/systems/rendezvous_scenario.hpp"
#include "lincov_mc/systems/rendezvous_system.hpp"

namespace lincov_mc::systems {
namespace {

/// Largest relative change of a standard deviation (square root of a diagonal entry) between
/// two covariances; `where` names it.
double sigma_change(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const std::string& what,
                    double& worst, std::string& where) {
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    const double sa = std::sqrt(std::max(a(i, i), 0.0));
    const double sb = std::sqrt(std::max(b(i, i), 0.0));
    const double scale = std::max(sa, sb);
    if (scale == 0.0) continue;
    const double rel = std::abs(sa - sb) / scale;
    if (rel > worst) {
      worst = rel;
      where = what + "[" + std::to_string(i) + "]";
    }
  }
  return worst;
}

/// Example A's first 160 s with the transfer burn moved to 80 s.
RendezvousOptions short_span() {
  RendezvousOptions o = rendezvous_options_from_scenario(systems::load_scenario(
      std::filesystem::path(LINCOV_MC_SOURCE_DIR) / "scenarios" / "example_a.toml"));
  o.duration_s = 160.0;
  RendezvousManeuverOptions transfer = o.maneuvers.front();
  transfer.t_s = 80.0;
  transfer.t_arrival_s = 80.0 + 1200.0;
  o.maneuvers = {transfer};
  return o;
}

TEST(RendezvousLinCovStructure, StructuredPropagationMatchesDenseOnShortExampleA) {
  const RendezvousSystem sys(short_span());
  lincov::LinCovOptions dense;
  dense.exploit_structure = false;
  const lincov::LinCovResults s = lincov::run_lincov(sys);
  const lincov::LinCovResults d = lincov::run_lincov(sys, dense);
  ASSERT_EQ(s.key_times.size(), d.key_times.size());
  double state = 0.0, report = 0.0;
  std::string state_at, report_at;
  for (std::size_t k = 0; k < s.key_times.size(); ++k) {
    const core::CovarianceSet& a = s.key_times[k].stats;
    const core::CovarianceSet& b = d.key_times[k].stats;
    const std::string t = s.key_times[k].name + " ";
    sigma_change(a.D_true, b.D_true, t + "D_true", state, state_at);
    sigma_change(a.D_nav, b.D_nav, t + "D_nav", state, state_at);
    sigma_change(a.P_true, b.P_true, t + "P_true", state, state_at);
    sigma_change(a.report_D_true, b.report_D_true, t + "report D_true", report, report_at);
    sigma_change(a.report_D_nav, b.report_D_nav, t + "report D_nav", report, report_at);
    sigma_change(a.report_P_true, b.report_P_true, t + "report P_true", report, report_at);
  }
  std::printf(
      "[ measured ] structured vs dense, %zu key times: state sigmas %.3g (%s), report sigmas %.3g "
      "(%s); time %.2f s vs %.2f s\n",
      s.key_times.size(), state, state_at.c_str(), report, report_at.c_str(), s.timing_s,
      d.timing_s);
  EXPECT_LT(state, 1e-8) << state_at;
  EXPECT_LT(report, 1e-8) << report_at;
}

// The midpoint step reuses the previous step's end Jacobians at the next start when the
// reference state is exactly the same (LinCovOptions::reuse_end_jacobians): bit for bit the run
// that evaluates both ends of every step, across measurement updates and the transfer burn (the
// 6-DOF Jacobians depend on the state, so a Jacobian reused across a burn would show). Checked
// once: reusing whenever the times are equal (ignoring the state) fails already at the key time
// before the burn (the reference's measurement updates move x̂ by round-off).
TEST(RendezvousLinCovStructure, ReusedEndJacobiansAreExact) {
  const RendezvousSystem sys(short_span());
  lincov::LinCovOptions fresh;
  fresh.reuse_end_jacobians = false;
  const lincov::LinCovResults reused = lincov::run_lincov(sys);
  const lincov::LinCovResults both_ends = lincov::run_lincov(sys, fresh);
  EXPECT_EQ(reused.step_evaluation, lincov::StepEvaluation::kMidpoint);
  EXPECT_TRUE(testing::SameLinCovResults(reused, both_ends));
  std::printf("[ measured ] midpoint on the 160-s span: %.3f s reusing, %.3f s both ends\n",
              reused.timing_s, both_ends.timing_s);
}

}  // namespace
}  // namespace lincov_mc::systems
