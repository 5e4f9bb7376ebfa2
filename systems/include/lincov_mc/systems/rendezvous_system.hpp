#pragma once

/// @file
/// The closed-loop 6-DOF rendezvous system ("rendezvous_6dof"; docs/models/rendezvous_system.md):
/// truth/rendezvous_truth.hpp (81 error states + 3 per feature) wired to the flight software of
/// flight/ (45-state navigation, CW targeting, attitude control, m(x)) behind
/// core::ClosedLoopSystem, with its event timeline: star camera and optical camera at their
/// rates, the impulsive maneuvers (CW transfer, midcourse, arrival velocity nulling) and, inside
/// every propagation step, the continuous attitude control and gyro (Eqs. 2–5, 20–24).
///
/// How continuous control and the gyro enter (docs/architecture.md "Keeping the two engines one
/// system"):
/// - Monte Carlo and the reference: each propagation step (≤ EventTimeline::max_step_s, the
///   covariance step) is split into control periods h (the scenario's integration_step_s). Over
///   each, the wheel torque T̂_com = ĝ(x̂, ω̃) (Eq. 117) is held (zero-order hold), ω̃ the gyro's
///   noise-free rate output c(x) at the period start; the truth is integrated by RK4 with the
///   torque held; the navigation state is propagated with the gyro's *delta-angle* output over the
///   period, ω̃ = c(ω_Δ) + η̄ with ω_Δ = Log(q_c(t+h) ⊗ q_c(t)*)/h (the rotation the chaser made,
///   which a rate-integrating gyro reports) and η̄ the angular random walk averaged over h
///   (covariance S_η/h). P̂ is propagated once per step (Van Loan, flight/) with the mean ω̃.
/// - LinCov: the control is continuous (the zero-order hold of h = 0.1 s against a 0.5 rad/s
///   control bandwidth is not modelled). Because the torque reads the gyro, its truth-state
///   dependence Ĝ_ỹ C_x is folded into the closed-loop truth partial: F_x = ∂f/∂x + F_u Ĝ_ỹ C_x;
///   G_hat_xhat = Ĝ_x̂ at fixed ω̃; F_hat_xhat is Eq. 94's total ∂f̂/∂x̂ at fixed ω̃, F_hat_y = F̂_ỹ,
///   C_x the truth gyro partial and S_eta its ARW PSD (entering the navigation only).
///
/// On the reference (every error and noise zero) the flight models reproduce the truth, so
/// x̂ = m(x) to rounding (the condition LinCov rests on; docs/models/translational.md): same J2
/// field and object gravity-gradient torque, same RK4 step, same nominal parameters; the chaser's
/// attitude from the delta-angle gyro matches the truth's to RK4 truncation, (|ω|h)⁵ ≈ 1e-22.
/// The truth's aerodynamics (drag force and torque) have no flight-model counterpart (the paper's
/// filter models gravity only), so a nominal drag leaves a reference residual; `truth_aerodynamics`
/// is therefore off by default (docs/models/rendezvous_system.md measures the residual with it on).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "lincov_mc/core/closed_loop_system.hpp"
#include "lincov_mc/core/flight_modes.hpp"
#include "lincov_mc/flight/measurement_update.hpp"
#include "lincov_mc/flight/nav_map.hpp"
#include "lincov_mc/flight/rendezvous_control.hpp"
#include "lincov_mc/flight/rendezvous_guidance.hpp"
#include "lincov_mc/flight/rendezvous_nav.hpp"
#include "lincov_mc/flight/rendezvous_proximity.hpp"
#include "lincov_mc/truth/rendezvous_truth.hpp"

namespace lincov_mc::systems {

/// The guidance law of one impulsive maneuver.
enum class RendezvousManeuverKind {
  kCwTarget,      ///< CW targeting to aim point at arrival time (Eqs. 111–112)
  kNullVelocity,  ///< Δv_req = −V̂ (the LVLH relative velocity), commanded by Eq. 112
  kProximity,     ///< proximity PD control toward the approach path at t (Eqs. 113–116)
};

struct RendezvousManeuverOptions {
  std::string name;  ///< "transfer", "midcourse", "arrival"
  double t_s = 0.0;  ///< burn time [s]
  RendezvousManeuverKind kind = RendezvousManeuverKind::kCwTarget;
  Eigen::Vector3d aim_lvlh_m = Eigen::Vector3d::Zero();  ///< kCwTarget [m]
  double t_arrival_s = 0.0;                              ///< kCwTarget [s]
};

/// The proximity phase (`[proximity]`, `[control.translation]`; Eqs. 113–116): from start_t_s a
/// Δv every interval_s (kProximity burns "proximity_<k>" at start_t_s + k·interval_s, while
/// t < end_t_s and t ≤ the duration; none at t = 0, where a run starts on the path) toward the
/// attach point's desired path relative to the docking port, R_des^d(t) = ρ(t)·axis, ρ(t) =
/// start_range − speed (t − start_t) held at end_range (dock frame = object frame), V_des^d =
/// dR_des^d/dt; the commanded attitude that of attitude matching.
struct RendezvousProximityOptions {
  double interval_s = 0.0;  ///< ≤ 0: no proximity phase [s]
  double start_t_s = 0.0;   ///< [s]
  double end_t_s = 0.0;     ///< ρ reaches end_range [s]
  double start_range_m = 0.0;
  double end_range_m = 0.0;
  double speed_m_per_s = 0.0;
  Eigen::Vector3d approach_axis_o = -Eigen::Vector3d::UnitX();  ///< unit, port → chaser
  flight::ProximityControlParams control;  ///< gains, port, attach point, q̂_des^o
};

/// The desired path point of the proximity phase at t (RendezvousProximityOptions).
flight::ProximityTrajectoryPoint proximity_path(const RendezvousProximityOptions& p, double t_s);

/// Initial 1σ of one side (dispersion or knowledge): object inertial state given per LVLH axis,
/// the relative state per LVLH axis, attitudes and rates per axis.
struct RendezvousInitialSigma {
  Eigen::Vector3d object_r_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d object_v_m_per_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d rel_r_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d rel_v_m_per_s = Eigen::Vector3d::Zero();
  double object_theta_rad = 0.0;
  double object_w_rad_per_s = 0.0;
  double chaser_theta_rad = 0.0;
  double chaser_w_rad_per_s = 0.0;  ///< dispersion only (no chaser rate navigation state)
};

/// Every input of the system (SI, 1σ). rendezvous_scenario.hpp fills it from a scenario.
struct RendezvousOptions {
  truth::RendezvousTruthOptions truth;
  flight::RendezvousNavParams nav;
  flight::AttitudeControlParams control;
  core::FilterMode filter = core::FilterMode::kEkf;
  /// Gauss–Newton iterations of each measurement update with filter = kIekf
  /// (flight::iterated_update(); 1 = the EKF's update).
  int iekf_iterations = core::kDefaultIekfIterations;
  /// Keep the truth's drag force and aerodynamic torque (see the file comment). Default off.
  bool truth_aerodynamics = false;

  // Object orbit at t = 0 (circular) and attitude.
  double altitude_m = 400e3;
  double inclination_rad = 0.0;
  double raan_rad = 0.0;
  double arg_latitude_rad = 0.0;
  Eigen::Vector3d object_attitude_lvlh_rotvec_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d object_rate_wrt_lvlh_rad_per_s = Eigen::Vector3d::Zero();
  /// Reference relative state at t = 0 (LVLH); the chaser's attitude points the camera.
  Eigen::Vector3d r0_lvlh_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d v0_lvlh_m_per_s = Eigen::Vector3d::Zero();

  // Timeline.
  double duration_s = 0.0;
  double covariance_step_s = 1.0;           ///< EventTimeline::max_step_s (LinCov step) [s]
  double control_step_s = 0.1;              ///< control / gyro period h inside a step [s]
  double star_camera_interval_s = 10.0;     ///< ≤ 0: no star camera
  double optical_camera_interval_s = 10.0;  ///< ≤ 0: no optical camera
  double output_interval_s = 10.0;
  std::vector<RendezvousManeuverOptions> maneuvers;  ///< by time (the proximity burns not listed)
  RendezvousProximityOptions proximity;              ///< interval_s ≤ 0: none
  /// Named output times beyond the maneuvers' (the scenario's `t_s` key times).
  std::vector<std::pair<std::string, double>> key_times;
  double guidance_mean_motion = 0.0;  ///< n of the CW guidance (0: the orbit's) [rad/s]

  RendezvousInitialSigma dispersion;
  RendezvousInitialSigma knowledge;  ///< P̂₀ and the initial knowledge errors drawn

  /// The one error-source group (rendezvous_error_sources() index) the truth keeps; −1: all.
  /// Every other truth error and noise is zero; the flight software (`nav`, P̂₀ from
  /// `knowledge`) is unchanged (core::ClosedLoopSystem::only_source()).
  int only_source = -1;
};

/// The 6-DOF system's error-source groups (docs/budget.md lists what each holds).
const std::vector<std::string>& rendezvous_error_sources();

/// Every input error scaled by `factor`: initial dispersion and knowledge σ, parameter σ (truth
/// and the filter's), sensor and actuator noise, process-noise PSDs by factor²; the reference
/// unchanged (the nonlinearity diagnostic, docs/numerics.md).
RendezvousOptions scale_errors(RendezvousOptions options, double factor);

/// The reference navigation state at a sorted list of times (the LKF's linearization points).
struct RendezvousReference {
  std::vector<double> t;
  std::vector<Eigen::VectorXd> x_hat;
};

class RendezvousSystem final : public core::ClosedLoopSystem {
 public:
  /// @throws std::invalid_argument on an inconsistent timeline (burn outside the run, arrival
  /// not after its burn, non-positive steps).
  explicit RendezvousSystem(const RendezvousOptions& options);

  std::string name() const override { return "rendezvous_6dof"; }
  const core::StateLayout& truth_layout() const override { return truth_.layout(); }
  const core::StateLayout& nav_layout() const override { return flight::rendezvous_nav_layout(); }
  const core::StateLayout& report_layout() const override { return report_; }
  const core::EventTimeline& timeline() const override { return timeline_; }
  std::vector<std::string> noise_streams() const override;
  /// flight::update_counter_names(): discrete(0) the measurements the residual gate rejected,
  /// then per sensor Σ NIS and Σ dim r (the Monte Carlo's NIS check).
  std::vector<std::string> counter_names() const override {
    return flight::update_counter_names(timeline().sensor_names);
  }
  std::vector<std::string> dv_labels() const override;

  core::ClosedLoopState reference_initial_state() const override;
  Eigen::MatrixXd initial_dispersion_covariance() const override;
  Eigen::MatrixXd initial_knowledge_covariance() const override;

  void propagate(core::ClosedLoopState& s, double t_end_s, core::RandomDraws* draws) const override;
  void measure_and_update(core::ClosedLoopState& s, int sensor,
                          core::RandomDraws* draws) const override;
  core::ManeuverResult maneuver(core::ClosedLoopState& s, int maneuver,
                                core::RandomDraws* draws) const override;
  Eigen::VectorXd map_to_nav(const Eigen::VectorXd& x) const override;
  Eigen::VectorXd report_truth(const Eigen::VectorXd& x) const override;
  Eigen::VectorXd report_nav(const Eigen::VectorXd& x_hat) const override;

  core::ContinuousJacobians continuous_jacobians(const core::ClosedLoopState& ref,
                                                 core::JacobianSource source) const override;
  core::MeasurementJacobians measurement_jacobians(const core::ClosedLoopState& ref, int sensor,
                                                   core::JacobianSource source) const override;
  core::ManeuverJacobians maneuver_jacobians(const core::ClosedLoopState& ref, int maneuver,
                                             core::JacobianSource source) const override;
  Eigen::MatrixXd nav_map_jacobian(const core::ClosedLoopState& ref,
                                   core::JacobianSource source) const override;
  core::ReportJacobians report_jacobians(const core::ClosedLoopState& ref,
                                         core::JacobianSource source) const override;
  /// EKF: ĥ over x̂ (argument δe); linearized filter: the truth's h over x (argument δx)
  /// (derived from the closed-loop functions, rendezvous_system.cpp).
  std::optional<core::SecondOrderTerms> measurement_second_order(
      const core::ClosedLoopState& ref, int sensor,
      const core::ArgumentSigmas& sigma) const override;
  std::vector<std::string> error_sources() const override { return rendezvous_error_sources(); }
  std::unique_ptr<core::ClosedLoopSystem> only_source(int group) const override;
  /// S_w and S_η are constant (white accelerations and torques enter through I and I⁻¹, the
  /// Markov parameters through I; the gyro's ARW): computed once, equal to
  /// continuous_jacobians()'s.
  core::ContinuousNoise continuous_noise(const core::ClosedLoopState& ref) const override;
  Eigen::MatrixXd measurement_noise(const core::ClosedLoopState& ref, int sensor) const override;
  /// Δĝ(x̂) of Eqs. 111–116 over x̂ (argument δx̂).
  std::optional<core::SecondOrderTerms> maneuver_second_order(
      const core::ClosedLoopState& ref, int maneuver,
      const core::ArgumentSigmas& sigma) const override;
  /// The closed-loop truth error rate of continuous_jacobians()'s F_x over x (argument δx).
  std::optional<core::SecondOrderTerms> propagation_second_order(
      const core::ClosedLoopState& ref, const core::ArgumentSigmas& sigma) const override;

  const RendezvousOptions& options() const { return options_; }
  /// Every impulsive maneuver by id: options().maneuvers, then the proximity burns.
  const std::vector<RendezvousManeuverOptions>& maneuvers() const { return maneuvers_; }
  /// Range of the proximity phase in the truth x: |attach point − docking port| [m] (Fig. 8's
  /// range; the camera-to-features distance on the v-bar, docs/defaults.md).
  double proximity_range_m(const Eigen::VectorXd& x) const;
  const truth::RendezvousTruth& truth() const { return truth_; }

  static constexpr int kSensorStarCamera = 0;
  static constexpr int kSensorOpticalCamera = 1;
  static constexpr int kStreamProcess = 0;
  static constexpr int kStreamGyro = 1;
  static constexpr int kStreamStarCamera = 2;
  static constexpr int kStreamOpticalCamera = 3;
  static constexpr int kStreamBurn = 4;

 private:
  /// The closed-loop functions, written once on the scalar, from which core derives the autodiff
  /// Jacobians (core/closed_loop_functions.hpp); defined in the system's .cpp.
  struct Functions;
  /// As the public constructor; with `reference`, the linearized filter's reference x̂ is taken
  /// from it instead of flown (only_source(): the same reference, errors do not enter it).
  RendezvousSystem(const RendezvousOptions& options, const RendezvousSystem* reference);

  /// The command Δĝ(x̂, t) of maneuver j (chaser axes) and its partial ΔĜ_x̂.
  Eigen::Vector3d dv_command(const Eigen::VectorXd& x_hat, double t_s, int maneuver) const;
  Eigen::MatrixXd dv_command_jacobian(const Eigen::VectorXd& x_hat, double t_s, int maneuver) const;
  /// The linearization point of the filter at s.t_s: x̂ (EKF) or the stored reference x̂̄ at a
  /// step start (`step`) or before the events at that time.
  const Eigen::VectorXd& linearization_point(const core::ClosedLoopState& s, bool step) const;

  /// P̂₀ as the flight software has it (initial_knowledge_covariance() is its drawn part).
  Eigen::MatrixXd flight_initial_covariance() const;

  RendezvousOptions options_;
  /// The truth's inputs: options_.truth and options_.dispersion with every source but
  /// options_.only_source zeroed (all of them when it is −1).
  truth::RendezvousTruthOptions truth_options_;
  RendezvousInitialSigma dispersion_;
  /// 1 where the initial knowledge error of a navigation error state is drawn, 0 elsewhere.
  Eigen::VectorXd knowledge_drawn_;
  std::vector<RendezvousManeuverOptions> maneuvers_;
  truth::RendezvousTruth truth_;
  flight::NavMap nav_map_;
  core::StateLayout report_;
  core::EventTimeline timeline_;
  double mean_motion_ = 0.0;
  Eigen::MatrixXd noise_psd_;  ///< S of the truth's white-noise input w (noise_layout())
  core::ContinuousNoise continuous_noise_;  ///< S_w, S_η (continuous_noise())
  /// The four white-noise pairs of propagate() (object and chaser acceleration and torque): the
  /// truth error offsets of the integrated (position-like) and driven (rate-like) blocks and
  /// L with L Lᵀ = J⁻¹ S J⁻ᵀ (J = I for the accelerations), fixed for the run.
  struct NoisePair {
    int pos = 0;
    int vel = 0;
    Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
  };
  std::array<NoisePair, 4> noise_pairs_{};
  /// Distinct for every system constructed (propagate()'s per-thread caches are keyed on it).
  std::uint64_t instance_id_ = 0;
  /// Reference x̂ by time (LKF), filled by a reference pre-pass; empty for the EKF.
  RendezvousReference reference_steps_;
  RendezvousReference reference_events_;
};

}  // namespace lincov_mc::systems
