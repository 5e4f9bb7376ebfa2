#pragma once

/// @file
/// Running gnuplot to SVG for the reports: validation/'s own (report.cpp, report_figures.cpp,
/// campaign_report.cpp) and the layers above that draw figures the same way (studies/: the
/// sweep's report). The namespace stays `internal`: these are helpers, not a plotting API.

#include <optional>
#include <string>
#include <vector>

namespace lincov_mc::validation::internal {

/// The style of a page of such figures and tables (the campaign's and the sweep's reports).
inline constexpr const char* kFigurePageCss = R"(
body{font-family:sans-serif;margin:2em;max-width:1500px;color:#222;line-height:1.35}
h1{font-size:1.5em} h2{font-size:1.25em;margin-top:1.8em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;font-size:0.85em;margin:0.5em 0}
td,th{border:1px solid #ccc;padding:2px 6px;text-align:right;white-space:nowrap}
th{background:#f0f0f0} td.l,th.l{text-align:left}
figure.plot svg{max-width:100%;height:auto;display:block} figcaption{font-size:0.85em;color:#444}
.noplot{color:#a00;font-style:italic}
)";

/// Single-quotes a word for /bin/sh.
std::string shell_quote(const std::string& s);

/// A gnuplot single-quoted string literal ('' stands for a quote inside it).
std::string gp_string(const std::string& s);

/// `&`, `<`, `>`, `"` escaped for HTML text and attribute values.
std::string html_escape(const std::string& s);

/// Runs gnuplot on `body` after `set terminal svg size width,height` and `set output`; the script
/// goes through a file, the pipe carries one `load` line. Returns the `<svg ...>...</svg>` element
/// with every id it defines prefixed by `id_prefix` (and every reference to them), so many plots
/// inline in one page keep unique ids; nullopt with `error` set on failure.
std::optional<std::string> run_gnuplot(const std::string& gnuplot, const std::string& body,
                                       int width, int height, const std::string& id_prefix,
                                       std::string& error);

/// One figure of run_gnuplot_batch(): its script body, size and id prefix, as run_gnuplot()
/// takes them; `svg` or `error` is filled in.
struct GnuplotFigure {
  std::string body;
  int width = 0;
  int height = 0;
  std::string id_prefix;
  std::optional<std::string> svg;
  std::string error;
};

/// run_gnuplot() for many figures with few gnuplot processes: the figures are split into at most
/// `processes` runs of consecutive figures, run at the same time, each drawing its figures in
/// turn with `reset session` between them (each figure starts from gnuplot's defaults, as in a
/// process of its own). A run that fails (a script error stops gnuplot) is drawn again figure
/// by figure with run_gnuplot(), so a bad figure gets its own error and the others their SVG.
void run_gnuplot_batch(const std::string& gnuplot, std::vector<GnuplotFigure>& figures,
                       int processes);

/// gnuplot's SVG without what does not draw: the indentation at line starts and the empty
/// groups (`<g ...>` and `</g>` with only white space between), which gnuplot writes for every
/// tic and style change. The drawing is the same.
std::string compact_svg(const std::string& svg);

/// Replaces the attributes of every `<g>` whose attributes are all presentation attributes
/// (fill, color, stroke, stroke-width, stroke-linecap, stroke-linejoin, stroke-dasharray,
/// opacity, font-family, font-size, text-anchor) and at most a `transform` (kept) by
/// `class="gK"`, one class per distinct attribute set, and returns the CSS rules of those
/// classes: gnuplot repeats a few such sets thousands of times in a page. A rule on the group
/// styles it as its attributes did (children inherit it; their own attributes win).
std::string classify_svg_groups(std::string& page);

/// Prefixes every `id="X"` in an SVG with `prefix` and rewrites `href="#X"`, `xlink:href="#X"`
/// and `url(#X)` accordingly.
std::string prefix_svg_ids(const std::string& svg, const std::string& prefix);

}  // namespace lincov_mc::validation::internal
