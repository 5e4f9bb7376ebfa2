// Benchmarks of one LinCov propagation step of Example A (126 carried states: truth 81 + nav 45)
// at the reference state 700 s into the approach: the step's 𝓕, Q_c and carried covariance are
// taken from a real run (LinCovOptions::step_observer), then
//   - discretize_structured(): groups, the 72-state coupled group by its sparse Taylor series,
//     the 54 uncoupled parameters in closed form (docs/lincov.md "Cost");
//   - propagate_structured(): C ← Φ C Φᵀ + Q_d block by block with the sparse Φ_c;
//   - van_loan(): the dense reference path's exponential of the whole 252×252 matrix.
// Run: build/bench/discretization_bench (see README, "Benchmarks").
#include <benchmark/benchmark.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "lincov_mc/core/allocator.hpp"
#include "lincov_mc/core/discretization.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/systems/rendezvous_scenario.hpp"
#include "lincov_mc/systems/rendezvous_system.hpp"

namespace {

/// One step of Example A: 𝓕, Q_c, Δt and the carried covariance before it.
struct Step {
  Eigen::MatrixXd F, Q_c, C;
  double dt_s = 0.0;
};

const Step& example_a_step() {
  static const Step step = [] {
    constexpr long kStep = 700;
    lincov_mc::core::keep_freed_memory();
    namespace sys = lincov_mc::systems;
    const sys::RendezvousSystem system(
        sys::rendezvous_options_from_scenario(lincov_mc::systems::load_scenario(
            std::filesystem::path(LINCOV_MC_SOURCE_DIR) / "scenarios" / "example_a.toml")));
    struct Capture final : lincov_mc::lincov::StepObserver {
      Step s;
      long k = 0;
      void on_step(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q_c, double dt_s,
                   const Eigen::MatrixXd& C) override {
        if (++k == kStep) s = {F, Q_c, C, dt_s};
      }
    } capture;
    lincov_mc::lincov::LinCovOptions options;
    options.step_observer = &capture;
    lincov_mc::lincov::run_lincov(system, options);
    if (capture.s.F.size() == 0) throw std::runtime_error("Example A has fewer than 700 steps");
    return capture.s;
  }();
  return step;
}

void BM_DiscretizeStructuredExampleA(benchmark::State& state) {
  const Step& s = example_a_step();
  lincov_mc::core::StructuredStep out;
  for (auto _ : state) {
    lincov_mc::core::discretize_structured(s.F, s.Q_c, s.dt_s, out);
    benchmark::DoNotOptimize(out.Phi_c.data());
  }
  state.counters["coupled"] = static_cast<double>(out.coupled.size());
  state.counters["nnz_Phi_c"] = static_cast<double>(out.Phi_c_rows.col.size());
}
BENCHMARK(BM_DiscretizeStructuredExampleA)->Unit(benchmark::kMicrosecond);

void BM_PropagateStructuredExampleA(benchmark::State& state) {
  const Step& s = example_a_step();
  lincov_mc::core::StructuredStep step;
  lincov_mc::core::discretize_structured(s.F, s.Q_c, s.dt_s, step);
  Eigen::MatrixXd C = s.C;
  for (auto _ : state) {
    // In place, step after step (as the engine does between measurements).
    lincov_mc::core::propagate_structured(step, C);
    benchmark::DoNotOptimize(C.data());
  }
}
BENCHMARK(BM_PropagateStructuredExampleA)->Unit(benchmark::kMicrosecond);

void BM_VanLoanDenseExampleA(benchmark::State& state) {
  const Step& s = example_a_step();
  Eigen::MatrixXd Phi, Q_d;
  for (auto _ : state) {
    lincov_mc::core::van_loan(s.F, s.Q_c, s.dt_s, Phi, Q_d);
    benchmark::DoNotOptimize(Phi.data());
  }
}
BENCHMARK(BM_VanLoanDenseExampleA)->Unit(benchmark::kMillisecond);

}  // namespace
