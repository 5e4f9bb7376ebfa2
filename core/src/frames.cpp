#include "lincov_mc/core/frames.hpp"

namespace lincov_mc::core {

using Eigen::Matrix3d;
using Eigen::Vector3d;

LvlhAxesJacobians lvlh_axes_jacobians(const Vector3d& r, const Vector3d& v) {
  // z = r/|r|, h = r×v, y = h/|h|, x = y×z.
  const double rn = r.norm();
  const Vector3d z = r / rn;
  const Vector3d h = r.cross(v);
  const double hn = h.norm();
  const Vector3d y = h / hn;
  const Matrix3d dz_dr = (Matrix3d::Identity() - z * z.transpose()) / rn;
  const Matrix3d dy_dh = (Matrix3d::Identity() - y * y.transpose()) / hn;
  const Matrix3d dy_dr = dy_dh * (-cross_matrix(v));  // ∂(r×v)/∂r = −[v×]
  const Matrix3d dy_dv = dy_dh * cross_matrix(r);     // ∂(r×v)/∂v = [r×]
  LvlhAxesJacobians J;
  // dx = dy × z + y × dz = −[z×] dy + [y×] dz.
  J.d_axis_dr[0] = -cross_matrix(z) * dy_dr + cross_matrix(y) * dz_dr;
  J.d_axis_dv[0] = -cross_matrix(z) * dy_dv;
  J.d_axis_dr[1] = dy_dr;
  J.d_axis_dv[1] = dy_dv;
  J.d_axis_dr[2] = dz_dr;
  J.d_axis_dv[2] = Matrix3d::Zero();
  return J;
}

Matrix3d dcm_times_jacobian(const Matrix3d (&d_axis)[3], const Vector3d& w) {
  Matrix3d J;
  for (int k = 0; k < 3; ++k) J.row(k) = w.transpose() * d_axis[k];
  return J;
}

Matrix3d dcm_transpose_times_jacobian(const Matrix3d (&d_axis)[3], const Vector3d& u) {
  return u(0) * d_axis[0] + u(1) * d_axis[1] + u(2) * d_axis[2];
}

Eigen::Matrix<double, 6, 12> relative_state_lvlh_jacobian(const Vector3d& r_o, const Vector3d& v_o,
                                                          const Vector3d& r_c,
                                                          const Vector3d& v_c) {
  Eigen::Matrix<double, 6, 12> J = Eigen::Matrix<double, 6, 12>::Zero();
  const Vector3d dr = r_c - r_o;
  const Vector3d dv = v_c - v_o;
  const Matrix3d T = dcm_lvlh_from_inertial(r_o, v_o);
  const LvlhAxesJacobians A = lvlh_axes_jacobians(r_o, v_o);
  // ω = r×v/|r|²: ∂ω/∂r = −[v×]/|r|² − 2 (r×v) rᵀ/|r|⁴, ∂ω/∂v = [r×]/|r|².
  const double r2 = r_o.squaredNorm();
  const Vector3d h = r_o.cross(v_o);
  const Vector3d omega = h / r2;
  const Matrix3d dw_dr = -cross_matrix(v_o) / r2 - 2.0 * h * r_o.transpose() / (r2 * r2);
  const Matrix3d dw_dv = cross_matrix(r_o) / r2;
  // ρ = T Δr.
  J.block<3, 3>(0, 0) = dcm_times_jacobian(A.d_axis_dr, dr) - T;
  J.block<3, 3>(0, 3) = dcm_times_jacobian(A.d_axis_dv, dr);
  J.block<3, 3>(0, 6) = T;
  // ρ̇ = T w, w = Δv − ω×Δr = Δv + [Δr×] ω.
  const Vector3d w = dv - omega.cross(dr);
  J.block<3, 3>(3, 0) =
      dcm_times_jacobian(A.d_axis_dr, w) + T * (cross_matrix(dr) * dw_dr + cross_matrix(omega));
  J.block<3, 3>(3, 3) =
      dcm_times_jacobian(A.d_axis_dv, w) + T * (-Matrix3d::Identity() + cross_matrix(dr) * dw_dv);
  J.block<3, 3>(3, 6) = -T * cross_matrix(omega);
  J.block<3, 3>(3, 9) = T;
  return J;
}

Eigen::Matrix<double, 12, 12> object_and_relative_lvlh_covariance(
    const Vector3d& r_o_i, const Vector3d& v_o_i, const Vector3d& sigma_object_r_lvlh_m,
    const Vector3d& sigma_object_v_lvlh_m_per_s, const Vector3d& sigma_rel_r_lvlh_m,
    const Vector3d& sigma_rel_v_lvlh_m_per_s) {
  const Matrix3d T_i_lvlh = dcm_lvlh_from_inertial(r_o_i, v_o_i).transpose();
  Eigen::Matrix<double, 12, 12> D = Eigen::Matrix<double, 12, 12>::Zero();
  D.block<3, 3>(0, 0) =
      T_i_lvlh * sigma_object_r_lvlh_m.cwiseAbs2().asDiagonal() * T_i_lvlh.transpose();
  D.block<3, 3>(3, 3) =
      T_i_lvlh * sigma_object_v_lvlh_m_per_s.cwiseAbs2().asDiagonal() * T_i_lvlh.transpose();
  D.block<3, 3>(6, 6) = sigma_rel_r_lvlh_m.cwiseAbs2().asDiagonal();
  D.block<3, 3>(9, 9) = sigma_rel_v_lvlh_m_per_s.cwiseAbs2().asDiagonal();
  return D;
}

Eigen::Matrix<double, 12, 12> object_chaser_covariance_inertial(
    const Vector3d& r_o_i, const Vector3d& v_o_i, const Vector3d& r_rel_lvlh_m,
    const Vector3d& v_rel_lvlh_m_per_s, const Eigen::Matrix<double, 12, 12>& cov_object_rel) {
  const InertialState<double> c =
      chaser_from_relative_lvlh(r_o_i, v_o_i, r_rel_lvlh_m, v_rel_lvlh_m_per_s);
  // (ρ, ρ̇) = g(o, c) has ∂/∂(o, c) = [A B]; its inverse c = h(o, ρ, ρ̇) has ∂c/∂o = −B⁻¹A and
  // ∂c/∂(ρ, ρ̇) = B⁻¹ (B is invertible: T_lvlh_i on the diagonal blocks).
  const Eigen::Matrix<double, 6, 12> G = relative_state_lvlh_jacobian(r_o_i, v_o_i, c.r_i, c.v_i);
  const Eigen::Matrix<double, 6, 6> B_inv = G.rightCols<6>().inverse();
  Eigen::Matrix<double, 12, 12> J = Eigen::Matrix<double, 12, 12>::Zero();
  J.topLeftCorner<6, 6>().setIdentity();
  J.bottomLeftCorner<6, 6>() = -B_inv * G.leftCols<6>();
  J.bottomRightCorner<6, 6>() = B_inv;
  return J * cov_object_rel * J.transpose();
}

}  // namespace lincov_mc::core
