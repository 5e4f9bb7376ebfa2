// Gains and partial of the proximity translation control (rendezvous_proximity.hpp); derivations
// in docs/models/flight.md ("Proximity translation control").

#include "lincov_mc/flight/rendezvous_proximity.hpp"

#include <cmath>

namespace lincov_mc::flight {

namespace {
using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using I = NavIndex;
Matrix3d cross(const Vector3d& v) { return core::cross_matrix(v); }
}  // namespace

ProximityGains proximity_pd_gains(double omega_n, double zeta, double dt) {
  // z₁z₂ = e^{2 Re(s) dt} = 1 + K_v and z₁ + z₂ = 2 + K_r dt + K_v (docs/models/flight.md)
  const double a = zeta * omega_n * dt;
  const double w = omega_n * std::sqrt(std::abs(1.0 - zeta * zeta)) * dt;
  const double sum = 2.0 * std::exp(-a) * (zeta < 1.0 ? std::cos(w) : std::cosh(w));
  const double prod = std::exp(-2.0 * a);
  ProximityGains g;
  g.k_v = prod - 1.0;
  g.k_r = (sum - 1.0 - prod) / dt;
  return g;
}

MatrixXd proximity_dv_command_jacobian(const VectorXd& xh, const ProximityTrajectoryPoint& d,
                                       const ProximityControlParams& c) {
  const Matrix3d T_o = core::quat_to_dcm(Eigen::Vector4d(xh.segment<4>(I::kOq)));
  const auto [q_com, w_com] = proximity_commanded_attitude<double>(xh, c);
  const Matrix3d T_com = core::quat_to_dcm(q_com);
  const Vector3d rho_o = c.r_dock_o + c.T_o_d * d.r_des_d;
  const Vector3d u_o = c.T_o_d * d.v_des_d + Vector3d(xh.segment<3>(I::kOw)).cross(rho_o);
  // ∂r̂_des/∂δθ_o, ∂v̂_des/∂δθ_o, ∂v̂_des/∂ω̂_o (fact 2: ∂(T_oᵀa)/∂δθ_o = −T_oᵀ[a×])
  Matrix3d dr_dth = -T_o.transpose() * cross(rho_o);
  Matrix3d dv_dth = -T_o.transpose() * cross(u_o);
  Matrix3d dv_dw = -T_o.transpose() * cross(rho_o);  // ω × ρ = −[ρ×]ω
  if (c.attitude_from_object) {
    // q_com = q_des ⊗ δq(δθ_o) ⊗ q̄_o = δq(T_des δθ_o) ⊗ q̄_com (fact 3); ω_com = T_des ω̂_o
    const Matrix3d T_des = core::quat_to_dcm(c.q_des_o);
    dr_dth += T_com.transpose() * cross(c.r_attach_c) * T_des;
    dv_dth += T_com.transpose() * cross(w_com.cross(c.r_attach_c)) * T_des;
    dv_dw += T_com.transpose() * cross(c.r_attach_c) * T_des;
  }
  MatrixXd dreq = MatrixXd::Zero(3, I::kErrorSize);  // ∂Δv̂_req^i/∂δx̂ (Eq. 113)
  dreq.block<3, 3>(0, I::eOr) = -c.k_r;
  dreq.block<3, 3>(0, I::eOv) = -c.k_v;
  dreq.block<3, 3>(0, I::eOth) = -c.k_r * dr_dth - c.k_v * dv_dth;
  dreq.block<3, 3>(0, I::eOw) = -c.k_v * dv_dw;
  dreq.block<3, 3>(0, I::eCr) = c.k_r;
  dreq.block<3, 3>(0, I::eCv) = c.k_v;
  // Eq. 116: the request through δT(−ε̂)[I − Diag f̂]T_c, plus the command's own columns
  const Vector3d dv_req_i = proximity_required_dv<double>(xh, d, c);
  return dv_command_request_jacobian(xh) * dreq + dv_command_jacobian_fixed_request(xh, dv_req_i);
}

}  // namespace lincov_mc::flight
