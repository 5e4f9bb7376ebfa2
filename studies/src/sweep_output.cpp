// sweep.json, sweep.csv, summary.md and each point's results (sweep_output.hpp).

#include "lincov_mc/studies/sweep_output.hpp"

#include <fmt/format.h>

#include <cmath>
#include <sstream>

#include "lincov_mc/core/atomic_file.hpp"
#include "lincov_mc/core/text_escape.hpp"
#include "lincov_mc/lincov/lincov_output.hpp"

namespace lincov_mc::studies {

namespace {

using Json = nlohmann::ordered_json;

Json number_or_null(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

/// A number as CSV text: shortest round-trip form; empty when undefined.
std::string csv_number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : ""; }

/// A CSV field, quoted when it holds a separator or a quote.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

std::filesystem::path point_dir(std::size_t i) {
  return std::filesystem::path("sweep") / std::to_string(i);
}

Json sweep_json(const SweepResult& sweep) {
  Json axes = Json::array();
  for (const SweepAxis& a : sweep.request.axes) {
    axes.push_back({{"key", a.key},
                    {"values", a.values},
                    {"spacing", spacing_name(a.spacing)},
                    {"set", a.text}});
  }
  Json columns = Json::array();
  for (const SweepColumn& c : sweep.columns) {
    columns.push_back({{"name", c.name},
                       {"unit", c.unit},
                       {"group", c.group},
                       {"label", c.label},
                       {"title", c.title},
                       {"requirement", c.requirement}});
  }
  Json points = Json::array();
  for (std::size_t i = 0; i < sweep.points.size(); ++i) {
    const SweepPointResult& p = sweep.points[i];
    Json values;
    for (std::size_t a = 0; a < sweep.request.axes.size(); ++a) {
      values[sweep.request.axes[a].key] = p.values[a];
    }
    Json outputs;
    for (std::size_t c = 0; c < sweep.columns.size(); ++c) {
      outputs[sweep.columns[c].name] = number_or_null(p.outputs[c]);
    }
    Json j = {{"index", p.index},
              {"values", values},
              {"dir", point_dir(i).generic_string()},
              {"arrival_key_time", p.arrival_key_time},
              {"requirement_sigma3_m", number_or_null(p.requirement_sigma3_m)},
              {"outputs", outputs},
              {"run_time_s", p.run_time_s}};
    if (sweep.request.engine == SweepEngine::kPlan) {
      j["selected"] = p.selected ? Json(*p.selected) : Json(nullptr);
    }
    points.push_back(std::move(j));
  }
  return {{"format", "lincov-mc sweep"},
          {"format_version", kSweepJsonVersion},
          {"scenario", sweep.scenario},
          {"engine", engine_name(sweep.request.engine)},
          {"axes", axes},
          {"grid_order", "row-major: the first axis varies slowest"},
          {"columns", columns},
          {"definitions",
           {{"arrival",
             "D_true 3-sigma of report block rel.r (LVLH: downrange, crosstrack, altitude) at "
             "arrival_key_time: the first key time at the arrival of the [planning] maneuver's "
             "cw_target, else of the first cw_target, else the last key time"},
            {"total_dv_sigma3_m_s",
             "sum of every maneuver's 3-sigma applied-dv cost, as plan.json's total (docs/"
             "planning.md)"},
            {"KEYTIME.MATRIX.BLOCK.COMPONENT_sigma3",
             "3*sqrt of the diagonal of the report-block covariance MATRIX at key time KEYTIME"},
            {"requirement_sigma3_m",
             "3 x [planning] arrival_position_dispersion_sigma_m; null "
             "without [planning]"},
            {"selected", "plan sweeps: the option the plan selects, null if none meets"}}},
          {"threads", sweep.threads},
          {"timing_s", sweep.timing_s},
          {"points", points}};
}

std::string sweep_csv(const SweepResult& sweep) {
  std::ostringstream out;
  const std::vector<SweepAxis>& axes = sweep.request.axes;
  std::vector<std::string> header;
  for (std::size_t a = 0; a < axes.size(); ++a) header.push_back(fmt::format("index{}", a));
  for (const SweepAxis& a : axes) header.push_back(a.key);
  for (const SweepColumn& c : sweep.columns) header.push_back(c.name);
  header.push_back("requirement_sigma3_m");
  const bool plan = sweep.request.engine == SweepEngine::kPlan;
  if (plan) header.push_back("selected");
  for (std::size_t i = 0; i < header.size(); ++i) out << (i ? "," : "") << csv_field(header[i]);
  out << "\n";
  for (const SweepPointResult& p : sweep.points) {
    std::vector<std::string> row;
    for (std::size_t k : p.index) row.push_back(std::to_string(k));
    for (double v : p.values) row.push_back(csv_number(v));
    for (double v : p.outputs) row.push_back(csv_number(v));
    row.push_back(csv_number(p.requirement_sigma3_m));
    if (plan) row.push_back(csv_field(p.selected.value_or("")));
    for (std::size_t i = 0; i < row.size(); ++i) out << (i ? "," : "") << row[i];
    out << "\n";
  }
  return out.str();
}

std::string sweep_markdown(const SweepResult& sweep) {
  std::ostringstream md;
  const std::vector<SweepAxis>& axes = sweep.request.axes;
  md << "# Sweep: " << core::escape_markdown(sweep.scenario) << "\n\n";
  md << engine_name(sweep.request.engine) << " at " << sweep.points.size() << " points of ";
  for (std::size_t a = 0; a < axes.size(); ++a) {
    md << (a ? " × " : "") << "`" << axes[a].key << "` (" << axes[a].values.size() << ", "
       << spacing_name(axes[a].spacing) << ")";
  }
  md << fmt::format("; {} threads, {:.2f} s.\n\n", sweep.threads, sweep.timing_s);
  md << "|";
  for (const SweepAxis& a : axes) md << " " << core::escape_markdown(a.key) << " |";
  if (sweep.request.engine == SweepEngine::kPlan) md << " selected |";
  for (const SweepColumn& c : sweep.columns) {
    md << " " << core::escape_markdown(c.name) << (c.unit.empty() ? "" : " [" + c.unit + "]")
       << " |";
  }
  md << "\n|";
  const std::size_t n =
      axes.size() + sweep.columns.size() + (sweep.request.engine == SweepEngine::kPlan ? 1 : 0);
  for (std::size_t i = 0; i < n; ++i) md << "---|";
  md << "\n";
  for (const SweepPointResult& p : sweep.points) {
    md << "|";
    for (double v : p.values) md << " " << fmt::format("{:g}", v) << " |";
    if (sweep.request.engine == SweepEngine::kPlan) {
      md << " " << core::escape_markdown(p.selected.value_or("none meets")) << " |";
    }
    for (double v : p.outputs)
      md << " " << (std::isfinite(v) ? fmt::format("{:.4g}", v) : "–") << " |";
    md << "\n";
  }
  return md.str();
}

void write_sweep_outputs(const SweepResult& sweep, const std::filesystem::path& dir) {
  for (std::size_t i = 0; i < sweep.points.size(); ++i) {
    const SweepPointResult& p = sweep.points[i];
    if (p.lincov) lincov::write_lincov_outputs(*p.lincov, dir / point_dir(i));
    if (p.plan) {
      std::filesystem::create_directories(dir / point_dir(i));
      core::write_file_atomically(dir / point_dir(i) / "plan.json",
                                  plan_json(*p.plan).dump(2) + "\n");
    }
  }
  core::write_file_atomically(dir / "sweep.json", sweep_json(sweep).dump(2) + "\n");
  core::write_file_atomically(dir / "sweep.csv", sweep_csv(sweep));
  core::write_file_atomically(dir / "summary.md", sweep_markdown(sweep));
  core::write_file_atomically(dir / "report.html", sweep_html(sweep));
}

}  // namespace lincov_mc::studies
