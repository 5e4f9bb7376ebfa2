#pragma once

/// @file
/// A closed-loop system's functions written once, templated on the scalar, and every autodiff
/// Jacobian of the system interface derived from them (docs/architecture.md, "Writing the
/// closed-loop functions once"; paper Sec. II.B).
///
/// A system gathers its closed-loop functions in one *functions object* `fn`, bound to a
/// reference state (its time, and what the functions read from it), whose members are templated
/// on the scalar T and called with T = double and T = JacobianJet. Every vector argument and
/// result is a `VecX<T>` in value coordinates of the named layout unless it says "tangent":
///
///     fn.truth_layout(), fn.nav_layout(), fn.report_layout()   layouts of x, x̂, the report
///     fn.measurement_layout(sensor)      layout of the sensor's output (e.g. one attitude)
///     fn.command_size(), fn.inertial_size()           n_u, n_y
///     fn.dv_command_size(m), fn.dv_noise_size(m)      n_Δu, n_Δw of maneuver m
///     fn.truth_rate(x, u)                truth tangent rate f(x, u, w = 0)          (Eq. 2)
///     fn.inertial_measurement(x)         c(x) with η = 0, n_y                       (Eq. 4)
///     fn.control(x_hat, y)               û = ĝ(x̂, ỹ), n_u                           (Eq. 20)
///     fn.nav_rate(x_hat, u, y)           navigation tangent rate f̂(x̂, û, ỹ)          (Eq. 12)
///     fn.measurement(sensor, x)          h(x) with ν = 0                            (Eq. 6)
///     fn.nav_measurement(sensor, x_hat)  ĥ(x̂)                                       (Eq. 16)
///     fn.dv_command(m, x_hat)            Δû = Δĝ(x̂), n_Δu                           (Eq. 21)
///     fn.impulse(m, x, du, dw)           truth increment d, tangent: x⁺ = x ⊕ d     (Eq. 10)
///     fn.applied_dv(m, x, du, dw)        Δv applied, in the system's Δv frame
///     fn.nav_impulse(m, x_hat, du)       navigation increment d̂, tangent            (Eq. 18)
///     fn.dv_noise_covariance(m)          covariance of Δw (double, n_Δw×n_Δw)
///     fn.nav_map(x)                      m(x)                                       (Eq. 14)
///     fn.report_truth(x), fn.report_nav(x_hat)        the report quantities
///
/// A tangent rate has the layout's error size: d/dt of a vector block, and for an attitude block
/// the rate ω with q̇ ↔ q(t + h) = δq(hω) ⊗ q(t) (the left perturbation of the layouts). The
/// derivation turns it into the rate of the error state (error_rate()). An increment is added in
/// error coordinates (x ⊕ d); the Jacobians D_x, D̂_x̂ are those of d itself (Eq. 10's x⁺ = x + d).
///
/// The double instantiations are what a system's flying code may call, so the functions the
/// Monte Carlo flies and the ones LinCov's autodiff Jacobians are derived from are the same
/// code. Along the reference `ref` (x̄ = ref.x, x̂̄ = ref.x_hat, ȳ = c(x̄), ū = ĝ(x̂̄, ȳ),
/// Δū = Δĝ(x̂̄)) the derived blocks are, in error coordinates (jacobian_check.hpp):
///
///     F_x  = ∂e/∂δx  of e(x) = rate of (φ(x) ⊖ φ(x̄)) with f(x, ĝ(x̂̄, c(x)))  (the closed loop:
///            the control reads the dispersed truth's inertial sensors, x̂ held)
///     F_u  = ∂e/∂u at x̄,   C_x = ∂c/∂δx,   Ĝ_x̂ = ∂ĝ/∂δx̂ at ȳ,
///     F̂_x̂ = ∂ê/∂δx̂ at (ū, ȳ),   F̂_u = ∂ê/∂u,   F̂_ỹ = ∂ê/∂ỹ   (ê the same rate of f̂),
///     H_x  = ∂[h(x) ⊖ h(x̄)]/∂δx,   Ĥ_x̂ = ∂[ĥ(x̂) ⊖ ĥ(x̂̄)]/∂δx̂,
///     ΔĜ_x̂ = ∂Δĝ/∂δx̂,   D_x, D_Δu, D_Δw = ∂d/∂(δx, Δu, Δw) at (x̄, Δū, 0),
///     D̂_x̂, D̂_Δu = ∂d̂/∂(δx̂, Δu) at (x̂̄, Δū),   A_x, A_Δu, A_Δw the same of applied_dv,
///     S_Δw = D_Δw S D_Δwᵀ,   dv_app_xhat = A_Δu ΔĜ_x̂,   dv_app_noise = A_Δw S A_Δwᵀ,
///     M_x = ∂[m(x) ⊖ m(x̄)]/∂δx,   R_x, R̂_x̂ likewise,
///
/// each by autodiff_jacobian() (Jets of kJacobianChunk derivatives). The noise matrices
/// (S_w, S_η, Ŝ_w, Ŝ_η, Ĉ_x̂, R_ν, R̂_ν, K̂) are not Jacobians: the system fills them as for its
/// hand-written path. Discrete inertial measurements (Δỹ, Eq. 8) are not part of the function
/// set: D̂_Δy, ΔC_x and S_Δη come out empty.

#include <Eigen/Core>
#include <Eigen/LU>
#include <type_traits>
#include <utility>

#include "lincov_mc/core/closed_loop_system.hpp"
#include "lincov_mc/core/flight_modes.hpp"
#include "lincov_mc/core/hessian.hpp"
#include "lincov_mc/core/jacobian_check.hpp"
#include "lincov_mc/core/rotation.hpp"
#include "lincov_mc/core/state_layout.hpp"

namespace lincov_mc::core {

/// The rate of the error state at x = x̄ ⊕ δ, for the flow φ_t of a tangent rate:
///
///     e(x) = d/dt [ φ_t(x) ⊖ φ_t(x̄) ] at t = 0,
///
/// vector blocks e = ẋ(x) − ẋ(x̄); attitude blocks, with φ = Log(q ⊗ q̄*) and the tangent rates
/// ω = ω(x), ω̄ = ω(x̄), e_θ = J(−φ)⁻¹ ω − J(φ)⁻¹ ω̄ (J = delta_dcm_right_jacobian), whose
/// derivative at φ = 0 is δω − [ω̄×] δθ. Length layout.error_size().
/// @param tangent the tangent rate at x (attitude entries = ω)
/// @param x_bar, tangent_bar the reference point and its tangent rate
template <typename T>
VecX<T> error_rate(const StateLayout& layout, const VecX<T>& x, const VecX<T>& tangent,
                   const Eigen::VectorXd& x_bar, const Eigen::VectorXd& tangent_bar) {
  VecX<T> e(layout.error_size());
  for (const StateBlock& b : layout.blocks()) {
    if (b.kind == BlockKind::kVector) {
      e.segment(b.error_offset, b.size) =
          tangent.segment(b.error_offset, b.size) -
          tangent_bar.segment(b.error_offset, b.size).template cast<T>();
    } else {
      const Quat<T> q = x.template segment<4>(b.offset);
      const Quat<T> q_bar = x_bar.segment<4>(b.offset).template cast<T>();
      const Vec3<T> phi = quat_to_rotvec(quat_multiply(q, quat_conjugate(q_bar)));
      const Mat3<T> left = delta_dcm_right_jacobian(Vec3<T>(-phi)).inverse();
      const Mat3<T> right = delta_dcm_right_jacobian(phi).inverse();
      e.template segment<3>(b.error_offset) =
          left * Vec3<T>(tangent.template segment<3>(b.error_offset)) -
          right * Vec3<T>(tangent_bar.segment<3>(b.error_offset).template cast<T>());
    }
  }
  return e;
}

namespace internal {

/// `v` as a VecX<T> (a reference point held fixed while another argument carries the Jets).
template <typename T>
VecX<T> held(const Eigen::VectorXd& v) {
  return v.template cast<T>();
}

/// autodiff_jacobian() of f with additive input and output sizes given as layouts or sizes;
/// a rows×0 or 0×cols Jacobian (a system without continuous commands, say) is returned empty
/// without calling f (a layout has no block of size 0).
template <typename F, typename In, typename Out>
Eigen::MatrixXd jacobian_or_empty(F&& f, const In& in, const Out& out, const Eigen::VectorXd& at) {
  const auto error_size = [](const auto& l) {
    if constexpr (std::is_same_v<std::decay_t<decltype(l)>, StateLayout>) {
      return l.error_size();
    } else {
      return static_cast<int>(l);
    }
  };
  const int rows = error_size(out);
  const int cols = error_size(in);
  if (rows == 0 || cols == 0) return Eigen::MatrixXd::Zero(rows, cols);
  const auto layout = [](const auto& l) {
    if constexpr (std::is_same_v<std::decay_t<decltype(l)>, StateLayout>) {
      return l;
    } else {
      return additive_layout(static_cast<int>(l));
    }
  };
  return autodiff_jacobian(std::forward<F>(f), layout(in), layout(out), at);
}

}  // namespace internal

namespace internal {
/// The function F_x is the Jacobian of (file comment): the error rate e(x) of the truth with the
/// control reading the dispersed truth's inertial sensors, x̂ held at x̂̄; t_bar its tangent rate
/// at x̄.
template <typename Fn>
auto closed_loop_error_rate(const Fn& fn, const Eigen::VectorXd& x_bar,
                            const Eigen::VectorXd& xh_bar, const Eigen::VectorXd& t_bar) {
  return [&fn, &x_bar, &xh_bar, &t_bar](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    const VecX<T> u = fn.control(held<T>(xh_bar), fn.inertial_measurement(x));
    return error_rate<T>(fn.truth_layout(), x, fn.truth_rate(x, u), x_bar, t_bar);
  };
}
}  // namespace internal

/// F_x, F_u, C_x, Ĝ_x̂, F̂_x̂, F̂_u, F̂_ỹ along `ref` (file comment); the noise members are left
/// empty for the system to fill.
template <typename Fn>
ContinuousJacobians derive_continuous_jacobians(const Fn& fn, const ClosedLoopState& ref) {
  const StateLayout& truth = fn.truth_layout();
  const StateLayout& nav = fn.nav_layout();
  const Eigen::VectorXd& x_bar = ref.x;
  const Eigen::VectorXd& xh_bar = ref.x_hat;
  const Eigen::VectorXd y_bar = fn.inertial_measurement(x_bar);
  const Eigen::VectorXd u_bar = fn.control(xh_bar, y_bar);
  const Eigen::VectorXd t_bar = fn.truth_rate(x_bar, u_bar);
  const Eigen::VectorXd th_bar = fn.nav_rate(xh_bar, u_bar, y_bar);
  const int n = truth.error_size();
  const int nh = nav.error_size();
  const int n_u = fn.command_size();
  const int n_y = fn.inertial_size();
  using internal::jacobian_or_empty;
  ContinuousJacobians J;
  J.F_x = jacobian_or_empty(internal::closed_loop_error_rate(fn, x_bar, xh_bar, t_bar), truth, n,
                            x_bar);
  J.F_u = jacobian_or_empty(
      [&](const auto& u) {
        using T = typename std::decay_t<decltype(u)>::Scalar;
        const VecX<T> x = internal::held<T>(x_bar);
        return error_rate<T>(truth, x, fn.truth_rate(x, VecX<T>(u)), x_bar, t_bar);
      },
      n_u, n, u_bar);
  J.C_x = jacobian_or_empty([&](const auto& x) { return fn.inertial_measurement(x); }, truth, n_y,
                            x_bar);
  J.G_hat_xhat = jacobian_or_empty(
      [&](const auto& xh) {
        using T = typename std::decay_t<decltype(xh)>::Scalar;
        return fn.control(xh, internal::held<T>(y_bar));
      },
      nav, n_u, xh_bar);
  J.F_hat_xhat = jacobian_or_empty(
      [&](const auto& xh) {
        using T = typename std::decay_t<decltype(xh)>::Scalar;
        return error_rate<T>(nav, xh,
                             fn.nav_rate(xh, internal::held<T>(u_bar), internal::held<T>(y_bar)),
                             xh_bar, th_bar);
      },
      nav, nh, xh_bar);
  J.F_hat_u = jacobian_or_empty(
      [&](const auto& u) {
        using T = typename std::decay_t<decltype(u)>::Scalar;
        const VecX<T> xh = internal::held<T>(xh_bar);
        return error_rate<T>(nav, xh, fn.nav_rate(xh, VecX<T>(u), internal::held<T>(y_bar)), xh_bar,
                             th_bar);
      },
      n_u, nh, u_bar);
  J.F_hat_y = jacobian_or_empty(
      [&](const auto& y) {
        using T = typename std::decay_t<decltype(y)>::Scalar;
        const VecX<T> xh = internal::held<T>(xh_bar);
        return error_rate<T>(nav, xh, fn.nav_rate(xh, internal::held<T>(u_bar), VecX<T>(y)), xh_bar,
                             th_bar);
      },
      n_y, nh, y_bar);
  return J;
}

/// H_x and Ĥ_x̂ of sensor `sensor` along `ref` (file comment) into J.
template <typename Fn>
void derive_measurement_jacobians(const Fn& fn, const ClosedLoopState& ref, int sensor,
                                  MeasurementJacobians& J) {
  const StateLayout& out = fn.measurement_layout(sensor);
  J.H_x = autodiff_jacobian([&](const auto& x) { return fn.measurement(sensor, x); },
                            fn.truth_layout(), out, ref.x);
  J.H_hat_xhat = autodiff_jacobian([&](const auto& xh) { return fn.nav_measurement(sensor, xh); },
                                   fn.nav_layout(), out, ref.x_hat);
}

/// Every member of ManeuverJacobians of maneuver `maneuver` along `ref` (file comment).
template <typename Fn>
ManeuverJacobians derive_maneuver_jacobians(const Fn& fn, const ClosedLoopState& ref,
                                            int maneuver) {
  const StateLayout& truth = fn.truth_layout();
  const StateLayout& nav = fn.nav_layout();
  const int m = maneuver;
  const Eigen::VectorXd& x_bar = ref.x;
  const Eigen::VectorXd& xh_bar = ref.x_hat;
  const Eigen::VectorXd du_bar = fn.dv_command(m, xh_bar);
  const Eigen::VectorXd dw_bar = Eigen::VectorXd::Zero(fn.dv_noise_size(m));
  const int n_du = fn.dv_command_size(m);
  const int n_dw = fn.dv_noise_size(m);
  const int n = truth.error_size();
  const int nh = nav.error_size();
  const int n_dv = static_cast<int>(fn.applied_dv(m, x_bar, du_bar, dw_bar).size());
  using internal::jacobian_or_empty;
  // One argument of (x, Δu, Δw) carries the Jets, the others are held at the reference.
  auto truth_partials = [&](auto&& g, int out, Eigen::MatrixXd& d_x, Eigen::MatrixXd& d_du,
                            Eigen::MatrixXd& d_dw) {
    d_x = jacobian_or_empty(
        [&](const auto& x) {
          using T = typename std::decay_t<decltype(x)>::Scalar;
          return g(x, internal::held<T>(du_bar), internal::held<T>(dw_bar));
        },
        truth, out, x_bar);
    d_du = jacobian_or_empty(
        [&](const auto& du) {
          using T = typename std::decay_t<decltype(du)>::Scalar;
          return g(internal::held<T>(x_bar), VecX<T>(du), internal::held<T>(dw_bar));
        },
        n_du, out, du_bar);
    d_dw = jacobian_or_empty(
        [&](const auto& dw) {
          using T = typename std::decay_t<decltype(dw)>::Scalar;
          return g(internal::held<T>(x_bar), internal::held<T>(du_bar), VecX<T>(dw));
        },
        n_dw, out, dw_bar);
  };
  ManeuverJacobians J;
  Eigen::MatrixXd D_dw, A_du, A_dw;
  truth_partials(
      [&](const auto& x, const auto& du, const auto& dw) { return fn.impulse(m, x, du, dw); }, n,
      J.D_x, J.D_du, D_dw);
  truth_partials(
      [&](const auto& x, const auto& du, const auto& dw) { return fn.applied_dv(m, x, du, dw); },
      n_dv, J.dv_app_x, A_du, A_dw);
  J.DeltaG_hat_xhat =
      jacobian_or_empty([&](const auto& xh) { return fn.dv_command(m, xh); }, nav, n_du, xh_bar);
  J.D_hat_xhat = jacobian_or_empty(
      [&](const auto& xh) {
        using T = typename std::decay_t<decltype(xh)>::Scalar;
        return fn.nav_impulse(m, xh, internal::held<T>(du_bar));
      },
      nav, nh, xh_bar);
  J.D_hat_du = jacobian_or_empty(
      [&](const auto& du) {
        using T = typename std::decay_t<decltype(du)>::Scalar;
        return fn.nav_impulse(m, internal::held<T>(xh_bar), VecX<T>(du));
      },
      n_du, nh, du_bar);
  const Eigen::MatrixXd S = fn.dv_noise_covariance(m);
  J.S_dw = D_dw * S * D_dw.transpose();
  J.dv_com_xhat = J.DeltaG_hat_xhat;
  J.dv_app_xhat = A_du * J.DeltaG_hat_xhat;
  J.dv_app_noise = A_dw * S * A_dw.transpose();
  J.D_hat_dy = Eigen::MatrixXd::Zero(nh, 0);
  J.DeltaC_x = Eigen::MatrixXd::Zero(0, n);
  J.S_deta = Eigen::MatrixXd::Zero(0, 0);
  return J;
}

/// M_x = ∂[m(x) ⊖ m(x̄)]/∂δx along `ref`.
template <typename Fn>
Eigen::MatrixXd derive_nav_map_jacobian(const Fn& fn, const ClosedLoopState& ref) {
  return autodiff_jacobian([&](const auto& x) { return fn.nav_map(x); }, fn.truth_layout(),
                           fn.nav_layout(), ref.x);
}

/// R_x and R̂_x̂ along `ref`.
template <typename Fn>
ReportJacobians derive_report_jacobians(const Fn& fn, const ClosedLoopState& ref) {
  ReportJacobians J;
  J.R_x = autodiff_jacobian([&](const auto& x) { return fn.report_truth(x); }, fn.truth_layout(),
                            fn.report_layout(), ref.x);
  J.R_hat_xhat = autodiff_jacobian([&](const auto& xh) { return fn.report_nav(xh); },
                                   fn.nav_layout(), fn.report_layout(), ref.x_hat);
  return J;
}

// ---------------------------------------------------------------------------------------------
// Second-order terms for LinCov's validity index (docs/validity.md), from the same functions:
// error_hessian() of each with central-difference steps `steps` (one per input error component;
// ≤ 0 leaves it out) that the system chooses from the arguments' σ.

/// Central-difference steps of the second-order terms: 1 % of each argument's standard deviation
/// (zero: left out), at most 1e-3 in the state's unit (m, m/s, rad). The truncation error of the
/// difference is (h/L)² relative for a model that curves on the length L (the range, for the
/// cameras): the cap keeps it below 3e-6 down to Example B's 0.6 m where σ exceeds the range (a
/// step of 1 % of a 1-km inertial σ would cross the camera's singularity at 10 m); rounding (the
/// Jacobians are exact Jets) stays below 1e-6 of the inertial positions' 7e6 m at the 1-mm cap.
inline Eigen::VectorXd second_order_steps(const Eigen::VectorXd& sigma) {
  return (0.01 * sigma.cwiseMax(0.0)).cwiseMin(1e-3);
}

/// ½ δᵀ∇²h δ of sensor `sensor`: with kTruthDispersion of h = fn.measurement over the truth's
/// error coordinates at x̄ (the linearized filter's ĥ(x̂̄) + Ĥ δx̂ against h(x)); with any other
/// argument (kEkfUpdate: the EKF's ĥ and Ĥ taken at x̂) of ĥ = fn.nav_measurement at x̂̄.
template <typename Fn>
SecondOrderTerms derive_measurement_second_order(const Fn& fn, const ClosedLoopState& ref,
                                                 int sensor, SecondOrderArgument argument,
                                                 const Eigen::VectorXd& steps) {
  if (argument == SecondOrderArgument::kTruthDispersion) {
    return second_order_terms(
        argument, error_hessian([&](const auto& x) { return fn.measurement(sensor, x); },
                                fn.truth_layout(), fn.measurement_layout(sensor), ref.x, steps));
  }
  return second_order_terms(
      argument, error_hessian([&](const auto& xh) { return fn.nav_measurement(sensor, xh); },
                              fn.nav_layout(), fn.measurement_layout(sensor), ref.x_hat, steps));
}

/// The measurement's term for the flight software's filter: the linearized filter (kReference)
/// predicts ĥ(x̂̄) + Ĥ(x̂ ⊖ x̂̄) against the truth's h(x), ½ δxᵀ∇²h δx (kTruthDispersion, steps
/// from σ of δx); an EKF evaluates ĥ and Ĥ at x̂, departing from LinCov's Ĥ on the reference by
/// δx̂ᵀ∇²ĥ δe + ½ δeᵀ∇²ĥ δe (kEkfUpdate), seen by both δx̂ and δe: steps of the larger σ.
template <typename Fn>
SecondOrderTerms derive_measurement_second_order(const Fn& fn, const ClosedLoopState& ref,
                                                 int sensor, FilterMode filter,
                                                 const ArgumentSigmas& sigma) {
  if (filter == FilterMode::kReference) {
    return derive_measurement_second_order(fn, ref, sensor, SecondOrderArgument::kTruthDispersion,
                                           second_order_steps(sigma.dx));
  }
  return derive_measurement_second_order(fn, ref, sensor, SecondOrderArgument::kEkfUpdate,
                                         second_order_steps(sigma.de.cwiseMax(sigma.dx_hat)));
}

/// ½ δx̂ᵀ∇²Δĝ δx̂ of maneuver m's command (kNavigationDispersion: the command is computed from x̂).
template <typename Fn>
SecondOrderTerms derive_dv_command_second_order(const Fn& fn, const ClosedLoopState& ref,
                                                int maneuver, const Eigen::VectorXd& steps) {
  return second_order_terms(
      SecondOrderArgument::kNavigationDispersion,
      error_hessian([&](const auto& xh) { return fn.dv_command(maneuver, xh); }, fn.nav_layout(),
                    internal::additive_layout(fn.dv_command_size(maneuver)), ref.x_hat, steps));
}

/// ½ δxᵀ∇²e δx of the closed-loop truth's error rate, the function F_x is the Jacobian of
/// (kTruthDispersion).
template <typename Fn>
SecondOrderTerms derive_propagation_second_order(const Fn& fn, const ClosedLoopState& ref,
                                                 const Eigen::VectorXd& steps) {
  const Eigen::VectorXd y_bar = fn.inertial_measurement(ref.x);
  const Eigen::VectorXd u_bar = fn.control(ref.x_hat, y_bar);
  const Eigen::VectorXd t_bar = fn.truth_rate(ref.x, u_bar);
  const StateLayout& truth = fn.truth_layout();
  return second_order_terms(
      SecondOrderArgument::kTruthDispersion,
      error_hessian(internal::closed_loop_error_rate(fn, ref.x, ref.x_hat, t_bar), truth,
                    internal::additive_layout(truth.error_size()), ref.x, steps));
}

}  // namespace lincov_mc::core
