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
  J.J_y_eps = dT * core::cross_matrix(u) * core::delta_dcm_right_jacobian(eps);
  J.J_y_b = dT;
  return J;
}

extern template Vec3<double> scale_misalign<double>(const Vec3<double>&, const Vec3<double>&,
                                                    const Vec3<double>&, const Vec3<double>&);
extern template ScaleMisalignJacobians<double> scale_misalign_jacobians<double>(
    const Vec3<double>&, const Vec3<double>&, const Vec3<double>&, const Vec3<double>&);

}  // namespace lincov_mc::truth
