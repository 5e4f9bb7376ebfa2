// Heap allocations in the Monte Carlo's step loop, counted by a counting allocator: this binary
// (and only this one) replaces glibc's malloc family with functions that count the calls of the
// calling thread and forward to glibc's own (__libc_malloc ...). Eigen's dynamic vectors and
// matrices and operator new all allocate through malloc, so every heap allocation is counted.

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdio>
#include <filesystem>

#include "lincov_mc/core/closed_loop_driver.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/montecarlo/random_streams.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/systems/rendezvous_scenario.hpp"
#include "lincov_mc/systems/rendezvous_system.hpp"

#if defined(__GLIBC__)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}

namespace {
thread_local long t_allocations = 0;
}  // namespace

extern "C" {
void* malloc(std::size_t n) {
  ++t_allocations;
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  ++t_allocations;
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  ++t_allocations;
  return __libc_realloc(p, n);
}
void* memalign(std::size_t alignment, std::size_t n) {
  ++t_allocations;
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  ++t_allocations;
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  ++t_allocations;
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void free(void* p) { __libc_free(p); }
}
#endif

namespace lincov_mc::systems {
namespace {

/// Heap allocations the calling thread makes in `f`.
template <typename F>
long allocations_in(F&& f) {
#if defined(__GLIBC__)
  const long before = t_allocations;
  f();
  return t_allocations - before;
#else
  f();
  return -1;
#endif
}

RendezvousOptions example_a() {
  const core::Scenario s = systems::load_scenario(std::filesystem::path(LINCOV_MC_SOURCE_DIR) /
                                                  "scenarios" / "example_a.toml");
  return rendezvous_options_from_scenario(s);
}

#if defined(__GLIBC__)

// The counter sees allocations at all: one dynamic vector is one malloc. (Without this a
// counter that never counts would pass the test below.)
TEST(StepAllocation, TheCounterCountsAnEigenVector) {
  const long n = allocations_in([] {
    Eigen::VectorXd v(81);
    v.setZero();
    ASSERT_EQ(v.size(), 81);
  });
  EXPECT_EQ(n, 1);
}

// A dispersed sample (the Monte Carlo's draws) of Example A propagated over one covariance step
// (2 s) in 20 integration steps (0.1 s, the scenario's) and, from the same state, in 40 (0.05 s):
// no allocation at all, neither per integration step nor in the call's P̂ step. Each system first
// flies its sample for 20 s, so that the thread's buffers and work spaces have their sizes (the
// P̂ step's in flight/rendezvous_nav.cpp and core/discretization.cpp, Eigen's matrices per
// coupled group); the step measured is 20 → 22 s. (The counter is checked by the test above and
// by the events' allocations in the next.) Before the P̂ step kept its work space it made 268
// allocations.
TEST(StepAllocation, ExampleAPropagateAllocatesNothingOverACovarianceStep) {
  const RendezvousOptions options = example_a();
  ASSERT_EQ(options.control_step_s, 0.1);
  RendezvousOptions finer = options;
  finer.control_step_s = 0.05;
  const RendezvousSystem sys(options);
  const RendezvousSystem sys_finer(finer);
  const auto allocations_of = [](const RendezvousSystem& system) {
    montecarlo::SampleDraws draws(7, 3);
    core::ClosedLoopState s = system.reference_initial_state();
    for (int k = 1; k <= 10; ++k) system.propagate(s, 2.0 * k, &draws);
    const long n = allocations_in([&] { system.propagate(s, 22.0, &draws); });
    EXPECT_TRUE(s.x.allFinite());
    return n;
  };
  const long twenty = allocations_of(sys);
  const long forty = allocations_of(sys_finer);
  std::printf("allocations of propagate() over 2 s: %ld in 20 steps, %ld in 40 steps\n", twenty,
              forty);
  EXPECT_EQ(forty, 0) << "propagate() allocates per integration step";
  EXPECT_EQ(twenty, 0) << "propagate() or its P̂ step allocates";
}

// A whole dispersed sample of Example A as the Monte Carlo flies it (core::fly(): every
// integration step, P̂ step, star and optical camera update and burn, 1900 s), with the
// scenario's 0.1-s integration step and with 0.05 s: twice the integration steps, the same
// events, so the same allocations if no integration step allocates. The events' own (each
// measurement update and P̂ step builds its matrices) are counted and printed.
TEST(StepAllocation, ExampleAWholeSampleAllocatesNothingPerIntegrationStep) {
  const RendezvousOptions options = example_a();
  RendezvousOptions finer = options;
  finer.control_step_s = 0.05;
  const RendezvousSystem sys(options);
  const RendezvousSystem sys_finer(finer);
  struct Counter final : core::FlightObserver {
    long steps = 0;
    long events = 0;
    void after_step(const core::ClosedLoopState&, double) override { ++steps; }
    void after_measurement(const core::ClosedLoopState&, int) override { ++events; }
    void after_maneuver(const core::ClosedLoopState&, int, const core::ManeuverResult&) override {
      ++events;
    }
  };
  // A sample flown on each system first sizes this thread's step buffers and work spaces.
  for (const RendezvousSystem* system : {&sys, &sys_finer}) {
    Counter unused;
    montecarlo::SampleDraws draws(7, 3);
    core::ClosedLoopState warm = system->reference_initial_state();
    core::fly(*system, warm, &draws, unused);
  }
  const auto allocations_of = [](const RendezvousSystem& system, Counter& counter) {
    montecarlo::SampleDraws sample(7, 3);
    core::ClosedLoopState s = system.reference_initial_state();
    const long n = allocations_in([&] { core::fly(system, s, &sample, counter); });
    EXPECT_TRUE(s.x.allFinite());
    return n;
  };
  Counter c;
  Counter c_finer;
  const long coarse = allocations_of(sys, c);
  const long fine = allocations_of(sys_finer, c_finer);
  std::printf(
      "allocations of a whole sample: %ld at 0.1 s, %ld at 0.05 s (%ld covariance steps, %ld "
      "measurement updates and burns)\n",
      coarse, fine, c.steps, c.events);
  ASSERT_EQ(c.steps, c_finer.steps);
  ASSERT_EQ(c.events, c_finer.events);
  EXPECT_EQ(fine, coarse) << "the sample loop allocates per integration step";
  EXPECT_GT(coarse, 0) << "the events allocate: a count of zero means the counter is broken";
}

#endif

}  // namespace
}  // namespace lincov_mc::systems
