// Second-order terms of the rendezvous measurements for LinCov's validity index
// (rendezvous_system.hpp; docs/validity.md).

#include <optional>
#include <vector>

#include "lincov_mc/core/hessian.hpp"
#include "lincov_mc/systems/rendezvous_system.hpp"

namespace lincov_mc::systems {

namespace {

using core::VecX;
using Eigen::VectorXd;

/// Central-difference steps: 1 % of each argument's standard deviation (zero: left out).
/// The truncation error of the difference is (h/L)² relative for a model that varies on the
/// length L (the range, for the cameras), so 1 % of σ is exact to 1e-4 wherever σ < L, and
/// rounding (the Jacobians are exact Jets) stays below 1e-6 for σ ≥ 1e-7 of the values.
VectorXd difference_steps(const VectorXd& sigma) { return 0.01 * sigma.cwiseMax(0.0); }

core::StateLayout attitude_output() {
  core::StateLayout l;
  l.add_attitude("q");
  return l;
}

core::StateLayout additive_output(int n) {
  core::StateLayout l;
  l.add_vector("y", n);
  return l;
}

core::SecondOrderTerms terms(core::SecondOrderArgument argument, core::ErrorHessian h) {
  core::SecondOrderTerms t;
  t.argument = argument;
  t.active = std::move(h.active);
  t.hessians = std::move(h.hessians);
  return t;
}

}  // namespace

std::optional<core::SecondOrderTerms> RendezvousSystem::measurement_second_order(
    const core::ClosedLoopState& ref, int sensor, const core::ArgumentSigmas& sigma) const {
  const bool lkf = options_.filter == RendezvousFilter::kReference;
  const core::StateLayout& layout = truth_.layout();
  const core::StateLayout& nav = flight::rendezvous_nav_layout();
  const flight::RendezvousNavParams& p = options_.nav;
  // The EKF predicts ĥ(x̂): its residual departs from linear by ½ δeᵀ∇²ĥ δe. The linearized
  // filter predicts ĥ(x̂̄) + Ĥ(x̂ ⊖ x̂̄) against the truth's h(x): by ½ δxᵀ∇²h δx.
  const auto argument = lkf ? core::SecondOrderArgument::kTruthDispersion
                            : core::SecondOrderArgument::kNavigationError;
  if (sensor == kSensorStarCamera) {
    if (lkf) {
      auto h = [&](const auto& xx) {
        using T = typename std::decay_t<decltype(xx)>::Scalar;
        return VecX<T>(truth_.star_camera<T>(xx));
      };
      return terms(argument, core::error_hessian(h, layout, attitude_output(), ref.x,
                                                 difference_steps(sigma.dx)));
    }
    auto hh = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(flight::star_camera_prediction<T>(xx, p));
    };
    return terms(argument, core::error_hessian(hh, nav, attitude_output(), ref.x_hat,
                                               difference_steps(sigma.de)));
  }
  const int K = truth_.camera_targets();
  std::vector<Eigen::Vector3d> r_f(static_cast<std::size_t>(K), Eigen::Vector3d::Zero());
  for (int k = 0; k < K && !options_.truth.features.empty(); ++k) {
    r_f[static_cast<std::size_t>(k)] =
        options_.truth.features[static_cast<std::size_t>(k)].position_object_m;
  }
  if (lkf) {
    auto h = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      VecX<T> z(2 * K);
      for (int k = 0; k < K; ++k) z.template segment<2>(2 * k) = truth_.optical_camera<T>(xx, k);
      return z;
    };
    return terms(argument, core::error_hessian(h, layout, additive_output(2 * K), ref.x,
                                               difference_steps(sigma.dx)));
  }
  auto hh = [&](const auto& xx) {
    using T = typename std::decay_t<decltype(xx)>::Scalar;
    VecX<T> z(2 * K);
    for (int k = 0; k < K; ++k) {
      z.template segment<2>(2 * k) =
          flight::optical_prediction<T>(xx, r_f[static_cast<std::size_t>(k)], p);
    }
    return z;
  };
  return terms(argument, core::error_hessian(hh, nav, additive_output(2 * K), ref.x_hat,
                                             difference_steps(sigma.de)));
}

}  // namespace lincov_mc::systems
