#pragma once

/// @file
/// What both engines report, in one shape, so validation/ compares like with like (DESIGN.md,
/// "Keeping the two engines one system"). Covariances are in the error coordinates of the
/// system's layouts: D_true in truth coordinates (n×n), D_nav, P_true and P̂ in navigation
/// coordinates (n̂×n̂), and the same four mapped to the report quantities (n_r×n_r).
///
/// Monte Carlo: sample covariances about the sample mean (N − 1), and the sample means
/// themselves (dispersions are measured from the reference, so a nonzero mean is a nonlinear
/// bias worth showing); P̂ is the average of the samples' own P̂. LinCov: Eqs. 39–42 with zero
/// means; P̂ is the flight computer's covariance along the reference.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace lincov_mc::core {

/// The four covariances of Eq. 1 / Eqs. 39–42 and the flight computer's P̂ at one time.
struct CovarianceSet {
  Eigen::MatrixXd D_true;  ///< true dispersions δx = x ⊖ x̄, n×n
  Eigen::MatrixXd D_nav;   ///< navigation dispersions δx̂ = x̂ ⊖ m(x̄), n̂×n̂
  Eigen::MatrixXd P_true;  ///< true navigation errors δe = x̂ ⊖ m(x), n̂×n̂
  Eigen::MatrixXd P_hat;   ///< the flight computer's own covariance, n̂×n̂
  // The same, for the report quantities (n_r×n_r):
  Eigen::MatrixXd report_D_true;
  Eigen::MatrixXd report_D_nav;
  Eigen::MatrixXd report_P_true;
  Eigen::MatrixXd report_P_hat;
  // Sample means (Monte Carlo; zero vectors from LinCov):
  Eigen::VectorXd mean_dx;             ///< n
  Eigen::VectorXd mean_dx_hat;         ///< n̂
  Eigen::VectorXd mean_de;             ///< n̂
  Eigen::VectorXd report_mean_dx;      ///< n_r
  Eigen::VectorXd report_mean_dx_hat;  ///< n_r
  Eigen::VectorXd report_mean_de;      ///< n_r
};

/// Statistics at one key time.
struct KeyTimeResult {
  std::string name;  ///< e.g. "midcourse-"
  double t_s = 0.0;  ///< [s]
  CovarianceSet stats;
};

/// Statistics of one maneuver's Δv (components in the system's Δv frame, dv_labels()).
struct ManeuverResultStats {
  std::string name;
  double t_s = 0.0;
  Eigen::VectorXd dv_commanded_reference;  ///< Δv commanded on the reference trajectory
  Eigen::VectorXd dv_applied_reference;    ///< Δv applied on the reference trajectory
  Eigen::MatrixXd dv_commanded_cov;        ///< covariance of the commanded Δv dispersion
  Eigen::MatrixXd dv_applied_cov;          ///< covariance of the applied Δv dispersion
  Eigen::VectorXd dv_commanded_mean;       ///< mean commanded dispersion (MC; zero in LinCov)
  Eigen::VectorXd dv_applied_mean;         ///< mean applied dispersion (MC; zero in LinCov)
};

/// Report-quantity covariances on the output grid (time histories).
struct GridPointResult {
  double t_s = 0.0;
  Eigen::MatrixXd report_D_true;
  Eigen::MatrixXd report_D_nav;
  Eigen::MatrixXd report_P_true;
  Eigen::MatrixXd report_P_hat;
};

/// Everything one engine run reports.
struct EngineResults {
  std::string engine;  ///< "lincov" or "montecarlo"
  std::vector<KeyTimeResult> key_times;
  std::vector<ManeuverResultStats> maneuvers;
  std::vector<GridPointResult> grid;
};

}  // namespace lincov_mc::core
