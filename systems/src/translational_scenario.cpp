// The translational 3-DOF system from a validated scenario (translational_scenario.hpp).

#include "lincov_mc/systems/translational_scenario.hpp"

#include <stdexcept>
#include <string>

#include "lincov_mc/systems/translational_sections.hpp"

namespace lincov_mc::systems {

TranslationalOptions translational_options_from_scenario(const core::Scenario& s) {
  const TranslationalSection& t = translational_section(s);
  TranslationalOptions o;
  o.dynamics = t.truth.dynamics == TruthDynamics::kTwoBodyJ2
                   ? truth::TranslationalDynamics::kTwoBodyJ2
                   : truth::TranslationalDynamics::kCw;
  o.filter = s.info.filter;
  o.iekf_iterations = s.info.iekf_iterations;

  o.mu_m3_per_s2 = s.environment.mu_m3_per_s2;
  o.earth_radius_m = s.environment.earth_radius_m;
  o.j2 = s.environment.j2;
  o.altitude_m = s.orbit.altitude_m;
  o.inclination_rad = s.orbit.inclination_rad;
  o.raan_rad = s.orbit.raan_rad;
  o.arg_latitude_rad = s.orbit.arg_latitude_rad;

  o.r0_lvlh_m = t.initial.position_lvlh_m;
  o.v0_lvlh_m_per_s = t.initial.velocity_lvlh_m_per_s;

  o.duration_s = s.timeline.duration_s;
  o.max_step_s = s.simulation.integration_step_s;
  o.output_interval_s = s.timeline.output_interval_s;

  const RangeCamera& cam = t.range_camera;
  o.measurement_interval_s = cam.interval_s;

  o.maneuvers.clear();
  for (const core::Maneuver& m : s.maneuvers) {
    TranslationalManeuverOptions man;
    man.name = m.name;
    man.t_s = m.t_s;
    man.guidance.kind = m.kind;
    man.guidance.aim_lvlh_m = m.aim_lvlh_m;
    man.guidance.t_arrival_s = m.arrival_t_s;
    o.maneuvers.push_back(std::move(man));
  }

  const InitialDispersion& d = t.errors.initial_dispersion;
  const InitialKnowledge& k = t.errors.initial_knowledge;
  o.sigma_rel_r_m = d.relative_position_sigma_m;
  o.sigma_rel_v_m_per_s = d.relative_velocity_sigma_m_per_s;
  o.sigma_object_r_m = d.object_position_sigma_m;
  o.sigma_object_v_m_per_s = d.object_velocity_sigma_m_per_s;
  o.sigma_knowledge_r_m = k.relative_position_sigma_m;
  o.sigma_knowledge_v_m_per_s = k.relative_velocity_sigma_m_per_s;

  // Relative PSD q_rel from the file's downrange σ/rev; each vehicle carries half (Eq. 60), the
  // filter models the relative one.
  o.accel_psd_per_vehicle = t.errors.disturbances.vehicle_accel_psd_m2_per_s3;
  o.filter_accel_psd_rel = t.errors.disturbances.relative_accel_psd_m2_per_s3;

  const Thrusters& th = t.thrusters;
  o.sigma_dv_scale = th.scale_factor_sigma;
  o.sigma_dv_misalign_rad = th.direction_sigma_rad;
  o.sigma_dv_bias_m_per_s = th.bias_sigma_m_per_s;
  o.sigma_dv_noise_m_per_s = th.noise_sigma_m_per_s;
  o.tau_dv_s = th.parameter_time_constant_s;

  o.sigma_range_noise_m = cam.range_noise_sigma_m;
  o.sigma_range_bias_m = cam.range_bias_sigma_m;
  o.tau_range_bias_s = cam.range_bias_time_constant_s;
  o.sigma_angle_noise = cam.angle_noise_sigma_rad;
  o.sigma_angle_bias = cam.angle_bias_sigma_rad;
  o.tau_angle_bias_s = cam.angle_bias_time_constant_s;
  o.residual_gate_sigma = cam.residual_gate_sigma;
  return o;
}

std::unique_ptr<core::ClosedLoopSystem> make_translational_system(
    const core::Scenario& scenario, std::optional<core::FilterMode> filter_override,
    double error_scale) {
  TranslationalOptions options = translational_options_from_scenario(scenario);
  if (filter_override) options.filter = *filter_override;
  if (error_scale != 1.0) options = scale_errors(options, error_scale);
  return std::make_unique<TranslationalSystem>(options);
}

}  // namespace lincov_mc::systems
