// The closed-loop 6-DOF rendezvous system flying Example B (scenarios/example_b.toml): the
// proximity phase (a Δv every control interval along the v-bar approach, Eqs. 113–116) on the
// reference with the navigation error at rounding, the hand-written vs autodiff Jacobians along
// it, and a short small-N compare of both engines through the proximity phase
// (scenarios/example_b_short.toml).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "compare_runs.hpp"
#include "lincov_mc/core/closed_loop_driver.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/systems/rendezvous_scenario.hpp"
#include "lincov_mc/systems/rendezvous_system.hpp"
#include "rendezvous_checks.hpp"

namespace lincov_mc::systems {
namespace {

RendezvousOptions scenario_options(const char* file) {
  return rendezvous_options_from_scenario(
      systems::load_scenario(std::filesystem::path(LINCOV_MC_SOURCE_DIR) / "scenarios" / file));
}

// The reference (every error and noise zero) flies the transfer to 25 m and then the approach:
// 3 + 122 burns (1800 … 3010 s), the attach point on the commanded path at each range key time,
// and the flight models reproduce the truth to rounding all the way (the condition LinCov rests
// on), with the proximity commands computed from x̂.
TEST(ExampleB, ReferenceFliesTheApproachWithNavErrorAtRounding) {
  const RendezvousSystem sys(scenario_options("example_b.toml"));
  core::ClosedLoopState s = sys.reference_initial_state();
  test::Recorder rec(sys, 1000000);
  core::fly(sys, s, nullptr, rec);
  EXPECT_EQ(sys.maneuvers().size(), 125u);
  EXPECT_EQ(rec.burns(), 125);
  EXPECT_EQ(s.discrete(0), 0.0);  // no measurement gated out on the reference
  const RendezvousProximityOptions& p = sys.options().proximity;
  for (const char* key :
       {"range_20m", "range_10m", "range_5m", "range_2m", "range_1m", "range_0.6m"}) {
    ASSERT_TRUE(rec.keys.count(key)) << key;
    const double t = rec.keys[key].t_s;
    const double rho_des =
        std::max(p.end_range_m, p.start_range_m - p.speed_m_per_s * (t - 1800.0));
    const double rho = sys.proximity_range_m(rec.keys[key].x);
    std::printf("[ example_b ] %-10s t = %6.0f s: range %.4f m (path %.4f m)\n", key, t, rho,
                rho_des);
    // The sampled PD tracks the ramp with its velocity feed-forward: a lag of millimetres.
    EXPECT_NEAR(rho, rho_des, 0.01) << key;
  }
  std::printf("[ example_b ] reference nav error over %d events: %.2e m, %.2e m/s, %.2e rad\n",
              rec.events, rec.max_nav_r_m, rec.max_nav_v_m_per_s, rec.max_nav_theta_rad);
  // Example A's bounds for position and velocity; the attitude error, 2.2e-9 rad measured at
  // 3020 s (Example A: below 1e-10 at 1900 s), accumulates over the 30200 control periods.
  EXPECT_LT(rec.max_nav_r_m, 1e-6);
  EXPECT_LT(rec.max_nav_v_m_per_s, 1e-8);
  EXPECT_LT(rec.max_nav_theta_rad, 1e-8);
}

// Every Jacobian struct along the Example B reference, the proximity burns' ΔĜ_x̂ included
// (every 10th burn), the feature camera's H_x with its 9 feature states, hand-written against
// autodiff to 1e-9 relative.
TEST(ExampleB, HandWrittenAndAutodiffJacobianStructsAgreeAlongTheApproach) {
  const RendezvousSystem sys(scenario_options("example_b.toml"));
  core::ClosedLoopState s = sys.reference_initial_state();
  test::Recorder rec(sys, 150, 10);  // every 300 s of 2-s steps
  core::fly(sys, s, nullptr, rec);
  ASSERT_GE(rec.steps.size(), 10u);
  ASSERT_GE(rec.measurements.size(), 20u);
  ASSERT_GE(rec.maneuvers.size(), 12u);
  test::expect_jacobian_structs_agree(sys, rec, "example_b");
}

// The CI compare of Example B: the short approach (5 m → 0.6 m in 220 s, 21 proximity burns, three
// feature updates, star camera, gyro, attitude matching), the filter linearized along the
// reference, every input error ×0.01 (at the short case's own errors — 0.3 m downrange at 7 m —
// the camera geometry is visibly nonlinear; ×0.01 leaves the linear algebra of the two engines,
// which must agree), N = 200, seed 11. Bound: each row's s/σ inside the family-wise chi-square
// interval of a sample σ, Bonferroni at α = 1 % over all rows (validation/, docs/numerics.md): a
// correct LinCov passes with probability ≥ 0.99; for this fixed seed it does. Then LinCov of the
// same system with the proximity velocity gain halved (the ΔĜ_x̂ path) must disagree with the
// same samples.
TEST(ExampleB, ShortProximityCompareAgreesAndCatchesAWrongGain) {
  RendezvousOptions o = scale_errors(scenario_options("example_b_short.toml"), 0.01);
  o.filter = core::FilterMode::kReference;
  const RendezvousSystem sys(o);
  EXPECT_EQ(sys.maneuvers().size(), 21u);
  const lincov::LinCovResults lc = lincov::run_lincov(sys);
  const montecarlo::MonteCarloRun mc = test::run_mc(sys, 200, 11);
  const validation::Comparison c =
      test::compare_runs(sys, lc, mc, 11, "example_b_short", "example_b", "LKF x0.01", 8);
  EXPECT_EQ(c.verdict(), validation::Verdict::kAgree);
  EXPECT_GT(c.rows_compared, 100);
  RendezvousOptions wrong = o;
  wrong.proximity.control.k_v *= 0.5;
  const RendezvousSystem wrong_sys(wrong);
  const validation::Comparison w =
      test::compare_runs(sys, lincov::run_lincov(wrong_sys), mc, 11, "example_b_short", "example_b",
                         "LinCov proximity k_v x0.5", 8);
  EXPECT_EQ(w.verdict(), validation::Verdict::kDisagree);
}

}  // namespace
}  // namespace lincov_mc::systems
