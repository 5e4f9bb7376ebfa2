#include "test_support.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace lincov_mc::testing {

::testing::AssertionResult CompareMatrices(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                           double tol, MatrixCompareType type) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << "matrix sizes differ: " << a.rows() << "x" << a.cols()
                                         << " vs " << b.rows() << "x" << b.cols();
  }
  double scale = 0.0;
  if (type == MatrixCompareType::kNormRelative) {
    for (Eigen::Index i = 0; i < a.size(); ++i) {
      scale = std::max({scale, std::abs(a.data()[i]), std::abs(b.data()[i])});
    }
  }
  bool ok = true;
  double worst_ratio = -1.0;
  Eigen::Index worst_i = 0;
  Eigen::Index worst_j = 0;
  for (Eigen::Index j = 0; j < a.cols(); ++j) {
    for (Eigen::Index i = 0; i < a.rows(); ++i) {
      const double d = std::abs(a(i, j) - b(i, j));
      double allowed = tol;
      if (type == MatrixCompareType::kRelative) {
        allowed = tol * std::max(std::abs(a(i, j)), std::abs(b(i, j)));
      } else if (type == MatrixCompareType::kNormRelative) {
        allowed = tol * scale;
      }
      const bool entry_ok = (d <= allowed) || (d == 0.0);  // d == 0 covers equal infinities
      const bool nan = std::isnan(a(i, j)) || std::isnan(b(i, j));
      double ratio = allowed > 0.0 ? d / allowed : (d == 0.0 ? 0.0 : HUGE_VAL);
      if (nan) ratio = HUGE_VAL;
      if (!entry_ok || nan) ok = false;
      if (ratio > worst_ratio) {
        worst_ratio = ratio;
        worst_i = i;
        worst_j = j;
      }
    }
  }
  if (ok) return ::testing::AssertionSuccess();
  const char* kind = type == MatrixCompareType::kAbsolute   ? "absolute"
                     : type == MatrixCompareType::kRelative ? "relative"
                                                            : "norm-relative";
  std::ostringstream msg;
  msg.precision(17);
  const Eigen::IOFormat fmt(Eigen::FullPrecision, 0, ", ", "\n", "  [", "]");
  msg << "matrices differ beyond " << kind << " tolerance " << tol << "; worst entry (" << worst_i
      << ", " << worst_j << "): " << a(worst_i, worst_j) << " vs " << b(worst_i, worst_j)
      << " (difference " << std::abs(a(worst_i, worst_j) - b(worst_i, worst_j)) << ", "
      << worst_ratio << " x allowed)\n"
      << "a =\n"
      << a.format(fmt) << "\nb =\n"
      << b.format(fmt) << "\na - b =\n"
      << (a - b).format(fmt);
  return ::testing::AssertionFailure() << msg.str();
}

Eigen::Vector3d TestRng::unit_vector() {
  const double z = uniform(-1.0, 1.0);
  const double phi = uniform(0.0, 2.0 * std::numbers::pi);
  const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {rho * std::cos(phi), rho * std::sin(phi), z};
}

Eigen::Vector4d TestRng::unit_quaternion() {
  const double u1 = uniform();
  const double u2 = uniform(0.0, 2.0 * std::numbers::pi);
  const double u3 = uniform(0.0, 2.0 * std::numbers::pi);
  const double a = std::sqrt(1.0 - u1);
  const double b = std::sqrt(u1);
  return {a * std::sin(u2), a * std::cos(u2), b * std::sin(u3), b * std::cos(u3)};
}

}  // namespace lincov_mc::testing
