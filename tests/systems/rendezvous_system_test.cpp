// The closed-loop 6-DOF rendezvous system (systems/rendezvous_system.hpp) from
// scenarios/example_a.toml: the reference flight, the reference navigation error, hand-written vs
// autodiff Jacobian structs along the reference, and a short small-N compare of both engines.

#include "lincov_mc/systems/rendezvous_system.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <chrono>
#include <cmath>
#include <cstdint>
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
#include "lincov_mc/montecarlo/random_streams.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/systems/rendezvous_scenario.hpp"
#include "lincov_mc/validation/comparison.hpp"
#include "rendezvous_checks.hpp"

namespace lincov_mc::systems {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

RendezvousOptions example_a() {
  const core::Scenario s = systems::load_scenario(std::filesystem::path(LINCOV_MC_SOURCE_DIR) /
                                                  "scenarios" / "example_a.toml");
  return rendezvous_options_from_scenario(s);
}

/// Example A cut to its first `duration_s`, with the transfer burn moved to `burn_s` (same aim
/// point and 20-min transfer): the short case of the CI tests.
RendezvousOptions short_example_a(double duration_s, double burn_s) {
  return test::cut_short(example_a(), duration_s, burn_s);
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
// functions (error coordinates, core's norm), along the Example A reference: every 75th step
// (every 150 s of 2-s steps), two of every 30 measurements (both sensors), every maneuver (CW
// transfer, midcourse, null).
TEST(RendezvousSystem, HandWrittenAndAutodiffJacobianStructsAgree) {
  const RendezvousSystem sys(example_a());
  core::ClosedLoopState s = sys.reference_initial_state();
  Recorder rec(sys, 75);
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
// interval of a sample σ, Bonferroni at α = 1 % over all rows (validation/, docs/numerics.md): a
// correct LinCov passes with probability ≥ 0.99; for this fixed seed it does. Then LinCov of the
// same system with the optical camera's noise σ ×0.5 (truth and filter) must disagree with the same
// samples.
TEST(RendezvousSystem, ShortCompareAgreesAtSmallErrorsAndCatchesAWrongCameraNoise) {
  RendezvousOptions o = scale_errors(short_example_a(160.0, 80.0), 0.01);
  o.filter = core::FilterMode::kReference;
  const RendezvousSystem sys(o);
  const lincov::LinCovResults lc = lincov::run_lincov(sys);
  const montecarlo::MonteCarloRun mc = test::run_mc(sys, 200, 11);
  const validation::Comparison c = compare_runs(sys, lc, mc, "LKF x0.01");
  EXPECT_EQ(c.verdict(), validation::Verdict::kAgree);
  EXPECT_GT(c.rows_compared, 100);
  RendezvousOptions wrong = o;
  wrong.truth.camera_noise_sigma_rad *= 0.5;
  wrong.nav.sigma_optrk *= 0.5;
  const RendezvousSystem wrong_sys(wrong);
  const validation::Comparison w =
      compare_runs(sys, lincov::run_lincov(wrong_sys), mc, "LinCov camera noise x0.5");
  EXPECT_EQ(w.verdict(), validation::Verdict::kDisagree);
}

/// Counts the measurements of one sensor that the residual gate rejected (the system counts
/// rejections in ClosedLoopState::discrete(0)).
class RejectionCounter final : public core::FlightObserver {
 public:
  explicit RejectionCounter(int sensor) : sensor_(sensor) {}
  void before_measurement(const core::ClosedLoopState& s, int /*sensor*/) override {
    before_ = s.discrete(0);
  }
  void after_measurement(const core::ClosedLoopState& s, int sensor) override {
    if (sensor != sensor_) return;
    ++updates;
    if (s.discrete(0) > before_) {
      ++rejected;
      std::printf("[ rendezvous ]   gated at t = %.0f s\n", s.t_s);
    }
  }
  int updates = 0, rejected = 0;

 private:
  int sensor_;
  double before_ = 0.0;
};

// The linearized filter updates its deviation from the reference linearly, δx̂⁺ = δx̂ + K r
// (LinCov's Eq. 37), not by composing K r at x̂. At Table 1's errors (0.1 rad 3σ chaser attitude
// knowledge against a 1-mrad star camera) the composition adds a cross term ½ K r × δθ̂ of about
// 1e-3 rad at the first update, 4σ of the camera noise: the filter then carries an attitude error
// P̂ does not know of, and the gate rejects the following star-camera updates (with the
// composition, 39 of these 500 updates are gated, in runs of up to 13 consecutive ones after the
// first update). The linear update leaves 1 (at 230 s): the linearized filter is still not linear
// at Table 1's errors (docs/models/rendezvous_system.md), so this is a regression bound, not a
// statistical one: at most 5 of 500 (a consistent residual would be gated with probability 1e-4
// per update, 0.05 expected).
TEST(RendezvousSystem, LinearizedFilterStarCameraUpdatesAreNotGatedAtTableOneErrors) {
  RendezvousOptions o = short_example_a(250.0, 240.0);
  o.filter = core::FilterMode::kReference;
  const RendezvousSystem sys(o);
  const core::StateLayout& truth = sys.truth_layout();
  const core::StateLayout& nav = sys.nav_layout();
  const Eigen::LLT<MatrixXd> D0(sys.initial_dispersion_covariance());
  const Eigen::LLT<MatrixXd> P0(sys.initial_knowledge_covariance());
  ASSERT_EQ(D0.info(), Eigen::Success);
  ASSERT_EQ(P0.info(), Eigen::Success);
  int updates = 0, rejected = 0;
  for (std::uint64_t i = 0; i < 20; ++i) {
    montecarlo::SampleDraws draws(1, i);
    core::ClosedLoopState s = sys.reference_initial_state();
    s.x = truth.plus(
        s.x, D0.matrixL() * draws.normal(montecarlo::kStreamInitialDispersion, truth.error_size()));
    s.x_hat = nav.plus(
        sys.map_to_nav(s.x),
        P0.matrixL() * draws.normal(montecarlo::kStreamInitialKnowledge, nav.error_size()));
    RejectionCounter counter(RendezvousSystem::kSensorStarCamera);
    core::fly(sys, s, &draws, counter);
    updates += counter.updates;
    rejected += counter.rejected;
  }
  std::printf("[ rendezvous ] LKF at Table 1 errors: %d of %d star-camera updates gated\n",
              rejected, updates);
  EXPECT_EQ(updates, 500);
  EXPECT_LE(rejected, 5);  // of 500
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
