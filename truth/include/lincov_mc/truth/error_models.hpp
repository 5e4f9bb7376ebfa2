#pragma once

/// @file
/// Building blocks shared by the truth models of Sec. III: the scalar-templated aliases of core/,
/// the right Jacobian of δT(ε), and the scale-factor / misalignment / bias error model that the
/// paper uses for the centre of pressure (Eq. 67), the wheel torque (Eq. 70), the impulsive Δv
/// (Eq. 71) and the gyro (Eq. 74):
///
///   y = δT(ε) {[I + Diag(f)] x + b}.
///
/// Error coordinates: every parameter (f, ε, b) is an additive vector state; attitudes are
/// perturbed as q = δq(δθ) ⊗ q̄ (core/rotation.hpp), so T(q) = δT(δθ) T̄ ≈ (I − [δθ×]) T̄.

#include <Eigen/Core>
#include <Eigen/Geometry>  // MatrixBase::cross
#include <lincov_mc/core/rotation.hpp>

namespace lincov_mc::truth {

using core::Mat3;
using core::Quat;
using core::Vec3;
using core::VecX;
/// 3×N matrix of scalar T (Jacobians of a 3-vector with respect to an N-parameter group).
template <typename T, int N>
using Mat3N = Eigen::Matrix<T, 3, N>;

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
  if (theta_sq < core::internal::kSmallAngleSquared) {
    a = T(0.5) - theta_sq / 24.0 + theta_sq * theta_sq / 720.0;
    b = T(1.0 / 6.0) - theta_sq / 120.0 + theta_sq * theta_sq / 5040.0;
  } else {
    const T theta = sqrt(theta_sq);
    const T s_half = sin(T(0.5) * theta);
    a = T(2) * s_half * s_half / theta_sq;
    b = (theta - sin(theta)) / (theta_sq * theta);
  }
  const Mat3<T> e_x = core::cross_matrix(eps);
  return Mat3<T>::Identity() + a * e_x + b * (e_x * e_x);
}

/// Scale factor, misalignment and bias of one 3-axis device (p_gyro, p_torque, p_Δv, Eqs. 68–69):
/// the 9-parameter group ordered (f, ε, b) as in the paper.
template <typename T>
struct ScaleMisalignBias {
  static constexpr int kSize = 9;
  Vec3<T> f = Vec3<T>::Zero();    ///< scale-factor errors [-]
  Vec3<T> eps = Vec3<T>::Zero();  ///< misalignment rotation vector [rad]
  Vec3<T> b = Vec3<T>::Zero();    ///< bias [unit of the device's output]

  /// Unpacks (f, ε, b) from a 9-vector (any Eigen expression with 9 coefficients).
  template <typename Derived>
  static ScaleMisalignBias from_vector(const Eigen::MatrixBase<Derived>& p) {
    ScaleMisalignBias s;
    s.f = p.template segment<3>(0);
    s.eps = p.template segment<3>(3);
    s.b = p.template segment<3>(6);
    return s;
  }
};

/// Jacobians of scale_misalign(): y = δT(ε) {[I + Diag(f)] x + b}.
template <typename T>
struct ScaleMisalignJacobians {
  Mat3<T> J_y_x;    ///< δT(ε) [I + Diag(f)]
  Mat3<T> J_y_f;    ///< δT(ε) Diag(x)
  Mat3<T> J_y_eps;  ///< δT(ε) [u×] J(ε), u = [I + Diag(f)] x + b; [u×] at ε = 0
  Mat3<T> J_y_b;    ///< δT(ε)
};

/// y = δT(ε) {[I + Diag(f)] x + b}: the common form of Eqs. 67 and 71 (and of Eqs. 70, 74 with
/// b = 0 inside the rotation and the bias added outside).
template <typename T>
Vec3<T> scale_misalign(const Vec3<T>& x, const Vec3<T>& f, const Vec3<T>& eps, const Vec3<T>& b) {
  const Vec3<T> u = x + f.cwiseProduct(x) + b;
  return core::delta_dcm(eps) * u;
}

/// Hand-written Jacobians of scale_misalign() (derivation in docs/models/truth.md).
template <typename T>
ScaleMisalignJacobians<T> scale_misalign_jacobians(const Vec3<T>& x, const Vec3<T>& f,
                                                   const Vec3<T>& eps, const Vec3<T>& b) {
  const Mat3<T> dT = core::delta_dcm(eps);
  const Vec3<T> u = x + f.cwiseProduct(x) + b;
  ScaleMisalignJacobians<T> J;
  J.J_y_x = dT * (Vec3<T>::Ones() + f).asDiagonal();
  J.J_y_f = dT * x.asDiagonal();
  J.J_y_eps = dT * core::cross_matrix(u) * delta_dcm_right_jacobian(eps);
  J.J_y_b = dT;
  return J;
}

extern template Mat3<double> delta_dcm_right_jacobian<double>(const Vec3<double>&);
extern template Vec3<double> scale_misalign<double>(const Vec3<double>&, const Vec3<double>&,
                                                    const Vec3<double>&, const Vec3<double>&);
extern template ScaleMisalignJacobians<double> scale_misalign_jacobians<double>(
    const Vec3<double>&, const Vec3<double>&, const Vec3<double>&, const Vec3<double>&);

}  // namespace lincov_mc::truth
