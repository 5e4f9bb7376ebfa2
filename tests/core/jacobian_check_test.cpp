// Tests of the Jacobian checker (jacobian_check.hpp): error-coordinate autodiff through attitude
// inputs and outputs, chunked Jet sweeps, the relative-error norm, merging over points, and that a
// wrong Jacobian fails visibly.
#include "lincov_mc/core/jacobian_check.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "test_support.hpp"

namespace lincov_mc::core {
namespace {

using ::lincov_mc::testing::CompareMatrices;
using ::lincov_mc::testing::kTightTol;
using ::lincov_mc::testing::MatrixCompareType;
using ::lincov_mc::testing::TestRng;

/// y = T(q) v: input [q (attitude); v (3)], output y (3).
struct RotateVector {
  template <typename T>
  VecX<T> operator()(const VecX<T>& x) const {
    const Quat<T> q = x.template head<4>();
    const Vec3<T> v = x.template segment<3>(4);
    return VecX<T>(quat_rotate(q, v));
  }
};

/// Test-only broken model: RotateVector plus a small term its hand Jacobian below ignores.
struct BrokenRotateVector {
  template <typename T>
  VecX<T> operator()(const VecX<T>& x) const {
    const Quat<T> q = x.template head<4>();
    const Vec3<T> v = x.template segment<3>(4);
    return VecX<T>(quat_rotate(q, Vec3<T>(v + 1e-6 * v(0) * v)));
  }
};

/// Error-coordinate Jacobian of y = T(q) v: with q = δq(δθ) ⊗ q̄, T(q) ≈ (I − [δθ×]) T̄, so
/// y ≈ T̄v + [T̄v ×] δθ + T̄ δv: J = [[T̄v ×], T̄].
Eigen::MatrixXd rotate_vector_jacobian(const Eigen::VectorXd& x) {
  const Eigen::Matrix3d t = quat_to_dcm(Eigen::Vector4d(x.head<4>()));
  const Eigen::Vector3d v = x.segment<3>(4);
  Eigen::MatrixXd j(3, 6);
  j.leftCols<3>() = cross_matrix(Eigen::Vector3d(t * v));  // J_y_theta
  j.rightCols<3>() = t;                                    // J_y_v
  return j;
}

StateLayout rotate_in() {
  StateLayout l;
  l.add_attitude("q").add_vector("v", 3);
  return l;
}

StateLayout rotate_out() {
  StateLayout l;
  l.add_vector("y", 3);
  return l;
}

Eigen::VectorXd random_rotate_point(TestRng& rng) {
  Eigen::VectorXd x(7);
  x << rng.unit_quaternion(), rng.vector3(-7e6, 7e6);  // an inertial position [m]
  return x;
}

TEST(JacobianCheckTest, CorrectAttitudeJacobianPassesAtManyPoints) {
  TestRng rng(400);
  JacobianCheckResult total;
  total.function = "J_y_x rotate vector";
  for (int i = 0; i < 25; ++i) {
    const Eigen::VectorXd x = random_rotate_point(rng);
    const JacobianCheckResult r = check_jacobian("J_y_x rotate vector", RotateVector{}, rotate_in(),
                                                 rotate_out(), x, rotate_vector_jacobian(x));
    EXPECT_TRUE(r.pass) << format_jacobian_check_line(r);
    accumulate(total, r);
  }
  // Near the identity attitude too (the Taylor branches of ⊕/⊖).
  Eigen::VectorXd x(7);
  x << quat_identity<double>(), 1.0, 2.0, 3.0;
  accumulate(total, check_jacobian("J_y_x rotate vector", RotateVector{}, rotate_in(), rotate_out(),
                                   x, rotate_vector_jacobian(x)));
  EXPECT_EQ(total.points, 26);
  EXPECT_TRUE(total.pass) << format_jacobian_check_line(total);
  // |v| ~ 7e6 m: rounding of a few ulps of the row's scale, seen through the 1e-5 floor.
  EXPECT_LT(total.max_rel_error, 1e-9);
  EXPECT_EQ(total.worst_autodiff.rows(), 3);
  EXPECT_EQ(total.worst_autodiff.cols(), 6);
  EXPECT_NE(format_jacobian_check_line(total).find("PASS"), std::string::npos);
}

TEST(JacobianCheckTest, WrongSignFails) {
  TestRng rng(401);
  const Eigen::VectorXd x = random_rotate_point(rng);
  Eigen::MatrixXd wrong = rotate_vector_jacobian(x);
  wrong.leftCols<3>() *= -1.0;  // the classic attitude-sign mistake
  const JacobianCheckResult r =
      check_jacobian("J_y_x wrong sign", RotateVector{}, rotate_in(), rotate_out(), x, wrong);
  EXPECT_FALSE(r.pass);
  EXPECT_GT(r.max_rel_error, 1.0);
  EXPECT_LT(r.worst_col, 3);  // the attitude columns
  EXPECT_EQ(r.worst_input_block, "q");
  const std::string line = format_jacobian_check_line(r);
  EXPECT_NE(line.find("FAIL"), std::string::npos) << line;
  EXPECT_NE(line.find("worst entry"), std::string::npos) << line;
  EXPECT_NE(line.find("[q]"), std::string::npos) << line;
  EXPECT_NE(line.find("J_y_x wrong sign"), std::string::npos) << line;
}

TEST(JacobianCheckTest, BrokenFunctionFailsWithSmallRelativeError) {
  // The hand Jacobian is right for RotateVector but the model has a 1e-6-relative extra term:
  // the failure shows in max_rel_error, orders of magnitude above rel_tol.
  TestRng rng(402);
  Eigen::VectorXd x(7);
  x << rng.unit_quaternion(), 1.0, -2.0, 0.5;
  const JacobianCheckResult r = check_jacobian("broken", BrokenRotateVector{}, rotate_in(),
                                               rotate_out(), x, rotate_vector_jacobian(x));
  EXPECT_FALSE(r.pass);
  EXPECT_GT(r.max_rel_error, 1e-7);
  EXPECT_LT(r.max_rel_error, 1e-4);
  // And merged with passing points the result still fails and keeps the worst point.
  JacobianCheckResult total = check_jacobian("broken", RotateVector{}, rotate_in(), rotate_out(), x,
                                             rotate_vector_jacobian(x));
  accumulate(total, r);
  EXPECT_EQ(total.points, 2);
  EXPECT_FALSE(total.pass);
  EXPECT_EQ(total.worst_point, 1);
  EXPECT_EQ(total.max_rel_error, r.max_rel_error);
}

TEST(JacobianCheckTest, AttitudeOutput) {
  // q = q1 ⊗ q2: δθ_out = δθ1 + T(q̄1) δθ2, so J = [I, T(q̄1)].
  StateLayout in;
  in.add_attitude("q1").add_attitude("q2");
  StateLayout out;
  out.add_attitude("q");
  auto f = [](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    const Quat<T> q1 = x.template head<4>();
    const Quat<T> q2 = x.template tail<4>();
    return VecX<T>(quat_multiply(q1, q2));
  };
  TestRng rng(403);
  for (int i = 0; i < 20; ++i) {
    Eigen::VectorXd x(8);
    x << rng.unit_quaternion(), rng.unit_quaternion();
    Eigen::MatrixXd j(3, 6);
    j.leftCols<3>().setIdentity();                                 // J_theta_theta1
    j.rightCols<3>() = quat_to_dcm(Eigen::Vector4d(x.head<4>()));  // J_theta_theta2
    const JacobianCheckResult r = check_jacobian("J_q_q1q2", f, in, out, x, j);
    EXPECT_TRUE(r.pass) << format_jacobian_check_line(r);
  }
}

TEST(JacobianCheckTest, ChunkedSweepMatchesLinearMap) {
  // 20 inputs (three Jet passes of 8), 11 outputs: the Jacobian of A x is A, exactly.
  TestRng rng(404);
  const Eigen::MatrixXd a = [&] {
    Eigen::MatrixXd m(11, 20);
    for (int c = 0; c < 20; ++c) m.col(c) = rng.vector(11, -3.0, 3.0);
    return m;
  }();
  auto f = [&a](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    return VecX<T>(a.cast<T>() * x);
  };
  const Eigen::VectorXd x = rng.vector(20, -1.0, 1.0);
  EXPECT_TRUE(CompareMatrices(autodiff_jacobian(f, 20, 11, x), a, 0.0));
  const JacobianCheckResult r = check_jacobian("A x", f, 20, 11, x, a);
  EXPECT_TRUE(r.pass);
  EXPECT_EQ(r.max_abs_error, 0.0);
}

TEST(JacobianCheckTest, ChunkedSweepWithAttitudeMatchesFiniteDifferences) {
  // A 13-value, 12-error rigid body plus a 5-vector (17 error columns: three passes), output
  // [attitude; 3-vector]. Finite differences in error coordinates are the third witness.
  StateLayout in;
  in.add_vector("r", 3).add_vector("v", 3).add_attitude("q").add_vector("w", 3).add_vector("p", 5);
  StateLayout out;
  out.add_attitude("q_next").add_vector("a", 3);
  auto f = [](const auto& x) {
    using T = typename std::decay_t<decltype(x)>::Scalar;
    using std::sin;
    const Vec3<T> r = x.template segment<3>(0);
    const Vec3<T> v = x.template segment<3>(3);
    const Quat<T> q = x.template segment<4>(6);
    const Vec3<T> w = x.template segment<3>(10);
    const VecX<T> p = x.template segment<5>(13);
    const Vec3<T> rot = T(0.5) * w + T(1e-3) * r.cross(v);
    VecX<T> y(7);
    y.template head<4>() = quat_multiply(rotvec_to_quat(rot), q);
    y.template tail<3>() = quat_rotate(q, v) * p(0) + Vec3<T>(sin(p(1)), p(2) * p(3), p(4)) + w;
    return y;
  };
  TestRng rng(405);
  Eigen::VectorXd x(18);
  x << rng.vector3(-1, 1), rng.vector3(-1, 1), rng.unit_quaternion(), rng.vector3(-1, 1),
      rng.vector(5, -1, 1);
  const Eigen::MatrixXd j_ad = autodiff_jacobian(f, in, out, x);
  ASSERT_EQ(j_ad.rows(), 6);
  ASSERT_EQ(j_ad.cols(), 17);
  const Eigen::VectorXd y_bar = f(x);
  Eigen::MatrixXd j_fd(6, 17);
  const double h = 1e-6;
  for (int c = 0; c < 17; ++c) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(17);
    d(c) = h;
    const Eigen::VectorXd yp = f(in.plus(x, d));
    const Eigen::VectorXd ym = f(in.plus(x, Eigen::VectorXd(-d)));
    j_fd.col(c) = (out.minus(yp, y_bar) - out.minus(ym, y_bar)) / (2 * h);
  }
  EXPECT_TRUE(CompareMatrices(j_ad, j_fd, 1e-8, MatrixCompareType::kNormRelative));
}

TEST(JacobianCheckTest, RelativeErrorNorm) {
  JacobianCheckOptions opt;  // rel_tol 1e-8, row floor 1e-5 · row max + 1e-12
  Eigen::MatrixXd a(2, 3);
  a << 1.0, 0.0, 1e-3,  //
      0.0, 0.0, 0.0;
  // Rounding-level differences, including in analytically zero entries, pass.
  Eigen::MatrixXd h = a;
  h(0, 1) = 1e-16;
  h(0, 2) *= 1.0 + 1e-12;
  EXPECT_TRUE(compare_jacobians("rounding", a, h, opt).pass);
  // A wrong sign on an entry 1e-9 of its row's largest is caught: 2e-9 / 1e-5 = 2e-4.
  Eigen::MatrixXd a2(1, 2);
  a2 << 1.0, 1e-9;
  Eigen::MatrixXd h2(1, 2);
  h2 << 1.0, -1e-9;
  const JacobianCheckResult r2 = compare_jacobians("tiny sign", a2, h2, opt);
  EXPECT_FALSE(r2.pass);
  EXPECT_NEAR(r2.max_rel_error, 2e-4, 1e-9);
  EXPECT_EQ(r2.worst_col, 1);
  // Per entry: a factor 2 on any entry above the floor gives rel = 1.
  Eigen::MatrixXd h3 = a;
  h3(0, 2) *= 2.0;
  EXPECT_NEAR(compare_jacobians("factor", a, h3, opt).max_rel_error, 1.0, 1e-12);
  const Eigen::MatrixXd rel = jacobian_relative_errors(a, h3, opt);
  EXPECT_EQ(rel(0, 0), 0.0);
  EXPECT_NEAR(rel(0, 2), 1.0, 1e-12);
  // Non-finite entries fail.
  Eigen::MatrixXd h4 = a;
  h4(1, 1) = std::numeric_limits<double>::quiet_NaN();
  const JacobianCheckResult r4 = compare_jacobians("nan", a, h4, opt);
  EXPECT_FALSE(r4.pass);
  EXPECT_TRUE(std::isinf(r4.max_rel_error));
  EXPECT_EQ(r4.worst_row, 1);
  // Mismatched sizes are bad input.
  EXPECT_THROW(compare_jacobians("size", a, Eigen::MatrixXd::Zero(3, 2), opt),
               std::invalid_argument);
}

TEST(JacobianCheckTest, FloorsArePerInputBlock) {
  // A row mixing units, e.g. J_vdot_r ~ n² ~ 1e-9 beside J_vdot_v ~ 1: a 1e-5 relative error in the
  // small block passes a per-row floor but fails when each input block has its own floor.
  StateLayout in;
  in.add_vector("r", 1).add_vector("v", 1);
  Eigen::MatrixXd a(1, 2);
  a << 1e-9, 1.0;
  Eigen::MatrixXd h = a;
  h(0, 0) *= 1.0 + 1e-5;
  EXPECT_TRUE(compare_jacobians("per row", a, h).pass);
  const JacobianCheckResult r = compare_jacobians("per block", a, h, in);
  EXPECT_FALSE(r.pass);
  EXPECT_NEAR(r.max_rel_error, 1e-5, 1e-10);
  EXPECT_EQ(r.worst_input_block, "r");
  EXPECT_NEAR(jacobian_relative_errors(a, h, in)(0, 0), 1e-5, 1e-10);
  EXPECT_THROW(compare_jacobians("cols", a, h, rotate_in()), std::invalid_argument);
}

TEST(JacobianCheckTest, SizeMismatchesThrow) {
  TestRng rng(406);
  const Eigen::VectorXd x = random_rotate_point(rng);
  EXPECT_THROW(check_jacobian("bad J", RotateVector{}, rotate_in(), rotate_out(), x,
                              Eigen::MatrixXd::Zero(3, 7)),
               std::invalid_argument);
  EXPECT_THROW(autodiff_jacobian(RotateVector{}, rotate_in(), rotate_out(), x.head(6)),
               std::invalid_argument);
  StateLayout out4;
  out4.add_vector("y", 4);
  EXPECT_THROW(autodiff_jacobian(RotateVector{}, rotate_in(), out4, x), std::invalid_argument);
}

TEST(JacobianCheckTest, MergeAndFormat) {
  JacobianCheckResult empty;
  EXPECT_FALSE(empty.pass);
  EXPECT_NE(format_jacobian_check_line(empty).find("NO POINTS"), std::string::npos);
  Eigen::MatrixXd a = Eigen::MatrixXd::Identity(2, 2);
  Eigen::MatrixXd b = a;
  b(0, 1) = 1e-3;
  const JacobianCheckResult good = compare_jacobians("F_x", a, a);
  const JacobianCheckResult bad = compare_jacobians("F_x", a, b);
  JacobianCheckResult m = merge(merge(good, bad), good);
  EXPECT_EQ(m.function, "F_x");
  EXPECT_EQ(m.points, 3);
  EXPECT_FALSE(m.pass);
  EXPECT_EQ(m.worst_point, 1);
  EXPECT_EQ(m.worst_row, 0);
  EXPECT_EQ(m.worst_col, 1);
  EXPECT_TRUE(CompareMatrices(m.worst_hand, b, 0.0));
  EXPECT_DOUBLE_EQ(m.max_abs_error, 1e-3);
  const JacobianCheckResult ok = merge(good, good);
  EXPECT_TRUE(ok.pass);
  EXPECT_EQ(ok.points, 2);
  const std::string header = format_jacobian_check_header();
  EXPECT_NE(header.find("max_rel_err"), std::string::npos);
  EXPECT_NE(format_jacobian_check_line(ok).find("PASS"), std::string::npos);
  // A table sizes the name column to the longest name: the verdicts line up under "verdict".
  JacobianCheckResult long_name = ok;
  long_name.function = std::string(55, 'J');
  const std::string table = format_jacobian_check_table({ok, long_name});
  std::vector<std::string> lines;
  for (std::size_t start = 0, end; (end = table.find('\n', start)) != std::string::npos;
       start = end + 1) {
    lines.push_back(table.substr(start, end - start));
  }
  ASSERT_EQ(lines.size(), 3u) << table;
  EXPECT_EQ(lines[1].find("PASS"), lines[0].find("verdict")) << table;
  EXPECT_EQ(lines[2].find("PASS"), lines[0].find("verdict")) << table;
}

}  // namespace
}  // namespace lincov_mc::core
