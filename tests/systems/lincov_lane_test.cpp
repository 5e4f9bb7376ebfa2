// LinCov's covariance thread (LinCovOptions::covariance_thread): the carried covariance's jobs —
// each step's Φ, Q_d and Φ C Φᵀ + Q_d, the updates, the burns, the outputs — on a thread of
// their own while the caller flies the reference ahead, against the same run on one thread.
//
// Bound: the same bits. The jobs are the one-thread run's operations on the same inputs in the
// same order, and a thread changes neither, so any difference is a job that read an input the
// flight had already moved on (a step, a map, P̂ of a later point). Checked once each: a step job
// that reads the observer's cached step instead of its own copy crashes every test here (the
// flight has replaced the step by then), and outputs that read the observer's map instead of
// their point's fail ChangingNavigationMapGivesTheSameBits.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "../support/forwarding_system.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/systems/registry.hpp"

namespace lincov_mc::systems {
namespace {

std::unique_ptr<core::ClosedLoopSystem> make(const char* file) {
  const core::Scenario s =
      systems::load_scenario(std::filesystem::path(LINCOV_MC_SOURCE_DIR) / "scenarios" / file);
  return find_system(s.info.system_name)->make(s, std::nullopt, 1.0);
}

/// Every statistic of two runs compared to the bit, and the step and exponential counts.
void expect_same_bits(const lincov::LinCovResults& a, const lincov::LinCovResults& b) {
  EXPECT_TRUE(core::results_identical(a, b));
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.exponentials, b.exponentials);
  ASSERT_EQ(a.augmented.size(), b.augmented.size());
  for (std::size_t k = 0; k < a.augmented.size(); ++k) {
    EXPECT_EQ(a.augmented[k].name, b.augmented[k].name);
    EXPECT_TRUE(a.augmented[k].carried == b.augmented[k].carried) << a.augmented[k].name;
    EXPECT_TRUE(a.augmented[k].C_A == b.augmented[k].C_A) << a.augmented[k].name;
  }
}

/// The run on one thread and with the covariance thread, keeping the augmented covariances.
void lane_gives_the_same_bits(const core::ClosedLoopSystem& system) {
  lincov::LinCovOptions one;
  one.keep_augmented = true;
  one.covariance_thread = false;
  lincov::LinCovOptions two = one;
  two.covariance_thread = true;
  const lincov::LinCovResults a = lincov::run_lincov(system, one);
  const lincov::LinCovResults b = lincov::run_lincov(system, two);
  ASSERT_FALSE(a.key_times.empty());
  ASSERT_FALSE(a.maneuvers.empty());
  ASSERT_FALSE(a.grid.empty());
  expect_same_bits(a, b);
}

// Every kind of job: steps, star camera and optical camera updates, the burns, key times and
// grid points.
TEST(LinCovLane, ExampleAGivesTheSameBits) { lane_gives_the_same_bits(*make("example_a.toml")); }

TEST(LinCovLane, ExampleBShortGivesTheSameBits) {
  lane_gives_the_same_bits(*make("example_b_short.toml"));
}

/// Example A with a navigation map M_x that changes every 100 s (scaled by 1 + 1e-3 k): the
/// carried covariance is re-mapped (a job of its own), and the outputs take the map of their
/// own time.
class ChangingMapSystem final : public ::lincov_mc::test::ForwardingSystem {
 public:
  using ForwardingSystem::ForwardingSystem;
  Eigen::MatrixXd nav_map_jacobian(const core::ClosedLoopState& ref,
                                   core::JacobianSource source) const override {
    const double k = std::floor(ref.t_s / 100.0);
    return (1.0 + 1e-3 * k) * ForwardingSystem::nav_map_jacobian(ref, source);
  }
};

TEST(LinCovLane, ChangingNavigationMapGivesTheSameBits) {
  const auto base = make("example_a.toml");
  const ChangingMapSystem system(*base);
  lane_gives_the_same_bits(system);
}

// The plan's path: the flight to a branch time, then its resume, each with the covariance thread
// (a checkpoint is taken once every job has run), against the unbroken run on one thread.
TEST(LinCovLane, CheckpointAndResumeGiveTheSameBits) {
  const auto system = make("example_a.toml");
  const core::EventTimeline& timeline = system->timeline();
  const double t_branch_s = timeline.events.at(timeline.events.size() / 2).t_s;
  lincov::LinCovOptions one;
  one.covariance_thread = false;
  lincov::LinCovOptions two = one;
  two.covariance_thread = true;
  const lincov::LinCovResults unbroken = lincov::run_lincov(*system, one);
  const lincov::LinCovCheckpoint at = lincov::run_lincov_until(*system, t_branch_s, two);
  expect_same_bits(lincov::resume_lincov(at, *system), unbroken);
  // And on one thread throughout.
  const lincov::LinCovCheckpoint serial = lincov::run_lincov_until(*system, t_branch_s, one);
  expect_same_bits(lincov::resume_lincov(serial, *system), unbroken);
}

}  // namespace
}  // namespace lincov_mc::systems
