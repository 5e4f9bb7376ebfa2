// `lincov-mc budget` and `compare --only-source` as a user runs them (docs/budget.md): the
// outputs and their contract, the budget row against the LinCov of that source alone, bad input.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_support.hpp"

namespace lincov_mc::app::testing {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json ReadJson(const fs::path& p) { return json::parse(ReadAll(p)); }

const std::string kTranslational =
    Quoted(std::string(LINCOV_MC_SOURCE_DIR) + "/scenarios/translational.toml");

TEST(BudgetCli, WritesTheBudgetAndItsSharesClose) {
  const fs::path dir = Scratch("budget");
  const RunResult r =
      RunCli("budget " + kTranslational + " --out " + Quoted((dir / "out").string()), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"budget.json", "budget_history.csv", "summary.md", "report.html",
                        "lincov.json", "manifest.json"}) {
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  }
  const json b = ReadJson(dir / "out" / "budget.json");
  EXPECT_EQ(b.at("format"), "lincov_mc.budget/1");
  EXPECT_EQ(b.at("provenance").at("command"), "budget");
  const json& sources = b.at("sources");
  ASSERT_EQ(sources.size(), 11u);
  const json lincov = ReadJson(dir / "out" / "lincov.json");
  ASSERT_EQ(b.at("key_times").size(), lincov.at("key_times").size());
  for (std::size_t k = 0; k < b.at("key_times").size(); ++k) {
    const json& kt = b.at("key_times")[k];
    EXPECT_LE(kt.at("closure").get<double>(), 1e-9) << kt.at("name");
    for (const char* stat : {"D_true", "D_nav", "P_true"}) {
      const json& st = kt.at("statistics").at(stat);
      const json& run_sigma =
          lincov.at("key_times")[k].at("report_" + std::string(stat)).at("sigma");
      for (std::size_t i = 0; i < st.at("sigma").size(); ++i) {
        // The total is the run's σ, and the shares of a variance add up to one (1e-6: the
        // report quantities' closure, docs/budget.md "Closure").
        const double sigma = st.at("sigma")[i].get<double>();
        EXPECT_EQ(sigma, run_sigma[i].get<double>());
        if (sigma < 1e-4 * st.at("sigma")[0].get<double>()) continue;  // zero to round-off
        double shares = 0.0;
        for (const json& s : sources)
          shares += st.at("share").at(s.get<std::string>())[i].get<double>();
        EXPECT_NEAR(shares, 1.0, 1e-6) << kt.at("name") << " " << stat << " " << i;
      }
    }
  }
  const std::string md = ReadAll(dir / "out" / "summary.md");
  EXPECT_NE(md.find("## transfer- (t = 600 s)"), std::string::npos);
  EXPECT_NE(md.find("range_bias"), std::string::npos);
  const std::string csv = ReadAll(dir / "out" / "budget_history.csv");
  EXPECT_EQ(csv.rfind("t_s,P_true.rel.r[0]_sigma,P_true.rel.r[0].initial_dispersion", 0), 0u);
}

TEST(BudgetCli, AnOnlySourceCompareFliesTheBudgetRow) {
  // The LinCov of `compare --only-source G` is the budget's row G (its P_true variance).
  const fs::path dir = Scratch("budget_only_source");
  ASSERT_EQ(RunCli("budget " + kTranslational + " --out " + Quoted((dir / "b").string()), dir, "b")
                .status,
            0);
  const RunResult r = RunCli("compare " + kTranslational +
                                 " --only-source angle_noise --samples 40 --seed 3 --quiet --out " +
                                 Quoted((dir / "c").string()),
                             dir, "c");
  ASSERT_TRUE(r.status == 0 || r.status == 1) << r.err;
  const json b = ReadJson(dir / "b" / "budget.json");
  const json c = ReadJson(dir / "c" / "lincov.json");
  EXPECT_EQ(c.at("provenance").at("settings").at("only_source"), "angle_noise");
  for (std::size_t k = 0; k < c.at("key_times").size(); ++k) {
    const json& row =
        b.at("key_times")[k].at("statistics").at("P_true").at("variance").at("angle_noise");
    const json& sigma = c.at("key_times")[k].at("report_P_true").at("sigma");
    for (std::size_t i = 0; i < sigma.size(); ++i) {
      const double expect = std::sqrt(std::max(row[i].get<double>(), 0.0));
      EXPECT_NEAR(sigma[i].get<double>(), expect, 1e-6 * expect + 1e-15) << k << " " << i;
    }
  }
}

TEST(BudgetCli, AFullRunIsNotComparedAsAnOnlySourceOne) {
  // only_source is a statistics setting: compare --only-source refuses a Monte Carlo run of
  // every source, and accepts one flown with the same --only-source.
  const fs::path dir = Scratch("budget_only_source_mc");
  const std::string mc = Quoted((dir / "mc").string());
  ASSERT_EQ(
      RunCli("montecarlo " + kTranslational + " --samples 20 --quiet --out " + mc, dir, "m").status,
      0);
  const RunResult r = RunCli("compare " + kTranslational + " --only-source angle_noise " +
                                 "--montecarlo " + mc + " --out " + Quoted((dir / "c").string()),
                             dir, "c");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("only_source"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "c"));
  const std::string mc2 = Quoted((dir / "mc2").string());
  ASSERT_EQ(RunCli("montecarlo " + kTranslational +
                       " --only-source angle_noise --samples 20 --quiet --out " + mc2,
                   dir, "m2")
                .status,
            0);
  const RunResult ok = RunCli("compare " + kTranslational + " --only-source angle_noise " +
                                  "--montecarlo " + mc2 + " --out " + Quoted((dir / "c2").string()),
                              dir, "c2");
  EXPECT_TRUE(ok.status == 0 || ok.status == 1) << ok.err;
}

TEST(BudgetCli, AnUnknownSourceIsRefusedBeforeAnyWork) {
  const fs::path dir = Scratch("budget_bad_source");
  const RunResult r = RunCli("compare " + kTranslational + " --only-source gyro_bias --out " +
                                 Quoted((dir / "c").string()),
                             dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--only-source"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("\"angle_noise\""), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "c"));
  const RunResult e =
      RunCli("budget " + kTranslational + " --error-scale 0 --out " + Quoted((dir / "b").string()),
             dir, "b");
  EXPECT_EQ(e.status, 2);
  EXPECT_FALSE(fs::exists(dir / "b"));
}

}  // namespace
}  // namespace lincov_mc::app::testing
