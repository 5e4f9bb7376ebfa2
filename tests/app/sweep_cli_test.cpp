// `lincov-mc sweep` through the real executable: its points equal `lincov` runs of the same
// values, bit for bit; the thread count changes nothing; 2-D and plan sweeps write their
// contracts; a bad key or value exits 2 before anything is written.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <vector>

#include "cli_support.hpp"

namespace lincov_mc::app {
namespace {

namespace fs = std::filesystem;

using testing::CountLines;
using testing::Quoted;
using testing::ReadAll;
using testing::RunCli;
using testing::RunResult;
using testing::Scratch;

const char* kScenario = "scenarios/translational.toml";
const char* kNoise = "sensors.range_camera.range_noise_sigma3_m";

nlohmann::json read_json(const fs::path& file) { return nlohmann::json::parse(ReadAll(file)); }

/// A lincov.json without what differs between two runs of the same computation: the
/// provenance and the wall times.
nlohmann::json statistics_of(nlohmann::json j) {
  j.erase("provenance");
  j.erase("timing_s");
  return j;
}

/// translational.toml with the range noise's line replaced: the file a user would edit.
fs::path edited_scenario(const fs::path& dir, double noise_sigma3_m) {
  const std::string text = ReadAll(fs::path(LINCOV_MC_SOURCE_DIR) / kScenario);
  const std::regex line(R"(range_noise_sigma3_m = [0-9.]+)");
  const std::string edited = std::regex_replace(
      text, line, "range_noise_sigma3_m = " + nlohmann::json(noise_sigma3_m).dump());
  EXPECT_NE(edited, text);
  const fs::path file = dir / ("translational_" + std::to_string(noise_sigma3_m) + ".toml");
  std::ofstream(file) << edited;
  return file;
}

TEST(SweepCli, EachPointEqualsALincovRunOfTheSameValueBitForBit) {
  const fs::path dir = Scratch("sweep_1d");
  const fs::path out = dir / "out";
  const RunResult r = RunCli(std::string("sweep ") + kScenario + " --set " + kNoise +
                                 "=0.5,2.5 --threads 2 --out " + Quoted(out.string()),
                             dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json sweep = read_json(out / "sweep.json");
  EXPECT_EQ(sweep.at("format"), "lincov-mc sweep");
  EXPECT_EQ(sweep.at("engine"), "lincov");
  ASSERT_EQ(sweep.at("points").size(), 2u);
  for (const double value : {0.5, 2.5}) {
    const std::size_t i = value == 0.5 ? 0 : 1;
    const nlohmann::json& p = sweep.at("points").at(i);
    EXPECT_EQ(p.at("values").at(kNoise), value);
    const fs::path alone = dir / ("alone" + std::to_string(i));
    const RunResult l = RunCli("lincov " + Quoted(edited_scenario(dir, value).string()) +
                                   " --out " + Quoted(alone.string()),
                               dir, "lincov" + std::to_string(i));
    ASSERT_EQ(l.status, 0) << l.err;
    const nlohmann::json mine = read_json(out / p.at("dir").get<std::string>() / "lincov.json");
    const nlohmann::json theirs = read_json(alone / "lincov.json");
    ASSERT_TRUE(mine.contains("key_times"));
    EXPECT_TRUE(statistics_of(mine) == statistics_of(theirs))
        << "point " << i << ": "
        << nlohmann::json::diff(statistics_of(mine), statistics_of(theirs)).dump().substr(0, 2000);
    // The point's arrival output is the lincov run's D_true 3σ at arrival- (rel.r, downrange).
    EXPECT_GT(p.at("outputs").at("arrival_sigma3_m.downrange").get<double>(), 0.0);
  }
  // The noisier sensor arrives wider.
  EXPECT_LT(sweep["points"][0]["outputs"]["arrival_max_axis_sigma3_m"].get<double>(),
            sweep["points"][1]["outputs"]["arrival_max_axis_sigma3_m"].get<double>());
  EXPECT_EQ(CountLines(ReadAll(out / "sweep.csv")), 3u);
  const std::string html = ReadAll(out / "report.html");
  for (const char* id : {"id=\"line-arrival\"", "id=\"line-dv\"", "<svg", "Provenance"}) {
    EXPECT_NE(html.find(id), std::string::npos) << id;
  }
  for (const char* file : {"summary.md", "manifest.json", "sweep/1/lincov_history.csv"}) {
    EXPECT_TRUE(fs::exists(out / file)) << file;
  }
  EXPECT_TRUE(read_json(out / "sweep.json").contains("provenance"));
  // The folder holds a sweep: refused without --force, replaced with it (sweep/ included).
  const std::string again =
      std::string("sweep ") + kScenario + " --set " + kNoise + "=1 --out " + Quoted(out.string());
  EXPECT_EQ(RunCli(again, dir, "again").status, 2);
  ASSERT_EQ(RunCli(again + " --force", dir, "forced").status, 0);
  EXPECT_FALSE(fs::exists(out / "sweep" / "1"));
  EXPECT_EQ(read_json(out / "sweep.json").at("points").size(), 1u);
}

TEST(SweepCli, TheThreadCountChangesNoResult) {
  const fs::path dir = Scratch("sweep_threads");
  nlohmann::json points[2];
  for (const int threads : {1, 2}) {
    const std::string count = std::to_string(threads);
    const fs::path out = dir / ("out" + count);
    const RunResult r =
        RunCli(std::string("sweep ") + kScenario + " --set maneuvers.midcourse.t_s=1300:1600:4" +
                   " --threads " + count + " --out " + Quoted(out.string()),
               dir, "threads" + count);
    ASSERT_EQ(r.status, 0) << r.err;
    nlohmann::json j = read_json(out / "sweep.json");
    EXPECT_EQ(j.at("threads"), threads);
    for (nlohmann::json& p : j.at("points")) {
      p.erase("run_time_s");
      p["lincov"] = statistics_of(read_json(out / p.at("dir").get<std::string>() / "lincov.json"));
    }
    points[threads - 1] = j.at("points");
  }
  ASSERT_EQ(points[0].size(), 4u);
  EXPECT_TRUE(points[0] == points[1])
      << nlohmann::json::diff(points[0], points[1]).dump().substr(0, 2000);
  EXPECT_EQ(points[0][1]["values"]["maneuvers.midcourse.t_s"], 1400.0);
}

TEST(SweepCli, ATwoDimensionalSweepDrawsHeatMaps) {
  const fs::path dir = Scratch("sweep_2d");
  const fs::path out = dir / "out";
  // SCENARIO after the repeated options: each --set and --output takes one value.
  const RunResult r = RunCli(std::string("sweep --set ") + kNoise +
                                 "=0.5:4:2:log --set maneuvers[1].t_s=1400,1500 --output " +
                                 "arrival --output midcourse+:P_true:rel.v --out " +
                                 Quoted(out.string()) + " " + kScenario,
                             dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = read_json(out / "sweep.json");
  ASSERT_EQ(j.at("points").size(), 4u);
  EXPECT_EQ(j.at("axes").at(0).at("spacing"), "log");
  EXPECT_EQ(j["points"][2]["index"], nlohmann::json({1, 0}));
  EXPECT_EQ(j["points"][2]["values"]["maneuvers[1].t_s"], 1400.0);
  EXPECT_EQ(j.at("columns").size(), 7u);  // 4 arrival + 3 rel.v components
  EXPECT_FALSE(j.at("columns").at(4).at("name").get<std::string>().empty());
  const std::string csv = ReadAll(out / "sweep.csv");
  EXPECT_EQ(CountLines(csv), 5u);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            std::string("index0,index1,") + kNoise +
                ",maneuvers[1].t_s,arrival_sigma3_m.downrange,arrival_sigma3_m.crosstrack,"
                "arrival_sigma3_m.altitude,arrival_max_axis_sigma3_m,"
                "midcourse+.P_true.rel.v.downrange_sigma3,midcourse+.P_true.rel.v.crosstrack_"
                "sigma3,midcourse+.P_true.rel.v.altitude_sigma3,requirement_sigma3_m");
  const std::string html = ReadAll(out / "report.html");
  EXPECT_NE(html.find("id=\"heat-arrival_max_axis_sigma3_m\""), std::string::npos);
  EXPECT_NE(html.find("id=\"heat-midcourse+.P_true.rel.v.altitude_sigma3\""), std::string::npos);
  EXPECT_EQ(html.find("No plot"), std::string::npos);
}

TEST(SweepCli, ABadKeyOrValueExitsTwoNamingItAndWritesNothing) {
  const fs::path dir = Scratch("sweep_bad");
  const std::vector<std::pair<std::string, std::string>> bad = {
      {std::string("--set ") + kNoise + "=1,-1",
       std::string("the point ") + kNoise + "=-1 is refused"},
      {"--set sensors.range_camera.no_such_key=1,2", "sensors.range_camera.no_such_key"},
      {"--set maneuvers.nowhere.t_s=1", "no entry named 'nowhere' in 'maneuvers'"},
      {"--set maneuvers.midcourse.t_s=1500,1900", "maneuvers.midcourse.t_s=1900 is refused"},
      {std::string("--set ") + kNoise + "=1:2:1", "option '--set"},
      {std::string("--set ") + kNoise + "=1 --output nowhere:D_true:rel.r", "no key time"},
      {std::string("--set ") + kNoise + "=1 --plan", "planning"},
      {std::string("--set ") + kNoise + "=1 --threads -1", "--threads"},
  };
  int n = 0;
  for (const auto& [args, message] : bad) {
    const fs::path out = dir / ("out" + std::to_string(n));
    const RunResult r =
        RunCli(std::string("sweep ") + kScenario + " " + args + " --out " + Quoted(out.string()),
               dir, "bad" + std::to_string(n++));
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(CountLines(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << args;
  }
}

TEST(SweepCli, APlanSweepOnExampleANamesTheSelectedOptionPerPoint) {
  const fs::path dir = Scratch("sweep_plan");
  const fs::path out = dir / "out";
  const RunResult r = RunCli(
      "sweep scenarios/example_a.toml --plan --set "
      "planning.arrival_position_dispersion_sigma3_m=2,6 --out " +
          Quoted(out.string()),
      dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = read_json(out / "sweep.json");
  EXPECT_EQ(j.at("engine"), "plan");
  ASSERT_EQ(j.at("points").size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    const nlohmann::json& p = j["points"][i];
    const nlohmann::json plan = read_json(out / p.at("dir").get<std::string>() / "plan.json");
    EXPECT_EQ(p.at("selected"), plan.at("selected"));
    EXPECT_EQ(p.at("requirement_sigma3_m"), i == 0 ? 2.0 : 6.0);
    EXPECT_EQ(plan.at("requirement").at("arrival_position_sigma3_m"), p.at("requirement_sigma3_m"));
  }
  // A looser requirement never needs more Δv.
  const auto dv = [&](std::size_t i) {
    const nlohmann::json& v = j["points"][i]["outputs"]["selected_total_dv_sigma3_m_s"];
    return v.is_null() ? 1e300 : v.get<double>();
  };
  EXPECT_LE(dv(1), dv(0));
  EXPECT_FALSE(j["points"][1]["selected"].is_null());
  const std::string html = ReadAll(out / "report.html");
  EXPECT_NE(html.find("id=\"line-selected\""), std::string::npos);
  EXPECT_NE(html.find("id=\"line-options_arrival\""), std::string::npos);
  EXPECT_TRUE(j["points"][0]["outputs"].contains("T-5 min.total_dv_sigma3_m_s"));

  // A swept planning option renames its candidate: the columns name the options by position.
  const fs::path renamed = dir / "renamed";
  const RunResult n = RunCli(
      "sweep scenarios/example_a.toml --plan --set "
      "planning.midcourse_options_min_before_arrival[2]=8,10 --out " +
          Quoted(renamed.string()),
      dir, "renamed");
  ASSERT_EQ(n.status, 0) << n.err;
  const nlohmann::json k = read_json(renamed / "sweep.json");
  EXPECT_TRUE(k["points"][1]["outputs"].contains("option3.total_dv_sigma3_m_s"));
  EXPECT_FALSE(k["points"][1]["outputs"].contains("T-8 min.total_dv_sigma3_m_s"));
  const nlohmann::json plan = read_json(renamed / "sweep/1/plan.json");
  EXPECT_EQ(plan["options"][3]["name"], "T-10 min");
  EXPECT_EQ(k["points"][1]["outputs"]["option3.total_dv_sigma3_m_s"],
            plan["options"][3]["total_dv_sigma3_m_s"]);
}

}  // namespace
}  // namespace lincov_mc::app
