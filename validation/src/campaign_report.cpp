#include "lincov_mc/validation/campaign_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "gnuplot.hpp"

namespace lincov_mc::validation {

namespace {

using internal::gp_string;
using internal::html_escape;

/// The verdict cells' colours on the shared page style.
const std::string kCampaignCss =
    std::string(internal::kFigurePageCss) +
    "td.agree{background:#e3f4e1} td.disagree{background:#f4a9a1;font-weight:bold}\n";

std::string number(double v) { return fmt::format("{:.4g}", v); }

std::vector<std::string> families(const CampaignReportData& d) {
  std::vector<std::string> out;
  for (const CampaignReportCase& c : d.cases) {
    if (std::find(out.begin(), out.end(), c.family) == out.end()) out.push_back(c.family);
  }
  return out;
}

std::string verdict_matrix(const CampaignReportData& d) {
  std::set<double, std::greater<>> scales;
  for (const CampaignReportCase& c : d.cases) scales.insert(c.error_scale);
  std::ostringstream h;
  h << "<table id=\"matrix\"><tr><th class=\"l\">family</th>";
  for (double k : scales) h << "<th>K = " << number(k) << "</th>";
  h << "</tr>\n";
  for (const std::string& f : families(d)) {
    h << "<tr><th class=\"l\">" << html_escape(f) << "</th>";
    for (double k : scales) {
      std::string cell;
      std::string cls;
      for (const CampaignReportCase& c : d.cases) {
        if (c.family != f || c.error_scale != k) continue;
        const std::string word =
            fmt::format("{} {}/{}", to_string(c.verdict), c.rows_outside, c.rows_compared);
        if (!cell.empty()) cell += "<br>";
        cell += c.link.empty()
                    ? html_escape(word)
                    : "<a href=\"" + html_escape(c.link) + "\">" + html_escape(word) + "</a>";
        if (d.cases.size() > 1) {
          cell += fmt::format(" <small>(seed {}, N {})</small>", c.seed, c.samples);
        }
        cls = (cls == "disagree" || c.verdict != Verdict::kAgree) ? "disagree" : "agree";
      }
      h << "<td class=\"" << cls << "\">" << cell << "</td>";
    }
    h << "</tr>\n";
  }
  h << "</table>\n<p>Each cell: the case's verdict, rows outside the family-wise interval / rows "
       "compared; it links to the case's own report.</p>\n";
  return h.str();
}

std::string case_table(const CampaignReportData& d) {
  std::ostringstream h;
  h << "<table id=\"cases\"><tr><th class=\"l\">case</th><th class=\"l\">scenario</th><th "
       "class=\"l\">filter</th><th>K</th><th>seed</th><th>N</th><th>failed</th><th "
       "class=\"l\">verdict</th><th>outside / compared</th><th>max |σ ratio − 1|</th><th>band</th>"
       "<th>wall [s]</th><th class=\"l\">status</th></tr>\n";
  for (const CampaignReportCase& c : d.cases) {
    const std::string id =
        c.link.empty() ? html_escape(c.id)
                       : "<a href=\"" + html_escape(c.link) + "\">" + html_escape(c.id) + "</a>";
    h << "<tr><td class=\"l\">" << id << "</td><td class=\"l\">" << html_escape(c.scenario)
      << "</td><td class=\"l\">" << html_escape(c.filter) << "</td><td>" << number(c.error_scale)
      << "</td><td>" << c.seed << "</td><td>" << c.samples << "</td><td>" << c.failed_samples
      << "</td><td class=\"l " << to_string(c.verdict) << "\">" << to_string(c.verdict)
      << "</td><td>" << c.rows_outside << " / " << c.rows_compared << "</td><td>"
      << number(c.max_deviation) << "</td><td>" << number(c.band) << "</td><td>"
      << (c.wall_s > 0 ? number(c.wall_s) : std::string("—")) << "</td><td class=\"l\">"
      << html_escape(c.status) << "</td></tr>\n";
  }
  h << "</table>\n";
  return h.str();
}

std::string convergence_figure(const CampaignReportData& d) {
  std::ostringstream body;
  body << "set logscale xy\nset xlabel 'error scale K'\nset ylabel 'max |MC σ / LinCov σ − 1| "
          "over the rows'\nset key below\nset grid\nset format x '%g'\n"
          "set format y '%g'\n";
  std::ostringstream data;
  std::vector<std::string> plots;
  int index = 0;
  for (const std::string& f : families(d)) {
    std::vector<const CampaignReportCase*> cs;
    for (const CampaignReportCase& c : d.cases) {
      if (c.family == f) cs.push_back(&c);
    }
    std::sort(cs.begin(), cs.end(),
              [](const auto* a, const auto* b) { return a->error_scale < b->error_scale; });
    for (const auto* c : cs) {
      data << c->error_scale << " " << std::max(c->max_deviation, 1e-6) << " " << c->band << "\n";
    }
    data << "\n\n";
    const int color = index % 8 + 1;
    plots.push_back(fmt::format("$d index {} using 1:2 with linespoints lw 2 pt 7 lc {} title {}",
                                index, color, gp_string(f)));
    plots.push_back(fmt::format("$d index {} using 1:3 with lines dt 2 lc {} title {}", index,
                                color, gp_string(f + ": sampling band (family-wise interval)")));
    ++index;
  }
  std::string script = "$d << EOD\n" + data.str() + "EOD\n" + body.str() + "plot ";
  for (std::size_t i = 0; i < plots.size(); ++i) script += (i ? ", " : "") + plots[i];
  script += "\n";
  std::string error;
  const auto svg = internal::run_gnuplot(d.gnuplot, script, 900, 460, "conv-", error);
  std::ostringstream h;
  h << "<figure class=\"plot\" id=\"convergence\">";
  if (svg) {
    h << internal::compact_svg(*svg);
  } else {
    h << "<p class=\"noplot\">No plot: " << html_escape(error) << "</p>";
  }
  h << "<figcaption>Error-scale convergence per family: the largest |MC σ / LinCov σ − 1| over "
       "the compared rows against K (solid), and the sampling band at the case's N (dashed: the "
       "family-wise interval's half-width; a correct LinCov stays below it). A nonlinearity "
       "shows as a deviation that shrinks with K until it meets the band.</figcaption></figure>\n";
  return h.str();
}

}  // namespace

std::string campaign_html_report(const CampaignReportData& d) {
  int agree = 0;
  for (const CampaignReportCase& c : d.cases) agree += c.verdict == Verdict::kAgree ? 1 : 0;
  const std::string title = "Campaign — " + d.name;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>"
    << html_escape(title) << "</title><style>" << kCampaignCss << "</style></head><body>\n";
  h << "<h1>" << html_escape(title) << "</h1>\n";
  if (!d.description.empty()) h << "<p>" << html_escape(d.description) << "</p>\n";
  h << "<p><b>" << agree << " of " << d.cases.size() << " cases agree.</b></p>\n";
  h << "<h2 id=\"verdicts\">Verdict matrix</h2>\n" << verdict_matrix(d);
  h << "<h2 id=\"convergence-section\">Error-scale convergence</h2>\n" << convergence_figure(d);
  h << "<h2 id=\"case-list\">Cases</h2>\n" << case_table(d);
  h << "</body></html>\n";
  return h.str();
}

}  // namespace lincov_mc::validation
