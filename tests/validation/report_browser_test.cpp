// The report in a real browser: headless Chromium (Debian package `chromium`) loads report.html
// with no console message at all (the page's one script must run cleanly and nothing may fail to
// load), its script ran (it writes the number of drawn figures into the DOM), and every expected
// plot is in the rendered DOM as a figure holding an SVG. A second test proves the console check
// sees an error: the same page with one injected failing <script> must report it.
// Skips (GTEST_SKIP, saying why) only when Chromium or gnuplot is absent; CI installs both
// (scripts/install-deps.sh).

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "browser.hpp"
#include "lincov_mc/validation/report.hpp"
#include "synthetic_results.hpp"

namespace lincov_mc::validation {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() /
                     ("lincov_mc_browser_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

struct Page {
  test::Synthetic s;
  Comparison comparison;
  std::vector<montecarlo::SampleRecord> samples;
  ReportData data;
  std::string html;
  std::vector<std::string> ids;
};

/// The synthetic comparison with 40 sample records and a `plan` section (so every kind of plot
/// is drawn), rendered to HTML.
Page make_page() {
  Page p;
  p.s = test::make_synthetic(200, 17);
  p.comparison = compare(p.s.lincov, p.s.mc, p.s.setup);
  p.samples = test::make_sample_records(p.s, 40, 5);
  p.data.samples = &p.samples;
  p.data.scenario.file = "scenarios/synthetic.toml";
  PlanSection plan;
  plan.requirement = "arrival position within ±4 m 3σ per axis";
  plan.requirement_3sigma_m = 4.0;
  plan.chosen = "T-5 min";
  for (const char* name : {"T-2 min", "T-5 min"}) {
    PlanOption o;
    o.name = name;
    o.dv_3sigma_mps = 0.1;
    o.arrival_cov_m2 = Eigen::Vector3d(1.0, 0.5, 1.5).asDiagonal();
    o.meets_requirement = true;
    plan.options.push_back(o);
  }
  p.data.plan = plan;
  p.data.error_vs_range.push_back(
      {"position",
       "relative position navigation error",
       "3σ error [m]",
       {{"feature knowledge 0 cm", {20.0, 10.0, 5.0, 1.0}, {0.8, 0.4, 0.2, 0.04}}},
       true,
       false});
  p.html = html_report(p.comparison, p.s.lincov, p.s.mc, p.s.setup, p.data);
  p.ids = plot_ids(p.comparison, p.s.lincov, p.s.mc, p.s.setup, p.data);
  return p;
}

void write(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

TEST(ReportInBrowser, LoadsWithoutConsoleMessagesAndShowsEveryPlot) {
  const auto chromium = testing::find_chromium();
  if (!chromium) GTEST_SKIP() << "chromium not found (Debian package chromium; CI installs it)";
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed (Debian: gnuplot-nox)";
  const Page page = make_page();
  // 8 time histories, 8 ellipse figures, 2 Δv, 1 plan, 1 range (report_test.cpp lists them).
  ASSERT_EQ(page.ids.size(), 20u);
  const fs::path dir = scratch("ok");
  write(dir / "report.html", page.html);
  const testing::BrowserRender r = testing::render_in_chromium(*chromium, dir / "report.html");
  ASSERT_EQ(r.exit_status, 0) << r.log;
  ASSERT_FALSE(r.dom.empty()) << r.log;
  EXPECT_TRUE(r.console_messages.empty()) << joined(r.console_messages);
  // The page's script ran in the browser and counted a drawn SVG in every figure.
  EXPECT_NE(r.dom.find("data-plots-rendered=\"" + std::to_string(page.ids.size()) + "\""),
            std::string::npos);
  EXPECT_TRUE(testing::EveryPlotDrawn(r.dom, page.ids));
  fs::remove_all(dir);
}

TEST(ReportInBrowser, LincovReportLoadsWithoutConsoleMessagesAndShowsEveryPlot) {
  const auto chromium = testing::find_chromium();
  if (!chromium) GTEST_SKIP() << "chromium not found (Debian package chromium; CI installs it)";
  if (!gnuplot_available()) GTEST_SKIP() << "gnuplot not installed (Debian: gnuplot-nox)";
  const Page page = make_page();
  const std::vector<std::string> ids = lincov_plot_ids(page.s.lincov, page.s.setup, page.data);
  // plan-arrival, 8 time histories, 8 ellipse figures, 1 range; no Δv histogram without samples.
  ASSERT_EQ(ids.size(), 18u);
  const fs::path dir = scratch("lincov");
  write(dir / "report.html", lincov_html_report(page.s.lincov, page.s.setup, page.data));
  const testing::BrowserRender r = testing::render_in_chromium(*chromium, dir / "report.html");
  ASSERT_EQ(r.exit_status, 0) << r.log;
  EXPECT_TRUE(r.console_messages.empty()) << joined(r.console_messages);
  EXPECT_NE(r.dom.find("data-plots-rendered=\"" + std::to_string(ids.size()) + "\""),
            std::string::npos);
  EXPECT_TRUE(testing::EveryPlotDrawn(r.dom, ids));
  fs::remove_all(dir);
}

TEST(ReportInBrowser, AnInjectedScriptErrorIsSeen) {
  const auto chromium = testing::find_chromium();
  if (!chromium) GTEST_SKIP() << "chromium not found (Debian package chromium; CI installs it)";
  test::Synthetic s = test::make_synthetic(50, 3);
  const Comparison c = compare(s.lincov, s.mc, s.setup);
  ReportOptions no_plots;
  no_plots.gnuplot = "/nonexistent/gnuplot";  // the page's script is what matters here
  std::string html = html_report(c, s.lincov, s.mc, s.setup, ReportData{}, no_plots);
  const std::size_t body_end = html.rfind("</body>");
  ASSERT_NE(body_end, std::string::npos);
  html.insert(body_end, "<script>lincovMcBrokenOnPurpose();</script>");
  const fs::path dir = scratch("broken");
  write(dir / "report.html", html);
  const testing::BrowserRender r = testing::render_in_chromium(*chromium, dir / "report.html");
  ASSERT_EQ(r.exit_status, 0) << r.log;
  ASSERT_EQ(r.console_messages.size(), 1u) << joined(r.console_messages) << r.log;
  EXPECT_NE(r.console_messages[0].find("lincovMcBrokenOnPurpose is not defined"), std::string::npos)
      << r.console_messages[0];
  // The report's own script still ran before the injected one failed.
  EXPECT_NE(r.dom.find("data-plots-rendered=\"0\""), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace lincov_mc::validation
