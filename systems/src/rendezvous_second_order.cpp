// Second-order terms of the rendezvous measurements for LinCov's validity index
// (rendezvous_system.hpp; docs/validity.md).

#include <optional>
#include <vector>

#include "lincov_mc/core/hessian.hpp"
#include "lincov_mc/systems/rendezvous_system.hpp"
#include "lincov_mc/truth/rendezvous_checks.hpp"

namespace lincov_mc::systems {

namespace {

using core::VecX;
using Eigen::VectorXd;

/// Central-difference steps: 1 % of each argument's standard deviation (zero: left out), at most
/// 1e-3 in the state's unit (m, m/s, rad). The truncation error of the difference is (h/L)²
/// relative for a model that curves on the length L (the range, for the cameras): the cap keeps
/// it below 3e-6 down to Example B's 0.6 m where σ exceeds the range (a step of 1 % of a 1-km
/// inertial σ would cross the camera's singularity at 10 m); rounding (the Jacobians are exact
/// Jets) stays below 1e-6 of the inertial positions' 7e6 m at the 1-mm cap.
VectorXd difference_steps(const VectorXd& sigma) {
  return (0.01 * sigma.cwiseMax(0.0)).cwiseMin(1e-3);
}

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

}  // namespace

std::optional<core::SecondOrderTerms> RendezvousSystem::measurement_second_order(
    const core::ClosedLoopState& ref, int sensor, const core::ArgumentSigmas& sigma) const {
  const bool lkf = options_.filter == core::FilterMode::kReference;
  const core::StateLayout& layout = truth_.layout();
  const core::StateLayout& nav = flight::rendezvous_nav_layout();
  const flight::RendezvousNavParams& p = options_.nav;
  // The EKF evaluates ĥ and Ĥ at x̂: against LinCov's Ĥ on the reference its update departs by
  // δx̂ᵀ∇²ĥ δe + ½ δeᵀ∇²ĥ δe (kEkfUpdate). The linearized filter predicts ĥ(x̂̄) + Ĥ(x̂ ⊖ x̂̄)
  // against the truth's h(x): by ½ δxᵀ∇²h δx.
  const auto argument =
      lkf ? core::SecondOrderArgument::kTruthDispersion : core::SecondOrderArgument::kEkfUpdate;
  // The EKF's steps: its Hessian is seen by both δx̂ and δe (kEkfUpdate), the larger σ.
  const VectorXd ekf_sigma = sigma.de.cwiseMax(sigma.dx_hat);
  if (sensor == kSensorStarCamera) {
    if (lkf) {
      auto h = [&](const auto& xx) {
        using T = typename std::decay_t<decltype(xx)>::Scalar;
        return VecX<T>(truth_.star_camera<T>(xx));
      };
      return core::second_order_terms(
          argument,
          core::error_hessian(h, layout, attitude_output(), ref.x, difference_steps(sigma.dx)));
    }
    auto hh = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(flight::star_camera_prediction<T>(xx, p));
    };
    return core::second_order_terms(
        argument,
        core::error_hessian(hh, nav, attitude_output(), ref.x_hat, difference_steps(ekf_sigma)));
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
    return core::second_order_terms(
        argument,
        core::error_hessian(h, layout, additive_output(2 * K), ref.x, difference_steps(sigma.dx)));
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
  return core::second_order_terms(
      argument,
      core::error_hessian(hh, nav, additive_output(2 * K), ref.x_hat, difference_steps(ekf_sigma)));
}

std::optional<core::SecondOrderTerms> RendezvousSystem::propagation_second_order(
    const core::ClosedLoopState& ref, const core::ArgumentSigmas& sigma) const {
  // The function continuous_jacobians() differentiates for F_x (Eqs. 47–56 with the wheel
  // torque command reading the gyro of the dispersed truth, x̂ held), in error coordinates.
  const core::StateLayout& layout = truth_.layout();
  const Eigen::VectorXd& x = ref.x;
  const Eigen::VectorXd& xh = ref.x_hat;
  const flight::AttitudeControlParams& c = options_.control;
  const Eigen::Vector3d torque =
      flight::attitude_torque_command<double>(xh, truth_.gyro<double>(x), c);
  const VectorXd w0 = VectorXd::Zero(truth_.noise_layout().error_size());
  const VectorXd tangent_bar = truth_.rate_tangent<double>(x, torque, w0);
  auto f = [&](const auto& xx) {
    using T = typename std::decay_t<decltype(xx)>::Scalar;
    const core::Vec3<T> u =
        flight::attitude_torque_command<T>(VecX<T>(xh.cast<T>()), truth_.gyro<T>(xx), c);
    const VecX<T> t = truth_.rate_tangent<T>(xx, u, VecX<T>(w0.cast<T>()));
    return truth::error_rate<T>(layout, xx, t, x, tangent_bar);
  };
  return core::second_order_terms(
      core::SecondOrderArgument::kTruthDispersion,
      core::error_hessian(f, layout, additive_output(layout.error_size()), x,
                          difference_steps(sigma.dx)));
}

}  // namespace lincov_mc::systems
