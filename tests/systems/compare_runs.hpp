#pragma once

// Shared by the closed-loop system tests: a Monte Carlo run for a comparison, and the comparison
// of LinCov against it with its figures and failing rows printed.

#include <cstdint>
#include <cstdio>
#include <string>

#include "lincov_mc/core/closed_loop_system.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/montecarlo/monte_carlo.hpp"
#include "lincov_mc/validation/comparison.hpp"

namespace lincov_mc::systems::test {

/// N samples with `seed`, all cores, per-sample records dropped.
inline montecarlo::MonteCarloRun run_mc(const core::ClosedLoopSystem& sys, long n,
                                        std::uint64_t seed) {
  montecarlo::MonteCarloOptions mo;
  mo.seed = seed;
  mo.end_sample = n;
  mo.threads = 0;
  mo.kept_samples = 0;
  return montecarlo::run_monte_carlo(sys, mo);
}

/// validation::compare() of `lc` against `mc`, printing (prefixed by `tag`) the verdict's figures
/// and the first `max_rows` rows outside the family-wise band.
inline validation::Comparison compare_runs(const core::ClosedLoopSystem& sys,
                                           const lincov::LinCovResults& lc,
                                           const montecarlo::MonteCarloRun& mc, std::uint64_t seed,
                                           const std::string& scenario, const char* tag,
                                           const char* what, int max_rows = 1000) {
  const validation::ComparisonSetup setup =
      validation::make_setup(sys, static_cast<int>(mc.sample_count()), seed, scenario);
  const validation::Comparison c = validation::compare(lc, mc.results, setup);
  std::printf(
      "[ %s ] %s, seed %llu, N = %ld: %d of %d rows outside the family-wise [%.3f, %.3f]; %d of "
      "%d distinct rows outside 95 %% (expected %.1f, binomial P = %.3g)\n",
      tag, what, static_cast<unsigned long long>(seed), static_cast<long>(mc.sample_count()),
      c.rows_outside_family, c.rows_compared, c.family_interval.lo, c.family_interval.hi,
      c.outside_95, c.rows_distinct, c.expected_outside_95, c.binomial_p);
  int shown = 0;
  for (const auto& r : c.rows) {
    if (r.excluded.empty() && !r.inside && shown++ < max_rows) {
      std::printf("[ %s ]   outside: %s %s %s %d ratio %.3f\n", tag, r.key_time.c_str(),
                  std::string(to_string(r.matrix)).c_str(), r.block.c_str(), r.component, r.ratio);
    }
  }
  return c;
}

}  // namespace lincov_mc::systems::test
