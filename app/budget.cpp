// LinCov's error budget outputs (budget.hpp).

#include "budget.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <vector>

#include "lincov_mc/core/atomic_file.hpp"
#include "lincov_mc/core/eigen_json.hpp"
#include "lincov_mc/core/statistic.hpp"
#include "lincov_mc/core/text_escape.hpp"
#include "lincov_mc/lincov/lincov_output.hpp"

namespace lincov_mc::app {

namespace {

using Eigen::MatrixXd;
using nlohmann::json;

/// The report statistics a budget splits, as named in the outputs.
using core::Statistic;
constexpr core::Space kReport = core::Space::kReport;
/// The key quantities' contributor tables show these, in this order.
constexpr Statistic kKeyStatistics[] = {Statistic::kPTrue, Statistic::kDTrue};

/// {labels, sigma (total), variance {source: [...]}, share {source: [...]}} of one covariance
/// split: total and the sources' matrices (same size).
json split_json(const std::vector<std::string>& labels, const MatrixXd& total,
                const std::vector<std::string>& sources,
                const std::vector<const MatrixXd*>& parts) {
  json sigma = core::sigma_json<json>(total);
  json variance = json::object();
  json share = json::object();
  for (std::size_t g = 0; g < sources.size(); ++g) {
    json v = json::array();
    json s = json::array();
    for (Eigen::Index i = 0; i < total.rows(); ++i) {
      const double x = (*parts[g])(i, i);
      v.push_back(x);
      s.push_back(total(i, i) > 0.0 ? x / total(i, i) : 0.0);
    }
    variance[sources[g]] = std::move(v);
    share[sources[g]] = std::move(s);
  }
  return {{"components", labels},
          {"sigma", std::move(sigma)},
          {"variance", std::move(variance)},
          {"share", std::move(share)}};
}

std::vector<std::string> source_names(const lincov::LinCovResults& r) {
  std::vector<std::string> names;
  for (const lincov::SourceShare& s : r.budget) names.push_back(s.name);
  return names;
}

/// One row of a contributor table: a quantity's total σ and its sources by share, largest first.
struct Contributors {
  std::string quantity;
  double sigma = 0.0;
  std::vector<std::pair<double, std::string>> shares;  ///< (share, source), descending
};

Contributors contributors(std::string quantity, const MatrixXd& total, Eigen::Index i,
                          const lincov::LinCovResults& r,
                          const std::function<const MatrixXd&(const lincov::SourceShare&)>& of) {
  Contributors c;
  c.quantity = std::move(quantity);
  c.sigma = std::sqrt(std::max(total(i, i), 0.0));
  for (const lincov::SourceShare& s : r.budget) {
    c.shares.emplace_back(total(i, i) > 0.0 ? of(s)(i, i) / total(i, i) : 0.0, s.name);
  }
  std::stable_sort(c.shares.begin(), c.shares.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  return c;
}

/// The key quantities' contributor rows: P_true and D_true of every report component at each
/// key time, and each maneuver's applied Δv per component.
std::vector<std::pair<std::string, std::vector<Contributors>>> key_tables(
    const lincov::LinCovResults& r) {
  std::vector<std::pair<std::string, std::vector<Contributors>>> tables;
  const std::vector<std::string> labels = lincov::component_labels(r.report_layout);
  for (std::size_t k = 0; k < r.key_times.size(); ++k) {
    const core::KeyTimeResult& kt = r.key_times[k];
    if (kt.name == "start") continue;
    std::vector<Contributors> rows;
    for (Statistic st : kKeyStatistics) {
      const MatrixXd& total = core::covariance(kt.stats, st, kReport);
      for (Eigen::Index i = 0; i < total.rows(); ++i) {
        rows.push_back(
            contributors(std::string(to_string(st)) + " " + labels[static_cast<std::size_t>(i)],
                         total, i, r, [&](const lincov::SourceShare& s) -> const MatrixXd& {
                           return core::covariance(s.key_times[k].stats, st, kReport);
                         }));
      }
    }
    tables.emplace_back(fmt::format("{} (t = {:g} s)", kt.name, kt.t_s), std::move(rows));
  }
  for (std::size_t m = 0; m < r.maneuvers.size(); ++m) {
    const core::ManeuverResultStats& mv = r.maneuvers[m];
    std::vector<Contributors> rows;
    for (Eigen::Index i = 0; i < mv.dv_applied_cov.rows(); ++i) {
      rows.push_back(contributors("Δv applied " + r.dv_labels[static_cast<std::size_t>(i)],
                                  mv.dv_applied_cov, i, r,
                                  [&](const lincov::SourceShare& s) -> const MatrixXd& {
                                    return s.maneuvers[m].dv_applied_cov;
                                  }));
    }
    tables.emplace_back(fmt::format("maneuver {} (t = {:g} s)", mv.name, mv.t_s), std::move(rows));
  }
  return tables;
}

std::string shares_text(const Contributors& c, int top) {
  std::string out;
  for (int j = 0; j < top && j < static_cast<int>(c.shares.size()); ++j) {
    if (c.shares[static_cast<std::size_t>(j)].first <= 0.0) break;
    if (!out.empty()) out += ", ";
    out += fmt::format("{} {:.1f} %", c.shares[static_cast<std::size_t>(j)].second,
                       100.0 * c.shares[static_cast<std::size_t>(j)].first);
  }
  return out;
}

}  // namespace

json budget_json(const lincov::LinCovResults& r) {
  const std::vector<std::string> sources = source_names(r);
  const std::vector<std::string> labels = lincov::component_labels(r.report_layout);
  json doc;
  doc["format"] = fmt::format("lincov_mc.budget/{}", kBudgetJsonVersion);
  doc["system"] = r.system_name;
  doc["sources"] = sources;
  doc["timing_s"] = r.timing_s;
  json key_times = json::array();
  for (std::size_t k = 0; k < r.key_times.size(); ++k) {
    const core::KeyTimeResult& kt = r.key_times[k];
    json stats = json::object();
    for (Statistic st : core::kSampleStatistics) {
      std::vector<const MatrixXd*> parts;
      for (const lincov::SourceShare& s : r.budget)
        parts.push_back(&core::covariance(s.key_times[k].stats, st, kReport));
      stats[std::string(to_string(st))] =
          split_json(labels, core::covariance(kt.stats, st, kReport), sources, parts);
    }
    key_times.push_back({{"name", kt.name},
                         {"t_s", kt.t_s},
                         {"closure", r.budget_closure.at(k)},
                         {"statistics", std::move(stats)}});
  }
  doc["key_times"] = std::move(key_times);
  json maneuvers = json::array();
  for (std::size_t m = 0; m < r.maneuvers.size(); ++m) {
    const core::ManeuverResultStats& mv = r.maneuvers[m];
    std::vector<const MatrixXd*> com, app;
    for (const lincov::SourceShare& s : r.budget) {
      com.push_back(&s.maneuvers[m].dv_commanded_cov);
      app.push_back(&s.maneuvers[m].dv_applied_cov);
    }
    maneuvers.push_back(
        {{"name", mv.name},
         {"t_s", mv.t_s},
         {"dv_commanded", split_json(r.dv_labels, mv.dv_commanded_cov, sources, com)},
         {"dv_applied", split_json(r.dv_labels, mv.dv_applied_cov, sources, app)}});
  }
  doc["maneuvers"] = std::move(maneuvers);
  return doc;
}

std::string budget_history_csv(const lincov::LinCovResults& r) {
  const std::vector<std::string> labels = lincov::component_labels(r.report_layout);
  std::ostringstream out;
  out.precision(17);
  out << "t_s";
  for (Statistic stat : kKeyStatistics) {
    for (const std::string& l : labels) {
      out << "," << stat << "." << l << "_sigma";
      for (const lincov::SourceShare& s : r.budget) out << "," << stat << "." << l << "." << s.name;
    }
  }
  out << "\n";
  for (std::size_t k = 0; k < r.grid.size(); ++k) {
    out << r.grid[k].t_s;
    for (Statistic stat : kKeyStatistics) {
      const MatrixXd& total = core::covariance(r.grid[k], stat);
      for (Eigen::Index i = 0; i < total.rows(); ++i) {
        out << "," << std::sqrt(std::max(total(i, i), 0.0));
        for (const lincov::SourceShare& s : r.budget) {
          const MatrixXd& part = core::covariance(s.grid[k], stat);
          out << "," << (total(i, i) > 0.0 ? part(i, i) / total(i, i) : 0.0);
        }
      }
    }
    out << "\n";
  }
  return out.str();
}

std::string budget_markdown(const lincov::LinCovResults& r, const std::string& scenario, int top) {
  std::ostringstream md;
  md << "# Error budget: " << core::escape_markdown(scenario) << "\n\n";
  md << fmt::format(
      "{} error sources of {}, each carried alone through the run's closed loop "
      "(docs/budget.md). Closure (largest gap of the shares' sum to the run, "
      "relative): {:.2g}. LinCov with the budget: {:.3g} s.\n\n",
      r.budget.size(), r.system_name,
      r.budget_closure.empty()
          ? 0.0
          : *std::max_element(r.budget_closure.begin(), r.budget_closure.end()),
      r.timing_s);
  for (const auto& [title, rows] : key_tables(r)) {
    md << "## " << core::escape_markdown(title) << "\n\n";
    md << "| quantity | 1σ | largest shares of the variance |\n|---|---|---|\n";
    for (const Contributors& c : rows) {
      md << "| " << core::escape_markdown(c.quantity) << " | " << fmt::format("{:.4g}", c.sigma)
         << " | " << core::escape_markdown(shares_text(c, top)) << " |\n";
    }
    md << "\n";
  }
  return md.str();
}

std::string budget_html(const lincov::LinCovResults& r, const std::string& scenario) {
  const std::vector<std::string> labels = lincov::component_labels(r.report_layout);
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>Error budget: "
    << core::escape_html(scenario)
    << "</title><style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
       "td,th{border:1px solid #ccc;padding:2px 6px;font-size:12px}"
       ".bar{display:flex;height:14px;width:480px;border:1px solid #999}"
       ".bar span{display:block;height:100%}</style></head><body>\n";
  h << "<h1>Error budget: " << core::escape_html(scenario) << "</h1>\n";
  // One colour per source, fixed by its index: hues a golden angle apart, so neighbours differ.
  const auto colour = [](std::size_t g) {
    return fmt::format("hsl({:.0f},65%,{}%)", std::fmod(137.508 * static_cast<double>(g), 360.0),
                       g % 2 == 0 ? 50 : 62);
  };
  h << "<p>Sources: ";
  for (std::size_t g = 0; g < r.budget.size(); ++g) {
    h << "<span style=\"background:" << colour(g) << ";padding:0 4px\">"
      << core::escape_html(r.budget[g].name) << "</span> ";
  }
  h << "</p>\n";
  for (const auto& [title, rows] : key_tables(r)) {
    h << "<h2>" << core::escape_html(title) << "</h2>\n<table><tr><th>quantity</th><th>1σ</th>"
      << "<th>variance shares (stacked)</th><th>largest</th></tr>\n";
    for (const Contributors& c : rows) {
      h << "<tr><td>" << core::escape_html(c.quantity) << "</td><td>"
        << fmt::format("{:.4g}", c.sigma) << "</td><td><div class=\"bar\">";
      for (std::size_t g = 0; g < r.budget.size(); ++g) {
        const auto it = std::find_if(c.shares.begin(), c.shares.end(),
                                     [&](const auto& s) { return s.second == r.budget[g].name; });
        const double share = it == c.shares.end() ? 0.0 : std::clamp(it->first, 0.0, 1.0);
        if (share <= 0.0) continue;
        h << "<span title=\"" << core::escape_html(r.budget[g].name)
          << fmt::format(" {:.1f} %", 100.0 * share)
          << "\" style=\"width:" << fmt::format("{:.3f}", 100.0 * share)
          << "%;background:" << colour(g) << "\"></span>";
      }
      h << "</div></td><td>" << core::escape_html(shares_text(c, 3)) << "</td></tr>\n";
    }
    h << "</table>\n";
  }
  h << "</body></html>\n";
  return h.str();
}

void write_budget_outputs(const lincov::LinCovResults& r, const std::string& scenario,
                          const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  core::write_file_atomically(dir / "budget.json", budget_json(r).dump(1) + "\n");
  core::write_file_atomically(dir / "budget_history.csv", budget_history_csv(r));
  core::write_file_atomically(dir / "summary.md", budget_markdown(r, scenario));
  core::write_file_atomically(dir / "report.html", budget_html(r, scenario));
}

}  // namespace lincov_mc::app
