// Unit conversions of scenario inputs, and the two "per revolution" disturbance conversions
// checked against their defining properties.

#include "lincov_mc/core/units.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "lincov_mc/core/cw.hpp"
#include "lincov_mc/core/frames.hpp"
#include "lincov_mc/core/scenario.hpp"

namespace lincov_mc::units {
namespace {

// A product or quotient of exactly representable factors: within a couple of ulps.
constexpr double kRel = 4e-16;

void ExpectRel(double actual, double expected, double rel = kRel) {
  EXPECT_NEAR(actual, expected, rel * std::abs(expected)) << "actual " << actual;
}

TEST(Units, AnglesAndRates) {
  ExpectRel(deg_to_rad(180.0), kPi);
  ExpectRel(rad_to_deg(kPi / 2.0), 90.0);
  ExpectRel(deg_per_hr_to_rad_per_s(3600.0), kPi / 180.0);
  ExpectRel(deg_per_hr_to_rad_per_s(1.0), 4.84813681109536e-06, 1e-14);
  ExpectRel(deg_per_s_to_rad_per_s(1.0), kPi / 180.0);
  ExpectRel(mrad_to_rad(1.0), 1e-3);
  ExpectRel(mrad_per_s_to_rad_per_s(0.01), 1e-5);
  ExpectRel(mrad_per_sqrt_s_to_rad_per_sqrt_s(0.05), 5e-5);
}

TEST(Units, RelativeAndMechanical) {
  ExpectRel(ppm_to_fraction(300.0), 3e-4);
  ExpectRel(percent_to_fraction(15.0), 0.15);
  ExpectRel(mm_per_s_to_m_per_s(0.1), 1e-4);
  ExpectRel(mn_m_to_n_m(0.1), 1e-4);
  ExpectRel(mn_m_sqrt_s_to_n_m_sqrt_s(0.01), 1e-5);
  ExpectRel(km_to_m(400.0), 4e5);
  ExpectRel(min_to_s(5.0), 300.0);
  ExpectRel(sigma3_to_sigma(0.3), 0.1);
  ExpectRel(sigma_to_sigma3(sigma3_to_sigma(7.0)), 7.0);
}

TEST(Units, AreConstexpr) {
  static_assert(km_to_m(1.0) == 1000.0);
  static_assert(min_to_s(2.0) == 120.0);
  static_assert(sigma3_to_sigma(3.0) == 1.0);
  static_assert(double_integrator_psd_from_sigma_per_rev(1.0, 1.0) == 3.0);
  SUCCEED();
}

TEST(Units, OrbitPeriod) {
  const double n = core::mean_motion(3.986004418e14, 6778137.0);
  ExpectRel(orbit_period_s(n) * n, 2.0 * kPi);
  EXPECT_NEAR(orbit_period_s(n), 5553.624, 1e-3);
}

// Defining property: a white acceleration of PSD q through a double integrator gives
// σ²(t) = q t³/3; with the returned q, σ(P) is the input.
TEST(Units, DoubleIntegratorPsdGivesBackSigmaAfterOneRevolution) {
  const double period = 5553.624271252229;
  const double sigma = 100.0 / 3.0;
  const double q = double_integrator_psd_from_sigma_per_rev(sigma, period);
  EXPECT_NEAR(q, 1.946e-8, 0.001e-8);  // "≈ 1.9e-8 m²/s³" (docs/numerics.md)
  ExpectRel(std::sqrt(q * period * period * period / 3.0), sigma, 1e-15);

  // The same q through the exact discrete double integrator ∫₀ᴾ Φ Q Φᵀ ds, Φ = [[1, s], [0, 1]]:
  // position variance ∫₀ᴾ s² q ds = q P³/3, by 10-point Simpson on a cubic (exact).
  double integral = 0.0;
  const int steps = 10;
  for (int k = 0; k <= steps; ++k) {
    const double s = period * k / steps;
    const double w = (k == 0 || k == steps) ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
    integral += w * q * s * s;
  }
  integral *= period / steps / 3.0;
  ExpectRel(std::sqrt(integral), sigma, 1e-14);

  // Rotational: 0.05 rad/rev 3σ.
  const double q_rot = double_integrator_psd_from_sigma_per_rev(0.05 / 3.0, period);
  ExpectRel(std::sqrt(q_rot * std::pow(period, 3) / 3.0), 0.05 / 3.0, 1e-15);
}

// Defining property: the CW downrange σ after one period, driven by the returned isotropic q,
// is the input.
TEST(Units, CwDownrangePsdGivesBackSigmaThroughCwDynamics) {
  const double n = core::mean_motion(3.986004418e14, 6778137.0);
  const double period = orbit_period_s(n);
  const double sigma = 100.0 / 3.0;
  const double q = core::cw_downrange_accel_psd(sigma, n);
  const Eigen::Matrix<double, 6, 6> qd =
      core::cw_process_noise(n, period, Eigen::Vector3d::Constant(q));
  ExpectRel(std::sqrt(qd(0, 0)), sigma, 1e-13);
  // About 0.084× the double-integrator reading (docs/numerics.md: 1.6e-9 vs 1.9e-8).
  EXPECT_NEAR(q, 1.637e-9, 0.001e-9);
  EXPECT_NEAR(q / double_integrator_psd_from_sigma_per_rev(sigma, period), 0.0841, 0.0005);
  EXPECT_DOUBLE_EQ(core::cw_downrange_accel_psd(0.0, n), 0.0);
  EXPECT_THROW((void)core::cw_downrange_accel_psd(-1.0, n), std::invalid_argument);
  EXPECT_THROW((void)core::cw_downrange_accel_psd(1.0, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace lincov_mc::units
