// `--error-scale K` from each system's table of error fields (error_scaling.hpp).

#include "lincov_mc/systems/error_scaling.hpp"

#include <Eigen/Core>

namespace lincov_mc::systems {

namespace {

void add(std::vector<double*>& out, double& x) { out.push_back(&x); }
template <typename Derived>
void add(std::vector<double*>& out, Eigen::PlainObjectBase<Derived>& m) {
  for (Eigen::Index i = 0; i < m.size(); ++i) out.push_back(m.data() + i);
}

using R = RendezvousOptions;
using T = TranslationalOptions;

// The Markov parameters' σ that the filter's matched parameters copy (matched_nav_params()).
const std::vector<std::string_view> kMarkovKeys = {
    "environment.atmosphere.density_sigma3_percent",
    "environment.atmosphere.scale_height_sigma3_percent",
    "object.drag_coefficient_sigma3_percent",
    "object.drag_area_sigma3_percent",
    "object.cp_scale_factor_sigma3_percent",
    "object.cp_direction_sigma3_mrad",
    "object.cp_bias_sigma3_m",
    "chaser.drag_coefficient_sigma3_percent",
    "chaser.drag_area_sigma3_percent",
    "chaser.cp_scale_factor_sigma3_percent",
    "chaser.cp_direction_sigma3_mrad",
    "chaser.cp_bias_sigma3_m",
    "sensors.gyro.bias_sigma3_deg_per_hr",
    "sensors.gyro.scale_factor_sigma3_ppm",
    "sensors.gyro.misalignment_sigma3_mrad",
    "sensors.star_camera.misalignment_sigma3_mrad",
    "sensors.optical_camera.misalignment_sigma3_mrad",
    "actuators.wheels.direction_sigma3_mrad",
    "actuators.wheels.bias_sigma3_mN_m",
    "actuators.wheels.scale_factor_sigma3_ppm",
    "actuators.thrusters.direction_sigma3_mrad",
    "actuators.thrusters.bias_sigma3_mm_per_s",
    "actuators.thrusters.scale_factor_sigma3_ppm",
};

// A vehicle's Markov aerodynamic parameter: `member` of truth.object or truth.chaser.
#define RV_AERO(vehicle, member, key)                                                   \
  ErrorField<R> {                                                                       \
    "truth." #vehicle "." #member ".sigma", 1, {#vehicle "." key},                      \
        [](R& o, std::vector<double*>& out) { add(out, o.truth.vehicle.member.sigma); } \
  }
// A truth Markov parameter's σ.
#define RV_MARKOV(member, key)                                                  \
  ErrorField<R> {                                                               \
    "truth." #member ".sigma", 1, {key},                                        \
        [](R& o, std::vector<double*>& out) { add(out, o.truth.member.sigma); } \
  }
// Both initial σ sets (dispersion and knowledge) have the same members and keys.
#define RV_INITIAL(set, member, key)                                        \
  ErrorField<R> {                                                           \
#set "." #member, 1,                                                    \
        {"errors.initial_" key },                                           \
         [](R & o, std::vector <double*> & out) { add(out, o.set.member); } \
  }

const std::vector<ErrorField<R>> kRendezvousFields = {
    // Truth: vehicles' white accelerations (S_w_grav + S_w_aero) and disturbance torques.
    {"truth.object.accel_psd_m2_per_s3",
     2,
     {"errors.disturbances.translational_downrange_sigma3_m_per_rev",
      "object.unmodeled_aero_accel_psd_m2_per_s3"},
     [](R& o, std::vector<double*>& out) { add(out, o.truth.object.accel_psd_m2_per_s3); }},
    {"truth.chaser.accel_psd_m2_per_s3",
     2,
     {"errors.disturbances.translational_downrange_sigma3_m_per_rev",
      "chaser.unmodeled_aero_accel_psd_m2_per_s3"},
     [](R& o, std::vector<double*>& out) { add(out, o.truth.chaser.accel_psd_m2_per_s3); }},
    {"truth.object.torque_psd_n2_m2_s",
     2,
     {"errors.disturbances.rotational_sigma3_rad_per_rev"},
     [](R& o, std::vector<double*>& out) { add(out, o.truth.object.torque_psd_n2_m2_s); }},
    {"truth.chaser.torque_psd_n2_m2_s",
     2,
     {"errors.disturbances.rotational_sigma3_rad_per_rev"},
     [](R& o, std::vector<double*>& out) { add(out, o.truth.chaser.torque_psd_n2_m2_s); }},
    RV_AERO(object, b_cd, "drag_coefficient_sigma3_percent"),
    RV_AERO(object, b_area, "drag_area_sigma3_percent"),
    RV_AERO(object, f_cp, "cp_scale_factor_sigma3_percent"),
    RV_AERO(object, eps_cp, "cp_direction_sigma3_mrad"),
    RV_AERO(object, b_cp, "cp_bias_sigma3_m"),
    RV_AERO(chaser, b_cd, "drag_coefficient_sigma3_percent"),
    RV_AERO(chaser, b_area, "drag_area_sigma3_percent"),
    RV_AERO(chaser, f_cp, "cp_scale_factor_sigma3_percent"),
    RV_AERO(chaser, eps_cp, "cp_direction_sigma3_mrad"),
    RV_AERO(chaser, b_cp, "cp_bias_sigma3_m"),
    // Truth: atmosphere, sensors and actuators.
    RV_MARKOV(atm_b_hs, "environment.atmosphere.scale_height_sigma3_percent"),
    RV_MARKOV(atm_b_rho0, "environment.atmosphere.density_sigma3_percent"),
    RV_MARKOV(gyro_f, "sensors.gyro.scale_factor_sigma3_ppm"),
    RV_MARKOV(gyro_eps, "sensors.gyro.misalignment_sigma3_mrad"),
    RV_MARKOV(gyro_b, "sensors.gyro.bias_sigma3_deg_per_hr"),
    RV_MARKOV(starcam_eps, "sensors.star_camera.misalignment_sigma3_mrad"),
    RV_MARKOV(optrk_eps, "sensors.optical_camera.misalignment_sigma3_mrad"),
    RV_MARKOV(torque_f, "actuators.wheels.scale_factor_sigma3_ppm"),
    RV_MARKOV(torque_eps, "actuators.wheels.direction_sigma3_mrad"),
    RV_MARKOV(torque_b, "actuators.wheels.bias_sigma3_mN_m"),
    RV_MARKOV(dv_f, "actuators.thrusters.scale_factor_sigma3_ppm"),
    RV_MARKOV(dv_eps, "actuators.thrusters.direction_sigma3_mrad"),
    RV_MARKOV(dv_b, "actuators.thrusters.bias_sigma3_mm_per_s"),
    {"truth.starcam_noise_sigma_rad",
     1,
     {"sensors.star_camera.noise_sigma3_mrad"},
     [](R& o, std::vector<double*>& out) { add(out, o.truth.starcam_noise_sigma_rad); }},
    {"truth.camera_noise_sigma_rad",
     1,
     {"sensors.optical_camera.noise_sigma3_mrad"},
     [](R& o, std::vector<double*>& out) { add(out, o.truth.camera_noise_sigma_rad); }},
    {"truth.feature_knowledge_sigma_m",
     1,
     {"sensors.optical_camera.feature_knowledge_sigma3_m"},
     [](R& o, std::vector<double*>& out) { add(out, o.truth.feature_knowledge_sigma_m); }},
    {"truth.gyro_arw_psd_rad2_per_s",
     2,
     {"sensors.gyro.random_walk_sigma3_mrad_per_sqrt_s"},
     [](R& o, std::vector<double*>& out) { add(out, o.truth.gyro_arw_psd_rad2_per_s); }},
    {"truth.wheel_noise_psd_n2_m2_s",
     2,
     {"actuators.wheels.noise_sigma3_mN_m_sqrt_s"},
     [](R& o, std::vector<double*>& out) { add(out, o.truth.wheel_noise_psd_n2_m2_s); }},
    {"truth.dv_noise_sigma_m_per_s",
     1,
     {"actuators.thrusters.noise_sigma3_mm_per_s"},
     [](R& o, std::vector<double*>& out) { add(out, o.truth.dv_noise_sigma_m_per_s); }},
    // The filter's (matched) parameters.
    {"nav.sigma", 1, kMarkovKeys,
     [](R& o, std::vector<double*>& out) {
       for (double& s : o.nav.sigma) add(out, s);
     }},
    {"nav.psd_grav", 2, {}, [](R& o, std::vector<double*>& out) { add(out, o.nav.psd_grav); }},
    {"nav.psd_aero_o",
     2,
     {"errors.disturbances.translational_downrange_sigma3_m_per_rev",
      "object.unmodeled_aero_accel_psd_m2_per_s3"},
     [](R& o, std::vector<double*>& out) { add(out, o.nav.psd_aero_o); }},
    {"nav.psd_aero_c",
     2,
     {"errors.disturbances.translational_downrange_sigma3_m_per_rev",
      "chaser.unmodeled_aero_accel_psd_m2_per_s3"},
     [](R& o, std::vector<double*>& out) { add(out, o.nav.psd_aero_c); }},
    {"nav.psd_torque_o",
     2,
     {"errors.disturbances.rotational_sigma3_rad_per_rev"},
     [](R& o, std::vector<double*>& out) { add(out, o.nav.psd_torque_o); }},
    {"nav.psd_gyro_arw",
     2,
     {"sensors.gyro.random_walk_sigma3_mrad_per_sqrt_s"},
     [](R& o, std::vector<double*>& out) { add(out, o.nav.psd_gyro_arw); }},
    {"nav.sigma_starcam_rad",
     1,
     {"sensors.star_camera.noise_sigma3_mrad"},
     [](R& o, std::vector<double*>& out) { add(out, o.nav.sigma_starcam_rad); }},
    {"nav.sigma_optrk",
     1,
     {"sensors.optical_camera.noise_sigma3_mrad"},
     [](R& o, std::vector<double*>& out) { add(out, o.nav.sigma_optrk); }},
    {"nav.sigma_dv_quant",
     1,
     {"actuators.thrusters.noise_sigma3_mm_per_s"},
     [](R& o, std::vector<double*>& out) { add(out, o.nav.sigma_dv_quant); }},
    // Initial dispersion (the truth's D₀) and knowledge (the filter's P̂₀).
    RV_INITIAL(dispersion, object_r_m, "dispersion.object_position_sigma3_m"),
    RV_INITIAL(dispersion, object_v_m_per_s, "dispersion.object_velocity_sigma3_m_per_s"),
    RV_INITIAL(dispersion, rel_r_m, "dispersion.relative_position_sigma3_m"),
    RV_INITIAL(dispersion, rel_v_m_per_s, "dispersion.relative_velocity_sigma3_m_per_s"),
    RV_INITIAL(dispersion, object_theta_rad, "dispersion.object_attitude_sigma3_rad"),
    RV_INITIAL(dispersion, object_w_rad_per_s, "dispersion.object_rate_sigma3_mrad_per_s"),
    RV_INITIAL(dispersion, chaser_theta_rad, "dispersion.chaser_attitude_sigma3_rad"),
    RV_INITIAL(dispersion, chaser_w_rad_per_s, "dispersion.chaser_rate_sigma3_mrad_per_s"),
    RV_INITIAL(knowledge, object_r_m, "knowledge.object_position_sigma3_m"),
    RV_INITIAL(knowledge, object_v_m_per_s, "knowledge.object_velocity_sigma3_m_per_s"),
    RV_INITIAL(knowledge, rel_r_m, "knowledge.relative_position_sigma3_m"),
    RV_INITIAL(knowledge, rel_v_m_per_s, "knowledge.relative_velocity_sigma3_m_per_s"),
    RV_INITIAL(knowledge, object_theta_rad, "knowledge.object_attitude_sigma3_rad"),
    RV_INITIAL(knowledge, object_w_rad_per_s, "knowledge.object_rate_sigma3_mrad_per_s"),
    RV_INITIAL(knowledge, chaser_theta_rad, "knowledge.chaser_attitude_sigma3_rad"),
    // No key: the knowledge has no chaser rate state (kept scaled with the rest).
    {"knowledge.chaser_w_rad_per_s",
     1,
     {},
     [](R& o, std::vector<double*>& out) { add(out, o.knowledge.chaser_w_rad_per_s); }},
};

#define TR_FIELD(member, power, ...)                                                               \
  ErrorField<T> {                                                                                  \
#member, power, {__VA_ARGS__ }, [](T & o, std::vector <double*> & out) { add(out, o.member); } \
  }

const std::vector<ErrorField<T>> kTranslationalFields = {
    TR_FIELD(sigma_rel_r_m, 1, "errors.initial_dispersion.relative_position_sigma3_m"),
    TR_FIELD(sigma_rel_v_m_per_s, 1, "errors.initial_dispersion.relative_velocity_sigma3_m_per_s"),
    TR_FIELD(sigma_object_r_m, 1, "errors.initial_dispersion.object_position_sigma3_m"),
    TR_FIELD(sigma_object_v_m_per_s, 1, "errors.initial_dispersion.object_velocity_sigma3_m_per_s"),
    TR_FIELD(sigma_knowledge_r_m, 1, "errors.initial_knowledge.relative_position_sigma3_m"),
    TR_FIELD(sigma_knowledge_v_m_per_s, 1,
             "errors.initial_knowledge.relative_velocity_sigma3_m_per_s"),
    TR_FIELD(accel_psd_per_vehicle, 2,
             "errors.disturbances.translational_downrange_sigma3_m_per_rev"),
    TR_FIELD(filter_accel_psd_rel, 2,
             "errors.disturbances.translational_downrange_sigma3_m_per_rev"),
    TR_FIELD(sigma_dv_scale, 1, "actuators.thrusters.scale_factor_sigma3_ppm"),
    TR_FIELD(sigma_dv_misalign_rad, 1, "actuators.thrusters.direction_sigma3_mrad"),
    TR_FIELD(sigma_dv_bias_m_per_s, 1, "actuators.thrusters.bias_sigma3_mm_per_s"),
    TR_FIELD(sigma_dv_noise_m_per_s, 1, "actuators.thrusters.noise_sigma3_mm_per_s"),
    TR_FIELD(sigma_range_noise_m, 1, "sensors.range_camera.range_noise_sigma3_m"),
    TR_FIELD(sigma_range_bias_m, 1, "sensors.range_camera.range_bias_sigma3_m"),
    TR_FIELD(sigma_angle_noise, 1, "sensors.range_camera.angle_noise_sigma3_mrad"),
    TR_FIELD(sigma_angle_bias, 1, "sensors.range_camera.angle_bias_sigma3_mrad"),
};

}  // namespace

std::span<const ErrorField<RendezvousOptions>> rendezvous_error_fields() {
  return kRendezvousFields;
}
std::span<const ErrorField<TranslationalOptions>> translational_error_fields() {
  return kTranslationalFields;
}

RendezvousOptions scale_errors(RendezvousOptions o, double k) {
  return scale_error_fields(std::move(o), k, rendezvous_error_fields());
}

TranslationalOptions scale_errors(TranslationalOptions o, double k) {
  return scale_error_fields(std::move(o), k, translational_error_fields());
}

}  // namespace lincov_mc::systems
