// The engine commands through the real executable: compare, lincov, montecarlo + merge, plan and
// check-jacobians write their contracts; bad command-line values exit 2 and write nothing.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../core/scenario_mutation.hpp"
#include "browser.hpp"
#include "cli_support.hpp"
#include "short_example_a.hpp"

namespace lincov_mc::app {
namespace {

namespace fs = std::filesystem;

using testing::ReadAll;
using testing::RunCli;
using testing::RunResult;
using testing::Scratch;

const char* kScenario = "scenarios/translational.toml";

TEST(CommandsCli, CompareWritesTheComparisonContract) {
  const fs::path dir = Scratch("compare");
  const RunResult r =
      RunCli(std::string("compare ") + kScenario + " --samples 40 --threads 2 --quiet" +
                 " --out '" + (dir / "out").string() + "'",
             dir);
  // 0 = agree, 1 = disagree: both are results; anything else is a failure of the command.
  ASSERT_TRUE(r.status == 0 || r.status == 1) << r.status << "\n" << r.err;
  const auto j = nlohmann::json::parse(ReadAll(dir / "out" / "comparison.json"));
  for (const char* key : {"scenario", "samples", "seed", "verdict", "timing_s", "rows"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["samples"], 40);
  EXPECT_EQ(j["verdict"] == "agree", r.status == 0);
  ASSERT_FALSE(j["rows"].empty());
  for (const char* key : {"key_time", "t_s", "matrix", "block", "component", "lincov_sigma",
                          "mc_sigma", "ratio", "interval_95", "interval_997", "inside"}) {
    EXPECT_TRUE(j["rows"][0].contains(key)) << key;
  }
  for (const char* file : {"report.html", "summary.md", "lincov.json", "montecarlo.json"}) {
    EXPECT_TRUE(fs::exists(dir / "out" / file)) << file;
  }
}

// --validity on compare and plan: comparison.json rows carry the predicted σ ratio and whether it
// is outside the family-wise band (docs/outputs.md), lincov.json the events and the predicted
// ratios, and plan.json every option's validity; without the flag none of it is written.
TEST(CommandsCli, ValidityAnnotatesCompareAndPlan) {
  const fs::path dir = Scratch("validity");
  const RunResult r = RunCli(std::string("compare scenarios/translational_coast.toml --samples 40 "
                                         "--threads 2 --quiet --validity --out '") +
                                 (dir / "cmp").string() + "'",
                             dir);
  ASSERT_TRUE(r.status == 0 || r.status == 1) << r.status << "\n" << r.err;
  const auto c = nlohmann::json::parse(ReadAll(dir / "cmp" / "comparison.json"));
  const double hi = c["family_wise"]["interval"][1].get<double>();
  int compared = 0;
  for (const auto& row : c["rows"]) {
    if (!row["excluded"].is_null()) continue;
    ++compared;
    ASSERT_TRUE(row.contains("predicted_ratio")) << row.dump();
    const double p = row["predicted_ratio"].get<double>();
    EXPECT_GE(p, 1.0);  // ΔC is a covariance: it only adds
    EXPECT_EQ(row["predicted_outside"].get<bool>(), p > hi) << row.dump();
  }
  EXPECT_GT(compared, 0);
  const auto lc = nlohmann::json::parse(ReadAll(dir / "cmp" / "lincov.json"));
  ASSERT_TRUE(lc["validity"].contains("predicted_sigma_ratio"));
  EXPECT_EQ(lc["validity"]["predicted_sigma_ratio"]["key_times"].size(), lc["key_times"].size());
  bool propagation = false;
  for (const auto& e : lc["validity"]["events"]) propagation |= e["kind"] == "propagation";
  EXPECT_TRUE(propagation);

  const fs::path scenario = lincov_mc::testing::short_example_a(dir, "[0.5, 1.0, 2.0]");
  for (const bool validity : {false, true}) {
    const fs::path out = dir / (validity ? "plan_v" : "plan");
    const RunResult p =
        RunCli("plan '" + scenario.string() + "' --error-scale 0.1" +
                   (validity ? " --validity" : "") + " --out '" + out.string() + "'",
               dir);
    ASSERT_EQ(p.status, 0) << p.err;
    const auto j = nlohmann::json::parse(ReadAll(out / "plan.json"));
    for (const auto& o : j["options"]) {
      ASSERT_EQ(o.contains("validity"), validity) << o.dump();
      if (!validity) continue;
      for (const char* axis : {"downrange", "crosstrack", "altitude"}) {
        const double ratio = o["validity"]["arrival_predicted_ratio"][axis].get<double>();
        EXPECT_GE(ratio, 1.0);
        EXPECT_NEAR(o["validity"]["arrival_sigma3_second_order_m"][axis].get<double>(),
                    ratio * o["arrival_sigma3_m"][axis].get<double>(), 1e-9);
      }
    }
    EXPECT_EQ(p.out.find("validity (second-order terms") != std::string::npos, validity);
  }
}

// The report `compare` writes, in a real browser (headless Chromium): it loads with no console
// message, its script ran, and every plot the translational system should have is drawn — the 3σ
// histories of the two report blocks (rel.r, rel.v) for D_true, D_nav, P_true and P̂, the
// D_true and P_true ellipses at each of the 8 key times, and the Δv of the 3 maneuvers.
TEST(CommandsCli, CompareReportRendersInChromium) {
  const auto chromium = lincov_mc::testing::find_chromium();
  if (!chromium) GTEST_SKIP() << "chromium not found (Debian package chromium; CI installs it)";
  const fs::path dir = Scratch("compare_browser");
  const RunResult r =
      RunCli(std::string("compare ") + kScenario + " --samples 40 --threads 2 --quiet" +
                 " --out '" + (dir / "out").string() + "'",
             dir);
  ASSERT_TRUE(r.status == 0 || r.status == 1) << r.status << "\n" << r.err;
  const std::string html = ReadAll(dir / "out" / "report.html");
  if (html.find("Plots not available") != std::string::npos) {
    GTEST_SKIP() << "gnuplot not installed (Debian: gnuplot-nox)";
  }
  std::vector<std::string> ids;
  for (const char* block : {"rel.r", "rel.v"}) {
    for (const char* m : {"D_true", "D_nav", "P_true", "P_hat"}) {
      ids.push_back(std::string("history-") + m + "-" + block);
    }
  }
  for (const char* m : {"D_true", "P_true"}) {
    for (const char* k : {"start", "transfer-", "transferplus", "midcourse-", "midcourseplus",
                          "arrival-", "arrivalplus", "end"}) {
      ids.push_back(std::string("ellipse-") + m + "-" + k);
    }
  }
  for (const char* m : {"transfer", "midcourse", "arrival"}) ids.push_back(std::string("dv-") + m);
  const auto page = lincov_mc::testing::render_in_chromium(*chromium, dir / "out" / "report.html");
  EXPECT_TRUE(lincov_mc::testing::RenderedWithEveryPlot(page, ids));
  // The samples were passed: faint trajectories are drawn.
  EXPECT_NE(html.find("samples (first 20)"), std::string::npos);
  const std::string md = ReadAll(dir / "out" / "summary.md");
  EXPECT_NE(md.find("## Δv per maneuver"), std::string::npos);
  EXPECT_NE(md.find("scenario file scenarios/translational.toml"), std::string::npos);
}

TEST(CommandsCli, ShardsMergeToTheWholeRun) {
  const fs::path dir = Scratch("merge");
  const std::string base = std::string("montecarlo ") + kScenario + " --seed 5 --quiet --out '";
  ASSERT_EQ(RunCli(base + (dir / "all").string() + "' --samples 12", dir).status, 0);
  ASSERT_EQ(RunCli(base + (dir / "s0").string() + "' --samples 0:5", dir).status, 0);
  ASSERT_EQ(RunCli(base + (dir / "s1").string() + "' --samples 5:12 --threads 2", dir).status, 0);
  const RunResult m = RunCli("merge '" + (dir / "s1").string() + "' '" + (dir / "s0").string() +
                                 "' --out '" + (dir / "merged").string() + "'",
                             dir);
  ASSERT_EQ(m.status, 0) << m.err;
  auto whole = nlohmann::json::parse(ReadAll(dir / "all" / "montecarlo.json"));
  auto merged = nlohmann::json::parse(ReadAll(dir / "merged" / "montecarlo.json"));
  for (auto* j : {&whole, &merged}) {
    j->erase("threads");
    j->erase("timing_s");
    j->erase("provenance");
  }
  EXPECT_TRUE(whole == merged) << "merged shards differ from the whole run";
}

/// The shape of a JSON value: an object's keys with their shapes, an array's length and its
/// elements' shapes, "number" (null too: NaN) or "string"/"boolean" — the values left out.
nlohmann::json Shape(const nlohmann::json& j) {
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [key, value] : j.items()) out[key] = Shape(value);
    return out;
  }
  if (j.is_array()) {
    nlohmann::json out = {{"length", j.size()}, {"elements", nlohmann::json::array()}};
    for (const nlohmann::json& e : j) out["elements"].push_back(Shape(e));
    return out;
  }
  return j.is_number() || j.is_null() ? "number" : j.type_name();
}

// lincov.json and montecarlo.json of one scenario carry their statistics in the same shape
// (docs/outputs.md, "Statistics"): the same keys, nesting and sizes in layouts, dv_labels,
// key_times and maneuvers, and in the grid but for its covariances (written by montecarlo only).
TEST(CommandsCli, BothEnginesWriteTheStatisticsInOneShape) {
  const fs::path dir = Scratch("one_shape");
  ASSERT_EQ(
      RunCli(std::string("lincov ") + kScenario + " --out '" + (dir / "lc").string() + "'", dir)
          .status,
      0);
  ASSERT_EQ(RunCli(std::string("montecarlo ") + kScenario + " --samples 3 --quiet --out '" +
                       (dir / "mc").string() + "'",
                   dir)
                .status,
            0);
  const auto lc = nlohmann::json::parse(ReadAll(dir / "lc" / "lincov.json"));
  auto mc = nlohmann::json::parse(ReadAll(dir / "mc" / "montecarlo.json"));
  EXPECT_EQ(lc.at("engine"), "lincov");
  EXPECT_EQ(mc.at("engine"), "montecarlo");
  ASSERT_TRUE(mc.at("grid").contains("cov"));
  EXPECT_FALSE(lc.at("grid").contains("cov"));
  mc.at("grid").erase("cov");
  for (const char* key : {"layouts", "dv_labels", "key_times", "maneuvers", "grid"}) {
    const nlohmann::json differences = nlohmann::json::diff(Shape(lc.at(key)), Shape(mc.at(key)));
    EXPECT_TRUE(differences.empty()) << key << ": lincov.json → montecarlo.json " << differences;
  }
  ASSERT_FALSE(lc.at("key_times").empty());
  ASSERT_FALSE(lc.at("maneuvers").empty());
}

TEST(CommandsCli, LincovAndCheckJacobiansWriteTheirOutputs) {
  const fs::path dir = Scratch("lincov");
  const RunResult r =
      RunCli(std::string("lincov ") + kScenario + " --out '" + (dir / "out").string() + "'", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "out" / "lincov.json"));
  EXPECT_TRUE(fs::exists(dir / "out" / "lincov_history.csv"));

  const RunResult c =
      RunCli("check-jacobians --points 3 --json '" + (dir / "jacobians.json").string() + "'", dir);
  ASSERT_EQ(c.status, 0) << c.out << c.err;
  const auto j = nlohmann::json::parse(ReadAll(dir / "jacobians.json"));
  ASSERT_TRUE(j.is_array());
  ASSERT_FALSE(j.empty());
  for (const char* key : {"function", "points", "max_abs_error", "max_rel_error", "pass"}) {
    EXPECT_TRUE(j[0].contains(key)) << key;
  }
  // Function-level truth Jacobians, the assembled 6-DOF truth model and the translational
  // system's hand-written vs autodiff Jacobians are all listed, each passing.
  std::set<std::string> names;
  for (const auto& r : j) {
    names.insert(r.at("function").get<std::string>());
    EXPECT_TRUE(r.at("pass").get<bool>()) << r.dump();
  }
  for (const char* f : {"gravity.J_accel_r", "rendezvous.F_x", "rendezvous.H_camera_f1",
                        "rendezvous.D_x", "translational_3dof.F_x", "translational_3dof.D_x"}) {
    EXPECT_TRUE(names.count(f)) << "missing " << f;
  }
}

/// Runs `check-jacobians SCENARIO --points 2` and expects exit 0, every row passing, and each of
/// `rows` listed.
void ExpectCheckJacobiansLists(const std::string& scenario, const std::string& tag,
                               const std::vector<std::string>& rows) {
  const fs::path dir = Scratch(tag);
  const RunResult c = RunCli("check-jacobians " + scenario + " --points 2 --json '" +
                                 (dir / "jacobians.json").string() + "'",
                             dir);
  ASSERT_EQ(c.status, 0) << c.out << c.err;
  const auto j = nlohmann::json::parse(ReadAll(dir / "jacobians.json"));
  std::set<std::string> names;
  for (const auto& r : j) {
    names.insert(r.at("function").get<std::string>());
    EXPECT_TRUE(r.at("pass").get<bool>()) << r.dump();
  }
  for (const std::string& f : rows) EXPECT_TRUE(names.count(f)) << "missing " << f;
}

// check-jacobians of a rendezvous_6dof scenario lists the closed-loop 6-DOF system's hand-written
// vs autodiff Jacobians along its reference (systems/rendezvous_system.hpp), each passing.
TEST(CommandsCli, CheckJacobiansOfExampleAListsTheRendezvousSystem) {
  ExpectCheckJacobiansLists(
      "scenarios/example_a.toml", "jacobians_a",
      {"rendezvous_6dof.F_x", "rendezvous_6dof.F_hat_xhat", "rendezvous_6dof.H_x_optical_camera",
       "rendezvous_6dof.H_x_star_camera", "rendezvous_6dof.D_x",
       "rendezvous_6dof.DeltaG_hat_xhat"});
}

// check-jacobians of Example B (its short approach): the proximity burns' ΔĜ_x̂ (Eqs. 113–116)
// and the feature camera's H_x along the closed-loop reference, each passing.
TEST(CommandsCli, CheckJacobiansOfExampleBListsTheProximityControl) {
  ExpectCheckJacobiansLists("scenarios/example_b_short.toml", "jacobians_b",
                            {"rendezvous_6dof.DeltaG_hat_xhat_proximity",
                             "rendezvous_6dof.H_x_optical_camera", "rendezvous_6dof.D_x"});
}

// `lincov` of a scenario with a [study] runs every value: study.json with one case per value and
// study/<value>/lincov.json; `--study-index` runs one value alone; an index out of range is bad
// input (exit 2, nothing written).
TEST(CommandsCli, LincovRunsTheStudyOfExampleB) {
  const fs::path dir = Scratch("study");
  const RunResult r =
      RunCli("lincov scenarios/example_b_short.toml --out '" + (dir / "out").string() + "'", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(ReadAll(dir / "out" / "study.json"));
  ASSERT_EQ(j.at("cases").size(), 3u);
  for (const char* v : {"0", "0.001", "0.01"}) {
    EXPECT_TRUE(fs::exists(dir / "out" / "study" / v / "lincov.json")) << v;
  }
  const RunResult one = RunCli("lincov scenarios/example_b_short.toml --study-index 2 --out '" +
                                   (dir / "one").string() + "'",
                               dir);
  ASSERT_EQ(one.status, 0) << one.err;
  EXPECT_TRUE(fs::exists(dir / "one" / "lincov.json"));
  EXPECT_FALSE(fs::exists(dir / "one" / "study.json"));
  const RunResult bad = RunCli("lincov scenarios/example_b_short.toml --study-index 3 --out '" +
                                   (dir / "bad").string() + "'",
                               dir);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--study-index"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

TEST(CommandsCli, BadOptionsExitTwoAndWriteNothing) {
  const fs::path dir = Scratch("bad");
  const fs::path out = dir / "out";
  const std::string out_opt = " --out '" + out.string() + "'";
  const std::string scenario = kScenario;
  for (const std::string& args : {"compare " + scenario + " --samples 0" + out_opt,
                                  "compare " + scenario + " --filter kalman" + out_opt,
                                  "montecarlo " + scenario + " --samples 9:3" + out_opt,
                                  "compare " + scenario + " --error-scale -1" + out_opt,
                                  "lincov " + scenario + " --error-scale nan" + out_opt,
                                  "montecarlo " + scenario + " --error-scale 0" + out_opt,
                                  "lincov scenarios/no_such_scenario.toml" + out_opt,
                                  std::string("check-jacobians --points 0")}) {
    const RunResult r = RunCli(args, dir);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << args << " wrote " << out;
  }
  // A shard folder whose montecarlo.json is not one: bad input, named, nothing written.
  fs::create_directories(dir / "broken");
  std::ofstream(dir / "broken" / "montecarlo.json") << "{\"samples\": ";
  const RunResult m = RunCli("merge '" + (dir / "broken").string() + "'" + out_opt, dir);
  EXPECT_EQ(m.status, 2) << m.err;
  EXPECT_NE(m.err.find("manifest.json"), std::string::npos) << m.err;
  EXPECT_FALSE(fs::exists(out));
}

// `plan` on the short Example A at errors ×0.1 (so that some options meet the 4 m requirement
// and the selection has a choice; LinCov is linear, so every σ is 0.1× Table 1's): run once,
// checked several ways. plan.json's contract (fields, types, null for "none"), the selection
// rule on its own figures, the table on stdout, and the report — the plan section drawn with
// every LinCov plot, no console message — in headless Chromium.
TEST(CommandsCli, PlanWritesItsContractAndReport) {
  const fs::path dir = Scratch("plan");
  const fs::path scenario = lincov_mc::testing::short_example_a(dir, "[0.5, 1.0, 2.0]");
  const RunResult r = RunCli(
      "plan '" + scenario.string() + "' --error-scale 0.1 --out '" + (dir / "out").string() + "'",
      dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(ReadAll(dir / "out" / "plan.json"));
  EXPECT_EQ(j.at("format"), "lincov-mc/plan");
  EXPECT_EQ(j.at("arrival_key_time"), "arrival-");
  EXPECT_EQ(j.at("arrival_t_s"), 340.0);
  EXPECT_EQ(j.at("requirement").at("arrival_position_sigma3_m"), 4.0);
  // The options' shared flight flown once, to the earliest burn (T−2 min: 220 s).
  EXPECT_EQ(j.at("branched_at_s"), 220.0);
  EXPECT_NE(r.out.find("branched at t = 220 s"), std::string::npos) << r.out;
  const std::vector<std::pair<std::string, double>> expected = {
      {"none", -1.0}, {"T-0.5 min", 310.0}, {"T-1 min", 280.0}, {"T-2 min", 220.0}};
  const auto& options = j.at("options");
  ASSERT_EQ(options.size(), expected.size());
  int meeting = 0;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const auto& o = options[i];
    EXPECT_EQ(o.at("name"), expected[i].first);
    if (expected[i].second < 0.0) {
      EXPECT_TRUE(o.at("midcourse_t_s").is_null());
      EXPECT_EQ(o.at("midcourse_dv_sigma3_m_s"), 0.0);
    } else {
      EXPECT_EQ(o.at("midcourse_t_s"), expected[i].second);
      EXPECT_GT(o.at("midcourse_dv_sigma3_m_s").get<double>(), 0.0);
    }
    bool within = true;
    for (const char* axis : {"downrange", "crosstrack", "altitude"}) {
      const double s3 = o.at("arrival_sigma3_m").at(axis).get<double>();
      EXPECT_GT(s3, 0.0) << axis;
      within = within && s3 <= 4.0;
    }
    EXPECT_EQ(o.at("meets_requirement").get<bool>(), within) << o.at("name");
    meeting += within ? 1 : 0;
    EXPECT_GE(o.at("total_dv_sigma3_m_s").get<double>(),
              o.at("midcourse_dv_sigma3_m_s").get<double>());
    EXPECT_NE(r.out.find(expected[i].first), std::string::npos) << r.out;
  }
  // The selection: the least total Δv 3σ among the options that meet, or null.
  std::string best;
  double best_dv = 0.0;
  for (const auto& o : options) {
    const double dv = o.at("total_dv_sigma3_m_s").get<double>();
    if (o.at("meets_requirement").get<bool>() && (best.empty() || dv < best_dv)) {
      best = o.at("name").get<std::string>();
      best_dv = dv;
    }
  }
  if (best.empty()) {
    EXPECT_TRUE(j.at("selected").is_null());
    EXPECT_NE(r.out.find("selected: none"), std::string::npos) << r.out;
  } else {
    EXPECT_EQ(j.at("selected"), best);
    EXPECT_NE(r.out.find("selected: " + best), std::string::npos) << r.out;
  }
  EXPECT_GT(meeting, 0) << "at errors x0.1 some option should meet 4 m 3σ: " << r.out;

  // The option at the file's own midcourse time (T-1 min, 280 s) is the scenario as written: its
  // figures equal `lincov` of the file (the candidate scenario changes nothing else).
  const RunResult l = RunCli("lincov '" + scenario.string() + "' --error-scale 0.1 --out '" +
                                 (dir / "lincov").string() + "'",
                             dir);
  ASSERT_EQ(l.status, 0) << l.err;
  const auto lc = nlohmann::json::parse(ReadAll(dir / "lincov" / "lincov.json"));
  const auto arrival = std::find_if(lc.at("key_times").begin(), lc.at("key_times").end(),
                                    [](const auto& k) { return k.at("name") == "arrival-"; });
  ASSERT_NE(arrival, lc.at("key_times").end());
  const auto& sigma = arrival->at("report_D_true").at("blocks").at("rel.r").at("sigma");
  const char* axes[] = {"downrange", "crosstrack", "altitude"};
  for (int i = 0; i < 3; ++i) {
    const double expected_3s = 3.0 * sigma[i].get<double>();
    EXPECT_NEAR(options[2].at("arrival_sigma3_m").at(axes[i]).get<double>(), expected_3s,
                1e-12 * expected_3s)
        << axes[i];
  }

  const std::string html = ReadAll(dir / "out" / "report.html");
  EXPECT_NE(html.find("Plan: " + (best.empty() ? std::string("no option") : best)),
            std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "out" / "summary.md"));
  const auto chromium = lincov_mc::testing::find_chromium();
  if (!chromium) GTEST_SKIP() << "chromium not found (Debian package chromium; CI installs it)";
  if (html.find("Plots not available") != std::string::npos) {
    GTEST_SKIP() << "gnuplot not installed (Debian: gnuplot-nox)";
  }
  std::vector<std::string> ids = {"plan-arrival"};
  for (const char* block : {"rel.r", "rel.v", "rel.q"}) {
    for (const char* m : {"D_true", "D_nav", "P_true", "P_hat"}) {
      ids.push_back(std::string("history-") + m + "-" + block);
    }
  }
  for (const char* m : {"D_true", "P_true"}) {
    for (const char* k : {"start", "transfer-", "transferplus", "midcourse-", "midcourseplus",
                          "arrival-", "arrivalplus", "end"}) {
      ids.push_back(std::string("ellipse-") + m + "-" + k);
    }
  }
  const auto page = lincov_mc::testing::render_in_chromium(*chromium, dir / "out" / "report.html");
  ASSERT_EQ(page.exit_status, 0) << page.log;
  std::string console;
  for (const auto& line : page.console_messages) console += line + "\n";
  EXPECT_TRUE(page.console_messages.empty()) << console;
  EXPECT_NE(page.dom.find("data-plots-rendered=\"" + std::to_string(ids.size()) + "\""),
            std::string::npos);
  EXPECT_TRUE(lincov_mc::testing::EveryPlotDrawn(page.dom, ids));
}

// Bad input to plan: a scenario without [planning], an option time outside the transfer (before
// the transfer burn), a bad option value, a missing file — each one line naming what is wrong,
// exit 2, nothing written.
TEST(CommandsCli, PlanBadInputExitsTwoAndWritesNothing) {
  const fs::path dir = Scratch("plan_bad");
  const fs::path out = dir / "out";
  const std::string out_opt = " --out '" + out.string() + "'";
  const fs::path outside =
      lincov_mc::testing::short_example_a(dir, "[0.5, 1.0, 6.0]");  // 6 min: t = −20 s
  const std::vector<std::pair<std::string, std::string>> cases = {
      {std::string("plan ") + kScenario, "missing table [planning]"},
      {"plan '" + outside.string() + "'", "planning.midcourse_options_min_before_arrival[2]"},
      {"plan scenarios/example_a.toml --error-scale 0", "--error-scale"},
      {"plan scenarios/no_such_scenario.toml", "no_such_scenario.toml"}};
  for (const auto& [args, named] : cases) {
    const RunResult r = RunCli(args + out_opt, dir);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(named), std::string::npos) << args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(out)) << args << " wrote " << out;
  }
}

}  // namespace
}  // namespace lincov_mc::app
