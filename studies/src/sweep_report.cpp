// report.html of a sweep: the figures by gnuplot (sweep_output.hpp).

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>
#include <sstream>

#include "lincov_mc/studies/sweep_output.hpp"
#include "lincov_mc/validation/gnuplot.hpp"

namespace lincov_mc::studies {

namespace {

using validation::internal::gp_string;
using validation::internal::html_escape;

constexpr int kWidth = 900;
constexpr int kHeight = 480;

std::string gp_number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : "NaN"; }

std::string axis_label(const SweepAxis& a) { return a.key; }

std::string unit_suffix(const std::string& unit) { return unit.empty() ? "" : " [" + unit + "]"; }

bool any_finite_requirement(const SweepResult& s) {
  return std::any_of(s.points.begin(), s.points.end(), [](const SweepPointResult& p) {
    return std::isfinite(p.requirement_sigma3_m);
  });
}

/// Whether column `c` has a value at some point (a plot of none is not drawn).
bool defined(const SweepResult& s, std::size_t c) {
  return std::any_of(s.points.begin(), s.points.end(),
                     [&](const SweepPointResult& p) { return std::isfinite(p.outputs[c]); });
}

/// The groups of the columns, in first-appearance order.
std::vector<std::string> groups(const SweepResult& s) {
  std::vector<std::string> out;
  for (const SweepColumn& c : s.columns) {
    if (std::find(out.begin(), out.end(), c.group) == out.end()) out.push_back(c.group);
  }
  return out;
}

/// 1-D: the group's columns against the value; the requirement per point where it applies;
/// for plan sweeps the selected option at each point of the "selected" plot.
std::string line_plot_script(const SweepResult& s, const std::string& group) {
  const SweepAxis& axis = s.request.axes.front();
  std::vector<std::size_t> cols;  // the group's columns with a value at some point
  for (std::size_t c = 0; c < s.columns.size(); ++c) {
    if (s.columns[c].group == group && defined(s, c)) cols.push_back(c);
  }
  if (cols.empty()) return "";
  const SweepColumn& first = s.columns[cols.front()];
  const bool requirement = std::any_of(cols.begin(), cols.end(),
                                       [&](std::size_t c) { return s.columns[c].requirement; }) &&
                           any_finite_requirement(s);
  std::ostringstream data;
  for (const SweepPointResult& p : s.points) {
    data << gp_number(p.values[0]);
    for (std::size_t c : cols) data << " " << gp_number(p.outputs[c]);
    data << " " << gp_number(p.requirement_sigma3_m) << "\n";
  }
  std::ostringstream gp;
  gp << "$d << EOD\n" << data.str() << "EOD\n";
  gp << "set xlabel " << gp_string(axis_label(axis)) << "\nset ylabel "
     << gp_string("3σ" + unit_suffix(first.unit)) << "\nset title " << gp_string(first.title)
     << "\nset key below\nset grid\nset format x '%g'\nset format y '%g'\n";
  if (axis.spacing == Spacing::kLog) gp << "set logscale x\n";
  if (s.request.engine == SweepEngine::kPlan && group == "selected") {
    for (const SweepPointResult& p : s.points) {
      const double y = p.outputs[cols.front()];
      gp << "set label " << gp_string(p.selected.value_or("none meets")) << " at first "
         << gp_number(p.values[0]) << ","
         << (std::isfinite(y) ? "first " + gp_number(y) : std::string("graph 0.05"))
         << " offset 0,1 center font ',9'\n";
    }
  }
  gp << "plot ";
  for (std::size_t k = 0; k < cols.size(); ++k) {
    gp << (k ? ", " : "") << "$d using 1:" << k + 2 << " with linespoints lw 2 pt 7 title "
       << gp_string(s.columns[cols[k]].label);
  }
  if (requirement) {
    gp << ", $d using 1:" << cols.size() + 2
       << " with lines dt 2 lw 2 lc 'black' title 'requirement (3σ per axis)'";
  }
  gp << "\n";
  return gp.str();
}

/// The contour f = 0 on the grid of f(i, j) (marching squares, linear along the cell edges), as
/// gnuplot data blocks of two points each, in index coordinates.
std::string zero_contour(const std::vector<std::vector<double>>& f) {
  std::ostringstream out;
  const std::size_t n0 = f.size(), n1 = f.front().size();
  for (std::size_t i = 0; i + 1 < n0; ++i) {
    for (std::size_t j = 0; j + 1 < n1; ++j) {
      // Corners counter-clockwise and the edge between each and the next.
      const double x[4] = {double(i), double(i + 1), double(i + 1), double(i)};
      const double y[4] = {double(j), double(j), double(j + 1), double(j + 1)};
      const double v[4] = {f[i][j], f[i + 1][j], f[i + 1][j + 1], f[i][j + 1]};
      std::vector<std::pair<double, double>> cross;
      for (int e = 0; e < 4; ++e) {
        const int k = (e + 1) % 4;
        if (!std::isfinite(v[e]) || !std::isfinite(v[k])) continue;
        if ((v[e] < 0.0) == (v[k] < 0.0)) continue;
        const double t = v[e] / (v[e] - v[k]);
        cross.emplace_back(x[e] + t * (x[k] - x[e]), y[e] + t * (y[k] - y[e]));
      }
      for (std::size_t c = 0; c + 1 < cross.size(); c += 2) {
        out << cross[c].first << " " << cross[c].second << "\n"
            << cross[c + 1].first << " " << cross[c + 1].second << "\n\n";
      }
    }
  }
  return out.str();
}

/// Tics of an axis in index space, labelled by the values (at most about ten labels).
std::string index_tics(const char* axis, const SweepAxis& a) {
  const std::size_t n = a.values.size();
  const std::size_t every = std::max<std::size_t>(1, (n + 9) / 10);
  std::string tics = fmt::format("set {}tics (", axis);
  for (std::size_t i = 0; i < n; i += every) {
    tics += fmt::format("{}{} {}", i ? ", " : "", gp_string(fmt::format("{:g}", a.values[i])), i);
  }
  return tics + ")\n";
}

/// 2-D: a heat map of one column over the grid (first axis on x), with the contour where the
/// column equals the point's requirement, and the selected option in each cell (plan sweeps).
std::string heat_map_script(const SweepResult& s, std::size_t col, bool& has_contour) {
  const SweepAxis& ax = s.request.axes[0];
  const SweepAxis& ay = s.request.axes[1];
  const SweepColumn& c = s.columns[col];
  const std::size_t n0 = ax.values.size(), n1 = ay.values.size();
  std::ostringstream data;
  std::vector<std::vector<double>> margin(n0, std::vector<double>(n1));
  for (const SweepPointResult& p : s.points) {
    data << p.index[0] << " " << p.index[1] << " " << gp_number(p.outputs[col]) << "\n";
    margin[p.index[0]][p.index[1]] = p.outputs[col] / p.requirement_sigma3_m - 1.0;
  }
  const std::string contour = c.requirement ? zero_contour(margin) : "";
  has_contour = !contour.empty();
  std::ostringstream gp;
  gp << "$d << EOD\n" << data.str() << "EOD\n";
  if (has_contour) gp << "$c << EOD\n" << contour << "EOD\n";
  gp << "set title " << gp_string(c.title + ": " + c.label + unit_suffix(c.unit)) << "\n";
  gp << "set xlabel " << gp_string(axis_label(ax)) << "\nset ylabel " << gp_string(axis_label(ay))
     << "\n";
  gp << index_tics("x", ax) << index_tics("y", ay);
  gp << fmt::format("set xrange [-0.5:{}]\nset yrange [-0.5:{}]\n", n0 - 0.5, n1 - 0.5);
  gp << "set palette rgbformulae 33,13,10\nset cblabel " << gp_string(c.label + unit_suffix(c.unit))
     << "\nset key below\n";
  if (s.request.engine == SweepEngine::kPlan) {
    for (const SweepPointResult& p : s.points) {
      gp << "set label " << gp_string(p.selected.value_or("none meets")) << " at " << p.index[0]
         << "," << p.index[1] << " center front font ',9'\n";
    }
  }
  // One filled box per cell (vector, crisp at any zoom; an undefined cell stays blank).
  gp << "plot $d using 1:2:(0.5):(0.5):3 with boxxyerror fs solid 1.0 noborder fc palette notitle";
  if (has_contour)
    gp << ", $c using 1:2 with lines lw 3 lc 'black' title 'requirement (3σ per axis)'";
  gp << "\n";
  return gp.str();
}

/// An HTML id from a column name: white space (which an id may not hold) becomes '_'.
std::string html_id(const std::string& name) {
  std::string id = name;
  for (char& c : id) {
    if (std::isspace(static_cast<unsigned char>(c))) c = '_';
  }
  return id;
}

std::string point_table(const SweepResult& s) {
  std::ostringstream h;
  h << "<table id=\"points\"><tr><th>point</th>";
  for (const SweepAxis& a : s.request.axes) h << "<th>" << html_escape(a.key) << "</th>";
  if (s.request.engine == SweepEngine::kPlan) h << "<th>selected</th>";
  for (const SweepColumn& c : s.columns) {
    h << "<th>" << html_escape(c.name + unit_suffix(c.unit)) << "</th>";
  }
  h << "</tr>\n";
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const SweepPointResult& p = s.points[i];
    h << "<tr><td><a href=\"" << html_escape(point_dir(i).generic_string()) << "\">" << i
      << "</a></td>";
    for (double v : p.values) h << "<td>" << fmt::format("{:g}", v) << "</td>";
    if (s.request.engine == SweepEngine::kPlan) {
      h << "<td class=\"l\">" << html_escape(p.selected.value_or("none meets")) << "</td>";
    }
    for (double v : p.outputs) {
      h << "<td>" << (std::isfinite(v) ? fmt::format("{:.4g}", v) : "–") << "</td>";
    }
    h << "</tr>\n";
  }
  h << "</table>\n";
  return h.str();
}

}  // namespace

std::string sweep_html(const SweepResult& s, const std::string& gnuplot) {
  const bool two_d = s.request.axes.size() == 2;
  std::vector<validation::internal::GnuplotFigure> figures;
  std::vector<std::string> ids, captions;
  if (two_d) {
    for (std::size_t c = 0; c < s.columns.size(); ++c) {
      bool contour = false;
      const std::string body = defined(s, c) ? heat_map_script(s, c, contour) : "";
      figures.push_back({body, kWidth, kHeight + 80, fmt::format("heat{}-", c), std::nullopt, ""});
      ids.push_back("heat-" + html_id(s.columns[c].name));
      captions.push_back(
          s.columns[c].name +
          (contour
               ? "; black: where it equals the requirement (interpolated between the cell centres)"
               : "") +
          (s.request.engine == SweepEngine::kPlan ? "; each cell names the selected option" : ""));
    }
  } else {
    for (const std::string& g : groups(s)) {
      figures.push_back(
          {line_plot_script(s, g), kWidth, kHeight, "line-" + html_id(g) + "-", std::nullopt, ""});
      ids.push_back("line-" + html_id(g));
      captions.push_back("against " + s.request.axes.front().key);
    }
  }
  // Only the figures with something to draw go to gnuplot.
  std::vector<validation::internal::GnuplotFigure> drawn;
  for (const auto& f : figures) {
    if (!f.body.empty()) drawn.push_back(f);
  }
  validation::internal::run_gnuplot_batch(gnuplot, drawn, 2);
  for (std::size_t f = 0, d = 0; f < figures.size(); ++f) {
    if (figures[f].body.empty()) {
      figures[f].error = "no point has a value (e.g. no option meets the requirement anywhere)";
    } else {
      figures[f] = drawn[d++];
    }
  }

  const std::string title = "Sweep — " + s.scenario;
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>"
    << html_escape(title) << "</title><style>" << validation::internal::kFigurePageCss
    << "</style></head><body>\n";
  h << "<h1>" << html_escape(title) << "</h1>\n<p>" << html_escape(engine_name(s.request.engine))
    << " at " << s.points.size() << " points; " << s.threads << " threads, "
    << fmt::format("{:.2f}", s.timing_s) << " s. Definitions: sweep.json, docs/sweeps.md.</p>\n";
  h << "<table id=\"axes\"><tr><th class=\"l\">key</th><th "
       "class=\"l\">values</th><th>spacing</th></tr>\n";
  for (const SweepAxis& a : s.request.axes) {
    std::string values;
    for (double v : a.values) values += (values.empty() ? "" : ", ") + fmt::format("{:g}", v);
    h << "<tr><td class=\"l\">" << html_escape(a.key) << "</td><td class=\"l\">"
      << html_escape(values) << "</td><td>" << spacing_name(a.spacing) << "</td></tr>\n";
  }
  h << "</table>\n<h2>" << (two_d ? "Heat maps" : "Outputs against the value") << "</h2>\n";
  for (std::size_t f = 0; f < figures.size(); ++f) {
    h << "<figure class=\"plot\" id=\"" << html_escape(ids[f]) << "\">";
    if (figures[f].svg) {
      h << validation::internal::compact_svg(*figures[f].svg);
    } else {
      h << "<p class=\"noplot\">No plot: " << html_escape(figures[f].error) << "</p>";
    }
    h << "<figcaption>" << html_escape(captions[f]) << "</figcaption></figure>\n";
  }
  h << "<h2>Points</h2>\n" << point_table(s);
  h << "</body></html>\n";
  return h.str();
}

}  // namespace lincov_mc::studies
