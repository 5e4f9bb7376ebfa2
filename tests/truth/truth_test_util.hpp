#pragma once

/// @file
/// Helpers of the truth-model tests: a local seeded random source with its own mapping to
/// uniform numbers (never rand() or Eigen::Random), random points along rendezvous conditions,
/// and a registry of the worst Jacobian-check error per function, printed at the end.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <lincov_mc/core/jacobian_check.hpp>
#include <lincov_mc/core/rotation.hpp>
#include <lincov_mc/core/state_layout.hpp>
#include <map>
#include <random>
#include <string>
#include <vector>

namespace lincov_mc::truth::testing {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDeg = kPi / 180.0;
/// Number of random points per Jacobian (the brief asks for at least 20).
inline constexpr int kPoints = 40;
/// Relative tolerance of every Jacobian check (core::compare_jacobians' norm).
inline constexpr double kJacobianRelTol = 1e-8;

/// Seeded random source; uniforms from the engine's raw 64-bit output by our own mapping
/// (top 53 bits × 2⁻⁵³), normals by Box–Muller, so results do not depend on the standard library.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [a, b).
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Standard normal (Box–Muller, cosine branch).
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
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
    return Eigen::Vector4d(a * std::sin(2.0 * kPi * u2), a * std::cos(2.0 * kPi * u2),
                           b * std::sin(2.0 * kPi * u3), b * std::cos(2.0 * kPi * u3));
  }
  /// Position at an altitude uniform in 300–800 km, in a random direction [m].
  Eigen::Vector3d leo_position() { return (6378137.0 + uniform(300e3, 800e3)) * unit_vector(); }
  /// Near-circular velocity at r_i, in a random orbit plane through r_i, ±1 % speed [m/s].
  Eigen::Vector3d leo_velocity(const Eigen::Vector3d& r_i) {
    const Eigen::Vector3d along = r_i.cross(unit_vector()).normalized();
    const double speed = std::sqrt(3.986004418e14 / r_i.norm()) * uniform(0.99, 1.01);
    return speed * along + box(5.0);
  }
  /// Relative position of range log-uniform in 0.5 m – 20 km [m].
  Eigen::Vector3d relative_position() { return log_uniform(0.5, 20e3) * unit_vector(); }
  /// Angular velocity of magnitude up to 10 deg/s [rad/s].
  Eigen::Vector3d body_rate() { return uniform(0.0, 10.0 * kDeg) * unit_vector(); }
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

/// Worst result per Jacobian over the whole test binary, printed at exit.
class CheckRegistry {
 public:
  static CheckRegistry& instance() {
    static CheckRegistry registry;
    return registry;
  }
  void add(const core::JacobianCheckResult& r) { core::accumulate(results_[r.function], r); }
  ~CheckRegistry() {
    if (results_.empty()) return;
    std::vector<core::JacobianCheckResult> rows;
    for (const auto& [name, r] : results_) rows.push_back(r);
    std::printf("\n%s", core::format_jacobian_check_table(rows).c_str());
  }

 private:
  std::map<std::string, core::JacobianCheckResult> results_;
};

/// Checks j_hand against autodiff of f at x_bar with the core checker (rel_tol 1e-8): the
/// autodiff Jacobian is computed once and compared block by block of the input layout, so each
/// partial (e.g. J_force_r, J_force_v) is judged against its own scale, not against the largest
/// entry of a row that mixes units. Each block is recorded as "<base>_<block> <tag>"; the merged
/// result is returned (pass iff every block passes).
template <typename F>
core::JacobianCheckResult check(const std::string& base, const std::string& tag, F&& f,
                                const core::StateLayout& in, const core::StateLayout& out,
                                const Eigen::VectorXd& x_bar, const Eigen::MatrixXd& j_hand) {
  core::JacobianCheckOptions options;
  options.rel_tol = kJacobianRelTol;
  const Eigen::MatrixXd j_ad = core::autodiff_jacobian(f, in, out, x_bar);
  core::JacobianCheckResult total;
  total.function = base + " " + tag;
  for (const core::StateBlock& b : in.blocks()) {
    const core::JacobianCheckResult r = core::compare_jacobians(
        base + "_" + b.name + " " + tag, j_ad.middleCols(b.error_offset, b.error_size),
        j_hand.middleCols(b.error_offset, b.error_size), options);
    CheckRegistry::instance().add(r);
    core::accumulate(total, r);
  }
  return total;
}

/// gtest assertion on a check result, printing the worst matrices on failure.
inline ::testing::AssertionResult Passed(const core::JacobianCheckResult& r) {
  if (r.pass) return ::testing::AssertionSuccess();
  Eigen::IOFormat fmt(Eigen::FullPrecision, 0, ", ", "\n", "[", "]");
  return ::testing::AssertionFailure() << core::format_jacobian_check_line(r) << "\nautodiff:\n"
                                       << r.worst_autodiff.format(fmt) << "\nhand:\n"
                                       << r.worst_hand.format(fmt);
}

}  // namespace lincov_mc::truth::testing
