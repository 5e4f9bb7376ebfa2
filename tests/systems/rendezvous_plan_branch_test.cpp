// The plan on the short Example A (tests/support/short_example_a.hpp: 400 s, options T−0.5, T−1,
// T−2 min before the 340-s arrival) branched — the options' shared flight before the earliest
// burn (220 s) flown once, each option resumed from it — against one full LinCov run per option;
// the branch time the plan takes, and when it falls back to full runs; a resume on a system of
// another layout.
//
// Bound: exact. A branched option does the same floating-point operations in the same order as
// its full run (the same steps and events, the carried covariance and the engine's state copied
// at the branch), so its LinCov results (SameLinCovResults: every key time, Δv, grid point) and
// its plan figures are compared with ==. Checked once: resume_fly() starting after the events at
// the branch time (one event late) fails this test, as does a branch time one stop later.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/studies/planning.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/systems/rendezvous_scenario.hpp"
#include "lincov_results_equal.hpp"
#include "linear_toy_system.hpp"
#include "short_example_a.hpp"

namespace lincov_mc::studies {
namespace {

core::Scenario ShortA() {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("lincov_mc_plan_branch_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return systems::load_scenario(testing::short_example_a(dir, "[0.5, 1.0, 2.0]"));
}

std::unique_ptr<core::ClosedLoopSystem> Build(const core::Scenario& s) {
  return systems::make_rendezvous_system(s, std::nullopt);
}

/// plan.json without the wall times and the branching (what may differ between the two ways).
nlohmann::ordered_json Figures(const PlanResult& plan) {
  nlohmann::ordered_json j = plan_json(plan);
  for (const char* k : {"timing_s", "branched_at_s", "branch_points_s", "branching"}) j.erase(k);
  for (auto& o : j.at("options")) o.erase("lincov_time_s");
  return j;
}

TEST(RendezvousPlanBranch, ABranchedPlanIsTheFullRuns) {
  const core::Scenario scenario = ShortA();
  PlanOptions full;
  full.branch = false;
  const PlanResult branched = run_plan(scenario, Build);
  const PlanResult runs = run_plan(scenario, Build, full);
  ASSERT_TRUE(branched.branched_at_s.has_value()) << branched.branching;
  EXPECT_EQ(*branched.branched_at_s, 340.0 - 120.0);  // the earliest burn, T−2 min
  // Then "none", T−1 and T−0.5 share their flight to T−1's burn, "none" and T−0.5 to T−0.5's.
  EXPECT_EQ(branched.branch_points_s, (std::vector<double>{220.0, 280.0, 310.0}));
  EXPECT_TRUE(runs.branch_points_s.empty());
  EXPECT_FALSE(runs.branched_at_s.has_value());
  EXPECT_NE(runs.branching.find("full runs"), std::string::npos);
  ASSERT_EQ(branched.lincov.size(), 4u);
  ASSERT_EQ(runs.lincov.size(), 4u);
  for (std::size_t i = 0; i < runs.lincov.size(); ++i) {
    EXPECT_TRUE(testing::SameLinCovResults(branched.lincov[i], runs.lincov[i]))
        << runs.options[i].name;
    EXPECT_EQ(branched.options[i].arrival_cov_m2, runs.options[i].arrival_cov_m2);
  }
  EXPECT_EQ(Figures(branched).dump(), Figures(runs).dump());
  EXPECT_EQ(branched.selected, runs.selected);
  std::printf("[ measured ] short Example A plan: branched at %g s %.2f s wall, full runs %.2f s\n",
              *branched.branched_at_s, branched.timing_s, runs.timing_s);
}

// The plan horizon: every option's run ends at the arrival (340 s) instead of the scenario's
// 400 s, and every figure of the plan is the same as with the whole runs (the stops before the
// horizon, and so the steps and events, are unchanged). Exact, as above.
TEST(RendezvousPlanBranch, EndingAtTheHorizonChangesNoFigure) {
  const core::Scenario scenario = ShortA();
  EXPECT_EQ(plan_horizon_s(scenario), 340.0);
  PlanOptions whole;
  whole.end_at_horizon = false;
  const PlanResult ended = run_plan(scenario, Build);
  const PlanResult runs = run_plan(scenario, Build, whole);
  ASSERT_TRUE(ended.horizon_s.has_value());
  EXPECT_EQ(*ended.horizon_s, 340.0);
  EXPECT_FALSE(runs.horizon_s.has_value());
  nlohmann::ordered_json a = Figures(ended), b = Figures(runs);
  a.erase("horizon_s");
  b.erase("horizon_s");
  EXPECT_EQ(a.dump(), b.dump());
  for (std::size_t i = 0; i < ended.lincov.size(); ++i) {
    const lincov::LinCovResults& e = ended.lincov[i];
    const lincov::LinCovResults& w = runs.lincov[i];
    EXPECT_EQ(e.key_times.back().t_s, 340.0);
    EXPECT_EQ(w.key_times.back().t_s, 400.0);
    EXPECT_LT(e.steps, w.steps);
    // Every key time but "end" (the system's, at its duration: 340 s against 400 s).
    ASSERT_EQ(e.key_times.back().name, "end");
    for (std::size_t k = 0; k + 1 < e.key_times.size(); ++k) {
      EXPECT_EQ(e.key_times[k].name, w.key_times[k].name);
      EXPECT_EQ(e.key_times[k].stats.report_D_true, w.key_times[k].stats.report_D_true)
          << e.key_times[k].name;
    }
  }
}

// The branch time from the candidates' systems: the earliest burn when every option's timeline
// has a stop there and agrees before it; earlier when one differs earlier (a key time only it
// has); none (full runs) when their steps differ from the start, or with one option.
TEST(RendezvousPlanBranch, TheBranchTimeAndTheFallbackToFullRuns) {
  const core::Scenario scenario = ShortA();
  const std::vector<PlanCandidate> candidates = plan_candidates(scenario);
  const auto branch_time = [&](const auto& change, std::string& why) {
    std::vector<std::unique_ptr<core::ClosedLoopSystem>> systems;
    std::vector<const core::ClosedLoopSystem*> views;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      core::Scenario s = candidate_scenario(scenario, candidates[i]);
      if (i == 2) change(s);
      systems.push_back(Build(s));
      views.push_back(systems.back().get());
    }
    return plan_branch_time(candidates, views, why);
  };
  std::string why;
  EXPECT_EQ(branch_time([](core::Scenario&) {}, why), 220.0) << why;
  EXPECT_NE(why.find("t = 220 s"), std::string::npos) << why;
  // A key time at 110 s in one option only: they differ there, and 110 s is a stop of every
  // option (its measurements, a grid time). At 105 s: the latest common stop before it, 100 s.
  for (const double t_key : {110.0, 105.0}) {
    const auto extra_key_time = [&](core::Scenario& s) {
      s.timeline.key_times.push_back({"extra", t_key, core::EventSide::kNone, "", 0});
    };
    EXPECT_EQ(branch_time(extra_key_time, why), t_key == 110.0 ? 110.0 : 100.0) << why;
  }
  const auto finer_steps = [](core::Scenario& s) { s.simulation.covariance_step_s = 0.5; };
  EXPECT_FALSE(branch_time(finer_steps, why).has_value());
  EXPECT_NE(why.find("full runs"), std::string::npos) << why;
  const std::unique_ptr<core::ClosedLoopSystem> one = Build(scenario);
  EXPECT_FALSE(plan_branch_time({candidates[1]}, {one.get()}, why).has_value());
  EXPECT_NE(why.find("one option"), std::string::npos) << why;
}

TEST(RendezvousPlanBranch, AResumeOnASystemOfAnotherLayoutIsRefused) {
  const lincov::LinCovCheckpoint toy = lincov::run_lincov_until(testing::LinearToySystem(), 60.0);
  const std::unique_ptr<core::ClosedLoopSystem> a = Build(ShortA());
  try {
    (void)lincov::resume_lincov(toy, *a);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("cannot resume the checkpoint of system 'linear_toy' at t = 60 s on system "
                     "'rendezvous_6dof': its truth layout differs"),
              std::string::npos)
        << m;
  }
}

}  // namespace
}  // namespace lincov_mc::studies
