#include "lincov_mc/validation/report.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "gnuplot.hpp"
#include "lincov_mc/core/text_escape.hpp"
#include "lincov_mc/core/version.hpp"
#include "lincov_mc/validation/comparison_json.hpp"
#include "report_figures.hpp"

namespace lincov_mc::validation {
namespace {

using internal::fmt;
using internal::html_escape;

std::string interval_text(const Interval& i) { return fmt(i.lo, "%.3f") + "–" + fmt(i.hi, "%.3f"); }

std::string component_name(const ComparisonRow& r) {
  return r.label.empty() ? std::to_string(r.component) : r.label;
}

std::string verdict_word(bool ok) { return std::string(to_string(verdict_of(ok))); }

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

/// Makes figure ids unique in page order: a repeated id gets "-2", "-3", ...
class UniqueIds {
 public:
  std::string operator()(const std::string& id) {
    const int n = ++seen_[id];
    return n == 1 ? id : id + "-" + std::to_string(n);
  }

 private:
  std::map<std::string, int> seen_;
};

/// Collects the ids only (plot_ids()).
class IdSink : public internal::FigureSink {
 public:
  void figure(const std::string& id, const std::string&, int, int,
              const std::function<std::string()>&) override {
    ids.push_back(unique_(id));
  }
  void html(const std::string&) override {}
  std::vector<std::string> ids;

 private:
  UniqueIds unique_;
};

/// Renders the page: text as given, each figure by gnuplot into an inline SVG. The figures are
/// collected (a placeholder in the text) and drawn together by render(), with two gnuplot
/// processes for all of them instead of one per figure.
class HtmlSink : public internal::FigureSink {
 public:
  HtmlSink(std::ostringstream& out, const std::string& gnuplot, bool gnuplot_ok)
      : out_(out), gnuplot_(gnuplot), gnuplot_ok_(gnuplot_ok) {}

  void figure(const std::string& raw_id, const std::string& caption, int width, int height,
              const std::function<std::string()>& draw) override {
    const std::string id = unique_(raw_id);
    out_ << "<figure class=\"plot\" id=\"" << html_escape(id) << "\">";
    if (!gnuplot_ok_) {
      out_ << "<p class=\"noplot\">Not drawn: no gnuplot.</p>";
    } else {
      // A short prefix keeps the ids of each inline SVG unique (gnuplot names its own).
      std::string prefix = std::to_string(figures_.size() + 1);
      prefix.insert(prefix.begin(), 'p');
      prefix += '-';
      internal::GnuplotFigure f;
      f.body = draw();
      f.width = width;
      f.height = height;
      f.id_prefix = prefix;
      figures_.push_back(std::move(f));
      out_ << placeholder(figures_.size() - 1);
    }
    out_ << "<figcaption>" << caption << " <span class=\"pid\">#" << html_escape(id)
         << "</span></figcaption></figure>\n";
  }
  void html(const std::string& text) override { out_ << text; }

  /// `page` (the text written through this sink and around it) with every figure drawn.
  std::string render(const std::string& page) {
    internal::run_gnuplot_batch(gnuplot_, figures_, 2);
    std::string out;
    out.reserve(page.size() + 64 * 1024 * figures_.size());
    std::size_t pos = 0;
    for (std::size_t i = 0; i < figures_.size(); ++i) {
      const std::string mark = placeholder(i);
      const std::size_t at = page.find(mark, pos);
      if (at == std::string::npos) break;  // cannot happen: every figure wrote its mark
      out.append(page, pos, at - pos);
      const internal::GnuplotFigure& f = figures_[i];
      if (f.svg) {
        out += *f.svg;
      } else {
        out += "<p class=\"noplot\">Plot not available: " + html_escape(f.error) + "</p>";
      }
      pos = at + mark.size();
    }
    out.append(page, pos, std::string::npos);
    // The figures' repeated group styles as classes, their rules into the page's stylesheet.
    const std::string rules = internal::classify_svg_groups(out);
    const std::size_t head = out.find("</style></head>");
    if (!rules.empty() && head != std::string::npos) out.insert(head, rules);
    return out;
  }

 private:
  /// A mark no page text contains (a control character the report never writes).
  static std::string placeholder(std::size_t i) {
    return "\x01"
           "figure " +
           std::to_string(i) + "\x01";
  }

  std::ostringstream& out_;
  std::string gnuplot_;
  bool gnuplot_ok_;
  std::vector<internal::GnuplotFigure> figures_;
  UniqueIds unique_;
};

/// Every figure section, in page order.
void figure_sections(const internal::ReportContext& ctx, internal::FigureSink& sink) {
  internal::history_section(ctx, sink);
  internal::ellipse_section(ctx, sink);
  internal::dv_section(ctx, sink);
  internal::plan_section(ctx, sink);
  internal::range_section(ctx, sink);
  internal::validity_section(ctx, sink);
}

const char* kCss = R"(
body{font-family:sans-serif;margin:2em;max-width:1500px;color:#222;line-height:1.35}
h1{font-size:1.5em} h2{font-size:1.25em;margin-top:1.8em;border-bottom:1px solid #ccc}
h3{font-size:1.05em;margin-top:1.2em}
.verdict{padding:1em;border-radius:6px;font-size:1.05em;margin-bottom:1em}
.agree{background:#e3f4e1;border:2px solid #2e7d32}
.disagree{background:#fbe3e1;border:2px solid #c62828}
.verdict .word{font-size:1.3em;font-weight:bold}
nav.toc{font-size:0.9em;margin:0.8em 0} nav.toc a{margin-right:1em}
table{border-collapse:collapse;font-size:0.85em;margin:0.5em 0}
td,th{border:1px solid #ccc;padding:2px 6px;text-align:right;white-space:nowrap}
th{background:#f0f0f0} td.l,th.l{text-align:left} td.wrap{white-space:normal;text-align:left}
tr.fail{background:#fbd0cc;font-weight:bold} tr.excl{color:#888} tr.chosen{background:#e3f4e1;font-weight:bold}
tr.total td{border-bottom:2px solid #999;font-style:italic}
#glance td.good{background:#e3f4e1;text-align:center} #glance td.bad{background:#f4a9a1;
 font-weight:bold;text-align:center} #glance td.none{color:#bbb;text-align:center}
.noplot{color:#a00;font-style:italic} .note{color:#a00}
figure.plot{margin:0.6em 0 1.2em 0} figure.plot svg{max-width:100%;height:auto;display:block}
figcaption{font-size:0.85em;color:#444} .pid{color:#aaa;font-family:monospace}
pre.scenario{background:#f7f7f7;border:1px solid #ddd;padding:0.6em;font-size:0.8em;overflow-x:auto}
.filter{font-size:0.9em;margin:0.4em 0}
.legend{white-space:normal} .sw{display:inline-block;width:24px;height:0;vertical-align:middle;
 margin:0 5px 0 12px;border-top:2px solid #888} .legend .sw:first-child{margin-left:0}
.sw.lin{border-top:3px solid #1f4e9c} .sw.mc{border-top:2px dashed #c0392b}
.sw.band{height:10px;border:none;background:#dcdcdc} .sw.smp{border-top:1px solid #999}
.sw.marker{border-top:2px dotted #999} .sw.dot{width:8px;height:8px;border:none;
 border-radius:50%;background:#909090} .sw.dot.green{background:#2e7d32}
.sw.hist{width:14px;height:10px;border:1px solid #7f9fbf;background:#b7cbe0}
)";

/// The only script: filters the ratio table and records how many figures hold an SVG
/// (body data-plots-rendered), which the browser test reads back from the rendered DOM.
const char* kScript = R"(
(function () {
  var table = document.getElementById('ratio-table');
  var only = document.getElementById('only-failing');
  var text = document.getElementById('row-filter');
  var count = document.getElementById('row-count');
  function apply() {
    var rows = table.tBodies[0].rows, q = text.value.toLowerCase(), shown = 0;
    for (var i = 0; i < rows.length; ++i) {
      var r = rows[i];
      var ok = (!only.checked || r.classList.contains('fail')) &&
               (q === '' || r.textContent.toLowerCase().indexOf(q) >= 0);
      r.style.display = ok ? '' : 'none';
      if (ok) ++shown;
    }
    count.textContent = shown + ' of ' + rows.length + ' rows shown';
  }
  if (table && only && text && count) {
    only.addEventListener('change', apply);
    text.addEventListener('input', apply);
    apply();
  }
  var figures = document.querySelectorAll('figure.plot'), drawn = 0;
  for (var k = 0; k < figures.length; ++k) {
    if (figures[k].querySelector('svg')) ++drawn;
  }
  document.body.setAttribute('data-plots-rendered', String(drawn));
})();
)";

std::string row_table(const Comparison& c, bool failing_only, const std::string& id) {
  std::ostringstream t;
  t << "<table" << (id.empty() ? "" : " id=\"" + id + "\"")
    << "><thead><tr><th class=\"l\">key time</th><th>t [s]</th><th class=\"l\">matrix</th><th "
       "class=\"l\">block</th><th class=\"l\">comp.</th><th>LinCov σ</th><th>MC "
       "σ</th><th>ratio</th>"
       "<th>95 %</th><th>99.73 %</th><th class=\"l\">inside</th></tr></thead><tbody>\n";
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
  t << "</tbody></table>\n";
  return t.str();
}

/// At a glance: rows outside the family-wise interval / rows compared, per key time (or
/// maneuver, for Δv) and matrix, in the order the rows come.
std::string glance_table(const Comparison& c) {
  std::vector<std::string> keys;
  std::vector<std::string> matrices;
  std::map<std::pair<std::string, std::string>, std::pair<int, int>> cells;  // outside, compared
  std::map<std::string, double> times;
  for (const auto& r : c.rows) {
    if (std::find(keys.begin(), keys.end(), r.key_time) == keys.end()) keys.push_back(r.key_time);
    const std::string matrix(to_string(r.matrix));
    if (std::find(matrices.begin(), matrices.end(), matrix) == matrices.end()) {
      matrices.push_back(matrix);
    }
    times.emplace(r.key_time, r.t_s);
    if (!r.excluded.empty()) continue;
    auto& cell = cells[{r.key_time, matrix}];
    cell.first += r.inside ? 0 : 1;
    cell.second += 1;
  }
  std::ostringstream t;
  t << "<table id=\"glance\"><thead><tr><th class=\"l\">key time / maneuver</th><th>t [s]</th>";
  for (const auto& m : matrices) t << "<th>" << html_escape(m) << "</th>";
  t << "</tr></thead><tbody>\n";
  for (const auto& k : keys) {
    t << "<tr><td class=\"l\">" << html_escape(k) << "</td><td>" << fmt(times[k], "%.6g")
      << "</td>";
    for (const auto& m : matrices) {
      const auto it = cells.find({k, m});
      if (it == cells.end()) {
        t << "<td class=\"none\">—</td>";
      } else {
        t << "<td class=\"" << (it->second.first > 0 ? "bad" : "good") << "\">" << it->second.first
          << " / " << it->second.second << "</td>";
      }
    }
    t << "</tr>\n";
  }
  t << "</tbody></table>\n";
  return t.str();
}

std::string verdict_box(const Comparison& c) {
  std::ostringstream h;
  h << "<div class=\"verdict " << c.verdict()
    << "\" id=\"verdict\"><span class=\"word\">Verdict: " << c.verdict() << "</span> — ";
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
  return h.str();
}

/// The filter-consistency section (montecarlo/consistency.hpp): average NEES per key time (whole
/// navigation state, then per block) against its 99 % χ² band, NIS per sensor, diverged samples.
std::string consistency_section(const montecarlo::ConsistencySummary& c) {
  std::ostringstream h;
  h << "<h2 id=\"consistency\">Filter consistency</h2><p>Is P̂ honest? NEES ε = δeᵀP̂⁺δe of each "
       "sample's navigation error against its own P̂ (rank n, states with zero variance left "
       "out), averaged over the N samples: for a consistent filter N·ε̄ ~ χ²(Σn), band "
       "[χ²⁻¹(0.005; Σn), χ²⁻¹(0.995; Σn)]/N. <i>optimistic</i>: errors larger than P̂ says; "
       "<i>pessimistic</i>: smaller. Overall: "
    << (c.consistent() ? "consistent" : "NOT consistent") << ".</p>";
  h << "<table><thead><tr><th class=\"l\">key time</th><th>t [s]</th><th class=\"l\">block"
       "</th><th>NEES ε̄</th><th>n̄</th><th>99 % band</th><th class=\"l\">verdict</th>"
       "<th>samples beyond 1 − 10⁻⁶</th></tr></thead><tbody>\n";
  const auto row = [&](const montecarlo::NeesKeyTime& k, const montecarlo::NeesRow& r) {
    const bool fail = !montecarlo::passes(r.verdict);
    h << "<tr" << (fail ? " class=\"fail\"" : "") << "><td class=\"l\">" << html_escape(k.name)
      << "</td><td>" << fmt(k.t_s) << "</td><td class=\"l\">"
      << (r.block.empty() ? std::string("(all)") : html_escape(r.block)) << "</td><td>"
      << fmt(r.mean, "%.4g") << "</td><td>" << fmt(r.mean_dof, "%.3g") << "</td><td>"
      << fmt(r.band.low, "%.4g") << "–" << fmt(r.band.high, "%.4g") << "</td><td class=\"l\">"
      << r.verdict << "</td><td>" << r.beyond_threshold << "</td></tr>\n";
  };
  for (const montecarlo::NeesKeyTime& k : c.nees) row(k, k.all);
  h << "</tbody></table><details><summary>NEES per navigation block</summary><table><thead><tr>"
       "<th class=\"l\">key time</th><th>t [s]</th><th class=\"l\">block</th><th>NEES ε̄</th>"
       "<th>n̄</th><th>99 % band</th><th class=\"l\">verdict</th><th>samples beyond</th></tr>"
       "</thead><tbody>\n";
  for (const montecarlo::NeesKeyTime& k : c.nees) {
    for (const montecarlo::NeesRow& b : k.blocks) row(k, b);
  }
  h << "</tbody></table></details>";
  if (c.nis.empty()) {
    h << "<p>NIS: the system reports no innovation sums.</p>";
  } else {
    h << "<p>NIS νᵀS⁻¹ν per sensor over every update (gated out or not), per degree of freedom "
         "Σν/Σm; band [χ²⁻¹(0.005; M), χ²⁻¹(0.995; M)]/M, M = Σm.</p><table><thead><tr>"
         "<th class=\"l\">sensor</th><th>Σm</th><th>NIS/dof</th><th>99 % band</th>"
         "<th class=\"l\">verdict</th></tr></thead><tbody>\n";
    for (const montecarlo::NisRow& r : c.nis) {
      const bool fail = !montecarlo::passes(r.verdict);
      h << "<tr" << (fail ? " class=\"fail\"" : "") << "><td class=\"l\">" << html_escape(r.sensor)
        << "</td><td>" << fmt(r.dof_sum, "%.0f") << "</td><td>" << fmt(r.mean_per_dof, "%.4g")
        << "</td><td>" << fmt(r.band.low, "%.4g") << "–" << fmt(r.band.high, "%.4g")
        << "</td><td class=\"l\">" << r.verdict << "</td></tr>\n";
    }
    h << "</tbody></table>";
  }
  h << "<p>Diverged samples (NEES beyond χ²⁻¹(1 − 10⁻⁶; n) at some key time; kept in every "
       "statistic): "
    << c.diverged_samples.size();
  if (!c.diverged_samples.empty()) {
    h << " — indices";
    const std::size_t shown = std::min<std::size_t>(c.diverged_samples.size(), 50);
    for (std::size_t i = 0; i < shown; ++i) h << ' ' << c.diverged_samples[i];
    if (shown < c.diverged_samples.size()) h << " … (all in montecarlo.json)";
  }
  h << ".</p>\n";
  return h.str();
}

/// The scenario and run table; `c` null for LinCov alone (no Monte Carlo rows).
std::string setup_table(const std::string& scenario, const Comparison* c, double lincov_time_s,
                        const ReportData& data) {
  const ScenarioSummary& s = data.scenario;
  const auto row = [](const std::string& k, const std::string& v) {
    return "<tr><th class=\"l\">" + html_escape(k) + "</th><td class=\"wrap\">" + html_escape(v) +
           "</td></tr>";
  };
  std::ostringstream h;
  h << "<h2 id=\"setup\">Scenario and run</h2><table>" << row("scenario", scenario);
  if (!s.description.empty()) h << row("description", s.description);
  if (!s.file.empty()) h << row("scenario file", s.file);
  for (const auto& [k, v] : s.inputs) h << row(k, v);
  h << row("LinCov time", fmt(lincov_time_s) + " s");
  if (c != nullptr) {
    h << row("Monte Carlo samples N", std::to_string(c->samples))
      << row("seed", std::to_string(c->seed))
      << row("Monte Carlo time", fmt(c->montecarlo_time_s) + " s");
    if (c->lincov_time_s > 0.0 && c->montecarlo_time_s > 0.0) {
      h << row("LinCov / Monte Carlo time",
               fmt(100.0 * c->lincov_time_s / c->montecarlo_time_s, "%.3g") + " %");
    }
    h << row("95 % / 99.73 % interval of s/σ",
             interval_text(sigma_ratio_interval(c->samples, 0.95)) + " / " +
                 interval_text(sigma_ratio_interval(c->samples, 0.9973)));
  }
  h << row("program",
           s.program_version.empty() ? std::string("lincov-mc ") + kVersion : s.program_version)
    << "</table>\n";
  if (!s.text.empty()) {
    h << "<details><summary>Scenario file " << html_escape(s.file)
      << "</summary><pre class=\"scenario\">" << html_escape(s.text) << "</pre></details>\n";
  }
  return h.str();
}

std::string tests_section(const Comparison& c) {
  std::ostringstream h;
  h << "<h2 id=\"blocks\">Whole-block and mean tests</h2><p>Likelihood ratio λ = n·tr(Σ₀⁻¹S) − "
       "n·ln|Σ₀⁻¹S| − n·p (n = N − 1) against χ² with p(p+1)/2 degrees of freedom; a block fails "
       "when its p-value is below α/m = "
    << fmt(c.family_alpha / std::max(1, c.blocks_compared), "%.3g")
    << ". Means: |mean<sub>MC</sub> − mean<sub>LinCov</sub>| &lt; z·σ/√N with z = "
    << fmt(c.mean_z, "%.3f") << ". Verdicts: blocks " << verdict_word(c.blocks_agree) << ", means "
    << verdict_word(c.means_agree) << ".</p>"
    << "<details><summary>" << c.blocks.size()
    << " block tests</summary><table><thead><tr><th class=\"l\">key time</th><th "
       "class=\"l\">matrix</th><th class=\"l\">block</th><th>p</th><th>λ</th><th>dof</th>"
       "<th>p-value</th><th class=\"l\">inside</th><th>means outside</th></tr></thead><tbody>\n";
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
  h << "</tbody></table></details>\n";

  h << "<h2 id=\"correlations\">Correlations</h2><p>Fisher z: (atanh r − atanh ρ)·√(N − 3), |z| ≤ "
    << fmt(c.correlation_z, "%.3f") << " (family-wise); " << c.correlations_compared
    << " pairs compared, verdict " << verdict_word(c.correlations_agree)
    << ".</p><details><summary>" << c.correlations.size()
    << " pairs</summary><table><thead><tr><th class=\"l\">key time</th><th class=\"l\">matrix</th>"
       "<th class=\"l\">block</th><th>pair</th><th>LinCov ρ</th><th>MC r</th><th>z</th><th "
       "class=\"l\">inside</th></tr></thead><tbody>\n";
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
  h << "</tbody></table></details>\n";
  return h.str();
}

}  // namespace

BlockAxes default_block_axes(const core::StateBlock& block) {
  const std::string& n = block.name;
  const std::vector<std::string> lvlh = {"downrange", "crosstrack", "altitude"};
  if (block.error_size == 3 && (n == "r" || ends_with(n, ".r"))) {
    return {"position (LVLH)", lvlh, "m"};
  }
  if (block.error_size == 3 && (n == "v" || ends_with(n, ".v"))) {
    return {"velocity (LVLH)", lvlh, "m/s"};
  }
  if (block.kind == core::BlockKind::kAttitude || ends_with(n, ".theta")) {
    return {"attitude error", {"x", "y", "z"}, "rad"};
  }
  BlockAxes a{n, {}, ""};
  for (int c = 0; c < block.error_size; ++c)
    a.components.push_back("component " + std::to_string(c));
  return a;
}

std::string html_report(const Comparison& c, const core::EngineResults& lincov,
                        const core::EngineResults& mc, const ComparisonSetup& setup,
                        const ReportData& data, const ReportOptions& options) {
  internal::ReportContext ctx{c, lincov, mc, setup, data, options, false, nullptr, {}};
  internal::attach_samples(ctx);
  const std::string title =
      options.title.empty() ? "LinCov vs Monte Carlo — " + c.scenario : options.title;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta "
       "name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>"
    << html_escape(title) << "</title><style>" << kCss << "</style></head><body>\n";
  h << "<h1>" << html_escape(title) << "</h1>\n" << verdict_box(c);
  if (!c.rows.empty()) {
    h << "<h3>At a glance: rows outside the family-wise interval / rows compared</h3>"
      << glance_table(c);
  }
  if (c.rows_outside_family > 0) {
    h << "<h3>Rows outside the family-wise interval</h3>" << row_table(c, true, "failing-table");
  }
  h << "<nav class=\"toc\">Contents: <a href=\"#setup\">scenario and run</a><a "
       "href=\"#histories\">3σ time histories</a><a href=\"#ellipses\">dispersion ellipses</a><a "
       "href=\"#dv\">Δv</a>"
    << (data.plan ? "<a href=\"#plan\">plan options</a>" : "")
    << (data.error_vs_range.empty() ? "" : "<a href=\"#range\">error against range</a>")
    << "<a href=\"#ratios\">σ ratio table</a><a href=\"#blocks\">block and mean tests</a><a "
       "href=\"#correlations\">correlations</a>"
    << (data.consistency != nullptr ? "<a href=\"#consistency\">filter consistency</a>" : "")
    << "</nav>\n";
  h << setup_table(c.scenario, &c, c.lincov_time_s, data);

  const bool gnuplot_ok = gnuplot_available(options.gnuplot);
  if (!gnuplot_ok) {
    h << "<p class=\"noplot\">Plots not available: gnuplot (\"" << html_escape(options.gnuplot)
      << "\") was not found. Install the Debian package gnuplot-nox.</p>\n";
  }
  HtmlSink sink(h, options.gnuplot, gnuplot_ok);
  figure_sections(ctx, sink);

  h << "<h2 id=\"ratios\">σ ratios</h2><p>ratio = Monte Carlo sample σ / LinCov σ; intervals from "
       "χ² with N − 1 = "
    << c.samples - 1 << " degrees of freedom; <i>inside</i> is judged at the family-wise interval "
    << interval_text(c.family_interval)
    << ". Rows outside it are red; excluded rows (LinCov σ zero) grey.</p>"
    << "<div class=\"filter\"><label><input type=\"checkbox\" id=\"only-failing\"> only rows "
       "outside</label> <label>filter: <input type=\"text\" id=\"row-filter\" size=\"24\" "
       "placeholder=\"e.g. P_true rel.r\"></label> <span id=\"row-count\"></span></div>"
    << row_table(c, false, "ratio-table");
  h << tests_section(c);
  if (data.consistency != nullptr) h << consistency_section(*data.consistency);
  h << "<script>" << kScript << "</script>\n</body></html>\n";
  return sink.render(h.str());
}

std::string html_report(const Comparison& comparison, const core::EngineResults& lincov,
                        const core::EngineResults& mc, const ComparisonSetup& setup,
                        const ReportOptions& options) {
  return html_report(comparison, lincov, mc, setup, ReportData{}, options);
}

namespace {

/// The page of LinCov alone (`plan`, or a LinCov run): no Monte Carlo, no ratio tables.
std::string lincov_page(const core::EngineResults& lincov, const ComparisonSetup& setup,
                        const ReportData& data, const ReportOptions& options) {
  const Comparison none;
  const core::EngineResults no_mc;
  internal::ReportContext ctx{none, lincov, no_mc, setup, data, options, true, nullptr, {}};
  internal::attach_samples(ctx);
  const std::string title = options.title.empty() ? "LinCov — " + setup.scenario : options.title;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta "
       "name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>"
    << html_escape(title) << "</title><style>" << kCss << "</style></head><body>\n"
    << "<h1>" << html_escape(title) << "</h1>\n";
  if (data.plan) {
    // The decision first, as the verdict is first in a comparison.
    const PlanSection& p = *data.plan;
    const auto chosen = std::find_if(p.options.begin(), p.options.end(),
                                     [&](const PlanOption& o) { return o.name == p.chosen; });
    h << "<div class=\"verdict " << (chosen != p.options.end() ? "agree" : "disagree")
      << "\" id=\"verdict\"><span class=\"word\">Plan: "
      << (chosen != p.options.end() ? html_escape(p.chosen) : std::string("no option"))
      << "</span> — ";
    if (chosen != p.options.end()) {
      h << "the least 3σ Δv (" << fmt(chosen->dv_3sigma_mps) << " m/s) among the options that "
        << "meet the requirement: " << html_escape(p.requirement) << ".";
    } else {
      h << "none of the " << p.options.size()
        << " options meets the requirement: " << html_escape(p.requirement) << ".";
    }
    h << "</div>\n";
  } else {
    h << "<p>LinCov alone: no Monte Carlo, so no comparison and no verdict.</p>\n";
  }
  h << "<nav class=\"toc\">Contents: " << (data.plan ? "<a href=\"#plan\">plan options</a>" : "")
    << "<a href=\"#setup\">scenario and run</a><a href=\"#histories\">3σ time histories</a><a "
       "href=\"#ellipses\">dispersion ellipses</a><a href=\"#dv\">Δv</a>"
    << (data.error_vs_range.empty() ? "" : "<a href=\"#range\">error against range</a>")
    << "</nav>\n";
  const bool gnuplot_ok = gnuplot_available(options.gnuplot);
  if (!gnuplot_ok) {
    h << "<p class=\"noplot\">Plots not available: gnuplot (\"" << html_escape(options.gnuplot)
      << "\") was not found. Install the Debian package gnuplot-nox.</p>\n";
  }
  HtmlSink sink(h, options.gnuplot, gnuplot_ok);
  // The plan right after the decision; then what the comparison page shows, LinCov only.
  internal::plan_section(ctx, sink);
  h << setup_table(setup.scenario, nullptr, setup.lincov_time_s, data);
  internal::history_section(ctx, sink);
  internal::ellipse_section(ctx, sink);
  internal::dv_section(ctx, sink);
  internal::range_section(ctx, sink);
  internal::validity_section(ctx, sink);
  h << "<script>" << kScript << "</script>\n</body></html>\n";
  return sink.render(h.str());
}

}  // namespace

std::string lincov_html_report(const core::EngineResults& lincov, const ComparisonSetup& setup,
                               const ReportData& data, const ReportOptions& options) {
  return lincov_page(lincov, setup, data, options);
}

std::vector<std::string> lincov_plot_ids(const core::EngineResults& lincov,
                                         const ComparisonSetup& setup, const ReportData& data,
                                         const ReportOptions& options) {
  const Comparison none;
  const core::EngineResults no_mc;
  internal::ReportContext ctx{none, lincov, no_mc, setup, data, options, true, nullptr, {}};
  internal::attach_samples(ctx);
  IdSink sink;
  internal::plan_section(ctx, sink);
  internal::history_section(ctx, sink);
  internal::ellipse_section(ctx, sink);
  internal::dv_section(ctx, sink);
  internal::range_section(ctx, sink);
  internal::validity_section(ctx, sink);
  return sink.ids;
}

void write_lincov_report(const core::EngineResults& lincov, const ComparisonSetup& setup,
                         const ReportData& data, const std::filesystem::path& path,
                         const ReportOptions& options) {
  write_file_atomically(path, lincov_page(lincov, setup, data, options));
}

std::vector<std::string> plot_ids(const Comparison& c, const core::EngineResults& lincov,
                                  const core::EngineResults& mc, const ComparisonSetup& setup,
                                  const ReportData& data, const ReportOptions& options) {
  internal::ReportContext ctx{c, lincov, mc, setup, data, options, false, nullptr, {}};
  internal::attach_samples(ctx);
  IdSink sink;
  figure_sections(ctx, sink);
  return sink.ids;
}

void write_html_report(const Comparison& comparison, const core::EngineResults& lincov,
                       const core::EngineResults& mc, const ComparisonSetup& setup,
                       const ReportData& data, const std::filesystem::path& path,
                       const ReportOptions& options) {
  write_file_atomically(path, html_report(comparison, lincov, mc, setup, data, options));
}

void write_html_report(const Comparison& comparison, const core::EngineResults& lincov,
                       const core::EngineResults& mc, const ComparisonSetup& setup,
                       const std::filesystem::path& path, const ReportOptions& options) {
  write_html_report(comparison, lincov, mc, setup, ReportData{}, path, options);
}

std::string markdown_summary(const Comparison& c) {
  std::ostringstream m;
  m << "# LinCov vs Monte Carlo — " << core::escape_markdown(c.scenario) << "\n\n";
  m << "**Verdict: " << c.verdict() << "** — " << c.rows_outside_family << " of " << c.rows_compared
    << " compared σ ratios outside the family-wise interval " << interval_text(c.family_interval)
    << " (Bonferroni, α = " << fmt(c.family_alpha)
    << ", per row 1 − α/m = " << fmt(c.row_confidence, "%.6f") << ").\n\n";
  m << "| | |\n|---|---|\n"
    << "| scenario | " << core::escape_markdown(c.scenario) << " |\n"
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
    // With LinCov's validity index (--validity): the largest index before each row's time.
    const bool validity = !c.rows.empty() && c.rows.front().validity_index >= 0.0;
    m << "## Rows outside the family-wise interval\n\n"
      << "| key time | t [s] | matrix | block | comp. | LinCov σ | MC σ | ratio |"
      << (validity ? " predicted ratio (second order) | largest validity index before |\n" : "\n")
      << "|---|---|---|---|---|---|---|---|" << (validity ? "---|---|\n" : "\n");
    for (const auto& r : c.rows) {
      if (!r.excluded.empty() || r.inside) continue;
      m << "| " << r.key_time << " | " << fmt(r.t_s, "%.6g") << " | " << r.matrix << " | "
        << r.block << " | " << component_name(r) << " | " << fmt(r.lincov_sigma) << " | "
        << fmt(r.mc_sigma) << " | " << fmt(r.ratio, "%.4f") << " |";
      if (validity) {
        m << " " << fmt(r.predicted_ratio, "%.4f") << (r.predicted_outside ? " (outside)" : "")
          << " | " << fmt(r.validity_index, "%.3g") << " (" << r.validity_event << ") |";
      }
      m << "\n";
    }
    m << "\n";
  }
  int excluded = 0;
  for (const auto& r : c.rows) excluded += r.excluded.empty() ? 0 : 1;
  if (excluded > 0) m << excluded << " rows excluded (LinCov σ zero); see comparison.json.\n";
  return m.str();
}

namespace {

/// Program, Δv per maneuver (`mc` null: LinCov alone) and the plan options, for summary.md.
std::string markdown_details(const core::EngineResults& lincov, const core::EngineResults* mc,
                             const ReportData& data) {
  std::ostringstream m;
  m << "Program: "
    << (data.scenario.program_version.empty() ? std::string("lincov-mc ") + kVersion
                                              : data.scenario.program_version)
    << (data.scenario.file.empty() ? ""
                                   : "; scenario file " + core::escape_markdown(data.scenario.file))
    << ".\n\n";
  if (!lincov.maneuvers.empty()) {
    m << "## Δv per maneuver (applied, RSS 3σ = 3·√trace [m/s])\n\n"
      << "| maneuver | t [s] | reference \\|Δv\\| | LinCov RSS 3σ |" << (mc ? " MC RSS 3σ |" : "")
      << "\n|---|---|---|---|" << (mc ? "---|" : "") << "\n";
    const auto rss = [](const Eigen::MatrixXd& cov) {
      return cov.size() ? 3.0 * std::sqrt(std::max(0.0, cov.trace())) : 0.0;
    };
    for (const auto& l : lincov.maneuvers) {
      m << "| " << l.name << " | " << fmt(l.t_s, "%.6g") << " | "
        << fmt(l.dv_applied_reference.norm()) << " | " << fmt(rss(l.dv_applied_cov)) << " |";
      if (mc) {
        const auto it = std::find_if(mc->maneuvers.begin(), mc->maneuvers.end(),
                                     [&](const auto& x) { return x.name == l.name; });
        m << " " << (it == mc->maneuvers.end() ? std::string("—") : fmt(rss(it->dv_applied_cov)))
          << " |";
      }
      m << "\n";
    }
    m << "\n";
  }
  if (data.plan) {
    const PlanSection& p = *data.plan;
    m << "## Plan options\n\nRequirement: " << p.requirement << ". Chosen: **"
      << (p.chosen.empty() ? "none meets the requirement" : p.chosen) << "**.\n\n"
      << "| option | 3σ Δv [m/s] | arrival 3σ " << p.axes.components[0] << " / "
      << p.axes.components[1] << " / " << p.axes.components[2] << " [" << p.axes.unit
      << "] | meets |\n|---|---|---|---|\n";
    for (const auto& o : p.options) {
      const auto s3 = [&](int i) {
        return fmt(3.0 * std::sqrt(std::max(0.0, o.arrival_cov_m2(i, i))));
      };
      m << "| " << o.name << (o.name == p.chosen ? " (chosen)" : "") << " | "
        << fmt(o.dv_3sigma_mps) << " | " << s3(0) << " / " << s3(1) << " / " << s3(2) << " | "
        << (o.meets_requirement ? "yes" : "NO") << " |\n";
    }
    m << "\n";
  }
  return m.str();
}

}  // namespace

std::string markdown_summary(const Comparison& c, const core::EngineResults& lincov,
                             const core::EngineResults& mc, const ReportData& data) {
  return markdown_summary(c) + "\n" + markdown_details(lincov, &mc, data) +
         "Plots, the full ratio table and the block, mean and correlation tests: report.html; "
         "every number: comparison.json.\n";
}

std::string lincov_markdown_summary(const core::EngineResults& lincov, const ComparisonSetup& setup,
                                    const ReportData& data) {
  std::ostringstream m;
  m << "# LinCov — " << core::escape_markdown(setup.scenario) << "\n\n";
  if (data.plan) {
    const PlanSection& p = *data.plan;
    m << "**Plan: " << (p.chosen.empty() ? std::string("no option") : p.chosen) << "** — "
      << (p.chosen.empty() ? "none of the options meets the requirement: "
                           : "the least 3σ Δv among the options that meet the requirement: ")
      << p.requirement << ".\n\n";
  }
  m << "LinCov time: " << fmt(setup.lincov_time_s) << " s. "
    << markdown_details(lincov, nullptr, data) << "Plots: report.html.\n";
  return m.str();
}

void write_lincov_outputs(const core::EngineResults& lincov, const ComparisonSetup& setup,
                          const ReportData& data, const std::filesystem::path& dir,
                          const ReportOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir.string() + ": " + ec.message());
  write_lincov_report(lincov, setup, data, dir / "report.html", options);
  write_file_atomically(dir / "summary.md", lincov_markdown_summary(lincov, setup, data));
}

void write_markdown_summary(const Comparison& comparison, const std::filesystem::path& path) {
  write_file_atomically(path, markdown_summary(comparison));
}

void write_comparison_outputs(const Comparison& comparison, const core::EngineResults& lincov,
                              const core::EngineResults& mc, const ComparisonSetup& setup,
                              const ReportData& data, const std::filesystem::path& dir,
                              const ReportOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create " + dir.string() + ": " + ec.message());
  write_comparison_json(comparison, dir / "comparison.json");
  write_html_report(comparison, lincov, mc, setup, data, dir / "report.html", options);
  write_file_atomically(dir / "summary.md", markdown_summary(comparison, lincov, mc, data));
}

void write_comparison_outputs(const Comparison& comparison, const core::EngineResults& lincov,
                              const core::EngineResults& mc, const ComparisonSetup& setup,
                              const std::filesystem::path& dir, const ReportOptions& options) {
  write_comparison_outputs(comparison, lincov, mc, setup, ReportData{}, dir, options);
}

}  // namespace lincov_mc::validation
