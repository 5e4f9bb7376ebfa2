// Second-order terms of the translational system's measurement and Δv commands for LinCov's
// validity index (translational_system.hpp; docs/validity.md).

#include <optional>

#include "lincov_mc/core/hessian.hpp"
#include "lincov_mc/systems/translational_system.hpp"

namespace lincov_mc::systems {

std::optional<core::SecondOrderTerms> TranslationalSystem::measurement_second_order(
    const core::ClosedLoopState& ref, int /*sensor*/, const core::ArgumentSigmas& sigma) const {
  const Eigen::Matrix3d T_cam = camera_frame(ref.t_s);
  // Steps of 1 % of σ, at most 1e-3 (rendezvous_second_order.cpp says why).
  if (options_.filter == core::FilterMode::kReference) {
    // ĥ(x̂̄) + Ĥ(x̂ − x̂̄) against h(x): second order in the dispersion δx.
    const truth::TranslationalTruthParams& p = truth_params_;
    auto h = [&p, &T_cam](const auto& x) { return truth::translational_measurement(x, T_cam, p); };
    return core::second_order_terms(
        core::SecondOrderArgument::kTruthDispersion,
        core::error_hessian(h, 3, ref.x, (0.01 * sigma.dx.cwiseMax(0.0)).cwiseMin(1e-3)));
  }
  // The EKF's ĥ and Ĥ at x̂ (kEkfUpdate: δx̂ᵀ∇²ĥ δe + ½ δeᵀ∇²ĥ δe).
  auto hh = [&T_cam](const auto& xh) { return flight::nav_measurement(xh, T_cam); };
  return core::second_order_terms(
      core::SecondOrderArgument::kEkfUpdate,
      core::error_hessian(hh, 3, ref.x_hat,
                          (0.01 * sigma.de.cwiseMax(sigma.dx_hat).cwiseMax(0.0)).cwiseMin(1e-3)));
}

std::optional<core::SecondOrderTerms> TranslationalSystem::maneuver_second_order(
    const core::ClosedLoopState& ref, int maneuver, const core::ArgumentSigmas& sigma) const {
  const TranslationalManeuverOptions& mo =
      options_.maneuvers.at(static_cast<std::size_t>(maneuver));
  const flight::TranslationalNavParams& np = nav_params_;
  const flight::TranslationalGuidance& g = mo.guidance;
  const double t = ref.t_s;
  auto guid = [&np, &g, t](const auto& xh) {
    using T = typename std::decay_t<decltype(xh)>::Scalar;
    return core::VecX<T>(flight::guidance_dv(xh, t, g, np));
  };
  return core::second_order_terms(
      core::SecondOrderArgument::kNavigationDispersion,
      core::error_hessian(guid, 3, ref.x_hat, (0.01 * sigma.dx_hat.cwiseMax(0.0)).cwiseMin(1e-3)));
}

std::optional<core::SecondOrderTerms> TranslationalSystem::propagation_second_order(
    const core::ClosedLoopState& ref, const core::ArgumentSigmas& sigma) const {
  // The truth rate of continuous_jacobians()'s F_x (gravity of both vehicles, or CW for the
  // chaser; the Markov parameters, linear) over the dispersion δx.
  const truth::TranslationalTruthParams& p = truth_params_;
  auto f = [&p](const auto& x) { return truth::translational_truth_rate(x, p); };
  return core::second_order_terms(
      core::SecondOrderArgument::kTruthDispersion,
      core::error_hessian(f, static_cast<int>(ref.x.size()), ref.x,
                          (0.01 * sigma.dx.cwiseMax(0.0)).cwiseMin(1e-3)));
}

}  // namespace lincov_mc::systems
