#include "lincov_mc/validation/comparison.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "lincov_mc/core/closed_loop_system.hpp"

namespace lincov_mc::validation {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// A LinCov correlation this close to ±1 has no Fisher z (atanh diverges).
constexpr double kUnitCorrelationTol = 1e-12;

std::string fmt_g(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

std::string dims(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

/// The covariance `matrix` of a block selection (report or state space); D_true, D_nav and P_true
/// only.
const Eigen::MatrixXd& pick_matrix(const core::CovarianceSet& s, core::Statistic matrix,
                                   core::Space space) {
  if (matrix == core::Statistic::kPHat) {
    // The Monte Carlo's P̂ is the samples' average of the filter's own covariance, not a sample
    // covariance: the χ² interval of a sample σ does not apply to it.
    throw std::invalid_argument(
        "compare: matrix \"P_hat\" cannot be compared statistically (the Monte Carlo reports "
        "the average of the filter's own P_hat, not a sample covariance); expected D_true, "
        "D_nav or P_true");
  }
  if (!core::is_covariance(matrix)) {
    throw std::invalid_argument("compare: matrix \"" + std::string(to_string(matrix)) +
                                "\" is no block covariance, expected D_true, D_nav or P_true");
  }
  return core::covariance(s, matrix, space);
}

const core::StateLayout& pick_layout(const ComparisonSetup& setup, core::Statistic matrix,
                                     core::Space space) {
  if (space == core::Space::kReport) return setup.report_layout;
  return core::in_truth_coordinates(matrix) ? setup.truth_layout : setup.nav_layout;
}

/// "D_true at ..." text of a selection: "report_D_true" in the report space.
std::string selection_name(const BlockSelection& sel) {
  return (sel.space == core::Space::kState ? "" : "report_") + std::string(to_string(sel.matrix));
}

/// Where a compared block comes from, for names in rows and messages.
struct BlockId {
  std::string key_time;
  double t_s;
  core::Statistic matrix;
  std::string block;
};

/// Adds the rows, block test, mean checks and correlations of one p×p block.
void compare_block(Comparison& out, const BlockId& id, const Eigen::MatrixXd& lin,
                   const Eigen::MatrixXd& mc, const Eigen::VectorXd& lin_mean,
                   const Eigen::VectorXd& mc_mean, const std::vector<std::string>& labels,
                   const ComparisonSetup& setup, const Interval& i95, const Interval& i997,
                   double scale_over_key_times = 0.0) {
  const long p = lin.rows();
  Eigen::VectorXd s_lin(p);
  Eigen::VectorXd s_mc(p);
  for (long c = 0; c < p; ++c) {
    s_lin(c) = lin(c, c) >= 0.0 ? std::sqrt(lin(c, c)) : kNaN;
    s_mc(c) = mc(c, c) >= 0.0 ? std::sqrt(mc(c, c)) : kNaN;
  }
  double s_max = 0.0;
  for (long c = 0; c < p; ++c) {
    if (std::isfinite(s_lin(c))) s_max = std::max(s_max, s_lin(c));
  }
  // A component is "zero" against the block's own scale: its largest LinCov σ at this key time
  // or, when the whole block collapses at an event (e.g. a velocity nulled by a burn leaves only
  // rounding in LinCov and exact zeros in the Monte Carlo), over all key times.
  s_max = std::max(s_max, scale_over_key_times);

  std::vector<bool> included(static_cast<std::size_t>(p), false);
  for (long c = 0; c < p; ++c) {
    ComparisonRow row;
    row.key_time = id.key_time;
    row.t_s = id.t_s;
    row.matrix = id.matrix;
    row.block = id.block;
    row.component = static_cast<int>(c);
    if (static_cast<long>(labels.size()) == p) row.label = labels[static_cast<std::size_t>(c)];
    row.lincov_sigma = s_lin(c);
    row.mc_sigma = s_mc(c);
    row.interval_95 = i95;
    row.interval_997 = i997;
    if (!(lin(c, c) >= 0.0) || !std::isfinite(lin(c, c))) {
      row.excluded = "LinCov variance is " + fmt_g(lin(c, c)) + " (negative or not finite)";
    } else if (!(s_lin(c) > 0.0) || s_lin(c) <= setup.zero_sigma_rel * s_max) {
      row.excluded = "LinCov sigma " + fmt_g(s_lin(c)) + " is zero against the block's largest " +
                     fmt_g(s_max) + " (Monte Carlo sigma " + fmt_g(s_mc(c)) + ")";
    }
    row.ratio = s_lin(c) > 0.0 ? s_mc(c) / s_lin(c) : kNaN;
    row.inside_95 = i95.contains(row.ratio);
    included[static_cast<std::size_t>(c)] = row.excluded.empty();
    out.rows.push_back(std::move(row));
  }

  // Whole block on the included components, and the means.
  BlockTest test;
  test.key_time = id.key_time;
  test.t_s = id.t_s;
  test.matrix = id.matrix;
  test.block = id.block;
  for (long c = 0; c < p; ++c) {
    if (included[static_cast<std::size_t>(c)]) test.components.push_back(static_cast<int>(c));
  }
  const long q = static_cast<long>(test.components.size());
  if (q == 0) {
    test.excluded = "every component is excluded";
  } else if (setup.samples - 1 <= q) {
    test.excluded = "needs N - 1 > p";
  } else {
    Eigen::MatrixXd l0(q, q);
    Eigen::MatrixXd s0(q, q);
    for (long a = 0; a < q; ++a) {
      for (long b = 0; b < q; ++b) {
        l0(a, b) = lin(test.components[a], test.components[b]);
        s0(a, b) = mc(test.components[a], test.components[b]);
      }
    }
    test.lr = covariance_likelihood_ratio(l0, s0, setup.samples);
    if (!test.lr.valid) test.excluded = "LinCov block is not positive definite";
  }
  const bool have_means = lin_mean.size() == p && mc_mean.size() == p;
  if (have_means) {
    for (long c = 0; c < p; ++c) {
      MeanCheck m;
      m.component = static_cast<int>(c);
      m.lincov_mean = lin_mean(c);
      m.mc_mean = mc_mean(c);
      m.lincov_sigma = s_lin(c);
      if (!included[static_cast<std::size_t>(c)]) m.excluded = "sigma excluded";
      test.means.push_back(m);
    }
  }
  out.blocks.push_back(std::move(test));

  // Correlations of the off-diagonal pairs.
  for (long i = 0; i < p; ++i) {
    for (long j = i + 1; j < p; ++j) {
      CorrelationCheck k;
      k.key_time = id.key_time;
      k.t_s = id.t_s;
      k.matrix = id.matrix;
      k.block = id.block;
      k.i = static_cast<int>(i);
      k.j = static_cast<int>(j);
      k.lincov_rho = lin(i, j) / (s_lin(i) * s_lin(j));
      k.mc_rho = mc(i, j) / (s_mc(i) * s_mc(j));
      if (!included[static_cast<std::size_t>(i)] || !included[static_cast<std::size_t>(j)]) {
        k.excluded = "sigma excluded";
      } else if (!(std::abs(k.lincov_rho) < 1.0 - kUnitCorrelationTol)) {
        k.excluded = "LinCov correlation is " + fmt_g(k.lincov_rho) + " (|rho| = 1)";
      } else if (setup.samples <= 3) {
        k.excluded = "needs N > 3";
      } else if (!(std::abs(k.mc_rho) < 1.0)) {
        k.z = std::numeric_limits<double>::infinity();
      } else {
        k.z = fisher_z_statistic(k.mc_rho, k.lincov_rho, setup.samples);
      }
      out.correlations.push_back(k);
    }
  }
}

const core::KeyTimeResult* find_key_time(const core::EngineResults& r, const std::string& name) {
  for (const auto& k : r.key_times) {
    if (k.name == name) return &k;
  }
  return nullptr;
}

const core::ManeuverResultStats* find_maneuver(const core::EngineResults& r,
                                               const std::string& name) {
  for (const auto& m : r.maneuvers) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

void check_time(const std::string& what, const std::string& name, double t_lin, double t_mc) {
  if (!(std::abs(t_lin - t_mc) <= 1e-9 * std::max(1.0, std::abs(t_lin)))) {
    throw std::invalid_argument("compare: " + what + " \"" + name + "\" is at t = " + fmt_g(t_lin) +
                                " s in LinCov but t = " + fmt_g(t_mc) + " s in the Monte Carlo");
  }
}

void check_square(const Eigen::MatrixXd& m, long n, const std::string& engine,
                  const std::string& where) {
  if (m.rows() != n || m.cols() != n) {
    throw std::invalid_argument("compare: " + engine + " " + where + " is " + dims(m) +
                                ", expected " + std::to_string(n) + "x" + std::to_string(n));
  }
}

/// Marks rows that measure an earlier row's quantity again (ComparisonRow::same_as).
void mark_repeated_rows(Comparison& out, const core::EngineResults& lincov,
                        const ComparisonSetup& setup) {
  constexpr double kSameSigmaRel = 1e-9;
  constexpr double kSameCorrelation = 0.99;
  auto same = [](double a, double b) {
    return std::abs(a - b) <= kSameSigmaRel * std::max(std::abs(a), std::abs(b));
  };
  for (std::size_t j = 0; j < out.rows.size(); ++j) {
    ComparisonRow& r = out.rows[j];
    if (!r.excluded.empty()) continue;
    // The same σ again at the same instant (before/after an event that leaves it unchanged).
    for (std::size_t i = 0; i < j && r.same_as.empty(); ++i) {
      const ComparisonRow& e = out.rows[i];
      if (e.excluded.empty() && e.same_as.empty() && e.t_s == r.t_s && e.matrix == r.matrix &&
          e.block == r.block && e.component == r.component && e.key_time != r.key_time &&
          same(e.lincov_sigma, r.lincov_sigma) && same(e.mc_sigma, r.mc_sigma)) {
        r.same_as = e.key_time + " " + std::string(to_string(e.matrix));
      }
    }
    // D_nav against D_true: cov(δx, δx̂) = (D_true + D_nav − P_true)/2 (P_true = cov(δx̂ − δx)).
    if (!r.same_as.empty() || r.matrix != core::Statistic::kDNav || r.block.rfind("state:", 0) == 0)
      continue;
    const core::KeyTimeResult* k = find_key_time(lincov, r.key_time);
    if (k == nullptr || !setup.report_layout.contains(r.block)) continue;
    const int c = setup.report_layout.block(r.block).error_offset + r.component;
    const core::CovarianceSet& st = k->stats;
    if (c >= st.report_D_true.rows() || c >= st.report_D_nav.rows() ||
        c >= st.report_P_true.rows()) {
      continue;
    }
    const double dt = st.report_D_true(c, c);
    const double dn = st.report_D_nav(c, c);
    const double rho = (dt + dn - st.report_P_true(c, c)) / (2.0 * std::sqrt(dt * dn));
    if (!(dt > 0.0 && dn > 0.0) || !(rho >= kSameCorrelation)) continue;
    for (std::size_t i = 0; i < j; ++i) {
      const ComparisonRow& e = out.rows[i];
      if (e.matrix == core::Statistic::kDTrue && e.key_time == r.key_time && e.block == r.block &&
          e.component == r.component && e.excluded.empty()) {
        r.same_as = e.key_time + " D_true (LinCov correlation " + fmt_g(rho) + ")";
        break;
      }
    }
  }
}

/// Counts, family-wise levels and verdicts, once every row is in.
void finalize(Comparison& out) {
  const double alpha = out.family_alpha;
  out.rows_compared = 0;
  for (const auto& r : out.rows) out.rows_compared += r.excluded.empty() ? 1 : 0;
  out.row_confidence = bonferroni_confidence(alpha, out.rows_compared);
  out.family_interval = sigma_ratio_interval(out.samples, out.row_confidence);
  out.rows_outside_family = 0;
  out.rows_distinct = 0;
  out.outside_95 = 0;
  for (auto& r : out.rows) {
    r.inside = r.excluded.empty() && out.family_interval.contains(r.ratio);
    if (r.excluded.empty()) {
      out.rows_outside_family += r.inside ? 0 : 1;
      if (r.same_as.empty()) {
        ++out.rows_distinct;
        out.outside_95 += r.inside_95 ? 0 : 1;
      }
    }
  }
  out.expected_outside_95 = 0.05 * out.rows_distinct;
  out.binomial_p = binomial_upper_tail(out.outside_95, out.rows_distinct, 0.05);
  out.rows_agree = out.rows_compared > 0 && out.rows_outside_family == 0;

  out.blocks_compared = 0;
  out.means_compared = 0;
  for (const auto& b : out.blocks) {
    out.blocks_compared += b.excluded.empty() ? 1 : 0;
    for (const auto& m : b.means) out.means_compared += m.excluded.empty() ? 1 : 0;
  }
  const double block_level = alpha / std::max(1, out.blocks_compared);
  out.mean_z = two_sided_normal_z(bonferroni_confidence(alpha, out.means_compared));
  const double sqrt_n = std::sqrt(static_cast<double>(out.samples));
  out.blocks_agree = out.blocks_compared > 0;
  out.means_agree = true;
  for (auto& b : out.blocks) {
    b.inside = b.excluded.empty() && b.lr.p_value >= block_level;
    if (b.excluded.empty() && !b.inside) out.blocks_agree = false;
    for (auto& m : b.means) {
      m.bound = out.mean_z * m.lincov_sigma / sqrt_n;
      m.inside = m.excluded.empty() && std::abs(m.mc_mean - m.lincov_mean) < m.bound;
      if (m.excluded.empty() && !m.inside) out.means_agree = false;
    }
  }

  out.correlations_compared = 0;
  for (const auto& k : out.correlations) out.correlations_compared += k.excluded.empty() ? 1 : 0;
  out.correlation_z = two_sided_normal_z(bonferroni_confidence(alpha, out.correlations_compared));
  out.correlations_agree = true;
  for (auto& k : out.correlations) {
    k.bound = out.correlation_z;
    k.inside = k.excluded.empty() && std::abs(k.z) <= k.bound;
    if (k.excluded.empty() && !k.inside) out.correlations_agree = false;
  }
}

}  // namespace

ComparisonSetup make_setup(const core::ClosedLoopSystem& system, int samples, std::uint64_t seed,
                           std::string scenario) {
  ComparisonSetup setup;
  setup.truth_layout = system.truth_layout();
  setup.nav_layout = system.nav_layout();
  setup.report_layout = system.report_layout();
  setup.dv_labels = system.dv_labels();
  setup.samples = samples;
  setup.seed = seed;
  setup.scenario = std::move(scenario);
  return setup;
}

Comparison compare(const core::EngineResults& lincov, const core::EngineResults& mc,
                   const ComparisonSetup& setup) {
  if (setup.samples < 4) {
    throw std::invalid_argument("compare: samples is " + std::to_string(setup.samples) +
                                ", expected at least 4");
  }
  if (!(setup.family_alpha > 0.0 && setup.family_alpha < 1.0)) {
    throw std::invalid_argument("compare: family_alpha is " + fmt_g(setup.family_alpha) +
                                ", expected a value in (0, 1)");
  }
  Comparison out;
  out.scenario = setup.scenario;
  out.samples = setup.samples;
  out.seed = setup.seed;
  out.lincov_time_s = setup.lincov_time_s;
  out.montecarlo_time_s = setup.montecarlo_time_s;
  out.dv_labels = setup.dv_labels;
  out.family_alpha = setup.family_alpha;
  const Interval i95 = sigma_ratio_interval(setup.samples, 0.95);
  const Interval i997 = sigma_ratio_interval(setup.samples, 0.9973);

  std::vector<BlockSelection> selections = setup.blocks;
  if (selections.empty()) {
    for (core::Statistic matrix : core::kSampleStatistics) {
      for (const auto& b : setup.report_layout.blocks()) selections.push_back({matrix, b.name});
    }
  }

  std::vector<const core::KeyTimeResult*> keys;
  if (setup.key_times.empty()) {
    for (const auto& k : lincov.key_times) keys.push_back(&k);
  } else {
    for (const auto& name : setup.key_times) {
      const auto* k = find_key_time(lincov, name);
      if (k == nullptr) {
        throw std::invalid_argument("compare: key time \"" + name +
                                    "\" is not in the LinCov results");
      }
      keys.push_back(k);
    }
  }

  // Largest LinCov σ of each compared block over the key times (the scale of a "zero" σ).
  std::map<std::string, double> block_scale;
  for (const core::KeyTimeResult* kl : keys) {
    for (const auto& sel : selections) {
      const Eigen::MatrixXd& ml = pick_matrix(kl->stats, sel.matrix, sel.space);
      const core::StateLayout& layout = pick_layout(setup, sel.matrix, sel.space);
      if (ml.rows() != layout.error_size() || ml.cols() != layout.error_size()) continue;
      const core::StateBlock& b = layout.block(sel.block);
      double& scale = block_scale[selection_name(sel) + "/" + sel.block];
      for (int c = 0; c < b.error_size; ++c) {
        const double v = ml(b.error_offset + c, b.error_offset + c);
        if (std::isfinite(v) && v > 0.0) scale = std::max(scale, std::sqrt(v));
      }
    }
  }

  const std::vector<std::string> no_labels;
  for (const core::KeyTimeResult* kl : keys) {
    const core::KeyTimeResult* km = find_key_time(mc, kl->name);
    if (km == nullptr) {
      throw std::invalid_argument("compare: key time \"" + kl->name +
                                  "\" is not in the Monte Carlo results");
    }
    check_time("key time", kl->name, kl->t_s, km->t_s);
    for (const auto& sel : selections) {
      const Eigen::MatrixXd& ml = pick_matrix(kl->stats, sel.matrix, sel.space);
      const Eigen::MatrixXd& mm = pick_matrix(km->stats, sel.matrix, sel.space);
      const core::StateLayout& layout = pick_layout(setup, sel.matrix, sel.space);
      const std::string where = selection_name(sel) + " at \"" + kl->name + "\"";
      check_square(ml, layout.error_size(), "LinCov", where);
      check_square(mm, layout.error_size(), "Monte Carlo", where);
      const core::StateBlock& b = layout.block(sel.block);
      const Eigen::MatrixXd lin =
          ml.block(b.error_offset, b.error_offset, b.error_size, b.error_size);
      const Eigen::MatrixXd mcb =
          mm.block(b.error_offset, b.error_offset, b.error_size, b.error_size);
      Eigen::VectorXd lin_mean;
      Eigen::VectorXd mc_mean;
      const Eigen::VectorXd* vl = core::mean(kl->stats, sel.matrix, sel.space);
      const Eigen::VectorXd* vm = core::mean(km->stats, sel.matrix, sel.space);
      if (vm != nullptr && vm->size() == layout.error_size()) {
        mc_mean = vm->segment(b.error_offset, b.error_size);
        // LinCov means are zero by construction; an empty vector means zero.
        lin_mean = (vl != nullptr && vl->size() == layout.error_size())
                       ? Eigen::VectorXd(vl->segment(b.error_offset, b.error_size))
                       : Eigen::VectorXd::Zero(b.error_size);
      }
      const BlockId id{kl->name, kl->t_s, sel.matrix,
                       (sel.space == core::Space::kState ? "state:" : "") + sel.block};
      compare_block(out, id, lin, mcb, lin_mean, mc_mean, no_labels, setup, i95, i997,
                    block_scale[selection_name(sel) + "/" + sel.block]);
    }
  }

  for (const auto& ml : lincov.maneuvers) {
    if (!setup.compare_dv_applied && !setup.compare_dv_commanded) break;
    const core::ManeuverResultStats* mm = find_maneuver(mc, ml.name);
    if (mm == nullptr) {
      throw std::invalid_argument("compare: maneuver \"" + ml.name +
                                  "\" is not in the Monte Carlo results");
    }
    check_time("maneuver", ml.name, ml.t_s, mm->t_s);
    struct Kind {
      bool on;
      const char* name;
      const Eigen::MatrixXd& lin;
      const Eigen::MatrixXd& mc;
      const Eigen::VectorXd& lin_mean;
      const Eigen::VectorXd& mc_mean;
    };
    const Kind kinds[] = {{setup.compare_dv_applied, "applied", ml.dv_applied_cov,
                           mm->dv_applied_cov, ml.dv_applied_mean, mm->dv_applied_mean},
                          {setup.compare_dv_commanded, "commanded", ml.dv_commanded_cov,
                           mm->dv_commanded_cov, ml.dv_commanded_mean, mm->dv_commanded_mean}};
    for (const Kind& k : kinds) {
      if (!k.on) continue;
      const long n = k.lin.rows();
      const std::string where = std::string(k.name) + " dv covariance of \"" + ml.name + "\"";
      check_square(k.lin, n, "LinCov", where);
      check_square(k.mc, n, "Monte Carlo", where);
      if (n == 0) continue;
      Eigen::VectorXd lin_mean;
      Eigen::VectorXd mc_mean;
      if (k.mc_mean.size() == n) {
        mc_mean = k.mc_mean;
        lin_mean = k.lin_mean.size() == n ? k.lin_mean : Eigen::VectorXd::Zero(n);
      }
      const BlockId id{ml.name, ml.t_s, core::Statistic::kDv, k.name};
      compare_block(out, id, k.lin, k.mc, lin_mean, mc_mean, setup.dv_labels, setup, i95, i997);
    }
  }

  mark_repeated_rows(out, lincov, setup);
  finalize(out);
  return out;
}

void annotate_validity(Comparison& comparison, const std::vector<lincov::ValidityEvent>& events) {
  if (events.empty()) return;
  for (ComparisonRow& r : comparison.rows) {
    const lincov::ValidityEvent* e = lincov::largest_before(events, r.t_s);
    if (e == nullptr) {
      r.validity_index = 0.0;
      r.validity_event.clear();
      continue;
    }
    r.validity_index = e->max_index;
    r.validity_event = e->name + " at " + fmt_g(e->t_s) + " s";
  }
}

namespace {

/// a + b, matrix by matrix, of two results of the same run (annotate_second_order()).
void add_covariances(core::CovarianceSet& a, const core::CovarianceSet& b) {
  const auto add = [](Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
    if (x.rows() != y.rows() || x.cols() != y.cols()) {
      throw std::invalid_argument("annotate_second_order: a covariance of another size");
    }
    x += y;
  };
  add(a.D_true, b.D_true);
  add(a.D_nav, b.D_nav);
  add(a.P_true, b.P_true);
  add(a.report_D_true, b.report_D_true);
  add(a.report_D_nav, b.report_D_nav);
  add(a.report_P_true, b.report_P_true);
}

}  // namespace

void annotate_second_order(Comparison& comparison, const core::EngineResults& lincov,
                           const core::EngineResults& second_order, const ComparisonSetup& setup) {
  if (second_order.key_times.empty()) return;
  if (second_order.key_times.size() != lincov.key_times.size() ||
      second_order.maneuvers.size() != lincov.maneuvers.size()) {
    throw std::invalid_argument(
        "annotate_second_order: the second-order covariance has other key times or maneuvers "
        "than the LinCov run");
  }
  core::EngineResults predicted = lincov;
  predicted.engine = "montecarlo";
  for (std::size_t k = 0; k < predicted.key_times.size(); ++k) {
    if (second_order.key_times[k].name != predicted.key_times[k].name) {
      throw std::invalid_argument("annotate_second_order: key time '" +
                                  second_order.key_times[k].name + "' where the run has '" +
                                  predicted.key_times[k].name + "'");
    }
    add_covariances(predicted.key_times[k].stats, second_order.key_times[k].stats);
  }
  for (std::size_t m = 0; m < predicted.maneuvers.size(); ++m) {
    core::ManeuverResultStats& p = predicted.maneuvers[m];
    const core::ManeuverResultStats& d = second_order.maneuvers[m];
    if (d.name != p.name) {
      throw std::invalid_argument("annotate_second_order: maneuver '" + d.name +
                                  "' where the run has '" + p.name + "'");
    }
    p.dv_commanded_cov += d.dv_commanded_cov;
    p.dv_applied_cov += d.dv_applied_cov;
  }
  const Comparison prediction = compare(lincov, predicted, setup);
  const auto same_row = [](const ComparisonRow& a, const ComparisonRow& b) {
    return a.key_time == b.key_time && a.matrix == b.matrix && a.block == b.block &&
           a.component == b.component && a.label == b.label;
  };
  std::size_t j = 0;
  for (ComparisonRow& r : comparison.rows) {
    // The same selection gives the same rows in the same order; searched when it does not.
    if (j >= prediction.rows.size() || !same_row(prediction.rows[j], r)) {
      j = 0;
      while (j < prediction.rows.size() && !same_row(prediction.rows[j], r)) ++j;
      if (j == prediction.rows.size()) continue;  // a row the prediction does not have
    }
    r.predicted_ratio = prediction.rows[j].ratio;
    r.predicted_outside = r.excluded.empty() && std::isfinite(r.predicted_ratio) &&
                          !comparison.family_interval.contains(r.predicted_ratio);
    ++j;
  }
}

}  // namespace lincov_mc::validation
