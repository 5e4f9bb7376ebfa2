// Tests of the quaternion convention (rotation.hpp, docs/conventions.md): scalar last, ⊗ composing
// like DCMs, δT(ε) ≈ I − [ε×], Shepperd round trips, exact rotation vectors down to underflow with
// Jet derivatives, and the kinematics of Eq. 49.
#include "lincov_mc/core/rotation.hpp"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/LU>  // determinant()
#include <cmath>
#include <numbers>

#include "test_support.hpp"

namespace lincov_mc::core {
namespace {

using ::lincov_mc::testing::CompareMatrices;
using ::lincov_mc::testing::kMediumTol;
using ::lincov_mc::testing::kTightTol;
using ::lincov_mc::testing::MatrixCompareType;
using ::lincov_mc::testing::TestRng;

constexpr double kPi = std::numbers::pi;
constexpr int kRandomCases = 200;

/// The rotation-vector DCM written independently: cos θ I + (1 − cos θ) n nᵀ − sin θ [n×].
Eigen::Matrix3d axis_angle_dcm(const Eigen::Vector3d& axis, double angle) {
  const Eigen::Vector3d n = axis.normalized();
  return std::cos(angle) * Eigen::Matrix3d::Identity() +
         (1.0 - std::cos(angle)) * n * n.transpose() - std::sin(angle) * cross_matrix(n);
}

/// Same rotation: q and −q are equal as rotations.
::testing::AssertionResult SameRotation(const Eigen::Vector4d& a, const Eigen::Vector4d& b,
                                        double tol) {
  const Eigen::Vector4d d = (a.dot(b) >= 0.0) ? Eigen::Vector4d(a - b) : Eigen::Vector4d(a + b);
  if (d.lpNorm<Eigen::Infinity>() <= tol) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "quaternions differ: " << a.transpose() << " vs " << b.transpose();
}

TEST(RotationTest, IdentityAndCrossMatrix) {
  EXPECT_TRUE(
      CompareMatrices(quat_to_dcm(quat_identity<double>()), Eigen::Matrix3d::Identity(), 0.0));
  TestRng rng(1);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d v = rng.vector3(-2.0, 2.0);
    const Eigen::Vector3d u = rng.vector3(-2.0, 2.0);
    EXPECT_TRUE(CompareMatrices(cross_matrix(v) * u, v.cross(u), kTightTol));
    EXPECT_TRUE(CompareMatrices(cross_matrix(v).transpose(), -cross_matrix(v), 0.0));
  }
}

TEST(RotationTest, DcmOfAxisRotationMatchesConvention) {
  // Frame b is frame a turned by +θ about z: a vector fixed in a appears turned by −θ in b.
  const double theta = 0.3;
  const Eigen::Vector4d q_b_a(0.0, 0.0, std::sin(theta / 2), std::cos(theta / 2));
  Eigen::Matrix3d expected;
  expected << std::cos(theta), std::sin(theta), 0.0,  //
      -std::sin(theta), std::cos(theta), 0.0,         //
      0.0, 0.0, 1.0;
  EXPECT_TRUE(CompareMatrices(quat_to_dcm(q_b_a), expected, kTightTol));
  // The b-frame x axis, in a components, is row 0 of T_b_a: (cos θ, sin θ, 0).
  const Eigen::Vector3d x_b_in_a(std::cos(theta), std::sin(theta), 0.0);
  EXPECT_TRUE(CompareMatrices(quat_rotate(q_b_a, x_b_in_a), Eigen::Vector3d::UnitX(), kTightTol));
  TestRng rng(2);
  for (int i = 0; i < kRandomCases; ++i) {
    const Eigen::Vector3d axis = rng.unit_vector();
    const double angle = rng.uniform(-kPi, kPi);
    const Eigen::Vector4d q = rotvec_to_quat(Eigen::Vector3d(angle * axis));
    EXPECT_TRUE(CompareMatrices(quat_to_dcm(q), axis_angle_dcm(axis, angle), kTightTol));
  }
}

TEST(RotationTest, CompositionMatchesDcmProduct) {
  // q_c_a = q_c_b ⊗ q_b_a  ⇔  T_c_a = T_c_b T_b_a.
  TestRng rng(3);
  for (int i = 0; i < kRandomCases; ++i) {
    const Eigen::Vector4d q_c_b = rng.unit_quaternion();
    const Eigen::Vector4d q_b_a = rng.unit_quaternion();
    const Eigen::Vector4d q_c_a = quat_multiply(q_c_b, q_b_a);
    EXPECT_TRUE(
        CompareMatrices(quat_to_dcm(q_c_a), quat_to_dcm(q_c_b) * quat_to_dcm(q_b_a), kTightTol));
    EXPECT_NEAR(q_c_a.norm(), 1.0, kTightTol);
    // Associativity.
    const Eigen::Vector4d q_d_c = rng.unit_quaternion();
    EXPECT_TRUE(CompareMatrices(quat_multiply(quat_multiply(q_d_c, q_c_b), q_b_a),
                                quat_multiply(q_d_c, quat_multiply(q_c_b, q_b_a)), kTightTol));
  }
}

TEST(RotationTest, ConjugateIsInverse) {
  TestRng rng(4);
  for (int i = 0; i < kRandomCases; ++i) {
    const Eigen::Vector4d q = rng.unit_quaternion();
    EXPECT_TRUE(
        CompareMatrices(quat_multiply(q, quat_conjugate(q)), quat_identity<double>(), kTightTol));
    EXPECT_TRUE(
        CompareMatrices(quat_multiply(quat_conjugate(q), q), quat_identity<double>(), kTightTol));
    EXPECT_TRUE(
        CompareMatrices(quat_to_dcm(quat_conjugate(q)), quat_to_dcm(q).transpose(), kTightTol));
  }
}

TEST(RotationTest, DcmIsRotationAndRotateMatchesDcm) {
  TestRng rng(5);
  for (int i = 0; i < kRandomCases; ++i) {
    const Eigen::Vector4d q = rng.unit_quaternion();
    const Eigen::Matrix3d t = quat_to_dcm(q);
    EXPECT_TRUE(CompareMatrices(t * t.transpose(), Eigen::Matrix3d::Identity(), kTightTol));
    EXPECT_NEAR(t.determinant(), 1.0, kTightTol);
    const Eigen::Vector3d v = rng.vector3(-10.0, 10.0);
    EXPECT_TRUE(CompareMatrices(quat_rotate(q, v), t * v, 10 * kTightTol));
  }
}

TEST(RotationTest, NormalizedHasUnitNorm) {
  TestRng rng(6);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector4d q = rng.unit_quaternion();
    const Eigen::Vector4d scaled = rng.uniform(0.1, 10.0) * q;
    EXPECT_TRUE(CompareMatrices(quat_normalized(scaled), q, kTightTol));
  }
}

TEST(RotationTest, DeltaDcmIsIdentityMinusCrossToSecondOrder) {
  // δT(ε) − (I − [ε×]) = ½[ε×]² + O(ε³): the residual over |ε|² tends to ½[ê×]².
  TestRng rng(7);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d axis = rng.unit_vector();
    const Eigen::Matrix3d half_sq = 0.5 * cross_matrix(axis) * cross_matrix(axis);
    for (double mag : {1e-2, 1e-3, 1e-4}) {
      const Eigen::Vector3d eps = mag * axis;
      const Eigen::Matrix3d residual =
          delta_dcm(eps) - (Eigen::Matrix3d::Identity() - cross_matrix(eps));
      // Third-order term is −(1/6)[ε×]³, relative size |ε|/3.
      EXPECT_TRUE(CompareMatrices(residual / (mag * mag), half_sq, 0.4 * mag + 1e-7));
    }
  }
}

TEST(RotationTest, RotvecToDcmMatchesQuaternionPath) {
  TestRng rng(8);
  for (int i = 0; i < kRandomCases; ++i) {
    const Eigen::Vector3d eps = rng.uniform(0.0, kPi) * rng.unit_vector();
    EXPECT_TRUE(CompareMatrices(rotvec_to_dcm(eps), quat_to_dcm(rotvec_to_quat(eps)), kTightTol));
    EXPECT_TRUE(CompareMatrices(delta_quat(eps), rotvec_to_quat(eps), 0.0));
  }
  // Both sides of the Taylor switch (|ε| = 1e-4) and far inside it.
  for (double mag : {0.99e-4, 1.01e-4, 1e-7, 1e-12, 0.0}) {
    const Eigen::Vector3d eps = mag * Eigen::Vector3d(0.6, -0.48, 0.64);
    EXPECT_TRUE(CompareMatrices(rotvec_to_dcm(eps), quat_to_dcm(rotvec_to_quat(eps)), kTightTol));
    EXPECT_TRUE(
        CompareMatrices(rotvec_to_dcm(eps), axis_angle_dcm(eps.normalized(), mag), kTightTol));
  }
}

TEST(RotationTest, DcmQuatRoundTrip) {
  TestRng rng(9);
  for (int i = 0; i < kRandomCases; ++i) {
    const Eigen::Vector4d q = rng.unit_quaternion();
    const Eigen::Vector4d back = dcm_to_quat(quat_to_dcm(q));
    EXPECT_GE(back(3), 0.0);
    EXPECT_TRUE(SameRotation(back, q, kTightTol));
    EXPECT_NEAR(back.norm(), 1.0, kTightTol);
  }
}

TEST(RotationTest, DcmQuatRoundTripNear180Degrees) {
  // Near and at θ = π the trace branch is not used: Shepperd picks the largest diagonal.
  TestRng rng(10);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d axis = rng.unit_vector();
    for (double angle : {kPi, kPi - 1e-9, kPi - 1e-6, kPi - 1e-3}) {
      const Eigen::Vector4d q = rotvec_to_quat(Eigen::Vector3d(angle * axis));
      const Eigen::Matrix3d t = quat_to_dcm(q);
      const Eigen::Vector4d back = dcm_to_quat(t);
      EXPECT_GE(back(3), 0.0);
      EXPECT_TRUE(SameRotation(back, q, kTightTol)) << "angle " << angle;
      EXPECT_TRUE(CompareMatrices(quat_to_dcm(back), t, kTightTol));
    }
  }
  // Exactly π about each coordinate axis (w = 0 exactly, T diagonal).
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector4d q = Eigen::Vector4d::Zero();
    q(k) = 1.0;
    EXPECT_TRUE(SameRotation(dcm_to_quat(quat_to_dcm(q)), q, 0.0));
  }
}

TEST(RotationTest, RotvecQuatRoundTrip) {
  TestRng rng(11);
  for (int i = 0; i < kRandomCases; ++i) {
    const Eigen::Vector3d eps = rng.uniform(0.0, kPi - 1e-6) * rng.unit_vector();
    const Eigen::Vector4d q = rotvec_to_quat(eps);
    EXPECT_NEAR(q.norm(), 1.0, kTightTol);
    EXPECT_TRUE(CompareMatrices(quat_to_rotvec(q), eps, 4 * kTightTol));
  }
}

TEST(RotationTest, RotvecQuatRoundTripTinyAngles) {
  const Eigen::Vector3d dir(0.6, -0.48, 0.64);  // unit
  for (double mag : {1e-4, 1e-8, 1e-10, 1e-100, 1e-200, 1e-300, 0.0}) {
    const Eigen::Vector3d eps = mag * dir;
    const Eigen::Vector4d q = rotvec_to_quat(eps);
    EXPECT_TRUE(q.allFinite());
    EXPECT_NEAR(q.norm(), 1.0, kTightTol);
    const Eigen::Vector3d back = quat_to_rotvec(q);
    EXPECT_TRUE(back.allFinite());
    EXPECT_TRUE(CompareMatrices(back, eps, kTightTol, MatrixCompareType::kRelative))
        << "|eps| = " << mag;
  }
}

TEST(RotationTest, QuatToRotvecTakesShortestRotation) {
  TestRng rng(12);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d axis = rng.unit_vector();
    const double angle = rng.uniform(0.1, kPi - 0.1);
    const Eigen::Vector4d q = rotvec_to_quat(Eigen::Vector3d(angle * axis));
    // −q is the same rotation (w < 0); the rotation vector must not change.
    EXPECT_TRUE(
        CompareMatrices(quat_to_rotvec(Eigen::Vector4d(-q)), quat_to_rotvec(q), 4 * kTightTol));
    // A rotation by 2π − θ about n is a rotation by θ about −n.
    const Eigen::Vector4d q_long = rotvec_to_quat(Eigen::Vector3d((2 * kPi - angle) * axis));
    EXPECT_LT(q_long(3), 0.0);
    EXPECT_TRUE(CompareMatrices(quat_to_rotvec(q_long), -angle * axis, 16 * kTightTol));
  }
}

TEST(RotationTest, QuatToRotvecIgnoresScale) {
  TestRng rng(13);
  for (double mag : {0.5, 1e-6}) {
    const Eigen::Vector3d eps = mag * rng.unit_vector();
    const Eigen::Vector4d q = rotvec_to_quat(eps);
    EXPECT_TRUE(CompareMatrices(quat_to_rotvec(Eigen::Vector4d(3.0 * q)), eps, kTightTol,
                                MatrixCompareType::kNormRelative));
  }
}

TEST(RotationTest, AcceptsEigenExpressions) {
  // Model code passes segments of a state vector directly.
  TestRng rng(14);
  Eigen::VectorXd x(10);
  x << 1.0, 2.0, rng.unit_quaternion(), rng.vector3(-1.0, 1.0), 0.5;
  const Eigen::Vector4d q = x.segment<4>(2);
  const Eigen::Vector3d v = x.segment<3>(6);
  EXPECT_TRUE(CompareMatrices(quat_to_dcm(x.segment<4>(2)), quat_to_dcm(q), 0.0));
  EXPECT_TRUE(
      CompareMatrices(quat_rotate(x.segment<4>(2), x.segment<3>(6)), quat_rotate(q, v), 0.0));
  EXPECT_TRUE(CompareMatrices(quat_multiply(x.segment<4>(2), quat_conjugate(q)),
                              quat_identity<double>(), kTightTol));
  EXPECT_TRUE(
      CompareMatrices(rotvec_to_quat(2.0 * v), rotvec_to_quat(Eigen::Vector3d(2.0 * v)), 0.0));
  EXPECT_TRUE(CompareMatrices(dcm_to_quat(quat_to_dcm(q).transpose()),
                              dcm_to_quat(quat_to_dcm(quat_conjugate(q))), kTightTol));
}

// --- Jets -------------------------------------------------------------------------------------

using Jet3 = ceres::Jet<double, 3>;
using Jet4 = ceres::Jet<double, 4>;

Vec3<Jet3> seeded3(const Eigen::Vector3d& x) {
  return Vec3<Jet3>(Jet3(x(0), 0), Jet3(x(1), 1), Jet3(x(2), 2));
}

/// ∂q/∂ε (4×3) of a Jet quaternion.
Eigen::Matrix<double, 4, 3> jacobian_of(const Quat<Jet3>& q) {
  Eigen::Matrix<double, 4, 3> j;
  for (int i = 0; i < 4; ++i) j.row(i) = q(i).v.transpose();
  return j;
}

/// Analytic ∂δq/∂ε of the exact formula, θ > 0: q_v = k ε with k = sin(θ/2)/θ,
/// ∂q_v/∂ε = k I + k'(θ) ε εᵀ/θ, k' = (½θ cos(θ/2) − sin(θ/2))/θ², ∂w/∂ε = −½ sin(θ/2) εᵀ/θ.
Eigen::Matrix<double, 4, 3> analytic_dq_deps(const Eigen::Vector3d& eps) {
  const double th = eps.norm();
  const double k = std::sin(th / 2) / th;
  const double kp = (0.5 * th * std::cos(th / 2) - std::sin(th / 2)) / (th * th);
  Eigen::Matrix<double, 4, 3> j;
  j.topRows<3>() = k * Eigen::Matrix3d::Identity() + kp * eps * eps.transpose() / th;
  j.row(3) = -0.5 * std::sin(th / 2) * eps.transpose() / th;
  return j;
}

TEST(RotationJetTest, RotvecToQuatDerivativeAtZeroIsHalfIdentity) {
  // ∂q_v/∂ε = ½ I + O(|ε|²), ∂w/∂ε = −εᵀ/4 + O(|ε|³); exactly [½ I; 0] at ε = 0.
  const Eigen::Vector3d dir(0.6, -0.48, 0.64);
  for (double mag : {0.0, 1e-200, 1e-100, 1e-10}) {
    const Eigen::Vector3d eps = mag * dir;
    Eigen::Matrix<double, 4, 3> expected;
    expected.topRows<3>() = 0.5 * Eigen::Matrix3d::Identity();
    expected.row(3) = -0.25 * eps.transpose();
    const Quat<Jet3> q = rotvec_to_quat(seeded3(eps));
    const Eigen::Matrix<double, 4, 3> j = jacobian_of(q);
    EXPECT_TRUE(j.allFinite()) << "|eps| = " << mag;
    EXPECT_TRUE(CompareMatrices(j, expected, kTightTol)) << "|eps| = " << mag;
    EXPECT_TRUE(::lincov_mc::testing::JetClose(
        q(3), Jet3(1.0, Eigen::Vector3d(expected.row(3).transpose())), kTightTol));
  }
  const Quat<Jet3> q0 = rotvec_to_quat(seeded3(Eigen::Vector3d::Zero()));
  for (int k = 0; k < 3; ++k) EXPECT_EQ(q0(3).v(k), 0.0);
}

TEST(RotationJetTest, RotvecToQuatDerivativeMatchesAnalyticBothSidesOfSwitch) {
  TestRng rng(20);
  for (double mag : {0.99e-4, 1.01e-4, 1e-3, 0.5, 2.0, 3.1}) {
    const Eigen::Vector3d eps = mag * rng.unit_vector();
    const Eigen::Matrix<double, 4, 3> j = jacobian_of(rotvec_to_quat(seeded3(eps)));
    EXPECT_TRUE(CompareMatrices(j, analytic_dq_deps(eps), kMediumTol)) << "|eps| = " << mag;
  }
}

TEST(RotationJetTest, QuatToRotvecDerivativeAtIdentity) {
  // ε(q) near the identity: ∂ε/∂q_v = 2I, ∂ε/∂w = 0.
  const Quat<Jet4> q(Jet4(0.0, 0), Jet4(0.0, 1), Jet4(0.0, 2), Jet4(1.0, 3));
  const Vec3<Jet4> eps = quat_to_rotvec(q);
  Eigen::Matrix<double, 3, 4> j;
  for (int i = 0; i < 3; ++i) j.row(i) = eps(i).v.transpose();
  Eigen::Matrix<double, 3, 4> expected = Eigen::Matrix<double, 3, 4>::Zero();
  expected.leftCols<3>() = 2.0 * Eigen::Matrix3d::Identity();
  EXPECT_TRUE(CompareMatrices(j, expected, kTightTol));
}

TEST(RotationJetTest, RoundTripDerivativeIsIdentity) {
  TestRng rng(21);
  for (double mag : {0.0, 1e-200, 1e-10, 0.99e-4, 1.01e-4, 0.3, 3.0}) {
    const Eigen::Vector3d eps = mag * rng.unit_vector();
    const Vec3<Jet3> back = quat_to_rotvec(rotvec_to_quat(seeded3(eps)));
    Eigen::Matrix3d j;
    for (int i = 0; i < 3; ++i) j.row(i) = back(i).v.transpose();
    EXPECT_TRUE(CompareMatrices(j, Eigen::Matrix3d::Identity(), 64 * kTightTol))
        << "|eps| = " << mag;
  }
}

TEST(RotationJetTest, RotvecToDcmDerivativeAtZeroIsMinusCross) {
  // ∂δT(ε)/∂ε_k at 0 = −[e_k×].
  const Mat3<Jet3> t = rotvec_to_dcm(seeded3(Eigen::Vector3d::Zero()));
  for (int k = 0; k < 3; ++k) {
    Eigen::Matrix3d d;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) d(r, c) = t(r, c).v(k);
    }
    EXPECT_TRUE(
        CompareMatrices(d, -cross_matrix(Eigen::Vector3d(Eigen::Vector3d::Unit(k))), kTightTol));
  }
}

TEST(RotationJetTest, DcmToQuatWorksWithJets) {
  // dcm_to_quat(quat_to_dcm(δq(ε) ⊗ q̄)) differentiated at ε = 0 equals ∂(δq(ε) ⊗ q̄)/∂ε.
  TestRng rng(22);
  for (int i = 0; i < 20; ++i) {
    Eigen::Vector4d q_bar = rng.unit_quaternion();
    if (q_bar(3) < 0) q_bar = -q_bar;
    const Quat<Jet3> q_bar_j = q_bar.cast<Jet3>();
    const Quat<Jet3> q = quat_multiply(rotvec_to_quat(seeded3(Eigen::Vector3d::Zero())), q_bar_j);
    const Quat<Jet3> back = dcm_to_quat(quat_to_dcm(q));
    EXPECT_TRUE(CompareMatrices(jacobian_of(back), jacobian_of(q), kMediumTol));
  }
}

// --- Kinematics (Eq. 49) -------------------------------------------------------------------------

TEST(RotationTest, QuatDerivativeMatchesExactRotation) {
  // Constant body rate ω: q(t) = δq(ω t) ⊗ q0 exactly, so q̇(t) = ½ [ω; 0] ⊗ q(t).
  TestRng rng(30);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector4d q0 = rng.unit_quaternion();
    const Eigen::Vector3d omega = rng.vector3(-0.2, 0.2);  // [rad/s]
    const double t = rng.uniform(0.0, 20.0);               // [s]
    auto q_of_t = [&](double tau) {
      return quat_multiply(rotvec_to_quat(Eigen::Vector3d(omega * tau)), q0);
    };
    const Eigen::Vector4d q_t = q_of_t(t);
    const Eigen::Vector4d qdot = quat_derivative(q_t, omega);
    // Finite differences (third witness): central, h = 1e-4 s, error ~ h²|ω|³/6.
    const double h = 1e-4;
    const Eigen::Vector4d fd = (q_of_t(t + h) - q_of_t(t - h)) / (2 * h);
    EXPECT_TRUE(CompareMatrices(qdot, fd, 1e-9));
    // Jets in t: exact derivative.
    using Jet1 = ceres::Jet<double, 1>;
    const Jet1 tj(t, 0);
    const Vec3<Jet1> eps_j = omega.cast<Jet1>() * tj;
    const Quat<Jet1> q_j = quat_multiply(rotvec_to_quat(eps_j), Quat<Jet1>(q0.cast<Jet1>()));
    Eigen::Vector4d exact;
    for (int k = 0; k < 4; ++k) exact(k) = q_j(k).v(0);
    EXPECT_TRUE(CompareMatrices(qdot, exact, kTightTol));
    // Unit norm is preserved to first order: q · q̇ = 0.
    EXPECT_NEAR(q_t.dot(qdot), 0.0, kTightTol);
  }
}

TEST(RotationTest, QuatDerivativeGivesDcmKinematics) {
  // Ṫ_b_a = −[ω×] T_b_a for q̇ = ½ ω ⊗ q.
  TestRng rng(31);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector4d q = rng.unit_quaternion();
    const Eigen::Vector3d omega = rng.vector3(-1.0, 1.0);
    const Eigen::Vector4d qdot = quat_derivative(q, omega);
    using Jet1 = ceres::Jet<double, 1>;
    Quat<Jet1> q_j;
    for (int k = 0; k < 4; ++k) q_j(k) = Jet1(q(k), Eigen::Matrix<double, 1, 1>(qdot(k)));
    const Mat3<Jet1> t_j = quat_to_dcm(q_j);
    Eigen::Matrix3d tdot;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) tdot(r, c) = t_j(r, c).v(0);
    }
    EXPECT_TRUE(CompareMatrices(tdot, -cross_matrix(omega) * quat_to_dcm(q), 16 * kTightTol));
  }
}

}  // namespace
}  // namespace lincov_mc::core
