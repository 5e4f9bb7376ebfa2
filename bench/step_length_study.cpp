// Step-length study of LinCov on a 6-DOF scenario (docs/lincov.md "Step length and evaluation"):
// the scenario's covariance_step_s (LinCov's step, and the flight filter's P̂ step in both
// engines) and the step evaluation (Jacobians at the step start, or the midpoint average) varied,
// each run against the finest midpoint run.
//
//   build/bench/step_length_study --scenario scenarios/example_a.toml
//       [--runs 0.25:midpoint,0.5:midpoint,1:midpoint,2:midpoint,5:midpoint,1:start,2:start]
//
// The first run is the reference. Per run: the CPU time of run_lincov(), and the largest relative
// difference from the reference of the 3σ of every report block's D_true and P_true at every key
// time and of every maneuver's applied Δv (chaser-frame components), with where it is; then the
// largest over the arrival position D_true alone (the report's first block at the planned
// maneuver's arrival, if the scenario plans: the plan's requirement) and over the Δv alone. Rows
// whose reference σ is below 1e-9 of their block's largest σ are left out (zero by construction,
// e.g. a velocity after a null-velocity burn).

#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "lincov_mc/core/allocator.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/core/statistic.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/systems/rendezvous_scenario.hpp"

namespace {

using lincov_mc::lincov::StepEvaluation;

struct Run {
  double step_s;
  StepEvaluation evaluation;
};

/// Every compared 3σ of a run, keyed by where it is ("arrival- D_true rel.q[1]", "dv arrival[1]").
std::map<std::string, double> figures(const lincov_mc::lincov::LinCovResults& r) {
  std::map<std::string, double> out;
  const lincov_mc::core::StateLayout& layout = r.report_layout;
  for (const lincov_mc::core::KeyTimeResult& k : r.key_times) {
    for (lincov_mc::core::Statistic q :
         {lincov_mc::core::Statistic::kDTrue, lincov_mc::core::Statistic::kPTrue}) {
      const Eigen::MatrixXd& C =
          lincov_mc::core::covariance(k.stats, q, lincov_mc::core::Space::kReport);
      for (const lincov_mc::core::StateBlock& b : layout.blocks()) {
        double largest = 0.0;
        for (int i = 0; i < b.error_size; ++i) {
          largest = std::max(largest, C(b.error_offset + i, b.error_offset + i));
        }
        for (int i = 0; i < b.error_size; ++i) {
          const double v = C(b.error_offset + i, b.error_offset + i);
          if (v <= 1e-18 * largest || v <= 0.0) continue;
          out[k.name + " " + std::string(to_string(q)) + " " + b.name + "[" + std::to_string(i) +
              "]"] = 3.0 * std::sqrt(v);
        }
      }
    }
  }
  for (const lincov_mc::core::ManeuverResultStats& m : r.maneuvers) {
    for (Eigen::Index i = 0; i < m.dv_applied_cov.rows(); ++i) {
      out["dv " + m.name + "[" + std::to_string(i) + "]"] = 3.0 * std::sqrt(m.dv_applied_cov(i, i));
    }
  }
  return out;
}

double cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::vector<Run> parse_runs(const std::string& text) {
  std::vector<Run> runs;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const std::size_t colon = item.find(':');
    const std::string how = colon == std::string::npos ? "midpoint" : item.substr(colon + 1);
    runs.push_back({std::stod(item.substr(0, colon)),
                    how == "start" ? StepEvaluation::kStart : StepEvaluation::kMidpoint});
  }
  return runs;
}

}  // namespace

int main(int argc, char** argv) {
  lincov_mc::core::keep_freed_memory();
  std::string file = "scenarios/example_a.toml";
  std::string runs_text =
      "0.25:midpoint,0.5:midpoint,1:midpoint,2:midpoint,5:midpoint,1:start,2:start";
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--scenario") == 0) file = argv[i + 1];
    if (std::strcmp(argv[i], "--runs") == 0) runs_text = argv[i + 1];
  }
  const lincov_mc::core::Scenario scenario = lincov_mc::systems::load_scenario(file);
  const std::vector<Run> runs = parse_runs(runs_text);
  // The plan figures: the arrival position (first report block at the planned maneuver's
  // arrival) and every Δv.
  std::optional<double> arrival_t_s;
  if (scenario.planning) {
    arrival_t_s = scenario.maneuvers.at(scenario.planning->maneuver_index).arrival_t_s;
  }
  std::printf("%s (%s): relative difference of every 3σ from the first run\n",
              scenario.info.name.c_str(), file.c_str());
  std::printf(
      "| step [s] | evaluation | steps | CPU [s] | worst | where | arrival position | Δv |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  std::map<std::string, double> reference;
  std::string arrival_prefix;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    lincov_mc::core::Scenario s = scenario;
    s.simulation.covariance_step_s = runs[r].step_s;
    const auto system = lincov_mc::systems::make_rendezvous_system(s, std::nullopt);
    lincov_mc::lincov::LinCovOptions options;
    options.step_evaluation = runs[r].evaluation;
    const double c0 = cpu_s();
    const lincov_mc::lincov::LinCovResults result = lincov_mc::lincov::run_lincov(*system, options);
    const double cpu = cpu_s() - c0;
    const std::map<std::string, double> f = figures(result);
    if (r == 0) {
      reference = f;
      for (const lincov_mc::core::KeyTimeResult& k : result.key_times) {
        if (arrival_t_s && k.t_s == *arrival_t_s) {
          arrival_prefix = k.name + " D_true " + result.report_layout.blocks().front().name + "[";
          break;
        }
      }
    }
    double worst = 0.0, arrival_worst = 0.0, dv_worst = 0.0;
    std::string where = "-";
    for (const auto& [key, ref] : reference) {
      const auto it = f.find(key);
      const double v = it == f.end() ? 0.0 : it->second;
      const double d = std::abs(v - ref) / ref;
      if (d > worst) {
        worst = d;
        where = key;
      }
      if (key.rfind("dv ", 0) == 0) dv_worst = std::max(dv_worst, d);
      if (!arrival_prefix.empty() && key.rfind(arrival_prefix, 0) == 0) {
        arrival_worst = std::max(arrival_worst, d);
      }
    }
    char arrival[32] = "-";
    if (!arrival_prefix.empty()) std::snprintf(arrival, sizeof arrival, "%.2e", arrival_worst);
    std::printf("| %g | %s | %ld | %.3f | %.2e | %s | %s | %.2e |\n", runs[r].step_s,
                lincov_mc::lincov::to_string(runs[r].evaluation).c_str(), result.steps, cpu, worst,
                where.c_str(), arrival, dv_worst);
    std::fflush(stdout);
  }
  return 0;
}
