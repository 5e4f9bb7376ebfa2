// End-to-end timing of the two engines on the translational 3-DOF system (the default of
// scenarios/translational.toml): LinCov run time, Monte Carlo time per sample on one thread, and
// the ratio at N = 1000, each the median of repeated runs (the machines are shared and noisy).
//
// Usage: build/bench/engine_timing [--samples N] [--repeats K] [--threads T]

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/montecarlo/monte_carlo.hpp"
#include "lincov_mc/systems/translational_system.hpp"

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  long samples = 1000;
  int repeats = 3;
  int threads = 1;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--samples") == 0) samples = std::atol(argv[i + 1]);
    if (std::strcmp(argv[i], "--repeats") == 0) repeats = std::atoi(argv[i + 1]);
    if (std::strcmp(argv[i], "--threads") == 0) threads = std::atoi(argv[i + 1]);
  }
  const lincov_mc::systems::TranslationalSystem system;

  std::vector<double> lincov_s;
  for (int k = 0; k < std::max(5, repeats); ++k) {
    lincov_s.push_back(lincov_mc::lincov::run_lincov(system).timing_s);
  }
  std::vector<double> mc_s;
  for (int k = 0; k < repeats; ++k) {
    lincov_mc::montecarlo::MonteCarloOptions options;
    options.seed = 1;
    options.first_sample = 0;
    options.end_sample = samples;
    options.threads = threads;
    options.keep_samples = false;
    mc_s.push_back(lincov_mc::montecarlo::run_monte_carlo(system, options).timing_s);
  }
  const double lincov = median(lincov_s);
  const double mc = median(mc_s);
  std::cout << "translational_3dof (TranslationalSystem default = scenarios/translational.toml)\n"
            << "  LinCov run:              " << lincov << " s (median of " << lincov_s.size()
            << ")\n"
            << "  Monte Carlo, N = " << samples << ", " << threads << " thread(s): " << mc
            << " s (median of " << mc_s.size() << ")\n"
            << "  Monte Carlo per sample:  " << 1e3 * mc / static_cast<double>(samples) << " ms\n"
            << "  Monte Carlo / LinCov:    " << mc / lincov << "x\n";
  return 0;
}
