// The closed-loop 6-DOF rendezvous system (rendezvous_system.hpp); derivations and measured
// figures in docs/models/rendezvous_system.md.

#include "lincov_mc/systems/rendezvous_system.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "lincov_mc/core/closed_loop_driver.hpp"
#include "lincov_mc/core/closed_loop_functions.hpp"
#include "lincov_mc/core/frames.hpp"
#include "lincov_mc/core/hessian.hpp"
#include "lincov_mc/core/jacobian_check.hpp"
#include "lincov_mc/core/kalman.hpp"
#include "lincov_mc/core/time_tolerance.hpp"
#include "lincov_mc/flight/measurement_update.hpp"
#include "lincov_mc/systems/event_timeline.hpp"
#include "lincov_mc/truth/rendezvous_checks.hpp"

namespace lincov_mc::systems {

namespace {

using core::Quat;
using core::Vec3;
using core::VecX;
using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using NI = flight::NavIndex;

core::StateLayout additive(int n) {
  core::StateLayout l;
  l.add_vector("y", n);
  return l;
}

core::StateLayout attitude_layout() {
  core::StateLayout l;
  l.add_attitude("q");
  return l;
}

/// A symmetric square root S = L Lᵀ of a PSD 3×3 matrix (eigen-decomposition; zero is fine).
Matrix3d sqrt_psd(const Matrix3d& S) {
  const Eigen::SelfAdjointEigenSolver<Matrix3d> es(S);
  return es.eigenvectors() * es.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
}

/// Rotation matrix taking unit vector a to unit vector b (Rodrigues, vector rotation).
Matrix3d rotation_between(const Vector3d& a, const Vector3d& b) {
  const Vector3d k = a.cross(b);
  const double s = k.norm();
  const double c = a.dot(b);
  if (s < 1e-15) return Matrix3d::Identity();  // aligned (the antiparallel case is not used)
  const Matrix3d K = core::cross_matrix(Vector3d(k / s));
  return Matrix3d::Identity() + s * K + (1.0 - c) * K * K;
}

/// The guidance command Δĝ(x̂, t) of a maneuver, chaser axes (Eqs. 111–112, 113–116).
template <typename T>
Vec3<T> guidance_command(const VecX<T>& xh, double t_s, const RendezvousManeuverOptions& m,
                         double n, const RendezvousProximityOptions& prox) {
  if (m.kind == RendezvousManeuverKind::kProximity) {
    return flight::proximity_dv_command<T>(xh, proximity_path(prox, t_s), prox.control);
  }
  if (m.kind == RendezvousManeuverKind::kCwTarget) {
    return flight::cw_dv_command<T>(xh, t_s, flight::CwTargeting{n, m.t_arrival_s, m.aim_lvlh_m});
  }
  const Vec3<T> r_o = xh.template segment<3>(NI::kOr);
  const Vec3<T> v_o = xh.template segment<3>(NI::kOv);
  const core::RelativeStateLvlh<T> rel = core::relative_state_lvlh(
      r_o, v_o, Vec3<T>(xh.template segment<3>(NI::kCr)), Vec3<T>(xh.template segment<3>(NI::kCv)));
  const Vec3<T> req_i = core::dcm_lvlh_from_inertial(r_o, v_o).transpose() * Vec3<T>(-rel.v_lvlh);
  return flight::dv_command_from_inertial<T>(xh, req_i);
}

/// Report quantities [R^lvlh; V^lvlh; q_c_o] from (r_o, v_o, q_o, r_c, v_c, q_c).
template <typename T>
VecX<T> relative_report(const Vec3<T>& r_o, const Vec3<T>& v_o, const Quat<T>& q_o,
                        const Vec3<T>& r_c, const Vec3<T>& v_c, const Quat<T>& q_c) {
  const core::RelativeStateLvlh<T> rel = core::relative_state_lvlh(r_o, v_o, r_c, v_c);
  VecX<T> out(10);
  out << rel.r_lvlh, rel.v_lvlh, core::quat_multiply(q_c, core::quat_conjugate(q_o));
  return out;
}

/// Records the reference x̂ at step starts (after any event at that time) and before the first
/// event at each event time (for the linearized Kalman filter).
class ReferenceRecorder final : public core::FlightObserver {
 public:
  void before_step(const core::ClosedLoopState& s, double /*t_end_s*/) override {
    step.t.push_back(s.t_s);
    step.x_hat.push_back(s.x_hat);
  }
  void before_measurement(const core::ClosedLoopState& s, int /*sensor*/) override { event_at(s); }
  void before_maneuver(const core::ClosedLoopState& s, int /*maneuver*/) override { event_at(s); }
  RendezvousReference step, event;

 private:
  void event_at(const core::ClosedLoopState& s) {
    if (!event.t.empty() && event.t.back() == s.t_s) return;  // the first event's state
    event.t.push_back(s.t_s);
    event.x_hat.push_back(s.x_hat);
  }
};

}  // namespace

flight::ProximityTrajectoryPoint proximity_path(const RendezvousProximityOptions& p, double t_s) {
  flight::ProximityTrajectoryPoint d;
  const double rho = p.start_range_m - p.speed_m_per_s * (t_s - p.start_t_s);
  if (rho > p.end_range_m) {
    d.r_des_d = rho * p.approach_axis_o;
    d.v_des_d = -p.speed_m_per_s * p.approach_axis_o;  // dρ/dt = −speed
  } else {
    d.r_des_d = p.end_range_m * p.approach_axis_o;  // held at end_range
  }
  return d;
}

namespace {
truth::RendezvousTruthOptions with_aero(truth::RendezvousTruthOptions t, bool aero) {
  t.aerodynamics = aero;
  return t;
}

/// One error-source group: its name, the parameter blocks it owns (truth and navigation
/// blocks of that name prefix) and how its truth inputs are zeroed.
struct RendezvousSource {
  const char* name;
  std::vector<std::string> blocks;
  void (*zero)(truth::RendezvousTruthOptions& t, RendezvousInitialSigma& dispersion);
};

using TruthOptions = truth::RendezvousTruthOptions;
using Sigma = RendezvousInitialSigma;

const std::vector<RendezvousSource>& sources() {
  static const std::vector<RendezvousSource> kSources = {
      {"initial_dispersion", {}, [](TruthOptions&, Sigma& d) { d = Sigma{}; }},
      {"initial_knowledge", {}, [](TruthOptions&, Sigma&) {}},  // knowledge_drawn_
      {"translational_disturbance",
       {},
       [](TruthOptions& t, Sigma&) {
         t.object.accel_psd_m2_per_s3 = 0.0;
         t.chaser.accel_psd_m2_per_s3 = 0.0;
       }},
      {"rotational_disturbance",
       {},
       [](TruthOptions& t, Sigma&) {
         t.object.torque_psd_n2_m2_s.setZero();
         t.chaser.torque_psd_n2_m2_s.setZero();
       }},
      {"gyro_noise", {}, [](TruthOptions& t, Sigma&) { t.gyro_arw_psd_rad2_per_s = 0.0; }},
      {"gyro_bias", {"gyro.b"}, [](TruthOptions& t, Sigma&) { t.gyro_b.sigma = 0.0; }},
      {"gyro_scale_factor", {"gyro.f"}, [](TruthOptions& t, Sigma&) { t.gyro_f.sigma = 0.0; }},
      {"gyro_misalignment", {"gyro.eps"}, [](TruthOptions& t, Sigma&) { t.gyro_eps.sigma = 0.0; }},
      {"star_camera_noise", {}, [](TruthOptions& t, Sigma&) { t.starcam_noise_sigma_rad = 0.0; }},
      {"star_camera_misalignment",
       {"starcam.eps"},
       [](TruthOptions& t, Sigma&) { t.starcam_eps.sigma = 0.0; }},
      {"optical_camera_noise", {}, [](TruthOptions& t, Sigma&) { t.camera_noise_sigma_rad = 0.0; }},
      {"optical_camera_misalignment",
       {"optrk.eps"},
       [](TruthOptions& t, Sigma&) { t.optrk_eps.sigma = 0.0; }},
      {"feature_knowledge",
       {"feature."},
       [](TruthOptions& t, Sigma&) { t.feature_knowledge_sigma_m = 0.0; }},
      {"wheel_noise", {}, [](TruthOptions& t, Sigma&) { t.wheel_noise_psd_n2_m2_s = 0.0; }},
      {"wheel_scale_factor", {"torque.f"}, [](TruthOptions& t, Sigma&) { t.torque_f.sigma = 0.0; }},
      {"wheel_misalignment",
       {"torque.eps"},
       [](TruthOptions& t, Sigma&) { t.torque_eps.sigma = 0.0; }},
      {"wheel_bias", {"torque.b"}, [](TruthOptions& t, Sigma&) { t.torque_b.sigma = 0.0; }},
      {"thruster_noise", {}, [](TruthOptions& t, Sigma&) { t.dv_noise_sigma_m_per_s = 0.0; }},
      {"thruster_scale_factor", {"dv.f"}, [](TruthOptions& t, Sigma&) { t.dv_f.sigma = 0.0; }},
      {"thruster_misalignment", {"dv.eps"}, [](TruthOptions& t, Sigma&) { t.dv_eps.sigma = 0.0; }},
      {"thruster_bias", {"dv.b"}, [](TruthOptions& t, Sigma&) { t.dv_b.sigma = 0.0; }},
      {"atmosphere",
       {"atm."},
       [](TruthOptions& t, Sigma&) {
         t.atm_b_hs.sigma = 0.0;
         t.atm_b_rho0.sigma = 0.0;
       }},
      {"aerodynamics",
       {"aero_o.", "aero_c."},
       [](TruthOptions& t, Sigma&) {
         for (truth::RendezvousVehicle* v : {&t.object, &t.chaser}) {
           for (truth::MarkovStats* m : {&v->b_cd, &v->b_area, &v->f_cp, &v->eps_cp, &v->b_cp}) {
             m->sigma = 0.0;
           }
         }
       }},
  };
  return kSources;
}

/// The source owning parameter block `block` (by name prefix), or −1.
int source_of_block(const std::string& block) {
  const std::vector<RendezvousSource>& s = sources();
  for (std::size_t g = 0; g < s.size(); ++g) {
    for (const std::string& prefix : s[g].blocks) {
      if (block.rfind(prefix, 0) == 0) return static_cast<int>(g);
    }
  }
  return -1;
}

int source_index(const char* name) {
  const std::vector<RendezvousSource>& s = sources();
  for (std::size_t g = 0; g < s.size(); ++g) {
    if (std::string(s[g].name) == name) return static_cast<int>(g);
  }
  return -1;
}
}  // namespace

const std::vector<std::string>& rendezvous_error_sources() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> names;
    for (const RendezvousSource& s : sources()) names.emplace_back(s.name);
    return names;
  }();
  return kNames;
}

std::unique_ptr<core::ClosedLoopSystem> RendezvousSystem::only_source(int group) const {
  if (group < 0 || group >= static_cast<int>(sources().size())) {
    throw std::out_of_range("rendezvous_6dof has no error source " + std::to_string(group));
  }
  RendezvousOptions o = options_;
  o.only_source = group;
  return std::unique_ptr<core::ClosedLoopSystem>(new RendezvousSystem(o, this));
}

RendezvousSystem::RendezvousSystem(const RendezvousOptions& options)
    : RendezvousSystem(options, nullptr) {}

RendezvousSystem::RendezvousSystem(const RendezvousOptions& options,
                                   const RendezvousSystem* reference)
    : options_(options),
      truth_options_(options.truth),
      dispersion_(options.dispersion),
      truth_(with_aero(
          [&] {
            const int keep = options.only_source;
            if (keep < -1 || keep >= static_cast<int>(sources().size())) {
              throw std::invalid_argument("RendezvousSystem: no error source " +
                                          std::to_string(keep));
            }
            for (std::size_t g = 0; g < sources().size(); ++g) {
              if (keep >= 0 && static_cast<int>(g) != keep) {
                sources()[g].zero(truth_options_, dispersion_);
              }
            }
            return truth_options_;
          }(),
          options.truth_aerodynamics)),
      nav_map_(truth_.layout()) {
  static std::atomic<std::uint64_t> instances{0};
  instance_id_ = ++instances;
  const RendezvousOptions& o = options_;
  {
    // The knowledge errors drawn: the vehicle states' with initial_knowledge, each parameter
    // block's with its source.
    const core::StateLayout& nav = flight::rendezvous_nav_layout();
    knowledge_drawn_ = VectorXd::Ones(nav.error_size());
    if (o.only_source >= 0) {
      const int knowledge = source_index("initial_knowledge");
      for (const core::StateBlock& b : nav.blocks()) {
        const int g =
            b.error_offset < flight::NavIndex::eParams ? knowledge : source_of_block(b.name);
        if (g != o.only_source) knowledge_drawn_.segment(b.error_offset, b.error_size).setZero();
      }
    }
  }
  if (!(o.control_step_s > 0.0)) {
    throw std::invalid_argument("RendezvousSystem: control_step_s must be > 0");
  }
  const double a = o.truth.gravity.radius + o.altitude_m;
  mean_motion_ = o.guidance_mean_motion > 0.0 ? o.guidance_mean_motion
                                              : core::mean_motion(o.truth.gravity.mu, a);
  report_.add_vector("rel.r", 3).add_vector("rel.v", 3).add_attitude("rel.q");
  {
    truth::RendezvousContinuousJacobians tj =
        truth_.continuous_jacobians(truth_.layout().zero_value(), Vector3d::Zero());
    noise_psd_ = std::move(tj.S_noise);
    continuous_noise_.S_w = std::move(tj.S_w);
    continuous_noise_.S_eta = truth_.gyro_noise_psd();
  }
  {
    const truth::RendezvousOffsets& e = truth_.error_offsets();
    const Matrix3d I_o_inv = o.truth.object.inertia_kg_m2.inverse();
    const Matrix3d I_c_inv = o.truth.chaser.inertia_kg_m2.inverse();
    const Matrix3d ident = Matrix3d::Identity();
    struct Pair {
      const char* noise;
      int pos, vel;
      const Matrix3d* inv_inertia;
    };
    const Pair pairs[4] = {{"object.accel", e.r_o, e.v_o, &ident},
                           {"object.torque", e.q_o, e.w_o, &I_o_inv},
                           {"chaser.accel", e.r_c, e.v_c, &ident},
                           {"chaser.torque", e.q_c, e.w_c, &I_c_inv}};
    for (int p = 0; p < 4; ++p) {
      const core::StateBlock& nb = truth_.noise_layout().block(pairs[p].noise);
      const Matrix3d S = noise_psd_.block<3, 3>(nb.error_offset, nb.error_offset);
      NoisePair& np = noise_pairs_[static_cast<std::size_t>(p)];
      np.pos = pairs[p].pos;
      np.vel = pairs[p].vel;
      np.L = sqrt_psd(*pairs[p].inv_inertia * S * pairs[p].inv_inertia->transpose());
    }
  }

  std::vector<TimedManeuver> burns;
  maneuvers_ = o.maneuvers;
  const RendezvousProximityOptions& prox = o.proximity;
  if (prox.interval_s > 0.0) {
    // A Δv every interval from the start while the path still moves (RendezvousProximityOptions).
    for (long k = 0;; ++k) {
      const double t = prox.start_t_s + static_cast<double>(k) * prox.interval_s;
      if (!(t < prox.end_t_s - core::kTimeTolerance_s &&
            t <= o.duration_s + core::kTimeTolerance_s))
        break;
      if (!(t > 0.0)) continue;  // a run that starts on the path: its first burn is at interval
      RendezvousManeuverOptions mo;
      mo.name = "proximity_" + std::to_string(k);
      mo.t_s = t;
      mo.kind = RendezvousManeuverKind::kProximity;
      maneuvers_.push_back(std::move(mo));
    }
  }
  for (const RendezvousManeuverOptions& mo : maneuvers_) {
    if (mo.kind == RendezvousManeuverKind::kCwTarget && !(mo.t_arrival_s > mo.t_s)) {
      throw std::invalid_argument("RendezvousSystem: maneuver '" + mo.name +
                                  "' has t_arrival_s not after its burn time");
    }
    // The proximity burns have no key times of their own (122 of them in Example B).
    burns.push_back({mo.name, mo.t_s, mo.kind != RendezvousManeuverKind::kProximity});
  }
  std::vector<NamedTime> key_times;
  for (const auto& [name, t] : o.key_times) key_times.push_back({name, t});
  timeline_ = make_event_timeline(
      "RendezvousSystem", o.duration_s, o.covariance_step_s, o.output_interval_s,
      {{"star_camera", o.star_camera_interval_s}, {"optical_camera", o.optical_camera_interval_s}},
      burns, key_times);
  if (o.filter == core::FilterMode::kReference && reference != nullptr) {
    reference_steps_ = reference->reference_steps_;
    reference_events_ = reference->reference_events_;
  } else if (o.filter == core::FilterMode::kReference) {
    // The reference flight (EKF and LKF coincide on it: x̂ = x̂̄) gives the linearization points.
    ReferenceRecorder rec;
    core::ClosedLoopState s = reference_initial_state();
    core::fly(*this, s, nullptr, rec);
    reference_steps_ = std::move(rec.step);
    reference_events_ = std::move(rec.event);
  }
}

std::vector<std::string> RendezvousSystem::noise_streams() const {
  return {"process", "gyro", "star_camera", "optical_camera", "burn"};
}

std::vector<std::string> RendezvousSystem::dv_labels() const {
  return {"chaser_x", "chaser_y", "chaser_z"};
}

const VectorXd& RendezvousSystem::linearization_point(const core::ClosedLoopState& s,
                                                      bool step) const {
  const RendezvousReference& r = step ? reference_steps_ : reference_events_;
  const auto it = std::lower_bound(r.t.begin(), r.t.end(), s.t_s - core::kTimeTolerance_s);
  if (it == r.t.end() || std::abs(*it - s.t_s) > core::kTimeTolerance_s)
    return s.x_hat;  // EKF (or no reference)
  return r.x_hat[static_cast<std::size_t>(it - r.t.begin())];
}

core::ClosedLoopState RendezvousSystem::reference_initial_state() const {
  const RendezvousOptions& o = options_;
  const truth::RendezvousOffsets& v = truth_.value_offsets();
  const core::InertialState<double> obj =
      core::circular_orbit_state(o.truth.gravity.mu, o.truth.gravity.radius + o.altitude_m,
                                 o.inclination_rad, o.raan_rad, o.arg_latitude_rad);
  const Matrix3d T_lvlh_i = core::dcm_lvlh_from_inertial(obj.r_i, obj.v_i);
  const core::InertialState<double> ch =
      core::chaser_from_relative_lvlh(obj.r_i, obj.v_i, o.r0_lvlh_m, o.v0_lvlh_m_per_s);
  VectorXd x = truth_.layout().zero_value();
  x.segment<3>(v.r_o) = obj.r_i;
  x.segment<3>(v.v_o) = obj.v_i;
  const Matrix3d T_o_i = core::rotvec_to_dcm(o.object_attitude_lvlh_rotvec_rad) * T_lvlh_i;
  x.segment<4>(v.q_o) = core::dcm_to_quat(T_o_i);
  x.segment<3>(v.w_o) =
      T_o_i * core::orbit_rate_inertial(obj.r_i, obj.v_i) + o.object_rate_wrt_lvlh_rad_per_s;
  x.segment<3>(v.r_c) = ch.r_i;
  x.segment<3>(v.v_c) = ch.v_i;
  // The chaser points its camera boresight at the object (Eq. 118) with the LOS rate (Eq. 119).
  const Vector3d rho = obj.r_i - ch.r_i;
  const Vector3d rho_dot = obj.v_i - ch.v_i;
  const Vector3d b = o.control.boresight_c.normalized();
  const Matrix3d T_c_i = rotation_between(Vector3d(T_lvlh_i * rho.normalized()), b) * T_lvlh_i;
  x.segment<4>(v.q_c) = core::dcm_to_quat(T_c_i);
  x.segment<3>(v.w_c) = T_c_i * (rho.cross(rho_dot) / rho.squaredNorm());
  core::ClosedLoopState s;
  s.t_s = 0.0;
  s.x = x;
  s.x_hat = map_to_nav(x);
  s.P_hat = flight_initial_covariance();
  s.discrete = flight::zero_update_counters(timeline().sensor_names.size());  // counter_names()
  return s;
}

namespace {
/// Covariance of (r_o, v_o, r_c, v_c) inertial from σ of the object (per LVLH axis) and of the
/// relative LVLH state, independent; first-order map through chaser_from_relative_lvlh().
MatrixXd vehicles_covariance(const VectorXd& xbar12, const RendezvousInitialSigma& s) {
  const Vector3d r_o = xbar12.segment<3>(0);
  const Vector3d v_o = xbar12.segment<3>(3);
  return core::object_chaser_covariance_inertial(
      r_o, v_o, xbar12.segment<3>(6), xbar12.segment<3>(9),
      core::object_and_relative_lvlh_covariance(r_o, v_o, s.object_r_m, s.object_v_m_per_s,
                                                s.rel_r_m, s.rel_v_m_per_s));
}

/// Places the 12×12 (r_o, v_o, r_c, v_c) covariance at the given error offsets of P.
void place_vehicles(MatrixXd& P, const MatrixXd& V, const int (&offsets)[4]) {
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      P.block<3, 3>(offsets[i], offsets[j]) = V.block<3, 3>(3 * i, 3 * j);
    }
  }
}
}  // namespace

MatrixXd RendezvousSystem::initial_dispersion_covariance() const {
  const core::ClosedLoopState s0 = reference_initial_state();
  const truth::RendezvousOffsets& v = truth_.value_offsets();
  const truth::RendezvousOffsets& e = truth_.error_offsets();
  VectorXd xbar(12);
  xbar << s0.x.segment<3>(v.r_o), s0.x.segment<3>(v.v_o), options_.r0_lvlh_m,
      options_.v0_lvlh_m_per_s;
  const int n = truth_.layout().error_size();
  MatrixXd D = MatrixXd::Zero(n, n);
  place_vehicles(D, vehicles_covariance(xbar, dispersion_), {e.r_o, e.v_o, e.r_c, e.v_c});
  const RendezvousInitialSigma& d = dispersion_;
  for (int i = 0; i < 3; ++i) {
    D(e.q_o + i, e.q_o + i) = d.object_theta_rad * d.object_theta_rad;
    D(e.w_o + i, e.w_o + i) = d.object_w_rad_per_s * d.object_w_rad_per_s;
    D(e.q_c + i, e.q_c + i) = d.chaser_theta_rad * d.chaser_theta_rad;
    D(e.w_c + i, e.w_c + i) = d.chaser_w_rad_per_s * d.chaser_w_rad_per_s;
  }
  const VectorXd& sp = truth_.parameter_sigma();
  for (int i = 0; i < truth_.parameter_count(); ++i) D(e.params + i, e.params + i) = sp(i) * sp(i);
  core::symmetrize(D);
  return D;
}

MatrixXd RendezvousSystem::initial_knowledge_covariance() const {
  MatrixXd P = flight_initial_covariance();
  if (options_.only_source >= 0) {
    P = knowledge_drawn_.asDiagonal() * P * knowledge_drawn_.asDiagonal();
  }
  return P;
}

MatrixXd RendezvousSystem::flight_initial_covariance() const {
  const core::InertialState<double> obj = core::circular_orbit_state(
      options_.truth.gravity.mu, options_.truth.gravity.radius + options_.altitude_m,
      options_.inclination_rad, options_.raan_rad, options_.arg_latitude_rad);
  VectorXd xbar(12);
  xbar << obj.r_i, obj.v_i, options_.r0_lvlh_m, options_.v0_lvlh_m_per_s;
  MatrixXd P = MatrixXd::Zero(NI::kErrorSize, NI::kErrorSize);
  place_vehicles(P, vehicles_covariance(xbar, options_.knowledge),
                 {NI::eOr, NI::eOv, NI::eCr, NI::eCv});
  const RendezvousInitialSigma& k = options_.knowledge;
  for (int i = 0; i < 3; ++i) {
    P(NI::eOth + i, NI::eOth + i) = k.object_theta_rad * k.object_theta_rad;
    P(NI::eOw + i, NI::eOw + i) = k.object_w_rad_per_s * k.object_w_rad_per_s;
    P(NI::eCth + i, NI::eCth + i) = k.chaser_theta_rad * k.chaser_theta_rad;
  }
  for (int i = 0; i < NI::kNumParams; ++i) {
    const double s = options_.nav.sigma[static_cast<std::size_t>(i)];
    P(NI::eParams + i, NI::eParams + i) = s * s;
  }
  core::symmetrize(P);
  return P;
}

namespace {

/// propagate()'s buffers, one set per thread (a system is shared by the Monte Carlo's workers):
/// sized at a thread's first step, so the steps after allocate nothing.
struct PropagateBuffers {
  VectorXd x_hat_lin, w_zero, x0, xs, tangent, k1, k2, k3, k4, x, noise, dx, x_g, x_hat_next;
  VectorXd markov_gain;  ///< √(−σ² expm1(−2h/τ)) per parameter, for markov_gain_of at h
  /// Process draws read per step: the 24 white-noise draws and the Markov parameters' (a random
  /// constant's draw is skipped: drawn by index, so the others keep theirs).
  std::vector<char> noise_needed;
  const void* markov_gain_of = nullptr;  ///< the system (instance_id_) the gains are for
  std::uint64_t markov_gain_id = 0;
  double markov_gain_h = -1.0;
  flight::NavStepBuffers nav;
};

PropagateBuffers& propagate_buffers() {
  thread_local PropagateBuffers b;
  return b;
}

}  // namespace

void RendezvousSystem::propagate(core::ClosedLoopState& s, double t_end_s,
                                 core::RandomDraws* draws) const {
  const double dt = t_end_s - s.t_s;
  if (!(dt > 0.0)) return;
  const core::StateLayout& layout = truth_.layout();
  const core::StateLayout& nl = truth_.noise_layout();
  const truth::RendezvousOffsets& v = truth_.value_offsets();
  const truth::RendezvousOffsets& e = truth_.error_offsets();
  PropagateBuffers& b = propagate_buffers();
  b.x_hat_lin = linearization_point(s, true);  // a copy: s.x_hat changes below
  if (b.w_zero.size() != nl.error_size()) b.w_zero = VectorXd::Zero(nl.error_size());
  const int n_p = truth_.parameter_count();
  const int n_sub = std::max(1, static_cast<int>(std::ceil(dt / options_.control_step_s - 1e-9)));
  const double h = dt / n_sub;
  if (draws != nullptr &&
      (h != b.markov_gain_h || b.markov_gain_of != this || b.markov_gain_id != instance_id_)) {
    // Markov parameters' exact discrete noise over h (Eq. 56): σ √(1 − e^(−2h/τ)).
    const VectorXd& tau = truth_.parameter_tau_s();
    const VectorXd& sig = truth_.parameter_sigma();
    b.markov_gain.resize(n_p);
    for (int i = 0; i < n_p; ++i) {
      b.markov_gain(i) =
          std::isinf(tau(i)) ? 0.0 : std::sqrt(-sig(i) * sig(i) * std::expm1(-2.0 * h / tau(i)));
    }
    b.noise_needed.assign(static_cast<std::size_t>(24 + n_p), 1);
    for (int i = 0; i < n_p; ++i) {
      if (std::isinf(tau(i))) b.noise_needed[static_cast<std::size_t>(24 + i)] = 0;
    }
    b.markov_gain_h = h;
    b.markov_gain_of = this;
    b.markov_gain_id = instance_id_;
  }
  Vector3d omega_sum = Vector3d::Zero();
  for (int k = 0; k < n_sub; ++k) {
    b.x0 = s.x;
    const VectorXd& x0 = b.x0;
    // Flight software: wheel torque from x̂ and the gyro's rate output (Eq. 117), held over h.
    const Vector3d torque =
        flight::attitude_torque_command<double>(s.x_hat, truth_.gyro<double>(x0), options_.control);
    // Truth: RK4 of the value rate (Eqs. 47–56) with the torque held, quaternions renormalised.
    truth_.rate_into<double>(x0, torque, b.w_zero, b.tangent, b.k1);
    b.xs = x0 + 0.5 * h * b.k1;
    truth_.rate_into<double>(b.xs, torque, b.w_zero, b.tangent, b.k2);
    b.xs = x0 + 0.5 * h * b.k2;
    truth_.rate_into<double>(b.xs, torque, b.w_zero, b.tangent, b.k3);
    b.xs = x0 + h * b.k3;
    truth_.rate_into<double>(b.xs, torque, b.w_zero, b.tangent, b.k4);
    VectorXd& x = b.x;
    x = x0 + (h / 6.0) * (b.k1 + 2.0 * b.k2 + 2.0 * b.k3 + b.k4);
    for (const int q : {v.q_o, v.q_c}) {
      x.segment<4>(q) = core::quat_normalized(Quat<double>(x.segment<4>(q)));
    }
    if (draws != nullptr) {
      // White accelerations and torques as double integrators (exact discrete covariance
      // S [[h³/3, h²/2], [h²/2, h]]); Markov parameters by their exact discrete noise.
      b.noise.resize(24 + n_p);
      draws->normal_into_needed(kStreamProcess, b.noise, b.noise_needed);
      const VectorXd& n = b.noise;
      b.dx.setZero(layout.error_size());
      VectorXd& dx = b.dx;
      const double a11 = std::sqrt(h * h * h / 3.0);
      const double a21 = 0.5 * std::sqrt(3.0 * h);
      const double a22 = 0.5 * std::sqrt(h);
      for (int p = 0; p < 4; ++p) {
        const NoisePair& np = noise_pairs_[static_cast<std::size_t>(p)];
        // two independent 3-vectors per pair: n(3p..), n(12 + 3p..)
        const Vector3d m1 = n.segment<3>(3 * p);
        const Vector3d m2 = n.segment<3>(12 + 3 * p);
        dx.segment<3>(np.pos) += np.L * (a11 * m1);
        dx.segment<3>(np.vel) += np.L * (a21 * m1 + a22 * m2);
      }
      for (int i = 0; i < n_p; ++i) {
        if (std::isinf(truth_.parameter_tau_s()(i))) continue;
        dx(e.params + i) += b.markov_gain(i) * n(24 + i);
      }
      layout.plus_in_place(x, dx);
    }
    // Gyro delta-angle output over h (rate-integrating gyro): the chaser's rotation over the
    // period, through the gyro's scale factor, misalignment and bias (Eq. 74), plus ARW.
    b.x_g = x0;
    b.x_g.segment<3>(v.w_c) = core::quat_to_rotvec(core::quat_multiply(
                                  Quat<double>(x.segment<4>(v.q_c)),
                                  core::quat_conjugate(Quat<double>(x0.segment<4>(v.q_c))))) /
                              h;
    s.x.swap(b.x);  // s.x = x; b.x keeps its buffer (the old s.x, overwritten next step)
    Vector3d omega_meas = truth_.gyro<double>(b.x_g);
    if (draws != nullptr) {
      Vector3d arw;
      draws->normal_into(kStreamGyro, arw);
      omega_meas += std::sqrt(truth_options_.gyro_arw_psd_rad2_per_s / h) * arw;
    }
    flight::propagate_nav_state_into(s.x_hat, omega_meas, h, options_.nav, b.nav, b.x_hat_next);
    s.x_hat.swap(b.x_hat_next);
    omega_sum += h * omega_meas;
    s.t_s += h;
  }
  s.t_s = t_end_s;
  flight::propagate_nav_covariance_in_place(s.P_hat, b.x_hat_lin, Vector3d(omega_sum / dt), dt,
                                            options_.nav);
}

void RendezvousSystem::measure_and_update(core::ClosedLoopState& s, int sensor,
                                          core::RandomDraws* draws) const {
  const VectorXd xl = linearization_point(s, false);
  const bool lkf = options_.filter == core::FilterMode::kReference;
  const core::StateLayout& nav = flight::rendezvous_nav_layout();
  VectorXd r;
  MatrixXd H;
  MatrixXd R;
  // The measurement (truth and noise) and, for the iterated EKF, its residual and sensitivity
  // at any navigation state (flight::MeasurementAt).
  flight::MeasurementAt at;
  Quat<double> q_meas;
  std::vector<Eigen::Vector2d> z_opt;
  std::vector<Vector3d> r_feat;
  if (sensor == kSensorStarCamera) {
    q_meas = truth_.star_camera<double>(s.x);
    if (draws != nullptr) {
      const Vector3d nu =
          truth_options_.starcam_noise_sigma_rad * Vector3d(draws->normal(kStreamStarCamera, 3));
      q_meas = core::quat_multiply(core::delta_quat(nu), q_meas);
    }
    const double sr = options_.nav.sigma_starcam_rad;
    R = sr * sr * MatrixXd::Identity(3, 3);
    at = [&](const VectorXd& x, VectorXd& r_x, MatrixXd& H_x) {
      H_x = flight::star_camera_jacobian(x, options_.nav);
      r_x = flight::star_camera_residual(x, q_meas, options_.nav);
    };
  } else {
    const int K = truth_.camera_targets();
    for (int k = 0; k < K; ++k) {
      r_feat.push_back(
          options_.truth.features.empty()
              ? Vector3d::Zero()
              : Vector3d(options_.truth.features[static_cast<std::size_t>(k)].position_object_m));
      Eigen::Vector2d z = truth_.optical_camera<double>(s.x, k);
      if (draws != nullptr) {
        z += truth_options_.camera_noise_sigma_rad *
             Eigen::Vector2d(draws->normal(kStreamOpticalCamera, 2));
      }
      z_opt.push_back(z);
    }
    const double so = options_.nav.sigma_optrk;
    R = so * so * MatrixXd::Identity(2 * K, 2 * K);
    at = [&, K](const VectorXd& x, VectorXd& r_x, MatrixXd& H_x) {
      r_x.resize(2 * K);
      H_x.resize(2 * K, NI::kErrorSize);
      for (int k = 0; k < K; ++k) {
        const std::size_t ku = static_cast<std::size_t>(k);
        H_x.middleRows(2 * k, 2) = flight::optical_jacobian(x, r_feat[ku], options_.nav);
        r_x.segment<2>(2 * k) =
            z_opt[ku] - flight::optical_prediction<double>(x, r_feat[ku], options_.nav);
      }
    };
  }
  if (options_.filter == core::FilterMode::kIekf) {
    // Gauss–Newton iterations in error coordinates about x̂⁻, gated on the first residual as
    // the EKF (flight::iterated_update(); docs/models/flight.md, "Iterated update").
    const flight::UpdateOutcome out = flight::iterated_update(
        nav, s.x_hat, s.P_hat, at, R, options_.nav.gate_probability, options_.iekf_iterations);
    flight::count_update(s.discrete, sensor, out);
    return;
  }
  if (sensor == kSensorStarCamera) {
    H = flight::star_camera_jacobian(xl, options_.nav);
    r = flight::star_camera_residual(lkf ? xl : s.x_hat, q_meas, options_.nav);
    if (lkf) r -= H * nav.minus(s.x_hat, xl);
  } else {
    const int K = truth_.camera_targets();
    r.resize(2 * K);
    H.resize(2 * K, NI::kErrorSize);
    for (int k = 0; k < K; ++k) {
      const std::size_t ku = static_cast<std::size_t>(k);
      const MatrixXd Hk = flight::optical_jacobian(xl, r_feat[ku], options_.nav);
      Eigen::Vector2d z_hat =
          flight::optical_prediction<double>(lkf ? xl : s.x_hat, r_feat[ku], options_.nav);
      if (lkf) z_hat += Hk * nav.minus(s.x_hat, xl);
      r.segment<2>(2 * k) = z_opt[ku] - z_hat;
      H.middleRows(2 * k, 2) = Hk;
    }
  }
  // The EKF applies K r at x̂ (multiplicative attitude update, Eq. 102). The linearized filter
  // keeps its estimate as a deviation from the reference, δx̂ = x̂ ⊖ x̂̄, and updates that deviation
  // linearly, δx̂⁺ = δx̂ + K r (docs/models/rendezvous_system.md, "The linearized filter"):
  // composing the correction at x̂ instead would add the cross term ½ K r × δθ̂ of the attitude
  // composition, second order in the reference deviation.
  VectorXd x_upd = s.x_hat;
  const flight::UpdateOutcome out =
      flight::gated_update(nav, x_upd, s.P_hat, r, H, R, options_.nav.gate_probability);
  if (lkf && out.accepted) {
    s.x_hat = nav.plus(xl, VectorXd(nav.minus(s.x_hat, xl) + nav.minus(x_upd, s.x_hat)));
  } else {
    s.x_hat = x_upd;
  }
  flight::count_update(s.discrete, sensor, out);
}

Vector3d RendezvousSystem::dv_command(const VectorXd& x_hat, double t_s, int maneuver) const {
  return guidance_command<double>(x_hat, t_s, maneuvers_.at(static_cast<std::size_t>(maneuver)),
                                  mean_motion_, options_.proximity);
}

MatrixXd RendezvousSystem::dv_command_jacobian(const VectorXd& xh, double t_s, int maneuver) const {
  const RendezvousManeuverOptions& m = maneuvers_.at(static_cast<std::size_t>(maneuver));
  if (m.kind == RendezvousManeuverKind::kProximity) {
    return flight::proximity_dv_command_jacobian(xh, proximity_path(options_.proximity, t_s),
                                                 options_.proximity.control);
  }
  if (m.kind == RendezvousManeuverKind::kCwTarget) {
    return flight::cw_dv_command_jacobian(
        xh, t_s, flight::CwTargeting{mean_motion_, m.t_arrival_s, m.aim_lvlh_m});
  }
  // Null velocity: Δv_req^i = −T_lvlh_iᵀ V̂, commanded by Eq. 112 (the pattern of
  // cw_dv_command_jacobian with ∂Δv_req^lvlh/∂(R, V) = [0, −I]).
  const Vector3d r_o = xh.segment<3>(NI::kOr);
  const Vector3d v_o = xh.segment<3>(NI::kOv);
  const Matrix3d T_lvlh_i = core::dcm_lvlh_from_inertial(r_o, v_o);
  const core::RelativeStateLvlh<double> rel = core::relative_state_lvlh(
      r_o, v_o, Vector3d(xh.segment<3>(NI::kCr)), Vector3d(xh.segment<3>(NI::kCv)));
  const Vector3d dv_req = -rel.v_lvlh;
  const Vector3d dv_req_i = T_lvlh_i.transpose() * dv_req;
  const Eigen::Matrix<double, 3, 12> dreq_dx =
      -flight::relative_state_lvlh_jacobian(r_o, v_o, xh.segment<3>(NI::kCr),
                                            xh.segment<3>(NI::kCv))
           .bottomRows<3>();
  Eigen::Matrix<double, 3, 12> dreqi_dx = T_lvlh_i.transpose() * dreq_dx;
  dreqi_dx.leftCols<6>() += flight::lvlh_to_inertial_jacobian(r_o, v_o, dv_req);
  const Matrix3d T_c = core::quat_to_dcm(Eigen::Vector4d(xh.segment<4>(NI::kCq)));
  const Matrix3d A =
      core::delta_dcm(Vector3d(-xh.segment<3>(NI::kDvEps))) *
      (Matrix3d::Identity() - Matrix3d(Vector3d(xh.segment<3>(NI::kDvF)).asDiagonal())) * T_c;
  MatrixXd J = flight::dv_command_jacobian_fixed_request(xh, dv_req_i);
  const Eigen::Matrix<double, 3, 12> Jx = A * dreqi_dx;
  J.block<3, 6>(0, NI::eOr) += Jx.leftCols<6>();
  J.block<3, 6>(0, NI::eCr) += Jx.rightCols<6>();
  return J;
}

core::ManeuverResult RendezvousSystem::maneuver(core::ClosedLoopState& s, int maneuver,
                                                core::RandomDraws* draws) const {
  const VectorXd xl = linearization_point(s, false);
  const truth::RendezvousOffsets& v = truth_.value_offsets();
  const Vector3d dv_com = dv_command(s.x_hat, s.t_s, maneuver);
  Vector3d dw = Vector3d::Zero();
  if (draws != nullptr) {
    dw = truth_options_.dv_noise_sigma_m_per_s * Vector3d(draws->normal(kStreamBurn, 3));
  }
  const VectorXd x_plus = truth_.apply_impulse<double>(s.x, dv_com, dw);
  const Matrix3d T_c = core::quat_to_dcm(Eigen::Vector4d(s.x.segment<4>(v.q_c)));
  core::ManeuverResult result;
  result.dv_commanded = dv_com;
  result.dv_applied = T_c * (x_plus.segment<3>(v.v_c) - s.x.segment<3>(v.v_c));
  s.x = x_plus;
  flight::apply_dv_correction(s.x_hat, s.P_hat, dv_com, xl, options_.nav);  // Eqs. 103, 106
  return result;
}

VectorXd RendezvousSystem::map_to_nav(const VectorXd& x) const { return nav_map_(x); }

double RendezvousSystem::proximity_range_m(const VectorXd& x) const {
  const truth::RendezvousOffsets& v = truth_.value_offsets();
  const flight::ProximityControlParams& c = options_.proximity.control;
  const Matrix3d T_o = core::quat_to_dcm(Eigen::Vector4d(x.segment<4>(v.q_o)));
  const Matrix3d T_c = core::quat_to_dcm(Eigen::Vector4d(x.segment<4>(v.q_c)));
  const Vector3d port_i = x.segment<3>(v.r_o) + T_o.transpose() * c.r_dock_o;
  const Vector3d attach_i = x.segment<3>(v.r_c) + T_c.transpose() * c.r_attach_c;
  return (attach_i - port_i).norm();
}

VectorXd RendezvousSystem::report_truth(const VectorXd& x) const {
  const truth::RendezvousOffsets& v = truth_.value_offsets();
  return relative_report<double>(x.segment<3>(v.r_o), x.segment<3>(v.v_o), x.segment<4>(v.q_o),
                                 x.segment<3>(v.r_c), x.segment<3>(v.v_c), x.segment<4>(v.q_c));
}

VectorXd RendezvousSystem::report_nav(const VectorXd& xh) const {
  return relative_report<double>(xh.segment<3>(NI::kOr), xh.segment<3>(NI::kOv),
                                 xh.segment<4>(NI::kOq), xh.segment<3>(NI::kCr),
                                 xh.segment<3>(NI::kCv), xh.segment<4>(NI::kCq));
}

/// The closed-loop functions of core/closed_loop_functions.hpp, on any scalar, at time t_s.
struct RendezvousSystem::Functions {
  Functions(const RendezvousSystem& system, double t) : s(system), t_s(t) {
    w0 = VectorXd::Zero(s.truth_.noise_layout().error_size());
    const int K = s.truth_.camera_targets();
    camera_layout = additive(2 * K);
    for (int k = 0; k < K; ++k) {
      r_f.push_back(
          s.options_.truth.features.empty()
              ? Vector3d::Zero()
              : Vector3d(s.options_.truth.features[static_cast<std::size_t>(k)].position_object_m));
    }
  }
  const RendezvousSystem& s;
  double t_s = 0.0;
  VectorXd w0;  ///< the truth's white noise, zero
  core::StateLayout star_layout = attitude_layout();
  core::StateLayout camera_layout;  ///< 2K line-of-sight components
  std::vector<Vector3d> r_f;        ///< feature positions, object axes [m]

  const core::StateLayout& truth_layout() const { return s.truth_.layout(); }
  const core::StateLayout& nav_layout() const { return flight::rendezvous_nav_layout(); }
  const core::StateLayout& report_layout() const { return s.report_; }
  int command_size() const { return 3; }   // wheel torque, chaser axes [N m]
  int inertial_size() const { return 3; }  // gyro rate [rad/s]
  int dv_command_size(int) const { return 3; }
  int dv_noise_size(int) const { return 3; }

  // Eqs. 47–56 with the wheel torque u held; the gyro (Eq. 74); Eq. 117; Eqs. 85–92.
  template <typename T>
  VecX<T> truth_rate(const VecX<T>& x, const VecX<T>& u) const {
    return s.truth_.rate_tangent<T>(x, Vec3<T>(u), VecX<T>(w0.cast<T>()));
  }
  template <typename T>
  VecX<T> inertial_measurement(const VecX<T>& x) const {
    return VecX<T>(s.truth_.gyro<T>(x));
  }
  template <typename T>
  VecX<T> control(const VecX<T>& xh, const VecX<T>& y) const {
    return VecX<T>(flight::attitude_torque_command<T>(xh, Vec3<T>(y), s.options_.control));
  }
  template <typename T>
  VecX<T> nav_rate(const VecX<T>& xh, const VecX<T>& /*u*/, const VecX<T>& y) const {
    return flight::nav_tangent_rate<T>(xh, Vec3<T>(y), s.options_.nav);
  }

  const core::StateLayout& measurement_layout(int sensor) const {
    return sensor == kSensorStarCamera ? star_layout : camera_layout;
  }
  template <typename T>
  VecX<T> measurement(int sensor, const VecX<T>& x) const {
    if (sensor == kSensorStarCamera) return VecX<T>(s.truth_.star_camera<T>(x));
    VecX<T> z(camera_layout.size());
    for (int k = 0; 2 * k < z.size(); ++k) {
      z.template segment<2>(2 * k) = s.truth_.optical_camera<T>(x, k);
    }
    return z;
  }
  template <typename T>
  VecX<T> nav_measurement(int sensor, const VecX<T>& xh) const {
    if (sensor == kSensorStarCamera) {
      return VecX<T>(flight::star_camera_prediction<T>(xh, s.options_.nav));
    }
    VecX<T> z(camera_layout.size());
    for (int k = 0; 2 * k < z.size(); ++k) {
      z.template segment<2>(2 * k) =
          flight::optical_prediction<T>(xh, r_f[static_cast<std::size_t>(k)], s.options_.nav);
    }
    return z;
  }

  // Eqs. 111–116; Eq. 57 (v_c += Δv_act^i, the increment); Eq. 103's increment of v̂_c.
  template <typename T>
  VecX<T> dv_command(int maneuver, const VecX<T>& xh) const {
    return VecX<T>(guidance_command<T>(xh, t_s, s.maneuvers_.at(static_cast<std::size_t>(maneuver)),
                                       s.mean_motion_, s.options_.proximity));
  }
  template <typename T>
  VecX<T> impulse(int /*maneuver*/, const VecX<T>& x, const VecX<T>& du, const VecX<T>& dw) const {
    VecX<T> d = VecX<T>::Zero(s.truth_.layout().error_size());
    d.template segment<3>(s.truth_.error_offsets().v_c) = inertial_dv(x, du, dw);
    return d;
  }
  template <typename T>
  VecX<T> applied_dv(int /*maneuver*/, const VecX<T>& x, const VecX<T>& du,
                     const VecX<T>& dw) const {
    const Quat<T> q_c = x.template segment<4>(s.truth_.value_offsets().q_c);
    return VecX<T>(core::quat_to_dcm(q_c) * inertial_dv(x, du, dw));  // chaser axes
  }
  template <typename T>
  VecX<T> nav_impulse(int /*maneuver*/, const VecX<T>& xh, const VecX<T>& du) const {
    VecX<T> d = VecX<T>::Zero(NI::kErrorSize);
    d.template segment<3>(NI::eCv) = flight::nav_dv_actual<T, T>(xh, Vec3<T>(du));
    return d;
  }
  MatrixXd dv_noise_covariance(int /*maneuver*/) const {
    const double sw = s.truth_.options().dv_noise_sigma_m_per_s;  // as impulse_jacobians()
    return sw * sw * MatrixXd::Identity(3, 3);
  }

  template <typename T>
  VecX<T> nav_map(const VecX<T>& x) const {
    return s.nav_map_(x);
  }
  template <typename T>
  VecX<T> report_truth(const VecX<T>& x) const {
    const truth::RendezvousOffsets& v = s.truth_.value_offsets();
    return relative_report<T>(x.template segment<3>(v.r_o), x.template segment<3>(v.v_o),
                              x.template segment<4>(v.q_o), x.template segment<3>(v.r_c),
                              x.template segment<3>(v.v_c), x.template segment<4>(v.q_c));
  }
  template <typename T>
  VecX<T> report_nav(const VecX<T>& xh) const {
    return relative_report<T>(xh.template segment<3>(NI::kOr), xh.template segment<3>(NI::kOv),
                              xh.template segment<4>(NI::kOq), xh.template segment<3>(NI::kCr),
                              xh.template segment<3>(NI::kCv), xh.template segment<4>(NI::kCq));
  }

 private:
  /// Δv_act^i = v_c⁺ − v_c of the truth's impulse (Eq. 57).
  template <typename T>
  Vec3<T> inertial_dv(const VecX<T>& x, const VecX<T>& du, const VecX<T>& dw) const {
    const int v_c = s.truth_.value_offsets().v_c;
    const VecX<T> xp = s.truth_.apply_impulse<T>(x, Vec3<T>(du), Vec3<T>(dw));
    return Vec3<T>(xp.template segment<3>(v_c) - x.template segment<3>(v_c));
  }
};

core::ContinuousJacobians RendezvousSystem::continuous_jacobians(
    const core::ClosedLoopState& ref, core::JacobianSource source) const {
  const VectorXd& x = ref.x;
  const VectorXd& xh = ref.x_hat;
  const Vector3d omega = truth_.gyro<double>(x);  // ω̃ on the reference (no noise)
  const Vector3d torque = flight::attitude_torque_command<double>(xh, omega, options_.control);
  const truth::RendezvousContinuousJacobians tj = truth_.continuous_jacobians(x, torque);
  core::ContinuousJacobians J;
  if (source == core::JacobianSource::kAutodiff) {
    J = core::derive_continuous_jacobians(Functions(*this, ref.t_s), ref);
  } else {
    J.F_u = tj.F_u;
    J.F_hat_u = MatrixXd::Zero(NI::kErrorSize, 3);
    J.C_x = truth_.gyro_jacobian(x);
    J.G_hat_xhat = flight::attitude_torque_jacobian(xh, omega, options_.control);
    const Matrix3d G_y = flight::attitude_torque_rate_jacobian(xh, options_.control);
    J.F_x = tj.F_x + tj.F_u * G_y * J.C_x;  // the torque's gyro path (file comment)
    J.F_hat_xhat = flight::nav_dynamics_matrix(xh, omega, options_.nav);
    J.F_hat_y = flight::nav_rate_measurement_jacobian(xh);
  }
  J.S_w = tj.S_w;
  J.S_eta = truth_.gyro_noise_psd();
  J.S_hat_eta = options_.nav.psd_gyro_arw * MatrixXd::Identity(3, 3);
  flight::RendezvousNavParams no_arw = options_.nav;
  no_arw.psd_gyro_arw = 0.0;
  J.S_hat_w = flight::nav_process_noise_psd(xh, no_arw);
  J.C_hat_xhat = flight::gyro_rate_jacobian(xh, omega);
  return J;
}

core::ContinuousNoise RendezvousSystem::continuous_noise(const core::ClosedLoopState&) const {
  return continuous_noise_;
}

MatrixXd RendezvousSystem::measurement_noise(const core::ClosedLoopState&, int sensor) const {
  if (sensor == kSensorStarCamera) return truth_.star_camera_noise_covariance();
  const int K = truth_.camera_targets();
  MatrixXd R = MatrixXd::Zero(2 * K, 2 * K);
  for (int k = 0; k < K; ++k)
    R.block<2, 2>(2 * k, 2 * k) = truth_.optical_camera_noise_covariance();
  return R;
}

core::MeasurementJacobians RendezvousSystem::measurement_jacobians(
    const core::ClosedLoopState& ref, int sensor, core::JacobianSource source) const {
  const core::StateLayout& layout = truth_.layout();
  const bool ad = source == core::JacobianSource::kAutodiff;
  const VectorXd& x = ref.x;
  const VectorXd& xh = ref.x_hat;
  core::MeasurementJacobians J;
  if (ad) core::derive_measurement_jacobians(Functions(*this, ref.t_s), ref, sensor, J);
  if (sensor == kSensorStarCamera) {
    if (!ad) {
      J.H_x = truth_.star_camera_jacobian(x);
      J.H_hat_xhat = flight::star_camera_jacobian(xh, options_.nav);
    }
    J.R_nu = measurement_noise(ref, sensor);
    const double sr = options_.nav.sigma_starcam_rad;
    J.R_hat_nu = sr * sr * MatrixXd::Identity(3, 3);
  } else {
    const int K = truth_.camera_targets();
    J.R_nu = measurement_noise(ref, sensor);
    if (!ad) {
      J.H_x.resize(2 * K, layout.error_size());
      J.H_hat_xhat.resize(2 * K, NI::kErrorSize);
      for (int k = 0; k < K; ++k) {
        const Vector3d r_f =
            options_.truth.features.empty()
                ? Vector3d::Zero()
                : Vector3d(options_.truth.features[static_cast<std::size_t>(k)].position_object_m);
        J.H_x.middleRows(2 * k, 2) = truth_.optical_camera_jacobian(x, k);
        J.H_hat_xhat.middleRows(2 * k, 2) = flight::optical_jacobian(xh, r_f, options_.nav);
      }
    }
    const double so = options_.nav.sigma_optrk;
    J.R_hat_nu = so * so * MatrixXd::Identity(2 * K, 2 * K);
  }
  if (!core::kalman_gain(ref.P_hat, J.H_hat_xhat, J.R_hat_nu, J.K_hat)) {
    J.K_hat = MatrixXd::Zero(NI::kErrorSize, J.H_hat_xhat.rows());
  }
  return J;
}

core::ManeuverJacobians RendezvousSystem::maneuver_jacobians(const core::ClosedLoopState& ref,
                                                             int maneuver,
                                                             core::JacobianSource source) const {
  if (source == core::JacobianSource::kAutodiff) {
    return core::derive_maneuver_jacobians(Functions(*this, ref.t_s), ref, maneuver);
  }
  const core::StateLayout& layout = truth_.layout();
  const truth::RendezvousOffsets& v = truth_.value_offsets();
  const truth::RendezvousOffsets& e = truth_.error_offsets();
  const int n = layout.error_size();
  const VectorXd& x = ref.x;
  const VectorXd& xh = ref.x_hat;
  const Vector3d dv_com = dv_command(xh, ref.t_s, maneuver);
  const truth::RendezvousImpulseJacobians ij = truth_.impulse_jacobians(x, dv_com);
  core::ManeuverJacobians J;
  J.DeltaG_hat_xhat = dv_command_jacobian(xh, ref.t_s, maneuver);
  J.D_x = ij.D_x;
  J.D_du = ij.D_du;
  J.S_dw = ij.D_w * ij.S_dw * ij.D_w.transpose();
  J.D_hat_xhat = flight::dv_correction_jacobian(xh, dv_com);
  // a_c = T(q_c) Δv_act^i: rows of chaser.v rotated into chaser axes, plus ∂T(q)w/∂δθ = [(T̄w)×]
  // in chaser.q (docs/models/flight.md fact 1), which cancels D_x's −T̄ᵀ[Δv_c×] there.
  const Matrix3d T_c = core::quat_to_dcm(Eigen::Vector4d(x.segment<4>(v.q_c)));
  const Vector3d dv_c =
      T_c * (truth_.apply_impulse<double>(x, dv_com, Vector3d::Zero()).segment<3>(v.v_c) -
             x.segment<3>(v.v_c));
  J.dv_app_x = T_c * ij.D_x.middleRows<3>(e.v_c);
  J.dv_app_x.block<3, 3>(0, e.q_c) += core::cross_matrix(dv_c);
  const MatrixXd a_u = T_c * ij.D_du.middleRows<3>(e.v_c);
  const MatrixXd a_w = T_c * ij.D_w.middleRows<3>(e.v_c);
  J.dv_app_xhat = a_u * J.DeltaG_hat_xhat;
  J.dv_app_noise = a_w * ij.S_dw * a_w.transpose();
  // ∂(nav Δv_act^i)/∂Δv_com: Eq. 104 is linear in Δv_com, so its columns are exact differences.
  J.D_hat_du = MatrixXd::Zero(NI::kErrorSize, 3);
  const Vector3d a0 = flight::nav_dv_actual<double>(xh, Vector3d::Zero());
  for (int i = 0; i < 3; ++i) {
    J.D_hat_du.block<3, 1>(NI::eCv, i) = flight::nav_dv_actual<double>(xh, Vector3d::Unit(i)) - a0;
  }
  J.D_hat_dy = MatrixXd::Zero(NI::kErrorSize, 0);
  J.DeltaC_x = MatrixXd::Zero(0, n);
  J.S_deta = MatrixXd::Zero(0, 0);
  J.dv_com_xhat = J.DeltaG_hat_xhat;
  return J;
}

MatrixXd RendezvousSystem::nav_map_jacobian(const core::ClosedLoopState& ref,
                                            core::JacobianSource source) const {
  if (source == core::JacobianSource::kAutodiff) {
    return core::derive_nav_map_jacobian(Functions(*this, ref.t_s), ref);
  }
  return nav_map_.jacobian();  // a 0/1 selection (nav_map.hpp)
}

core::ReportJacobians RendezvousSystem::report_jacobians(const core::ClosedLoopState& ref,
                                                         core::JacobianSource source) const {
  if (source == core::JacobianSource::kAutodiff) {
    return core::derive_report_jacobians(Functions(*this, ref.t_s), ref);
  }
  const core::StateLayout& layout = truth_.layout();
  const truth::RendezvousOffsets& v = truth_.value_offsets();
  const truth::RendezvousOffsets& e = truth_.error_offsets();
  core::ReportJacobians J;
  // [R; V] by the LVLH partials; q_c_o = q_c ⊗ q_o*: δq(δθ_c) enters on the left (I), and
  // q_o = δq(b) ⊗ q̄_o gives q_c_o = δq(−T(q̄_c_o) b) ⊗ q̄_c_o (fact 3), so −T(q̄_c_o).
  auto fill = [](MatrixXd& R, const VectorXd& s, int vr_o, int vv_o, int vq_o, int vr_c, int vv_c,
                 int vq_c, int er_o, int ev_o, int eq_o, int er_c, int ev_c, int eq_c, int cols) {
    R = MatrixXd::Zero(9, cols);
    const Eigen::Matrix<double, 6, 12> L = flight::relative_state_lvlh_jacobian(
        s.segment<3>(vr_o), s.segment<3>(vv_o), s.segment<3>(vr_c), s.segment<3>(vv_c));
    const int c[4] = {er_o, ev_o, er_c, ev_c};
    for (int i = 0; i < 4; ++i) R.block<6, 3>(0, c[i]) = L.middleCols<3>(3 * i);
    const Quat<double> q_co = core::quat_multiply(
        Quat<double>(s.segment<4>(vq_c)), core::quat_conjugate(Quat<double>(s.segment<4>(vq_o))));
    R.block<3, 3>(6, eq_c) = Matrix3d::Identity();
    R.block<3, 3>(6, eq_o) = -core::quat_to_dcm(q_co);
  };
  fill(J.R_x, ref.x, v.r_o, v.v_o, v.q_o, v.r_c, v.v_c, v.q_c, e.r_o, e.v_o, e.q_o, e.r_c, e.v_c,
       e.q_c, layout.error_size());
  fill(J.R_hat_xhat, ref.x_hat, NI::kOr, NI::kOv, NI::kOq, NI::kCr, NI::kCv, NI::kCq, NI::eOr,
       NI::eOv, NI::eOth, NI::eCr, NI::eCv, NI::eCth, NI::kErrorSize);
  return J;
}

// ---------------------------------------------------------------------------------------------
// Second-order terms for LinCov's validity index (docs/validity.md), derived from the closed-loop
// functions (core/closed_loop_functions.hpp) with core::second_order_steps().

std::optional<core::SecondOrderTerms> RendezvousSystem::measurement_second_order(
    const core::ClosedLoopState& ref, int sensor, const core::ArgumentSigmas& sigma) const {
  return core::derive_measurement_second_order(Functions(*this, ref.t_s), ref, sensor,
                                               options_.filter, sigma);
}

std::optional<core::SecondOrderTerms> RendezvousSystem::maneuver_second_order(
    const core::ClosedLoopState& ref, int maneuver, const core::ArgumentSigmas& sigma) const {
  // The command is computed from x̂ by either filter: second order in δx̂.
  return core::derive_dv_command_second_order(Functions(*this, ref.t_s), ref, maneuver,
                                              core::second_order_steps(sigma.dx_hat));
}

std::optional<core::SecondOrderTerms> RendezvousSystem::propagation_second_order(
    const core::ClosedLoopState& ref, const core::ArgumentSigmas& sigma) const {
  // Of the function F_x differentiates: the truth with the control reading its dispersed
  // inertial sensors, x̂ held (the 6-DOF wheel torque from the gyro; none in 3-DOF).
  return core::derive_propagation_second_order(Functions(*this, ref.t_s), ref,
                                               core::second_order_steps(sigma.dx));
}

}  // namespace lincov_mc::systems
