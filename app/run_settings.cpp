#include "run_settings.hpp"

#include "lincov_mc/montecarlo/montecarlo_json.hpp"

namespace lincov_mc::app {

core::Provenance run_provenance(const std::string& command, const std::vector<std::string>& argv,
                                const std::filesystem::path& scenario_file, const RunSettings& s,
                                const core::Scenario& scenario) {
  core::Provenance p = core::make_provenance(command, argv, scenario_file.string());
  p.settings["format"] = montecarlo::kMonteCarloFormat;
  p.settings["system"] = scenario.info.system_name;
  p.settings["scenario_name"] = scenario.info.name;
  p.settings["filter"] =
      s.filter.empty() ? std::string(core::to_string(scenario.info.filter)) : s.filter;
  p.settings["error_scale"] = s.error_scale;
  p.settings["study_index"] = s.study_index;
  p.settings["jacobians"] = s.autodiff ? "autodiff" : "hand-written";
  p.settings["validity"] = s.validity;
  return p;
}

void add_montecarlo_settings(core::Provenance& p, const MonteCarloSettings& s) {
  p.settings["seed"] = s.seed;
  p.settings["sample_range"] = {s.first_sample, s.end_sample};
  p.settings["threads"] = s.threads;
  p.settings["store"] = s.store;
  p.settings["max_failures"] = s.max_failures;
  p.settings["checkpoint_every_s"] = s.checkpoint_every_s;
  if (s.resumed) p.settings["resumed"] = true;
}

}  // namespace lincov_mc::app
