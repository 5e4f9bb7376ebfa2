#pragma once

/// @file
/// The scenario summary at the top of the reports `compare` and `plan` write.

#include <string>

#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/validation/report.hpp"

namespace lincov_mc::app {

/// File, description, program version, the scenario file's text, and the rows every report
/// shows: system, navigation filter (`filter`, the `--filter` value, overrides the scenario's
/// when not empty), duration, output grid step, integration step, LinCov Jacobians.
validation::ScenarioSummary scenario_summary(const core::Scenario& scenario,
                                             const std::string& filter, bool autodiff);

}  // namespace lincov_mc::app
