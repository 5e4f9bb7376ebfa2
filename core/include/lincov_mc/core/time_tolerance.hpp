#pragma once

/// @file
/// The one tolerance on event times: times within it are the same instant. Event times are
/// sums and products of file values (k·interval, t_arrival − lead), so two routes to one instant
/// may differ in the last bits; 1 ns is far below any step, interval or duration a scenario may
/// hold (docs/scenarios.md, "Physical ranges") and far above the rounding of times up to 1e7 s.

namespace lincov_mc::core {

/// Times closer than this are the same instant [s].
inline constexpr double kTimeTolerance_s = 1e-9;

}  // namespace lincov_mc::core
