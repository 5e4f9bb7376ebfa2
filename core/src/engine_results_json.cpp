#include "lincov_mc/core/engine_results_json.hpp"

#include <stdexcept>
#include <string>
#include <vector>

#include "lincov_mc/core/eigen_json.hpp"
#include "lincov_mc/core/statistic.hpp"

namespace lincov_mc::core {

namespace {

/// The key of a statistic in a key time's entry: "D_true", …, "report_D_true", …
std::string statistic_key(Statistic q, Space space) {
  return (space == Space::kReport ? "report_" : "") + std::string(to_string(q));
}

/// The layout a statistic is expressed in, by name.
const char* layout_name(Statistic q, Space space) {
  return space == Space::kReport ? "report" : in_truth_coordinates(q) ? "truth" : "nav";
}

const std::vector<ResultBlock>& layout_blocks(const ResultLayouts& l, Statistic q, Space space) {
  return space == Space::kReport ? l.report : in_truth_coordinates(q) ? l.truth : l.nav;
}

template <class Json>
Json blocks_json(const std::vector<ResultBlock>& blocks) {
  Json a = Json::array();
  for (const ResultBlock& b : blocks) {
    Json bj;
    bj["name"] = b.name;
    bj["error_offset"] = b.error_offset;
    bj["error_size"] = b.error_size;
    a.push_back(std::move(bj));
  }
  return a;
}

/// {"reference", "mean", "sigma", "cov"} of one Δv.
template <class Json>
Json dv_json(const Eigen::VectorXd& reference, const Eigen::VectorXd& mean,
             const Eigen::MatrixXd& cov) {
  Json j;
  j["reference"] = vector_json<Json>(reference);
  j["mean"] = vector_json<Json>(mean);
  j["sigma"] = sigma_json<Json>(cov);
  j["cov"] = matrix_json<Json>(cov);
  return j;
}

// --- Reading ------------------------------------------------------------------------------------

template <class Json>
const Json& at(const Json& j, const std::string& key, const std::string& file) {
  if (!j.is_object() || !j.contains(key)) {
    throw std::invalid_argument(file + ": missing field \"" + key + "\"");
  }
  return j.at(key);
}

template <class Json>
const Json& array_at(const Json& j, const std::string& key, const std::string& file) {
  const Json& a = at(j, key, file);
  if (!a.is_array()) throw std::invalid_argument(file + ": \"" + key + "\" must be an array");
  return a;
}

template <class Json>
std::string string_at(const Json& j, const std::string& key, const std::string& file) {
  const Json& s = at(j, key, file);
  if (!s.is_string()) throw std::invalid_argument(file + ": \"" + key + "\" must be a string");
  return s.template get<std::string>();
}

template <class Json>
int int_at(const Json& j, const std::string& key, const std::string& file) {
  const Json& n = at(j, key, file);
  if (!n.is_number_integer()) {
    throw std::invalid_argument(file + ": \"" + key + "\" must be an integer");
  }
  return n.template get<int>();
}

template <class Json>
std::vector<ResultBlock> read_blocks(const Json& a, const std::string& file) {
  if (!a.is_array()) throw std::invalid_argument(file + ": a layout must be an array of blocks");
  std::vector<ResultBlock> out;
  for (const Json& b : a) {
    out.push_back({string_at(b, "name", file), int_at(b, "error_offset", file),
                   int_at(b, "error_size", file)});
  }
  return out;
}

template <class Json>
std::vector<std::string> read_strings(const Json& a, const std::string& key,
                                      const std::string& file) {
  std::vector<std::string> out;
  for (const Json& s : array_at(a, key, file)) {
    if (!s.is_string()) throw std::invalid_argument(file + ": \"" + key + "\" must hold strings");
    out.push_back(s.template get<std::string>());
  }
  return out;
}

}  // namespace

std::vector<ResultBlock> result_blocks(const StateLayout& layout) {
  std::vector<ResultBlock> out;
  for (const StateBlock& b : layout.blocks()) out.push_back({b.name, b.error_offset, b.error_size});
  return out;
}

std::vector<std::string> component_labels(const std::vector<ResultBlock>& blocks) {
  std::vector<std::string> labels;
  for (const ResultBlock& b : blocks) {
    if (b.error_size == 1) {
      labels.push_back(b.name);
    } else {
      for (int i = 0; i < b.error_size; ++i) {
        labels.push_back(b.name + "[" + std::to_string(i) + "]");
      }
    }
  }
  return labels;
}

template <class Json>
Json statistic_entry_json(const std::string& layout, const Eigen::VectorXd* mean,
                          const Eigen::MatrixXd& cov, const std::vector<ResultBlock>& blocks) {
  Json j;
  j["layout"] = layout;
  if (mean != nullptr) j["mean"] = vector_json<Json>(*mean);
  j["cov"] = matrix_json<Json>(cov);
  j["sigma"] = sigma_json<Json>(cov);
  Json by_block = Json::object();
  for (const ResultBlock& b : blocks) {
    if (b.error_offset + b.error_size > cov.rows()) continue;
    Json bj;
    if (mean != nullptr && b.error_offset + b.error_size <= mean->size()) {
      bj["mean"] = vector_json<Json>(mean->segment(b.error_offset, b.error_size));
    }
    const Eigen::MatrixXd sub =
        cov.block(b.error_offset, b.error_offset, b.error_size, b.error_size);
    bj["cov"] = matrix_json<Json>(sub);
    bj["sigma"] = sigma_json<Json>(sub);
    by_block[b.name] = std::move(bj);
  }
  j["blocks"] = std::move(by_block);
  return j;
}

template <class Json>
void put_engine_results(Json& doc, const EngineResults& r, const ResultLayouts& layouts,
                        const ResultsJsonOptions& options) {
  doc["engine"] = r.engine;
  Json lj;
  lj["truth"] = blocks_json<Json>(layouts.truth);
  lj["nav"] = blocks_json<Json>(layouts.nav);
  lj["report"] = blocks_json<Json>(layouts.report);
  doc["layouts"] = std::move(lj);
  doc["dv_labels"] = layouts.dv_labels;

  Json keys = Json::array();
  for (const KeyTimeResult& k : r.key_times) {
    Json kj;
    kj["name"] = k.name;
    kj["t_s"] = k.t_s;
    for (Space space : {Space::kState, Space::kReport}) {
      for (Statistic q : kCovarianceStatistics) {
        kj[statistic_key(q, space)] = statistic_entry_json<Json>(
            layout_name(q, space), mean(k.stats, q, space), covariance(k.stats, q, space),
            layout_blocks(layouts, q, space));
      }
    }
    keys.push_back(std::move(kj));
  }
  doc["key_times"] = std::move(keys);

  Json maneuvers = Json::array();
  for (const ManeuverResultStats& m : r.maneuvers) {
    Json mj;
    mj["name"] = m.name;
    mj["t_s"] = m.t_s;
    mj["labels"] = layouts.dv_labels;
    mj["commanded"] =
        dv_json<Json>(m.dv_commanded_reference, m.dv_commanded_mean, m.dv_commanded_cov);
    mj["applied"] = dv_json<Json>(m.dv_applied_reference, m.dv_applied_mean, m.dv_applied_cov);
    maneuvers.push_back(std::move(mj));
  }
  doc["maneuvers"] = std::move(maneuvers);

  Json t = Json::array();
  for (const GridPointResult& g : r.grid) t.push_back(g.t_s);
  Json sigma = Json::object();
  Json cov = Json::object();
  for (Statistic q : kCovarianceStatistics) {
    Json s_q = Json::array();
    Json c_q = Json::array();
    for (const GridPointResult& g : r.grid) {
      s_q.push_back(sigma_json<Json>(covariance(g, q)));
      if (options.grid_covariances) c_q.push_back(matrix_json<Json>(covariance(g, q)));
    }
    sigma[statistic_key(q, Space::kReport)] = std::move(s_q);
    if (options.grid_covariances) cov[statistic_key(q, Space::kReport)] = std::move(c_q);
  }
  Json grid;
  grid["t_s"] = std::move(t);
  grid["components"] = component_labels(layouts.report);
  grid["sigma"] = std::move(sigma);
  if (options.grid_covariances) grid["cov"] = std::move(cov);
  doc["grid"] = std::move(grid);
}

template <class Json>
EngineResultsRead engine_results_from_json(const Json& doc, const std::string& file) {
  EngineResultsRead out;
  out.results.engine = string_at(doc, "engine", file);
  const Json& layouts = at(doc, "layouts", file);
  out.layouts.truth = read_blocks(at(layouts, "truth", file), file);
  out.layouts.nav = read_blocks(at(layouts, "nav", file), file);
  out.layouts.report = read_blocks(at(layouts, "report", file), file);
  out.layouts.dv_labels = read_strings(doc, "dv_labels", file);

  for (const Json& kj : array_at(doc, "key_times", file)) {
    KeyTimeResult k;
    k.name = string_at(kj, "name", file);
    k.t_s = number_from_json(at(kj, "t_s", file), file);
    for (Space space : {Space::kState, Space::kReport}) {
      for (Statistic q : kCovarianceStatistics) {
        const std::string key = statistic_key(q, space);
        const Json& s = at(kj, key, file);
        const std::string what = file + ": key time \"" + k.name + "\" " + key;
        if (Eigen::VectorXd* m = mean(k.stats, q, space)) {
          *m = vector_from_json(at(s, "mean", what), what);
        }
        covariance(k.stats, q, space) = matrix_from_json(at(s, "cov", what), what);
      }
    }
    out.results.key_times.push_back(std::move(k));
  }

  for (const Json& mj : array_at(doc, "maneuvers", file)) {
    ManeuverResultStats m;
    m.name = string_at(mj, "name", file);
    m.t_s = number_from_json(at(mj, "t_s", file), file);
    const std::string what = file + ": maneuver \"" + m.name + "\"";
    const Json& com = at(mj, "commanded", what);
    const Json& app = at(mj, "applied", what);
    m.dv_commanded_reference = vector_from_json(at(com, "reference", what), what);
    m.dv_commanded_mean = vector_from_json(at(com, "mean", what), what);
    m.dv_commanded_cov = matrix_from_json(at(com, "cov", what), what);
    m.dv_applied_reference = vector_from_json(at(app, "reference", what), what);
    m.dv_applied_mean = vector_from_json(at(app, "mean", what), what);
    m.dv_applied_cov = matrix_from_json(at(app, "cov", what), what);
    out.results.maneuvers.push_back(std::move(m));
  }

  const Json& grid = at(doc, "grid", file);
  const Json& gt = array_at(grid, "t_s", file + ": grid");
  out.grid_covariances = grid.is_object() && grid.contains("cov");
  for (std::size_t k = 0; k < gt.size(); ++k) {
    GridPointResult g;
    g.t_s = number_from_json(gt[k], file + ": grid t_s");
    if (out.grid_covariances) {
      for (Statistic q : kCovarianceStatistics) {
        const std::string key = statistic_key(q, Space::kReport);
        const std::string what = file + ": grid cov " + key;
        const Json& series = array_at(grid.at("cov"), key, file + ": grid cov");
        if (series.size() != gt.size()) {
          throw std::invalid_argument(what + ": " + std::to_string(series.size()) +
                                      " matrices for " + std::to_string(gt.size()) + " times");
        }
        covariance(g, q) = matrix_from_json(series[k], what);
      }
    }
    out.results.grid.push_back(std::move(g));
  }
  return out;
}

template nlohmann::json statistic_entry_json<nlohmann::json>(const std::string&,
                                                             const Eigen::VectorXd*,
                                                             const Eigen::MatrixXd&,
                                                             const std::vector<ResultBlock>&);
template nlohmann::ordered_json statistic_entry_json<nlohmann::ordered_json>(
    const std::string&, const Eigen::VectorXd*, const Eigen::MatrixXd&,
    const std::vector<ResultBlock>&);
template void put_engine_results<nlohmann::json>(nlohmann::json&, const EngineResults&,
                                                 const ResultLayouts&, const ResultsJsonOptions&);
template void put_engine_results<nlohmann::ordered_json>(nlohmann::ordered_json&,
                                                         const EngineResults&, const ResultLayouts&,
                                                         const ResultsJsonOptions&);
template EngineResultsRead engine_results_from_json<nlohmann::json>(const nlohmann::json&,
                                                                    const std::string&);
template EngineResultsRead engine_results_from_json<nlohmann::ordered_json>(
    const nlohmann::ordered_json&, const std::string&);

}  // namespace lincov_mc::core
