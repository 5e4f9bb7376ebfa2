// Uses lincov-mc through its installed package: loads a scenario, builds its closed-loop system,
// runs LinCov and a short Monte Carlo, and checks what they give.
#include <cmath>
#include <iostream>

#include "lincov_mc/core/rotation.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/core/version.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/montecarlo/monte_carlo.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/systems/translational_scenario.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: consumer SCENARIO (a translational_3dof scenario)\n";
    return 2;
  }
  namespace core = lincov_mc::core;
  const Eigen::Vector3d eps(0.1, -0.2, 0.3);
  const bool rotations_ok = (core::quat_to_rotvec(core::rotvec_to_quat(eps)) - eps).norm() < 1e-12;

  const core::Scenario scenario = lincov_mc::systems::load_scenario(argv[1]);
  const auto system = lincov_mc::systems::make_translational_system(scenario, std::nullopt);
  const lincov_mc::lincov::LinCovResults lincov = lincov_mc::lincov::run_lincov(*system);
  lincov_mc::montecarlo::MonteCarloOptions options;
  options.seed = 1;
  options.end_sample = 8;
  options.threads = 2;
  const lincov_mc::montecarlo::MonteCarloRun mc =
      lincov_mc::montecarlo::run_monte_carlo(*system, options);

  // The same key times from both engines, and finite, positive position dispersions.
  const auto& l = lincov.key_times.back();
  const auto& m = mc.results.key_times.back();
  const double l_sigma = std::sqrt(l.stats.report_D_true(0, 0));
  const double m_sigma = std::sqrt(m.stats.report_D_true(0, 0));
  const bool ok = rotations_ok && l.name == m.name && mc.completed_samples() == 8 &&
                  std::isfinite(l_sigma) && l_sigma > 0.0 && std::isfinite(m_sigma) &&
                  m_sigma > 0.0;
  std::cout << (ok ? "consumer ok" : "consumer FAILED") << " (lincov-mc " << lincov_mc::kVersion
            << "; " << scenario.info.name << " at '" << l.name << "': LinCov sigma " << l_sigma
            << ", Monte Carlo sigma " << m_sigma << " over " << mc.completed_samples()
            << " samples)\n";
  return ok ? 0 : 1;
}
