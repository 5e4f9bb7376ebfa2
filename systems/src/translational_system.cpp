#include "lincov_mc/systems/translational_system.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "lincov_mc/core/closed_loop_driver.hpp"
#include "lincov_mc/core/closed_loop_functions.hpp"
#include "lincov_mc/core/frames.hpp"
#include "lincov_mc/core/jacobian_check.hpp"
#include "lincov_mc/core/kalman.hpp"
#include "lincov_mc/flight/measurement_update.hpp"
#include "lincov_mc/systems/event_timeline.hpp"

namespace lincov_mc::systems {

namespace {

using core::Vec3;
using core::VecX;
using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using TI = truth::TranslationalTruthIndex;
using NI = flight::TranslationalNavIndex;

constexpr int kProcessDraws = TI::kSize;

/// M (Eq. 9): the navigation state of a truth state, [r_o; v_o; r_c − r_o; v_c − v_o; biases];
/// for kCw truth the chaser blocks are relative LVLH and go through chaser_from_relative_lvlh().
template <typename T>
VecX<T> nav_map(const VecX<T>& x, truth::TranslationalDynamics dynamics) {
  const Vec3<T> r_o = x.template segment<3>(TI::kObjectR);
  const Vec3<T> v_o = x.template segment<3>(TI::kObjectV);
  Vec3<T> r_c = x.template segment<3>(TI::kChaserR);
  Vec3<T> v_c = x.template segment<3>(TI::kChaserV);
  if (dynamics == truth::TranslationalDynamics::kCw) {
    const core::InertialState<T> c = core::chaser_from_relative_lvlh(r_o, v_o, r_c, v_c);
    r_c = c.r_i;
    v_c = c.v_i;
  }
  VecX<T> xh(NI::kSize);
  xh << r_o, v_o, Vec3<T>(r_c - r_o), Vec3<T>(v_c - v_o), x(TI::kRangeBias),
      x.template segment<2>(TI::kAngleBias);
  return xh;
}  // 6 object, 6 chaser, 9 Δv parameters, 1 + 2 biases

double markov_phi(double tau, double dt) { return std::isinf(tau) ? 1.0 : std::exp(-dt / tau); }
double markov_qd(double tau, double dt, double sigma) {
  return std::isinf(tau) ? 0.0 : -sigma * sigma * std::expm1(-2.0 * dt / tau);
}

/// Lower Cholesky factor of the exact discrete noise of a double integrator driven by white
/// acceleration of PSD q over dt: q [[dt³/3, dt²/2], [dt²/2, dt]] = L Lᵀ with
/// L = √q [[√(dt³/3), 0], [(√3/2) √dt, √dt / 2]].
Eigen::Matrix2d double_integrator_chol(double q, double dt) {
  Eigen::Matrix2d L;
  L << std::sqrt(dt * dt * dt / 3.0), 0.0, 0.5 * std::sqrt(3.0 * dt), 0.5 * std::sqrt(dt);
  return std::sqrt(q) * L;
}

/// Records, at each measurement of a reference flight, the relative position (for the camera
/// boresight) and the navigation state (for the reference-linearized filter).
class ReferenceRecorder final : public core::FlightObserver {
 public:
  explicit ReferenceRecorder(const TranslationalSystem& system) : system_(system) {}
  void before_measurement(const core::ClosedLoopState& s, int /*sensor*/) override {
    rho.push_back(system_.report_truth(s.x).head<3>());
    x_hat.push_back(s.x_hat);
  }
  std::vector<Vector3d> rho;
  std::vector<VectorXd> x_hat;

 private:
  const TranslationalSystem& system_;
};

}  // namespace

TranslationalOptions translational_example_a_options() {
  TranslationalOptions o;
  flight::TranslationalGuidance target;
  target.kind = core::ManeuverKind::kCwTarget;
  target.aim_lvlh_m = Vector3d(-10.0, 0.0, 0.0);
  target.t_arrival_s = 1800.0;
  flight::TranslationalGuidance midcourse = target;
  midcourse.kind = core::ManeuverKind::kCwMidcourse;
  flight::TranslationalGuidance arrival = target;
  arrival.kind = core::ManeuverKind::kNullVelocity;
  o.maneuvers = {
      {"transfer", 600.0, target}, {"midcourse", 1500.0, midcourse}, {"arrival", 1800.0, arrival}};
  return o;
}

namespace {

/// One error-source group: its name and how its truth inputs are zeroed.
struct TranslationalSource {
  const char* name;
  void (*zero)(TranslationalOptions& o);
};

const std::vector<TranslationalSource>& sources() {
  using O = TranslationalOptions;
  static const std::vector<TranslationalSource> kSources = {
      {"initial_dispersion",
       [](O& o) {
         o.sigma_rel_r_m.setZero();
         o.sigma_rel_v_m_per_s.setZero();
         o.sigma_object_r_m.setZero();
         o.sigma_object_v_m_per_s.setZero();
       }},
      {"initial_knowledge", [](O&) {}},  // TranslationalSystem::initial_knowledge_covariance()
      {"translational_disturbance", [](O& o) { o.accel_psd_per_vehicle = 0.0; }},
      {"thruster_scale_factor", [](O& o) { o.sigma_dv_scale = 0.0; }},
      {"thruster_misalignment", [](O& o) { o.sigma_dv_misalign_rad = 0.0; }},
      {"thruster_bias", [](O& o) { o.sigma_dv_bias_m_per_s = 0.0; }},
      {"thruster_noise", [](O& o) { o.sigma_dv_noise_m_per_s = 0.0; }},
      {"range_noise", [](O& o) { o.sigma_range_noise_m = 0.0; }},
      {"range_bias", [](O& o) { o.sigma_range_bias_m = 0.0; }},
      {"angle_noise", [](O& o) { o.sigma_angle_noise = 0.0; }},
      {"angle_bias", [](O& o) { o.sigma_angle_bias = 0.0; }},
  };
  return kSources;
}

int source_index(const char* name) {
  for (std::size_t g = 0; g < sources().size(); ++g) {
    if (std::string(sources()[g].name) == name) return static_cast<int>(g);
  }
  return -1;
}

/// `o` with every source but o.only_source zeroed (all kept when it is −1).
TranslationalOptions truth_errors(const TranslationalOptions& o) {
  if (o.only_source < -1 || o.only_source >= static_cast<int>(sources().size())) {
    throw std::invalid_argument("TranslationalSystem: no error source " +
                                std::to_string(o.only_source));
  }
  TranslationalOptions t = o;
  if (o.only_source < 0) return t;
  for (std::size_t g = 0; g < sources().size(); ++g) {
    if (static_cast<int>(g) != o.only_source) sources()[g].zero(t);
  }
  return t;
}

}  // namespace

const std::vector<std::string>& translational_error_sources() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> names;
    for (const TranslationalSource& s : sources()) names.emplace_back(s.name);
    return names;
  }();
  return kNames;
}

std::unique_ptr<core::ClosedLoopSystem> TranslationalSystem::only_source(int group) const {
  if (group < 0 || group >= static_cast<int>(sources().size())) {
    throw std::out_of_range("translational_3dof has no error source " + std::to_string(group));
  }
  TranslationalOptions o = options_;
  o.only_source = group;
  return std::make_unique<TranslationalSystem>(o);
}

TranslationalSystem::TranslationalSystem(const TranslationalOptions& options)
    : options_(options), truth_sigma_(truth_errors(options)) {
  const double a = options_.earth_radius_m + options_.altitude_m;
  const double n = core::mean_motion(options_.mu_m3_per_s2, a);
  truth_params_.dynamics = options_.dynamics;
  truth_params_.gravity = {options_.mu_m3_per_s2, options_.earth_radius_m, options_.j2};
  truth_params_.mean_motion = n;
  truth_params_.tau_dv_s = options_.tau_dv_s;
  truth_params_.tau_range_bias_s = options_.tau_range_bias_s;
  truth_params_.tau_angle_bias_s = options_.tau_angle_bias_s;
  nav_params_.gravity = truth_params_.gravity;
  nav_params_.mean_motion = n;
  nav_params_.tau_range_bias_s = options_.tau_range_bias_s;
  nav_params_.tau_angle_bias_s = options_.tau_angle_bias_s;

  truth_.add_vector("object.r", 3).add_vector("object.v", 3);
  truth_.add_vector("chaser.r", 3).add_vector("chaser.v", 3);
  truth_.add_vector("dv.scale", 3).add_vector("dv.misalign", 3).add_vector("dv.bias", 3);
  truth_.add_vector("sensor.range_bias", 1).add_vector("sensor.angle_bias", 2);
  nav_.add_vector("object.r", 3).add_vector("object.v", 3);
  nav_.add_vector("rel.r", 3).add_vector("rel.v", 3);
  nav_.add_vector("sensor.range_bias", 1).add_vector("sensor.angle_bias", 2);
  report_.add_vector("rel.r", 3).add_vector("rel.v", 3);

  std::vector<TimedManeuver> burns;
  for (const TranslationalManeuverOptions& mo : options_.maneuvers) {
    if (mo.guidance.kind != core::ManeuverKind::kNullVelocity &&
        !(mo.guidance.t_arrival_s > mo.t_s)) {
      throw std::invalid_argument("TranslationalSystem: maneuver '" + mo.name +
                                  "' has t_arrival_s not after its burn time");
    }
    burns.push_back({mo.name, mo.t_s});
  }
  timeline_ = make_event_timeline("TranslationalSystem", options_.duration_s, options_.max_step_s,
                                  options_.output_interval_s,
                                  {{"range_angles", options_.measurement_interval_s}}, burns);
  for (const core::Event& e : timeline_.events) {
    if (e.kind == core::EventKind::kMeasurement) measurement_times_s_.push_back(e.t_s);
  }

  if (!measurement_times_s_.empty()) {
    // Pass 1: the reference without measurement updates gives the camera boresights (the
    // nominal line of sight, a deterministic function of t).
    measurements_enabled_ = false;
    {
      ReferenceRecorder rec(*this);
      core::ClosedLoopState s = reference_initial_state();
      core::fly(*this, s, nullptr, rec);
      for (const Vector3d& rho : rec.rho) {
        camera_frames_.push_back(flight::camera_frame_from_boresight(-rho));
      }
    }
    measurements_enabled_ = true;
    // Pass 2: the full reference; its x̂ at each measurement is what the reference-linearized
    // filter linearizes about (the same trajectory LinCov linearizes about).
    ReferenceRecorder rec(*this);
    core::ClosedLoopState s = reference_initial_state();
    core::fly(*this, s, nullptr, rec);
    reference_nav_ = rec.x_hat;
  }
}

std::vector<std::string> TranslationalSystem::noise_streams() const {
  return {"process", "range_angles", "burn"};
}

std::vector<std::string> TranslationalSystem::dv_labels() const {
  return {"downrange", "crosstrack", "altitude"};
}

int TranslationalSystem::measurement_index(double t_s) const {
  if (measurement_times_s_.empty()) return -1;
  const auto it = std::lower_bound(measurement_times_s_.begin(), measurement_times_s_.end(), t_s);
  long k = it - measurement_times_s_.begin();
  if (k == static_cast<long>(measurement_times_s_.size())) --k;
  if (k > 0 && std::abs(measurement_times_s_[static_cast<std::size_t>(k - 1)] - t_s) <
                   std::abs(measurement_times_s_[static_cast<std::size_t>(k)] - t_s)) {
    --k;
  }
  return static_cast<int>(k);
}

Matrix3d TranslationalSystem::camera_frame(double t_s) const {
  const int k = measurement_index(t_s);
  if (k < 0 || static_cast<std::size_t>(k) >= camera_frames_.size()) return Matrix3d::Identity();
  return camera_frames_[static_cast<std::size_t>(k)];
}

core::ClosedLoopState TranslationalSystem::reference_initial_state() const {
  const core::InertialState<double> o = core::circular_orbit_state(
      options_.mu_m3_per_s2, options_.earth_radius_m + options_.altitude_m,
      options_.inclination_rad, options_.raan_rad, options_.arg_latitude_rad);
  core::ClosedLoopState s;
  s.t_s = 0.0;
  s.x = VectorXd::Zero(TI::kSize);
  s.x.segment<3>(TI::kObjectR) = o.r_i;
  s.x.segment<3>(TI::kObjectV) = o.v_i;
  if (options_.dynamics == truth::TranslationalDynamics::kCw) {
    s.x.segment<3>(TI::kChaserR) = options_.r0_lvlh_m;
    s.x.segment<3>(TI::kChaserV) = options_.v0_lvlh_m_per_s;
  } else {
    const core::InertialState<double> c =
        core::chaser_from_relative_lvlh(o.r_i, o.v_i, options_.r0_lvlh_m, options_.v0_lvlh_m_per_s);
    s.x.segment<3>(TI::kChaserR) = c.r_i;
    s.x.segment<3>(TI::kChaserV) = c.v_i;
  }
  s.x_hat = map_to_nav(s.x);
  s.P_hat = flight_initial_covariance();
  s.discrete = flight::zero_update_counters(timeline().sensor_names.size());  // counter_names()
  return s;
}

MatrixXd TranslationalSystem::vehicle_covariance(const TranslationalOptions& e,
                                                 const Vector3d& sigma_rel_r_m,
                                                 const Vector3d& sigma_rel_v_m_per_s,
                                                 bool relative_lvlh) const {
  const core::InertialState<double> o = core::circular_orbit_state(
      options_.mu_m3_per_s2, options_.earth_radius_m + options_.altitude_m,
      options_.inclination_rad, options_.raan_rad, options_.arg_latitude_rad);
  // Independent errors of (object r, object v, relative r, relative v): object σ in LVLH axes.
  const Eigen::Matrix<double, 12, 12> D_orel = core::object_and_relative_lvlh_covariance(
      o.r_i, o.v_i, e.sigma_object_r_m, e.sigma_object_v_m_per_s, sigma_rel_r_m,
      sigma_rel_v_m_per_s);
  if (relative_lvlh) return D_orel;
  // Chaser inertial state from (object, relative LVLH): first-order map of the errors.
  return core::object_chaser_covariance_inertial(o.r_i, o.v_i, options_.r0_lvlh_m,
                                                 options_.v0_lvlh_m_per_s, D_orel);
}

MatrixXd TranslationalSystem::initial_dispersion_covariance() const {
  // kCw: the chaser blocks are the relative LVLH state itself.
  const MatrixXd V =
      vehicle_covariance(truth_sigma_, truth_sigma_.sigma_rel_r_m, truth_sigma_.sigma_rel_v_m_per_s,
                         truth_sigma_.dynamics == truth::TranslationalDynamics::kCw);
  MatrixXd D = MatrixXd::Zero(TI::kSize, TI::kSize);
  D.topLeftCorner<12, 12>() = V;
  for (int i = 0; i < 3; ++i) {
    D(TI::kDvScale + i, TI::kDvScale + i) =
        truth_sigma_.sigma_dv_scale * truth_sigma_.sigma_dv_scale;
    D(TI::kDvMisalign + i, TI::kDvMisalign + i) =
        truth_sigma_.sigma_dv_misalign_rad * truth_sigma_.sigma_dv_misalign_rad;
    D(TI::kDvBias + i, TI::kDvBias + i) =
        truth_sigma_.sigma_dv_bias_m_per_s * truth_sigma_.sigma_dv_bias_m_per_s;
  }
  D(TI::kRangeBias, TI::kRangeBias) =
      truth_sigma_.sigma_range_bias_m * truth_sigma_.sigma_range_bias_m;
  for (int i = 0; i < 2; ++i) {
    D(TI::kAngleBias + i, TI::kAngleBias + i) =
        truth_sigma_.sigma_angle_bias * truth_sigma_.sigma_angle_bias;
  }
  core::symmetrize(D);
  return D;
}

MatrixXd TranslationalSystem::flight_initial_covariance() const {
  // The filter's prior: the object's state known as dispersed (the paper's Eq. 82 object block),
  // the relative state to the knowledge σ in LVLH; as (object, chaser) inertial, then mapped to
  // (object, chaser − object).
  const MatrixXd V = vehicle_covariance(options_, options_.sigma_knowledge_r_m,
                                        options_.sigma_knowledge_v_m_per_s, false);
  MatrixXd A = MatrixXd::Identity(12, 12);
  A.block<6, 6>(6, 0) = -MatrixXd::Identity(6, 6);
  MatrixXd P = MatrixXd::Zero(NI::kSize, NI::kSize);
  P.topLeftCorner<12, 12>() = (A * V) * A.transpose();
  P(NI::kRangeBias, NI::kRangeBias) = options_.sigma_range_bias_m * options_.sigma_range_bias_m;
  for (int i = 0; i < 2; ++i) {
    P(NI::kAngleBias + i, NI::kAngleBias + i) =
        options_.sigma_angle_bias * options_.sigma_angle_bias;
  }
  core::symmetrize(P);
  return P;
}

MatrixXd TranslationalSystem::initial_knowledge_covariance() const {
  MatrixXd P = flight_initial_covariance();
  const int keep = options_.only_source;
  if (keep < 0) return P;
  // Drawn: the vehicle states' knowledge errors with initial_knowledge, each bias's with its own.
  VectorXd drawn = VectorXd::Zero(NI::kSize);
  if (keep == source_index("initial_knowledge")) drawn.head<12>().setOnes();
  if (keep == source_index("range_bias")) drawn(NI::kRangeBias) = 1.0;
  if (keep == source_index("angle_bias")) drawn.segment<2>(NI::kAngleBias).setOnes();
  return drawn.asDiagonal() * P * drawn.asDiagonal();
}

MatrixXd TranslationalSystem::process_psd_nav() const {
  // The filter's white accelerations: q_rel/2 on each vehicle (Eq. 60), so the object's and the
  // relative velocity's noises are correlated: Cov(w_o, w_c − w_o) = −q_rel/2.
  const double q = options_.filter_accel_psd_rel;
  MatrixXd S = MatrixXd::Zero(NI::kSize, NI::kSize);
  S.block<3, 3>(NI::kObjectV, NI::kObjectV) = 0.5 * q * Matrix3d::Identity();
  S.block<3, 3>(NI::kRelV, NI::kRelV) = q * Matrix3d::Identity();
  S.block<3, 3>(NI::kObjectV, NI::kRelV) = -0.5 * q * Matrix3d::Identity();
  S.block<3, 3>(NI::kRelV, NI::kObjectV) = -0.5 * q * Matrix3d::Identity();
  S(NI::kRangeBias, NI::kRangeBias) =
      truth::markov_psd(options_.tau_range_bias_s, options_.sigma_range_bias_m);
  for (int i = 0; i < 2; ++i) {
    S(NI::kAngleBias + i, NI::kAngleBias + i) =
        truth::markov_psd(options_.tau_angle_bias_s, options_.sigma_angle_bias);
  }
  return S;
}

MatrixXd TranslationalSystem::process_psd_truth() const {
  MatrixXd S = MatrixXd::Zero(TI::kSize, TI::kSize);
  const double q = truth_sigma_.accel_psd_per_vehicle;
  S.block<3, 3>(TI::kObjectV, TI::kObjectV) = q * Matrix3d::Identity();
  // kCw: the chaser block is the relative state, driven by both vehicles' noise (2q).
  const double qc = options_.dynamics == truth::TranslationalDynamics::kCw ? 2.0 * q : q;
  S.block<3, 3>(TI::kChaserV, TI::kChaserV) = qc * Matrix3d::Identity();
  for (int i = 0; i < 3; ++i) {
    S(TI::kDvScale + i, TI::kDvScale + i) =
        truth::markov_psd(options_.tau_dv_s, truth_sigma_.sigma_dv_scale);
    S(TI::kDvMisalign + i, TI::kDvMisalign + i) =
        truth::markov_psd(options_.tau_dv_s, truth_sigma_.sigma_dv_misalign_rad);
    S(TI::kDvBias + i, TI::kDvBias + i) =
        truth::markov_psd(options_.tau_dv_s, truth_sigma_.sigma_dv_bias_m_per_s);
  }
  S(TI::kRangeBias, TI::kRangeBias) =
      truth::markov_psd(options_.tau_range_bias_s, truth_sigma_.sigma_range_bias_m);
  for (int i = 0; i < 2; ++i) {
    S(TI::kAngleBias + i, TI::kAngleBias + i) =
        truth::markov_psd(options_.tau_angle_bias_s, truth_sigma_.sigma_angle_bias);
  }
  return S;
}

void TranslationalSystem::propagate(core::ClosedLoopState& s, double t_end_s,
                                    core::RandomDraws* draws) const {
  const double dt = t_end_s - s.t_s;
  if (!(dt > 0.0)) return;
  // Truth, deterministic part: RK4 over the step for the vehicles (one step ≤ max_step_s), the
  // exact CW transition for the kCw chaser, the exact Markov solution for the parameters.
  const VectorXd x0 = s.x;
  auto f = [this](const VectorXd& x) {
    return truth::translational_truth_rate<double>(x, truth_params_);
  };
  const VectorXd k1 = f(x0);
  const VectorXd k2 = f(x0 + 0.5 * dt * k1);
  const VectorXd k3 = f(x0 + 0.5 * dt * k2);
  const VectorXd k4 = f(x0 + dt * k3);
  VectorXd x = x0 + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  const double n = nav_params_.mean_motion;
  if (options_.dynamics == truth::TranslationalDynamics::kCw) {
    x.segment<6>(TI::kChaserR) = core::cw_stm(n, dt) * x0.segment<6>(TI::kChaserR);
  }
  const double phi_dv = markov_phi(options_.tau_dv_s, dt);
  const double phi_rb = markov_phi(options_.tau_range_bias_s, dt);
  const double phi_ab = markov_phi(options_.tau_angle_bias_s, dt);
  x.segment<9>(TI::kDvScale) = phi_dv * x0.segment<9>(TI::kDvScale);
  x(TI::kRangeBias) = phi_rb * x0(TI::kRangeBias);
  x.segment<2>(TI::kAngleBias) = phi_ab * x0.segment<2>(TI::kAngleBias);
  if (draws != nullptr) {
    // Noise as its exact discrete equivalent over the step.
    const VectorXd w = draws->normal(kStreamProcess, kProcessDraws);
    const double q = truth_sigma_.accel_psd_per_vehicle;
    const Eigen::Matrix2d L = double_integrator_chol(q, dt);
    for (int ax = 0; ax < 3; ++ax) {
      const Eigen::Vector2d e = L * Eigen::Vector2d(w(2 * ax), w(2 * ax + 1));
      x(TI::kObjectR + ax) += e(0);
      x(TI::kObjectV + ax) += e(1);
    }
    if (options_.dynamics == truth::TranslationalDynamics::kCw) {
      const Eigen::Matrix<double, 6, 6> Qd =
          core::cw_process_noise(n, dt, Vector3d::Constant(2.0 * q));
      const Eigen::Matrix<double, 6, 6> Lc = Qd.llt().matrixL();
      x.segment<6>(TI::kChaserR) += Lc * w.segment<6>(6);
    } else {
      for (int ax = 0; ax < 3; ++ax) {
        const Eigen::Vector2d e = L * Eigen::Vector2d(w(6 + 2 * ax), w(6 + 2 * ax + 1));
        x(TI::kChaserR + ax) += e(0);
        x(TI::kChaserV + ax) += e(1);
      }
    }
    const double sd_f = std::sqrt(markov_qd(options_.tau_dv_s, dt, truth_sigma_.sigma_dv_scale));
    const double sd_e =
        std::sqrt(markov_qd(options_.tau_dv_s, dt, truth_sigma_.sigma_dv_misalign_rad));
    const double sd_b =
        std::sqrt(markov_qd(options_.tau_dv_s, dt, truth_sigma_.sigma_dv_bias_m_per_s));
    for (int i = 0; i < 3; ++i) {
      x(TI::kDvScale + i) += sd_f * w(12 + i);
      x(TI::kDvMisalign + i) += sd_e * w(15 + i);
      x(TI::kDvBias + i) += sd_b * w(18 + i);
    }
    x(TI::kRangeBias) +=
        std::sqrt(markov_qd(options_.tau_range_bias_s, dt, truth_sigma_.sigma_range_bias_m)) *
        w(21);
    const double sd_a =
        std::sqrt(markov_qd(options_.tau_angle_bias_s, dt, truth_sigma_.sigma_angle_bias));
    x(TI::kAngleBias) += sd_a * w(22);
    x(TI::kAngleBias + 1) += sd_a * w(23);
  }
  s.x = x;
  // Flight software: its RK4 step of the two-body + J2 model, Φ̂ and Q̂ to third order in dt.
  const flight::NavStep step = flight::nav_step(s.x_hat, dt, process_psd_nav(), nav_params_);
  s.x_hat = step.x_hat;
  s.P_hat = (step.Phi * s.P_hat) * step.Phi.transpose() + step.Qd;
  core::symmetrize(s.P_hat);
}

void TranslationalSystem::measure_and_update(core::ClosedLoopState& s, int sensor,
                                             core::RandomDraws* draws) const {
  if (!measurements_enabled_) return;
  const int k = measurement_index(s.t_s);
  const Matrix3d T_cam = camera_frame(s.t_s);
  VectorXd z = truth::translational_measurement<double>(s.x, T_cam, truth_params_);
  if (draws != nullptr) {
    const VectorXd e = draws->normal(kStreamSensor, 3);
    z(0) += truth_sigma_.sigma_range_noise_m * e(0);
    z(1) += truth_sigma_.sigma_angle_noise * e(1);
    z(2) += truth_sigma_.sigma_angle_noise * e(2);
  }
  const Eigen::Vector3d r_diag(options_.sigma_range_noise_m * options_.sigma_range_noise_m,
                               options_.sigma_angle_noise * options_.sigma_angle_noise,
                               options_.sigma_angle_noise * options_.sigma_angle_noise);
  const double gate = flight::gate_probability_of_sigma(options_.residual_gate_sigma);
  if (options_.filter == core::FilterMode::kIekf) {
    // Gauss–Newton iterations about x̂⁻ (additive state), gated on the first residual as the EKF
    // (flight::iterated_update(); docs/models/flight.md, "Iterated update").
    const flight::MeasurementAt at = [&](const VectorXd& x, VectorXd& r_x, MatrixXd& H_x) {
      H_x = flight::nav_measurement_jacobian(x, T_cam);
      r_x = z - flight::nav_measurement<double>(x, T_cam);
    };
    const flight::UpdateOutcome out =
        flight::iterated_update(nav_layout(), s.x_hat, s.P_hat, at, MatrixXd(r_diag.asDiagonal()),
                                gate, options_.iekf_iterations);
    flight::count_update(s.discrete, sensor, out);
    return;
  }
  MatrixXd H;
  VectorXd z_hat;
  const bool have_ref = k >= 0 && static_cast<std::size_t>(k) < reference_nav_.size();
  if (options_.filter == core::FilterMode::kReference && have_ref) {
    const VectorXd& xr = reference_nav_[static_cast<std::size_t>(k)];
    H = flight::nav_measurement_jacobian(xr, T_cam);
    z_hat = flight::nav_measurement<double>(xr, T_cam) + H * (s.x_hat - xr);
  } else {
    H = flight::nav_measurement_jacobian(s.x_hat, T_cam);
    z_hat = flight::nav_measurement<double>(s.x_hat, T_cam);
  }
  const MatrixXd R = r_diag.asDiagonal();
  const flight::UpdateOutcome out =
      flight::gated_update(nav_layout(), s.x_hat, s.P_hat, VectorXd(z - z_hat), H, R, gate);
  flight::count_update(s.discrete, sensor, out);
}

core::ManeuverResult TranslationalSystem::maneuver(core::ClosedLoopState& s, int maneuver,
                                                   core::RandomDraws* draws) const {
  const TranslationalManeuverOptions& mo =
      options_.maneuvers.at(static_cast<std::size_t>(maneuver));
  const Vector3d dv_com = flight::guidance_dv<double>(s.x_hat, s.t_s, mo.guidance, nav_params_);
  Vector3d w = Vector3d::Zero();
  if (draws != nullptr) w = truth_sigma_.sigma_dv_noise_m_per_s * draws->normal(kStreamBurn, 3);
  const Vector3d dv_app = truth::translational_applied_dv<double>(s.x, dv_com, w);
  s.x += truth::translational_burn<double>(s.x, dv_com, w, truth_params_);
  const Matrix3d T_i_lvlh = core::dcm_lvlh_from_inertial(s.x_hat.segment<3>(NI::kObjectR),
                                                         s.x_hat.segment<3>(NI::kObjectV))
                                .transpose();
  s.x_hat += flight::nav_burn<double>(s.x_hat, dv_com);
  s.P_hat.block<3, 3>(NI::kRelV, NI::kRelV) +=
      T_i_lvlh *
      flight::burn_execution_covariance(
          dv_com, options_.sigma_dv_scale, options_.sigma_dv_misalign_rad,
          options_.sigma_dv_bias_m_per_s, options_.sigma_dv_noise_m_per_s) *
      T_i_lvlh.transpose();
  core::ManeuverResult r;
  r.dv_commanded = dv_com;
  r.dv_applied = dv_app;
  return r;
}

VectorXd TranslationalSystem::map_to_nav(const VectorXd& x) const {
  return nav_map<double>(x, options_.dynamics);
}

VectorXd TranslationalSystem::report_truth(const VectorXd& x) const {
  return truth::truth_relative_lvlh<double>(x, truth_params_);
}

VectorXd TranslationalSystem::report_nav(const VectorXd& x_hat) const {
  return flight::nav_relative_lvlh<double>(x_hat);
}

/// The closed-loop functions of core/closed_loop_functions.hpp, on any scalar, at time t_s
/// (no continuous control or inertial sensor: n_u = n_y = 0).
struct TranslationalSystem::Functions {
  Functions(const TranslationalSystem& system, double t)
      : s(system), t_s(t), T_cam(system.camera_frame(t)) {
    range_angles.add_vector("range_angles", 3);
  }
  const TranslationalSystem& s;
  double t_s = 0.0;
  Matrix3d T_cam;  ///< camera axes from LVLH at t_s
  core::StateLayout range_angles;

  const core::StateLayout& truth_layout() const { return s.truth_layout(); }
  const core::StateLayout& nav_layout() const { return s.nav_layout(); }
  const core::StateLayout& report_layout() const { return s.report_layout(); }
  int command_size() const { return 0; }
  int inertial_size() const { return 0; }
  int dv_command_size(int) const { return 3; }
  int dv_noise_size(int) const { return 3; }

  template <typename T>
  VecX<T> truth_rate(const VecX<T>& x, const VecX<T>& /*u*/) const {
    return truth::translational_truth_rate<T>(x, s.truth_params_);
  }
  template <typename T>
  VecX<T> inertial_measurement(const VecX<T>& /*x*/) const {
    return VecX<T>(0);
  }
  template <typename T>
  VecX<T> control(const VecX<T>& /*xh*/, const VecX<T>& /*y*/) const {
    return VecX<T>(0);
  }
  template <typename T>
  VecX<T> nav_rate(const VecX<T>& xh, const VecX<T>& /*u*/, const VecX<T>& /*y*/) const {
    return flight::nav_rate<T>(xh, s.nav_params_);
  }

  const core::StateLayout& measurement_layout(int /*sensor*/) const { return range_angles; }
  template <typename T>
  VecX<T> measurement(int /*sensor*/, const VecX<T>& x) const {
    return truth::translational_measurement<T>(x, T_cam, s.truth_params_);
  }
  template <typename T>
  VecX<T> nav_measurement(int /*sensor*/, const VecX<T>& xh) const {
    return flight::nav_measurement<T>(xh, T_cam);
  }

  template <typename T>
  VecX<T> dv_command(int maneuver, const VecX<T>& xh) const {
    const TranslationalManeuverOptions& mo =
        s.options_.maneuvers.at(static_cast<std::size_t>(maneuver));
    return VecX<T>(flight::guidance_dv<T>(xh, t_s, mo.guidance, s.nav_params_));
  }
  template <typename T>
  VecX<T> impulse(int /*maneuver*/, const VecX<T>& x, const VecX<T>& du, const VecX<T>& dw) const {
    return truth::translational_burn<T>(x, Vec3<T>(du), Vec3<T>(dw), s.truth_params_);
  }
  template <typename T>
  VecX<T> applied_dv(int /*maneuver*/, const VecX<T>& x, const VecX<T>& du,
                     const VecX<T>& dw) const {
    return VecX<T>(truth::translational_applied_dv<T>(x, Vec3<T>(du), Vec3<T>(dw)));
  }
  template <typename T>
  VecX<T> nav_impulse(int /*maneuver*/, const VecX<T>& xh, const VecX<T>& du) const {
    return flight::nav_burn<T>(xh, Vec3<T>(du));
  }
  MatrixXd dv_noise_covariance(int /*maneuver*/) const {
    const double sw = s.truth_sigma_.sigma_dv_noise_m_per_s;
    return sw * sw * MatrixXd::Identity(3, 3);
  }

  template <typename T>
  VecX<T> nav_map(const VecX<T>& x) const {
    return systems::nav_map<T>(x, s.options_.dynamics);
  }
  template <typename T>
  VecX<T> report_truth(const VecX<T>& x) const {
    return VecX<T>(truth::truth_relative_lvlh<T>(x, s.truth_params_));
  }
  template <typename T>
  VecX<T> report_nav(const VecX<T>& xh) const {
    return VecX<T>(flight::nav_relative_lvlh<T>(xh));
  }
};

core::ContinuousJacobians TranslationalSystem::continuous_jacobians(
    const core::ClosedLoopState& ref, core::JacobianSource source) const {
  core::ContinuousJacobians J;
  if (source == core::JacobianSource::kAutodiff) {
    J = core::derive_continuous_jacobians(Functions(*this, ref.t_s), ref);
  } else {
    J.F_x = truth::translational_truth_rate_jacobian(ref.x, truth_params_);
    J.F_hat_xhat = flight::nav_rate_jacobian(ref.x_hat, nav_params_);
    J.F_u = MatrixXd::Zero(TI::kSize, 0);
    J.G_hat_xhat = MatrixXd::Zero(0, NI::kSize);
    J.F_hat_u = MatrixXd::Zero(NI::kSize, 0);
    J.F_hat_y = MatrixXd::Zero(NI::kSize, 0);
    J.C_x = MatrixXd::Zero(0, TI::kSize);
  }
  J.S_w = process_psd_truth();
  J.S_eta = MatrixXd::Zero(0, 0);
  J.C_hat_xhat = MatrixXd::Zero(0, NI::kSize);
  J.S_hat_w = process_psd_nav();
  J.S_hat_eta = MatrixXd::Zero(0, 0);
  return J;
}

core::MeasurementJacobians TranslationalSystem::measurement_jacobians(
    const core::ClosedLoopState& ref, int sensor, core::JacobianSource source) const {
  core::MeasurementJacobians J;
  if (source == core::JacobianSource::kAutodiff) {
    core::derive_measurement_jacobians(Functions(*this, ref.t_s), ref, sensor, J);
  } else {
    const Matrix3d T_cam = camera_frame(ref.t_s);
    J.H_x = truth::translational_measurement_jacobian(ref.x, T_cam, truth_params_);
    J.H_hat_xhat = flight::nav_measurement_jacobian(ref.x_hat, T_cam);
  }
  const auto noise = [](const TranslationalOptions& o) -> MatrixXd {
    return Eigen::Vector3d(o.sigma_range_noise_m * o.sigma_range_noise_m,
                           o.sigma_angle_noise * o.sigma_angle_noise,
                           o.sigma_angle_noise * o.sigma_angle_noise)
        .asDiagonal();
  };
  J.R_nu = noise(truth_sigma_);
  J.R_hat_nu = noise(options_);
  if (!core::kalman_gain(ref.P_hat, J.H_hat_xhat, J.R_hat_nu, J.K_hat)) {
    J.K_hat = MatrixXd::Zero(NI::kSize, 3);
  }
  return J;
}

core::ManeuverJacobians TranslationalSystem::maneuver_jacobians(const core::ClosedLoopState& ref,
                                                                int maneuver,
                                                                core::JacobianSource source) const {
  if (source == core::JacobianSource::kAutodiff) {
    return core::derive_maneuver_jacobians(Functions(*this, ref.t_s), ref, maneuver);
  }
  const TranslationalManeuverOptions& mo =
      options_.maneuvers.at(static_cast<std::size_t>(maneuver));
  const Vector3d dv_com = flight::guidance_dv<double>(ref.x_hat, ref.t_s, mo.guidance, nav_params_);
  core::ManeuverJacobians J;
  J.DeltaG_hat_xhat = flight::guidance_dv_jacobian(ref.x_hat, ref.t_s, mo.guidance, nav_params_);
  const truth::TranslationalBurnJacobians B =
      truth::translational_burn_jacobians(ref.x, dv_com, truth_params_);
  J.D_x = B.D_x;
  J.D_du = B.D_du;
  const flight::NavBurnJacobians NB = flight::nav_burn_jacobians(ref.x_hat, dv_com);
  J.D_hat_xhat = NB.D_hat_xhat;
  J.D_hat_du = NB.D_hat_du;
  const double sw2 = truth_sigma_.sigma_dv_noise_m_per_s * truth_sigma_.sigma_dv_noise_m_per_s;
  J.D_hat_dy = MatrixXd::Zero(NI::kSize, 0);
  J.DeltaC_x = MatrixXd::Zero(0, TI::kSize);
  J.S_dw = sw2 * (B.D_w * B.D_w.transpose());
  J.S_deta = MatrixXd::Zero(0, 0);
  J.dv_com_xhat = J.DeltaG_hat_xhat;
  J.dv_app_x = B.dv_app_x;
  J.dv_app_xhat = B.dv_app_du * J.DeltaG_hat_xhat;
  J.dv_app_noise = sw2 * (B.dv_app_w * B.dv_app_w.transpose());
  return J;
}

MatrixXd TranslationalSystem::nav_map_jacobian(const core::ClosedLoopState& ref,
                                               core::JacobianSource source) const {
  if (source == core::JacobianSource::kAutodiff ||
      options_.dynamics == truth::TranslationalDynamics::kCw) {
    // kCw (the exact-test truth): the map goes through the LVLH-to-inertial conversion, whose
    // partials only autodiff provides; no filter-consistency claim rests on that mode.
    return core::derive_nav_map_jacobian(Functions(*this, ref.t_s), ref);
  }
  // x̂ = [r_o; v_o; r_c − r_o; v_c − v_o; biases]: constant.
  MatrixXd M = MatrixXd::Zero(NI::kSize, TI::kSize);
  M.block<6, 6>(NI::kObjectR, TI::kObjectR).setIdentity();
  M.block<6, 6>(NI::kRelR, TI::kChaserR).setIdentity();
  M.block<6, 6>(NI::kRelR, TI::kObjectR) = -MatrixXd::Identity(6, 6);
  M(NI::kRangeBias, TI::kRangeBias) = 1.0;
  M(NI::kAngleBias, TI::kAngleBias) = 1.0;
  M(NI::kAngleBias + 1, TI::kAngleBias + 1) = 1.0;
  return M;
}

core::ReportJacobians TranslationalSystem::report_jacobians(const core::ClosedLoopState& ref,
                                                            core::JacobianSource source) const {
  if (source == core::JacobianSource::kAutodiff) {
    return core::derive_report_jacobians(Functions(*this, ref.t_s), ref);
  }
  core::ReportJacobians J;
  J.R_x = truth::truth_relative_lvlh_jacobian(ref.x, truth_params_);
  J.R_hat_xhat = flight::nav_relative_lvlh_jacobian(ref.x_hat);
  return J;
}

// ---------------------------------------------------------------------------------------------
// Second-order terms for LinCov's validity index (docs/validity.md), derived from the closed-loop
// functions (core/closed_loop_functions.hpp) with core::second_order_steps().

std::optional<core::SecondOrderTerms> TranslationalSystem::measurement_second_order(
    const core::ClosedLoopState& ref, int sensor, const core::ArgumentSigmas& sigma) const {
  return core::derive_measurement_second_order(Functions(*this, ref.t_s), ref, sensor,
                                               options_.filter, sigma);
}

std::optional<core::SecondOrderTerms> TranslationalSystem::maneuver_second_order(
    const core::ClosedLoopState& ref, int maneuver, const core::ArgumentSigmas& sigma) const {
  // The command is computed from x̂ by either filter: second order in δx̂.
  return core::derive_dv_command_second_order(Functions(*this, ref.t_s), ref, maneuver,
                                              core::second_order_steps(sigma.dx_hat));
}

std::optional<core::SecondOrderTerms> TranslationalSystem::propagation_second_order(
    const core::ClosedLoopState& ref, const core::ArgumentSigmas& sigma) const {
  // Of the function F_x differentiates: the truth with the control reading its dispersed
  // inertial sensors, x̂ held (the 6-DOF wheel torque from the gyro; none in 3-DOF).
  return core::derive_propagation_second_order(Functions(*this, ref.t_s), ref,
                                               core::second_order_steps(sigma.dx));
}

}  // namespace lincov_mc::systems
