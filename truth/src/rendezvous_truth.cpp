// The assembled 6-DOF truth model (rendezvous_truth.hpp): layout and the hand-written
// Jacobians. Derivations: docs/models/truth.md, "Assembled model".

#include "lincov_mc/truth/rendezvous_truth.hpp"

#include <Eigen/SparseCore>
#include <stdexcept>
#include <string>
#include <utility>

namespace lincov_mc::truth {

namespace {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

/// 3×3 block (row, col) of m.
Eigen::Block<MatrixXd, 3, 3> b3(MatrixXd& m, int row, int col) { return m.block<3, 3>(row, col); }

}  // namespace

RendezvousTruth::RendezvousTruth(RendezvousTruthOptions options) : options_(std::move(options)) {
  const RendezvousTruthOptions& m = options_;
  for (const char* v : {"object.", "chaser."}) {
    const std::string p(v);
    layout_.add_vector(p + "r", 3)
        .add_vector(p + "v", 3)
        .add_attitude(p + "q")
        .add_vector(p + "w", 3);
  }
  struct Group {
    std::string name;
    int size;
    MarkovStats stats;
  };
  std::vector<Group> groups = {
      {"gyro.f", 3, m.gyro_f},           {"gyro.eps", 3, m.gyro_eps},   {"gyro.b", 3, m.gyro_b},
      {"starcam.eps", 3, m.starcam_eps}, {"optrk.eps", 3, m.optrk_eps}, {"torque.f", 3, m.torque_f},
      {"torque.eps", 3, m.torque_eps},   {"torque.b", 3, m.torque_b},   {"dv.f", 3, m.dv_f},
      {"dv.eps", 3, m.dv_eps},           {"dv.b", 3, m.dv_b},           {"atm.b_hs", 1, m.atm_b_hs},
      {"atm.b_rho0", 1, m.atm_b_rho0}};
  for (const auto& [prefix, v] :
       {std::pair{"aero_o.", &m.object}, std::pair{"aero_c.", &m.chaser}}) {
    const std::string p(prefix);
    groups.push_back({p + "b_cd", 1, v->b_cd});
    groups.push_back({p + "b_area", 1, v->b_area});
    groups.push_back({p + "f_cp", 3, v->f_cp});
    groups.push_back({p + "eps_cp", 3, v->eps_cp});
    groups.push_back({p + "b_cp", 3, v->b_cp});
  }
  for (const RendezvousFeature& f : m.features) {
    groups.push_back({"feature." + f.name, 3, MarkovStats{m.feature_knowledge_sigma_m}});
  }
  int n_p = 0;
  for (const Group& g : groups) n_p += g.size;
  param_sigma_.resize(n_p);
  param_tau_.resize(n_p);
  int k = 0;
  for (const Group& g : groups) {
    layout_.add_vector(g.name, g.size);
    param_sigma_.segment(k, g.size).setConstant(g.stats.sigma);
    param_tau_.segment(k, g.size).setConstant(g.stats.tau_s);
    k += g.size;
  }
  auto fill = [&](RendezvousOffsets& o, bool error) {
    auto at = [&](const std::string& name) {
      const core::StateBlock& b = layout_.block(name);
      return error ? b.error_offset : b.offset;
    };
    o.r_o = at("object.r");
    o.v_o = at("object.v");
    o.q_o = at("object.q");
    o.w_o = at("object.w");
    o.r_c = at("chaser.r");
    o.v_c = at("chaser.v");
    o.q_c = at("chaser.q");
    o.w_c = at("chaser.w");
    o.gyro = at("gyro.f");
    o.starcam = at("starcam.eps");
    o.optrk = at("optrk.eps");
    o.torque = at("torque.f");
    o.dv = at("dv.f");
    o.atm = at("atm.b_hs");
    o.aero_o = at("aero_o.b_cd");
    o.aero_c = at("aero_c.b_cd");
    o.params = o.gyro;
    o.features = o.aero_c + AeroParams<double>::kSize;
  };
  fill(val_, false);
  fill(err_, true);
  noise_layout_.add_vector("object.accel", 3)
      .add_vector("object.torque", 3)
      .add_vector("chaser.accel", 3)
      .add_vector("chaser.torque", 3)
      .add_vector("p", n_p);
  noise_params_ = 12;
  inv_inertia_o_ = m.object.inertia_kg_m2.inverse();
  inv_inertia_c_ = m.chaser.inertia_kg_m2.inverse();
}

int RendezvousTruth::camera_targets() const {
  return options_.features.empty() ? 1 : static_cast<int>(options_.features.size());
}

RendezvousContinuousJacobians RendezvousTruth::continuous_jacobians(
    const VectorXd& x, const Vector3d& torque_com_c) const {
  const RendezvousOffsets& o = val_;
  const RendezvousOffsets& e = err_;
  const RendezvousTruthOptions& m = options_;
  const int n = layout_.error_size();
  const int n_w = noise_layout_.error_size();
  RendezvousContinuousJacobians J;
  J.F_x = MatrixXd::Zero(n, n);
  J.F_u = MatrixXd::Zero(n, 3);
  J.G_w = MatrixXd::Zero(n, n_w);
  J.S_noise = MatrixXd::Zero(n_w, n_w);
  const AtmosphereParams<double> p_atm = AtmosphereParams<double>::from_vector(x.segment<2>(o.atm));
  struct Body {
    int r, v, q, w, aero, er, ev, eq, ew, eaero, wa, wt;
    const RendezvousVehicle* vehicle;
    const Matrix3d* inv_inertia;
  };
  const Body bodies[2] = {{o.r_o, o.v_o, o.q_o, o.w_o, o.aero_o, e.r_o, e.v_o, e.q_o, e.w_o,
                           e.aero_o, 0, 3, &m.object, &inv_inertia_o_},
                          {o.r_c, o.v_c, o.q_c, o.w_c, o.aero_c, e.r_c, e.v_c, e.q_c, e.w_c,
                           e.aero_c, 6, 9, &m.chaser, &inv_inertia_c_}};
  for (int b = 0; b < 2; ++b) {
    const Body& B = bodies[b];
    const Vector3d r = x.segment<3>(B.r);
    const Vector3d v = x.segment<3>(B.v);
    const Eigen::Vector4d q = x.segment<4>(B.q);
    const Vector3d omega = x.segment<3>(B.w);
    const Matrix3d& I_inv = *B.inv_inertia;
    const double inv_m = 1.0 / B.vehicle->mass_kg;
    // ṙ = v (47, 51)
    b3(J.F_x, B.er, B.ev) = Matrix3d::Identity();
    // v̇ = g(r) + F_aero/m + w (48, 52; A8 second row, plus drag)
    b3(J.F_x, B.ev, B.er) = gravity_accel_jacobian_r(r, m.gravity);
    // δθ̇ = −[ω×] δθ + δω (49, 53; A8 third row)
    const AttitudeErrorRateJacobians<double> Ja = attitude_error_rate_jacobians(omega);
    b3(J.F_x, B.eq, B.eq) = Ja.J_thetadot_theta;
    b3(J.F_x, B.eq, B.ew) = Ja.J_thetadot_omega;
    // ω̇ = I⁻¹[T_aero + T_gg (+ T_wheel) + w − ω × Iω] (50, 54–55; A8 fourth row)
    const EulerRateJacobians<double> Je = euler_rate_jacobians(omega, B.vehicle->inertia_kg_m2);
    b3(J.F_x, B.ew, B.ew) = Je.J_omegadot_omega;
    if (m.aerodynamics) {
      const AeroParams<double> p_aero = AeroParams<double>::from_vector(x.segment<11>(B.aero));
      const DragForceJacobians<double> Jf =
          drag_force_jacobians(r, v, p_aero, p_atm, B.vehicle->aero, m.atmosphere);
      const AeroTorqueJacobians<double> Jt =
          aero_torque_jacobians(r, v, q, p_aero, p_atm, B.vehicle->aero, m.atmosphere);
      b3(J.F_x, B.ev, B.er) += inv_m * Jf.J_force_r;
      b3(J.F_x, B.ev, B.ev) += inv_m * Jf.J_force_v;
      J.F_x.block<3, 11>(B.ev, B.eaero) += inv_m * Jf.J_force_paero;
      J.F_x.block<3, 2>(B.ev, e.atm) += inv_m * Jf.J_force_patm;
      b3(J.F_x, B.ew, B.er) += I_inv * Jt.J_torque_r;
      b3(J.F_x, B.ew, B.ev) += I_inv * Jt.J_torque_v;
      b3(J.F_x, B.ew, B.eq) += I_inv * Jt.J_torque_theta;
      J.F_x.block<3, 11>(B.ew, B.eaero) += I_inv * Jt.J_torque_paero;
      J.F_x.block<3, 2>(B.ew, e.atm) += I_inv * Jt.J_torque_patm;
    }
    if (m.gravity_gradient_torque) {
      const GravityGradientTorqueJacobians<double> Jg =
          gravity_gradient_torque_jacobians(r, q, B.vehicle->inertia_kg_m2, m.gravity.mu);
      b3(J.F_x, B.ew, B.er) += I_inv * Jg.J_torque_r;
      b3(J.F_x, B.ew, B.eq) += I_inv * Jg.J_torque_theta;
    }
    if (b == 1) {  // wheel torque (70): T_com and p_torque
      const WheelTorqueJacobians<double> Jw = wheel_torque_jacobians(
          torque_com_c, ScaleMisalignBias<double>::from_vector(x.segment<9>(o.torque)));
      J.F_x.block<3, 9>(B.ew, e.torque) += I_inv * Jw.J_torque_p;
      J.F_u.block<3, 3>(B.ew, 0) = I_inv * Jw.J_torque_com;
    }
    // White noise: accelerations into v̇, torques into ω̇ through I⁻¹ (59, 63–64, 72).
    J.G_w.block<3, 3>(B.ev, B.wa) = Matrix3d::Identity();
    J.G_w.block<3, 3>(B.ew, B.wt) = I_inv;
    J.S_noise.block<3, 3>(B.wa, B.wa) = B.vehicle->accel_psd_m2_per_s3 * Matrix3d::Identity();
    J.S_noise.block<3, 3>(B.wt, B.wt) = B.vehicle->torque_psd_n2_m2_s;
  }
  J.S_noise.block<3, 3>(9, 9) += m.wheel_noise_psd_n2_m2_s * Matrix3d::Identity();
  // Markov parameters ṗ = −p/τ + w_p (56; A5), PSD 2σ²/τ (58, read as in markov.hpp).
  for (int i = 0; i < parameter_count(); ++i) {
    J.F_x(e.params + i, e.params + i) = markov_rate_jacobian(param_tau_(i));
    J.G_w(e.params + i, noise_params_ + i) = 1.0;
    J.S_noise(noise_params_ + i, noise_params_ + i) = markov_psd(param_tau_(i), param_sigma_(i));
  }
  // G_w is a selection with 3×3 I⁻¹ blocks: the product by its nonzeros (about 1 % of the dense
  // 81×66 products' cost, the bulk of this function's time before).
  const Eigen::SparseMatrix<double> G_w = J.G_w.sparseView();
  J.S_w = (G_w * J.S_noise) * G_w.transpose();
  return J;
}

MatrixXd RendezvousTruth::gyro_jacobian(const VectorXd& x) const {
  const GyroJacobians<double> Jg =
      gyro_rate_jacobians(Vector3d(x.segment<3>(val_.w_c)),
                          ScaleMisalignBias<double>::from_vector(x.segment<9>(val_.gyro)));
  MatrixXd C = MatrixXd::Zero(3, layout_.error_size());
  C.block<3, 3>(0, err_.w_c) = Jg.J_meas_omega;
  C.block<3, 9>(0, err_.gyro) = Jg.J_meas_p;
  return C;
}

Matrix3d RendezvousTruth::gyro_noise_psd() const {
  return options_.gyro_arw_psd_rad2_per_s * Matrix3d::Identity();
}

MatrixXd RendezvousTruth::star_camera_jacobian(const VectorXd& x) const {
  const StarCameraJacobians<double> Js =
      star_camera_jacobians(Eigen::Vector4d(x.segment<4>(val_.q_c)), options_.q_starcam_c,
                            Vector3d(x.segment<3>(val_.starcam)), Vector3d(Vector3d::Zero()));
  MatrixXd H = MatrixXd::Zero(3, layout_.error_size());
  H.block<3, 3>(0, err_.q_c) = Js.J_meas_theta;
  H.block<3, 3>(0, err_.starcam) = Js.J_meas_eps;
  return H;
}

Matrix3d RendezvousTruth::star_camera_noise_covariance() const {
  const double s = options_.starcam_noise_sigma_rad;
  return s * s * Matrix3d::Identity();
}

MatrixXd RendezvousTruth::optical_camera_jacobian(const VectorXd& x, int k) const {
  const OpticalCameraJacobians<double, 2> Jc = optical_camera_jacobians(
      Vector3d(x.segment<3>(val_.r_o)), Eigen::Vector4d(x.segment<4>(val_.q_o)),
      Vector3d(x.segment<3>(val_.r_c)), Eigen::Vector4d(x.segment<4>(val_.q_c)), featr(x, k),
      Vector3d(x.segment<3>(val_.optrk)), options_.camera);
  MatrixXd H = MatrixXd::Zero(2, layout_.error_size());
  H.block<2, 3>(0, err_.r_o) = Jc.J_meas_ro;
  H.block<2, 3>(0, err_.q_o) = Jc.J_meas_theta_o;
  H.block<2, 3>(0, err_.r_c) = Jc.J_meas_rc;
  H.block<2, 3>(0, err_.q_c) = Jc.J_meas_theta_c;
  H.block<2, 3>(0, err_.optrk) = Jc.J_meas_eps;
  if (!options_.features.empty()) H.block<2, 3>(0, err_.features + 3 * k) = Jc.J_meas_featr;
  return H;
}

Eigen::Matrix2d RendezvousTruth::optical_camera_noise_covariance() const {
  const double s = options_.camera_noise_sigma_rad;
  return s * s * Eigen::Matrix2d::Identity();
}

RendezvousImpulseJacobians RendezvousTruth::impulse_jacobians(const VectorXd& x,
                                                              const Vector3d& dv_com_c) const {
  const ImpulsiveDvJacobians<double> Jd = impulsive_dv_jacobians(
      dv_com_c, Eigen::Vector4d(x.segment<4>(val_.q_c)),
      ScaleMisalignBias<double>::from_vector(x.segment<9>(val_.dv)), Vector3d(Vector3d::Zero()));
  const int n = layout_.error_size();
  RendezvousImpulseJacobians J;
  J.D_x = MatrixXd::Zero(n, n);
  J.D_du = MatrixXd::Zero(n, 3);
  J.D_w = MatrixXd::Zero(n, 3);
  J.D_x.block<3, 3>(err_.v_c, err_.q_c) = Jd.J_dv_theta;  // A16
  J.D_x.block<3, 9>(err_.v_c, err_.dv) = Jd.J_dv_p;       // A17
  J.D_du.block<3, 3>(err_.v_c, 0) = Jd.J_dv_com;
  J.D_w.block<3, 3>(err_.v_c, 0) = Jd.J_dv_noise;
  const double s = options_.dv_noise_sigma_m_per_s;
  J.S_dw = s * s * Matrix3d::Identity();
  return J;
}

template VecX<double> RendezvousTruth::rate_tangent<double>(const VecX<double>&,
                                                            const Vec3<double>&,
                                                            const VecX<double>&) const;
template VecX<double> RendezvousTruth::rate<double>(const VecX<double>&, const Vec3<double>&,
                                                    const VecX<double>&) const;
template void RendezvousTruth::rate_tangent_into<double>(const VecX<double>&, const Vec3<double>&,
                                                         const VecX<double>&, VecX<double>&) const;
template void RendezvousTruth::rate_into<double>(const VecX<double>&, const Vec3<double>&,
                                                 const VecX<double>&, VecX<double>&,
                                                 VecX<double>&) const;
template Vec3<double> RendezvousTruth::gyro<double>(const VecX<double>&) const;
template Quat<double> RendezvousTruth::star_camera<double>(const VecX<double>&) const;
template Vec2<double> RendezvousTruth::optical_camera<double>(const VecX<double>&, int) const;
template VecX<double> RendezvousTruth::apply_impulse<double>(const VecX<double>&,
                                                             const Vec3<double>&,
                                                             const Vec3<double>&) const;

}  // namespace lincov_mc::truth
