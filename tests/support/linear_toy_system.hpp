#pragma once

/// @file
/// A small linear closed-loop system for testing the engines exactly: LinCov is exact for it,
/// so Monte Carlo statistics must agree with LinCov within sampling error alone.
///
/// Truth (1-D): position p, velocity v, sensor bias b (first-order Markov, time constant τ):
///   ṗ = v,  v̇ = w_a (PSD q_a),  ḃ = −b/τ + w_b (PSD 2σ_b²/τ).
/// Sensor every `measurement_interval_s`: z = p + b + ν, ν ~ N(0, R).
/// Flight software: a Kalman filter on (p̂, v̂) that ignores the bias (so P_true ≠ P̂) with its
/// own process PSD q̂_a and measurement variance R̂; one impulsive maneuver at `maneuver_t_s`
/// commanding Δv = −(v̂ + p̂ / t_go) (null the velocity and aim at the origin t_go later),
/// applied with noise of variance σ_Δv²; the filter adds the commanded Δv to v̂.
/// Report quantities: (p, v) from the truth, (p̂, v̂) from the navigation state.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "lincov_mc/core/closed_loop_system.hpp"

namespace lincov_mc::testing {

struct LinearToyOptions {
  double p0_m = 100.0;            ///< reference initial position [m]
  double v0_m_per_s = -0.5;       ///< reference initial velocity [m/s]
  double sigma_p0_m = 10.0;       ///< initial dispersion and knowledge σ of p [m]
  double sigma_v0_m_per_s = 0.1;  ///< initial dispersion and knowledge σ of v [m/s]
  double sigma_b_m = 2.0;         ///< bias steady-state σ [m]
  double tau_b_s = 50.0;          ///< bias time constant [s]
  double q_a = 1e-4;              ///< truth acceleration PSD [m²/s³]
  double q_a_hat = 1e-4;          ///< filter's acceleration PSD [m²/s³]
  double R_m2 = 1.0;              ///< truth measurement variance [m²]
  double R_hat_m2 = 1.0;          ///< filter's measurement variance [m²]
  double measurement_interval_s = 1.0;
  double maneuver_t_s = 60.0;
  double t_go_s = 100.0;
  double sigma_dv_m_per_s = 0.01;  ///< execution noise σ [m/s]
  double duration_s = 120.0;
  double max_step_s = 0.5;
};

class LinearToySystem final : public core::ClosedLoopSystem {
 public:
  explicit LinearToySystem(const LinearToyOptions& options = {});

  std::string name() const override { return "linear_toy"; }
  const core::StateLayout& truth_layout() const override { return truth_; }
  const core::StateLayout& nav_layout() const override { return nav_; }
  const core::StateLayout& report_layout() const override { return report_; }
  const core::EventTimeline& timeline() const override { return timeline_; }
  std::vector<std::string> noise_streams() const override;
  /// discrete(0): updates whose residual exceeded 3σ of its predicted variance ĤP̂Ĥᵀ + R̂ (only
  /// counted; the update is applied); (1), (2): Σ NIS and Σ dim r of the position sensor
  /// (core::kNisSumCounterPrefix: the Monte Carlo's NIS check).
  std::vector<std::string> counter_names() const override {
    return {"residuals_beyond_3sigma", std::string(core::kNisSumCounterPrefix) + "position_sensor",
            std::string(core::kNisDofCounterPrefix) + "position_sensor"};
  }
  std::vector<std::string> dv_labels() const override { return {"x"}; }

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

  const LinearToyOptions& options() const { return options_; }

  /// Stream ids.
  static constexpr int kStreamProcess = 0;
  static constexpr int kStreamSensor = 1;
  static constexpr int kStreamManeuver = 2;

 private:
  LinearToyOptions options_;
  core::StateLayout truth_;
  core::StateLayout nav_;
  core::StateLayout report_;
  core::EventTimeline timeline_;
};

}  // namespace lincov_mc::testing
