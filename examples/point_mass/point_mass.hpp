#pragma once

/// @file
/// The worked example of docs/adding_a_model.md: a closed-loop system added without touching a
/// file of core/, the engines or systems/. A point mass on a line — the last metres of a docking
/// approach along the port axis, over which orbital dynamics are negligible — is tracked by a
/// range sensor with a Markov bias and stopped at the port by one impulsive burn:
///
///   truth      x = (p, v, b):  ṗ = v,  v̇ = w_a (PSD q_a),  ḃ = −b/τ + w_b (PSD 2σ_b²/τ)
///   sensor     z = p + b + ν,  ν ~ N(0, σ_z²), every interval
///   filter     x̂ = (p̂, v̂, b̂), the same model (a consistent filter: P_true = P̂)
///   guidance   Δv = −(v̂ + p̂ / t_go) at the burn: null the velocity, arrive at p = 0 after t_go
///   actuator   applied Δv = Δv_commanded + w_Δv,  w_Δv ~ N(0, σ_Δv²)
///
/// It is linear, so LinCov is exact for it and its Monte Carlo statistics must agree with LinCov
/// within sampling error alone (examples/point_mass/point_mass_test.cpp).
///
/// Its scenario sections (examples/point_mass/point_mass.toml) are read by its own
/// `core::SystemSchema`, point_mass_schema(): `core::load_scenario(file, {&point_mass_schema()})`.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "lincov_mc/core/closed_loop_system.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/core/system_schema.hpp"
#include "lincov_mc/systems/event_timeline.hpp"

namespace lincov_mc::examples {

/// Everything the system needs, SI and 1σ.
struct PointMassOptions {
  double duration_s = 0.0;
  double max_step_s = 0.0;                    ///< largest propagation step [s]
  double output_interval_s = 0.0;             ///< time-history grid [s]
  double p0_m = 0.0;                          ///< initial position along the axis (port at 0) [m]
  double v0_m_per_s = 0.0;                    ///< initial velocity [m/s]
  double sigma_p0_m = 0.0;                    ///< initial dispersion and knowledge σ of p [m]
  double sigma_v0_m_per_s = 0.0;              ///< the same of v [m/s]
  double accel_psd_m2_per_s3 = 0.0;           ///< q_a, truth and filter [m²/s³]
  double sensor_interval_s = 0.0;             ///< a range measurement every interval [s]
  double sensor_noise_sigma_m = 0.0;          ///< σ_z [m]
  double bias_sigma_m = 0.0;                  ///< σ_b, steady state [m]
  double bias_time_constant_s = 0.0;          ///< τ [s] (+∞: a random constant)
  double burn_t_s = 0.0;                      ///< the burn's time [s]
  double burn_time_to_go_s = 0.0;             ///< t_go [s]
  double burn_noise_sigma_m_per_s = 0.0;      ///< σ_Δv [m/s]
  std::vector<systems::NamedTime> key_times;  ///< the scenario's named output times
};

/// The system's own scenario sections: [initial], [errors], [sensor], [burn] (the shared
/// [scenario], [timeline] and [simulation] are core's).
struct PointMassSection : core::SystemSectionOf<PointMassSection> {
  static constexpr std::string_view kSystem = "point_mass_1dof";
  double p0_m = 0.0;
  double v0_m_per_s = 0.0;
  double sigma_p0_m = 0.0;
  double sigma_v0_m_per_s = 0.0;
  double accel_psd_m2_per_s3 = 0.0;
  double sensor_interval_s = 0.0;
  double sensor_noise_sigma_m = 0.0;
  double bias_sigma_m = 0.0;
  double bias_time_constant_s = 0.0;
  double burn_t_s = 0.0;
  double burn_time_to_go_s = 0.0;
  double burn_noise_sigma_m_per_s = 0.0;
};

/// The point_mass_1dof scenario schema.
const core::SystemSchema& point_mass_schema();

/// The options of a point_mass_1dof scenario.
/// @throws std::invalid_argument if the scenario is another system's
PointMassOptions point_mass_options(const core::Scenario& scenario);

/// The closed-loop system (file comment).
class PointMassSystem final : public core::ClosedLoopSystem {
 public:
  explicit PointMassSystem(const PointMassOptions& options);

  std::string name() const override { return "point_mass_1dof"; }
  const core::StateLayout& truth_layout() const override { return truth_; }
  const core::StateLayout& nav_layout() const override { return nav_; }
  const core::StateLayout& report_layout() const override { return report_; }
  const core::EventTimeline& timeline() const override { return timeline_; }
  std::vector<std::string> noise_streams() const override;
  std::vector<std::string> counter_names() const override;
  std::vector<std::string> dv_labels() const override { return {"axis"}; }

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

  const PointMassOptions& options() const { return options_; }

 private:
  struct Functions;  // the closed-loop functions, written once (point_mass.cpp)

  Eigen::Matrix3d process_psd() const;  ///< S_w = diag(0, q_a, 2σ_b²/τ)
  Eigen::Matrix3d rate_matrix() const;  ///< F_x = F̂_x̂ (the model is linear)

  PointMassOptions options_;
  core::StateLayout truth_;
  core::StateLayout nav_;
  core::StateLayout report_;
  core::EventTimeline timeline_;
};

/// A PointMassSystem from a point_mass_1dof scenario.
std::unique_ptr<core::ClosedLoopSystem> make_point_mass_system(const core::Scenario& scenario);

}  // namespace lincov_mc::examples
