// The [study] sweep of `lincov-mc lincov` (app/study.hpp) on scenarios/example_b_short.toml: one
// LinCov per value of the feature knowledge error, written per value with the combined
// study.json; the relative position and attitude navigation errors at 0.6 m grow with the feature
// knowledge error; the report's error-against-range plots render in headless Chromium.

#include "study.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "browser.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/validation/report.hpp"

namespace lincov_mc::app {
namespace {

namespace fs = std::filesystem;

const StudyPoint& at_key(const StudyCase& c, const std::string& name) {
  for (const StudyPoint& p : c.key_times) {
    if (p.name == name) return p;
  }
  throw std::runtime_error("no key time " + name);
}

struct StudyRun {
  core::Scenario scenario;
  StudyResult study;
  fs::path dir;
};

/// The study of example_b_short.toml, run once for the tests of this file and written out.
const StudyRun& study_run() {
  static const StudyRun r = [] {
    StudyRun x;
    x.scenario = systems::load_scenario(fs::path("scenarios") / "example_b_short.toml");
    x.study = run_lincov_study(x.scenario, {}, {});
    x.dir = fs::temp_directory_path() / ("lincov_mc_study_test_" + std::to_string(::getpid()));
    fs::remove_all(x.dir);
    write_study_outputs(x.study, x.scenario, x.dir);
    return x;
  }();
  return r;
}

// One result per value, each in study/<value>/, in the combined study.json; the file's own value
// (0.001 m) is the nominal case shown in the report.
TEST(Study, OneLincovPerValueWrittenPerValueAndCombined) {
  const StudyRun& r = study_run();
  ASSERT_EQ(r.study.cases.size(), 3u);
  ASSERT_TRUE(r.study.nominal.has_value());
  EXPECT_EQ(*r.study.nominal, 1u);
  std::ifstream in(r.dir / "study.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j.at("cases").size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const StudyCase& c = r.study.cases[i];
    EXPECT_EQ(c.value, r.scenario.study->values[i]);
    EXPECT_TRUE(fs::exists(r.dir / c.dir / "lincov.json")) << c.dir;
    EXPECT_TRUE(fs::exists(r.dir / c.dir / "lincov_history.csv")) << c.dir;
    EXPECT_EQ(j["cases"][i]["dir"].get<std::string>(), c.dir.generic_string());
    // The curve spans the short approach, from the first grid point (10 s in: 4.8 m) to 0.6 m.
    ASSERT_FALSE(c.curve.empty());
    EXPECT_NEAR(c.curve.front().range_m, 4.8, 0.01);
    EXPECT_NEAR(c.curve.back().range_m, 0.6, 0.01);
    EXPECT_EQ(j["cases"][i]["error_vs_range"].size(), c.curve.size());
  }
  for (const char* f : {"lincov.json", "report.html", "summary.md", "study.md"}) {
    EXPECT_TRUE(fs::exists(r.dir / f)) << f;
  }
}

// The filter does not model the features' position errors (they are truth parameters only), so P̂
// is the same for every value while the true navigation error P_true grows with the error: at
// 0.6 m, relative position and attitude errors increase strictly from 0 to 0.1 cm to 1 cm, and the
// 1-cm case is well above the 0-cm case (a 1-cm 3σ feature error at 0.6 m is 17 mrad 3σ of line
// of sight, against the camera's 1 mrad 3σ noise). LinCov is deterministic: no sampling bound.
TEST(Study, NavigationErrorAtTheEndGrowsWithFeatureKnowledgeError) {
  const StudyRun& r = study_run();
  double last_pos = -1.0, last_att = -1.0;
  for (const StudyCase& c : r.study.cases) {
    const StudyPoint& p = at_key(c, "range_0.6m");
    const double pos = p.position_P_true_sigma3_m.norm();
    const double att = p.attitude_P_true_sigma3_rad.norm();
    std::printf(
        "[ study ] %s: at %.3f m, position 3σ %.4f m (P̂ %.4f), attitude 3σ %.4f rad (P̂ %.4f)\n",
        c.label.c_str(), p.range_m, pos, p.position_P_hat_sigma3_m.norm(), att,
        p.attitude_P_hat_sigma3_rad.norm());
    EXPECT_GT(pos, last_pos) << c.label;
    EXPECT_GT(att, last_att) << c.label;
    EXPECT_NEAR(p.position_P_hat_sigma3_m.norm(),
                at_key(r.study.cases.front(), "range_0.6m").position_P_hat_sigma3_m.norm(), 1e-9);
    last_pos = pos;
    last_att = att;
  }
  const StudyPoint& none = at_key(r.study.cases.front(), "range_0.6m");
  const StudyPoint& cm = at_key(r.study.cases.back(), "range_0.6m");
  EXPECT_GT(cm.position_P_true_sigma3_m.norm(), 1.5 * none.position_P_true_sigma3_m.norm());
  EXPECT_GT(cm.attitude_P_true_sigma3_rad.norm(), 3.0 * none.attitude_P_true_sigma3_rad.norm());
}

// The study's report.html in headless Chromium: no console message, every plot drawn, the two
// error-against-range plots (range-attitude, range-position) among them.
TEST(Study, ReportRendersTheErrorAgainstRangePlotsInChromium) {
  const auto chromium = testing::find_chromium();
  if (!chromium) GTEST_SKIP() << "chromium not found (Debian package chromium; CI installs it)";
  if (!validation::gnuplot_available()) GTEST_SKIP() << "gnuplot not installed (gnuplot-nox)";
  const StudyRun& r = study_run();
  const StudyReport rep = study_report(r.study, r.scenario);
  const StudyCase& shown = r.study.cases.at(*r.study.nominal);
  const std::vector<std::string> ids =
      validation::lincov_plot_ids(shown.lincov, rep.setup, rep.data);
  EXPECT_NE(std::find(ids.begin(), ids.end(), "range-attitude"), ids.end());
  EXPECT_NE(std::find(ids.begin(), ids.end(), "range-position"), ids.end());
  const testing::BrowserRender page = testing::render_in_chromium(*chromium, r.dir / "report.html");
  EXPECT_TRUE(testing::RenderedWithEveryPlot(page, ids));
}

}  // namespace
}  // namespace lincov_mc::app
