#pragma once

/// @file
/// Kalman-filter algebra shared by every flight software model and by LinCov (one formula, one
/// place): the gain of Eq. 17 by factorisation (never an explicit inverse of the innovation
/// covariance) and the Joseph-form covariance update of Eq. 16.

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace lincov_mc::core {

/// Kalman gain K = P Hᵀ (H P Hᵀ + R)⁻¹ (Eq. 17), computed by an LDLT factorisation of the
/// innovation covariance. Returns false (and leaves K unchanged) if the innovation covariance is
/// not positive definite.
inline bool kalman_gain(const Eigen::MatrixXd& P, const Eigen::MatrixXd& H,
                        const Eigen::MatrixXd& R, Eigen::MatrixXd& K) {
  const Eigen::MatrixXd PHt = P * H.transpose();
  const Eigen::MatrixXd innovation = H * PHt + R;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(innovation);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
      (ldlt.vectorD().array() <= 0.0).any()) {
    return false;
  }
  // K = P Hᵀ S⁻¹  ⇔  S Kᵀ = H P  (S symmetric).
  K = ldlt.solve(PHt.transpose()).transpose();
  return true;
}

/// Joseph-form update (Eq. 16): P⁺ = (I − K H) P⁻ (I − K H)ᵀ + K R Kᵀ, symmetrised.
inline Eigen::MatrixXd joseph_update(const Eigen::MatrixXd& P, const Eigen::MatrixXd& K,
                                     const Eigen::MatrixXd& H, const Eigen::MatrixXd& R) {
  const Eigen::MatrixXd I_KH = Eigen::MatrixXd::Identity(P.rows(), P.cols()) - K * H;
  Eigen::MatrixXd updated = (I_KH * P) * I_KH.transpose() + (K * R) * K.transpose();
  return 0.5 * (updated + updated.transpose()).eval();
}

/// Symmetrises a square covariance in place: C_ij = C_ji = 0.5·(C_ij + C_ji), pair by pair
/// (`C += C.transpose()` would alias in Eigen; the same numbers as 0.5·(C + Cᵀ) through a
/// temporary, since IEEE addition commutes, without allocating one).
inline void symmetrize(Eigen::MatrixXd& C) {
  const Eigen::Index n = C.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j + 1; i < n; ++i) {
      const double a = 0.5 * (C(i, j) + C(j, i));
      C(i, j) = a;
      C(j, i) = a;
    }
  }
}

}  // namespace lincov_mc::core
