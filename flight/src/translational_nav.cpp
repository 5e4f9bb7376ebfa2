#include "lincov_mc/flight/translational_nav.hpp"

#include <Eigen/LU>

namespace lincov_mc::flight {

namespace {
using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using I = TranslationalNavIndex;

double markov_a(double tau) { return std::isinf(tau) ? 0.0 : -1.0 / tau; }
}  // namespace

MatrixXd nav_rate_jacobian(const VectorXd& xh, const TranslationalNavParams& p) {
  const Vector3d r_o = xh.segment<3>(I::kObjectR);
  const Matrix3d G_o = core::gravity_accel_jacobian_r(r_o, p.gravity);
  const Matrix3d G_c =
      core::gravity_accel_jacobian_r(Vector3d(r_o + xh.segment<3>(I::kRelR)), p.gravity);
  MatrixXd F = MatrixXd::Zero(I::kSize, I::kSize);
  F.block<3, 3>(I::kObjectR, I::kObjectV).setIdentity();
  F.block<3, 3>(I::kObjectV, I::kObjectR) = G_o;
  F.block<3, 3>(I::kRelR, I::kRelV).setIdentity();
  F.block<3, 3>(I::kRelV, I::kObjectR) = G_c - G_o;
  F.block<3, 3>(I::kRelV, I::kRelR) = G_c;
  F(I::kRangeBias, I::kRangeBias) = markov_a(p.tau_range_bias_s);
  F(I::kAngleBias, I::kAngleBias) = markov_a(p.tau_angle_bias_s);
  F(I::kAngleBias + 1, I::kAngleBias + 1) = markov_a(p.tau_angle_bias_s);
  return F;
}

NavStep nav_step(const VectorXd& xh, double dt, const MatrixXd& S,
                 const TranslationalNavParams& p) {
  auto f = [&p](const VectorXd& x) { return nav_rate<double>(x, p); };
  const VectorXd k1 = f(xh);
  const VectorXd k2 = f(xh + 0.5 * dt * k1);
  const VectorXd k3 = f(xh + 0.5 * dt * k2);
  const VectorXd k4 = f(xh + dt * k3);
  NavStep out;
  out.x_hat = xh + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  const MatrixXd F = nav_rate_jacobian(xh, p);
  const MatrixXd Fdt = F * dt;
  const MatrixXd F2 = Fdt * Fdt;
  const MatrixXd eye = MatrixXd::Identity(I::kSize, I::kSize);
  out.Phi = eye + Fdt + 0.5 * F2 + (F2 * Fdt) / 6.0 + (F2 * F2) / 24.0;
  // Q = S dt + (FS + SFᵀ) dt²/2 + (F²S + 2FSFᵀ + SF²ᵀ) dt³/6.
  const MatrixXd FS = Fdt * S;
  const MatrixXd F2S = F2 * S;
  out.Qd = dt * (S + 0.5 * (FS + FS.transpose()) +
                 (F2S + 2.0 * FS * Fdt.transpose() + F2S.transpose()) / 6.0);
  return out;
}

MatrixXd nav_relative_lvlh_jacobian(const VectorXd& xh) {
  const Vector3d r_o = xh.segment<3>(I::kObjectR);
  const Vector3d v_o = xh.segment<3>(I::kObjectV);
  const Eigen::Matrix<double, 6, 12> J = core::relative_state_lvlh_jacobian(
      r_o, v_o, Vector3d(r_o + xh.segment<3>(I::kRelR)), Vector3d(v_o + xh.segment<3>(I::kRelV)));
  MatrixXd out = MatrixXd::Zero(6, I::kSize);
  // r_c = r_o + Δr, v_c = v_o + Δv: ∂/∂r_o = J_ro + J_rc, ∂/∂v_o = J_vo + J_vc.
  out.middleCols<3>(I::kObjectR) = J.middleCols<3>(0) + J.middleCols<3>(6);
  out.middleCols<3>(I::kObjectV) = J.middleCols<3>(3) + J.middleCols<3>(9);
  out.middleCols<3>(I::kRelR) = J.middleCols<3>(6);
  out.middleCols<3>(I::kRelV) = J.middleCols<3>(9);
  return out;
}

MatrixXd nav_measurement_jacobian(const VectorXd& xh, const Matrix3d& T_cam_lvlh) {
  const Vector3d r_o = xh.segment<3>(I::kObjectR);
  const Vector3d v_o = xh.segment<3>(I::kObjectV);
  const Vector3d dr = xh.segment<3>(I::kRelR);
  const Matrix3d T = core::dcm_lvlh_from_inertial(r_o, v_o);
  const core::LvlhAxesJacobians A = core::lvlh_axes_jacobians(r_o, v_o);
  const Vector3d rho = T * dr;
  const Vector3d los = -(T_cam_lvlh * rho);
  // ∂(l_x/l_z, l_y/l_z)/∂l (Eq. A12), ∂l/∂ρ = −T_cam_lvlh; ∂ρ/∂r_o, ∂ρ/∂v_o through T.
  Eigen::Matrix<double, 2, 3> J_fp;
  J_fp << 1.0 / los(2), 0.0, -los(0) / (los(2) * los(2)), 0.0, 1.0 / los(2),
      -los(1) / (los(2) * los(2));
  Eigen::Matrix3d J_z_rho;
  J_z_rho.row(0) = rho.transpose() / rho.norm();
  J_z_rho.bottomRows<2>() = -J_fp * T_cam_lvlh;
  MatrixXd H = MatrixXd::Zero(3, I::kSize);
  H.middleCols<3>(I::kObjectR) = J_z_rho * core::dcm_times_jacobian(A.d_axis_dr, dr);
  H.middleCols<3>(I::kObjectV) = J_z_rho * core::dcm_times_jacobian(A.d_axis_dv, dr);
  H.middleCols<3>(I::kRelR) = J_z_rho * T;
  H(0, I::kRangeBias) = 1.0;
  H(1, I::kAngleBias) = 1.0;
  H(2, I::kAngleBias + 1) = 1.0;
  return H;
}

Matrix3d camera_frame_from_boresight(const Vector3d& boresight_lvlh) {
  const Vector3d z = boresight_lvlh.normalized();
  Vector3d x = Vector3d::UnitY().cross(z);
  if (x.norm() < 0.1) x = Vector3d::UnitX().cross(z);
  x.normalize();
  const Vector3d y = z.cross(x);
  Matrix3d T;
  T.row(0) = x.transpose();
  T.row(1) = y.transpose();
  T.row(2) = z.transpose();
  return T;
}

MatrixXd guidance_dv_jacobian(const VectorXd& xh, double t_s, const TranslationalGuidance& g,
                              const TranslationalNavParams& p) {
  Eigen::Matrix<double, 3, 6> J_rel = Eigen::Matrix<double, 3, 6>::Zero();
  J_rel.rightCols<3>() = -Matrix3d::Identity();
  if (g.kind != core::ManeuverKind::kNullVelocity) {
    const core::CwBlocks<double> b = core::cw_blocks(p.mean_motion, g.t_arrival_s - t_s);
    J_rel.leftCols<3>() = -Eigen::PartialPivLU<Matrix3d>(b.rv).solve(b.rr);
  }
  return J_rel * nav_relative_lvlh_jacobian(xh);
}

NavBurnJacobians nav_burn_jacobians(const VectorXd& xh, const Vector3d& dv_com_lvlh) {
  const Vector3d r_o = xh.segment<3>(I::kObjectR);
  const Vector3d v_o = xh.segment<3>(I::kObjectV);
  const core::LvlhAxesJacobians A = core::lvlh_axes_jacobians(r_o, v_o);
  NavBurnJacobians J;
  J.D_hat_xhat = MatrixXd::Zero(I::kSize, I::kSize);
  J.D_hat_xhat.block<3, 3>(I::kRelV, I::kObjectR) =
      core::dcm_transpose_times_jacobian(A.d_axis_dr, dv_com_lvlh);
  J.D_hat_xhat.block<3, 3>(I::kRelV, I::kObjectV) =
      core::dcm_transpose_times_jacobian(A.d_axis_dv, dv_com_lvlh);
  J.D_hat_du = MatrixXd::Zero(I::kSize, 3);
  J.D_hat_du.block<3, 3>(I::kRelV, 0) = core::dcm_lvlh_from_inertial(r_o, v_o).transpose();
  return J;
}

Matrix3d burn_execution_covariance(const Vector3d& dv, double sigma_scale,
                                   double sigma_misalign_rad, double sigma_bias_m_per_s,
                                   double sigma_noise_m_per_s) {
  const Matrix3d dvx = core::cross_matrix(dv);
  Matrix3d Q = sigma_scale * sigma_scale * dv.cwiseProduct(dv).asDiagonal().toDenseMatrix();
  Q += sigma_misalign_rad * sigma_misalign_rad * dvx * dvx.transpose();
  Q += (sigma_bias_m_per_s * sigma_bias_m_per_s + sigma_noise_m_per_s * sigma_noise_m_per_s) *
       Matrix3d::Identity();
  return Q;
}

}  // namespace lincov_mc::flight
