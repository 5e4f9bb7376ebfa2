#include "lincov_mc/validation/report.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "../../validation/src/gnuplot.hpp"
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

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

/// Everything a report can be given: samples, a scenario summary, a `plan` section with three
/// options (one chosen, one failing) and two error-against-range plots — synthetic numbers.
ReportData full_data(const std::vector<montecarlo::SampleRecord>& samples) {
  ReportData d;
  d.samples = &samples;
  d.scenario.file = "scenarios/synthetic.toml";
  d.scenario.description = "synthetic results for the report tests";
  d.scenario.program_version = "lincov-mc 9.9-test";
  d.scenario.inputs = {{"system", "synthetic"}, {"duration", "1200 s"}};
  d.scenario.text = "[scenario]\nname = \"synthetic\"\n";
  PlanSection plan;
  plan.requirement = "arrival position within ±4 m 3σ per axis";
  plan.requirement_3sigma_m = 4.0;
  plan.chosen = "T-5 min";
  const auto option = [](const std::string& name, double dv, double s0, double s1, double s2,
                         bool meets) {
    PlanOption o;
    o.name = name;
    o.dv_3sigma_mps = dv;
    const Eigen::Vector3d sig(s0 / 3.0, s1 / 3.0, s2 / 3.0);
    o.arrival_cov_m2 = sig.asDiagonal() * Eigen::Matrix3d::Identity() * sig.asDiagonal();
    o.arrival_cov_m2(0, 2) = o.arrival_cov_m2(2, 0) = 0.5 * sig(0) * sig(2);
    o.meets_requirement = meets;
    return o;
  };
  plan.options = {option("T-2 min", 0.15, 2.0, 1.0, 3.0, true),
                  option("T-5 min", 0.06, 3.0, 1.5, 3.5, true),
                  option("T-10 min", 0.04, 6.0, 2.0, 7.0, false)};
  d.plan = plan;
  RangePlot att{"attitude", "relative attitude navigation error", "3σ error [rad]", {}, true,
                false};
  RangePlot pos{"position", "relative position navigation error", "3σ error [m]", {}, true, true};
  for (double knowledge_cm : {0.0, 0.1, 1.0}) {
    RangeSeries a{"feature knowledge " + std::to_string(knowledge_cm).substr(0, 3) + " cm", {}, {}};
    RangeSeries p = a;
    for (double r = 20.0; r >= 0.6; r *= 0.8) {
      a.range_m.push_back(r);
      a.value.push_back(0.015 + 0.04 * knowledge_cm / (1.0 + r));
      p.range_m.push_back(r);
      p.value.push_back(0.04 * r);
    }
    att.series.push_back(a);
    pos.series.push_back(p);
  }
  d.error_vs_range = {att, pos};
  return d;
}

/// The plots of the synthetic report (layout r, v; key times start, mid, burn-, end; maneuvers
/// burn1, burn2), written out by hand: docs/report.md names them the same way.
std::vector<std::string> expected_plot_ids() {
  std::vector<std::string> ids;
  for (const char* block : {"r", "v"}) {
    for (const char* m : {"D_true", "D_nav", "P_true", "P_hat"}) {
      ids.push_back(std::string("history-") + m + "-" + block);
    }
  }
  for (const char* m : {"D_true", "P_true"}) {
    for (const char* k : {"start", "mid", "burn-", "end"}) {
      ids.push_back(std::string("ellipse-") + m + "-" + k);
    }
  }
  ids.insert(ids.end(),
             {"dv-burn1", "dv-burn2", "plan-arrival", "range-attitude", "range-position"});
  return ids;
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
    EXPECT_EQ(jr["component"].is_string(), c.rows[i].matrix == core::Statistic::kDv);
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
  const auto samples = test::make_sample_records(s, 60, 21);
  const ReportData data = full_data(samples);
  const fs::path dir = fresh_dir("html");
  write_html_report(c, s.lincov, s.mc, s.setup, data, dir / "report.html");
  const std::string html = slurp(dir / "report.html");
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  const std::size_t verdict = html.find("Verdict: disagree");
  ASSERT_NE(verdict, std::string::npos);
  EXPECT_LT(verdict, html.find("<table"));
  // Every plot is one figure with one inline SVG, in plot_ids() order.
  const std::vector<std::string> ids = plot_ids(c, s.lincov, s.mc, s.setup, data);
  EXPECT_EQ(ids, expected_plot_ids());
  EXPECT_EQ(count_of(html, "<svg"), ids.size());
  std::size_t at = 0;
  for (const std::string& id : ids) {
    const std::size_t fig = html.find("<figure class=\"plot\" id=\"" + id + "\">", at);
    ASSERT_NE(fig, std::string::npos) << id;
    const std::size_t end = html.find("</figure>", fig);
    EXPECT_NE(html.substr(fig, end - fig).find("<svg"), std::string::npos) << id;
    at = end;
  }
  // The samples are drawn: trajectories, scatter (with the share inside LinCov's ellipse) and
  // histograms; the scenario summary and the extra sections are there.
  EXPECT_NE(html.find("samples (first 20)"), std::string::npos);
  EXPECT_NE(html.find("inside LinCov 3σ:"), std::string::npos);
  EXPECT_NE(html.find("Monte Carlo histogram"), std::string::npos);
  EXPECT_EQ(html.find("no per-sample records"), std::string::npos);
  EXPECT_NE(html.find("scenarios/synthetic.toml"), std::string::npos);
  EXPECT_NE(html.find("lincov-mc 9.9-test"), std::string::npos);
  EXPECT_NE(html.find("T-5 min (chosen)"), std::string::npos);
  EXPECT_NE(html.find("id=\"range\""), std::string::npos);
  EXPECT_NE(html.find("class=\"fail\""), std::string::npos);  // the failing row is marked
  // At a glance, under the verdict: the perturbed D_nav at "end" is a red cell.
  const std::size_t glance = html.find("<table id=\"glance\">");
  ASSERT_NE(glance, std::string::npos);
  EXPECT_LT(glance, html.find("id=\"setup\""));
  const std::size_t end_row = html.find("<tr><td class=\"l\">end</td>", glance);
  ASSERT_NE(end_row, std::string::npos);
  const std::string row = html.substr(end_row, html.find("</tr>", end_row) - end_row);
  EXPECT_NE(row.find("<td class=\"bad\">"), std::string::npos) << row;
  // Self-contained: nothing is loaded from elsewhere.
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("href=\"http"), std::string::npos);
  EXPECT_EQ(html.find("Plot not available"), std::string::npos);
  // Many SVGs inline in one page: every id is unique (each SVG's own ids are prefixed).
  std::set<std::string> seen;
  for (const char* open : {"id=\"", "id='"}) {
    const char close = open[3];
    for (std::size_t p = html.find(open); p != std::string::npos; p = html.find(open, p + 1)) {
      if (p > 0 && html[p - 1] != ' ' && html[p - 1] != '\n' && html[p - 1] != '\t') continue;
      const std::size_t b = p + 4;
      const std::string id = html.substr(b, html.find(close, b) - b);
      EXPECT_TRUE(seen.insert(id).second) << "duplicate id " << id;
    }
  }
  fs::remove_all(dir);
}

TEST(HtmlReport, SaysWhySamplesAreNotShown) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed (Debian: gnuplot-nox)";
  test::Synthetic s;
  const Comparison c = scaled_comparison(s);
  // No records: the pictures are drawn from the statistics alone, and the page says so.
  const std::string none = html_report(c, s.lincov, s.mc, s.setup, ReportData{});
  EXPECT_NE(none.find("no per-sample records were passed"), std::string::npos);
  EXPECT_EQ(none.find("samples (first"), std::string::npos);
  // Records that do not fit the results (a grid point missing) are refused, naming why.
  auto samples = test::make_sample_records(s, 10, 3);
  samples[4].grid.pop_back();
  ReportData data;
  data.samples = &samples;
  const std::string bad = html_report(c, s.lincov, s.mc, s.setup, data);
  EXPECT_NE(bad.find("do not match the Monte Carlo results (grid points of sample 4)"),
            std::string::npos);
  EXPECT_EQ(bad.find("samples (first"), std::string::npos);
  // The same plots exist either way.
  EXPECT_EQ(count_of(none, "<svg"), count_of(bad, "<svg"));
}

TEST(HtmlReport, DefaultAxesNameLvlhComponentsAndUnits) {
  core::StateLayout l;
  l.add_vector("rel.r", 3).add_vector("chaser.v", 3).add_vector("bias", 2);
  const BlockAxes r = default_block_axes(l.block("rel.r"));
  EXPECT_EQ(r.components, (std::vector<std::string>{"downrange", "crosstrack", "altitude"}));
  EXPECT_EQ(r.unit, "m");
  EXPECT_EQ(default_block_axes(l.block("chaser.v")).unit, "m/s");
  const BlockAxes b = default_block_axes(l.block("bias"));
  EXPECT_EQ(b.components, (std::vector<std::string>{"component 0", "component 1"}));
  EXPECT_EQ(b.unit, "");
}

// The report of LinCov alone (for `plan`): the decision first, then the plan, then LinCov's
// plots only — no Monte Carlo curve, histogram or ratio table.
TEST(LincovReport, PlanDecisionFirstAndLincovPlotsOnly) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed (Debian: gnuplot-nox)";
  test::Synthetic s = test::make_synthetic(50, 4);
  const auto samples = test::make_sample_records(s, 10, 2);
  const ReportData data = full_data(samples);  // samples are ignored without a Monte Carlo
  const std::string html = lincov_html_report(s.lincov, s.setup, data);
  const std::size_t decision = html.find("Plan: T-5 min</span>");
  ASSERT_NE(decision, std::string::npos);
  EXPECT_LT(decision, html.find("<table"));
  EXPECT_NE(html.find("the least 3σ Δv (0.06 m/s)"), std::string::npos);
  std::vector<std::string> expected = {"plan-arrival"};
  for (const std::string& id : expected_plot_ids()) {
    if (id.rfind("history-", 0) == 0 || id.rfind("ellipse-", 0) == 0 ||
        id.rfind("range-", 0) == 0) {
      expected.push_back(id);
    }
  }
  const std::vector<std::string> ids = lincov_plot_ids(s.lincov, s.setup, data);
  EXPECT_EQ(ids, expected);
  EXPECT_EQ(count_of(html, "<svg"), ids.size());
  for (const std::string& id : ids) {
    EXPECT_NE(html.find("<figure class=\"plot\" id=\"" + id + "\">"), std::string::npos) << id;
  }
  EXPECT_EQ(html.find("Monte Carlo ±3σ"), std::string::npos);
  EXPECT_EQ(html.find("samples (first"), std::string::npos);
  EXPECT_EQ(html.find("id=\"ratio-table\""), std::string::npos);
  EXPECT_NE(html.find("LinCov alone: no Monte Carlo"), std::string::npos);
  EXPECT_NE(html.find("<td class=\"l\">burn1</td>"), std::string::npos);
  // No option meets the requirement: said so, in red.
  ReportData failing = data;
  failing.plan->chosen.clear();
  for (auto& o : failing.plan->options) o.meets_requirement = false;
  const std::string none = lincov_html_report(s.lincov, s.setup, failing);
  EXPECT_NE(none.find("class=\"verdict disagree\" id=\"verdict\"><span class=\"word\">Plan: no "
                      "option</span> — none of the 3 options meets"),
            std::string::npos);
}

TEST(LincovReport, OutputsAreReportAndSummary) {
  test::Synthetic s = test::make_synthetic(50, 4);
  const std::vector<montecarlo::SampleRecord> none;
  const ReportData data = full_data(none);
  const fs::path dir = fresh_dir("lincov_outputs") / "plan";
  ReportOptions options;
  options.gnuplot = "/nonexistent/gnuplot";  // fast: the plots are tested above
  write_lincov_outputs(s.lincov, s.setup, data, dir, options);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 2);
  EXPECT_NE(slurp(dir / "report.html").find("Plan: T-5 min"), std::string::npos);
  const std::string md = slurp(dir / "summary.md");
  EXPECT_EQ(md.rfind("# LinCov — synthetic\n\n**Plan: T-5 min** — the least 3σ Δv", 0), 0u);
  EXPECT_NE(md.find("| burn1 | 600 |"), std::string::npos);
  EXPECT_EQ(md.find("MC RSS"), std::string::npos);
  EXPECT_NE(md.find("| T-5 min (chosen) | 0.06 | 3 / 1.5 / 3.5 | yes |"), std::string::npos);
  fs::remove_all(dir.parent_path());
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

// The filter-consistency section: a NEES row per key time with its band and verdict (an
// optimistic one marked failing), the NIS per sensor and the diverged samples by index; absent
// when no consistency summary is passed.
TEST(HtmlReport, FilterConsistencySectionShowsNeesNisAndDiverged) {
  test::Synthetic s;
  const Comparison c = scaled_comparison(s);
  ReportOptions options;
  options.gnuplot = "/nonexistent/gnuplot";
  montecarlo::ConsistencySummary cs;
  montecarlo::NeesKeyTime k;
  k.name = "arrival";
  k.t_s = 1800.0;
  k.all.mean = 5.0;
  k.all.mean_dof = 2.0;
  k.all.band = montecarlo::mean_chi2_band(1000.0, 500.0);
  k.all.verdict = montecarlo::consistency_verdict(k.all.mean, k.all.band);
  cs.nees.push_back(k);
  montecarlo::NisRow n;
  n.sensor = "optical_camera";
  n.dof_sum = 1000.0;
  n.mean_per_dof = 1.0;
  n.band = montecarlo::mean_chi2_band(1000.0, 1000.0);
  n.verdict = montecarlo::consistency_verdict(1.0, n.band);
  cs.nis.push_back(n);
  cs.diverged_samples = {17, 4242};
  ReportData data;
  data.consistency = &cs;
  const std::string html = html_report(c, s.lincov, s.mc, s.setup, data, options);
  EXPECT_NE(html.find("<h2 id=\"consistency\">Filter consistency</h2>"), std::string::npos);
  EXPECT_NE(html.find("Overall: NOT consistent"), std::string::npos);
  EXPECT_NE(html.find("<tr class=\"fail\"><td class=\"l\">arrival</td>"), std::string::npos);
  EXPECT_NE(html.find(">optimistic<"), std::string::npos);
  EXPECT_NE(html.find(">optical_camera<"), std::string::npos);
  EXPECT_NE(html.find(">consistent<"), std::string::npos);
  EXPECT_NE(html.find(": 2 — indices 17 4242."), std::string::npos);
  const std::string without = html_report(c, s.lincov, s.mc, s.setup, ReportData{}, options);
  EXPECT_EQ(without.find("id=\"consistency\""), std::string::npos);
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

TEST(MarkdownSummary, DvPerManeuverAndPlanOptions) {
  test::Synthetic s;
  const Comparison c = scaled_comparison(s);
  const auto samples = test::make_sample_records(s, 10, 2);
  const std::string md = markdown_summary(c, s.lincov, s.mc, full_data(samples));
  EXPECT_EQ(md.rfind(markdown_summary(c), 0), 0u);  // the comparison summary first
  EXPECT_NE(md.find("Program: lincov-mc 9.9-test; scenario file scenarios/synthetic.toml"),
            std::string::npos);
  EXPECT_NE(md.find("## Δv per maneuver"), std::string::npos);
  EXPECT_NE(md.find("| burn1 | 600 |"), std::string::npos);
  EXPECT_NE(md.find("| burn2 | 900 |"), std::string::npos);
  EXPECT_NE(md.find("Chosen: **T-5 min**"), std::string::npos);
  EXPECT_NE(md.find("| T-10 min | 0.04 | 6 / 2 / 7 | NO |"), std::string::npos);
}

TEST(ReportSvg, PrefixSvgIdsRewritesIdsAndReferencesOnly) {
  const std::string svg =
      "<svg><g id='gridline' grid='x'><use xlink:href='#gridline' href=\"#k\"/>\n"
      "<path fill='url(#grad)' hidden='1' xhref='#no' uhid=\"u\"/>\n"
      "<g id=\"key\"/><g id=\"key\"/></g></svg>";
  // id=, href= and xlink:href= as attributes (not inside grid= or xhref=), url(#: the prefix
  // before the name; an id written twice gets a suffix; the rest is copied as it was.
  EXPECT_EQ(internal::prefix_svg_ids(svg, "p1-"),
            "<svg><g id='p1-gridline' grid='x'><use xlink:href='#p1-gridline' href=\"#p1-k\"/>\n"
            "<path fill='url(#p1-grad)' hidden='1' xhref='#no' uhid=\"u\"/>\n"
            "<g id=\"p1-key\"/><g id=\"p1-key-2\"/></g></svg>");
}

TEST(ReportSvg, CompactSvgDropsIndentationAndEmptyGroupsOnly) {
  const std::string svg =
      "<svg>\n\t<g fill=\"none\" stroke=\"black\">\n\t</g>\n"
      "<g id=\"outer\">\n  <g color=\"gray\">\n  </g>\n</g>\n"
      "\t<g stroke=\"red\">\n\t\t<path d='M0,0 L1,1'/></g>\n<g/>\n</svg>\n";
  // The empty group goes; the group that held only an empty group goes with it; the group with
  // a path and the self-closed group stay; indentation goes.
  EXPECT_EQ(internal::compact_svg(svg),
            "<svg>\n<g stroke=\"red\">\n<path d='M0,0 L1,1'/></g>\n<g/>\n</svg>\n");
}

TEST(ReportSvg, ClassifyGroupsGivesOneClassPerStyleAndLeavesOtherGroups) {
  std::string page =
      "<svg><g fill=\"none\" stroke-width=\"1.00\"><path/></g>"
      "<g id=\"a\" fill=\"none\"><path/></g>"
      "<g fill=\"none\" stroke-width=\"1.00\"><path/></g>"
      "<g stroke='red'><path/></g>"
      "<g transform=\"translate(1,2)\" fill=\"black\" font-size=\"11.00\"><text>x</text></g>"
      "</svg>";
  const std::string rules = internal::classify_svg_groups(page);
  EXPECT_EQ(page,
            "<svg><g class=\"g1\"><path/></g><g id=\"a\" fill=\"none\"><path/></g>"
            "<g class=\"g1\"><path/></g><g class=\"g2\"><path/></g>"
            "<g transform=\"translate(1,2)\" class=\"g3\"><text>x</text></g></svg>");
  EXPECT_EQ(rules,
            "g.g3{fill:black;font-size:11.00px;}\ng.g1{fill:none;stroke-width:1.00px;}\n"
            "g.g2{stroke:red;}\n");
}

// Figures drawn in one gnuplot process come out as each drawn alone (reset session between
// them: the log scale of the first must not reach the third), and a figure whose script fails
// gets its own error while the others are drawn.
TEST(ReportSvg, BatchDrawsLikeSeparateRunsAndIsolatesAFailingFigure) {
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed (Debian: gnuplot-nox)";
  std::vector<internal::GnuplotFigure> figures(3);
  figures[0].body = "set logscale y\nset label 1 'first' at 1,1\nplot [1:10] x**2";
  figures[1].body = "plot [1:10] no_such_function(x)";
  figures[2].body = "plot [1:10] x**2";
  for (std::size_t i = 0; i < figures.size(); ++i) {
    figures[i].width = 300;
    figures[i].height = 200;
    figures[i].id_prefix = "p" + std::to_string(i) + "-";
  }
  std::vector<internal::GnuplotFigure> alone = figures;
  internal::run_gnuplot_batch("gnuplot", figures, 1);
  for (auto& f : alone)
    f.svg = internal::run_gnuplot("gnuplot", f.body, 300, 200, f.id_prefix, f.error);
  ASSERT_TRUE(figures[0].svg.has_value());
  ASSERT_TRUE(figures[2].svg.has_value());
  EXPECT_FALSE(figures[1].svg.has_value());
  EXPECT_NE(figures[1].error.find("gnuplot failed"), std::string::npos) << figures[1].error;
  EXPECT_EQ(*figures[0].svg, *alone[0].svg);
  EXPECT_EQ(*figures[2].svg, *alone[2].svg);
  EXPECT_EQ(figures[2].svg->find("first"), std::string::npos);
  // Two processes for the three: the same figures.
  std::vector<internal::GnuplotFigure> two = alone;
  for (auto& f : two) f.svg.reset();
  internal::run_gnuplot_batch("gnuplot", two, 2);
  ASSERT_TRUE(two[2].svg.has_value());
  EXPECT_EQ(*two[2].svg, *alone[2].svg);
  EXPECT_FALSE(two[1].svg.has_value());
}

}  // namespace
}  // namespace lincov_mc::validation
