// The event loop (core/closed_loop_driver.hpp) broken at a stop and resumed: fly_until() +
// resume_fly() is fly(), hook for hook, on the same system and on another whose timeline agrees
// before the break; the branch-time helpers on timelines that agree, differ, or share no stop.
//
// Bound: exact. A broken flight must make the same calls in the same order with the same
// arguments, so the recorded sequences (hook, times, ids, and the whole state at each hook) are
// compared with ==; a resume one event late or a break off a stop changes the sequence itself.

#include "lincov_mc/core/closed_loop_driver.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "linear_toy_system.hpp"

namespace lincov_mc::core {
namespace {

/// One observer call: which hook, its times and id, and the state it saw.
struct Call {
  std::string hook;
  double t_s = 0.0;
  double t_other_s = 0.0;  ///< before_step's t_end_s, after_step's t_start_s
  int id = -1;
  Eigen::VectorXd x, x_hat;
  Eigen::MatrixXd P_hat;
  bool operator==(const Call& o) const {
    return hook == o.hook && t_s == o.t_s && t_other_s == o.t_other_s && id == o.id && x == o.x &&
           x_hat == o.x_hat && P_hat == o.P_hat;
  }
};

class Recorder final : public FlightObserver {
 public:
  std::vector<Call> calls;
  void before_step(const ClosedLoopState& s, double t_end_s) override {
    add("before_step", s, -1, t_end_s);
  }
  void after_step(const ClosedLoopState& s, double t_start_s) override {
    add("after_step", s, -1, t_start_s);
  }
  void before_measurement(const ClosedLoopState& s, int id) override { add("before_meas", s, id); }
  void after_measurement(const ClosedLoopState& s, int id) override { add("after_meas", s, id); }
  void before_maneuver(const ClosedLoopState& s, int id) override { add("before_man", s, id); }
  void after_maneuver(const ClosedLoopState& s, int id, const ManeuverResult&) override {
    add("after_man", s, id);
  }
  void at_key_time(const ClosedLoopState& s, int id) override { add("key", s, id); }
  void at_grid(const ClosedLoopState& s, int id) override { add("grid", s, id); }

 private:
  void add(const char* hook, const ClosedLoopState& s, int id, double t_other = 0.0) {
    calls.push_back({hook, s.t_s, t_other, id, s.x, s.x_hat, s.P_hat});
  }
};

/// The first index where two call sequences differ (their common length if one is a prefix).
std::size_t first_mismatch(const std::vector<Call>& a, const std::vector<Call>& b) {
  std::size_t i = 0;
  while (i < a.size() && i < b.size() && a[i] == b[i]) ++i;
  return i;
}

std::vector<Call> unbroken(const ClosedLoopSystem& system) {
  ClosedLoopState s = system.reference_initial_state();
  Recorder r;
  fly(system, s, nullptr, r);
  return r.calls;
}

/// Flies `first` to t_b, then `second` from there.
std::vector<Call> broken(const ClosedLoopSystem& first, const ClosedLoopSystem& second,
                         double t_b) {
  ClosedLoopState s = first.reference_initial_state();
  Recorder r;
  fly_until(first, s, t_b, nullptr, r);
  EXPECT_EQ(s.t_s, t_b);
  resume_fly(second, s, nullptr, r);
  return r.calls;
}

// The toy: measurements every 1 s, the burn at 60 s (key times burn− and burn+ there), grid every
// 10 s, steps of at most 0.4 s (so a 1-s interval is cut in 3 steps of 1/3 s: a break off the
// stops would change the steps).
testing::LinearToyOptions Toy(double maneuver_t_s) {
  testing::LinearToyOptions o;
  o.maneuver_t_s = maneuver_t_s;
  o.max_step_s = 0.4;
  return o;
}

TEST(ClosedLoopDriver, FlyUntilThenResumeIsFlyAtEveryKindOfStop) {
  const testing::LinearToySystem toy(Toy(60.0));
  const std::vector<Call> whole = unbroken(toy);
  // The first measurement, a measurement time, the burn time (a measurement, burn−, the burn,
  // burn+ at one time), a grid time (also a measurement), the end (a measurement, a grid point,
  // the key time "end").
  for (const double t_b : {1.0, 7.0, 60.0, 90.0, 120.0}) {
    const std::vector<Call> parts = broken(toy, toy, t_b);
    EXPECT_EQ(parts.size(), whole.size()) << "t_b = " << t_b;
    const std::size_t i = first_mismatch(whole, parts);
    EXPECT_EQ(i, whole.size()) << "t_b = " << t_b << ": first difference at call " << i << " ("
                               << (i < whole.size() ? whole[i].hook : "end")
                               << " at t = " << (i < whole.size() ? whole[i].t_s : -1.0) << ")";
  }
}

// Broken twice (a branch of a branch): to 7 s, on to 60 s (resume_fly with an end), then to the
// end.
TEST(ClosedLoopDriver, BrokenTwiceIsFly) {
  const testing::LinearToySystem toy(Toy(60.0));
  const std::vector<Call> whole = unbroken(toy);
  ClosedLoopState s = toy.reference_initial_state();
  Recorder r;
  fly_until(toy, s, 7.0, nullptr, r);
  resume_fly(toy, s, nullptr, r, 60.0);
  EXPECT_EQ(s.t_s, 60.0);
  EXPECT_THROW(resume_fly(toy, s, nullptr, r, 30.0), std::invalid_argument);  // behind the state
  resume_fly(toy, s, nullptr, r);
  EXPECT_EQ(r.calls.size(), whole.size());
  EXPECT_EQ(first_mismatch(whole, r.calls), whole.size());
}

// A branch: flown on the burn-at-60-s system to 60 s, resumed on the burn-at-80-s system. The two
// timelines agree before 60 s and the toy's flight before a burn does not depend on its time, so
// this is the 80-s system's own flight.
TEST(ClosedLoopDriver, ResumeOnAnotherSystemIsThatSystemsFlight) {
  const testing::LinearToySystem early(Toy(60.0));
  const testing::LinearToySystem late(Toy(80.0));
  const std::vector<Call> whole = unbroken(late);
  const std::vector<Call> parts = broken(early, late, 60.0);
  EXPECT_EQ(parts.size(), whole.size());
  EXPECT_EQ(first_mismatch(whole, parts), whole.size());
  // And it is not the early system's (the check can see a difference).
  EXPECT_LT(first_mismatch(unbroken(early), parts), parts.size());
}

TEST(ClosedLoopDriver, BreakingOrResumingOffAStopIsRefused) {
  const testing::LinearToySystem toy(Toy(60.0));
  ClosedLoopState s = toy.reference_initial_state();
  Recorder r;
  try {
    fly_until(toy, s, 7.5, nullptr, r);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not a stop"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(r.calls.empty());
  s.t_s = 7.5;
  EXPECT_THROW(resume_fly(toy, s, nullptr, r), std::invalid_argument);
  s.t_s = 10.0;
  EXPECT_THROW(fly_until(toy, s, 7.0, nullptr, r), std::invalid_argument);  // behind the state
}

TEST(ClosedLoopDriver, BranchTimesOfTimelines) {
  const testing::LinearToySystem a(Toy(60.0)), b(Toy(80.0));
  const EventTimeline& ta = a.timeline();
  const EventTimeline& tb = b.timeline();
  // Both measure at 60 s; then a has burn− (order 1) where b has its 61-s measurement.
  EXPECT_EQ(first_difference_s(ta, tb), 60.0);
  EXPECT_EQ(first_difference_s(ta, ta), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(branch_mismatch(ta, tb, 60.0).empty());
  EXPECT_NE(branch_mismatch(ta, tb, 61.0).find("differ at t = 60 s"), std::string::npos)
      << branch_mismatch(ta, tb, 61.0);
  EXPECT_NE(branch_mismatch(ta, tb, 30.5).find("not a stop"), std::string::npos);
  EXPECT_EQ(latest_branch_time({&ta, &tb}, 1e9), 60.0);
  EXPECT_EQ(latest_branch_time({&tb, &ta}, 1e9), 60.0);
  EXPECT_EQ(latest_branch_time({&ta, &tb}, 45.5), 45.0);  // the latest stop at or before
  EXPECT_EQ(latest_branch_time({&ta}, 45.5), 45.0);
  // A different largest step: no common steps at all.
  testing::LinearToyOptions other_step = Toy(80.0);
  other_step.max_step_s = 0.5;
  const testing::LinearToySystem c(other_step);
  EXPECT_EQ(first_difference_s(ta, c.timeline()), 0.0);
  EXPECT_NE(branch_mismatch(ta, c.timeline(), 10.0).find("largest steps differ"),
            std::string::npos);
  EXPECT_FALSE(latest_branch_time({&ta, &c.timeline()}, 1e9).has_value());
  // Measurements every 2 s against every 1 s: they differ at 1 s, which is no stop of the 2-s
  // one, and the start does not count.
  testing::LinearToyOptions sparse = Toy(60.0);
  sparse.measurement_interval_s = 2.0;
  const testing::LinearToySystem d(sparse);
  EXPECT_EQ(first_difference_s(ta, d.timeline()), 1.0);
  EXPECT_FALSE(latest_branch_time({&ta, &d.timeline()}, 1e9).has_value());
}

}  // namespace
}  // namespace lincov_mc::core
