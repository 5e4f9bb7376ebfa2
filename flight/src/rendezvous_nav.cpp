// Hand-written partials and filter steps of the 6-DOF navigation (rendezvous_nav.hpp); the
// derivations are in docs/models/flight.md.

#include "lincov_mc/flight/rendezvous_nav.hpp"

#include <Eigen/Cholesky>
#include <utility>
#include <vector>

#include "lincov_mc/core/discretization.hpp"
#include "lincov_mc/core/kalman.hpp"

namespace lincov_mc::flight {

namespace {
using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using I = NavIndex;

Matrix3d cross(const Vector3d& v) { return core::cross_matrix(v); }
Matrix3d dcm(const VectorXd& xh, int offset) {
  return core::quat_to_dcm(Eigen::Vector4d(xh.segment<4>(offset)));
}

core::StateLayout make_layout() {
  core::StateLayout l;
  l.add_vector("object.r", 3).add_vector("object.v", 3).add_attitude("object.q");
  l.add_vector("object.w", 3).add_vector("chaser.r", 3).add_vector("chaser.v", 3);
  l.add_attitude("chaser.q").add_vector("gyro.f", 3).add_vector("gyro.eps", 3);
  l.add_vector("gyro.b", 3).add_vector("starcam.eps", 3).add_vector("optrk.eps", 3);
  l.add_vector("dv.f", 3).add_vector("dv.eps", 3).add_vector("dv.b", 3);
  return l;
}
}  // namespace

const core::StateLayout& rendezvous_nav_layout() {
  static const core::StateLayout layout = make_layout();
  return layout;
}

Matrix3d nav_gravity_jacobian(const Vector3d& r, const RendezvousNavParams& p) {
  return core::gravity_accel_jacobian_r(r, nav_gravity_model(p));
}

namespace {
/// nav_rate_jacobian() into F (its storage reused).
void nav_rate_jacobian_into(const VectorXd& xh, const Vector3d& omega_meas,
                            const RendezvousNavParams& p, MatrixXd& F) {
  F.setZero(I::kErrorSize, I::kErrorSize);
  const Vector3d r_o = xh.segment<3>(I::kOr);
  const Vector3d w_o = xh.segment<3>(I::kOw);
  const Matrix3d T_o = dcm(xh, I::kOq);
  const Matrix3d& J = p.inertia_o;
  const Matrix3d J_inv = J.inverse();
  // object translation (Eqs. 85–86, A8 rows 1–2)
  F.block<3, 3>(I::eOr, I::eOv) = Matrix3d::Identity();
  F.block<3, 3>(I::eOv, I::eOr) = nav_gravity_jacobian(r_o, p);
  // object attitude (Eq. 87, A8 row 3): δθ̇ = −[ω×]δθ + δω
  F.block<3, 3>(I::eOth, I::eOth) = -cross(w_o);
  F.block<3, 3>(I::eOth, I::eOw) = Matrix3d::Identity();
  // object rate (Eq. 88, A8 row 4), gravity-gradient torque g r_b × J r_b, g = 3μ/r⁵
  const double rn = r_o.norm();
  const double g = 3.0 * p.mu / std::pow(rn, 5);
  const Vector3d r_b = T_o * r_o;
  const Vector3d c = r_b.cross(J * r_b);
  const Matrix3d dc_drb = cross(r_b) * J - cross(J * r_b);
  const Matrix3d dT_dr = -(15.0 * p.mu / std::pow(rn, 7)) * c * r_o.transpose() + g * dc_drb * T_o;
  const Matrix3d dT_dth = g * dc_drb * cross(r_b);
  F.block<3, 3>(I::eOw, I::eOr) = J_inv * dT_dr;
  F.block<3, 3>(I::eOw, I::eOth) = J_inv * dT_dth;
  F.block<3, 3>(I::eOw, I::eOw) = J_inv * (cross(J * w_o) - cross(w_o) * J);
  // chaser (Eqs. 89–91, A9)
  F.block<3, 3>(I::eCr, I::eCv) = Matrix3d::Identity();
  F.block<3, 3>(I::eCv, I::eCr) = nav_gravity_jacobian(Vector3d(xh.segment<3>(I::kCr)), p);
  const Vector3d w_c = compensated_rate<double>(xh, omega_meas);
  F.block<3, 3>(I::eCth, I::eCth) = -cross(w_c);
  // parameters (Eq. 92, A5)
  for (int i = 0; i < I::kNumParams; ++i) {
    const double tau = p.tau_s[static_cast<std::size_t>(i)];
    F(I::eParams + i, I::eParams + i) = std::isinf(tau) ? 0.0 : -1.0 / tau;
  }
}

void gyro_rate_jacobian_into(const Vector3d& omega_meas, MatrixXd& C) {
  // Δω̂_comp = [ε×]ω̃ − Diag(f)ω̃ − b is linear in the parameters: [ε×]ω̃ = −[ω̃×]ε.
  C.setZero(3, I::kErrorSize);
  C.block<3, 3>(0, I::eGyroF) = -Matrix3d(omega_meas.asDiagonal());
  C.block<3, 3>(0, I::eGyroEps) = -cross(omega_meas);
  C.block<3, 3>(0, I::eGyroB) = -Matrix3d::Identity();
}

void nav_rate_rate_jacobian_into(MatrixXd& E) {
  E.setZero(I::kErrorSize, 3);
  E.block<3, 3>(I::eCth, 0) = Matrix3d::Identity();
}

void nav_rate_measurement_jacobian_into(const VectorXd& xh, MatrixXd& E) {
  E.setZero(I::kErrorSize, 3);
  const Vector3d f = xh.segment<3>(I::kGyroF);
  E.block<3, 3>(I::eCth, 0) =
      Matrix3d::Identity() + cross(xh.segment<3>(I::kGyroEps)) - Matrix3d(f.asDiagonal());
}

/// The matrices of one P̂ step, kept by a thread (propagate_nav_covariance_in_place()).
struct NavCovarianceBuffers {
  MatrixXd E, C, Fy, A, Q;
  core::StructuredStep step;
};

/// F̂_x̂ + F̂_ω̂ Ĉ_x̂ (nav_dynamics_matrix()) into b.A, with b.E and b.C as work space: A = F̂_x̂,
/// then A += F̂_ω̂ Ĉ_x̂ by Eigen's GEMM (the two steps Eigen takes for `F + E * C`).
void nav_dynamics_matrix_into(const VectorXd& xh, const Vector3d& omega_meas,
                              const RendezvousNavParams& p, NavCovarianceBuffers& b) {
  nav_rate_jacobian_into(xh, omega_meas, p, b.A);
  nav_rate_rate_jacobian_into(b.E);
  gyro_rate_jacobian_into(omega_meas, b.C);
  b.A.noalias() += b.E * b.C;
}

/// nav_process_noise_psd() into S, with Fy as work space.
void nav_process_noise_psd_into(const VectorXd& xh, const RendezvousNavParams& p, MatrixXd& Fy,
                                MatrixXd& S) {
  nav_rate_measurement_jacobian_into(xh, Fy);
  S.noalias() = p.psd_gyro_arw * Fy * Fy.transpose();
  S.block<3, 3>(I::eOv, I::eOv) += (p.psd_grav + p.psd_aero_o) * Matrix3d::Identity();
  S.block<3, 3>(I::eOw, I::eOw) += p.psd_torque_o * Matrix3d::Identity();
  S.block<3, 3>(I::eCv, I::eCv) += (p.psd_grav + p.psd_aero_c) * Matrix3d::Identity();
  for (int i = 0; i < I::kNumParams; ++i) {
    const double tau = p.tau_s[static_cast<std::size_t>(i)];
    const double s = p.sigma[static_cast<std::size_t>(i)];
    if (!std::isinf(tau)) S(I::eParams + i, I::eParams + i) += 2.0 * s * s / tau;
  }
}
}  // namespace

MatrixXd nav_rate_jacobian(const VectorXd& xh, const Vector3d& omega_meas,
                           const RendezvousNavParams& p) {
  MatrixXd F;
  nav_rate_jacobian_into(xh, omega_meas, p, F);
  return F;
}

MatrixXd gyro_rate_jacobian(const VectorXd& /*xh*/, const Vector3d& omega_meas) {
  MatrixXd C;
  gyro_rate_jacobian_into(omega_meas, C);
  return C;
}

MatrixXd nav_rate_rate_jacobian() {
  MatrixXd E;
  nav_rate_rate_jacobian_into(E);
  return E;
}

MatrixXd nav_rate_measurement_jacobian(const VectorXd& xh) {
  MatrixXd E;
  nav_rate_measurement_jacobian_into(xh, E);
  return E;
}

MatrixXd nav_dynamics_matrix(const VectorXd& xh, const Vector3d& omega_meas,
                             const RendezvousNavParams& p) {
  NavCovarianceBuffers b;
  nav_dynamics_matrix_into(xh, omega_meas, p, b);
  return std::move(b.A);
}

MatrixXd nav_process_noise_psd(const VectorXd& xh, const RendezvousNavParams& p) {
  MatrixXd Fy, S;
  nav_process_noise_psd_into(xh, p, Fy, S);
  return S;
}

void propagate_nav_state_into(const VectorXd& xh, const Vector3d& omega_meas, double dt,
                              const RendezvousNavParams& p, NavStepBuffers& b, VectorXd& y) {
  // propagate_nav_state<double>() term for term, into buffers.
  nav_value_rate_into<double>(xh, omega_meas, p, b.k, b.k1);
  b.x = xh + (0.5 * dt) * b.k1;
  nav_value_rate_into<double>(b.x, omega_meas, p, b.k, b.k2);
  b.x = xh + (0.5 * dt) * b.k2;
  nav_value_rate_into<double>(b.x, omega_meas, p, b.k, b.k3);
  b.x = xh + dt * b.k3;
  nav_value_rate_into<double>(b.x, omega_meas, p, b.k, b.k4);
  y = xh + (dt / 6.0) * (b.k1 + 2.0 * b.k2 + 2.0 * b.k3 + b.k4);
  for (const int qv : {I::kOq, I::kCq}) {
    y.segment<4>(qv) = core::quat_normalized(core::Quat<double>(y.segment<4>(qv)));
  }
}

void propagate_nav_covariance_in_place(MatrixXd& P, const VectorXd& xh_lin,
                                       const Vector3d& omega_meas, double dt,
                                       const RendezvousNavParams& p) {
  thread_local NavCovarianceBuffers b;  // reused: no allocation once sized
  nav_dynamics_matrix_into(xh_lin, omega_meas, p, b);
  nav_process_noise_psd_into(xh_lin, p, b.Fy, b.Q);
  // Van Loan's Φ and Q_d exactly for the step, by groups of coupled states (sparse Taylor series;
  // states nothing couples in closed form: the random constants that do not enter the
  // propagation have Φ = 1, Q_d = 0 exactly), and Φ P̂ Φᵀ + Q_d by Φ's nonzeros
  // (core/discretization.hpp, the step LinCov takes; docs/lincov.md "Cost").
  core::discretize_structured(b.A, b.Q, dt, b.step);
  core::propagate_structured(b.step, P);
}

MatrixXd propagate_nav_covariance(const MatrixXd& P, const VectorXd& xh_lin,
                                  const Vector3d& omega_meas, double dt,
                                  const RendezvousNavParams& p) {
  MatrixXd out = P;
  propagate_nav_covariance_in_place(out, xh_lin, omega_meas, dt, p);
  return out;
}

MatrixXd star_camera_jacobian(const VectorXd& xh, const RendezvousNavParams& p) {
  const Vector3d eps = xh.segment<3>(I::kScEps);
  MatrixXd H = MatrixXd::Zero(3, I::kErrorSize);
  H.block<3, 3>(0, I::eCth) = core::delta_dcm(eps) * core::quat_to_dcm(p.q_sc_c);
  H.block<3, 3>(0, I::eScEps) = core::delta_dcm_right_jacobian(Vector3d(-eps));
  return H;
}

Vector3d star_camera_residual(const VectorXd& xh, const Eigen::Vector4d& q_meas,
                              const RendezvousNavParams& p) {
  const Eigen::Vector4d q_hat = star_camera_prediction<double>(xh, p);
  return core::quat_to_rotvec(core::quat_multiply(q_meas, core::quat_conjugate(q_hat)));
}

MatrixXd optical_jacobian(const VectorXd& xh, const Vector3d& r_featr_o,
                          const RendezvousNavParams& p) {
  const Matrix3d T_c = dcm(xh, I::kCq);
  const Matrix3d T_o = dcm(xh, I::kOq);
  const Vector3d eps = xh.segment<3>(I::kOptEps);
  const Matrix3d dT = core::delta_dcm(eps);
  const Matrix3d M = dT * p.T_optrk_c;
  const Vector3d w =
      T_c * (Vector3d(xh.segment<3>(I::kOr)) + T_o.transpose() * r_featr_o - xh.segment<3>(I::kCr));
  const Vector3d s = p.T_optrk_c * (w - p.r_optrk_c);
  const Vector3d l = dT * s;
  Eigen::Matrix<double, 3, I::kErrorSize> Jl = Eigen::Matrix<double, 3, I::kErrorSize>::Zero();
  Jl.block<3, 3>(0, I::eOr) = M * T_c;                                                  // A13 col 1
  Jl.block<3, 3>(0, I::eOth) = -M * T_c * T_o.transpose() * cross(r_featr_o);           // A13 col 3
  Jl.block<3, 3>(0, I::eCr) = -M * T_c;                                                 // A13 col 5
  Jl.block<3, 3>(0, I::eCth) = M * cross(w);                                            // A13 col 7
  Jl.block<3, 3>(0, I::eOptEps) = dT * cross(s) * core::delta_dcm_right_jacobian(eps);  // A13 [l×]
  Eigen::Matrix<double, 2, 3> dz_dl;                                                    // A12
  dz_dl << 1.0 / l(2), 0.0, -l(0) / (l(2) * l(2)), 0.0, 1.0 / l(2), -l(1) / (l(2) * l(2));
  return dz_dl * Jl;
}

MatrixXd dv_correction_jacobian(const VectorXd& xh, const Vector3d& dv_com_c) {
  const Matrix3d T_ci = dcm(xh, I::kCq).transpose();
  const Vector3d f = xh.segment<3>(I::kDvF);
  const Vector3d eps = xh.segment<3>(I::kDvEps);
  const Matrix3d dT = core::delta_dcm(eps);
  const Vector3d u = dv_com_c + f.cwiseProduct(dv_com_c) + xh.segment<3>(I::kDvB);
  const Vector3d dv_c = dT * u;
  MatrixXd D = MatrixXd::Zero(I::kErrorSize, I::kErrorSize);
  D.block<3, 3>(I::eCv, I::eCth) = -T_ci * cross(dv_c);                          // A16
  D.block<3, 3>(I::eCv, I::eDvF) = T_ci * dT * Matrix3d(dv_com_c.asDiagonal());  // A17
  D.block<3, 3>(I::eCv, I::eDvEps) = T_ci * dT * cross(u) * core::delta_dcm_right_jacobian(eps);
  D.block<3, 3>(I::eCv, I::eDvB) = T_ci * dT;
  return D;
}

void apply_dv_correction(VectorXd& xh, MatrixXd& P, const Vector3d& dv_com_c,
                         const VectorXd& xh_lin, const RendezvousNavParams& p) {
  const MatrixXd ID =
      MatrixXd::Identity(I::kErrorSize, I::kErrorSize) + dv_correction_jacobian(xh_lin, dv_com_c);
  xh = nav_dv_correction<double>(xh, dv_com_c);
  const Matrix3d R_ic =
      dcm(xh_lin, I::kCq).transpose() * core::delta_dcm(Vector3d(xh_lin.segment<3>(I::kDvEps)));
  MatrixXd out = (ID * P) * ID.transpose();
  out.block<3, 3>(I::eCv, I::eCv) +=
      R_ic * p.sigma_dv_quant.cwiseProduct(p.sigma_dv_quant).asDiagonal() * R_ic.transpose();
  core::symmetrize(out);
  P = out;
}

}  // namespace lincov_mc::flight
