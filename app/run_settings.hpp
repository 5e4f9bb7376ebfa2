#pragma once

/// @file
/// The provenance of a run that flies a scenario (docs/outputs.md, "Provenance"): the command,
/// the scenario file and every effective setting. The command line and the Python module
/// (python/) stamp the same settings, so a run made by either is merged, compared and resumed
/// by the other.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "lincov_mc/core/provenance.hpp"
#include "lincov_mc/core/scenario.hpp"

namespace lincov_mc::app {

/// The checked settings every run of a scenario has.
struct RunSettings {
  std::string filter;        ///< `--filter` as given ("": the scenario's)
  double error_scale = 1.0;  ///< `--error-scale`
  int study_index = -1;      ///< `--study-index` (-1: none)
  bool autodiff = false;     ///< `--autodiff`
  bool validity = false;     ///< `--validity`
};

/// The Monte Carlo's settings.
struct MonteCarloSettings {
  std::uint64_t seed = 1;
  long first_sample = 0;
  long end_sample = 0;
  int threads = 0;
  std::string store = "keytimes";
  long max_failures = -1;
  double checkpoint_every_s = 30.0;
  bool resumed = false;
};

/// The provenance of a run of `command` on `scenario` (read from `scenario_file`).
core::Provenance run_provenance(const std::string& command, const std::vector<std::string>& argv,
                                const std::filesystem::path& scenario_file, const RunSettings& s,
                                const core::Scenario& scenario);

/// Adds the Monte Carlo's settings to `p`.
void add_montecarlo_settings(core::Provenance& p, const MonteCarloSettings& s);

}  // namespace lincov_mc::app
