// The sweep on scenarios/translational.toml: every point validated before anything runs, the
// points' LinCov the same as alone and whatever the thread count, the outputs' definitions.

#include "lincov_mc/studies/sweep.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "lincov_mc/core/engine_results.hpp"
#include "lincov_mc/core/input_error.hpp"
#include "lincov_mc/studies/sweep_output.hpp"
#include "lincov_mc/systems/registry.hpp"

namespace lincov_mc::studies {
namespace {

const std::filesystem::path kTranslational =
    std::filesystem::path(LINCOV_MC_SOURCE_DIR) / "scenarios" / "translational.toml";

std::unique_ptr<core::ClosedLoopSystem> build(const core::Scenario& s) {
  return systems::find_system(s.info.system_name)->make(s, std::nullopt, 1.0);
}

SweepResult sweep(const std::vector<std::string>& sets, int threads,
                  const std::vector<std::string>& outputs = {}) {
  SweepRequest r;
  r.axes = parse_sweep_axes(sets);
  for (const std::string& o : outputs) r.outputs.push_back(parse_output_spec(o));
  r.threads = threads;
  PreparedSweep p = prepare_sweep(kTranslational, r, build);
  return run_sweep(p, build);
}

constexpr const char* kNoise = "sensors.range_camera.range_noise_sigma3_m";

TEST(Sweep, EachPointIsTheLinCovOfItsScenarioAloneWhateverTheThreads) {
  const SweepResult one = sweep({std::string(kNoise) + "=0.5,1,4"}, 1);
  const SweepResult two = sweep({std::string(kNoise) + "=0.5,1,4"}, 2);
  ASSERT_EQ(one.points.size(), 3u);
  EXPECT_EQ(one.threads, 1);
  EXPECT_EQ(two.threads, 2);
  for (std::size_t i = 0; i < 3; ++i) {
    const std::vector<core::ScenarioOverride> o = {{kNoise, one.points[i].values[0]}};
    const core::Scenario s = systems::load_scenario(kTranslational, o);
    const lincov::LinCovResults alone = lincov::run_lincov(*build(s), {});
    EXPECT_TRUE(core::results_identical(*one.points[i].lincov, alone)) << i;
    EXPECT_TRUE(core::results_identical(*two.points[i].lincov, alone)) << i;
    EXPECT_EQ(one.points[i].outputs, two.points[i].outputs);
  }
  // A noisier range sensor: a larger arrival dispersion (the point runs its own value).
  const std::size_t worst = 3;  // arrival_max_axis_sigma3_m
  ASSERT_EQ(one.columns[worst].name, "arrival_max_axis_sigma3_m");
  EXPECT_LT(one.points[0].outputs[worst], one.points[2].outputs[worst]);
}

TEST(Sweep, DefaultOutputsAreThePlansArrivalAndDvFigures) {
  const SweepResult r = sweep({"maneuvers.midcourse.t_s=1400,1500"}, 2);
  ASSERT_EQ(r.columns.size(), 5u);
  for (const SweepPointResult& p : r.points) {
    EXPECT_EQ(p.arrival_key_time, "arrival-");
    const studies::PlanOptionResult f = studies::option_figures(
        {"", std::nullopt}, *p.lincov, "", 1800.0, "rel.r", 1e9, kTranslational);
    for (int a = 0; a < 3; ++a) EXPECT_EQ(p.outputs[a], f.arrival_sigma3_m(a));
    EXPECT_EQ(p.outputs[3], f.arrival_sigma3_m.maxCoeff());
    EXPECT_EQ(p.outputs[4], f.total_dv_sigma3_m_s);
    EXPECT_TRUE(std::isnan(p.requirement_sigma3_m));  // no [planning]
  }
  // The swept burn time is the point's: its LinCov has the midcourse there.
  EXPECT_EQ(r.points[0].lincov->maneuvers.at(1).t_s, 1400.0);
  EXPECT_EQ(r.points[1].lincov->maneuvers.at(1).t_s, 1500.0);
}

TEST(Sweep, ABlockOutputIsThe3SigmaOfItsMatrixAtItsKeyTime) {
  const SweepResult r = sweep({std::string(kNoise) + "=1,2"}, 1, {"midcourse-:P_hat:rel.v"});
  ASSERT_EQ(r.columns.size(), 3u);
  EXPECT_EQ(r.columns[0].name, "midcourse-.P_hat.rel.v.downrange_sigma3");
  EXPECT_EQ(r.columns[0].unit, "m/s");
  const SweepPointResult& p = r.points[1];
  const core::KeyTimeResult& k = p.lincov->key_times.at(3);
  ASSERT_EQ(k.name, "midcourse-");
  const core::StateBlock& v = p.lincov->report_layout.block("rel.v");
  for (int i = 0; i < 3; ++i) {
    const int j = v.error_offset + i;
    EXPECT_EQ(p.outputs[i], 3.0 * std::sqrt(k.stats.report_P_hat(j, j)));
  }
}

TEST(Sweep, ATwoDimensionalGridRunsEveryPair) {
  const SweepResult r =
      sweep({std::string(kNoise) + "=1,2", "maneuvers.midcourse.t_s=1400:1500:3"}, 2);
  ASSERT_EQ(r.points.size(), 6u);
  EXPECT_EQ(r.points[4].index, (std::vector<std::size_t>{1, 1}));
  EXPECT_EQ(r.points[4].values, (std::vector<double>{2.0, 1450.0}));
  EXPECT_EQ(r.points[4].lincov->maneuvers.at(1).t_s, 1450.0);
  const std::string html = sweep_html(r);
  EXPECT_NE(html.find("id=\"heat-arrival_max_axis_sigma3_m\""), std::string::npos);
  const std::string csv = sweep_csv(r);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);
}

TEST(Sweep, ABadPointIsRefusedBeforeAnythingRunsNamingTheKeyAndValue) {
  SweepRequest r;
  r.axes = parse_sweep_axes({std::string(kNoise) + "=1,-2"});
  try {
    (void)prepare_sweep(kTranslational, r, build);
    FAIL() << "a negative noise was accepted";
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.key(), kNoise);
    EXPECT_NE(e.message().find(std::string("the point ") + kNoise + "=-2 is refused"),
              std::string::npos)
        << e.what();
  }
  r.axes = parse_sweep_axes({"maneuvers.midcourse.t_s=1500,2500"});  // after the arrival
  EXPECT_THROW((void)prepare_sweep(kTranslational, r, build), core::InputError);
  r.axes = parse_sweep_axes({"sensors.range_camera.no_such_key=1"});
  EXPECT_THROW((void)prepare_sweep(kTranslational, r, build), core::InputError);
  // An output the scenario does not have, and a plan of a scenario without [planning].
  r.axes = parse_sweep_axes({std::string(kNoise) + "=1"});
  r.outputs = {parse_output_spec("nowhere:D_true:rel.r")};
  EXPECT_THROW((void)prepare_sweep(kTranslational, r, build), core::InputError);
  r.outputs = {parse_output_spec("start:D_true:rel.nothing")};
  EXPECT_THROW((void)prepare_sweep(kTranslational, r, build), core::InputError);
  r.outputs.clear();
  r.engine = SweepEngine::kPlan;
  EXPECT_THROW((void)prepare_sweep(kTranslational, r, build), core::InputError);
}

TEST(SweepReport, AnOutputWithNoValueAnywhereIsSaidNotDrawn) {
  // A plan sweep where no option meets the requirement at any point: the selected option's Δv
  // is undefined everywhere; its plot says so and the others are drawn.
  SweepResult r;
  r.request.axes = parse_sweep_axes({"k=1,2"});
  r.request.engine = SweepEngine::kPlan;
  r.scenario = "synthetic";
  r.columns = {{"selected_total_dv_sigma3_m_s", "m/s", "selected", "selected", "selected", false},
               {"best_arrival_max_axis_sigma3_m", "m", "best_arrival", "best", "best", true}};
  for (std::size_t i = 0; i < 2; ++i) {
    SweepPointResult p;
    p.index = {i};
    p.values = {double(i + 1)};
    p.outputs = {std::numeric_limits<double>::quiet_NaN(), 5.0 + double(i)};
    p.requirement_sigma3_m = 4.0;
    r.points.push_back(p);
  }
  const std::string html = sweep_html(r);
  EXPECT_NE(html.find("No plot: no point has a value"), std::string::npos);
  EXPECT_EQ(html.find("gnuplot failed"), std::string::npos) << html.substr(0, 3000);
  EXPECT_NE(html.find("<figure class=\"plot\" id=\"line-best_arrival\"><svg"), std::string::npos);
  EXPECT_NE(sweep_csv(r).find("0,1,,5,4,\n"), std::string::npos) << sweep_csv(r);
}

}  // namespace
}  // namespace lincov_mc::studies
