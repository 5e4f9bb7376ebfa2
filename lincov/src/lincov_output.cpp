#include "lincov_mc/lincov/lincov_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "lincov_mc/core/eigen_json.hpp"
#include "lincov_mc/core/engine_results_json.hpp"
#include "lincov_mc/core/statistic.hpp"
#include "lincov_mc/core/time_tolerance.hpp"
#include "lincov_mc/lincov/predicted_ratio.hpp"

namespace lincov_mc::lincov {

namespace {

using nlohmann::json;

/// σ of every component: √max(P_ii, 0).
Eigen::VectorXd sigmas(const Eigen::MatrixXd& P) { return P.diagonal().cwiseMax(0.0).cwiseSqrt(); }

}  // namespace

std::vector<std::string> component_labels(const core::StateLayout& layout) {
  return core::component_labels(core::result_blocks(layout));
}

core::ResultLayouts result_layouts(const LinCovResults& r) {
  return {core::result_blocks(r.truth_layout), core::result_blocks(r.nav_layout),
          core::result_blocks(r.report_layout), r.dv_labels};
}

namespace {

/// √(1 + ΔC_ii / C_ii) per component (NaN where C_ii is not positive): the σ ratio the
/// second-order terms predict (LinCovResults::second_order).
Eigen::VectorXd predicted_ratio(const Eigen::MatrixXd& C, const Eigen::MatrixXd& dC) {
  Eigen::VectorXd out(C.rows());
  for (Eigen::Index i = 0; i < C.rows(); ++i) {
    out(i) = C(i, i) > 0.0 ? predicted_sigma_ratio(C(i, i), dC(i, i))
                           : std::numeric_limits<double>::quiet_NaN();
  }
  return out;
}

/// lincov.json validity.predicted_sigma_ratio (docs/outputs.md).
json predicted_ratio_json(const LinCovResults& r) {
  json keys = json::array();
  for (std::size_t k = 0; k < r.key_times.size() && k < r.second_order.key_times.size(); ++k) {
    const core::CovarianceSet& c = r.key_times[k].stats;
    const core::CovarianceSet& d = r.second_order.key_times[k].stats;
    json entry = {{"name", r.key_times[k].name}, {"t_s", r.key_times[k].t_s}};
    for (core::Statistic q : core::kSampleStatistics) {
      entry[std::string(to_string(q))] =
          core::vector_json<json>(predicted_ratio(core::covariance(c, q, core::Space::kReport),
                                                  core::covariance(d, q, core::Space::kReport)));
    }
    keys.push_back(std::move(entry));
  }
  json maneuvers = json::array();
  for (std::size_t m = 0; m < r.maneuvers.size() && m < r.second_order.maneuvers.size(); ++m) {
    const core::ManeuverResultStats& c = r.maneuvers[m];
    const core::ManeuverResultStats& d = r.second_order.maneuvers[m];
    maneuvers.push_back(
        {{"name", c.name},
         {"t_s", c.t_s},
         {"labels", r.dv_labels},
         {"commanded",
          core::vector_json<json>(predicted_ratio(c.dv_commanded_cov, d.dv_commanded_cov))},
         {"applied",
          core::vector_json<json>(predicted_ratio(c.dv_applied_cov, d.dv_applied_cov))}});
  }
  return {{"components", component_labels(r.report_layout)},
          {"key_times", std::move(keys)},
          {"maneuvers", std::move(maneuvers)}};
}

}  // namespace

json lincov_json(const LinCovResults& r, const core::ResultsJsonOptions& options) {
  json doc;
  doc["format"] = kLinCovJsonFormat;
  doc["format_version"] = kLinCovJsonVersion;
  doc["system"] = r.system_name;
  doc["timing_s"] = r.timing_s;
  doc["jacobian_source"] = to_string(r.jacobian_source);
  doc["coordinates"] = to_string(r.coordinates);
  doc["step_evaluation"] = to_string(r.step_evaluation);
  doc["steps"] = r.steps;
  doc["exponentials"] = r.exponentials;
  core::put_engine_results(doc, r, result_layouts(r), options);
  if (!r.augmented.empty()) {
    const std::vector<core::ResultBlock> blocks = core::result_blocks(r.augmented_layout);
    json keys = json::array();
    for (std::size_t k = 0; k < r.augmented.size() && k < r.key_times.size(); ++k) {
      keys.push_back({{"name", r.key_times[k].name},
                      {"t_s", r.key_times[k].t_s},
                      {"C_A", core::statistic_entry_json<json>("augmented", nullptr,
                                                               r.augmented[k].C_A, blocks)}});
    }
    doc["augmented"] = {{"components", core::component_labels(blocks)},
                        {"key_times", std::move(keys)}};
  }
  if (!r.validity.empty()) {
    json events = json::array();
    const std::vector<std::string> names = component_labels(r.truth_layout);
    for (const ValidityEvent& e : r.validity) {
      if (e.kind == ValidityEvent::Kind::kPropagation) {
        // One per covariance step: the largest component only (docs/outputs.md).
        events.push_back({{"kind", to_string(e.kind)},
                          {"name", e.name},
                          {"t_s", e.t_s},
                          {"argument", to_string(e.argument)},
                          {"max_index", e.max_index},
                          {"component", e.max_component >= 0 && static_cast<std::size_t>(
                                                                    e.max_component) < names.size()
                                            ? json(names[e.max_component])
                                            : json(nullptr)}});
        continue;
      }
      events.push_back({{"kind", to_string(e.kind)},
                        {"name", e.name},
                        {"t_s", e.t_s},
                        {"argument", to_string(e.argument)},
                        {"index", core::vector_json<json>(e.index)},
                        {"bias", core::vector_json<json>(e.bias)},
                        {"sigma", core::vector_json<json>(e.sigma)},
                        {"max_index", e.max_index}});
    }
    doc["validity"] = {{"threshold", kValidityThreshold}, {"events", std::move(events)}};
    if (!r.second_order.key_times.empty()) {
      doc["validity"]["predicted_sigma_ratio"] = predicted_ratio_json(r);
    }
  }
  return doc;
}

core::EngineResultsRead lincov_results_from_json(const json& doc) {
  const std::string file = "lincov.json";
  const bool ours = doc.is_object() && doc.contains("format") &&
                    doc.at("format") == kLinCovJsonFormat && doc.contains("format_version");
  if (!ours || doc.at("format_version") != kLinCovJsonVersion) {
    throw std::invalid_argument(
        file + ": format " +
        (ours ? doc.at("format").dump() + " version " + doc.at("format_version").dump()
              : std::string("unknown")) +
        ", expected \"" + kLinCovJsonFormat + "\" version " + std::to_string(kLinCovJsonVersion));
  }
  return core::engine_results_from_json(doc, file);
}

core::EngineResultsRead read_lincov_json(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + file.string());
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error(file.string() + ": not valid JSON: " + e.what());
  }
  return lincov_results_from_json(j);
}

namespace {

/// The sources of validity events in first-seen order ("star_camera", ..., "maneuver").
std::vector<std::string> validity_sources(const LinCovResults& r) {
  std::vector<std::string> out;
  for (const ValidityEvent& e : r.validity) {
    const std::string src = e.kind == ValidityEvent::Kind::kManeuver ? "maneuver" : e.name;
    if (std::find(out.begin(), out.end(), src) == out.end()) out.push_back(src);
  }
  return out;
}

}  // namespace

std::string lincov_history_csv(const LinCovResults& r) {
  const std::vector<std::string> labels = component_labels(r.report_layout);
  std::ostringstream out;
  out << "t_s";
  for (core::Statistic q : core::kCovarianceStatistics) {
    for (const std::string& l : labels) out << "," << to_string(q) << "." << l << "_3sigma";
  }
  const std::vector<std::string> sources = validity_sources(r);
  for (const std::string& src : sources) out << ",validity." << src << "_max";
  out << "\n";
  char buf[40];
  auto put = [&](double x) {
    std::snprintf(buf, sizeof buf, "%.17g", x);
    out << buf;
  };
  double t_prev = -std::numeric_limits<double>::infinity();
  for (const core::GridPointResult& g : r.grid) {
    put(g.t_s);
    for (core::Statistic q : core::kCovarianceStatistics) {
      const Eigen::VectorXd s = 3.0 * sigmas(core::covariance(g, q));
      for (Eigen::Index i = 0; i < s.size(); ++i) {
        out << ",";
        put(s(i));
      }
    }
    // The largest index of each source's events since the previous grid point (0: none).
    for (const std::string& src : sources) {
      double worst = 0.0;
      for (const ValidityEvent& e : r.validity) {
        const std::string es = e.kind == ValidityEvent::Kind::kManeuver ? "maneuver" : e.name;
        if (es == src && e.t_s > t_prev + core::kTimeTolerance_s &&
            e.t_s <= g.t_s + core::kTimeTolerance_s) {
          worst = std::max(worst, e.max_index);
        }
      }
      out << ",";
      put(worst);
    }
    t_prev = g.t_s;
    out << "\n";
  }
  return out.str();
}

LinCovOutputText lincov_output_text(const LinCovResults& results) {
  // dump(1): the form finish_outputs() stamps the provenance into without parsing the file.
  return {lincov_json(results).dump(1) + "\n", lincov_history_csv(results)};
}

void write_lincov_outputs(const LinCovResults& results, const std::filesystem::path& out_dir) {
  write_lincov_outputs(lincov_output_text(results), out_dir);
}

void write_lincov_outputs(const LinCovOutputText& text, const std::filesystem::path& out_dir) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) {
    throw std::runtime_error("LinCov: cannot create folder " + out_dir.string() + ": " +
                             ec.message());
  }
  write_file_atomically(out_dir / "lincov.json", text.json);
  write_file_atomically(out_dir / "lincov_history.csv", text.history_csv);
}

}  // namespace lincov_mc::lincov
