#pragma once

/// @file
/// First-order Gauss–Markov parameters (Eqs. 56, 58):
///
///   ṗ = −p/τ + w,   E[w(t) w(t')] = S δ(t − t'),   S = 2σ²/τ,
///
/// with σ the steady-state standard deviation of p. Exact discrete solution over Δt:
///   p_{k+1} = φ p_k + w_k,   φ = e^(−Δt/τ),   E[w_k²] = q_d = σ² (1 − e^(−2Δt/τ)).
/// τ = ∞ is a random constant: φ = 1, q_d = 0, S = 0. (The paper calls σ_p² in Eq. 58 a
/// "variance"; as the strength of a white process it can only be a PSD. This project takes the
/// scenario's σ as the steady-state σ of p and uses S = 2σ²/τ, which keeps E[p²] = σ² for all t
/// if it holds at t = 0; see docs/models/truth.md.)

#include <cmath>
#include <limits>

namespace lincov_mc::truth {

/// Time constant of a random constant (no decay, no driving noise) [s].
inline constexpr double kRandomConstant = std::numeric_limits<double>::infinity();

/// Continuous model: ṗ = −p/τ (without the noise, added by the caller) [unit/s].
/// @pre tau > 0 (τ = kRandomConstant gives 0).
template <typename T>
T markov_rate(const T& p, double tau) {
  if (std::isinf(tau)) {
    return T(0) * p;
  }
  return -p / tau;
}

/// ∂ṗ/∂p = −1/τ (Eq. A5's diagonal), 0 for τ = ∞ [1/s].
inline double markov_rate_jacobian(double tau) { return std::isinf(tau) ? 0.0 : -1.0 / tau; }

/// PSD S = 2σ²/τ of the white noise driving ṗ, 0 for τ = ∞ [unit²/s].
/// @param sigma steady-state standard deviation of p [unit]
inline double markov_psd(double tau, double sigma) {
  return std::isinf(tau) ? 0.0 : 2.0 * sigma * sigma / tau;
}

/// Exact discrete transition of a first-order Markov parameter over dt.
template <typename T>
struct MarkovStep {
  T phi;  ///< e^(−Δt/τ) [-]
  T qd;   ///< σ² (1 − e^(−2Δt/τ)) [unit²]
};

/// φ = e^(−Δt/τ), q_d = σ²(1 − e^(−2Δt/τ)) = ∫₀^Δt e^(−2s/τ) (2σ²/τ) ds; (1, 0) for τ = ∞.
/// q_d is computed as −σ² expm1(−2Δt/τ), accurate for Δt ≪ τ.
/// @pre tau > 0, dt ≥ 0.
template <typename T>
MarkovStep<T> markov_discrete(const T& dt, double tau, double sigma) {
  using std::exp;
  using std::expm1;
  if (std::isinf(tau)) {
    return MarkovStep<T>{T(1) + T(0) * dt, T(0) * dt};
  }
  return MarkovStep<T>{exp(-dt / tau), -(sigma * sigma) * expm1(T(-2.0) * dt / tau)};
}

extern template double markov_rate<double>(const double&, double);
extern template MarkovStep<double> markov_discrete<double>(const double&, double, double);

}  // namespace lincov_mc::truth
