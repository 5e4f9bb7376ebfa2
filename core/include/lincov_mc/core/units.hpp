#pragma once

/// @file
/// Unit conversions for scenario inputs. Scenario files carry each value in the unit of its key
/// name and, for error sources, as the paper's 3σ; the typed scenario holds SI units and 1σ.
/// Every function here maps a value in the unit named on the left of `_to_` to the SI unit on
/// the right, and is constexpr.
///
/// The two "per revolution" conversions turn a growth of a standard deviation over one orbital
/// period P into the power spectral density (PSD) of a white noise. A white acceleration of PSD
/// q [m²/s³] integrated twice (a double integrator) gives a position variance q t³/3 after t, so
/// a 1σ growth σ over one period needs q = 3σ²/P³ (docs/defaults.md, "Unmodeled disturbances").
/// The CW reading of the same input is cw_downrange_accel_psd() in scenario.hpp (it needs the CW
/// process noise of cw.hpp, so it is not constexpr).

#include <numbers>

namespace lincov_mc::units {

/// π.
inline constexpr double kPi = std::numbers::pi;
/// Seconds per hour.
inline constexpr double kSecondsPerHour = 3600.0;
/// Seconds per minute.
inline constexpr double kSecondsPerMinute = 60.0;

/// Degrees to radians.
constexpr double deg_to_rad(double deg) { return deg * (kPi / 180.0); }
/// Radians to degrees.
constexpr double rad_to_deg(double rad) { return rad * (180.0 / kPi); }
/// Degrees per hour to radians per second (gyro drift rates).
constexpr double deg_per_hr_to_rad_per_s(double deg_per_hr) {
  return deg_to_rad(deg_per_hr) / kSecondsPerHour;
}
/// Degrees per second to radians per second.
constexpr double deg_per_s_to_rad_per_s(double deg_per_s) { return deg_to_rad(deg_per_s); }
/// Parts per million to a fraction (scale-factor errors): 1 ppm = 1e-6.
constexpr double ppm_to_fraction(double ppm) { return ppm * 1e-6; }
/// Percent to a fraction: 1 % = 0.01.
constexpr double percent_to_fraction(double percent) { return percent * 0.01; }
/// Milliradians to radians.
constexpr double mrad_to_rad(double mrad) { return mrad * 1e-3; }
/// Milliradians per second to radians per second.
constexpr double mrad_per_s_to_rad_per_s(double mrad_per_s) { return mrad_per_s * 1e-3; }
/// Milliradians per √s to radians per √s (angular random walk).
constexpr double mrad_per_sqrt_s_to_rad_per_sqrt_s(double mrad_per_sqrt_s) {
  return mrad_per_sqrt_s * 1e-3;
}
/// Millimetres per second to metres per second.
constexpr double mm_per_s_to_m_per_s(double mm_per_s) { return mm_per_s * 1e-3; }
/// Millinewton-metres to newton-metres.
constexpr double mn_m_to_n_m(double mn_m) { return mn_m * 1e-3; }
/// Millinewton-metres times √s to newton-metres times √s (torque amplitude spectral density).
constexpr double mn_m_sqrt_s_to_n_m_sqrt_s(double mn_m_sqrt_s) { return mn_m_sqrt_s * 1e-3; }
/// Kilometres to metres.
constexpr double km_to_m(double km) { return km * 1e3; }
/// Minutes to seconds.
constexpr double min_to_s(double min) { return min * kSecondsPerMinute; }
/// A 3σ value to the 1σ standard deviation.
constexpr double sigma3_to_sigma(double sigma3) { return sigma3 / 3.0; }
/// A 1σ standard deviation to its 3σ value.
constexpr double sigma_to_sigma3(double sigma) { return 3.0 * sigma; }

/// Orbital period P = 2π/n [s] for a mean motion n [rad/s]. @pre n > 0.
constexpr double orbit_period_s(double mean_motion_rad_per_s) {
  return 2.0 * kPi / mean_motion_rad_per_s;
}

/// PSD q of a white input to a double integrator whose output 1σ grows by `sigma_per_rev` over
/// one orbital period P: `σ²(P) = q P³/3` ⇒ `q = 3σ²/P³`.
///
/// With σ in [m] this is the white acceleration PSD [m²/s³] of the "double_integrator" reading
/// of the paper's translational disturbance (100 m/rev 3σ at 400 km gives q ≈ 1.9e-8 m²/s³);
/// with σ in [rad] it is the white angular-acceleration PSD [rad²/s³] of the rotational
/// disturbance (Eq. 72 then takes the torque PSD I q Iᵀ).
/// @param sigma_per_rev 1σ growth over one period [m] or [rad], @pre ≥ 0
/// @param period_s orbital period [s], @pre > 0
constexpr double double_integrator_psd_from_sigma_per_rev(double sigma_per_rev, double period_s) {
  return 3.0 * sigma_per_rev * sigma_per_rev / (period_s * period_s * period_s);
}

}  // namespace lincov_mc::units
