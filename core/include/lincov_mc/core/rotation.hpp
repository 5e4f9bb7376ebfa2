#pragma once

/// @file
/// Quaternions, direction cosine matrices and rotation vectors, templated on the scalar so the same
/// code runs with `double` and with `ceres::Jet`.
///
/// Convention (docs/conventions.md, the paper's nomenclature and Eqs. 49, 97–98):
///
/// - A quaternion is stored as `Quat<T>` = `Eigen::Matrix<T, 4, 1>` = [x, y, z, w], scalar LAST.
/// - `q_b_a` ("q_b^a") is the orientation of frame b with respect to frame a. Its direction cosine
///   matrix `T_b_a = quat_to_dcm(q_b_a)` maps a-frame components to b-frame components:
///   `v_b = T_b_a v_a`. For a unit quaternion q = [v; w],
///   `T(q) = (w² − |v|²) I + 2 v vᵀ − 2 w [v×]`.
///   Frame b obtained from frame a by a right-handed rotation of angle θ about the unit axis n has
///   `q_b_a = [sin(θ/2) n; cos(θ/2)]` and `T_b_a = cos θ I + (1 − cos θ) n nᵀ − sin θ [n×]`.
/// - The product ⊗ (Shuster's) composes like DCMs: `q_c_a = q_c_b ⊗ q_b_a` ⇔
///   `T_c_a = T_c_b T_b_a`, with `a ⊗ b = [a_w b_v + b_w a_v − a_v × b_v ; a_w b_w − a_v · b_v]`.
/// - Small rotation: `δq(ε) = [sin(|ε|/2) ε/|ε| ; cos(|ε|/2)]`, `δT(ε) = T(δq(ε)) ≈ I − [ε×]`.
/// - Attitude perturbation (the paper's update, Eqs. 97–98): `q = δq(δθ) ⊗ q̄`; read back as
///   `δθ = quat_to_rotvec(q ⊗ q̄*)`. δθ is expressed in the frame the quaternion points *to*
///   (the body frame for `q_c_i`).
/// - Kinematics (Eq. 49): `q̇_b_a = ½ ω ⊗ q_b_a` with ω the angular velocity of b with respect to
///   a, in b components, as the pure quaternion [ω; 0]; equivalently `Ṫ_b_a = −[ω×] T_b_a`.
///
/// Every function accepts any Eigen expression of the right size (e.g. `x.segment<4>(offset)`),
/// and returns a fixed-size result of the argument's scalar type.
///
/// Functions that take a rotation vector are exact for every angle and switch to a Taylor series in
/// |ε|² near zero, so `ceres::Jet` derivatives stay finite and correct at (and near) zero.
/// None of these functions throws.

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross()
#include <cmath>
#include <type_traits>

namespace lincov_mc::core {

/// 3-vector of scalar T.
template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
/// 3×3 matrix of scalar T.
template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;
/// Quaternion [x, y, z, w], scalar last.
template <typename T>
using Quat = Eigen::Matrix<T, 4, 1>;
/// Dynamic-size column vector of scalar T.
template <typename T>
using VecX = Eigen::Matrix<T, Eigen::Dynamic, 1>;
/// Dynamic-size matrix of scalar T.
template <typename T>
using MatX = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;

namespace internal {

/// Below this value of |ε|² (rotation vectors) or |q_v|² (quaternions), the rotation functions use
/// Taylor series. At |ε| = 1e-4 rad the first neglected terms are O(|ε|⁶) ≈ 1e-24 relative.
inline constexpr double kSmallAngleSquared = 1e-8;

/// Compile-time check that an Eigen argument is a vector of `n` entries (or of dynamic size,
/// checked by Eigen's debug assertions on assignment).
template <typename Derived, int n>
constexpr void static_check_vector() {
  static_assert(Derived::ColsAtCompileTime == 1 || Derived::ColsAtCompileTime == Eigen::Dynamic,
                "expected a column vector");
  static_assert(Derived::SizeAtCompileTime == n || Derived::SizeAtCompileTime == Eigen::Dynamic,
                "wrong vector size (quaternions have 4 entries [x, y, z, w], vectors 3)");
}

}  // namespace internal

/// The identity quaternion [0, 0, 0, 1].
template <typename T>
Quat<T> quat_identity() {
  return Quat<T>(T(0), T(0), T(0), T(1));
}

/// Cross-product matrix: `cross_matrix(v) * u == v.cross(u)`,
/// `[v×] = [[0, −v_z, v_y], [v_z, 0, −v_x], [−v_y, v_x, 0]]`.
template <typename Derived>
Mat3<typename Derived::Scalar> cross_matrix(const Eigen::MatrixBase<Derived>& v_in) {
  using T = typename Derived::Scalar;
  internal::static_check_vector<Derived, 3>();
  const Vec3<T> v = v_in;
  Mat3<T> m;
  m << T(0), -v(2), v(1),  //
      v(2), T(0), -v(0),   //
      -v(1), v(0), T(0);
  return m;
}

/// Quaternion product (Shuster's convention), composing like DCMs:
/// `quat_to_dcm(quat_multiply(a, b)) == quat_to_dcm(a) * quat_to_dcm(b)`, so
/// `q_c_a = quat_multiply(q_c_b, q_b_a)`.
///
/// `a ⊗ b = [a_w b_v + b_w a_v − a_v × b_v ; a_w b_w − a_v · b_v]`.
template <typename DerivedA, typename DerivedB>
Quat<typename DerivedA::Scalar> quat_multiply(const Eigen::MatrixBase<DerivedA>& a_in,
                                              const Eigen::MatrixBase<DerivedB>& b_in) {
  using T = typename DerivedA::Scalar;
  static_assert(std::is_same_v<T, typename DerivedB::Scalar>,
                "quat_multiply: both quaternions must have the same scalar type");
  internal::static_check_vector<DerivedA, 4>();
  internal::static_check_vector<DerivedB, 4>();
  const Quat<T> a = a_in;
  const Quat<T> b = b_in;
  const Vec3<T> a_v = a.template head<3>();
  const Vec3<T> b_v = b.template head<3>();
  Quat<T> c;
  c.template head<3>() = a(3) * b_v + b(3) * a_v - a_v.cross(b_v);
  c(3) = a(3) * b(3) - a_v.dot(b_v);
  return c;
}

/// Conjugate `[−v; w]`; the inverse of a unit quaternion (`q_a_b = quat_conjugate(q_b_a)`).
template <typename Derived>
Quat<typename Derived::Scalar> quat_conjugate(const Eigen::MatrixBase<Derived>& q) {
  using T = typename Derived::Scalar;
  internal::static_check_vector<Derived, 4>();
  return Quat<T>(-q(0), -q(1), -q(2), q(3));
}

/// `q / |q|`.
/// @pre q is not zero.
template <typename Derived>
Quat<typename Derived::Scalar> quat_normalized(const Eigen::MatrixBase<Derived>& q_in) {
  using T = typename Derived::Scalar;
  using std::sqrt;
  internal::static_check_vector<Derived, 4>();
  const Quat<T> q = q_in;
  return q / sqrt(q.squaredNorm());
}

/// Direction cosine matrix of a unit quaternion:
/// `T(q) = (w² − |v|²) I + 2 v vᵀ − 2 w [v×]`, so `v_b = quat_to_dcm(q_b_a) * v_a`.
/// @pre q has unit norm (otherwise the result is |q|² times a rotation).
template <typename Derived>
Mat3<typename Derived::Scalar> quat_to_dcm(const Eigen::MatrixBase<Derived>& q_in) {
  using T = typename Derived::Scalar;
  internal::static_check_vector<Derived, 4>();
  const Quat<T> q = q_in;
  const Vec3<T> v = q.template head<3>();
  const T w = q(3);
  Mat3<T> m = (w * w - v.squaredNorm()) * Mat3<T>::Identity();
  m += T(2) * v * v.transpose();
  m -= T(2) * w * cross_matrix(v);
  return m;
}

/// Unit quaternion of a rotation matrix by Shepperd's method (the largest of w², x², y², z² is
/// computed from the trace and the diagonal, the others from off-diagonal sums and differences),
/// normalised, with the sign chosen so that w ≥ 0. Inverse of quat_to_dcm().
///
/// With `T(q)` as in quat_to_dcm(): `4w² = 1 + tr T`, `4x² = 1 + 2T₀₀ − tr T`,
/// `4wx = 2(T₁₂ − T₂₁)`, `4wy = 2(T₂₀ − T₀₂)`, `4wz = 2(T₀₁ − T₁₀)`,
/// `4xy = 2(T₀₁ + T₁₀)`, `4xz = 2(T₀₂ + T₂₀)`, `4yz = 2(T₁₂ + T₂₁)`.
/// @pre dcm is a rotation matrix (orthonormal, det +1).
template <typename Derived>
Quat<typename Derived::Scalar> dcm_to_quat(const Eigen::MatrixBase<Derived>& dcm_in) {
  using T = typename Derived::Scalar;
  using std::sqrt;
  static_assert(
      (Derived::RowsAtCompileTime == 3 || Derived::RowsAtCompileTime == Eigen::Dynamic) &&
          (Derived::ColsAtCompileTime == 3 || Derived::ColsAtCompileTime == Eigen::Dynamic),
      "dcm_to_quat: expected a 3x3 matrix");
  const Mat3<T> dcm = dcm_in;
  const T trace = dcm(0, 0) + dcm(1, 1) + dcm(2, 2);
  Quat<T> q;
  if (trace >= dcm(0, 0) && trace >= dcm(1, 1) && trace >= dcm(2, 2)) {
    const T w4 = T(2) * sqrt(T(1) + trace);  // 4|w|
    q(3) = T(0.25) * w4;
    q(0) = (dcm(1, 2) - dcm(2, 1)) / w4;
    q(1) = (dcm(2, 0) - dcm(0, 2)) / w4;
    q(2) = (dcm(0, 1) - dcm(1, 0)) / w4;
  } else if (dcm(0, 0) >= dcm(1, 1) && dcm(0, 0) >= dcm(2, 2)) {
    const T x4 = T(2) * sqrt(T(1) + T(2) * dcm(0, 0) - trace);  // 4|x|
    q(0) = T(0.25) * x4;
    q(1) = (dcm(0, 1) + dcm(1, 0)) / x4;
    q(2) = (dcm(0, 2) + dcm(2, 0)) / x4;
    q(3) = (dcm(1, 2) - dcm(2, 1)) / x4;
  } else if (dcm(1, 1) >= dcm(2, 2)) {
    const T y4 = T(2) * sqrt(T(1) + T(2) * dcm(1, 1) - trace);  // 4|y|
    q(1) = T(0.25) * y4;
    q(0) = (dcm(0, 1) + dcm(1, 0)) / y4;
    q(2) = (dcm(1, 2) + dcm(2, 1)) / y4;
    q(3) = (dcm(2, 0) - dcm(0, 2)) / y4;
  } else {
    const T z4 = T(2) * sqrt(T(1) + T(2) * dcm(2, 2) - trace);  // 4|z|
    q(2) = T(0.25) * z4;
    q(0) = (dcm(0, 2) + dcm(2, 0)) / z4;
    q(1) = (dcm(1, 2) + dcm(2, 1)) / z4;
    q(3) = (dcm(0, 1) - dcm(1, 0)) / z4;
  }
  if (q(3) < 0.0) {
    q = -q;
  }
  return quat_normalized(q);
}

/// Exact quaternion of a rotation vector ε (angle |ε| about ε/|ε|):
/// `δq(ε) = [sin(|ε|/2) ε/|ε| ; cos(|ε|/2)]`. The paper's δq(ε).
///
/// For |ε|² < 1e-8 it uses `sin(θ/2)/θ = ½ − θ²/48 + θ⁴/3840` and
/// `cos(θ/2) = 1 − θ²/8 + θ⁴/384`, series in θ² = ε·ε, so a Jet has the exact derivative
/// `∂q_v/∂ε = ½ I`, `∂w/∂ε = 0` at ε = 0.
template <typename Derived>
Quat<typename Derived::Scalar> rotvec_to_quat(const Eigen::MatrixBase<Derived>& eps_in) {
  using T = typename Derived::Scalar;
  internal::static_check_vector<Derived, 3>();
  const Vec3<T> eps = eps_in;
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta_sq = eps.squaredNorm();
  T k;  // sin(θ/2)/θ
  T w;  // cos(θ/2)
  if (theta_sq < internal::kSmallAngleSquared) {
    k = T(0.5) - theta_sq / 48.0 + theta_sq * theta_sq / 3840.0;
    w = T(1) - theta_sq / 8.0 + theta_sq * theta_sq / 384.0;
  } else {
    const T theta = sqrt(theta_sq);
    const T half = T(0.5) * theta;
    k = sin(half) / theta;
    w = cos(half);
  }
  Quat<T> q;
  q.template head<3>() = k * eps;
  q(3) = w;
  return q;
}

/// Rotation vector of a quaternion, the inverse of rotvec_to_quat() over the shortest rotation:
/// a quaternion with w < 0 is first replaced by −q (the same rotation), so |ε| ≤ π.
///
/// `ε = (2 atan2(|q_v|, w) / |q_v|) q_v`. The result does not depend on |q|, so a quaternion that
/// is unit only to first order (a Jet) is handled consistently. For |q_v|² < 1e-8 |q|² it uses
/// `2 atan2(s, w)/s = (2/w)(1 − s²/(3w²) + s⁴/(5w⁴))`, s = |q_v|, so Jet derivatives at the
/// identity are exact (`∂ε/∂q_v = 2I/w`).
/// @pre q is not zero.
template <typename Derived>
Vec3<typename Derived::Scalar> quat_to_rotvec(const Eigen::MatrixBase<Derived>& q_in) {
  using T = typename Derived::Scalar;
  using std::atan2;
  using std::sqrt;
  internal::static_check_vector<Derived, 4>();
  Quat<T> q = q_in;
  if (q(3) < 0.0) {
    q = -q;
  }
  const Vec3<T> v = q.template head<3>();
  const T w = q(3);
  const T s_sq = v.squaredNorm();
  T k;  // θ / s
  if (s_sq < internal::kSmallAngleSquared * (s_sq + w * w)) {
    const T r = s_sq / (w * w);
    k = (T(2) / w) * (T(1) - r / 3.0 + r * r / 5.0);
  } else {
    const T s = sqrt(s_sq);
    k = T(2) * atan2(s, w) / s;
  }
  return k * v;
}

/// Exact DCM of a rotation vector (Rodrigues):
/// `δT(ε) = I − (sin θ/θ)[ε×] + ((1 − cos θ)/θ²)[ε×]²`, θ = |ε|; equals
/// `quat_to_dcm(rotvec_to_quat(ε))` and is ≈ I − [ε×] to first order. The paper's δT(ε).
/// For θ² < 1e-8: `sin θ/θ = 1 − θ²/6 + θ⁴/120`, `(1 − cos θ)/θ² = ½ − θ²/24 + θ⁴/720`.
template <typename Derived>
Mat3<typename Derived::Scalar> rotvec_to_dcm(const Eigen::MatrixBase<Derived>& eps_in) {
  using T = typename Derived::Scalar;
  internal::static_check_vector<Derived, 3>();
  const Vec3<T> eps = eps_in;
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta_sq = eps.squaredNorm();
  T a;  // sin θ / θ
  T b;  // (1 − cos θ) / θ²
  if (theta_sq < internal::kSmallAngleSquared) {
    a = T(1) - theta_sq / 6.0 + theta_sq * theta_sq / 120.0;
    b = T(0.5) - theta_sq / 24.0 + theta_sq * theta_sq / 720.0;
  } else {
    const T theta = sqrt(theta_sq);
    const T s_half = sin(T(0.5) * theta);
    a = sin(theta) / theta;
    b = T(2) * s_half * s_half / theta_sq;  // 1 − cos θ = 2 sin²(θ/2), no cancellation
  }
  const Mat3<T> e_x = cross_matrix(eps);
  return Mat3<T>::Identity() - a * e_x + b * (e_x * e_x);
}

/// The paper's δq(ε): alias of rotvec_to_quat().
template <typename Derived>
Quat<typename Derived::Scalar> delta_quat(const Eigen::MatrixBase<Derived>& eps) {
  return rotvec_to_quat(eps);
}

/// The paper's δT(ε) ≈ I − [ε×]: alias of rotvec_to_dcm().
template <typename Derived>
Mat3<typename Derived::Scalar> delta_dcm(const Eigen::MatrixBase<Derived>& eps) {
  return rotvec_to_dcm(eps);
}

/// Right Jacobian of δT in the δT convention: the matrix J(ε) with
///
///   δT(ε + dε) = δT(ε) δT(J(ε) dε) + O(dε²),   J(ε) = I + a [ε×] + b [ε×]²,
///   a = (1 − cos θ)/θ²,  b = (θ − sin θ)/θ³,  θ = |ε|.
///
/// (δT(ε) = exp(−[ε×]) is SO(3)'s exp at −ε, and J(ε) is SO(3)'s right Jacobian at −ε.) The left
/// form follows: δT(ε + dε) = δT(J(−ε) dε) δT(ε). Hence, for a fixed vector u,
/// ∂[δT(ε) u]/∂ε = δT(ε) [u×] J(ε), which is [u×] at ε = 0. Below θ² = 1e-8 the coefficients use
/// their Taylor series (a = ½ − θ²/24 + θ⁴/720, b = 1/6 − θ²/120 + θ⁴/5040).
template <typename T>
Mat3<T> delta_dcm_right_jacobian(const Vec3<T>& eps) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta_sq = eps.squaredNorm();
  T a;
  T b;
  if (theta_sq < internal::kSmallAngleSquared) {
    a = T(0.5) - theta_sq / 24.0 + theta_sq * theta_sq / 720.0;
    b = T(1.0 / 6.0) - theta_sq / 120.0 + theta_sq * theta_sq / 5040.0;
  } else {
    const T theta = sqrt(theta_sq);
    const T s_half = sin(T(0.5) * theta);
    a = T(2) * s_half * s_half / theta_sq;
    b = (theta - sin(theta)) / (theta_sq * theta);
  }
  const Mat3<T> e_x = cross_matrix(eps);
  return Mat3<T>::Identity() + a * e_x + b * (e_x * e_x);
}

/// Quaternion kinematics (Eq. 49): `q̇_b_a = ½ [ω_b; 0] ⊗ q_b_a`, with ω_b the angular velocity
/// of frame b with respect to frame a, in b components [rad/s].
template <typename DerivedQ, typename DerivedW>
Quat<typename DerivedQ::Scalar> quat_derivative(const Eigen::MatrixBase<DerivedQ>& q_b_a,
                                                const Eigen::MatrixBase<DerivedW>& omega_b) {
  using T = typename DerivedQ::Scalar;
  static_assert(std::is_same_v<T, typename DerivedW::Scalar>,
                "quat_derivative: q and omega must have the same scalar type");
  internal::static_check_vector<DerivedW, 3>();
  Quat<T> omega_q;
  omega_q.template head<3>() = omega_b;
  omega_q(3) = T(0);
  return T(0.5) * quat_multiply(omega_q, q_b_a);
}

/// Components in frame b of a vector given in frame a: `v_b = T(q_b_a) v_a`, computed without
/// forming the matrix as `(w² − |q_v|²) v_a + 2 (q_v · v_a) q_v − 2 w (q_v × v_a)`.
/// @pre q_b_a has unit norm.
template <typename DerivedQ, typename DerivedV>
Vec3<typename DerivedQ::Scalar> quat_rotate(const Eigen::MatrixBase<DerivedQ>& q_b_a,
                                            const Eigen::MatrixBase<DerivedV>& v_a_in) {
  using T = typename DerivedQ::Scalar;
  static_assert(std::is_same_v<T, typename DerivedV::Scalar>,
                "quat_rotate: q and v must have the same scalar type");
  internal::static_check_vector<DerivedQ, 4>();
  internal::static_check_vector<DerivedV, 3>();
  const Quat<T> q = q_b_a;
  const Vec3<T> v_a = v_a_in;
  const Vec3<T> qv = q.template head<3>();
  const T w = q(3);
  return (w * w - qv.squaredNorm()) * v_a + T(2) * qv.dot(v_a) * qv - T(2) * w * qv.cross(v_a);
}

}  // namespace lincov_mc::core
