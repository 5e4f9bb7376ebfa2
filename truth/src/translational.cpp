#include "lincov_mc/truth/translational.hpp"

namespace lincov_mc::truth {

namespace {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using I = TranslationalTruthIndex;

Matrix3d skew(const Vector3d& v) { return core::cross_matrix(v); }

/// ∂(T w)/∂r for fixed w, T = T_lvlh_i: row k is wᵀ ∂axis_k/∂r.
Matrix3d d_T_times(const Matrix3d (&d_axis)[3], const Vector3d& w) {
  Matrix3d J;
  for (int k = 0; k < 3; ++k) J.row(k) = w.transpose() * d_axis[k];
  return J;
}

/// ∂(Tᵀ u)/∂r for fixed u: Σ_k u_k ∂axis_k/∂r.
Matrix3d d_Tt_times(const Matrix3d (&d_axis)[3], const Vector3d& u) {
  return u(0) * d_axis[0] + u(1) * d_axis[1] + u(2) * d_axis[2];
}

}  // namespace

LvlhAxesJacobians lvlh_axes_jacobians(const Vector3d& r, const Vector3d& v) {
  // z = r/|r|, h = r×v, y = h/|h|, x = y×z.
  const double rn = r.norm();
  const Vector3d z = r / rn;
  const Vector3d h = r.cross(v);
  const double hn = h.norm();
  const Vector3d y = h / hn;
  const Matrix3d dz_dr = (Matrix3d::Identity() - z * z.transpose()) / rn;
  const Matrix3d dy_dh = (Matrix3d::Identity() - y * y.transpose()) / hn;
  const Matrix3d dy_dr = dy_dh * (-skew(v));  // ∂(r×v)/∂r = −[v×]
  const Matrix3d dy_dv = dy_dh * skew(r);     // ∂(r×v)/∂v = [r×]
  LvlhAxesJacobians J;
  // dx = dy × z + y × dz = −[z×] dy + [y×] dz.
  J.d_axis_dr[0] = -skew(z) * dy_dr + skew(y) * dz_dr;
  J.d_axis_dv[0] = -skew(z) * dy_dv;
  J.d_axis_dr[1] = dy_dr;
  J.d_axis_dv[1] = dy_dv;
  J.d_axis_dr[2] = dz_dr;
  J.d_axis_dv[2] = Matrix3d::Zero();
  return J;
}

MatrixXd translational_truth_rate_jacobian(const Eigen::VectorXd& x,
                                           const TranslationalTruthParams& p) {
  MatrixXd F = MatrixXd::Zero(I::kSize, I::kSize);
  F.block<3, 3>(I::kObjectR, I::kObjectV).setIdentity();
  F.block<3, 3>(I::kObjectV, I::kObjectR) =
      gravity_accel_jacobian_r(Vector3d(x.segment<3>(I::kObjectR)), p.gravity);
  F.block<3, 3>(I::kChaserR, I::kChaserV).setIdentity();
  if (p.dynamics == TranslationalDynamics::kTwoBodyJ2) {
    F.block<3, 3>(I::kChaserV, I::kChaserR) =
        gravity_accel_jacobian_r(Vector3d(x.segment<3>(I::kChaserR)), p.gravity);
  } else {
    const Eigen::Matrix<double, 6, 6> A = core::cw_dynamics_matrix(p.mean_motion);
    F.block<6, 6>(I::kChaserR, I::kChaserR) = A;
  }
  for (int i = 0; i < 9; ++i)
    F(I::kDvScale + i, I::kDvScale + i) = markov_rate_jacobian(p.tau_dv_s);
  F(I::kRangeBias, I::kRangeBias) = markov_rate_jacobian(p.tau_range_bias_s);
  for (int i = 0; i < 2; ++i) {
    F(I::kAngleBias + i, I::kAngleBias + i) = markov_rate_jacobian(p.tau_angle_bias_s);
  }
  return F;
}

MatrixXd truth_relative_lvlh_jacobian(const Eigen::VectorXd& x, const TranslationalTruthParams& p) {
  MatrixXd J = MatrixXd::Zero(6, I::kSize);
  if (p.dynamics == TranslationalDynamics::kCw) {
    J.block<6, 6>(0, I::kChaserR).setIdentity();
    return J;
  }
  const Vector3d r_o = x.segment<3>(I::kObjectR);
  const Vector3d v_o = x.segment<3>(I::kObjectV);
  const Vector3d dr = x.segment<3>(I::kChaserR) - r_o;
  const Vector3d dv = x.segment<3>(I::kChaserV) - v_o;
  const Matrix3d T = core::dcm_lvlh_from_inertial(r_o, v_o);
  const LvlhAxesJacobians A = lvlh_axes_jacobians(r_o, v_o);
  // ω = r×v/|r|²: ∂ω/∂r = −[v×]/|r|² − 2 (r×v) rᵀ/|r|⁴, ∂ω/∂v = [r×]/|r|².
  const double r2 = r_o.squaredNorm();
  const Vector3d h = r_o.cross(v_o);
  const Vector3d omega = h / r2;
  const Matrix3d dw_dr = -skew(v_o) / r2 - 2.0 * h * r_o.transpose() / (r2 * r2);
  const Matrix3d dw_dv = skew(r_o) / r2;
  // ρ = T Δr.
  J.block<3, 3>(0, I::kObjectR) = d_T_times(A.d_axis_dr, dr) - T;
  J.block<3, 3>(0, I::kObjectV) = d_T_times(A.d_axis_dv, dr);
  J.block<3, 3>(0, I::kChaserR) = T;
  // ρ̇ = T w, w = Δv − ω×Δr = Δv + [Δr×] ω.
  const Vector3d w = dv - omega.cross(dr);
  J.block<3, 3>(3, I::kObjectR) = d_T_times(A.d_axis_dr, w) + T * (skew(dr) * dw_dr + skew(omega));
  J.block<3, 3>(3, I::kObjectV) =
      d_T_times(A.d_axis_dv, w) + T * (-Matrix3d::Identity() + skew(dr) * dw_dv);
  J.block<3, 3>(3, I::kChaserR) = -T * skew(omega);
  J.block<3, 3>(3, I::kChaserV) = T;
  return J;
}

MatrixXd translational_measurement_jacobian(const Eigen::VectorXd& x, const Matrix3d& T_cam_lvlh,
                                            const TranslationalTruthParams& p) {
  const MatrixXd J_rel = truth_relative_lvlh_jacobian(x, p);
  const Eigen::Matrix<double, 6, 1> rel = truth_relative_lvlh<double>(x, p);
  const Vector3d rho = rel.head<3>();
  const Vector3d los = -(T_cam_lvlh * rho);
  // ∂(l_x/l_z, l_y/l_z)/∂l (Eq. A12), ∂l/∂ρ = −T_cam_lvlh.
  Eigen::Matrix<double, 2, 3> J_fp;
  J_fp << 1.0 / los(2), 0.0, -los(0) / (los(2) * los(2)), 0.0, 1.0 / los(2),
      -los(1) / (los(2) * los(2));
  Eigen::Matrix<double, 3, 3> J_z_rho;
  J_z_rho.row(0) = rho.transpose() / rho.norm();
  J_z_rho.bottomRows<2>() = -J_fp * T_cam_lvlh;
  MatrixXd H = J_z_rho * J_rel.topRows<3>();
  H(0, I::kRangeBias) += 1.0;
  H(1, I::kAngleBias) += 1.0;
  H(2, I::kAngleBias + 1) += 1.0;
  return H;
}

TranslationalBurnJacobians translational_burn_jacobians(const Eigen::VectorXd& x,
                                                        const Vector3d& dv_com_lvlh,
                                                        const TranslationalTruthParams& p) {
  const Vector3d f = x.segment<3>(I::kDvScale);
  const Vector3d eps = x.segment<3>(I::kDvMisalign);
  const Vector3d b = x.segment<3>(I::kDvBias);
  const ScaleMisalignJacobians<double> S = scale_misalign_jacobians(dv_com_lvlh, f, eps, b);
  const Vector3d dv_app = scale_misalign(dv_com_lvlh, f, eps, b);
  TranslationalBurnJacobians J;
  J.dv_app_x = MatrixXd::Zero(3, I::kSize);
  J.dv_app_x.block<3, 3>(0, I::kDvScale) = S.J_y_f;
  J.dv_app_x.block<3, 3>(0, I::kDvMisalign) = S.J_y_eps;
  J.dv_app_x.block<3, 3>(0, I::kDvBias) = S.J_y_b;
  J.dv_app_du = S.J_y_x;
  J.dv_app_w = S.J_y_b;               // w enters beside b
  Matrix3d R = Matrix3d::Identity();  // LVLH → frame of the chaser's velocity block
  J.D_x = MatrixXd::Zero(I::kSize, I::kSize);
  if (p.dynamics == TranslationalDynamics::kTwoBodyJ2) {
    const Vector3d r_o = x.segment<3>(I::kObjectR);
    const Vector3d v_o = x.segment<3>(I::kObjectV);
    R = core::dcm_lvlh_from_inertial(r_o, v_o).transpose();
    const LvlhAxesJacobians A = lvlh_axes_jacobians(r_o, v_o);
    J.D_x.block<3, 3>(I::kChaserV, I::kObjectR) = d_Tt_times(A.d_axis_dr, dv_app);
    J.D_x.block<3, 3>(I::kChaserV, I::kObjectV) = d_Tt_times(A.d_axis_dv, dv_app);
  }
  J.D_x.middleRows<3>(I::kChaserV) += R * J.dv_app_x;
  J.D_du = MatrixXd::Zero(I::kSize, 3);
  J.D_du.middleRows<3>(I::kChaserV) = R * J.dv_app_du;
  J.D_w = MatrixXd::Zero(I::kSize, 3);
  J.D_w.middleRows<3>(I::kChaserV) = R * J.dv_app_w;
  return J;
}

}  // namespace lincov_mc::truth
