#pragma once

/// @file
/// The grid of a sweep (docs/sweeps.md): each `--set KEY=VALUES` gives one axis, a scenario key
/// and its values in the key's file unit. VALUES is a list `V1,V2,…` or a range `lo:hi:n`
/// (n ≥ 2 values from lo to hi inclusive, evenly spaced) with an optional spacing `:lin`
/// (default) or `:log` (evenly spaced in log10, lo and hi > 0). One or two axes; a 2-D grid is
/// every pair, the first axis varying slowest.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace lincov_mc::studies {

/// How an axis's values were given.
enum class Spacing {
  kList,    ///< `V1,V2,…` as written
  kLinear,  ///< `lo:hi:n` or `lo:hi:n:lin`
  kLog,     ///< `lo:hi:n:log`
};

/// The most axes of a sweep (a 2-D grid), the most values of one axis, and the most points of
/// the grid (every point's results stay in memory until the outputs are written: about 1.5 MB a
/// point of Example A).
inline constexpr std::size_t kMaxSweepAxes = 2;
inline constexpr std::size_t kMaxAxisValues = 1000;
inline constexpr std::size_t kMaxSweepPoints = 1000;

/// One axis of the grid.
struct SweepAxis {
  std::string key;             ///< scenario key (core::ScenarioOverride path syntax)
  std::vector<double> values;  ///< in the key's file unit, in order
  Spacing spacing = Spacing::kList;
  std::string text;  ///< the `--set` argument as given
};

/// Parses one `--set KEY=VALUES` argument (file comment): finite numbers, the whole text, no
/// value twice, at most kMaxAxisValues values.
/// @throws core::InputError naming `--set` and what is wrong (nothing about the scenario: the
///   key is checked when each point's scenario is loaded)
SweepAxis parse_sweep_axis(std::string_view text);

/// The axes of a sweep: one or two `--set` arguments, with different keys, at most
/// kMaxSweepPoints points in all.
/// @throws core::InputError naming `--set`
std::vector<SweepAxis> parse_sweep_axes(const std::vector<std::string>& texts);

/// The grid's points as one index per axis, the first axis varying slowest (row-major).
std::vector<std::vector<std::size_t>> grid_indices(const std::vector<SweepAxis>& axes);

/// The spacing's name: "list", "lin" or "log".
std::string spacing_name(Spacing s);

}  // namespace lincov_mc::studies
