#pragma once

/// @file
/// `lincov-mc plan SCENARIO [--out DIR]`: the planning loop of studies/planning.hpp on the
/// scenario's system, its table on stdout, plan.json, report.html and summary.md in DIR.

#include <string>

#include "lincov_mc/core/provenance.hpp"
#include "system_factory.hpp"

namespace lincov_mc::app {

/// What `plan` is asked to do.
struct PlanCommand {
  std::string scenario;         ///< scenario file
  std::string out_dir;          ///< output folder
  SystemRequest request;        ///< --filter, --error-scale
  std::string filter;           ///< the --filter text as given ("" if none), for the report
  bool autodiff = false;        ///< --autodiff: Ceres autodiff Jacobians in every LinCov run
  bool force = false;           ///< --force: replace another run's outputs in out_dir
  core::Provenance provenance;  ///< how the run is made (stamped into every output)
  bool validity = false;        ///< --validity: each option's validity (studies::PlanValidity)
};

/// Runs `plan`; @return the exit status (0).
/// @throws core::InputError for bad input (a scenario without [planning], ...) before writing
///   anything.
int run_plan_command(const PlanCommand& command);

}  // namespace lincov_mc::app
