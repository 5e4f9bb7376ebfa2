// The point_mass_1dof example system (point_mass.hpp): its scenario schema, its closed-loop
// functions written once (the autodiff Jacobians are derived from them), its hand-written
// Jacobians and the flying code both engines run.

#include "point_mass.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "lincov_mc/core/closed_loop_functions.hpp"
#include "lincov_mc/core/kalman.hpp"
#include "lincov_mc/core/units.hpp"
#include "lincov_mc/flight/measurement_update.hpp"
#include "lincov_mc/systems/event_timeline.hpp"

namespace lincov_mc::examples {

namespace {

using core::Scenario;
using units::sigma3_to_sigma;
using namespace core::schema;  // the key constructors and bounds, readers, texts

// ---------------------------------------------------------------------------------------------
// The scenario schema: keys, readers, checks, description.

const KeySpec kInitialKeys[] = {
    Num("position_m", "m", -1e4, 1e4),
    Num("velocity_m_per_s", "m/s", -100.0, 100.0),
};

const KeySpec kErrorKeys[] = {
    Sigma("position_sigma3_m", "m", 1e4),
    Sigma("velocity_sigma3_m_per_s", "m/s", 100.0),
    Psd("accel_psd_m2_per_s3", "m²/s³", 1e-2),
};

const KeySpec kSensorKeys[] = {
    Positive("interval_s", "s", kMinStep_s, kMaxDuration_s),
    Sigma("noise_sigma3_m", "m", 1e3),
    Sigma("bias_sigma3_m", "m", 1e3),
    Tau("bias_time_constant_s"),
};

const KeySpec kBurnKeys[] = {
    Time("t_s"),
    Positive("time_to_go_s", "s", 1.0, kMaxDuration_s),
    Sigma("noise_sigma3_mm_per_s", "mm/s", 1e4),
};

PointMassSection& own(Scenario& s) { return core::system_section<PointMassSection>(s); }

void read_initial(const TableReader& t, Scenario& s) {
  own(s).p0_m = t.number("position_m");
  own(s).v0_m_per_s = t.number("velocity_m_per_s");
}

void read_errors(const TableReader& t, Scenario& s) {
  own(s).sigma_p0_m = sigma3_to_sigma(t.number("position_sigma3_m"));
  own(s).sigma_v0_m_per_s = sigma3_to_sigma(t.number("velocity_sigma3_m_per_s"));
  own(s).accel_psd_m2_per_s3 = t.number("accel_psd_m2_per_s3");
}

void read_sensor(const TableReader& t, Scenario& s) {
  own(s).sensor_interval_s = t.number("interval_s");
  own(s).sensor_noise_sigma_m = sigma3_to_sigma(t.number("noise_sigma3_m"));
  own(s).bias_sigma_m = sigma3_to_sigma(t.number("bias_sigma3_m"));
  own(s).bias_time_constant_s = t.number("bias_time_constant_s");
}

void read_burn(const TableReader& t, Scenario& s) {
  own(s).burn_t_s = t.number("t_s");
  own(s).burn_time_to_go_s = t.number("time_to_go_s");
  own(s).burn_noise_sigma_m_per_s =
      units::mm_per_s_to_m_per_s(sigma3_to_sigma(t.number("noise_sigma3_mm_per_s")));
}

const SectionDef kSections[] = {
    {"initial", kInitialKeys, &read_initial},
    {"errors", kErrorKeys, &read_errors},
    {"sensor", kSensorKeys, &read_sensor},
    {"burn", kBurnKeys, &read_burn},
};

const SectionUse kUses[] = {
    {"scenario", Presence::kRequired},   {"timeline", Presence::kRequired},
    {"simulation", Presence::kRequired}, {"initial", Presence::kRequired},
    {"errors", Presence::kRequired},     {"sensor", Presence::kRequired},
    {"burn", Presence::kRequired},       {"study", Presence::kOptional},
};

void derive(const Context& /*ctx*/, Scenario& /*s*/) {}

void intervals(const Scenario& s, std::vector<std::pair<std::string, double>>& out) {
  out.emplace_back("sensor.interval_s",
                   core::system_section<PointMassSection>(s).sensor_interval_s);
}

// The burn falls inside the run, after its start (the timeline's rule for every maneuver).
void check(const Context& ctx, const Scenario& s) {
  const PointMassSection& p = core::system_section<PointMassSection>(s);
  if (!(p.burn_t_s > 0.0 && p.burn_t_s <= s.timeline.duration_s)) {
    ctx.fail("burn.t_s",
             fmt::format("a time in (0, duration] = (0, {:g}] [s]", s.timeline.duration_s),
             fmt::format("{}", p.burn_t_s));
  }
}

void describe_models(std::string& out, const Scenario& s) {
  const PointMassSection& p = core::system_section<PointMassSection>(s);
  out += fmt::format("Initial state: position {:g} m, velocity {:g} m/s (port at 0)\n", p.p0_m,
                     p.v0_m_per_s);
  out += fmt::format(
      "Errors (3σ): initial position {:g} m, velocity {:g} m/s (dispersion and knowledge); "
      "acceleration PSD {:g} m²/s³\n",
      in_file_unit(kErrorKeys, "position_sigma3_m", p.sigma_p0_m),
      in_file_unit(kErrorKeys, "velocity_sigma3_m_per_s", p.sigma_v0_m_per_s),
      p.accel_psd_m2_per_s3);
  out += fmt::format(
      "Range sensor, every {:g} s (3σ): noise {:g} m, bias {:g} m, τ {}\n", p.sensor_interval_s,
      in_file_unit(kSensorKeys, "noise_sigma3_m", p.sensor_noise_sigma_m),
      in_file_unit(kSensorKeys, "bias_sigma3_m", p.bias_sigma_m), tau_text(p.bias_time_constant_s));
  out += fmt::format(
      "Burn at t = {:g} s: null the velocity and arrive at the port {:g} s later; execution noise "
      "{:g} mm/s (3σ)\n",
      p.burn_t_s, p.burn_time_to_go_s,
      in_file_unit(kBurnKeys, "noise_sigma3_mm_per_s", p.burn_noise_sigma_m_per_s));
}

void describe_phases(std::string& /*out*/, const Scenario& /*s*/) {}

// The system's few states and a grid point's statistics cost less than the translational
// system's measured 72 KB + 3.8 KB per sample (18 states): that bound is used.
const core::SystemSchema kSchema{
    .name = "point_mass_1dof",
    .summary =
        "a point mass on a line with a biased range sensor and one stopping burn (the "
        "worked example of docs/adding_a_model.md)",
    .sections = kUses,
    .own_sections = kSections,
    .make_section = &PointMassSection::make,
    .derive = &derive,
    .intervals = &intervals,
    .check = &check,
    .describe_models = &describe_models,
    .describe_phases = &describe_phases,
    .point_cost = {72e3, 3.8e3},
    .covariance_step_key = "simulation.covariance_step_s",
};

/// Exact discrete process noise over dt: the double integrator driven by white acceleration
/// (q_a [[dt³/3, dt²/2], [dt²/2, dt]]) and the Markov bias (σ_b² (1 − e^{−2dt/τ}), Eq. 56).
Eigen::Matrix3d discrete_noise(const PointMassOptions& o, double dt) {
  Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();
  const double q = o.accel_psd_m2_per_s3;
  Q(0, 0) = q * dt * dt * dt / 3.0;
  Q(0, 1) = Q(1, 0) = q * dt * dt / 2.0;
  Q(1, 1) = q * dt;
  const double e = std::exp(-dt / o.bias_time_constant_s);
  Q(2, 2) = o.bias_sigma_m * o.bias_sigma_m * (1.0 - e * e);
  return Q;
}

/// The exact transition over dt of ṗ = v, v̇ = 0, ḃ = −b/τ.
Eigen::Matrix3d transition(const PointMassOptions& o, double dt) {
  Eigen::Matrix3d Phi = Eigen::Matrix3d::Identity();
  Phi(0, 1) = dt;
  Phi(2, 2) = std::exp(-dt / o.bias_time_constant_s);
  return Phi;
}

constexpr int kStreamProcess = 0;
constexpr int kStreamSensor = 1;
constexpr int kStreamBurn = 2;

}  // namespace

const core::SystemSchema& point_mass_schema() { return kSchema; }

PointMassOptions point_mass_options(const Scenario& s) {
  const PointMassSection& p = core::system_section<PointMassSection>(s);
  PointMassOptions o;
  o.duration_s = s.timeline.duration_s;
  o.max_step_s = s.simulation.covariance_step_s;
  o.output_interval_s = s.timeline.output_interval_s;
  o.p0_m = p.p0_m;
  o.v0_m_per_s = p.v0_m_per_s;
  o.sigma_p0_m = p.sigma_p0_m;
  o.sigma_v0_m_per_s = p.sigma_v0_m_per_s;
  o.accel_psd_m2_per_s3 = p.accel_psd_m2_per_s3;
  o.sensor_interval_s = p.sensor_interval_s;
  o.sensor_noise_sigma_m = p.sensor_noise_sigma_m;
  o.bias_sigma_m = p.bias_sigma_m;
  o.bias_time_constant_s = p.bias_time_constant_s;
  o.burn_t_s = p.burn_t_s;
  o.burn_time_to_go_s = p.burn_time_to_go_s;
  o.burn_noise_sigma_m_per_s = p.burn_noise_sigma_m_per_s;
  for (const core::KeyTime& k : s.timeline.key_times) {
    // "start" and "end" are every timeline's own (systems/event_timeline.hpp).
    if (k.side == core::EventSide::kNone && k.name != "start" && k.name != "end") {
      o.key_times.push_back({k.name, k.t_s});
    }
  }
  return o;
}

std::unique_ptr<core::ClosedLoopSystem> make_point_mass_system(const Scenario& scenario) {
  return std::make_unique<PointMassSystem>(point_mass_options(scenario));
}

// ---------------------------------------------------------------------------------------------
// The closed-loop functions, once (core/closed_loop_functions.hpp): the flying code below calls
// the double instantiations, the autodiff Jacobians are derived from the Jet ones.

struct PointMassSystem::Functions {
  explicit Functions(const PointMassSystem& system) : s(system) { range.add_vector("range", 1); }
  const PointMassSystem& s;
  core::StateLayout range;

  const core::StateLayout& truth_layout() const { return s.truth_layout(); }
  const core::StateLayout& nav_layout() const { return s.nav_layout(); }
  const core::StateLayout& report_layout() const { return s.report_layout(); }
  int command_size() const { return 0; }
  int inertial_size() const { return 0; }
  int dv_command_size(int) const { return 1; }
  int dv_noise_size(int) const { return 1; }

  /// (ṗ, v̇, ḃ) = (v, 0, −b/τ); the filter's model is the same.
  template <typename T>
  static core::VecX<T> rate(const core::VecX<T>& x, double tau_s) {
    core::VecX<T> r(3);
    r << x(1), T(0.0), -x(2) * (1.0 / tau_s);
    return r;
  }
  template <typename T>
  core::VecX<T> truth_rate(const core::VecX<T>& x, const core::VecX<T>& /*u*/) const {
    return rate<T>(x, s.options_.bias_time_constant_s);
  }
  template <typename T>
  core::VecX<T> inertial_measurement(const core::VecX<T>& /*x*/) const {
    return core::VecX<T>(0);
  }
  template <typename T>
  core::VecX<T> control(const core::VecX<T>& /*xh*/, const core::VecX<T>& /*y*/) const {
    return core::VecX<T>(0);
  }
  template <typename T>
  core::VecX<T> nav_rate(const core::VecX<T>& xh, const core::VecX<T>& /*u*/,
                         const core::VecX<T>& /*y*/) const {
    return rate<T>(xh, s.options_.bias_time_constant_s);
  }

  const core::StateLayout& measurement_layout(int /*sensor*/) const { return range; }
  /// z = p + b (truth), ẑ = p̂ + b̂ (filter).
  template <typename T>
  core::VecX<T> measurement(int /*sensor*/, const core::VecX<T>& x) const {
    return core::VecX<T>::Constant(1, x(0) + x(2));
  }
  template <typename T>
  core::VecX<T> nav_measurement(int /*sensor*/, const core::VecX<T>& xh) const {
    return core::VecX<T>::Constant(1, xh(0) + xh(2));
  }

  /// Δv = −(v̂ + p̂ / t_go).
  template <typename T>
  core::VecX<T> dv_command(int /*maneuver*/, const core::VecX<T>& xh) const {
    return core::VecX<T>::Constant(1, -(xh(1) + xh(0) * (1.0 / s.options_.burn_time_to_go_s)));
  }
  template <typename T>
  core::VecX<T> impulse(int /*maneuver*/, const core::VecX<T>& /*x*/, const core::VecX<T>& du,
                        const core::VecX<T>& dw) const {
    core::VecX<T> d = core::VecX<T>::Zero(3);
    d(1) = du(0) + dw(0);
    return d;
  }
  template <typename T>
  core::VecX<T> applied_dv(int /*maneuver*/, const core::VecX<T>& /*x*/, const core::VecX<T>& du,
                           const core::VecX<T>& dw) const {
    return core::VecX<T>::Constant(1, du(0) + dw(0));
  }
  template <typename T>
  core::VecX<T> nav_impulse(int /*maneuver*/, const core::VecX<T>& /*xh*/,
                            const core::VecX<T>& du) const {
    core::VecX<T> d = core::VecX<T>::Zero(3);
    d(1) = du(0);
    return d;
  }
  Eigen::MatrixXd dv_noise_covariance(int /*maneuver*/) const {
    const double sw = s.options_.burn_noise_sigma_m_per_s;
    return Eigen::MatrixXd::Constant(1, 1, sw * sw);
  }

  template <typename T>
  core::VecX<T> nav_map(const core::VecX<T>& x) const {
    return x;
  }
  template <typename T>
  core::VecX<T> report_truth(const core::VecX<T>& x) const {
    return x.head(2);
  }
  template <typename T>
  core::VecX<T> report_nav(const core::VecX<T>& xh) const {
    return xh.head(2);
  }
};

// ---------------------------------------------------------------------------------------------
// The system

PointMassSystem::PointMassSystem(const PointMassOptions& options) : options_(options) {
  truth_.add_vector("p", 1).add_vector("v", 1).add_vector("b", 1);
  nav_.add_vector("p", 1).add_vector("v", 1).add_vector("b", 1);
  report_.add_vector("p", 1).add_vector("v", 1);
  timeline_ = systems::make_event_timeline(name(), options_.duration_s, options_.max_step_s,
                                           options_.output_interval_s,
                                           {{"range_sensor", options_.sensor_interval_s}},
                                           {{"burn", options_.burn_t_s}}, options_.key_times);
}

std::vector<std::string> PointMassSystem::noise_streams() const {
  return {"process", "range_sensor", "burn"};
}

std::vector<std::string> PointMassSystem::counter_names() const {
  return flight::update_counter_names(timeline_.sensor_names);
}

core::ClosedLoopState PointMassSystem::reference_initial_state() const {
  core::ClosedLoopState s;
  s.x = Eigen::Vector3d(options_.p0_m, options_.v0_m_per_s, 0.0);
  s.x_hat = map_to_nav(s.x);
  s.P_hat = initial_knowledge_covariance();
  s.discrete = flight::zero_update_counters(timeline_.sensor_names.size());
  return s;
}

Eigen::MatrixXd PointMassSystem::initial_dispersion_covariance() const {
  return Eigen::Vector3d(options_.sigma_p0_m * options_.sigma_p0_m,
                         options_.sigma_v0_m_per_s * options_.sigma_v0_m_per_s,
                         options_.bias_sigma_m * options_.bias_sigma_m)
      .asDiagonal();
}

Eigen::MatrixXd PointMassSystem::initial_knowledge_covariance() const {
  return initial_dispersion_covariance();  // the filter knows the initial errors' statistics
}

void PointMassSystem::propagate(core::ClosedLoopState& s, double t_end_s,
                                core::RandomDraws* draws) const {
  const double dt = t_end_s - s.t_s;
  const Eigen::Matrix3d Phi = transition(options_, dt);
  const Eigen::Matrix3d Q = discrete_noise(options_, dt);
  // Truth: the exact discrete solution plus noise of covariance Q (three draws, always).
  s.x = Phi * s.x;
  if (draws != nullptr) {
    const Eigen::VectorXd n = draws->normal(kStreamProcess, 3);
    // L Lᵀ = the double integrator's block of Q, in closed form (valid for q_a = 0 too).
    const double sq = std::sqrt(options_.accel_psd_m2_per_s3 * dt);
    Eigen::Matrix2d L;
    L << sq * dt / std::sqrt(3.0), 0.0, sq * std::sqrt(3.0) / 2.0, sq / 2.0;
    s.x.head<2>() += L * n.head<2>();
    s.x(2) += std::sqrt(Q(2, 2)) * n(2);
  }
  // Flight software: the same model for x̂ and P̂.
  s.x_hat = Phi * s.x_hat;
  s.P_hat = Phi * s.P_hat * Phi.transpose() + Q;
  s.t_s = t_end_s;
}

void PointMassSystem::measure_and_update(core::ClosedLoopState& s, int sensor,
                                         core::RandomDraws* draws) const {
  const Functions fn(*this);
  Eigen::VectorXd z = fn.measurement<double>(sensor, s.x);
  const double sigma = options_.sensor_noise_sigma_m;
  if (draws != nullptr) z(0) += sigma * draws->normal(kStreamSensor, 1)(0);
  const Eigen::VectorXd r = z - fn.nav_measurement<double>(sensor, s.x_hat);
  const Eigen::RowVector3d H(1.0, 0.0, 1.0);
  const Eigen::MatrixXd R = Eigen::MatrixXd::Constant(1, 1, sigma * sigma);
  // No residual gate: the one design's update with gate probability 1.
  const flight::UpdateOutcome out = flight::gated_update(nav_, s.x_hat, s.P_hat, r, H, R, 1.0);
  flight::count_update(s.discrete, sensor, out);
}

core::ManeuverResult PointMassSystem::maneuver(core::ClosedLoopState& s, int m,
                                               core::RandomDraws* draws) const {
  const Functions fn(*this);
  const Eigen::VectorXd du = fn.dv_command<double>(m, s.x_hat);
  Eigen::VectorXd dw = Eigen::VectorXd::Zero(1);
  const double sw = options_.burn_noise_sigma_m_per_s;
  if (draws != nullptr) dw(0) = sw * draws->normal(kStreamBurn, 1)(0);
  core::ManeuverResult result{du, fn.applied_dv<double>(m, s.x, du, dw)};
  s.x += fn.impulse<double>(m, s.x, du, dw);
  s.x_hat += fn.nav_impulse<double>(m, s.x_hat, du);
  s.P_hat(1, 1) += sw * sw;  // the filter knows the execution noise
  return result;
}

Eigen::VectorXd PointMassSystem::map_to_nav(const Eigen::VectorXd& x) const {
  return Functions(*this).nav_map<double>(x);
}
Eigen::VectorXd PointMassSystem::report_truth(const Eigen::VectorXd& x) const {
  return Functions(*this).report_truth<double>(x);
}
Eigen::VectorXd PointMassSystem::report_nav(const Eigen::VectorXd& x_hat) const {
  return Functions(*this).report_nav<double>(x_hat);
}

Eigen::Matrix3d PointMassSystem::rate_matrix() const {
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
  F(0, 1) = 1.0;
  F(2, 2) = -1.0 / options_.bias_time_constant_s;
  return F;
}

Eigen::Matrix3d PointMassSystem::process_psd() const {
  const double tau = options_.bias_time_constant_s;
  const double sb = options_.bias_sigma_m;
  return Eigen::Vector3d(0.0, options_.accel_psd_m2_per_s3, 2.0 * sb * sb / tau).asDiagonal();
}

core::ContinuousJacobians PointMassSystem::continuous_jacobians(const core::ClosedLoopState& ref,
                                                                core::JacobianSource source) const {
  core::ContinuousJacobians J;
  if (source == core::JacobianSource::kAutodiff) {
    J = core::derive_continuous_jacobians(Functions(*this), ref);
  } else {
    J.F_x = rate_matrix();
    J.F_hat_xhat = rate_matrix();
    J.F_u = Eigen::MatrixXd::Zero(3, 0);
    J.G_hat_xhat = Eigen::MatrixXd::Zero(0, 3);
    J.F_hat_u = Eigen::MatrixXd::Zero(3, 0);
    J.F_hat_y = Eigen::MatrixXd::Zero(3, 0);
    J.C_x = Eigen::MatrixXd::Zero(0, 3);
  }
  J.S_w = process_psd();
  J.S_eta = Eigen::MatrixXd::Zero(0, 0);
  J.C_hat_xhat = Eigen::MatrixXd::Zero(0, 3);
  J.S_hat_w = process_psd();
  J.S_hat_eta = Eigen::MatrixXd::Zero(0, 0);
  return J;
}

core::MeasurementJacobians PointMassSystem::measurement_jacobians(
    const core::ClosedLoopState& ref, int sensor, core::JacobianSource source) const {
  core::MeasurementJacobians J;
  if (source == core::JacobianSource::kAutodiff) {
    core::derive_measurement_jacobians(Functions(*this), ref, sensor, J);
  } else {
    J.H_x = Eigen::RowVector3d(1.0, 0.0, 1.0);
    J.H_hat_xhat = Eigen::RowVector3d(1.0, 0.0, 1.0);
  }
  const double sigma = options_.sensor_noise_sigma_m;
  J.R_nu = Eigen::MatrixXd::Constant(1, 1, sigma * sigma);
  J.R_hat_nu = J.R_nu;
  if (!core::kalman_gain(ref.P_hat, J.H_hat_xhat, J.R_hat_nu, J.K_hat)) {
    J.K_hat = Eigen::MatrixXd::Zero(3, 1);
  }
  return J;
}

core::ManeuverJacobians PointMassSystem::maneuver_jacobians(const core::ClosedLoopState& ref,
                                                            int maneuver,
                                                            core::JacobianSource source) const {
  if (source == core::JacobianSource::kAutodiff) {
    return core::derive_maneuver_jacobians(Functions(*this), ref, maneuver);
  }
  const double sw2 = options_.burn_noise_sigma_m_per_s * options_.burn_noise_sigma_m_per_s;
  const Eigen::Vector3d e_v = Eigen::Vector3d::UnitY();  // the impulse acts on v
  core::ManeuverJacobians J;
  J.DeltaG_hat_xhat = Eigen::RowVector3d(-1.0 / options_.burn_time_to_go_s, -1.0, 0.0);
  J.D_x = Eigen::MatrixXd::Zero(3, 3);
  J.D_du = e_v;
  J.D_hat_xhat = Eigen::MatrixXd::Zero(3, 3);
  J.D_hat_du = e_v;
  J.D_hat_dy = Eigen::MatrixXd::Zero(3, 0);
  J.DeltaC_x = Eigen::MatrixXd::Zero(0, 3);
  J.S_dw = sw2 * e_v * e_v.transpose();
  J.S_deta = Eigen::MatrixXd::Zero(0, 0);
  J.dv_com_xhat = J.DeltaG_hat_xhat;
  J.dv_app_x = Eigen::MatrixXd::Zero(1, 3);
  J.dv_app_xhat = J.DeltaG_hat_xhat;
  J.dv_app_noise = Eigen::MatrixXd::Constant(1, 1, sw2);
  return J;
}

Eigen::MatrixXd PointMassSystem::nav_map_jacobian(const core::ClosedLoopState& ref,
                                                  core::JacobianSource source) const {
  if (source == core::JacobianSource::kAutodiff) {
    return core::derive_nav_map_jacobian(Functions(*this), ref);
  }
  return Eigen::MatrixXd::Identity(3, 3);
}

core::ReportJacobians PointMassSystem::report_jacobians(const core::ClosedLoopState& ref,
                                                        core::JacobianSource source) const {
  if (source == core::JacobianSource::kAutodiff) {
    return core::derive_report_jacobians(Functions(*this), ref);
  }
  core::ReportJacobians J;
  J.R_x = Eigen::MatrixXd::Identity(2, 3);
  J.R_hat_xhat = Eigen::MatrixXd::Identity(2, 3);
  return J;
}

}  // namespace lincov_mc::examples
