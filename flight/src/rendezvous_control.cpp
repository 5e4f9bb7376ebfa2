// Partials of the attitude controller (rendezvous_control.hpp); derivations in
// docs/models/flight.md ("Ĝ_x̂").

#include "lincov_mc/flight/rendezvous_control.hpp"

#include <Eigen/LU>

namespace lincov_mc::flight {

namespace {
using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using I = NavIndex;
Matrix3d cross(const Vector3d& v) { return core::cross_matrix(v); }
}  // namespace

MatrixXd attitude_torque_jacobian(const VectorXd& xh, const Vector3d& omega_meas,
                                  const AttitudeControlParams& c) {
  const AttitudeCommand<double> cmd = attitude_command<double>(xh, c);
  MatrixXd dth = MatrixXd::Zero(3, I::kErrorSize);  // ∂Δθ_com/∂δx̂
  MatrixXd dw = MatrixXd::Zero(3, I::kErrorSize);   // ∂ω_com/∂δx̂
  if (cmd.pointing) {
    const Vector3d rho = Vector3d(xh.segment<3>(I::kOr)) - xh.segment<3>(I::kCr);
    const Vector3d rho_dot = Vector3d(xh.segment<3>(I::kOv)) - xh.segment<3>(I::kCv);
    const double r2 = rho.squaredNorm();
    const double rn = std::sqrt(r2);
    const Matrix3d T_c = core::quat_to_dcm(Eigen::Vector4d(xh.segment<4>(I::kCq)));
    const Vector3d los_c = T_c * rho / rn;
    const Matrix3d bx = cross(c.boresight_c.normalized());
    // l = T_c ρ/|ρ|: ∂l/∂ρ = T_c(I − ρ̂ρ̂ᵀ)/|ρ|, ∂l/∂θ_c = [l×]
    const Matrix3d dl_drho = T_c * (Matrix3d::Identity() - rho * rho.transpose() / r2) / rn;
    dth.block<3, 3>(0, I::eOr) = bx * dl_drho;
    dth.block<3, 3>(0, I::eCr) = -bx * dl_drho;
    dth.block<3, 3>(0, I::eCth) = bx * cross(los_c);
    // ω_com = T_c Ω, Ω = ρ × ρ̇/|ρ|²: ∂Ω/∂ρ = −[ρ̇×]/|ρ|² − 2Ωρᵀ/|ρ|², ∂Ω/∂ρ̇ = [ρ×]/|ρ|²
    const Vector3d Om = rho.cross(rho_dot) / r2;
    const Matrix3d dOm_drho = -cross(rho_dot) / r2 - 2.0 * Om * rho.transpose() / r2;
    const Matrix3d dOm_drhodot = cross(rho) / r2;
    dw.block<3, 3>(0, I::eOr) = T_c * dOm_drho;
    dw.block<3, 3>(0, I::eCr) = -T_c * dOm_drho;
    dw.block<3, 3>(0, I::eOv) = T_c * dOm_drhodot;
    dw.block<3, 3>(0, I::eCv) = -T_c * dOm_drhodot;
    dw.block<3, 3>(0, I::eCth) = cross(T_c * Om);
  } else {
    // φ = Log(q_com ⊗ q_c*), q_com = q_des ⊗ q_o: ∂φ/∂θ_c = −J(φ)⁻¹, ∂φ/∂θ_o = J(−φ)⁻¹ T_des
    const Vector3d phi = cmd.dtheta;
    const Matrix3d T_des = core::quat_to_dcm(c.q_des_o);
    dth.block<3, 3>(0, I::eCth) = -core::delta_dcm_right_jacobian(phi).inverse();
    dth.block<3, 3>(0, I::eOth) = core::delta_dcm_right_jacobian(Vector3d(-phi)).inverse() * T_des;
    dw.block<3, 3>(0, I::eOw) = T_des;
  }
  return c.k_theta * dth + c.k_omega * (gyro_rate_jacobian(xh, omega_meas) - dw);
}

Matrix3d attitude_torque_rate_jacobian(const VectorXd& xh, const AttitudeControlParams& c) {
  return c.k_omega * nav_rate_measurement_jacobian(xh).block<3, 3>(I::eCth, 0);
}

}  // namespace lincov_mc::flight
