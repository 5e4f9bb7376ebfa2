#pragma once

/// @file
/// Shared GoogleTest helpers: matrix comparison with a readable failure message, Jet comparison,
/// tolerances named from machine epsilon, and a local seeded random generator (never rand() or
/// Eigen::Random).

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <sstream>

namespace lincov_mc::testing {

/// Machine epsilon of double, 2^-52 ≈ 2.2e-16.
inline constexpr double kEps = std::numeric_limits<double>::epsilon();
/// A few dozen ulps: exact algebra and single-formula round trips (≈ 1.4e-14).
inline constexpr double kTightTol = 64 * kEps;
/// Thousands of ulps: results of sums and short iterations (≈ 9.1e-13).
inline constexpr double kMediumTol = 4096 * kEps;
/// A million ulps: numerical integration, matrix exponentials, long products (≈ 2.3e-10).
inline constexpr double kLooseTol = 1048576 * kEps;

/// How CompareMatrices() measures an entry's difference d_ij = |a_ij − b_ij|.
enum class MatrixCompareType {
  kAbsolute,      ///< d_ij ≤ tol
  kRelative,      ///< d_ij ≤ tol · max(|a_ij|, |b_ij|) (two exact zeros pass)
  kNormRelative,  ///< d_ij ≤ tol · max_kl max(|a_kl|, |b_kl|) (relative to the largest entry)
};

/// Compares two matrices entry by entry; on failure the message holds both matrices (17 digits),
/// their difference and the worst entry. Sizes must match; NaNs always fail.
::testing::AssertionResult CompareMatrices(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                           double tol,
                                           MatrixCompareType type = MatrixCompareType::kAbsolute);

/// Passes if |x − y| ≤ tol · max(1, |x|, |y|) for the value and every derivative component.
template <int N>
::testing::AssertionResult JetClose(const ceres::Jet<double, N>& a, const ceres::Jet<double, N>& b,
                                    double tol) {
  auto close = [tol](double x, double y) {
    return std::abs(x - y) <= tol * std::max({1.0, std::abs(x), std::abs(y)});
  };
  bool ok = close(a.a, b.a);
  for (int k = 0; k < N; ++k) ok = ok && close(a.v[k], b.v[k]);
  if (ok) return ::testing::AssertionSuccess();
  std::ostringstream msg;
  msg.precision(17);
  msg << "Jets differ beyond tol " << tol << ":\n  a = " << a << "\n  b = " << b;
  return ::testing::AssertionFailure() << msg.str();
}

/// JetClose() against an expected value and gradient.
template <int N>
::testing::AssertionResult JetClose(const ceres::Jet<double, N>& a, double value,
                                    const Eigen::Matrix<double, N, 1>& gradient, double tol) {
  return JetClose(a, ceres::Jet<double, N>(value, gradient), tol);
}

/// Local seeded random source with the project's own uniform mapping (53 random bits from two
/// mt19937 draws, as in genrand_res53), so results do not depend on the standard library's
/// distributions.
class TestRng {
 public:
  explicit TestRng(std::uint32_t seed) : engine_(seed) {}

  /// Uniform on [0, 1).
  double uniform() {
    const std::uint32_t a = engine_() >> 5;  // 27 bits
    const std::uint32_t b = engine_() >> 6;  // 26 bits
    return (a * 67108864.0 + b) * (1.0 / 9007199254740992.0);
  }
  /// Uniform on [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Vector of n entries uniform on [lo, hi).
  Eigen::VectorXd vector(int n, double lo, double hi) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v(i) = uniform(lo, hi);
    return v;
  }
  /// 3-vector with entries uniform on [lo, hi).
  Eigen::Vector3d vector3(double lo, double hi) {
    const double x = uniform(lo, hi);
    const double y = uniform(lo, hi);
    const double z = uniform(lo, hi);
    return {x, y, z};
  }
  /// Unit vector uniform on the sphere.
  Eigen::Vector3d unit_vector();
  /// Unit quaternion [x, y, z, w] uniform on SO(3) (Shoemake), either sign of w.
  Eigen::Vector4d unit_quaternion();

  std::mt19937& engine() { return engine_; }

 private:
  std::mt19937 engine_;
};

}  // namespace lincov_mc::testing
