#pragma once

/// @file
/// `montecarlo --replay I` (docs/montecarlo.md, "Replaying a sample"): sample I flown alone with
/// its own random streams — the same draws, so the same bits, as inside any campaign of that
/// seed — with its whole time history recorded for debugging a diverged sample.

#include <cstdint>
#include <nlohmann/json.hpp>

#include "lincov_mc/core/closed_loop_system.hpp"

namespace lincov_mc::montecarlo {

/// Flies sample `index` of `system` with `seed` and returns replay.json's document:
/// "sample", "seed", "system", the layouts' block names, "history" — one entry per propagation
/// step end and per event, in flight order, each with t_s, event ("step", "measurement",
/// "maneuver", "key_time", "grid"), the event's name, the true state x, the navigation state
/// x̂, the σ of P̂ (√diag) and the flight software's discrete memory (its counters first);
/// a measurement entry adds x̂, σ(P̂) and the counters before the update (the correction the
/// update applied is x̂ − x̂_before; a counter that grows is a gate decision); a maneuver entry
/// adds the commanded and applied Δv — and "record" (the key-time, maneuver and counter values
/// the Monte Carlo takes of it, as in the sample store) or "failure" (its time and reason).
nlohmann::ordered_json replay_sample(const core::ClosedLoopSystem& system, std::uint64_t seed,
                                     long index);

}  // namespace lincov_mc::montecarlo
