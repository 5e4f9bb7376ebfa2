// Benchmarks of core math on the hot paths of both engines: quaternion algebra (every
// integration step), CW transition and process-noise matrices (targeting, LinCov steps),
// autodiff Jacobians in error coordinates (check-jacobians, LinCov's autodiff option) and
// scenario loading (every command).
#include <benchmark/benchmark.h>

#include <string>

#include "lincov_mc/core/cw.hpp"
#include "lincov_mc/core/jacobian_check.hpp"
#include "lincov_mc/core/rotation.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/core/state_layout.hpp"
#include "lincov_mc/systems/registry.hpp"

namespace {

using lincov_mc::core::Quat;
using lincov_mc::core::VecX;

void BM_QuatMultiplyAndDcm(benchmark::State& state) {
  Quat<double> q = lincov_mc::core::rotvec_to_quat(Eigen::Vector3d(0.1, 0.2, -0.3));
  const Quat<double> dq = lincov_mc::core::rotvec_to_quat(Eigen::Vector3d(1e-3, -2e-3, 5e-4));
  for (auto _ : state) {
    q = lincov_mc::core::quat_multiply(dq, q);
    benchmark::DoNotOptimize(lincov_mc::core::quat_to_dcm(q));
  }
}
BENCHMARK(BM_QuatMultiplyAndDcm);

void BM_CwStm(benchmark::State& state) {
  double t = 600.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(lincov_mc::core::cw_stm(0.00113, t));
    t += 1e-3;
  }
}
BENCHMARK(BM_CwStm);

void BM_CwProcessNoise(benchmark::State& state) {
  const Eigen::Vector3d psd(1e-9, 1e-9, 1e-9);
  for (auto _ : state) {
    benchmark::DoNotOptimize(lincov_mc::core::cw_process_noise(0.00113, 10.0, psd));
  }
}
BENCHMARK(BM_CwProcessNoise);

void BM_AutodiffRotateVector(benchmark::State& state) {
  // y = T(q) v in error coordinates: a 6-error-state input, 3 outputs.
  lincov_mc::core::StateLayout in;
  in.add_attitude("q").add_vector("v", 3);
  lincov_mc::core::StateLayout out;
  out.add_vector("y", 3);
  VecX<double> x(7);
  x << lincov_mc::core::rotvec_to_quat(Eigen::Vector3d(0.3, -0.1, 0.2)), 1.0, 2.0, 3.0;
  auto f = [](const auto& xs) {
    using T = typename std::decay_t<decltype(xs)>::Scalar;
    const Quat<T> q = xs.template head<4>();
    const lincov_mc::core::Vec3<T> v = xs.template tail<3>();
    return VecX<T>(lincov_mc::core::quat_rotate(q, v));
  };
  for (auto _ : state) {
    benchmark::DoNotOptimize(lincov_mc::core::autodiff_jacobian(f, in, out, x));
  }
}
BENCHMARK(BM_AutodiffRotateVector);

void BM_LoadScenarioExampleA(benchmark::State& state) {
  const std::string path = std::string(LINCOV_MC_SOURCE_DIR) + "/scenarios/example_a.toml";
  for (auto _ : state) {
    benchmark::DoNotOptimize(lincov_mc::systems::load_scenario(path));
  }
}
BENCHMARK(BM_LoadScenarioExampleA);

}  // namespace
