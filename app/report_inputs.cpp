#include "report_inputs.hpp"

#include <fstream>
#include <sstream>

#include "lincov_mc/core/version.hpp"

namespace lincov_mc::app {

validation::ScenarioSummary scenario_summary(const core::Scenario& scenario,
                                             const std::string& filter, bool autodiff) {
  validation::ScenarioSummary s;
  s.file = scenario.source_path.string();
  s.description = scenario.info.description;
  s.program_version = std::string("lincov-mc ") + lincov_mc::kVersion;
  const auto num = [](double x) {
    std::ostringstream t;
    t << x;
    return t.str();
  };
  std::string navigation_filter =
      !filter.empty() ? filter : std::string(core::to_string(scenario.info.filter));
  if (navigation_filter == core::to_string(core::FilterMode::kIekf)) {
    navigation_filter += " (" + std::to_string(scenario.info.iekf_iterations) + " iteration" +
                         (scenario.info.iekf_iterations == 1 ? "" : "s") + " per update)";
  }
  s.inputs = {
      {"system", scenario.info.system_name},
      {"navigation filter", navigation_filter},
      {"duration", num(scenario.timeline.duration_s) + " s"},
      {"output grid step", num(scenario.timeline.output_interval_s) + " s"},
      {"integration step", num(scenario.simulation.integration_step_s) + " s"},
      {"LinCov Jacobians", autodiff ? "Ceres autodiff" : "hand-written"},
  };
  std::ifstream in(scenario.source_path);
  std::ostringstream text;
  text << in.rdbuf();
  s.text = text.str();
  return s;
}

}  // namespace lincov_mc::app
