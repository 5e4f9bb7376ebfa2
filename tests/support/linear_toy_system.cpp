#include "linear_toy_system.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "lincov_mc/core/kalman.hpp"

namespace lincov_mc::testing {

namespace {

/// Exact discrete process noise of the double integrator driven by white acceleration of PSD q
/// over dt: q·[[dt³/3, dt²/2], [dt²/2, dt]].
Eigen::Matrix2d double_integrator_qd(double q, double dt) {
  Eigen::Matrix2d Q;
  Q << dt * dt * dt / 3.0, dt * dt / 2.0, dt * dt / 2.0, dt;
  return q * Q;
}

}  // namespace

LinearToySystem::LinearToySystem(const LinearToyOptions& options) : options_(options) {
  truth_.add_vector("p", 1).add_vector("v", 1).add_vector("b", 1);
  nav_.add_vector("p", 1).add_vector("v", 1);
  report_.add_vector("p", 1).add_vector("v", 1);

  timeline_.duration_s = options_.duration_s;
  timeline_.max_step_s = options_.max_step_s;
  timeline_.sensor_names = {"position_sensor"};
  timeline_.maneuver_names = {"burn"};
  timeline_.key_time_names = {"burn-", "burn+", "end"};
  for (double t = options_.measurement_interval_s; t <= options_.duration_s + 1e-9;
       t += options_.measurement_interval_s) {
    timeline_.events.push_back({t, core::EventKind::kMeasurement, 0, core::kOrderMeasurement});
  }
  timeline_.events.push_back(
      {options_.maneuver_t_s, core::EventKind::kManeuver, 0, core::kOrderManeuver});
  timeline_.events.push_back(
      {options_.maneuver_t_s, core::EventKind::kKeyTime, 0, core::kOrderKeyBefore});
  timeline_.events.push_back(
      {options_.maneuver_t_s, core::EventKind::kKeyTime, 1, core::kOrderKeyAfter});
  timeline_.events.push_back(
      {options_.duration_s, core::EventKind::kKeyTime, 2, core::kOrderKeyAfter});
  core::sort_events(timeline_.events);
  for (double t = 10.0; t <= options_.duration_s + 1e-9; t += 10.0) {
    timeline_.output_grid_s.push_back(t);
  }
}

std::vector<std::string> LinearToySystem::noise_streams() const {
  return {"process", "position_sensor", "burn"};
}

core::ClosedLoopState LinearToySystem::reference_initial_state() const {
  core::ClosedLoopState s;
  s.t_s = 0.0;
  s.x = Eigen::Vector3d(options_.p0_m, options_.v0_m_per_s, 0.0);
  s.x_hat = map_to_nav(s.x);
  s.P_hat = initial_knowledge_covariance();
  s.discrete = Eigen::VectorXd::Zero(3);  // counter_names()
  return s;
}

Eigen::MatrixXd LinearToySystem::initial_dispersion_covariance() const {
  return Eigen::Vector3d(options_.sigma_p0_m * options_.sigma_p0_m,
                         options_.sigma_v0_m_per_s * options_.sigma_v0_m_per_s,
                         options_.sigma_b_m * options_.sigma_b_m)
      .asDiagonal();
}

Eigen::MatrixXd LinearToySystem::initial_knowledge_covariance() const {
  return Eigen::Vector2d(options_.sigma_p0_m * options_.sigma_p0_m,
                         options_.sigma_v0_m_per_s * options_.sigma_v0_m_per_s)
      .asDiagonal();
}

void LinearToySystem::propagate(core::ClosedLoopState& s, double t_end_s,
                                core::RandomDraws* draws) const {
  const double dt = t_end_s - s.t_s;
  // Truth: exact discrete solution of the double integrator and the Markov bias.
  Eigen::Matrix2d phi;
  phi << 1.0, dt, 0.0, 1.0;
  const double phi_b = std::exp(-dt / options_.tau_b_s);
  Eigen::Vector2d pv = phi * s.x.head<2>();
  double b = phi_b * s.x(2);
  if (draws != nullptr) {
    const Eigen::VectorXd n = draws->normal(kStreamProcess, 3);
    const Eigen::Matrix2d L = double_integrator_qd(options_.q_a, dt).llt().matrixL();
    pv += L * n.head<2>();
    b += options_.sigma_b_m * std::sqrt(1.0 - phi_b * phi_b) * n(2);
  }
  s.x << pv, b;
  // Flight software: same double integrator, its own noise model.
  s.x_hat = phi * s.x_hat;
  s.P_hat = (phi * s.P_hat * phi.transpose() + double_integrator_qd(options_.q_a_hat, dt)).eval();
  core::symmetrize(s.P_hat);
}

void LinearToySystem::measure_and_update(core::ClosedLoopState& s, int /*sensor*/,
                                         core::RandomDraws* draws) const {
  double z = s.x(0) + s.x(2);
  if (draws != nullptr) z += std::sqrt(options_.R_m2) * draws->normal(kStreamSensor, 1)(0);
  Eigen::MatrixXd H(1, 2);
  H << 1.0, 0.0;
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, options_.R_hat_m2);
  Eigen::MatrixXd K;
  if (!core::kalman_gain(s.P_hat, H, R, K)) return;
  const double residual = z - s.x_hat(0);
  const double predicted_variance = (H * s.P_hat * H.transpose())(0, 0) + R(0, 0);
  if (s.discrete.size() > 0 && residual * residual > 9.0 * predicted_variance) s.discrete(0) += 1.0;
  if (s.discrete.size() > 2) {
    s.discrete(1) += residual * residual / predicted_variance;  // NIS, m = 1
    s.discrete(2) += 1.0;
  }
  s.x_hat += K * residual;
  s.P_hat = core::joseph_update(s.P_hat, K, H, R);
}

core::ManeuverResult LinearToySystem::maneuver(core::ClosedLoopState& s, int /*maneuver*/,
                                               core::RandomDraws* draws) const {
  const double dv_com = -(s.x_hat(1) + s.x_hat(0) / options_.t_go_s);
  double dv_app = dv_com;
  if (draws != nullptr) dv_app += options_.sigma_dv_m_per_s * draws->normal(kStreamManeuver, 1)(0);
  s.x(1) += dv_app;
  s.x_hat(1) += dv_com;
  core::ManeuverResult result;
  result.dv_commanded = Eigen::VectorXd::Constant(1, dv_com);
  result.dv_applied = Eigen::VectorXd::Constant(1, dv_app);
  return result;
}

Eigen::VectorXd LinearToySystem::map_to_nav(const Eigen::VectorXd& x) const { return x.head<2>(); }
Eigen::VectorXd LinearToySystem::report_truth(const Eigen::VectorXd& x) const {
  return x.head<2>();
}
Eigen::VectorXd LinearToySystem::report_nav(const Eigen::VectorXd& x_hat) const { return x_hat; }

core::ContinuousJacobians LinearToySystem::continuous_jacobians(
    const core::ClosedLoopState& /*ref*/, core::JacobianSource /*source*/) const {
  core::ContinuousJacobians J;
  J.F_x = Eigen::MatrixXd::Zero(3, 3);
  J.F_x(0, 1) = 1.0;
  J.F_x(2, 2) = -1.0 / options_.tau_b_s;
  J.F_u = Eigen::MatrixXd::Zero(3, 0);
  J.G_hat_xhat = Eigen::MatrixXd::Zero(0, 2);
  J.F_hat_xhat = Eigen::MatrixXd::Zero(2, 2);
  J.F_hat_xhat(0, 1) = 1.0;
  J.F_hat_u = Eigen::MatrixXd::Zero(2, 0);
  J.F_hat_y = Eigen::MatrixXd::Zero(2, 0);
  J.C_x = Eigen::MatrixXd::Zero(0, 3);
  J.S_w = Eigen::Vector3d(0.0, options_.q_a,
                          2.0 * options_.sigma_b_m * options_.sigma_b_m / options_.tau_b_s)
              .asDiagonal();
  J.S_eta = Eigen::MatrixXd::Zero(0, 0);
  J.C_hat_xhat = Eigen::MatrixXd::Zero(0, 2);
  J.S_hat_w = Eigen::Vector2d(0.0, options_.q_a_hat).asDiagonal();
  J.S_hat_eta = Eigen::MatrixXd::Zero(0, 0);
  return J;
}

core::MeasurementJacobians LinearToySystem::measurement_jacobians(
    const core::ClosedLoopState& ref, int /*sensor*/, core::JacobianSource /*source*/) const {
  core::MeasurementJacobians J;
  J.H_x = Eigen::RowVector3d(1.0, 0.0, 1.0);
  J.H_hat_xhat = Eigen::RowVector2d(1.0, 0.0);
  J.R_nu = Eigen::MatrixXd::Constant(1, 1, options_.R_m2);
  J.R_hat_nu = Eigen::MatrixXd::Constant(1, 1, options_.R_hat_m2);
  if (!core::kalman_gain(ref.P_hat, J.H_hat_xhat, J.R_hat_nu, J.K_hat)) {
    J.K_hat = Eigen::MatrixXd::Zero(2, 1);
  }
  return J;
}

core::ManeuverJacobians LinearToySystem::maneuver_jacobians(const core::ClosedLoopState& /*ref*/,
                                                            int /*maneuver*/,
                                                            core::JacobianSource /*source*/) const {
  core::ManeuverJacobians J;
  J.D_x = Eigen::MatrixXd::Zero(3, 3);
  J.D_du = Eigen::Vector3d(0.0, 1.0, 0.0);
  J.DeltaG_hat_xhat = Eigen::RowVector2d(-1.0 / options_.t_go_s, -1.0);
  J.D_hat_xhat = Eigen::MatrixXd::Zero(2, 2);
  J.D_hat_du = Eigen::Vector2d(0.0, 1.0);
  J.D_hat_dy = Eigen::MatrixXd::Zero(2, 0);
  J.DeltaC_x = Eigen::MatrixXd::Zero(0, 3);
  J.S_dw =
      Eigen::Vector3d(0.0, options_.sigma_dv_m_per_s * options_.sigma_dv_m_per_s, 0.0).asDiagonal();
  J.S_deta = Eigen::MatrixXd::Zero(0, 0);
  J.dv_com_xhat = J.DeltaG_hat_xhat;
  J.dv_app_x = Eigen::MatrixXd::Zero(1, 3);
  J.dv_app_xhat = J.DeltaG_hat_xhat;
  J.dv_app_noise =
      Eigen::MatrixXd::Constant(1, 1, options_.sigma_dv_m_per_s * options_.sigma_dv_m_per_s);
  return J;
}

Eigen::MatrixXd LinearToySystem::nav_map_jacobian(const core::ClosedLoopState& /*ref*/,
                                                  core::JacobianSource /*source*/) const {
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(2, 3);
  M(0, 0) = 1.0;
  M(1, 1) = 1.0;
  return M;
}

core::ReportJacobians LinearToySystem::report_jacobians(const core::ClosedLoopState& ref,
                                                        core::JacobianSource source) const {
  core::ReportJacobians J;
  J.R_x = nav_map_jacobian(ref, source);
  J.R_hat_xhat = Eigen::MatrixXd::Identity(2, 2);
  return J;
}

}  // namespace lincov_mc::testing
