#pragma once

/// @file
/// The sweep (docs/sweeps.md; `lincov-mc sweep`): LinCov — or the plan (studies/planning.hpp) —
/// at every point of a 1-D or 2-D grid of scenario values (sweep_grid.hpp), each point's scenario
/// the file with the point's values applied (core::ScenarioOverride) before validation.
///
/// prepare_sweep() loads and validates every point's scenario and builds its system before
/// anything runs: a bad key or value stops the sweep there, naming the key and the value.
/// run_sweep() then runs the points in parallel (oneTBB, one task per point); each point's
/// computation is the same as alone, so the results do not depend on the thread count.
///
/// What a point reports (its "columns"; docs/sweeps.md, "Outputs"):
/// - LinCov sweeps, by `--output` (default `arrival` and `dv`):
///   - `arrival`: D_true 3σ of the relative position (report block `rel.r`, LVLH) per axis and
///     on the largest axis, at the arrival key time — the first key time at the arrival time of
///     the [planning] maneuver's cw_target, else of the first cw_target, else the last key time;
///   - `dv`: the total 3σ Δv, the sum of every maneuver's 3σ Δv cost (option_figures(),
///     the plan's definition);
///   - `KEYTIME:MATRIX:BLOCK`: the 3σ of each component of a report block at a key time from
///     one of D_true, D_nav, P_true, P_hat.
/// - plan sweeps (`--plan`): the selected option, its total 3σ Δv, the least largest-axis arrival
///   3σ of the options, and each option's total 3σ Δv and largest-axis arrival 3σ.

#include <cstddef>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lincov_mc/core/closed_loop_system.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/core/statistic.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/studies/planning.hpp"
#include "lincov_mc/studies/sweep_grid.hpp"

namespace lincov_mc::studies {

/// Version of the sweep.json format (bumped on any incompatible change).
inline constexpr int kSweepJsonVersion = 1;

/// What runs at each point.
enum class SweepEngine {
  kLinCov,  ///< one LinCov run
  kPlan,    ///< the plan: LinCov of every [planning] option and the selection
};

/// One `--output`: `arrival`, `dv`, or `KEYTIME:MATRIX:BLOCK`.
struct OutputSpec {
  enum class Kind { kArrival, kDv, kBlock } kind = Kind::kArrival;
  std::string key_time;                              ///< kBlock: a key-time name
  core::Statistic matrix = core::Statistic::kDTrue;  ///< kBlock: D_true, D_nav, P_true or P_hat
  std::string block;                                 ///< kBlock: a report block, e.g. "rel.v"
  std::string text;                                  ///< as given
};

/// Parses one `--output` (syntax only; the key time and block are checked by prepare_sweep()).
/// @throws core::InputError naming `--output`
OutputSpec parse_output_spec(std::string_view text);

/// One reported figure of every point: a column of sweep.csv and a key of sweep.json's outputs.
struct SweepColumn {
  std::string name;   ///< e.g. "arrival_sigma3_m.downrange"
  std::string unit;   ///< e.g. "m", "m/s"; "" if none
  std::string group;  ///< the plot it is drawn in (1-D), e.g. "arrival"
  std::string title;  ///< the group's title
  std::string label;  ///< its curve's label in the group
  /// Compared with the arrival requirement: the requirement is drawn on its plots (1-D: a line;
  /// 2-D: the contour where the column equals the point's requirement).
  bool requirement = false;
};

/// What to sweep.
struct SweepRequest {
  std::vector<SweepAxis> axes;  ///< one or two (parse_sweep_axes())
  SweepEngine engine = SweepEngine::kLinCov;
  std::vector<OutputSpec> outputs;  ///< LinCov sweeps; empty: `arrival` and `dv`
  int threads = 0;                  ///< worker threads (0: all cores)
  lincov::LinCovOptions lincov;     ///< every LinCov run's options
};

/// One point's results.
struct SweepPointResult {
  std::vector<std::size_t> index;  ///< per axis, into SweepAxis::values
  std::vector<double> values;      ///< per axis, in the key's file unit
  std::vector<double> outputs;     ///< per SweepResult::columns; NaN where undefined
  /// The point's arrival requirement, 3σ per LVLH axis [m] (3 × [planning]
  /// arrival_position_dispersion_sigma_m); NaN without [planning].
  double requirement_sigma3_m = std::numeric_limits<double>::quiet_NaN();
  std::string arrival_key_time;         ///< the key time of the `arrival` figures ("" if none)
  std::optional<std::string> selected;  ///< plan sweeps: the selected option (none: no option)
  double run_time_s = 0.0;              ///< wall time of the point's LinCov or plan [s]
  std::optional<lincov::LinCovResults> lincov;  ///< LinCov sweeps
  std::optional<PlanResult> plan;               ///< plan sweeps
};

/// Every point validated, its system built, before anything runs.
struct PreparedSweep {
  SweepRequest request;
  std::filesystem::path scenario_file;
  core::Scenario scenario;  ///< the file as written (no value of the grid applied)
  std::vector<std::vector<std::size_t>> indices;                 ///< the grid (grid_indices())
  std::vector<core::Scenario> scenarios;                         ///< each point's, validated
  std::vector<std::unique_ptr<core::ClosedLoopSystem>> systems;  ///< each point's (LinCov)
  std::vector<SweepColumn> columns;
};

/// Loads every point's scenario (the file with the point's values applied), builds its system
/// with `factory` and checks the outputs against it.
/// @throws core::InputError naming `--set KEY=VALUE` and what the loader or the factory found
///   for the first bad point (a key that is not a number in the file, a value out of range, a
///   timeline it breaks, ...), or `--output` / `--plan` for a request the scenario cannot serve
PreparedSweep prepare_sweep(const std::filesystem::path& scenario_file, const SweepRequest& request,
                            const SystemFactory& factory);

/// What run_sweep() returns.
struct SweepResult {
  SweepRequest request;
  std::string scenario;  ///< scenario name
  std::vector<SweepColumn> columns;
  std::vector<SweepPointResult> points;  ///< in grid order (grid_indices())
  int threads = 0;                       ///< worker threads used
  double timing_s = 0.0;                 ///< wall time of all points [s]
};

/// Runs every point (LinCov or the plan) in parallel on `request.threads` threads.
SweepResult run_sweep(PreparedSweep& prepared, const SystemFactory& factory);

/// The name of an engine: "lincov" or "plan".
std::string engine_name(SweepEngine engine);

}  // namespace lincov_mc::studies
