#pragma once

/// @file
/// The translational 3-DOF rendezvous closed-loop system ("translational_3dof";
/// docs/models/translational.md): truth/translational.hpp wired to flight/translational_nav.hpp
/// behind core::ClosedLoopSystem. The engines' fast end-to-end case and the worked example of
/// docs/adding_a_model.md.
///
/// Built from a plain TranslationalOptions (defaults: an Example-A-like approach, see
/// translational_example_a_options()); translational_scenario.hpp builds it from a scenario file.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "lincov_mc/core/closed_loop_system.hpp"
#include "lincov_mc/core/flight_modes.hpp"
#include "lincov_mc/flight/measurement_update.hpp"
#include "lincov_mc/flight/translational_nav.hpp"
#include "lincov_mc/truth/translational.hpp"

namespace lincov_mc::systems {

/// One maneuver of the plan.
struct TranslationalManeuverOptions {
  std::string name;  ///< "transfer", "midcourse", "arrival"
  double t_s = 0.0;  ///< burn time [s]
  flight::TranslationalGuidance guidance;
};

/// Every input of the system. All σ are 1σ per axis (the Example-A defaults are Table 1's 3σ
/// divided by 3, with the scalings documented in docs/models/translational.md).
struct TranslationalOptions {
  truth::TranslationalDynamics dynamics = truth::TranslationalDynamics::kTwoBodyJ2;
  core::FilterMode filter = core::FilterMode::kEkf;
  /// Gauss–Newton iterations of each measurement update with filter = kIekf
  /// (flight::iterated_update(); 1 = the EKF's update).
  int iekf_iterations = core::kDefaultIekfIterations;

  // Orbit of the object at t = 0 (circular).
  double mu_m3_per_s2 = truth::kEarthMu;
  double earth_radius_m = truth::kEarthRadius;
  double j2 = truth::kEarthJ2;
  double altitude_m = 400e3;
  double inclination_rad = 51.6 * 3.14159265358979323846 / 180.0;
  double raan_rad = 0.0;
  double arg_latitude_rad = 0.0;

  // Reference relative state at t = 0 (LVLH).
  Eigen::Vector3d r0_lvlh_m = Eigen::Vector3d(-2318.22998824992, 0.0, -1000.0);
  Eigen::Vector3d v0_lvlh_m_per_s = Eigen::Vector3d(1.6970499804165335, 0.0, 0.0);

  // Timeline.
  double duration_s = 1800.0;  ///< ends at the arrival burn (translational.toml)
  double max_step_s = 1.0;
  double measurement_interval_s = 10.0;  ///< ≤ 0: no measurements ("no navigation")
  double output_interval_s = 10.0;
  std::vector<TranslationalManeuverOptions> maneuvers;  ///< sorted by time

  // Initial dispersions (truth, D₀) and knowledge errors (P̂₀), 1σ per LVLH axis.
  Eigen::Vector3d sigma_rel_r_m = Eigen::Vector3d(10.0, 10.0, 10.0);
  Eigen::Vector3d sigma_rel_v_m_per_s = Eigen::Vector3d(0.01, 0.01, 0.01);
  Eigen::Vector3d sigma_object_r_m = Eigen::Vector3d(1000.0, 300.0, 300.0) / 3.0;
  Eigen::Vector3d sigma_object_v_m_per_s = Eigen::Vector3d(0.3, 0.3, 1.0) / 3.0;
  Eigen::Vector3d sigma_knowledge_r_m = Eigen::Vector3d(10.0, 10.0, 10.0);
  Eigen::Vector3d sigma_knowledge_v_m_per_s = Eigen::Vector3d(0.01, 0.01, 0.01);

  // Disturbances: white acceleration PSD per vehicle [m²/s³]; the filter's relative PSD.
  double accel_psd_per_vehicle = 8e-10;
  double filter_accel_psd_rel = 1.6e-9;  ///< 2× per vehicle by default

  // Δv execution errors (Table 1), 1σ.
  double sigma_dv_scale = 1000e-6 / 3.0;
  double sigma_dv_misalign_rad = 1e-3 / 3.0;
  double sigma_dv_bias_m_per_s = 1e-3 / 3.0;
  double sigma_dv_noise_m_per_s = 0.1e-3 / 3.0;
  double tau_dv_s = truth::kRandomConstant;

  // Sensor (range + focal-plane angles), 1σ.
  double sigma_range_noise_m = 1.0 / 3.0;
  double sigma_range_bias_m = 1.0 / 3.0;
  double tau_range_bias_s = truth::kRandomConstant;
  double sigma_angle_noise = 1e-3 / 3.0;  ///< [rad] (focal-plane units)
  double sigma_angle_bias = 1e-3 / 3.0;   ///< [rad]
  double tau_angle_bias_s = truth::kRandomConstant;

  /// Residual editing, "k σ": a measurement is rejected when its NIS exceeds the χ²(3) quantile at
  /// the probability of a k-σ normal deviate (flight::gated_update(),
  /// flight::gate_probability_of_sigma()); rejections are counted in ClosedLoopState::discrete(0).
  double residual_gate_sigma = 5.0;
  /// The one error-source group (translational_error_sources() index) the truth keeps; −1: all.
  /// Every other truth error and noise is zero; the flight software (its σ, PSD and P̂₀) is
  /// unchanged (core::ClosedLoopSystem::only_source()).
  int only_source = -1;
};

/// The 3-DOF system's error-source groups (docs/budget.md lists what each holds).
const std::vector<std::string>& translational_error_sources();

/// The Example-A-like plan: transfer at 600 s from x = −1300 m to (−10, 0, 0) m at 1800 s, a
/// midcourse at 1500 s (T−5 min), the arrival velocity-nulling burn at 1800 s, where the run ends
/// (translational.toml; translational_coast.toml sets duration_s = 1900).
TranslationalOptions translational_example_a_options();

/// Every error source of `options` scaled by `factor` (σ of initial dispersions and knowledge,
/// Δv execution, sensor noise and biases; process-noise PSDs by factor²), the reference
/// unchanged. A nonlinearity shrinks under such scaling while a bug stays (docs/numerics.md).
TranslationalOptions scale_errors(TranslationalOptions options, double factor);

class TranslationalSystem final : public core::ClosedLoopSystem {
 public:
  /// @throws std::invalid_argument on an inconsistent plan (burn outside the run, arrival
  /// before the burn).
  explicit TranslationalSystem(
      const TranslationalOptions& options = translational_example_a_options());

  std::string name() const override { return "translational_3dof"; }
  const core::StateLayout& truth_layout() const override { return truth_; }
  const core::StateLayout& nav_layout() const override { return nav_; }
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
  /// EKF: ĥ over x̂ (argument δe); linearized filter: h over x (argument δx)
  /// (derived from the closed-loop functions, translational_system.cpp).
  std::optional<core::SecondOrderTerms> measurement_second_order(
      const core::ClosedLoopState& ref, int sensor,
      const core::ArgumentSigmas& sigma) const override;
  std::vector<std::string> error_sources() const override { return translational_error_sources(); }
  std::unique_ptr<core::ClosedLoopSystem> only_source(int group) const override;
  /// The guidance Δv command over x̂ (argument δx̂).
  std::optional<core::SecondOrderTerms> maneuver_second_order(
      const core::ClosedLoopState& ref, int maneuver,
      const core::ArgumentSigmas& sigma) const override;
  /// The truth rate of continuous_jacobians()'s F_x over x (argument δx).
  std::optional<core::SecondOrderTerms> propagation_second_order(
      const core::ClosedLoopState& ref, const core::ArgumentSigmas& sigma) const override;

  const TranslationalOptions& options() const { return options_; }
  const truth::TranslationalTruthParams& truth_params() const { return truth_params_; }
  const flight::TranslationalNavParams& nav_params() const { return nav_params_; }
  /// Camera frame (rows: camera axes in LVLH) used at time t: boresight along the reference
  /// line of sight at the measurement time nearest t.
  Eigen::Matrix3d camera_frame(double t_s) const;
  /// Mean motion n of the object's nominal circular orbit [rad/s].
  double mean_motion() const { return nav_params_.mean_motion; }

  static constexpr int kStreamProcess = 0;
  static constexpr int kStreamSensor = 1;
  static constexpr int kStreamBurn = 2;

 private:
  /// The closed-loop functions, written once on the scalar, from which core derives the autodiff
  /// Jacobians (core/closed_loop_functions.hpp); defined in the system's .cpp.
  struct Functions;

  int measurement_index(double t_s) const;
  Eigen::MatrixXd process_psd_truth() const;
  Eigen::MatrixXd process_psd_nav() const;
  /// Covariance of (object r, object v, chaser r, chaser v) inertial from the object σ and the
  /// given relative LVLH σ (independent); with relative_lvlh, of (object r, v, relative LVLH r, v).
  Eigen::MatrixXd vehicle_covariance(const TranslationalOptions& o,
                                     const Eigen::Vector3d& sigma_rel_r_m,
                                     const Eigen::Vector3d& sigma_rel_v_m_per_s,
                                     bool relative_lvlh) const;

  /// P̂₀ as the flight software has it (initial_knowledge_covariance() is its drawn part).
  Eigen::MatrixXd flight_initial_covariance() const;

  TranslationalOptions options_;  ///< as given: the flight software's σ and PSD
  /// The truth's errors: options_ with every source but options_.only_source zeroed.
  TranslationalOptions truth_sigma_;
  truth::TranslationalTruthParams truth_params_;
  flight::TranslationalNavParams nav_params_;
  core::StateLayout truth_;
  core::StateLayout nav_;
  core::StateLayout report_;
  core::EventTimeline timeline_;
  std::vector<double> measurement_times_s_;
  std::vector<Eigen::Matrix3d> camera_frames_;  ///< per measurement time
  std::vector<Eigen::VectorXd> reference_nav_;  ///< x̂ on the reference, per measurement
  bool measurements_enabled_ = true;            ///< false during the boresight pre-pass
};

}  // namespace lincov_mc::systems
