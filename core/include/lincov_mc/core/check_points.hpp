#pragma once

/// @file
/// The seeded generator of the random points every hand-written Jacobian is checked at (truth/,
/// flight/ and the systems' checks; core/jacobian_check.hpp): its own mapping from a 64-bit
/// engine to uniform numbers (never rand(), std::normal_distribution or Eigen::Random, whose
/// outputs differ between standard libraries), so a seed names the same points everywhere, and
/// the draws along rendezvous conditions the checks share.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <random>

#include "lincov_mc/core/gravity.hpp"

namespace lincov_mc::core {

namespace check_points {
inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDeg = kPi / 180.0;
}  // namespace check_points

/// Seeded random source; uniforms from the engine's raw 64-bit output by our own mapping
/// (top 53 bits × 2⁻⁵³), normals by Box–Muller, so results do not depend on the standard library.
class CheckPointRng {
 public:
  explicit CheckPointRng(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Standard normal (Box–Muller, cosine branch).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * check_points::kPi * u2);
  }
  /// Log-uniform in [a, b], a > 0.
  double log_uniform(double a, double b) { return std::exp(uniform(std::log(a), std::log(b))); }
  /// Uniformly distributed unit vector.
  Eigen::Vector3d unit_vector() {
    Eigen::Vector3d v(normal(), normal(), normal());
    return v.normalized();
  }
  /// Vector with each component uniform in [−a, a].
  Eigen::Vector3d box(double a) {
    return Eigen::Vector3d(uniform(-a, a), uniform(-a, a), uniform(-a, a));
  }
  /// Uniformly distributed unit quaternion [x, y, z, w] (Shoemake's method): anywhere on S³.
  Eigen::Vector4d quaternion() {
    const double u1 = uniform();
    const double u2 = uniform();
    const double u3 = uniform();
    const double a = std::sqrt(1.0 - u1);
    const double b = std::sqrt(u1);
    return Eigen::Vector4d(
        a * std::sin(2.0 * check_points::kPi * u2), a * std::cos(2.0 * check_points::kPi * u2),
        b * std::sin(2.0 * check_points::kPi * u3), b * std::cos(2.0 * check_points::kPi * u3));
  }
  /// Position at an altitude uniform in 300–800 km, in a random direction [m].
  Eigen::Vector3d leo_position() { return (kEarthRadius + uniform(300e3, 800e3)) * unit_vector(); }
  /// Near-circular velocity at r_i, in a random orbit plane through r_i, ±1 % speed [m/s].
  Eigen::Vector3d leo_velocity(const Eigen::Vector3d& r_i) {
    const Eigen::Vector3d along = r_i.cross(unit_vector()).normalized();
    const double speed = std::sqrt(kEarthMu / r_i.norm()) * uniform(0.99, 1.01);
    return speed * along + box(5.0);
  }
  /// Relative position of range log-uniform in 0.5 m – 20 km [m].
  Eigen::Vector3d relative_position() { return log_uniform(0.5, 20e3) * unit_vector(); }
  /// Angular velocity of magnitude up to 10 deg/s [rad/s].
  Eigen::Vector3d body_rate() { return uniform(0.0, 10.0 * check_points::kDeg) * unit_vector(); }
  /// A parameter error vector: zero (the reference) for point % 4 == 0, small otherwise, and
  /// large (0.3 per component) for point % 4 == 3 to exercise the exact (non-Taylor) branches.
  Eigen::Vector3d parameter(int point, double small) {
    if (point % 4 == 0) return Eigen::Vector3d::Zero();
    if (point % 4 == 3) return box(0.3);
    return box(small);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace lincov_mc::core
