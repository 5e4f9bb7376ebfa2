#include "lincov_mc/truth/translational.hpp"

namespace lincov_mc::truth {

namespace {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using I = TranslationalTruthIndex;

using core::dcm_times_jacobian;
using core::dcm_transpose_times_jacobian;
using core::lvlh_axes_jacobians;
using core::LvlhAxesJacobians;

}  // namespace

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
  J.leftCols<12>() =
      core::relative_state_lvlh_jacobian(x.segment<3>(I::kObjectR), x.segment<3>(I::kObjectV),
                                         x.segment<3>(I::kChaserR), x.segment<3>(I::kChaserV));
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
    J.D_x.block<3, 3>(I::kChaserV, I::kObjectR) = dcm_transpose_times_jacobian(A.d_axis_dr, dv_app);
    J.D_x.block<3, 3>(I::kChaserV, I::kObjectV) = dcm_transpose_times_jacobian(A.d_axis_dv, dv_app);
  }
  J.D_x.middleRows<3>(I::kChaserV) += R * J.dv_app_x;
  J.D_du = MatrixXd::Zero(I::kSize, 3);
  J.D_du.middleRows<3>(I::kChaserV) = R * J.dv_app_du;
  J.D_w = MatrixXd::Zero(I::kSize, 3);
  J.D_w.middleRows<3>(I::kChaserV) = R * J.dv_app_w;
  return J;
}

}  // namespace lincov_mc::truth
