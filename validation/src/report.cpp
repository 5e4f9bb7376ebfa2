#include "lincov_mc/validation/report.hpp"

#include <stdlib.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "lincov_mc/validation/comparison_json.hpp"

namespace lincov_mc::validation {
namespace {

std::string fmt(double x, const char* f = "%.4g") {
  if (std::isnan(x)) return "NaN";
  char buf[48];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

std::string html_escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// Single-quotes a word for /bin/sh.
std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string interval_text(const Interval& i) { return fmt(i.lo, "%.3f") + "–" + fmt(i.hi, "%.3f"); }

std::string component_name(const ComparisonRow& r) {
  return r.label.empty() ? std::to_string(r.component) : r.label;
}

/// Runs gnuplot on `body` (after `set terminal svg` and `set output`) through a pipe; returns the
/// SVG element, or nullopt with `error` set.
std::optional<std::string> run_gnuplot(const std::string& gnuplot, const std::string& body,
                                       int width, int height, std::string& error) {
  std::error_code ec;
  std::string tmpl = (std::filesystem::temp_directory_path(ec) / "lincov_mc_plot_XXXXXX").string();
  if (ec || ::mkdtemp(tmpl.data()) == nullptr) {
    error = "cannot create a temporary folder for gnuplot";
    return std::nullopt;
  }
  const std::filesystem::path dir(tmpl);
  const std::filesystem::path script = dir / "plot.gp";
  const std::filesystem::path svg = dir / "plot.svg";
  const std::filesystem::path log = dir / "gnuplot.log";
  {
    std::ofstream out(script);
    out << "set terminal svg size " << width << "," << height
        << " noenhanced font 'sans,10' background rgb 'white'\n"
        << "set output '" << svg.string() << "'\n"
        << body << "\nunset output\n";
  }
  // The script is loaded from a file, so the pipe carries one line: a gnuplot error cannot leave
  // us writing into a closed pipe.
  const std::string cmd = shell_quote(gnuplot) + " >/dev/null 2>" + shell_quote(log.string());
  std::optional<std::string> result;
  if (FILE* pipe = ::popen(cmd.c_str(), "w")) {
    const std::string line = "load '" + script.string() + "'\n";
    std::fputs(line.c_str(), pipe);
    const int status = ::pclose(pipe);
    const std::string text = read_file(svg);
    const std::size_t start = text.find("<svg");
    if (status == 0 && start != std::string::npos) {
      result = text.substr(start);
    } else {
      std::string msg = read_file(log);
      if (msg.size() > 300) msg.resize(300);
      error = "gnuplot failed (exit status " + std::to_string(WEXITSTATUS(status)) + ")" +
              (msg.empty() ? "" : ": " + msg);
    }
  } else {
    error = "cannot start gnuplot";
  }
  std::filesystem::remove_all(dir, ec);
  return result;
}

const Eigen::MatrixXd* grid_matrix(const core::GridPointResult& g, const std::string& matrix) {
  if (matrix == "D_true") return &g.report_D_true;
  if (matrix == "D_nav") return &g.report_D_nav;
  if (matrix == "P_true") return &g.report_P_true;
  if (matrix == "P_hat") return &g.report_P_hat;
  return nullptr;
}

/// gnuplot data block `$name` of (t, 3σ of every component of block b) from a grid.
std::string data_block(const std::string& name, const std::vector<core::GridPointResult>& grid,
                       const std::string& matrix, const core::StateBlock& b, int n,
                       const Interval* band) {
  std::ostringstream s;
  s.precision(10);
  s << "$" << name << " << EOD\n";
  for (const auto& g : grid) {
    const Eigen::MatrixXd* m = grid_matrix(g, matrix);
    if (m == nullptr || m->rows() != n || m->cols() != n) continue;
    s << g.t_s;
    for (int c = 0; c < b.error_size; ++c) {
      const double v = (*m)(b.error_offset + c, b.error_offset + c);
      const double s3 = v >= 0.0 ? 3.0 * std::sqrt(v) : 0.0;
      s << ' ' << s3;
      if (band != nullptr) s << ' ' << s3 * band->lo << ' ' << s3 * band->hi;
    }
    s << '\n';
  }
  s << "EOD\n";
  return s.str();
}

/// One plot per report block of `matrix`: a panel per component.
std::string plot_block(const std::string& matrix, const core::StateBlock& b,
                       const core::EngineResults& lincov, const core::EngineResults& mc,
                       const ComparisonSetup& setup, const Comparison& cmp,
                       const ReportOptions& options) {
  const int n = setup.report_layout.error_size();
  const Interval band = sigma_ratio_interval(cmp.samples, 0.9973);
  std::ostringstream s;
  s << data_block("lin", lincov.grid, matrix, b, n, &band)
    << data_block("mc", mc.grid, matrix, b, n, nullptr);
  s << "set multiplot layout 1," << b.error_size << " title '" << matrix << " " << b.name
    << ": 3σ'\n"
    << "set xlabel 't [s]'\nset key top left font ',8'\nset grid\n";
  for (int c = 0; c < b.error_size; ++c) {
    const int col = 2 + 3 * c;
    s << "set title 'component " << c << "'\n"
      << "plot $lin using 1:" << col + 1 << ":" << col + 2
      << " with filledcurves fc rgb '#d8d8d8' fs solid 1.0 noborder title 'band', "
      << "$lin using 1:" << col << " with lines lw 2 lc rgb '#1f4e9c' title 'LinCov', "
      << "$mc using 1:" << 2 + c
      << " with linespoints lw 1 dt 2 pt 7 ps 0.4 lc rgb '#c0392b' title 'MC'\n";
  }
  s << "unset multiplot\n";
  std::string error;
  const int width = std::max(420, 330 * b.error_size);
  if (auto svg = run_gnuplot(options.gnuplot, s.str(), width, 320, error)) return *svg;
  return "<p class=\"noplot\">Plot not available: " + html_escape(error) + "</p>";
}

const char* kCss = R"(
body{font-family:sans-serif;margin:2em;max-width:1400px;color:#222}
h1{font-size:1.5em} h2{font-size:1.2em;margin-top:1.6em;border-bottom:1px solid #ccc}
.verdict{padding:1em;border-radius:6px;font-size:1.1em;margin-bottom:1em}
.agree{background:#e3f4e1;border:2px solid #2e7d32}
.disagree{background:#fbe3e1;border:2px solid #c62828}
table{border-collapse:collapse;font-size:0.85em;margin:0.5em 0}
td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}
th{background:#f0f0f0} td.l{text-align:left}
tr.fail{background:#fbd0cc;font-weight:bold} tr.excl{color:#888}
.noplot{color:#a00;font-style:italic}
)";

std::string verdict_word(bool ok) { return ok ? "agree" : "disagree"; }

}  // namespace

bool gnuplot_available(const std::string& gnuplot) {
  const std::string cmd = shell_quote(gnuplot) + " --version 2>/dev/null";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (pipe == nullptr) return false;
  char buf[128];
  std::string out;
  while (std::fgets(buf, sizeof buf, pipe) != nullptr) out += buf;
  const int status = ::pclose(pipe);
  return status == 0 && out.rfind("gnuplot", 0) == 0;
}

std::string html_report(const Comparison& c, const core::EngineResults& lincov,
                        const core::EngineResults& mc, const ComparisonSetup& setup,
                        const ReportOptions& options) {
  const std::string title =
      options.title.empty() ? "LinCov vs Monte Carlo — " + c.scenario : options.title;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>"
    << html_escape(title) << "</title><style>" << kCss << "</style></head><body>\n";
  h << "<h1>" << html_escape(title) << "</h1>\n";

  // Verdict first.
  h << "<div class=\"verdict " << c.verdict() << "\"><b>Verdict: " << c.verdict() << "</b> — ";
  if (c.rows_compared == 0) {
    h << "no row could be compared.";
  } else {
    h << c.rows_outside_family << " of " << c.rows_compared
      << " compared σ ratios (Monte Carlo / LinCov) fall outside the family-wise interval "
      << interval_text(c.family_interval) << " (Bonferroni, α = " << fmt(c.family_alpha) << " over "
      << c.rows_compared
      << " rows: each row at confidence 1 − α/m = " << fmt(c.row_confidence, "%.6f")
      << "; a correct LinCov passes with probability ≥ "
      << fmt(100.0 * (1.0 - c.family_alpha), "%.0f") << " %).";
  }
  h << "<br>Outside their own 95 % interval: " << c.outside_95 << " of " << c.rows_distinct
    << " distinct rows (a row repeating an earlier quantity counted once), against "
    << fmt(c.expected_outside_95, "%.1f")
    << " expected (binomial P(X ≥ count) = " << fmt(c.binomial_p, "%.3g")
    << ", as if rows were independent; rows share the same samples, so this is a guide only).";
  h << "<br>Stated separately, at the same family-wise α: whole-block likelihood-ratio tests "
    << verdict_word(c.blocks_agree) << " (" << c.blocks_compared << " tests), means "
    << verdict_word(c.means_agree) << " (" << c.means_compared << "), correlations "
    << verdict_word(c.correlations_agree) << " (" << c.correlations_compared << ").</div>\n";

  // Setup.
  h << "<h2>Setup</h2><table>"
    << "<tr><th>scenario</th><td class=\"l\">" << html_escape(c.scenario) << "</td></tr>"
    << "<tr><th>Monte Carlo samples N</th><td class=\"l\">" << c.samples << "</td></tr>"
    << "<tr><th>seed</th><td class=\"l\">" << c.seed << "</td></tr>"
    << "<tr><th>LinCov time</th><td class=\"l\">" << fmt(c.lincov_time_s) << " s</td></tr>"
    << "<tr><th>Monte Carlo time</th><td class=\"l\">" << fmt(c.montecarlo_time_s)
    << " s</td></tr>";
  if (c.lincov_time_s > 0.0) {
    h << "<tr><th>LinCov / Monte Carlo time</th><td class=\"l\">"
      << fmt(100.0 * c.lincov_time_s / c.montecarlo_time_s, "%.3g") << " %</td></tr>";
  }
  h << "<tr><th>95 % / 99.73 % interval of s/σ</th><td class=\"l\">"
    << interval_text(sigma_ratio_interval(c.samples, 0.95)) << " / "
    << interval_text(sigma_ratio_interval(c.samples, 0.9973)) << "</td></tr></table>\n";

  const auto row_table = [&](bool failing_only) {
    std::ostringstream t;
    t << "<table><tr><th>key time</th><th>t [s]</th><th>matrix</th><th>block</th>"
         "<th>comp.</th><th>LinCov σ</th><th>MC σ</th><th>ratio</th><th>95 %</th>"
         "<th>99.73 %</th><th>inside</th></tr>\n";
    for (const auto& r : c.rows) {
      const bool fail = r.excluded.empty() && !r.inside;
      if (failing_only && !fail) continue;
      t << "<tr" << (fail ? " class=\"fail\"" : (r.excluded.empty() ? "" : " class=\"excl\""))
        << "><td class=\"l\">" << html_escape(r.key_time) << "</td><td>" << fmt(r.t_s, "%.6g")
        << "</td><td class=\"l\">" << r.matrix << "</td><td class=\"l\">" << html_escape(r.block)
        << "</td><td class=\"l\">" << html_escape(component_name(r)) << "</td><td>"
        << fmt(r.lincov_sigma) << "</td><td>" << fmt(r.mc_sigma) << "</td><td>"
        << fmt(r.ratio, "%.4f") << "</td><td>" << interval_text(r.interval_95) << "</td><td>"
        << interval_text(r.interval_997) << "</td><td class=\"l\">"
        << (r.excluded.empty() ? (r.inside ? "yes" : "NO") : "excluded: " + html_escape(r.excluded))
        << "</td></tr>\n";
    }
    t << "</table>\n";
    return t.str();
  };
  if (c.rows_outside_family > 0) {
    h << "<h2>Rows outside the family-wise interval</h2>" << row_table(true);
  }
  h << "<h2>σ ratios</h2><p>ratio = Monte Carlo sample σ / LinCov σ; intervals from χ² with N − 1 "
       "= "
    << c.samples - 1 << " degrees of freedom; <i>inside</i> is judged at the family-wise interval "
    << interval_text(c.family_interval) << ".</p>" << row_table(false);

  // Whole blocks and means.
  h << "<h2>Whole-block tests</h2><p>Likelihood ratio λ = n·tr(Σ₀⁻¹S) − n·ln|Σ₀⁻¹S| − n·p "
       "(n = N − 1) against χ² with p(p+1)/2 degrees of freedom; a block fails when its p-value "
       "is below α/m = "
    << fmt(c.family_alpha / std::max(1, c.blocks_compared), "%.3g")
    << ". Means: |mean<sub>MC</sub> − mean<sub>LinCov</sub>| &lt; z·σ/√N with z = "
    << fmt(c.mean_z, "%.3f") << ".</p>"
    << "<table><tr><th>key time</th><th>matrix</th><th>block</th><th>p</th><th>λ</th>"
       "<th>dof</th><th>p-value</th><th>inside</th><th>means outside</th></tr>\n";
  for (const auto& b : c.blocks) {
    int means_out = 0;
    for (const auto& m : b.means) means_out += (m.excluded.empty() && !m.inside) ? 1 : 0;
    const bool fail = (b.excluded.empty() && !b.inside) || means_out > 0;
    h << "<tr" << (fail ? " class=\"fail\"" : "") << "><td class=\"l\">" << html_escape(b.key_time)
      << "</td><td class=\"l\">" << b.matrix << "</td><td class=\"l\">" << html_escape(b.block)
      << "</td><td>" << b.components.size() << "</td><td>"
      << (b.excluded.empty() ? fmt(b.lr.statistic) : "") << "</td><td>" << b.lr.dof << "</td><td>"
      << (b.excluded.empty() ? fmt(b.lr.p_value, "%.3g") : "") << "</td><td class=\"l\">"
      << (b.excluded.empty() ? (b.inside ? "yes" : "NO") : "excluded: " + html_escape(b.excluded))
      << "</td><td>" << means_out << " / " << b.means.size() << "</td></tr>\n";
  }
  h << "</table>\n";

  // Correlations.
  h << "<h2>Correlations</h2><p>Fisher z: (atanh r − atanh ρ)·√(N − 3), |z| ≤ "
    << fmt(c.correlation_z, "%.3f") << " (family-wise). " << c.correlations_compared
    << " pairs compared.</p><table><tr><th>key time</th><th>matrix</th><th>block</th>"
       "<th>pair</th><th>LinCov ρ</th><th>MC r</th><th>z</th><th>inside</th></tr>\n";
  for (const auto& k : c.correlations) {
    const bool fail = k.excluded.empty() && !k.inside;
    h << "<tr" << (fail ? " class=\"fail\"" : (k.excluded.empty() ? "" : " class=\"excl\""))
      << "><td class=\"l\">" << html_escape(k.key_time) << "</td><td class=\"l\">" << k.matrix
      << "</td><td class=\"l\">" << html_escape(k.block) << "</td><td>" << k.i << "," << k.j
      << "</td><td>" << fmt(k.lincov_rho, "%.4f") << "</td><td>" << fmt(k.mc_rho, "%.4f")
      << "</td><td>" << (k.excluded.empty() ? fmt(k.z, "%.3f") : "") << "</td><td class=\"l\">"
      << (k.excluded.empty() ? (k.inside ? "yes" : "NO") : "excluded: " + html_escape(k.excluded))
      << "</td></tr>\n";
  }
  h << "</table>\n";

  // Time histories.
  h << "<h2>Time histories</h2>\n<p>Per component: LinCov 3σ (solid blue), the grey band where "
       "a Monte Carlo 3σ of N = "
    << c.samples
    << " samples falls with 99.73 % probability if LinCov is right, and the Monte Carlo sample "
       "3σ (red, dashed with points).</p>\n";
  if (lincov.grid.empty() || mc.grid.empty()) {
    h << "<p class=\"noplot\">No time-history grid in the "
      << (lincov.grid.empty() ? "LinCov" : "Monte Carlo") << " results.</p>\n";
  } else if (!gnuplot_available(options.gnuplot)) {
    h << "<p class=\"noplot\">Plots not available: gnuplot (\"" << html_escape(options.gnuplot)
      << "\") was not found. Install the Debian package gnuplot-nox.</p>\n";
  } else {
    for (const char* matrix : {"D_true", "D_nav", "P_true"}) {
      for (const auto& b : setup.report_layout.blocks()) {
        h << "<h3>" << matrix << " — " << html_escape(b.name) << "</h3>\n"
          << plot_block(matrix, b, lincov, mc, setup, c, options) << "\n";
      }
    }
  }
  h << "</body></html>\n";
  return h.str();
}

void write_html_report(const Comparison& comparison, const core::EngineResults& lincov,
                       const core::EngineResults& mc, const ComparisonSetup& setup,
                       const std::filesystem::path& path, const ReportOptions& options) {
  write_file_atomically(path, html_report(comparison, lincov, mc, setup, options));
}

std::string markdown_summary(const Comparison& c) {
  std::ostringstream m;
  m << "# LinCov vs Monte Carlo — " << c.scenario << "\n\n";
  m << "**Verdict: " << c.verdict() << "** — " << c.rows_outside_family << " of " << c.rows_compared
    << " compared σ ratios outside the family-wise interval " << interval_text(c.family_interval)
    << " (Bonferroni, α = " << fmt(c.family_alpha)
    << ", per row 1 − α/m = " << fmt(c.row_confidence, "%.6f") << ").\n\n";
  m << "| | |\n|---|---|\n"
    << "| scenario | " << c.scenario << " |\n"
    << "| samples N | " << c.samples << " |\n"
    << "| seed | " << c.seed << " |\n"
    << "| time LinCov / Monte Carlo | " << fmt(c.lincov_time_s) << " s / "
    << fmt(c.montecarlo_time_s) << " s |\n"
    << "| outside 95 % (distinct rows) | " << c.outside_95 << " of " << c.rows_distinct
    << " (expected " << fmt(c.expected_outside_95, "%.1f")
    << ", binomial P(X ≥ count) = " << fmt(c.binomial_p, "%.3g") << ") |\n"
    << "| whole-block tests | " << verdict_word(c.blocks_agree) << " (" << c.blocks_compared
    << ") |\n"
    << "| means | " << verdict_word(c.means_agree) << " (" << c.means_compared << ") |\n"
    << "| correlations | " << verdict_word(c.correlations_agree) << " (" << c.correlations_compared
    << ") |\n\n";
  if (c.rows_outside_family > 0) {
    m << "## Rows outside the family-wise interval\n\n"
      << "| key time | t [s] | matrix | block | comp. | LinCov σ | MC σ | ratio |\n"
      << "|---|---|---|---|---|---|---|---|\n";
    for (const auto& r : c.rows) {
      if (!r.excluded.empty() || r.inside) continue;
      m << "| " << r.key_time << " | " << fmt(r.t_s, "%.6g") << " | " << r.matrix << " | "
        << r.block << " | " << component_name(r) << " | " << fmt(r.lincov_sigma) << " | "
        << fmt(r.mc_sigma) << " | " << fmt(r.ratio, "%.4f") << " |\n";
    }
    m << "\n";
  }
  int excluded = 0;
  for (const auto& r : c.rows) excluded += r.excluded.empty() ? 0 : 1;
  if (excluded > 0) m << excluded << " rows excluded (LinCov σ zero); see comparison.json.\n";
  return m.str();
}

void write_markdown_summary(const Comparison& comparison, const std::filesystem::path& path) {
  write_file_atomically(path, markdown_summary(comparison));
}

void write_comparison_outputs(const Comparison& comparison, const core::EngineResults& lincov,
                              const core::EngineResults& mc, const ComparisonSetup& setup,
                              const std::filesystem::path& dir, const ReportOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir.string() + ": " + ec.message());
  write_comparison_json(comparison, dir / "comparison.json");
  write_html_report(comparison, lincov, mc, setup, dir / "report.html", options);
  write_markdown_summary(comparison, dir / "summary.md");
}

}  // namespace lincov_mc::validation
