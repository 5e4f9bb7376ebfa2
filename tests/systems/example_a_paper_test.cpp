// The plan on scenarios/example_a_paper.toml (Example A with the readings of the inputs the paper
// leaves open that reproduce it; docs/defaults.md, "Example A as the paper's results read it"):
// the paper's pattern — no midcourse and T−10 fail the ±4 m 3σ arrival requirement, T−2 and T−5
// meet it, T−5 is selected — with the midcourse 3σ Δv of T−2 and T−5 within ×1.5 of the paper's
// 15 and 6 cm/s (Geller 2006, Fig. 4).

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/studies/planning.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/systems/rendezvous_scenario.hpp"

namespace lincov_mc::systems {
namespace {

std::unique_ptr<core::ClosedLoopSystem> Build(const core::Scenario& s) {
  return make_rendezvous_system(s, std::nullopt);
}

const studies::PlanOptionResult& Option(const studies::PlanResult& plan, const std::string& name) {
  for (const studies::PlanOptionResult& o : plan.options) {
    if (o.name == name) return o;
  }
  ADD_FAILURE() << "no option " << name;
  return plan.options.front();
}

TEST(ExampleAPaper, PlanSelectsTMinus5WithThePapersMidcourseDv) {
  const core::Scenario scenario = systems::load_scenario(
      std::filesystem::path(LINCOV_MC_SOURCE_DIR) / "scenarios" / "example_a_paper.toml");
  const studies::PlanResult plan = studies::run_plan(scenario, Build);
  ASSERT_EQ(plan.options.size(), 4u);
  ASSERT_TRUE(plan.selected.has_value()) << "no option meets the requirement";
  EXPECT_EQ(plan.options[*plan.selected].name, "T-5 min");
  EXPECT_DOUBLE_EQ(plan.requirement_sigma3_m, 4.0);

  EXPECT_FALSE(Option(plan, "none").meets_requirement);
  EXPECT_TRUE(Option(plan, "T-2 min").meets_requirement);
  EXPECT_TRUE(Option(plan, "T-5 min").meets_requirement);
  EXPECT_FALSE(Option(plan, "T-10 min").meets_requirement);

  // The paper: T−2 15 cm/s, T−5 6 cm/s 3σ; within ×1.5 either way.
  const double dv2 = Option(plan, "T-2 min").midcourse_dv_sigma3_m_s;
  const double dv5 = Option(plan, "T-5 min").midcourse_dv_sigma3_m_s;
  EXPECT_GE(dv2, 0.15 / 1.5);
  EXPECT_LE(dv2, 0.15 * 1.5);
  EXPECT_GE(dv5, 0.06 / 1.5);
  EXPECT_LE(dv5, 0.06 * 1.5);
  std::printf(
      "[ measured ] example_a_paper plan: T-2 %.1f cm/s (%.2f m), T-5 %.1f cm/s (%.2f m), "
      "selected %s, %.2f s wall\n",
      100 * dv2, Option(plan, "T-2 min").arrival_sigma3_m.maxCoeff(), 100 * dv5,
      Option(plan, "T-5 min").arrival_sigma3_m.maxCoeff(),
      plan.options[*plan.selected].name.c_str(), plan.timing_s);
}

}  // namespace
}  // namespace lincov_mc::systems
