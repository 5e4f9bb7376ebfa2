// Tests of truth/markov.hpp: the exact discrete solution of a first-order Markov parameter.

#include <gtest/gtest.h>

#include <cmath>
#include <lincov_mc/truth/markov.hpp>

#include "truth_test_util.hpp"

namespace lincov_mc::truth {
namespace {

using testing::Rng;

TEST(Markov, DiscreteVarianceReachesSteadyStateSigmaSquared) {
  // Var_{k+1} = φ² Var_k + q_d from Var_0 = 0 converges to σ² (φ²σ² + σ²(1 − φ²) = σ²).
  const double tau = 600.0;   // [s]
  const double sigma = 0.02;  // [unit]
  const double dt = 10.0;     // [s]
  const MarkovStep<double> s = markov_discrete(dt, tau, sigma);
  double var = 0.0;
  for (int k = 0; k < 2000; ++k) {  // 20000 s = 33 τ: e^(−66) ≈ 2e-29 left of the transient
    var = s.phi * s.phi * var + s.qd;
  }
  EXPECT_NEAR(var, sigma * sigma, 1e-14 * sigma * sigma);
  // Starting in steady state it stays there exactly (up to rounding) at every step.
  double v = sigma * sigma;
  for (int k = 0; k < 100; ++k) v = s.phi * s.phi * v + s.qd;
  EXPECT_NEAR(v, sigma * sigma, 1e-14 * sigma * sigma);
}

TEST(Markov, DiscreteNoiseIsTheIntegralOfThePsd) {
  // q_d = ∫₀^Δt φ(s)² S ds with S = 2σ²/τ (Eq. 56 with the PSD of markov_psd), by Simpson's rule.
  Rng rng(401);
  for (int k = 0; k < 20; ++k) {
    const double tau = rng.log_uniform(1.0, 1e5);
    const double sigma = rng.log_uniform(1e-6, 10.0);
    const double dt = tau * rng.log_uniform(1e-4, 20.0);  // Δt/τ from 1e-4 to 20
    const double S = markov_psd(tau, sigma);
    const int n = 4000;  // h ≤ τ/200: Simpson's error ~(h/τ)⁴/180 ≈ 4e-12 relative
    const double h = dt / n;
    double sum = 0.0;
    for (int i = 0; i <= n; ++i) {
      const double w = (i == 0 || i == n) ? 1.0 : (i % 2 == 1 ? 4.0 : 2.0);
      sum += w * std::exp(-2.0 * i * h / tau) * S;
    }
    const double qd_simpson = sum * h / 3.0;
    const MarkovStep<double> s = markov_discrete(dt, tau, sigma);
    EXPECT_NEAR(s.qd, qd_simpson, 1e-9 * s.qd) << "tau " << tau << " dt " << dt;
    EXPECT_NEAR(s.phi, std::exp(-dt / tau), 1e-15);
    // The steady-state variance of the continuous model, S τ / 2, is σ².
    EXPECT_NEAR(S * tau / 2.0, sigma * sigma, 1e-15 * sigma * sigma);
  }
}

TEST(Markov, SmallStepIsAccurate) {
  // expm1 keeps q_d ≈ 2σ²Δt/τ accurate for Δt ≪ τ.
  const MarkovStep<double> s = markov_discrete(1e-6, 1e6, 1.0);
  EXPECT_NEAR(s.qd, 2e-12 * (1.0 - 1e-12), 1e-26);
}

TEST(Markov, RandomConstant) {
  const MarkovStep<double> s = markov_discrete(10.0, kRandomConstant, 0.5);
  EXPECT_EQ(s.phi, 1.0);
  EXPECT_EQ(s.qd, 0.0);
  EXPECT_EQ(markov_psd(kRandomConstant, 0.5), 0.0);
  EXPECT_EQ(markov_rate(0.3, kRandomConstant), 0.0);
  EXPECT_EQ(markov_rate_jacobian(kRandomConstant), 0.0);
}

TEST(Markov, ContinuousRateAndJacobian) {
  EXPECT_DOUBLE_EQ(markov_rate(0.3, 60.0), -0.005);
  EXPECT_DOUBLE_EQ(markov_rate_jacobian(60.0), -1.0 / 60.0);
  // With a Jet, the derivative of the rate is its Jacobian.
  const core::JacobianJet p(0.3, 0);
  EXPECT_DOUBLE_EQ(markov_rate(p, 60.0).v[0], markov_rate_jacobian(60.0));
}

}  // namespace
}  // namespace lincov_mc::truth
