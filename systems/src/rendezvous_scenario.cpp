// The 6-DOF rendezvous system from a validated scenario (rendezvous_scenario.hpp).

#include "lincov_mc/systems/rendezvous_scenario.hpp"

#include <stdexcept>
#include <string>

#include "lincov_mc/core/rotation.hpp"
#include "lincov_mc/systems/rendezvous_sections.hpp"

namespace lincov_mc::systems {

namespace {

RendezvousInitialSigma sigma_of(const InitialKnowledge& k, double chaser_rate_sigma) {
  RendezvousInitialSigma s;
  s.object_r_m = k.object_position_sigma_m;
  s.object_v_m_per_s = k.object_velocity_sigma_m_per_s;
  s.rel_r_m = k.relative_position_sigma_m;
  s.rel_v_m_per_s = k.relative_velocity_sigma_m_per_s;
  s.object_theta_rad = k.object_attitude_sigma_rad;
  s.object_w_rad_per_s = k.object_rate_sigma_rad_per_s;
  s.chaser_theta_rad = k.chaser_attitude_sigma_rad;
  s.chaser_w_rad_per_s = chaser_rate_sigma;
  return s;
}

truth::MarkovStats stats(double sigma, double tau_s) { return truth::MarkovStats{sigma, tau_s}; }

void set_aero_errors(truth::RendezvousVehicle& v, const Vehicle& s) {
  v.mass_kg = s.mass_kg;
  v.inertia_kg_m2 = s.inertia_kg_m2;
  v.aero.cd = s.drag_coefficient;
  v.aero.area = s.drag_area_m2;
  v.aero.r_cp_b = s.center_of_pressure_body_m;
  const double tau = s.aero.time_constant_s;
  v.b_cd = stats(s.aero.drag_coefficient_sigma, tau);
  v.b_area = stats(s.aero.drag_area_sigma, tau);
  v.f_cp = stats(s.aero.cp_scale_factor_sigma, tau);
  v.eps_cp = stats(s.aero.cp_direction_sigma_rad, tau);
  v.b_cp = stats(s.aero.cp_bias_sigma_m, tau);
}

}  // namespace

truth::RendezvousTruthOptions rendezvous_truth_options(const core::Scenario& s) {
  const RendezvousSection& r = rendezvous_section(s);

  truth::RendezvousTruthOptions o;
  o.gravity.mu = s.environment.mu_m3_per_s2;
  o.gravity.radius = s.environment.earth_radius_m;
  o.gravity.j2 = s.environment.j2;
  const core::Atmosphere& atm = s.environment.atmosphere.value();
  o.atmosphere.rho0 = atm.reference_density_kg_per_m3;
  o.atmosphere.h0 = atm.reference_altitude_m;
  o.atmosphere.scale_height = atm.scale_height_m;
  o.atmosphere.earth_radius = s.environment.earth_radius_m;
  o.atm_b_hs = stats(atm.scale_height_sigma, atm.time_constant_s);
  o.atm_b_rho0 = stats(atm.density_sigma, atm.time_constant_s);

  set_aero_errors(o.object, r.object);
  set_aero_errors(o.chaser, r.chaser);
  const Disturbances& d = r.errors.disturbances;
  o.object.accel_psd_m2_per_s3 =
      d.vehicle_accel_psd_m2_per_s3 + r.object.aero.unmodeled_accel_psd_m2_per_s3;
  o.chaser.accel_psd_m2_per_s3 =
      d.vehicle_accel_psd_m2_per_s3 + r.chaser.aero.unmodeled_accel_psd_m2_per_s3;
  o.object.torque_psd_n2_m2_s = d.object_torque_psd_n2_m2_s;
  o.chaser.torque_psd_n2_m2_s = d.chaser_torque_psd_n2_m2_s;

  const Gyro& g = r.sensors.gyro;
  o.gyro_f = stats(g.scale_factor_sigma, g.parameter_time_constant_s);
  o.gyro_eps = stats(g.misalignment_sigma_rad, g.parameter_time_constant_s);
  o.gyro_b = stats(g.bias_sigma_rad_per_s, g.parameter_time_constant_s);
  o.gyro_arw_psd_rad2_per_s = g.random_walk_psd_rad2_per_s;

  const StarCamera& sc = r.sensors.star_camera;
  o.starcam_eps = stats(sc.misalignment_sigma_rad, sc.parameter_time_constant_s);
  o.q_starcam_c = core::rotvec_to_quat(sc.mounting_rotvec_rad);
  o.starcam_noise_sigma_rad = sc.noise_sigma_rad;

  const OpticalCamera& cam = r.sensors.optical_camera;
  o.optrk_eps = stats(cam.misalignment_sigma_rad, cam.parameter_time_constant_s);
  o.camera.T_optrk_c = core::rotvec_to_dcm(cam.mounting_rotvec_rad);
  o.camera.r_optrk_c = cam.position_body_m;
  o.camera_noise_sigma_rad = cam.noise_sigma_rad;
  if (cam.tracking == TrackingMode::kFeatures) {
    for (const Feature& f : cam.features) {
      o.features.push_back(truth::RendezvousFeature{f.name, f.position_object_m});
    }
    o.feature_knowledge_sigma_m = cam.feature_knowledge_sigma_m;
  }

  const Wheels& wh = r.actuators.wheels;
  o.torque_f = stats(wh.scale_factor_sigma, wh.parameter_time_constant_s);
  o.torque_eps = stats(wh.direction_sigma_rad, wh.parameter_time_constant_s);
  o.torque_b = stats(wh.bias_sigma_n_m, wh.parameter_time_constant_s);
  o.wheel_noise_psd_n2_m2_s = wh.noise_psd_n2_m2_s;

  const Thrusters& th = r.actuators.thrusters;
  o.dv_f = stats(th.scale_factor_sigma, th.parameter_time_constant_s);
  o.dv_eps = stats(th.direction_sigma_rad, th.parameter_time_constant_s);
  o.dv_b = stats(th.bias_sigma_m_per_s, th.parameter_time_constant_s);
  o.dv_noise_sigma_m_per_s = th.noise_sigma_m_per_s;
  return o;
}

flight::RendezvousNavParams matched_nav_params(const truth::RendezvousTruth& truth) {
  const truth::RendezvousTruthOptions& t = truth.options();
  flight::RendezvousNavParams p;
  p.mu = t.gravity.mu;
  p.r_earth = t.gravity.radius;
  p.j2 = t.gravity.j2;
  p.inertia_o = t.object.inertia_kg_m2;
  // Each navigation parameter block has the truth block of the same name (σ̂ = σ, τ̂ = τ).
  const core::StateLayout& nav = flight::rendezvous_nav_layout();
  const core::StateLayout& tl = truth.layout();
  const int nav_params = flight::NavIndex::eParams;
  const int truth_params = truth.error_offsets().params;
  for (const core::StateBlock& b : nav.blocks()) {
    if (b.error_offset < nav_params) continue;
    const core::StateBlock& tb = tl.block(b.name);
    for (int i = 0; i < b.error_size; ++i) {
      const auto k = static_cast<std::size_t>(b.error_offset - nav_params + i);
      p.sigma[k] = truth.parameter_sigma()(tb.error_offset - truth_params + i);
      p.tau_s[k] = truth.parameter_tau_s()(tb.error_offset - truth_params + i);
    }
  }
  p.psd_grav = 0.0;  // the vehicles' white accelerations carry S_w_grav + S_w_aero (truth.md)
  p.psd_aero_o = t.object.accel_psd_m2_per_s3;
  p.psd_aero_c = t.chaser.accel_psd_m2_per_s3;
  const Eigen::Matrix3d I_inv = t.object.inertia_kg_m2.inverse();
  p.psd_torque_o = (I_inv * t.object.torque_psd_n2_m2_s * I_inv.transpose()).trace() / 3.0;
  p.psd_gyro_arw = t.gyro_arw_psd_rad2_per_s;
  p.q_sc_c = t.q_starcam_c;
  p.sigma_starcam_rad = t.starcam_noise_sigma_rad;
  p.T_optrk_c = t.camera.T_optrk_c;
  p.r_optrk_c = t.camera.r_optrk_c;
  p.sigma_optrk = t.camera_noise_sigma_rad;
  p.sigma_dv_quant = Eigen::Vector3d::Constant(t.dv_noise_sigma_m_per_s);
  return p;
}

RendezvousOptions rendezvous_options_from_scenario(const core::Scenario& s) {
  const RendezvousSection& r = rendezvous_section(s);
  RendezvousOptions o;
  o.truth = rendezvous_truth_options(s);
  o.nav = matched_nav_params(truth::RendezvousTruth(o.truth));
  const AttitudeControl& ac = r.control.attitude;
  o.control.k_theta = ac.attitude_gain_n_m_per_rad;
  o.control.k_omega = ac.rate_gain_n_m_s_per_rad;
  o.control.switch_range_m = ac.pointing_range_m;
  o.control.boresight_c = o.truth.camera.T_optrk_c.transpose() * Eigen::Vector3d::UnitZ();
  o.control.q_des_o = core::rotvec_to_quat(ac.desired_offset_object_rotvec_rad);
  o.filter = s.info.filter;
  o.iekf_iterations = s.info.iekf_iterations;

  o.altitude_m = s.orbit.altitude_m;
  o.inclination_rad = s.orbit.inclination_rad;
  o.raan_rad = s.orbit.raan_rad;
  o.arg_latitude_rad = s.orbit.arg_latitude_rad;
  o.object_attitude_lvlh_rotvec_rad = r.initial.object_attitude_lvlh_rotvec_rad;
  o.object_rate_wrt_lvlh_rad_per_s = r.initial.object_rate_wrt_lvlh_rad_per_s;
  o.r0_lvlh_m = r.initial.position_lvlh_m;
  o.v0_lvlh_m_per_s = r.initial.velocity_lvlh_m_per_s;

  o.duration_s = s.timeline.duration_s;
  o.covariance_step_s = s.simulation.covariance_step_s;
  o.control_step_s = s.simulation.integration_step_s;
  o.star_camera_interval_s = r.sensors.star_camera.interval_s;
  o.optical_camera_interval_s = r.sensors.optical_camera.interval_s;
  o.output_interval_s = s.timeline.output_interval_s;
  o.guidance_mean_motion = s.orbit.mean_motion_rad_per_s;
  for (const core::Maneuver& m : s.maneuvers) {
    RendezvousManeuverOptions mo;
    mo.name = m.name;
    mo.t_s = m.t_s;
    mo.kind = m.kind == core::ManeuverKind::kNullVelocity ? RendezvousManeuverKind::kNullVelocity
                                                          : RendezvousManeuverKind::kCwTarget;
    mo.aim_lvlh_m = m.aim_lvlh_m;
    mo.t_arrival_s = m.arrival_t_s;
    o.maneuvers.push_back(std::move(mo));
  }
  if (r.proximity && r.control.translation) {
    const Proximity& p = *r.proximity;
    const TranslationControl& tc = *r.control.translation;
    RendezvousProximityOptions& po = o.proximity;
    po.interval_s = tc.interval_s;
    po.start_t_s = p.start_t_s;
    po.end_t_s = p.end_t_s;
    po.start_range_m = p.start_range_m;
    po.end_range_m = p.end_range_m;
    po.speed_m_per_s = p.approach_speed_m_per_s;
    po.approach_axis_o = p.approach_axis_object;
    po.control.k_r = -tc.position_gain_per_s * Eigen::Matrix3d::Identity();  // Eq. 113's sign
    po.control.k_v = -tc.velocity_gain * Eigen::Matrix3d::Identity();
    po.control.r_dock_o = p.docking_port_object_m;
    po.control.r_attach_c = p.attach_point_chaser_m;
    po.control.attitude_from_object = true;  // attitude matching (Eqs. 120, 122)
    po.control.q_des_o = o.control.q_des_o;
  }
  for (const core::KeyTime& k : s.timeline.key_times) {
    // "start" and "end" are every timeline's own (event_timeline.hpp).
    if (k.side == core::EventSide::kNone && k.name != "start" && k.name != "end") {
      o.key_times.emplace_back(k.name, k.t_s);
    }
  }
  o.dispersion = sigma_of(r.errors.initial_dispersion,
                          r.errors.initial_dispersion.chaser_rate_sigma_rad_per_s);
  o.knowledge = sigma_of(r.errors.initial_knowledge, 0.0);
  return o;
}

std::unique_ptr<core::ClosedLoopSystem> make_rendezvous_system(
    const core::Scenario& scenario, std::optional<core::FilterMode> filter_override,
    double error_scale) {
  RendezvousOptions options = rendezvous_options_from_scenario(scenario);
  if (filter_override) options.filter = *filter_override;
  if (error_scale != 1.0) options = scale_errors(options, error_scale);
  return std::make_unique<RendezvousSystem>(options);
}

}  // namespace lincov_mc::systems
