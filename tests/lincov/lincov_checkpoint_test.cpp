// LinCov stopped at a branch time and resumed (run_lincov_until(), resume_lincov()) on the linear
// toy system: on the same system it is run_lincov(), whatever the options; on another system
// whose timeline agrees before the branch (the burn moved later) it is that system's
// run_lincov(); a resume where the timelines differ before the branch, or a branch off a stop, is
// refused with a message naming why.
//
// Bound: exact (SameLinCovResults compares with ==). The resumed run does the same floating-point
// operations in the same order as the unbroken one — same steps, same events, the carried
// covariance, M_T and discretisation cache copied — so any difference is a bug, not round-off.

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_results_equal.hpp"
#include "linear_toy_system.hpp"

namespace lincov_mc::lincov {
namespace {

using testing::SameLinCovResults;

testing::LinearToyOptions Toy(double maneuver_t_s) {
  testing::LinearToyOptions o;
  o.maneuver_t_s = maneuver_t_s;
  o.max_step_s = 0.4;  // a 1-s measurement interval in 3 steps: a shifted break would show
  return o;
}

/// The option sets the engine has: the default (structured, cached), the dense path without the
/// cache, start-of-step Jacobians in the paper's coordinates with the augmented snapshots.
std::vector<LinCovOptions> OptionSets() {
  LinCovOptions dense;
  dense.exploit_structure = false;
  dense.cache_time_invariant = false;
  LinCovOptions paper;
  paper.step_evaluation = StepEvaluation::kStart;
  paper.coordinates = AugmentedCoordinates::kNavigationDispersion;
  paper.keep_augmented = true;
  paper.health_check_every_steps = 7;
  return {LinCovOptions{}, dense, paper};
}

// At a measurement time, at the burn (measurement, burn−, burn, burn+ at one time), at a grid
// time, at the end.
TEST(LinCovCheckpoint, ResumedOnTheSameSystemIsRunLinCov) {
  const testing::LinearToySystem toy(Toy(60.0));
  for (const LinCovOptions& options : OptionSets()) {
    const LinCovResults whole = run_lincov(toy, options);
    for (const double t_b : {7.0, 60.0, 90.0, 120.0}) {
      const LinCovCheckpoint c = run_lincov_until(toy, t_b, options);
      EXPECT_EQ(c.t_s(), t_b);
      EXPECT_TRUE(c.results().key_times.empty() || c.results().key_times.back().t_s < t_b);
      EXPECT_TRUE(SameLinCovResults(resume_lincov(c, toy), whole)) << "t_b = " << t_b;
      // A checkpoint can be resumed more than once (it is not consumed).
      EXPECT_TRUE(SameLinCovResults(resume_lincov(c, toy), whole)) << "t_b = " << t_b;
    }
  }
}

// The branch of a plan: flown with the burn at 60 s to 60 s, resumed with the burn at 80 s (and
// the other way round) — each is the other system's own run.
TEST(LinCovCheckpoint, ResumedOnABranchIsThatSystemsRun) {
  const testing::LinearToySystem early(Toy(60.0));
  const testing::LinearToySystem late(Toy(80.0));
  const LinCovResults early_whole = run_lincov(early);
  const LinCovResults late_whole = run_lincov(late);
  EXPECT_FALSE(SameLinCovResults(early_whole, late_whole));  // the comparison sees the branch
  EXPECT_TRUE(SameLinCovResults(resume_lincov(run_lincov_until(early, 60.0), late), late_whole));
  EXPECT_TRUE(SameLinCovResults(resume_lincov(run_lincov_until(late, 60.0), early), early_whole));
}

// A tree of branches, as the plan flies it: burns at 60, 80 and 100 s share their flight to 60 s;
// the 80-s and 100-s ones to 80 s (resume_lincov_until); each leaf is its system's own run.
TEST(LinCovCheckpoint, ABranchOfABranchIsThatSystemsRun) {
  const testing::LinearToySystem b60(Toy(60.0)), b80(Toy(80.0)), b100(Toy(100.0));
  const LinCovCheckpoint at60 = run_lincov_until(b60, 60.0);
  const LinCovCheckpoint at80 = resume_lincov_until(at60, b100, 80.0);
  EXPECT_EQ(at80.t_s(), 80.0);
  EXPECT_TRUE(SameLinCovResults(resume_lincov(at60, b60), run_lincov(b60)));
  EXPECT_TRUE(SameLinCovResults(resume_lincov(at80, b80), run_lincov(b80)));
  EXPECT_TRUE(SameLinCovResults(resume_lincov(at80, b100), run_lincov(b100)));
  EXPECT_THROW((void)resume_lincov_until(at80, b100, 70.0), std::invalid_argument);  // behind
}

TEST(LinCovCheckpoint, AResumeWhereTheTimelinesDifferBeforeTheBranchIsRefused) {
  const testing::LinearToySystem early(Toy(60.0));
  const testing::LinearToySystem late(Toy(80.0));
  const LinCovCheckpoint c = run_lincov_until(late, 70.0);
  try {
    (void)resume_lincov(c, early);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("cannot resume the checkpoint of system 'linear_toy' at t = 70 s"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("the timelines differ at t = 60 s"), std::string::npos) << m;
  }
  // The largest step differs: no step is the same.
  testing::LinearToyOptions fine = Toy(60.0);
  fine.max_step_s = 0.25;
  EXPECT_THROW((void)resume_lincov(run_lincov_until(early, 30.0), testing::LinearToySystem(fine)),
               std::invalid_argument);
  // A branch off the stops (between two measurements).
  EXPECT_THROW((void)run_lincov_until(early, 30.5), std::invalid_argument);
}
}  // namespace
}  // namespace lincov_mc::lincov
