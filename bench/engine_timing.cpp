// End-to-end timing of the two engines, each figure the median of repeated runs (the machines are
// shared and noisy; docs/results.md "Timing").
//
// Without --scenario: the translational 3-DOF system (the default of
// scenarios/translational.toml): LinCov run time, Monte Carlo time per sample, and their ratio at
// N = --samples.
//
// With --scenario of a rendezvous_6dof scenario (Example A), the figures of issue #6:
//   - LinCov run time (run_lincov, one core: LinCovOptions::covariance_thread off; wall and
//     thread CPU time), the same run's wall time with the covariance on a thread of its own,
//     and with the validity index on (LinCovOptions::validity) for each filter, against the same
//     run without;
//   - the error budget (LinCovOptions::budget) with its dense shares on 1 and on 2 threads,
//     against the run;
//   - plan-equivalent: building the system and running LinCov for each of the four planning
//     options — no midcourse, and the midcourse at T−2, T−5, T−10 min before arrival (the
//     scenario's [planning] options) — one core, summed;
//   - plan: run_plan() itself, which flies the options' shared flight once and branches
//     (docs/planning.md), one core;
//   - Monte Carlo samples per second per core at N = --mc-samples on 1 thread and on 2 threads,
//     and the scaling from 1 to 2;
//   - of the LinCov time, the system's own reference flight (core::fly with no observer);
//   - LinCov : Monte Carlo at N = 1000, extrapolated from the 1-thread time per sample (wall, and
//     CPU: process CPU time of the 1-thread run against LinCov's thread CPU time).
//
// Usage: build/bench/engine_timing [--scenario FILE] [--samples N] [--mc-samples N]
//                                  [--repeats K] [--threads T]
// (--mc-samples 0 with --scenario: the LinCov figures alone, no Monte Carlo.)

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "lincov_mc/core/allocator.hpp"
#include "lincov_mc/core/closed_loop_driver.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/montecarlo/monte_carlo.hpp"
#include "lincov_mc/studies/planning.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/systems/rendezvous_scenario.hpp"
#include "lincov_mc/systems/rendezvous_system.hpp"
#include "lincov_mc/systems/translational_system.hpp"

namespace {

using lincov_mc::core::ClosedLoopSystem;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// Wall and thread-CPU seconds of `work`, each the median over `repeats` calls.
struct Timing {
  double wall_s = 0.0;
  double cpu_s = 0.0;
};
Timing time_median(int repeats, const std::function<void()>& work) {
  std::vector<double> wall, cpu;
  for (int k = 0; k < repeats; ++k) {
    const auto w0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_s();
    work();
    cpu.push_back(thread_cpu_s() - c0);
    wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count());
  }
  return {median(wall), median(cpu)};
}

double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// Wall seconds of a Monte Carlo run of samples [0, n) on `threads` threads, median of repeats;
/// `cpu_s` (if given) the median process CPU seconds.
double monte_carlo_s(const ClosedLoopSystem& system, long n, int threads, int repeats,
                     double* cpu_s = nullptr) {
  std::vector<double> t, cpu;
  for (int k = 0; k < repeats; ++k) {
    const double c0 = process_cpu_s();
    lincov_mc::montecarlo::MonteCarloOptions options;
    options.seed = 1;
    options.first_sample = 0;
    options.end_sample = n;
    options.threads = threads;
    options.kept_samples = 0;
    t.push_back(lincov_mc::montecarlo::run_monte_carlo(system, options).timing_s);
    cpu.push_back(process_cpu_s() - c0);
  }
  if (cpu_s != nullptr) *cpu_s = median(cpu);
  return median(t);
}

int translational(long samples, int repeats, int threads) {
  const lincov_mc::systems::TranslationalSystem system;
  std::vector<double> lincov_s;
  for (int k = 0; k < std::max(5, repeats); ++k) {
    lincov_s.push_back(lincov_mc::lincov::run_lincov(system).timing_s);
  }
  const double lincov = median(lincov_s);
  const double mc = monte_carlo_s(system, samples, threads, repeats);
  std::cout << "translational_3dof (TranslationalSystem default = scenarios/translational.toml)\n"
            << "  LinCov run:              " << lincov << " s (median of " << lincov_s.size()
            << ")\n"
            << "  Monte Carlo, N = " << samples << ", " << threads << " thread(s): " << mc
            << " s (median of " << repeats << ")\n"
            << "  Monte Carlo per sample:  " << 1e3 * mc / static_cast<double>(samples) << " ms\n"
            << "  Monte Carlo / LinCov:    " << mc / lincov << "x\n";
  return 0;
}

int rendezvous(const std::string& file, long mc_samples, int repeats) {
  namespace sys = lincov_mc::systems;
  const lincov_mc::core::Scenario scenario = lincov_mc::systems::load_scenario(file);
  const sys::RendezvousOptions base = sys::rendezvous_options_from_scenario(scenario);
  const sys::RendezvousSystem system(base);
  std::cout << scenario.info.name << " (" << file << ", filter "
            << (base.filter == lincov_mc::core::FilterMode::kReference ? "reference" : "ekf")
            << "), medians of " << repeats << " runs\n";

  // Every figure but the next is of one core: the calling thread's CPU is the whole run's.
  lincov_mc::lincov::LinCovOptions one_core;
  one_core.covariance_thread = false;
  lincov_mc::lincov::LinCovResults last;
  const Timing lincov =
      time_median(repeats, [&] { last = lincov_mc::lincov::run_lincov(system, one_core); });
  std::cout << "  LinCov run:            " << lincov.wall_s << " s wall, " << lincov.cpu_s
            << " s CPU (" << last.steps << " steps, " << last.exponentials << " exponentials)\n";
  const Timing two = time_median(repeats, [&] { lincov_mc::lincov::run_lincov(system); });
  std::cout << "  LinCov run, the covariance on its own thread: " << two.wall_s << " s wall ("
            << lincov.wall_s / two.wall_s << "x)\n";
  // The error budget (issue #16: within 3x of one run) with its dense shares on one thread and
  // on two (LinCovOptions::budget_threads). With two, the caller's thread CPU is the run's
  // critical path when the helper keeps up: its wall time on an idle machine.
  for (const int threads : {1, 2}) {
    lincov_mc::lincov::LinCovOptions with = one_core;
    with.budget = true;
    with.budget_threads = threads;
    const Timing b = time_median(repeats, [&] { lincov_mc::lincov::run_lincov(system, with); });
    std::cout << "  LinCov with the budget, " << threads << " thread(s): " << b.wall_s
              << " s wall, " << b.cpu_s << " s CPU of the calling thread; against the run "
              << b.wall_s / lincov.wall_s << "x wall, " << b.cpu_s / lincov.cpu_s << "x CPU\n";
  }
  // The same run with the second-order validity index at every update and burn (issue #22:
  // within 2x of one run), each filter, the ratio of medians taken in this invocation.
  for (const lincov_mc::core::FilterMode f :
       {lincov_mc::core::FilterMode::kEkf, lincov_mc::core::FilterMode::kReference}) {
    sys::RendezvousOptions fo = base;
    fo.filter = f;
    const sys::RendezvousSystem fs(fo);
    lincov_mc::lincov::LinCovOptions with = one_core;
    with.validity = true;
    const Timing plain = time_median(repeats, [&] { lincov_mc::lincov::run_lincov(fs, one_core); });
    std::size_t events = 0;
    const Timing valid = time_median(
        repeats, [&] { events = lincov_mc::lincov::run_lincov(fs, with).validity.size(); });
    std::cout << "  LinCov with --validity ("
              << (f == lincov_mc::core::FilterMode::kEkf ? "ekf" : "reference")
              << "): " << valid.cpu_s << " s CPU against " << plain.cpu_s << " s without, ratio "
              << valid.cpu_s / plain.cpu_s << " (" << events << " events)\n";
  }
  // The part of it that is the system's own reference flight (truth, flight software, P̂).
  const Timing flight = time_median(repeats, [&] {
    lincov_mc::core::ClosedLoopState s = system.reference_initial_state();
    lincov_mc::core::FlightObserver none;
    lincov_mc::core::fly(system, s, nullptr, none);
  });
  std::cout << "    of which the reference flight: " << flight.wall_s << " s wall, " << flight.cpu_s
            << " s CPU (core::fly with no observer: the system's truth, navigation and P-hat "
               "propagation)\n";

  // The planning options: the midcourse at each [planning] time before arrival, and none.
  std::vector<std::pair<std::string, sys::RendezvousOptions>> options;
  if (scenario.planning) {
    const std::size_t m = scenario.planning->maneuver_index;
    sys::RendezvousOptions none = base;
    none.maneuvers.erase(none.maneuvers.begin() + static_cast<long>(m));
    options.emplace_back("none", none);
    for (const double before_s : scenario.planning->options_before_arrival_s) {
      sys::RendezvousOptions o = base;
      o.maneuvers[m].t_s = o.maneuvers[m].t_arrival_s - before_s;
      options.emplace_back("T-" + std::to_string(static_cast<int>(before_s / 60.0)) + " min", o);
    }
  }
  if (!options.empty()) {
    std::vector<double> each(options.size());
    const Timing plan = time_median(repeats, [&] {
      for (std::size_t i = 0; i < options.size(); ++i) {
        const double c0 = thread_cpu_s();
        const sys::RendezvousSystem s(options[i].second);
        lincov_mc::lincov::run_lincov(s, one_core);
        each[i] = thread_cpu_s() - c0;
      }
    });
    std::cout << "  plan-equivalent:       " << plan.wall_s << " s wall, " << plan.cpu_s
              << " s CPU for " << options.size() << " LinCov runs (system built for each; last "
              << "repeat's CPU:";
    for (std::size_t i = 0; i < options.size(); ++i) {
      std::cout << " " << options[i].first << " " << each[i] << " s"
                << (i + 1 < each.size() ? "," : "");
    }
    std::cout << ")\n";
    // The plan loop itself (studies/planning.hpp): the options' shared flight flown once.
    lincov_mc::studies::PlanResult result;
    lincov_mc::studies::PlanOptions plan_options;
    plan_options.lincov = one_core;
    const Timing run_plan = time_median(repeats, [&] {
      result = lincov_mc::studies::run_plan(
          scenario,
          [](const lincov_mc::core::Scenario& c) {
            return sys::make_rendezvous_system(c, std::nullopt);
          },
          plan_options);
    });
    std::cout << "  plan (run_plan):       " << run_plan.wall_s << " s wall, " << run_plan.cpu_s
              << " s CPU for " << result.options.size() << " options (branch points [s]:";
    for (const double t : result.branch_points_s) std::cout << " " << t;
    std::cout << (result.branch_points_s.empty() ? " none: full runs" : "") << ")\n";
  }

  if (mc_samples <= 0) return 0;  // --mc-samples 0: LinCov figures only
  double mc1_cpu = 0.0;
  const double mc1 = monte_carlo_s(system, mc_samples, 1, repeats, &mc1_cpu);
  const double mc2 = monte_carlo_s(system, mc_samples, 2, repeats);
  const double per_sample_s = mc1 / static_cast<double>(mc_samples);
  const double per_sample_cpu_s = mc1_cpu / static_cast<double>(mc_samples);
  std::cout << "  Monte Carlo, N = " << mc_samples << ", 1 thread:  " << mc1 << " s wall, "
            << static_cast<double>(mc_samples) / mc1 << " samples/s/core (" << 1e3 * per_sample_s
            << " ms per sample)\n"
            << "  Monte Carlo, N = " << mc_samples << ", 2 threads: " << mc2 << " s wall, "
            << static_cast<double>(mc_samples) / (2.0 * mc2) << " samples/s/core, speed-up "
            << mc1 / mc2 << "x of 2\n"
            << "  Monte Carlo / LinCov at N = 1000 (extrapolated: 1000 x the 1-thread time per "
               "sample / the LinCov wall time): "
            << 1000.0 * per_sample_s / lincov.wall_s << "x wall, "
            << 1000.0 * per_sample_cpu_s / lincov.cpu_s << "x CPU (" << 1e3 * per_sample_cpu_s
            << " ms CPU per sample)\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  lincov_mc::core::keep_freed_memory();
  long samples = 1000;
  long mc_samples = 16;
  int repeats = 3;
  int threads = 1;
  std::string scenario;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--samples") == 0) samples = std::atol(argv[i + 1]);
    if (std::strcmp(argv[i], "--mc-samples") == 0) mc_samples = std::atol(argv[i + 1]);
    if (std::strcmp(argv[i], "--repeats") == 0) repeats = std::atoi(argv[i + 1]);
    if (std::strcmp(argv[i], "--threads") == 0) threads = std::atoi(argv[i + 1]);
    if (std::strcmp(argv[i], "--scenario") == 0) scenario = argv[i + 1];
  }
  if (scenario.empty()) return translational(samples, repeats, threads);
  return rendezvous(scenario, mc_samples, repeats);
}
