// Partials of the CW targeting and of the Δv command (rendezvous_guidance.hpp); derivations in
// docs/models/flight.md ("LVLH partials", "ΔĜ_x̂").

#include "lincov_mc/flight/rendezvous_guidance.hpp"

#include <Eigen/LU>

namespace lincov_mc::flight {

namespace {
using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using I = NavIndex;

Matrix3d cross(const Vector3d& v) { return core::cross_matrix(v); }

/// ∂x̂, ∂ŷ, ∂ẑ (LVLH axes in inertial components) with respect to r_o and v_o.
struct AxisPartials {
  Matrix3d x_r, x_v, y_r, y_v, z_r;
};

AxisPartials axis_partials(const Vector3d& r, const Vector3d& v) {
  const double rn = r.norm();
  const Vector3d z = r / rn;
  const Vector3d h = r.cross(v);
  const Vector3d y = h / h.norm();
  const Matrix3d Py = (Matrix3d::Identity() - y * y.transpose()) / h.norm();
  AxisPartials a;
  a.z_r = (Matrix3d::Identity() - z * z.transpose()) / rn;  // ∂ẑ/∂v = 0
  a.y_r = Py * (-cross(v));                                 // ∂h/∂r = −[v×]
  a.y_v = Py * cross(r);                                    // ∂h/∂v = [r×]
  a.x_r = -cross(z) * a.y_r + cross(y) * a.z_r;             // x = y × z
  a.x_v = -cross(z) * a.y_v;
  return a;
}

/// ∂(T_lvlh_i a)/∂r_o and ∂/∂v_o for a fixed inertial vector a: rows aᵀ∂x, aᵀ∂y, aᵀ∂z.
void dcm_times_partials(const AxisPartials& p, const Vector3d& a, Matrix3d& d_r, Matrix3d& d_v) {
  d_r.row(0) = a.transpose() * p.x_r;
  d_r.row(1) = a.transpose() * p.y_r;
  d_r.row(2) = a.transpose() * p.z_r;
  d_v.row(0) = a.transpose() * p.x_v;
  d_v.row(1) = a.transpose() * p.y_v;
  d_v.row(2).setZero();
}
}  // namespace

Eigen::Matrix<double, 6, 12> relative_state_lvlh_jacobian(const Vector3d& r_o, const Vector3d& v_o,
                                                          const Vector3d& r_c,
                                                          const Vector3d& v_c) {
  const Matrix3d T = core::dcm_lvlh_from_inertial(r_o, v_o);
  const Vector3d w = core::orbit_rate_inertial(r_o, v_o);
  const AxisPartials ap = axis_partials(r_o, v_o);
  const double r2 = r_o.squaredNorm();
  const Vector3d rho = r_c - r_o;
  const Vector3d u = v_c - v_o - w.cross(rho);
  // ω = (r × v)/r²: ∂ω/∂r = −[v×]/r² − 2(r × v)rᵀ/r⁴, ∂ω/∂v = [r×]/r².
  const Matrix3d w_r = -cross(v_o) / r2 - 2.0 * r_o.cross(v_o) * r_o.transpose() / (r2 * r2);
  const Matrix3d w_v = cross(r_o) / r2;
  Matrix3d dTrho_r, dTrho_v, dTu_r, dTu_v;
  dcm_times_partials(ap, rho, dTrho_r, dTrho_v);
  dcm_times_partials(ap, u, dTu_r, dTu_v);
  Eigen::Matrix<double, 6, 12> J = Eigen::Matrix<double, 6, 12>::Zero();
  // R = T ρ, ρ = r_c − r_o
  J.block<3, 3>(0, 0) = dTrho_r - T;
  J.block<3, 3>(0, 3) = dTrho_v;
  J.block<3, 3>(0, 6) = T;
  // V = T u, u = v_c − v_o − ω × ρ; ∂u = ∂Δv + [ρ×]∂ω − [ω×]∂ρ
  J.block<3, 3>(3, 0) = dTu_r + T * (cross(rho) * w_r + cross(w));
  J.block<3, 3>(3, 3) = dTu_v + T * (-Matrix3d::Identity() + cross(rho) * w_v);
  J.block<3, 3>(3, 6) = -T * cross(w);
  J.block<3, 3>(3, 9) = T;
  return J;
}

Eigen::Matrix<double, 3, 6> lvlh_to_inertial_jacobian(const Vector3d& r_o, const Vector3d& v_o,
                                                      const Vector3d& w_lvlh) {
  const AxisPartials ap = axis_partials(r_o, v_o);
  Eigen::Matrix<double, 3, 6> J;
  // T_lvlh_iᵀ w = w_x x̂ + w_y ŷ + w_z ẑ
  J.leftCols<3>() = w_lvlh(0) * ap.x_r + w_lvlh(1) * ap.y_r + w_lvlh(2) * ap.z_r;
  J.rightCols<3>() = w_lvlh(0) * ap.x_v + w_lvlh(1) * ap.y_v;
  return J;
}

MatrixXd dv_command_jacobian_fixed_request(const VectorXd& xh, const Vector3d& dv_req_i) {
  const Matrix3d T_c = core::quat_to_dcm(Eigen::Vector4d(xh.segment<4>(I::kCq)));
  const Vector3d f = xh.segment<3>(I::kDvF);
  const Vector3d eps = xh.segment<3>(I::kDvEps);
  const Matrix3d dT = core::delta_dcm(Vector3d(-eps));
  const Vector3d s = T_c * dv_req_i;
  const Vector3d m = s - f.cwiseProduct(s);
  MatrixXd J = MatrixXd::Zero(3, I::kErrorSize);
  J.block<3, 3>(0, I::eCth) = dT * (Matrix3d::Identity() - Matrix3d(f.asDiagonal())) * cross(s);
  J.block<3, 3>(0, I::eDvF) = -dT * Matrix3d(s.asDiagonal());
  // ∂[δT(−ε) m]/∂ε = −δT(−ε)[m×]J(−ε)
  J.block<3, 3>(0, I::eDvEps) = -dT * cross(m) * core::delta_dcm_right_jacobian(Vector3d(-eps));
  J.block<3, 3>(0, I::eDvB) = -Matrix3d::Identity();
  return J;
}

Matrix3d dv_command_request_jacobian(const VectorXd& xh) {
  // Δv_com = δT(−ε)[I − Diag f] T_c Δv_req^i − b
  const Matrix3d T_c = core::quat_to_dcm(Eigen::Vector4d(xh.segment<4>(I::kCq)));
  return core::delta_dcm(Vector3d(-xh.segment<3>(I::kDvEps))) *
         (Matrix3d::Identity() - Matrix3d(Vector3d(xh.segment<3>(I::kDvF)).asDiagonal())) * T_c;
}

MatrixXd cw_dv_command_jacobian(const VectorXd& xh, double t_s, const CwTargeting& g) {
  const Vector3d r_o = xh.segment<3>(I::kOr);
  const Vector3d v_o = xh.segment<3>(I::kOv);
  const Matrix3d T_lvlh_i = core::dcm_lvlh_from_inertial(r_o, v_o);
  const Vector3d dv_req = cw_required_dv_lvlh<double>(xh, t_s, g);
  const Vector3d dv_req_i = T_lvlh_i.transpose() * dv_req;
  // ∂Δv_req/∂(R, V) = [−Φrv⁻¹Φrr, −I]
  const core::CwBlocks<double> b = core::cw_blocks(g.mean_motion, g.t_arrival_s - t_s);
  Eigen::Matrix<double, 3, 6> dreq_dRV;
  dreq_dRV.leftCols<3>() = -Eigen::PartialPivLU<Matrix3d>(b.rv).solve(b.rr);
  dreq_dRV.rightCols<3>() = -Matrix3d::Identity();
  const Eigen::Matrix<double, 3, 12> dreq_dx =
      dreq_dRV *
      relative_state_lvlh_jacobian(r_o, v_o, xh.segment<3>(I::kCr), xh.segment<3>(I::kCv));
  Eigen::Matrix<double, 3, 12> dreqi_dx = T_lvlh_i.transpose() * dreq_dx;
  dreqi_dx.leftCols<6>() += lvlh_to_inertial_jacobian(r_o, v_o, dv_req);
  MatrixXd J = dv_command_jacobian_fixed_request(xh, dv_req_i);
  const Eigen::Matrix<double, 3, 12> Jx = dv_command_request_jacobian(xh) * dreqi_dx;
  J.block<3, 6>(0, I::eOr) += Jx.leftCols<6>();   // object r, v
  J.block<3, 6>(0, I::eCr) += Jx.rightCols<6>();  // chaser r, v
  return J;
}

}  // namespace lincov_mc::flight
