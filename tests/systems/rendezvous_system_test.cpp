// The closed-loop 6-DOF rendezvous system (systems/rendezvous_system.hpp) from
// scenarios/example_a.toml: the reference flight, the reference navigation error, hand-written vs
// autodiff Jacobian structs along the reference, and a short small-N compare of both engines.

#include "lincov_mc/systems/rendezvous_system.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "compare_runs.hpp"
#include "lincov_mc/core/closed_loop_driver.hpp"
#include "lincov_mc/core/jacobian_check.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/montecarlo/monte_carlo.hpp"
#include "lincov_mc/systems/rendezvous_scenario.hpp"
#include "lincov_mc/validation/comparison.hpp"
#include "rendezvous_checks.hpp"

namespace lincov_mc::systems {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

RendezvousOptions example_a() {
  const core::Scenario s = core::load_scenario(std::filesystem::path(LINCOV_MC_SOURCE_DIR) /
                                               "scenarios" / "example_a.toml");
  return rendezvous_options_from_scenario(s);
}

/// Example A cut to its first `duration_s`, with the transfer burn moved to `burn_s` (same aim
/// point and 20-min transfer): the short case of the CI tests.
RendezvousOptions short_example_a(double duration_s, double burn_s) {
  RendezvousOptions o = example_a();
  o.duration_s = duration_s;
  RendezvousManeuverOptions transfer = o.maneuvers.front();
  transfer.t_s = burn_s;
  transfer.t_arrival_s = burn_s + 1200.0;
  o.maneuvers = {transfer};
  return o;
}

using test::Recorder;

TEST(RendezvousSystem, ExampleAReferenceFlightArrivesAtTheAimPointWithNavErrorAtRounding) {
  const auto t0 = std::chrono::steady_clock::now();
  const RendezvousSystem sys(example_a());
  core::ClosedLoopState s = sys.reference_initial_state();
  Recorder rec(sys, 1000000);
  core::fly(sys, s, nullptr, rec);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(rec.keys.count("arrival-"));
  const VectorXd rel = sys.report_truth(rec.keys["arrival-"].x);
  const Vector3d miss = rel.head<3>() - Vector3d(-10.0, 0.0, 0.0);
  const VectorXd end = sys.report_truth(rec.keys["end"].x);
  std::printf(
      "[ rendezvous ] reference (%.1f s wall): arrival miss (%.3f, %.3f, %.3f) m, |v| after null "
      "%.2e m/s, end offset %.3f m, rejected %g\n",
      wall, miss(0), miss(1), miss(2),
      sys.report_truth(rec.keys["arrival+"].x).segment<3>(3).norm(),
      (end.head<3>() - Vector3d(-10.0, 0.0, 0.0)).norm(), s.discrete(0));
  std::printf("[ rendezvous ] reference nav error over %d events: %.2e m, %.2e m/s, %.2e rad\n",
              rec.events, rec.max_nav_r_m, rec.max_nav_v_m_per_s, rec.max_nav_theta_rad);
  EXPECT_EQ(rec.maneuvers.size(), 3u);
  EXPECT_EQ(s.discrete(0), 0.0);  // no measurement gated out on the reference
  // A CW-targeted 1.3-km transfer flown against J2 truth misses by metres without the midcourse
  // (tests/flight: 4.6 m); the T−5 min midcourse re-targets from 1/4 of the way.
  EXPECT_LT(miss.norm(), 1.0);
  EXPECT_LT(sys.report_truth(rec.keys["arrival+"].x).segment<3>(3).norm(), 1e-3);
  // The flight models reproduce the truth on the reference (file comment of rendezvous_system.hpp).
  EXPECT_LT(rec.max_nav_r_m, 1e-6);
  EXPECT_LT(rec.max_nav_v_m_per_s, 1e-8);
  EXPECT_LT(rec.max_nav_theta_rad, 1e-10);
}

// Every Jacobian struct the engines read, hand-written against Ceres autodiff of the same model
// functions (error coordinates, core's norm), along the Example A reference: every 150th step,
// two of every 30 measurements (both sensors), every maneuver (CW transfer, midcourse, null).
TEST(RendezvousSystem, HandWrittenAndAutodiffJacobianStructsAgree) {
  const RendezvousSystem sys(example_a());
  core::ClosedLoopState s = sys.reference_initial_state();
  Recorder rec(sys, 150);
  core::fly(sys, s, nullptr, rec);
  ASSERT_GE(rec.steps.size(), 12u);
  ASSERT_GE(rec.measurements.size(), 20u);
  ASSERT_EQ(rec.maneuvers.size(), 3u);
  test::expect_jacobian_structs_agree(sys, rec, "rendezvous");
}

/// The short case's comparison (seed 11), printing at most 8 failing rows.
validation::Comparison compare_runs(const core::ClosedLoopSystem& sys,
                                    const lincov::LinCovResults& lc,
                                    const montecarlo::MonteCarloRun& mc, const char* what) {
  return test::compare_runs(sys, lc, mc, 11, "short_example_a", "rendezvous", what, 8);
}

// The CI compare of the 6-DOF system: Example A's first 160 s with the transfer burn at 80 s
// (both cameras, the gyro, the attitude control, one CW burn), the filter linearized along the
// reference, every input error ×0.01 (scale_errors), N = 200. At Table 1's errors the engines
// differ beyond sampling (attitude and line-of-sight errors of 0.03–0.1 rad make the
// measurement models visibly nonlinear; docs/models/rendezvous_system.md gives the figures at
// K = 1, 0.1, 0.01); at ×0.01 the nonlinearity is gone and what remains is the linear algebra of
// the two engines, which must agree. Bound: each row's s/σ inside the family-wise chi-square
// interval of a sample σ, Bonferroni at α = 1 % over all rows (validation/, NUMERICS.md): a correct
// LinCov passes with probability ≥ 0.99; for this fixed seed it does. Then LinCov of the same
// system with the optical camera's noise σ ×0.5 (truth and filter) must disagree with the same
// samples.
TEST(RendezvousSystem, ShortCompareAgreesAtSmallErrorsAndCatchesAWrongCameraNoise) {
  RendezvousOptions o = scale_errors(short_example_a(160.0, 80.0), 0.01);
  o.filter = RendezvousFilter::kReference;
  const RendezvousSystem sys(o);
  const lincov::LinCovResults lc = lincov::run_lincov(sys);
  const montecarlo::MonteCarloRun mc = test::run_mc(sys, 200, 11);
  const validation::Comparison c = compare_runs(sys, lc, mc, "LKF x0.01");
  EXPECT_EQ(c.verdict(), "agree");
  EXPECT_GT(c.rows_compared, 100);
  RendezvousOptions wrong = o;
  wrong.truth.camera_noise_sigma_rad *= 0.5;
  wrong.nav.sigma_optrk *= 0.5;
  const RendezvousSystem wrong_sys(wrong);
  const validation::Comparison w =
      compare_runs(sys, lincov::run_lincov(wrong_sys), mc, "LinCov camera noise x0.5");
  EXPECT_EQ(w.verdict(), "disagree");
}

// Why truth_aerodynamics is off by default: the paper's flight computer models gravity only, so
// the truth's nominal drag (and the object's aerodynamic torque) make the noise-free reference's
// navigation error grow — the reference residual LinCov cannot represent. Measured and bounded
// from below so that the default is revisited if the flight model ever gains drag.
TEST(RendezvousSystem, NominalDragLeavesAReferenceResidual) {
  RendezvousOptions o = example_a();
  o.truth_aerodynamics = true;
  const RendezvousSystem sys(o);
  core::ClosedLoopState s = sys.reference_initial_state();
  Recorder rec(sys, 1000000);
  core::fly(sys, s, nullptr, rec);
  const VectorXd rel = sys.report_truth(rec.keys["arrival-"].x);
  std::printf(
      "[ rendezvous ] with nominal drag: reference nav error up to %.3f m, %.2e m/s, %.2e rad; "
      "arrival miss %.3f m\n",
      rec.max_nav_r_m, rec.max_nav_v_m_per_s, rec.max_nav_theta_rad,
      (rel.head<3>() - Vector3d(-10.0, 0.0, 0.0)).norm());
  EXPECT_GT(rec.max_nav_r_m, 1e-3);  // ≫ the 1e-6 m of the drag-free reference
}

}  // namespace
}  // namespace lincov_mc::systems
