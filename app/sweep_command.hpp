#pragma once

/// @file
/// `lincov-mc sweep SCENARIO --set KEY=VALUES [--set KEY2=VALUES] [--plan] [--output O]...`:
/// the sweep of studies/sweep.hpp on the scenario's system (docs/sweeps.md), its table on stdout,
/// sweep.json, sweep.csv, report.html, summary.md and `sweep/<i>/` in the output folder.

#include <string>
#include <vector>

#include "lincov_mc/core/provenance.hpp"
#include "system_factory.hpp"

namespace lincov_mc::app {

/// What `sweep` is asked to do (the numbers already checked, as for `plan`).
struct SweepCommand {
  std::string scenario;              ///< scenario file
  std::string out_dir;               ///< output folder
  std::vector<std::string> sets;     ///< `--set KEY=VALUES`, one or two
  std::vector<std::string> outputs;  ///< `--output`, LinCov sweeps ("": the defaults)
  bool plan = false;                 ///< `--plan`: the plan at each point instead of LinCov
  int threads = 0;                   ///< `--threads` (0: all cores)
  SystemRequest request;             ///< --filter, --error-scale
  bool autodiff = false;             ///< --autodiff
  bool force = false;                ///< --force
  core::Provenance provenance;       ///< the run's (the sweep's settings are added)
};

/// Runs `sweep`; @return the exit status (0).
/// @throws core::InputError for bad input — a malformed `--set` or `--output`, a key that is not
///   a number in the file, a value any point's scenario refuses — before anything runs or is
///   written.
int run_sweep_command(const SweepCommand& command);

}  // namespace lincov_mc::app
