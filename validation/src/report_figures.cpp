#include "report_figures.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

#include "gnuplot.hpp"
#include "lincov_mc/lincov/predicted_ratio.hpp"

namespace lincov_mc::validation::internal {
namespace {

// Colours: LinCov blue, Monte Carlo red, samples translucent grey ('#AARRGGBB', AA the
// transparency), the χ² band light grey.
constexpr const char* kLinCovColour = "#1f4e9c";
constexpr const char* kMcColour = "#c0392b";
constexpr const char* kSampleColour = "#a0707070";
constexpr const char* kScatterColour = "#60606060";
constexpr const char* kBandColour = "#dcdcdc";
constexpr const char* kOptionColours[] = {"#1f4e9c", "#c0392b", "#2e7d32", "#8e44ad",
                                          "#e67e22", "#16a085", "#7f8c8d"};
/// P(d² ≤ 9) for a 2-D Gaussian: the share of samples inside its 3σ ellipse, 1 − e^(−9/2).
const double kInside3SigmaEllipse2d = 1.0 - std::exp(-4.5);

/// The sample's value of what `matrix` (D_true, D_nav or P_true) is the covariance of.
const Eigen::VectorXd& sample_value(const montecarlo::GridSample& g, core::Statistic matrix) {
  if (matrix == core::Statistic::kDTrue) return g.report_dx;
  if (matrix == core::Statistic::kDNav) return g.report_dx_hat;
  return g.report_de;
}

const Eigen::VectorXd& sample_value(const montecarlo::KeyTimeSample& k, core::Statistic matrix) {
  if (matrix == core::Statistic::kDTrue) return k.report_dx;
  if (matrix == core::Statistic::kDNav) return k.report_dx_hat;
  return k.report_de;
}

/// "D_true", ... as a std::string (figure ids and titles).
std::string name_of(core::Statistic matrix) { return std::string(to_string(matrix)); }

/// "true dispersion δx = x ⊖ x̄", ...
std::string meaning_of(core::Statistic matrix) { return std::string(core::description(matrix)); }

double sigma3(const Eigen::MatrixXd& m, int i) {
  const double v = m(i, i);
  return v > 0.0 ? 3.0 * std::sqrt(v) : 0.0;
}

bool square_of(const Eigen::MatrixXd& m, int n) { return m.rows() == n && m.cols() == n; }

/// `set arrow`/`set label` lines marking every maneuver time on a time axis.
std::string maneuver_markers(const ReportContext& ctx) {
  std::ostringstream s;
  for (const auto& m : ctx.lincov.maneuvers) {
    s << "set arrow from " << m.t_s << ", graph 0 to " << m.t_s
      << ", graph 1 nohead lc rgb '#999999' dt 3 lw 1 back\n"
      << "set label " << gp_string(m.name) << " at " << m.t_s
      << ", graph 0.02 rotate by 90 left offset -0.6,0 font ',7' tc rgb '#777777' back\n";
  }
  return s.str();
}

std::string unit_suffix(const std::string& unit) { return unit.empty() ? "" : " [" + unit + "]"; }

/// 3σ ellipse points (closed) of the 2×2 covariance `cov` about `centre`: centre + 3 V Λ^½ u(φ).
std::string ellipse_points(const Eigen::Matrix2d& cov, const Eigen::Vector2d& centre) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Matrix2d a =
      eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  std::ostringstream s;
  s.precision(8);
  constexpr int kPoints = 120;
  for (int i = 0; i <= kPoints; ++i) {
    const double phi = 2.0 * std::numbers::pi * i / kPoints;
    const Eigen::Vector2d p = centre + 3.0 * a * Eigen::Vector2d(std::cos(phi), std::sin(phi));
    s << p.x() << ' ' << p.y() << '\n';
  }
  return s.str();
}

Eigen::Matrix2d plane_of(const Eigen::MatrixXd& m, int a, int b) {
  Eigen::Matrix2d p;
  p << m(a, a), m(a, b), m(b, a), m(b, b);
  return p;
}

struct Plane {
  int a;
  int b;
};
/// The paper's Figs. 4–5 planes: downrange–altitude and downrange–crosstrack (LVLH x, z, y).
constexpr Plane kPlanes[] = {{0, 2}, {0, 1}};

std::vector<const core::StateBlock*> vector3_blocks(const ComparisonSetup& setup) {
  std::vector<const core::StateBlock*> out;
  for (const auto& b : setup.report_layout.blocks()) {
    if (b.error_size == 3) out.push_back(&b);
  }
  return out;
}

/// Index of the Monte Carlo key time / maneuver matching LinCov's `i` by name (same index
/// first); -1 if none.
template <typename List>
int match_by_name(const List& list, std::size_t i, const std::string& name) {
  if (i < list.size() && list[i].name == name) return static_cast<int>(i);
  for (std::size_t k = 0; k < list.size(); ++k) {
    if (list[k].name == name) return static_cast<int>(k);
  }
  return -1;
}

/// A legend entry for a caption: a swatch styled by the page's CSS class `cls`, then the text.
std::string legend(const char* cls, const std::string& text) {
  return std::string("<span class=\"sw ") + cls + "\"></span>" + text;
}

int sample_count_shown(const ReportContext& ctx, int limit) {
  if (ctx.samples == nullptr) return 0;
  return static_cast<int>(std::min<std::size_t>(ctx.samples->size(), std::max(0, limit)));
}

/// The sample trajectories shown: the leading records that kept their grid values (the Monte
/// Carlo keeps them for its first samples only), at most `limit`.
int trajectory_count_shown(const ReportContext& ctx, int limit) {
  const int most = sample_count_shown(ctx, limit);
  int shown = 0;
  while (shown < most && !(*ctx.samples)[static_cast<std::size_t>(shown)].grid.empty()) ++shown;
  return shown;
}

/// `set xtics` with a round step giving about five tics over the output grid.
std::string time_tics(const ReportContext& ctx) {
  const double span = ctx.lincov.grid.back().t_s - ctx.lincov.grid.front().t_s;
  if (!(span > 0.0)) return "";
  const double raw = span / 5.0;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double f : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    if (f * mag >= raw) {
      step = f * mag;
      break;
    }
  }
  std::ostringstream s;
  s << "set xtics " << step << "\nset mxtics 2\n";
  return s.str();
}

// --- time histories ---------------------------------------------------------------------------

std::string history_script(const ReportContext& ctx, const core::StateBlock& b,
                           const BlockAxes& axes, core::Statistic matrix) {
  const int n = ctx.setup.report_layout.error_size();
  const bool with_mc = !ctx.lincov_only;
  const Interval band =
      with_mc ? sigma_ratio_interval(ctx.comparison.samples, 0.9973) : Interval{1.0, 1.0};
  const bool p_hat = matrix == core::Statistic::kPHat;
  std::ostringstream s;
  s.precision(10);
  s << "$lin << EOD\n";
  for (const auto& g : ctx.lincov.grid) {
    const Eigen::MatrixXd* m = &core::covariance(g, matrix);
    if (!square_of(*m, n)) continue;
    s << g.t_s;
    for (int c = 0; c < b.error_size; ++c) {
      const double v = sigma3(*m, b.error_offset + c);
      s << ' ' << v << ' ' << v * band.lo << ' ' << v * band.hi;
    }
    s << '\n';
  }
  // The P̂ panels set P̂ against P_true: the Monte Carlo's, or LinCov's own when alone.
  s << "EOD\n$mc << EOD\n";
  for (const auto& g : with_mc ? ctx.mc.grid : ctx.lincov.grid) {
    const Eigen::MatrixXd* m = &core::covariance(g, matrix);
    if (!square_of(*m, n)) continue;
    s << g.t_s;
    for (int c = 0; c < b.error_size; ++c) {
      s << ' ' << sigma3(*m, b.error_offset + c);
      if (p_hat) {
        s << ' '
          << (square_of(g.report_P_true, n) ? sigma3(g.report_P_true, b.error_offset + c) : 0.0);
      }
    }
    s << '\n';
  }
  s << "EOD\n";
  const int shown = p_hat ? 0 : trajectory_count_shown(ctx, ctx.options.trajectory_samples);
  if (shown > 0) {
    s << "$smp << EOD\n";
    for (int k = 0; k < shown; ++k) {
      const auto& rec = (*ctx.samples)[k];
      for (std::size_t g = 0; g < rec.grid.size(); ++g) {
        const Eigen::VectorXd& v = sample_value(rec.grid[g], matrix);
        s << ctx.mc.grid[g].t_s;
        for (int c = 0; c < b.error_size; ++c) s << ' ' << v(b.error_offset + c);
        s << '\n';
      }
      s << '\n';
    }
    s << "EOD\n";
  }
  s << "set multiplot layout 1," << b.error_size << " title "
    << gp_string(name_of(matrix) + " — " + b.name + ", " + axes.quantity + ": " +
                 meaning_of(matrix))
    << "\nset xlabel 't [s]'\nset grid\nunset key\n"
    << time_tics(ctx) << maneuver_markers(ctx);
  for (int c = 0; c < b.error_size; ++c) {
    s << "set title " << gp_string(axes.components[c] + unit_suffix(axes.unit)) << "\n"
      << "set ylabel "
      << gp_string((p_hat       ? "3σ"
                    : shown > 0 ? "±3σ and samples"
                                : "±3σ") +
                   unit_suffix(axes.unit))
      << "\n";
    if (p_hat) {
      s << "plot $lin using 1:" << 2 + 3 * c << " with lines lw 2 lc rgb '" << kLinCovColour
        << "' title 'LinCov P̂ 3σ', $mc using 1:" << 2 + 2 * c << " with lines lw 1.5 dt 2 lc rgb '"
        << kMcColour << "' title 'MC mean P̂ 3σ', $mc using 1:" << 3 + 2 * c
        << " with points pt 7 ps 0.3 lc rgb '#2e7d32' title 'MC P_true 3σ (actual error)'\n";
      continue;
    }
    const int col = 2 + 3 * c;
    if (!with_mc) {
      s << "plot $lin using 1:" << col << " with lines lw 2 lc rgb '" << kLinCovColour
        << "' title 'LinCov ±3σ', $lin using 1:(-column(" << col << ")) with lines lw 2 lc rgb '"
        << kLinCovColour << "' notitle\n";
      continue;
    }
    s << "plot $lin using 1:" << col + 1 << ":" << col + 2 << " with filledcurves fc rgb '"
      << kBandColour
      << "' fs solid 1.0 noborder title 'MC 3σ band (99.73 %)', $lin using 1:(-column(" << col + 1
      << ")):(-column(" << col + 2 << ")) with filledcurves fc rgb '" << kBandColour
      << "' fs solid 1.0 noborder notitle, ";
    if (shown > 0) {
      s << "$smp using 1:" << 2 + c << " with lines lw 0.6 lc rgb '" << kSampleColour
        << "' title 'samples (first " << shown << ")', ";
    }
    s << "$lin using 1:" << col << " with lines lw 2 lc rgb '" << kLinCovColour
      << "' title 'LinCov ±3σ', $lin using 1:(-column(" << col << ")) with lines lw 2 lc rgb '"
      << kLinCovColour << "' notitle, $mc using 1:" << 2 + c << " with lines lw 1.5 dt 2 lc rgb '"
      << kMcColour << "' title 'MC ±3σ', $mc using 1:(-column(" << 2 + c
      << ")) with lines lw 1.5 dt 2 lc rgb '" << kMcColour << "' notitle\n";
  }
  s << "unset multiplot\n";
  return s.str();
}

// --- ellipses ---------------------------------------------------------------------------------

std::string ellipse_script(const ReportContext& ctx, core::Statistic matrix, std::size_t ki,
                           int mi) {
  const auto& lin = ctx.lincov.key_times[ki];
  // LinCov alone (mi < 0): its own statistics stand in for the Monte Carlo's and are not drawn.
  const auto& mc = mi >= 0 ? ctx.mc.key_times[mi] : lin;
  const Eigen::MatrixXd& lc = core::covariance(lin.stats, matrix, core::Space::kReport);
  const Eigen::MatrixXd& mcv = core::covariance(mc.stats, matrix, core::Space::kReport);
  const Eigen::VectorXd* mean = core::mean(mc.stats, matrix, core::Space::kReport);
  const int n = ctx.setup.report_layout.error_size();
  const auto blocks = vector3_blocks(ctx.setup);
  const int shown = sample_count_shown(ctx, ctx.options.scatter_samples);
  std::ostringstream s;
  s.precision(8);
  s << "set multiplot layout 1," << 2 * blocks.size() << " title "
    << gp_string(name_of(matrix) + " at " + lin.name + " (t = " + fmt(lin.t_s, "%.6g") +
                 " s): " + meaning_of(matrix))
    << "\nset grid\nunset key\nset offsets graph 0.04, graph 0.04, graph 0.04, graph 0.04\n";
  int panel = 0;
  for (const core::StateBlock* b : blocks) {
    const BlockAxes axes = axes_of(ctx, *b);
    for (const Plane& pl : kPlanes) {
      const int ia = b->error_offset + pl.a;
      const int ib = b->error_offset + pl.b;
      const bool ok = square_of(lc, n) && square_of(mcv, n);
      if (!ok) continue;
      const Eigen::Matrix2d sl = plane_of(lc, ia, ib);
      const Eigen::Matrix2d sm = plane_of(mcv, ia, ib);
      const Eigen::Vector2d centre = mean != nullptr && mean->size() == n
                                         ? Eigen::Vector2d((*mean)(ia), (*mean)(ib))
                                         : Eigen::Vector2d::Zero();
      s << "$eL" << panel << " << EOD\n"
        << ellipse_points(sl, Eigen::Vector2d::Zero()) << "EOD\n$eM" << panel << " << EOD\n"
        << ellipse_points(sm, centre) << "EOD\n";
      // Share of the scatter inside the LinCov 3σ ellipse, d² = δᵀ Σ⁻¹ δ ≤ 9.
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(sl);
      const bool pd =
          eig.eigenvalues().minCoeff() > 1e-12 * std::max(1e-300, eig.eigenvalues().maxCoeff());
      int inside = 0;
      if (shown > 0) {
        s << "$sc" << panel << " << EOD\n";
        const Eigen::Matrix2d inv = pd ? Eigen::Matrix2d(sl.inverse()) : Eigen::Matrix2d::Zero();
        for (int k = 0; k < shown; ++k) {
          const Eigen::VectorXd& v = sample_value((*ctx.samples)[k].key_times[mi], matrix);
          const Eigen::Vector2d d(v(ia), v(ib));
          s << d.x() << ' ' << d.y() << '\n';
          inside += d.dot(inv * d) <= 9.0 ? 1 : 0;
        }
        s << "EOD\n";
      }
      std::string title = b->name + ": " + axes.components[pl.a] + "–" + axes.components[pl.b];
      if (shown > 0 && pd) {
        title += "\\ninside LinCov 3σ: " + fmt(100.0 * inside / shown, "%.1f") + " % of " +
                 std::to_string(shown) + " (expect " + fmt(100.0 * kInside3SigmaEllipse2d, "%.1f") +
                 " %)";
      }
      // gnuplot expands \n only in double-quoted strings.
      std::string quoted = "\"";
      for (char ch : title) {
        if (ch == '"') quoted += '\\';
        quoted += ch;
      }
      quoted += "\"";
      s << "set title " << quoted << "\n"
        << "set xlabel " << gp_string(axes.components[pl.a] + unit_suffix(axes.unit)) << "\n"
        << "set ylabel " << gp_string(axes.components[pl.b] + unit_suffix(axes.unit)) << "\n"
        << "plot ";
      if (shown > 0) {
        s << "$sc" << panel << " with points pt 7 ps 0.25 lc rgb '" << kScatterColour
          << "' title 'MC samples', ";
      }
      s << "$eL" << panel << " with lines lw 2 lc rgb '" << kLinCovColour << "' title 'LinCov 3σ'";
      if (mi >= 0) {
        s << ", $eM" << panel << " with lines lw 1.5 dt 2 lc rgb '" << kMcColour
          << "' title 'MC 3σ (about its mean)'";
      }
      s << "\n";
      ++panel;
    }
  }
  s << "unset multiplot\n";
  return s.str();
}

// --- Δv -----------------------------------------------------------------------------------------

std::string dv_label(const ComparisonSetup& setup, int c) {
  return c < static_cast<int>(setup.dv_labels.size()) ? setup.dv_labels[c]
                                                      : "component " + std::to_string(c);
}

std::string dv_script(const ReportContext& ctx, std::size_t li, int mi) {
  const auto& lin = ctx.lincov.maneuvers[li];
  const auto& mc = ctx.mc.maneuvers[mi];
  const int p = static_cast<int>(lin.dv_applied_cov.rows());
  const int shown =
      sample_count_shown(ctx, static_cast<int>(ctx.samples ? ctx.samples->size() : 0));
  std::ostringstream s;
  s.precision(10);
  s << "set multiplot layout 1," << p << " title "
    << gp_string("applied Δv at " + lin.name + " (t = " + fmt(lin.t_s, "%.6g") +
                 " s): dispersion from the reference Δv")
    << "\nset grid\nunset key\nset style fill solid 0.6 border lc rgb '#7f9fbf'\n";
  for (int c = 0; c < p; ++c) {
    const double sl = std::sqrt(std::max(0.0, lin.dv_applied_cov(c, c)));
    const double sm =
        square_of(mc.dv_applied_cov, p) ? std::sqrt(std::max(0.0, mc.dv_applied_cov(c, c))) : 0.0;
    const double mean = mc.dv_applied_mean.size() == p ? mc.dv_applied_mean(c) : 0.0;
    double lo = -4.0 * std::max(sl, sm) + std::min(0.0, mean);
    double hi = 4.0 * std::max(sl, sm) + std::max(0.0, mean);
    if (shown > 0) {
      std::vector<double> v(shown);
      for (int k = 0; k < shown; ++k) v[k] = (*ctx.samples)[k].maneuvers[mi].dv_applied(c);
      const auto [mn, mx] = std::minmax_element(v.begin(), v.end());
      double a = *mn;
      double z = *mx;
      if (!(z > a)) {
        a -= 0.5 * std::max(1e-12, std::abs(a));
        z += 0.5 * std::max(1e-12, std::abs(z));
      }
      lo = std::min(lo, a);
      hi = std::max(hi, z);
      // Rice rule for the bin count, bounded.
      const int bins = std::clamp(static_cast<int>(std::ceil(2.0 * std::cbrt(shown))), 10, 60);
      const double w = (z - a) / bins;
      std::vector<int> count(bins, 0);
      for (double x : v) count[std::min(bins - 1, static_cast<int>((x - a) / w))] += 1;
      s << "$h" << c << " << EOD\n";
      for (int i = 0; i < bins; ++i) {
        s << a + (i + 0.5) * w << ' ' << count[i] / (shown * w) << ' ' << w << '\n';
      }
      s << "EOD\n";
    }
    if (!(hi > lo)) {
      lo = -1.0;
      hi = 1.0;
    }
    s << "$pdf" << c << " << EOD\n";
    if (sl > 0.0) {
      constexpr int kPoints = 200;
      for (int i = 0; i <= kPoints; ++i) {
        const double x = lo + (hi - lo) * i / kPoints;
        s << x << ' '
          << std::exp(-0.5 * x * x / (sl * sl)) / (sl * std::sqrt(2.0 * std::numbers::pi)) << '\n';
      }
    }
    s << "EOD\nunset arrow\n";
    for (double x : {-3.0 * sl, 3.0 * sl}) {
      s << "set arrow from " << x << ", graph 0 to " << x << ", graph 1 nohead lw 2 lc rgb '"
        << kLinCovColour << "' front\n";
    }
    for (double x : {mean - 3.0 * sm, mean + 3.0 * sm}) {
      s << "set arrow from " << x << ", graph 0 to " << x << ", graph 1 nohead lw 1.5 dt 2 lc rgb '"
        << kMcColour << "' front\n";
    }
    s << "set xrange [" << lo << ":" << hi << "]\nset yrange [0:*]\n"
      << "set title "
      << gp_string(dv_label(ctx.setup, c) + ": 3σ LinCov " + fmt(3.0 * sl) + ", MC " +
                   fmt(3.0 * sm) + " m/s")
      << "\nset xlabel " << gp_string(dv_label(ctx.setup, c) + " Δv dispersion [m/s]")
      << "\nset ylabel 'probability density [s/m]'\nplot ";
    if (shown > 0) {
      s << "$h" << c << " using 1:2:3 with boxes fc rgb '#b7cbe0' title 'MC histogram (" << shown
        << " samples)', ";
    }
    if (sl > 0.0) {
      s << "$pdf" << c << " with lines lw 1.5 lc rgb '" << kLinCovColour
        << "' title 'LinCov Gaussian', ";
    }
    s << "NaN with lines lw 2 lc rgb '" << kLinCovColour << "' title 'LinCov ±3σ', NaN with lines "
      << "lw 1.5 dt 2 lc rgb '" << kMcColour << "' title 'MC mean ± 3σ'\n";
  }
  s << "unset multiplot\n";
  return s.str();
}

// --- plan -------------------------------------------------------------------------------------

std::string plan_script(const PlanSection& plan) {
  std::ostringstream s;
  s.precision(8);
  s << "set multiplot layout 1,2 title 'arrival position dispersion of each option (LinCov 3σ)'\n"
    << "set grid\nset key top left opaque font ',8' samplen 2\n"
    << "set offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n";
  const double r = plan.requirement_3sigma_m;
  if (std::isfinite(r)) {
    // The requirement box as data, so the autoscaled axes always hold it.
    s << "$box << EOD\n"
      << -r << ' ' << -r << '\n'
      << r << ' ' << -r << '\n'
      << r << ' ' << r << '\n'
      << -r << ' ' << r << '\n'
      << -r << ' ' << -r << "\nEOD\n";
  }
  for (const Plane& pl : kPlanes) {
    s << "set title " << gp_string(plan.axes.components[pl.a] + "–" + plan.axes.components[pl.b])
      << "\nset xlabel " << gp_string(plan.axes.components[pl.a] + unit_suffix(plan.axes.unit))
      << "\nset ylabel " << gp_string(plan.axes.components[pl.b] + unit_suffix(plan.axes.unit))
      << "\n";
    std::ostringstream cmd;
    for (std::size_t o = 0; o < plan.options.size(); ++o) {
      const PlanOption& opt = plan.options[o];
      const std::string name = "$o" + std::to_string(pl.b) + "_" + std::to_string(o);
      s << name << " << EOD\n"
        << ellipse_points(plane_of(Eigen::MatrixXd(opt.arrival_cov_m2), pl.a, pl.b),
                          Eigen::Vector2d::Zero())
        << "EOD\n";
      cmd << (o == 0 ? "plot " : ", ") << name << " with lines lw "
          << (opt.name == plan.chosen ? 3 : 1.5) << " lc rgb '"
          << kOptionColours[o % std::size(kOptionColours)] << "' title "
          << gp_string(opt.name + (opt.name == plan.chosen ? " (chosen)" : ""));
    }
    if (std::isfinite(r)) {
      cmd << (plan.options.empty() ? "plot " : ", ")
          << "$box with lines dt 3 lw 1.5 lc rgb '#000000' title "
          << gp_string("requirement ±" + fmt(r) + unit_suffix(plan.axes.unit));
    }
    if (plan.options.empty() && !std::isfinite(r)) cmd << "plot NaN notitle";
    s << cmd.str() << "\n";
  }
  s << "unset multiplot\n";
  return s.str();
}

// --- error against range ------------------------------------------------------------------------

std::string range_script(const RangePlot& p) {
  std::ostringstream s;
  s.precision(10);
  s << "set title " << gp_string(p.title) << "\nset grid\nset key top right opaque font ',8'\n"
    << "set xlabel 'range [m] (approach: left to right)'\nset ylabel " << gp_string(p.y_label)
    << "\nset xrange [*:*] reverse\nset autoscale xfix\nset offsets 0, 0, graph 0.05, graph 0.05\n";
  if (p.log_x) s << "set logscale x\n";
  if (p.log_y) s << "set logscale y\n";
  std::ostringstream cmd;
  int drawn = 0;
  for (std::size_t i = 0; i < p.series.size(); ++i) {
    const RangeSeries& r = p.series[i];
    if (r.range_m.size() != r.value.size() || r.range_m.empty()) continue;
    s << "$r" << i << " << EOD\n";
    for (std::size_t k = 0; k < r.range_m.size(); ++k)
      s << r.range_m[k] << ' ' << r.value[k] << '\n';
    s << "EOD\n";
    cmd << (drawn++ == 0 ? "plot " : ", ") << "$r" << i
        << " with linespoints lw 1.5 pt 7 ps 0.4 lc rgb '"
        << kOptionColours[i % std::size(kOptionColours)] << "' title " << gp_string(r.label);
  }
  if (drawn == 0) cmd << "plot NaN title 'no data'";
  s << cmd.str() << "\n";
  return s.str();
}

}  // namespace

std::string fmt(double x, const char* f) {
  if (std::isnan(x)) return "NaN";
  char buf[48];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

std::string id_part(const std::string& s) {
  std::string out;
  for (char c : s) {
    const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '_' || c == '-' || c == '.';
    if (keep) {
      out += c;
    } else if (c == '+') {
      out += "plus";
    } else {
      out += '_';
    }
  }
  return out;
}

BlockAxes axes_of(const ReportContext& ctx, const core::StateBlock& block) {
  const auto it = ctx.data.axes.find(block.name);
  BlockAxes a = it != ctx.data.axes.end() ? it->second : default_block_axes(block);
  for (int c = static_cast<int>(a.components.size()); c < block.error_size; ++c) {
    a.components.push_back("component " + std::to_string(c));
  }
  if (a.quantity.empty()) a.quantity = block.name;
  return a;
}

void attach_samples(ReportContext& ctx) {
  ctx.samples = nullptr;
  if (ctx.lincov_only) {
    ctx.samples_note = "LinCov alone: no Monte Carlo";
    return;
  }
  const auto* s = ctx.data.samples;
  if (s == nullptr || s->empty()) {
    ctx.samples_note =
        "no per-sample records were passed (the Monte Carlo kept none, or the run has no sample "
        "store)";
    return;
  }
  const long nr = ctx.setup.report_layout.error_size();
  for (const auto& r : *s) {
    std::string why;
    if (r.key_times.size() != ctx.mc.key_times.size()) {
      why = "key times";
    } else if (r.maneuvers.size() != ctx.mc.maneuvers.size()) {
      why = "maneuvers";
    } else if (!r.grid.empty() && r.grid.size() != ctx.mc.grid.size()) {
      why = "grid points";  // (a record may have dropped its grid values: not a trajectory)
    }
    for (const auto& k : r.key_times) {
      if (why.empty() &&
          (k.report_dx.size() != nr || k.report_dx_hat.size() != nr || k.report_de.size() != nr)) {
        why = "report vector sizes at key times";
      }
    }
    for (const auto& g : r.grid) {
      if (why.empty() &&
          (g.report_dx.size() != nr || g.report_dx_hat.size() != nr || g.report_de.size() != nr)) {
        why = "report vector sizes on the grid";
      }
    }
    for (std::size_t m = 0; m < r.maneuvers.size() && why.empty(); ++m) {
      if (r.maneuvers[m].dv_applied.size() != ctx.mc.maneuvers[m].dv_applied_cov.rows()) {
        why = "Δv sizes";
      }
    }
    if (!why.empty()) {
      ctx.samples_note = "the per-sample records do not match the Monte Carlo results (" + why +
                         " of sample " + std::to_string(r.index) + "); they are not shown";
      return;
    }
  }
  ctx.samples = s;
}

void history_section(const ReportContext& ctx, FigureSink& sink) {
  sink.html("<h2 id=\"histories\">3σ time histories</h2>\n");
  if (ctx.lincov.grid.empty() || (!ctx.lincov_only && ctx.mc.grid.empty())) {
    sink.html(std::string("<p class=\"noplot\">No time-history grid in the ") +
              (ctx.lincov.grid.empty() ? "LinCov" : "Monte Carlo") + " results.</p>\n");
    return;
  }
  const int shown = trajectory_count_shown(ctx, ctx.options.trajectory_samples);
  std::ostringstream intro;
  if (ctx.lincov_only) {
    intro << "<p>Per report block and component, on the output grid: LinCov ±3σ. P̂ panels: "
             "the filter's own P̂ against LinCov's P_true, the error it actually makes — P̂ "
             "below P_true is an overconfident filter. Dotted verticals mark the maneuvers.</p>\n";
  } else {
    intro << "<p>Per report block and component, on the output grid: LinCov ±3σ (solid blue), "
             "the Monte Carlo sample ±3σ of N = "
          << ctx.comparison.samples
          << " (red, dashed), and the grey band where a Monte Carlo 3σ of N samples falls with "
             "99.73 % probability if LinCov is right (3σ × the χ² interval "
          << fmt(sigma_ratio_interval(ctx.comparison.samples, 0.9973).lo, "%.3f") << "–"
          << fmt(sigma_ratio_interval(ctx.comparison.samples, 0.9973).hi, "%.3f") << "). ";
    if (shown > 0) {
      intro << "Faint grey lines: the first " << shown << " samples themselves. ";
    } else {
      intro << "<span class=\"note\">No sample trajectories: " << html_escape(ctx.samples_note)
            << ".</span> ";
    }
    intro
        << "A Monte Carlo curve leaving the band for a stretch is a model difference; a point out "
           "is sampling. P̂ panels: LinCov's P̂ along the reference, the samples' average P̂ and "
           "the Monte Carlo P_true — a filter whose P̂ lies below its actual error is "
           "overconfident. Dotted verticals mark the maneuvers.</p>\n";
  }
  sink.html(intro.str());
  for (const auto& b : ctx.setup.report_layout.blocks()) {
    const BlockAxes axes = axes_of(ctx, b);
    sink.html("<h3>" + html_escape(b.name) + " — " + html_escape(axes.quantity) + "</h3>\n");
    for (core::Statistic matrix : core::kCovarianceStatistics) {
      const std::string m = name_of(matrix);
      std::string caption = "<span class=\"legend\">";
      if (m == "P_hat" && ctx.lincov_only) {
        caption += legend("lin", "LinCov P̂ 3σ") + legend("mc", "LinCov P_true 3σ") +
                   legend("dot green", "(same, points)");
      } else if (m == "P_hat") {
        caption += legend("lin", "LinCov P̂ 3σ") + legend("mc", "Monte Carlo mean P̂ 3σ") +
                   legend("dot green", "Monte Carlo P_true 3σ (actual error)");
      } else if (ctx.lincov_only) {
        caption += legend("lin", "LinCov ±3σ");
      } else {
        caption += legend("band", "Monte Carlo 3σ band (99.73 %)");
        if (shown > 0) caption += legend("smp", "samples (first " + std::to_string(shown) + ")");
        caption += legend("lin", "LinCov ±3σ") + legend("mc", "Monte Carlo ±3σ");
      }
      caption += legend("marker", "maneuver") + "</span><br>" + html_escape(m) + " 3σ of " +
                 html_escape(b.name) + ": " + html_escape(meaning_of(matrix)) + ".";
      sink.figure("history-" + m + "-" + id_part(b.name), caption,
                  std::max(480, 400 * b.error_size), 330,
                  [&ctx, &b, axes, matrix] { return history_script(ctx, b, axes, matrix); });
    }
  }
}

void ellipse_section(const ReportContext& ctx, FigureSink& sink) {
  sink.html("<h2 id=\"ellipses\">Dispersion ellipses at the key times</h2>\n");
  const auto blocks = vector3_blocks(ctx.setup);
  if (blocks.empty() || ctx.lincov.key_times.empty()) {
    sink.html("<p class=\"noplot\">No report block of 3 components, or no key times.</p>\n");
    return;
  }
  const int shown = sample_count_shown(ctx, ctx.options.scatter_samples);
  std::ostringstream intro;
  intro << "<p>As the paper's Figs. 4–5: for every 3-component report block the "
           "downrange–altitude and downrange–crosstrack planes, LinCov's 3σ ellipse about the "
           "reference (solid blue), the Monte Carlo sample covariance's 3σ ellipse about the "
           "sample mean (red, dashed)";
  if (ctx.lincov_only) {
    intro << " (LinCov alone: no Monte Carlo ellipse or scatter).";
  } else if (shown > 0) {
    intro << " and the scatter of the first " << shown
          << " samples. A 2-D Gaussian puts 1 − e<sup>−9/2</sup> = 98.9 % of its samples "
             "inside its 3σ ellipse; each panel gives the share of the scatter inside LinCov's.";
  } else {
    intro << ". <span class=\"note\">No scatter: " << html_escape(ctx.samples_note) << ".</span>";
  }
  intro << "</p>\n";
  sink.html(intro.str());
  for (core::Statistic statistic : ctx.options.ellipse_matrices) {
    const std::string matrix = name_of(statistic);
    if (std::find(core::kSampleStatistics.begin(), core::kSampleStatistics.end(), statistic) ==
        core::kSampleStatistics.end()) {
      sink.html("<p class=\"noplot\">No ellipse of \"" + html_escape(matrix) +
                "\" (expected D_true, D_nav or P_true).</p>\n");
      continue;
    }
    sink.html("<h3>" + html_escape(matrix) + " — " + html_escape(meaning_of(statistic)) +
              "</h3>\n");
    for (std::size_t k = 0; k < ctx.lincov.key_times.size(); ++k) {
      const auto& key = ctx.lincov.key_times[k];
      const int mi = ctx.lincov_only ? -1 : match_by_name(ctx.mc.key_times, k, key.name);
      if (mi < 0 && !ctx.lincov_only) continue;
      sink.figure("ellipse-" + matrix + "-" + id_part(key.name),
                  "<span class=\"legend\">" +
                      (shown > 0 ? legend("dot", "Monte Carlo samples") : std::string()) +
                      legend("lin", "LinCov 3σ (about the reference)") +
                      (ctx.lincov_only ? std::string()
                                       : legend("mc", "Monte Carlo 3σ (about the sample mean)")) +
                      "</span><br>" + html_escape(matrix) + " at " + html_escape(key.name) +
                      " (t = " + fmt(key.t_s, "%.6g") + " s).",
                  std::max(480, 330 * 2 * static_cast<int>(blocks.size())), 360,
                  [&ctx, statistic, k, mi] { return ellipse_script(ctx, statistic, k, mi); });
    }
  }
}

void dv_section(const ReportContext& ctx, FigureSink& sink) {
  sink.html("<h2 id=\"dv\">Δv per maneuver</h2>\n");
  if (ctx.lincov.maneuvers.empty()) {
    sink.html("<p>No maneuvers.</p>\n");
    return;
  }
  std::ostringstream t;
  t << "<p>Δv in the system's Δv frame [m/s]: per maneuver and component, the reference applied "
       "Δv and the 3σ of the dispersion from the reference Δv, LinCov against the Monte Carlo "
       "sample, applied and commanded. The last row of each maneuver: the magnitude of the "
       "reference Δv and the RSS 3σ = 3·√(trace of the covariance), the 3σ of the Δv magnitude "
       "dispersion while it is small against the reference Δv.</p>\n"
    << "<table><thead><tr><th class=\"l\">maneuver</th><th>t [s]</th><th "
       "class=\"l\">component</th><th>reference Δv</th><th>applied 3σ LinCov</th><th>applied 3σ "
       "MC</th><th>commanded 3σ LinCov</th><th>commanded 3σ MC</th></tr></thead><tbody>\n";
  const auto s3 = [](const Eigen::MatrixXd& c, int i) {
    return i < c.rows() ? 3.0 * std::sqrt(std::max(0.0, c(i, i))) : std::nan("");
  };
  const auto rss3 = [](const Eigen::MatrixXd& c) {
    return c.size() ? 3.0 * std::sqrt(std::max(0.0, c.trace())) : std::nan("");
  };
  for (std::size_t m = 0; m < ctx.lincov.maneuvers.size(); ++m) {
    const auto& l = ctx.lincov.maneuvers[m];
    const int mi = match_by_name(ctx.mc.maneuvers, m, l.name);
    if (mi < 0 && !ctx.lincov_only) continue;
    // LinCov alone: the Monte Carlo columns are empty.
    const core::ManeuverResultStats none;
    const auto& c = mi >= 0 ? ctx.mc.maneuvers[mi] : none;
    const auto mc_text = [&](double x) { return mi >= 0 ? fmt(x) : std::string("—"); };
    const int rows = static_cast<int>(l.dv_applied_reference.size());
    for (int i = 0; i <= rows; ++i) {
      const bool total = i == rows;
      t << "<tr" << (total ? " class=\"total\"" : "") << "><td class=\"l\">"
        << (i == 0 ? html_escape(l.name) : "") << "</td><td>" << (i == 0 ? fmt(l.t_s, "%.6g") : "")
        << "</td><td class=\"l\">" << (total ? "|Δv| / RSS" : html_escape(dv_label(ctx.setup, i)))
        << "</td><td>" << fmt(total ? l.dv_applied_reference.norm() : l.dv_applied_reference(i))
        << "</td><td>" << fmt(total ? rss3(l.dv_applied_cov) : s3(l.dv_applied_cov, i))
        << "</td><td>" << mc_text(total ? rss3(c.dv_applied_cov) : s3(c.dv_applied_cov, i))
        << "</td><td>" << fmt(total ? rss3(l.dv_commanded_cov) : s3(l.dv_commanded_cov, i))
        << "</td><td>" << mc_text(total ? rss3(c.dv_commanded_cov) : s3(c.dv_commanded_cov, i))
        << "</td></tr>\n";
    }
  }
  t << "</tbody></table>\n";
  if (ctx.lincov_only) {
    sink.html(t.str());
    return;  // no histogram without a Monte Carlo
  }
  t << "<p>Histograms: the applied Δv dispersion of every sample";
  if (ctx.samples == nullptr)
    t << " (<span class=\"note\">" << html_escape(ctx.samples_note) << "</span>)";
  t << ", LinCov's Gaussian density and ±3σ (blue), the Monte Carlo mean ± 3σ (red, dashed).</p>\n";
  sink.html(t.str());
  for (std::size_t m = 0; m < ctx.lincov.maneuvers.size(); ++m) {
    const auto& l = ctx.lincov.maneuvers[m];
    const int mi = match_by_name(ctx.mc.maneuvers, m, l.name);
    if (mi < 0 || l.dv_applied_cov.rows() == 0) continue;
    sink.figure(
        "dv-" + id_part(l.name),
        "<span class=\"legend\">" +
            (ctx.samples != nullptr ? legend("hist", "Monte Carlo histogram") : std::string()) +
            legend("lin", "LinCov Gaussian density and ±3σ") +
            legend("mc", "Monte Carlo mean ± 3σ") + "</span><br>Applied Δv dispersion at " +
            html_escape(l.name) + " (t = " + fmt(l.t_s, "%.6g") + " s).",
        std::max(480, 400 * static_cast<int>(l.dv_applied_cov.rows())), 320,
        [&ctx, m, mi] { return dv_script(ctx, m, mi); });
  }
}

void plan_section(const ReportContext& ctx, FigureSink& sink) {
  if (!ctx.data.plan) return;
  const PlanSection& plan = *ctx.data.plan;
  std::ostringstream t;
  t << "<h2 id=\"plan\">Plan options</h2>\n<p>Requirement: " << html_escape(plan.requirement)
    << ". Chosen: <b>"
    << (plan.chosen.empty() ? "none meets the requirement" : html_escape(plan.chosen))
    << "</b> — the least 3σ Δv among the options that meet it.</p>\n"
    << "<table><thead><tr><th>option</th><th>3σ Δv [m/s]</th>";
  for (const auto& c : plan.axes.components) {
    t << "<th>arrival 3σ " << html_escape(c) << unit_suffix(plan.axes.unit) << "</th>";
  }
  t << "<th>meets requirement</th></tr></thead><tbody>\n";
  for (const auto& o : plan.options) {
    const bool chosen = o.name == plan.chosen;
    t << "<tr" << (chosen ? " class=\"chosen\"" : (o.meets_requirement ? "" : " class=\"fail\""))
      << "><td class=\"l\">" << html_escape(o.name) << (chosen ? " (chosen)" : "") << "</td><td>"
      << fmt(o.dv_3sigma_mps) << "</td>";
    for (int i = 0; i < 3; ++i) t << "<td>" << fmt(sigma3(o.arrival_cov_m2, i)) << "</td>";
    t << "<td class=\"l\">" << (o.meets_requirement ? "yes" : "NO") << "</td></tr>\n";
  }
  t << "</tbody></table>\n";
  sink.html(t.str());
  sink.figure("plan-arrival",
              "LinCov 3σ arrival position ellipse of each option" +
                  std::string(std::isfinite(plan.requirement_3sigma_m)
                                  ? ", with the required ±" + fmt(plan.requirement_3sigma_m) +
                                        unit_suffix(plan.axes.unit) + " box (dotted)"
                                  : "") +
                  ".",
              900, 380, [&plan] { return plan_script(plan); });
}

void range_section(const ReportContext& ctx, FigureSink& sink) {
  if (ctx.data.error_vs_range.empty()) return;
  sink.html(
      "<h2 id=\"range\">Error against range</h2>\n<p>As the paper's Fig. 8: 3σ "
      "navigation error against range to the object; the range axis runs from far to near, "
      "so the approach reads left to right.</p>\n");
  for (const RangePlot& p : ctx.data.error_vs_range) {
    sink.figure("range-" + id_part(p.id), html_escape(p.title) + ".", 640, 380,
                [&p] { return range_script(p); });
  }
}

namespace {

/// The rows whose σ LinCov's second-order covariance moves most (ReportData::second_order):
/// √((C + ΔC)_ii / C_ii), largest first — the quantities the flagged events most likely corrupt.
void predicted_rows_table(const ReportContext& ctx, FigureSink& sink) {
  const core::EngineResults* d = ctx.data.second_order;
  if (d == nullptr || d->key_times.size() != ctx.lincov.key_times.size() ||
      d->maneuvers.size() != ctx.lincov.maneuvers.size()) {
    return;
  }
  struct Row {
    double ratio;
    std::string where;
    std::string what;
  };
  std::vector<Row> rows;
  std::vector<std::string> labels;
  for (const core::StateBlock& b : ctx.setup.report_layout.blocks()) {
    for (int i = 0; i < b.error_size; ++i) {
      labels.push_back(b.error_size == 1 ? b.name : b.name + "[" + std::to_string(i) + "]");
    }
  }
  const auto add = [&](const Eigen::MatrixXd& c, const Eigen::MatrixXd& dc, const std::string& at,
                       const std::string& matrix, const std::vector<std::string>& names) {
    for (Eigen::Index i = 0; i < c.rows() && i < dc.rows(); ++i) {
      if (!(c(i, i) > 0.0)) continue;
      const std::string name = static_cast<std::size_t>(i) < names.size()
                                   ? names[static_cast<std::size_t>(i)]
                                   : std::to_string(i);
      rows.push_back({lincov::predicted_sigma_ratio(c(i, i), dc(i, i)), at, matrix + " " + name});
    }
  };
  for (std::size_t k = 0; k < d->key_times.size(); ++k) {
    const core::CovarianceSet& c = ctx.lincov.key_times[k].stats;
    const core::CovarianceSet& dc = d->key_times[k].stats;
    const std::string& at = ctx.lincov.key_times[k].name;
    for (core::Statistic q : core::kSampleStatistics) {
      add(core::covariance(c, q, core::Space::kReport),
          core::covariance(dc, q, core::Space::kReport), at, name_of(q), labels);
    }
  }
  for (std::size_t m = 0; m < d->maneuvers.size(); ++m) {
    const core::ManeuverResultStats& c = ctx.lincov.maneuvers[m];
    add(c.dv_applied_cov, d->maneuvers[m].dv_applied_cov, c.name, "Δv applied",
        ctx.setup.dv_labels);
    add(c.dv_commanded_cov, d->maneuvers[m].dv_commanded_cov, c.name, "Δv commanded",
        ctx.setup.dv_labels);
  }
  std::stable_sort(rows.begin(), rows.end(),
                   [](const Row& a, const Row& b) { return a.ratio > b.ratio; });
  std::ostringstream h;
  h << "<p>The rows whose σ the second-order terms move most: the σ ratio √((C + ΔC)/C) they "
       "predict, ΔC the left-out terms carried through LinCov's closed loop as noises of their "
       "own variance (docs/validity.md, \"Predicted σ ratio\"). A ratio outside the Monte "
       "Carlo's family-wise band is a row LinCov predicts the Monte Carlo will put outside.</p>\n"
    << "<table class=\"rows\"><tr><th>key time / burn</th><th>row</th><th>predicted σ "
       "ratio</th></tr>\n";
  for (std::size_t i = 0; i < rows.size() && i < 12; ++i) {
    h << "<tr><td>" << html_escape(rows[i].where) << "</td><td>" << html_escape(rows[i].what)
      << "</td><td>" << fmt(rows[i].ratio, "%.4f") << "</td></tr>\n";
  }
  h << "</table>\n";
  sink.html(h.str());
}

}  // namespace

void validity_section(const ReportContext& ctx, FigureSink& sink) {
  const std::vector<lincov::ValidityEvent>& ev = ctx.data.validity;
  if (ev.empty()) return;
  std::vector<std::string> sources;
  const auto source_of = [](const lincov::ValidityEvent& e) {
    return e.kind == lincov::ValidityEvent::Kind::kManeuver ? std::string("maneuver") : e.name;
  };
  for (const auto& e : ev) {
    if (std::find(sources.begin(), sources.end(), source_of(e)) == sources.end()) {
      sources.push_back(source_of(e));
    }
  }
  const double thr = lincov::kValidityThreshold;
  sink.html(
      "<h2 id=\"validity\">LinCov validity index</h2>\n<p>At every update and burn, the "
      "standard deviation of the second-order term LinCov leaves out, over the sensor's "
      "noise σ (a burn: over LinCov's σ of the commanded Δv; a propagation step: its drift "
      "over the step against the step's process noise); events at or above the "
      "threshold " +
      fmt(thr, "%.2g") +
      " are red. A measurement update of an EKF corrupts most the navigation error "
      "(P_true) after it, one of the reference-linearized filter the navigation error and "
      "the dispersions it steers; a burn its Δv rows (docs/validity.md).</p>\n");
  for (const std::string& src : sources) {
    sink.figure("validity-" + id_part(src), "Validity index of " + html_escape(src) + ".", 640, 320,
                [&ev, &src, &source_of, thr] {
                  std::ostringstream s;
                  s.precision(10);
                  s << "set title " << gp_string("validity index: " + src)
                    << "\nset grid\nset key top right opaque font ',8'\nset xlabel 't [s]'\n"
                    << "set ylabel 'max over components of std(q)/sigma'\nset logscale y\n";
                  s << "$ok << EOD\n";
                  for (const auto& e : ev) {
                    if (source_of(e) == src && e.max_index < thr && e.max_index > 0.0)
                      s << e.t_s << ' ' << e.max_index << '\n';
                  }
                  s << "EOD\n$bad << EOD\n";
                  for (const auto& e : ev) {
                    if (source_of(e) == src && e.max_index >= thr)
                      s << e.t_s << ' ' << e.max_index << '\n';
                  }
                  s << "EOD\nplot $ok with points pt 7 ps 0.4 lc rgb '#1f77b4' title 'below "
                       "threshold', $bad with points pt 7 ps 0.6 lc rgb '#d62728' title 'at or "
                       "above', "
                    << thr << " with lines dt 2 lc rgb '#444444' title 'threshold'\n";
                  return s.str();
                });
  }
  predicted_rows_table(ctx, sink);
}

}  // namespace lincov_mc::validation::internal
