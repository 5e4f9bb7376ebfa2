#include "lincov_mc/flight/translational_nav.hpp"

#include <Eigen/LU>

namespace lincov_mc::flight {

namespace {
using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using I = TranslationalNavIndex;

double markov_a(double tau) { return std::isinf(tau) ? 0.0 : -1.0 / tau; }
double markov_phi(double tau, double dt) { return std::isinf(tau) ? 1.0 : std::exp(-dt / tau); }
double markov_qd(double tau, double dt, double sigma) {
  return std::isinf(tau) ? 0.0 : -sigma * sigma * std::expm1(-2.0 * dt / tau);
}
}  // namespace

MatrixXd nav_rate_jacobian(const TranslationalNavParams& p) {
  MatrixXd F = MatrixXd::Zero(I::kSize, I::kSize);
  F.topLeftCorner<6, 6>() = core::cw_dynamics_matrix(p.mean_motion);
  F(I::kRangeBias, I::kRangeBias) = markov_a(p.tau_range_bias_s);
  F(I::kAngleBias, I::kAngleBias) = markov_a(p.tau_angle_bias_s);
  F(I::kAngleBias + 1, I::kAngleBias + 1) = markov_a(p.tau_angle_bias_s);
  return F;
}

MatrixXd nav_transition(const TranslationalNavParams& p, double dt_s) {
  MatrixXd Phi = MatrixXd::Zero(I::kSize, I::kSize);
  Phi.topLeftCorner<6, 6>() = core::cw_stm(p.mean_motion, dt_s);
  Phi(I::kRangeBias, I::kRangeBias) = markov_phi(p.tau_range_bias_s, dt_s);
  Phi(I::kAngleBias, I::kAngleBias) = markov_phi(p.tau_angle_bias_s, dt_s);
  Phi(I::kAngleBias + 1, I::kAngleBias + 1) = markov_phi(p.tau_angle_bias_s, dt_s);
  return Phi;
}

MatrixXd nav_process_noise(const TranslationalNavParams& p, double dt_s, double accel_psd_m2_per_s3,
                           double sigma_range_bias_m, double sigma_angle_bias) {
  MatrixXd Q = MatrixXd::Zero(I::kSize, I::kSize);
  Q.topLeftCorner<6, 6>() =
      core::cw_process_noise(p.mean_motion, dt_s, Vector3d::Constant(accel_psd_m2_per_s3));
  Q(I::kRangeBias, I::kRangeBias) = markov_qd(p.tau_range_bias_s, dt_s, sigma_range_bias_m);
  const double qa = markov_qd(p.tau_angle_bias_s, dt_s, sigma_angle_bias);
  Q(I::kAngleBias, I::kAngleBias) = qa;
  Q(I::kAngleBias + 1, I::kAngleBias + 1) = qa;
  return Q;
}

MatrixXd nav_measurement_jacobian(const Eigen::VectorXd& xh, const Matrix3d& T_cam_lvlh) {
  const Vector3d rho = xh.segment<3>(I::kRelR);
  const Vector3d los = -(T_cam_lvlh * rho);
  Eigen::Matrix<double, 2, 3> J_fp;  // ∂(l_x/l_z, l_y/l_z)/∂l
  J_fp << 1.0 / los(2), 0.0, -los(0) / (los(2) * los(2)), 0.0, 1.0 / los(2),
      -los(1) / (los(2) * los(2));
  MatrixXd H = MatrixXd::Zero(3, I::kSize);
  H.block<1, 3>(0, I::kRelR) = rho.transpose() / rho.norm();
  H.block<2, 3>(1, I::kRelR) = -J_fp * T_cam_lvlh;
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

MatrixXd guidance_dv_jacobian(double t_s, const TranslationalGuidance& g,
                              const TranslationalNavParams& p) {
  MatrixXd J = MatrixXd::Zero(3, I::kSize);
  J.block<3, 3>(0, I::kRelV) = -Matrix3d::Identity();
  if (g.kind != TranslationalManeuverKind::kNullVelocity) {
    const core::CwBlocks<double> b = core::cw_blocks(p.mean_motion, g.t_arrival_s - t_s);
    J.block<3, 3>(0, I::kRelR) = -Eigen::PartialPivLU<Matrix3d>(b.rv).solve(b.rr);
  }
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
