#include "lincov_mc/validation/report.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "lincov_mc/validation/comparison_json.hpp"
#include "synthetic_results.hpp"

namespace lincov_mc::validation {
namespace {

namespace fs = std::filesystem;
using Keys = std::set<std::string>;

Keys keys_of(const nlohmann::json& j) {
  Keys k;
  for (auto it = j.begin(); it != j.end(); ++it) k.insert(it.key());
  return k;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fresh, empty folder under the temp directory, unique to this process.
fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("lincov_mc_validation_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

Comparison scaled_comparison(test::Synthetic& s) {
  s = test::make_synthetic(
      500, 11, [](const std::string& where, const std::string& matrix, Eigen::MatrixXd& sigma) {
        if (where == "end" && matrix == "D_nav") test::scale_component(sigma, 0, 1.3);
      });
  return compare(s.lincov, s.mc, s.setup);
}

// comparison.json is the contract (docs/outputs.md): exactly these keys, at every level.
TEST(ComparisonJson, HasExactlyTheContractFields) {
  test::Synthetic s;
  const Comparison c = scaled_comparison(s);
  const fs::path dir = fresh_dir("json");
  write_comparison_json(c, dir / "comparison.json");
  // Written atomically: only the final file is left.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  const nlohmann::json j = nlohmann::json::parse(slurp(dir / "comparison.json"));

  EXPECT_EQ(keys_of(j), (Keys{"scenario", "samples", "seed", "verdict", "timing_s", "family_wise",
                              "outside_95", "rows", "blocks", "correlations"}));
  EXPECT_EQ(j["scenario"], "synthetic");
  EXPECT_EQ(j["samples"], 500);
  EXPECT_EQ(j["seed"], 11);
  EXPECT_EQ(j["verdict"], "disagree");
  EXPECT_EQ(keys_of(j["timing_s"]), (Keys{"lincov", "montecarlo"}));
  EXPECT_DOUBLE_EQ(j["timing_s"]["montecarlo"].get<double>(), 40.0);
  EXPECT_EQ(keys_of(j["family_wise"]),
            (Keys{"method", "alpha", "rows_compared", "row_confidence", "interval"}));
  EXPECT_EQ(j["family_wise"]["method"], "bonferroni");
  EXPECT_DOUBLE_EQ(j["family_wise"]["alpha"].get<double>(), 0.01);
  EXPECT_EQ(j["family_wise"]["rows_compared"], c.rows_compared);
  EXPECT_EQ(keys_of(j["outside_95"]), (Keys{"binomial_p", "count", "distinct_rows", "expected"}));
  EXPECT_EQ(j["outside_95"]["count"], c.outside_95);

  ASSERT_EQ(j["rows"].size(), c.rows.size());
  const Keys row_keys{"key_time",     "t_s",      "matrix", "block",       "component",
                      "lincov_sigma", "mc_sigma", "ratio",  "interval_95", "interval_997",
                      "inside",       "excluded", "same_as"};
  int outside = 0;
  for (std::size_t i = 0; i < c.rows.size(); ++i) {
    const auto& jr = j["rows"][i];
    ASSERT_EQ(keys_of(jr), row_keys);
    EXPECT_EQ(jr["key_time"], c.rows[i].key_time);
    EXPECT_EQ(jr["matrix"], c.rows[i].matrix);
    EXPECT_DOUBLE_EQ(jr["ratio"].get<double>(), c.rows[i].ratio);
    EXPECT_EQ(jr["interval_95"].size(), 2u);
    EXPECT_DOUBLE_EQ(jr["interval_997"][1].get<double>(), c.rows[i].interval_997.hi);
    EXPECT_TRUE(jr["excluded"].is_null());
    EXPECT_EQ(jr["component"].is_string(), c.rows[i].matrix == "dv");
    outside += jr["inside"].get<bool>() ? 0 : 1;
  }
  EXPECT_EQ(outside, c.rows_outside_family);
  EXPECT_GE(outside, 1);

  EXPECT_EQ(keys_of(j["blocks"]), (Keys{"method", "alpha", "tests_compared", "p_value_threshold",
                                        "verdict", "means", "tests"}));
  EXPECT_EQ(keys_of(j["blocks"]["means"]), (Keys{"compared", "z", "verdict"}));
  ASSERT_EQ(j["blocks"]["tests"].size(), c.blocks.size());
  EXPECT_EQ(keys_of(j["blocks"]["tests"][0]),
            (Keys{"key_time", "t_s", "matrix", "block", "components", "statistic", "dof", "p_value",
                  "inside", "excluded", "means"}));
  EXPECT_EQ(keys_of(j["blocks"]["tests"][0]["means"][0]),
            (Keys{"component", "lincov_mean", "mc_mean", "bound", "inside", "excluded"}));
  EXPECT_EQ(keys_of(j["correlations"]),
            (Keys{"method", "alpha", "compared", "z_bound", "verdict", "pairs"}));
  ASSERT_EQ(j["correlations"]["pairs"].size(), c.correlations.size());
  EXPECT_EQ(keys_of(j["correlations"]["pairs"][0]),
            (Keys{"key_time", "t_s", "matrix", "block", "i", "j", "lincov_rho", "mc_rho", "z",
                  "inside", "excluded"}));
  fs::remove_all(dir);
}

TEST(ComparisonJson, ExcludedRowHasNullInsideAndAReason) {
  test::Synthetic s = test::make_synthetic(200, 3);
  for (core::EngineResults* r : {&s.lincov, &s.mc}) {
    r->key_times[0].stats.report_D_true(0, 0) = 0.0;
  }
  const nlohmann::json j = to_json(compare(s.lincov, s.mc, s.setup));
  const auto& row = j["rows"][0];
  EXPECT_TRUE(row["inside"].is_null());
  ASSERT_TRUE(row["excluded"].is_string());
  EXPECT_FALSE(row["excluded"].get<std::string>().empty());
}

TEST(HtmlReport, VerdictFirstWithSvgPlotsWhenGnuplotIsPresent) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed (Debian: gnuplot-nox)";
  test::Synthetic s;
  const Comparison c = scaled_comparison(s);
  const fs::path dir = fresh_dir("html");
  write_html_report(c, s.lincov, s.mc, s.setup, dir / "report.html");
  const std::string html = slurp(dir / "report.html");
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  const std::size_t verdict = html.find("Verdict: disagree");
  ASSERT_NE(verdict, std::string::npos);
  EXPECT_LT(verdict, html.find("<table"));
  EXPECT_NE(html.find("<svg"), std::string::npos);
  // One plot per report block of D_true, D_nav and P_true.
  std::size_t svgs = 0;
  for (std::size_t p = html.find("<svg"); p != std::string::npos; p = html.find("<svg", p + 1)) {
    ++svgs;
  }
  EXPECT_EQ(svgs, 6u);
  EXPECT_NE(html.find("class=\"fail\""), std::string::npos);  // the failing row is marked
  // Self-contained: nothing is loaded from elsewhere.
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("href=\"http"), std::string::npos);
  EXPECT_EQ(html.find("Plot not available"), std::string::npos);
  fs::remove_all(dir);
}

TEST(HtmlReport, SaysSoWhenGnuplotIsMissing) {
  test::Synthetic s;
  const Comparison c = scaled_comparison(s);
  ReportOptions options;
  options.gnuplot = "/nonexistent/gnuplot";
  const std::string html = html_report(c, s.lincov, s.mc, s.setup, options);
  EXPECT_NE(html.find("Verdict: disagree"), std::string::npos);
  EXPECT_NE(html.find("Plots not available"), std::string::npos);
  EXPECT_EQ(html.find("<svg"), std::string::npos);
}

TEST(ComparisonOutputs, WritesAllThreeFiles) {
  test::Synthetic s = test::make_synthetic(200, 5);
  const Comparison c = compare(s.lincov, s.mc, s.setup);
  const fs::path dir = fresh_dir("outputs") / "nested";
  ReportOptions options;
  options.gnuplot = "/nonexistent/gnuplot";  // fast: the plots are tested above
  write_comparison_outputs(c, s.lincov, s.mc, s.setup, dir, options);
  EXPECT_TRUE(fs::is_regular_file(dir / "comparison.json"));
  EXPECT_TRUE(fs::is_regular_file(dir / "report.html"));
  EXPECT_TRUE(fs::is_regular_file(dir / "summary.md"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 3);
  fs::remove_all(dir.parent_path());
}

TEST(MarkdownSummary, VerdictAndFailingRows) {
  test::Synthetic s;
  const Comparison c = scaled_comparison(s);
  const fs::path dir = fresh_dir("md");
  write_markdown_summary(c, dir / "summary.md");
  const std::string md = slurp(dir / "summary.md");
  EXPECT_NE(md.find("**Verdict: disagree**"), std::string::npos);
  EXPECT_NE(md.find("## Rows outside the family-wise interval"), std::string::npos);
  EXPECT_NE(md.find("| end |"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace lincov_mc::validation
