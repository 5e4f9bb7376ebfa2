#pragma once

/// @file
/// Clohessy–Wiltshire relative motion about a circular orbit, in this project's LVLH frame
/// (x downrange, y crosstrack, z altitude; frames.hpp), and CW targeting (Eqs. 107, 111).
///
/// Equations of motion (derived from Hill's equations in docs/conventions.md), n the mean motion
/// of the target orbit [rad/s]:
///
///     ẍ = −2n ż,     ÿ = −n² y,     z̈ = 2n ẋ + 3n² z.
///
/// A coelliptic orbit Δh below the target (z = −Δh, ż = 0) drifts forward at ẋ = 1.5 n Δh.
///
/// State `[r_lvlh; v_lvlh]` = [x, y, z, ẋ, ẏ, ż] in [m] and [m/s]. With θ = n t, s = sin θ,
/// c = cos θ, the transition matrix Φ(t) has the blocks (Eq. 107)
///
///     Φrr = [[1, 0, 6(s − θ)], [0, c, 0], [0, 0, 4 − 3c]]
///     Φrv = [[(4s − 3θ)/n, 0, −2(1 − c)/n], [0, s/n, 0], [2(1 − c)/n, 0, s/n]]
///     Φvr = [[0, 0, −6n(1 − c)], [0, −n s, 0], [0, 0, 3n s]]
///     Φvv = [[4c − 3, 0, −2s], [0, c, 0], [2s, 0, c]]
///
/// evaluated without cancellation at small θ (1 − c = 2 sin²(θ/2); θ − s by its series for
/// |θ| < 0.5), so the entries are accurate to a few ulps for every t.
/// The templates work with ceres::Jet (derivatives with respect to n and t) and never throw. The
/// scalar type is deduced from n alone; the other arguments convert to it implicitly where the
/// scalar allows (`cw_stm(n, 600)` with an int; a Jet needs explicit Jets, its constructor from
/// double being explicit).

#include <Eigen/Core>
#include <Eigen/LU>  // PartialPivLU
#include <cmath>
#include <type_traits>

#include "lincov_mc/core/rotation.hpp"

namespace lincov_mc::core {

/// The four 3×3 blocks of the CW transition matrix (Eq. 107).
template <typename T>
struct CwBlocks {
  Mat3<T> rr;  ///< ∂r(t)/∂r(0) [-]
  Mat3<T> rv;  ///< ∂r(t)/∂v(0) [s]
  Mat3<T> vr;  ///< ∂v(t)/∂r(0) [1/s]
  Mat3<T> vv;  ///< ∂v(t)/∂v(0) [-]
};

namespace internal {

/// θ − sin θ, by its Taylor series (8 terms, relative error < 1e-17) for |θ| < 0.5.
template <typename T>
T theta_minus_sin(const T& theta) {
  using std::sin;
  const T th2 = theta * theta;
  if (th2 < 0.25) {
    // θ³/3! − θ⁵/5! + θ⁷/7! − … − θ¹⁷/17!, Horner in θ².
    constexpr double kC[] = {
        1.0 / 6.0,        -1.0 / 120.0,        1.0 / 5040.0,          -1.0 / 362880.0,
        1.0 / 39916800.0, -1.0 / 6227020800.0, 1.0 / 1307674368000.0, -1.0 / 355687428096000.0};
    T acc = T(kC[7]);
    for (int k = 6; k >= 0; --k) {
      acc = T(kC[k]) + th2 * acc;
    }
    return th2 * theta * acc;
  }
  return theta - sin(theta);
}

/// 1 − cos θ = 2 sin²(θ/2), without cancellation near 0.
template <typename T>
T one_minus_cos(const T& theta) {
  using std::sin;
  const T s = sin(T(0.5) * theta);
  return T(2) * s * s;
}

}  // namespace internal

/// CW transition-matrix blocks Φrr, Φrv, Φvr, Φvv (Eq. 107) over a time t.
/// @param n mean motion of the target orbit [rad/s], @pre n > 0
/// @param t elapsed time [s] (may be negative)
template <typename T>
CwBlocks<T> cw_blocks(T n, std::type_identity_t<T> t) {
  using std::cos;
  using std::sin;
  const T theta = n * t;
  const T s = sin(theta);
  const T c = cos(theta);
  const T omc = internal::one_minus_cos(theta);    // 1 − cos θ
  const T tms = internal::theta_minus_sin(theta);  // θ − sin θ
  const T zero(0);
  CwBlocks<T> b;
  b.rr << T(1), zero, T(-6) * tms,  //
      zero, c, zero,                //
      zero, zero, T(1) + T(3) * omc;
  b.rv << t - T(4) * tms / n, zero, T(-2) * omc / n,  //
      zero, s / n, zero,                              //
      T(2) * omc / n, zero, s / n;
  b.vr << zero, zero, T(-6) * n * omc,  //
      zero, -n * s, zero,               //
      zero, zero, T(3) * n * s;
  b.vv << T(1) - T(4) * omc, zero, T(-2) * s,  //
      zero, c, zero,                           //
      T(2) * s, zero, c;
  return b;
}

/// CW state transition matrix Φ(t) = [[Φrr, Φrv], [Φvr, Φvv]] for the state [r_lvlh; v_lvlh]
/// (Eq. 107). Φ(0) = I, Φ(t₁ + t₂) = Φ(t₂) Φ(t₁), dΦ/dt = A Φ with A = cw_dynamics_matrix(n).
/// @param n mean motion [rad/s], @pre n > 0
/// @param t elapsed time [s]
template <typename T>
Eigen::Matrix<T, 6, 6> cw_stm(T n, std::type_identity_t<T> t) {
  const CwBlocks<T> b = cw_blocks(n, t);
  Eigen::Matrix<T, 6, 6> phi;
  phi.template topLeftCorner<3, 3>() = b.rr;
  phi.template topRightCorner<3, 3>() = b.rv;
  phi.template bottomLeftCorner<3, 3>() = b.vr;
  phi.template bottomRightCorner<3, 3>() = b.vv;
  return phi;
}

/// CW targeting (Eq. 111): the impulsive Δv, in LVLH [m/s], applied at the start of a transfer of
/// duration t_f that brings the chaser from r0_lvlh to r_des_lvlh under CW motion:
/// `Δv = Φrv(t_f)⁻¹ [r_des − Φrr(t_f) r0] − v0`, solved by LU with partial pivoting (no explicit
/// inverse). Eqs. 108–109 give r0, v0 from inertial states (relative_state_lvlh()).
/// @param n mean motion [rad/s]
/// @param t_f transfer duration t_f − t_o [s]
/// @param r0_lvlh, v0_lvlh relative position [m] and velocity [m/s] just before the burn
/// @param r_des_lvlh desired relative position at t_f [m]
/// @pre Φrv(t_f) nonsingular: n t_f not a multiple of π for the crosstrack axis (s = 0) nor
///      where 8(1 − cos θ) = 3θ sin θ in-plane (θ = n t_f, e.g. a multiple of 2π). At a singular
///      transfer time the result is not finite; no exception is thrown.
template <typename T>
Vec3<T> cw_targeting_dv(T n, std::type_identity_t<T> t_f,
                        const Vec3<std::type_identity_t<T>>& r0_lvlh,
                        const Vec3<std::type_identity_t<T>>& v0_lvlh,
                        const Vec3<std::type_identity_t<T>>& r_des_lvlh) {
  const CwBlocks<T> b = cw_blocks(n, t_f);
  const Eigen::PartialPivLU<Mat3<T>> rv_lu(b.rv);
  const Vec3<T> v_req_lvlh = rv_lu.solve(Vec3<T>(r_des_lvlh - b.rr * r0_lvlh));
  return v_req_lvlh - v0_lvlh;
}

/// Continuous-time CW dynamics matrix A, d[r; v]/dt = A [r; v]:
/// `A = [[0, I], [diag(0, −n², 3n²), [[0, 0, −2n], [0, 0, 0], [2n, 0, 0]]]]`.
/// @param n mean motion [rad/s]
Eigen::Matrix<double, 6, 6> cw_dynamics_matrix(double n);

/// Discrete process-noise covariance of CW motion driven by white acceleration noise:
/// `Qd(t) = ∫₀ᵗ Φ(s) Q Φ(s)ᵀ ds`, `Q = diag(0, 0, 0, psd_x, psd_y, psd_z)`, so that
/// `P(t) = Φ(t) P(0) Φ(t)ᵀ + Qd(t)`.
///
/// Computed by 10-point Gauss–Legendre quadrature on ⌈n t⌉ equal subintervals (at least one): the
/// integrand is a polynomial of degree ≤ 2 in s times trigonometric functions of frequency ≤ 2n,
/// so on subintervals with n h ≤ 1 the quadrature error is below 1e-24 relative and the result is
/// exact to rounding (~1e-15 relative per entry; tested against Van Loan's matrix exponential and
/// against the semigroup identity Qd(t₁+t₂) = Φ(t₂) Qd(t₁) Φ(t₂)ᵀ + Qd(t₂)). Symmetric by
/// construction.
/// @param n mean motion [rad/s], @pre n > 0
/// @param t duration [s], @pre t ≥ 0
/// @param accel_psd_lvlh white-noise acceleration power spectral densities on x, y, z [m²/s³],
///        @pre ≥ 0
/// @throws std::invalid_argument if a precondition is violated (names the value)
Eigen::Matrix<double, 6, 6> cw_process_noise(double n, double t,
                                             const Eigen::Vector3d& accel_psd_lvlh);

extern template CwBlocks<double> cw_blocks<double>(double, double);
extern template Eigen::Matrix<double, 6, 6> cw_stm<double>(double, double);
extern template Eigen::Vector3d cw_targeting_dv<double>(double, double, const Eigen::Vector3d&,
                                                        const Eigen::Vector3d&,
                                                        const Eigen::Vector3d&);

}  // namespace lincov_mc::core
