#pragma once

/// @file
/// What both engines report, in one shape, so validation/ compares like with like
/// (docs/architecture.md, "Keeping the two engines one system"). Covariances are in the error
/// coordinates of the system's layouts: D_true in truth coordinates (n×n), D_nav, P_true and P̂ in
/// navigation coordinates (n̂×n̂), and the same four mapped to the report quantities (n_r×n_r).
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

/// A named block of a layout's error coordinates (what the output files name blocks by).
struct ResultBlock {
  std::string name;
  int error_offset = 0;
  int error_size = 0;
  bool operator==(const ResultBlock&) const = default;
};

/// The coordinates the statistics are in: the blocks of the truth, navigation and report
/// layouts, and the labels of the Δv components.
struct ResultLayouts {
  std::vector<ResultBlock> truth;
  std::vector<ResultBlock> nav;
  std::vector<ResultBlock> report;
  std::vector<std::string> dv_labels;
  bool operator==(const ResultLayouts&) const = default;
};

/// Everything one engine run reports.
struct EngineResults {
  std::string engine;  ///< "lincov" or "montecarlo"
  std::vector<KeyTimeResult> key_times;
  std::vector<ManeuverResultStats> maneuvers;
  std::vector<GridPointResult> grid;
};

namespace detail {
inline bool same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.size() == 0 || a == b);
}
inline bool same_bits(const CovarianceSet& a, const CovarianceSet& b) {
  return same_bits(a.D_true, b.D_true) && same_bits(a.D_nav, b.D_nav) &&
         same_bits(a.P_true, b.P_true) && same_bits(a.P_hat, b.P_hat) &&
         same_bits(a.report_D_true, b.report_D_true) && same_bits(a.report_D_nav, b.report_D_nav) &&
         same_bits(a.report_P_true, b.report_P_true) && same_bits(a.report_P_hat, b.report_P_hat) &&
         same_bits(a.mean_dx, b.mean_dx) && same_bits(a.mean_dx_hat, b.mean_dx_hat) &&
         same_bits(a.mean_de, b.mean_de) && same_bits(a.report_mean_dx, b.report_mean_dx) &&
         same_bits(a.report_mean_dx_hat, b.report_mean_dx_hat) &&
         same_bits(a.report_mean_de, b.report_mean_de);
}
}  // namespace detail

/// Whether two results are the same to the bit (names, times, every matrix and vector).
inline bool results_identical(const EngineResults& a, const EngineResults& b) {
  using detail::same_bits;
  if (a.engine != b.engine || a.key_times.size() != b.key_times.size() ||
      a.maneuvers.size() != b.maneuvers.size() || a.grid.size() != b.grid.size()) {
    return false;
  }
  for (std::size_t k = 0; k < a.key_times.size(); ++k) {
    if (a.key_times[k].name != b.key_times[k].name || a.key_times[k].t_s != b.key_times[k].t_s ||
        !same_bits(a.key_times[k].stats, b.key_times[k].stats)) {
      return false;
    }
  }
  for (std::size_t k = 0; k < a.maneuvers.size(); ++k) {
    const ManeuverResultStats& x = a.maneuvers[k];
    const ManeuverResultStats& y = b.maneuvers[k];
    if (x.name != y.name || x.t_s != y.t_s ||
        !same_bits(x.dv_commanded_reference, y.dv_commanded_reference) ||
        !same_bits(x.dv_applied_reference, y.dv_applied_reference) ||
        !same_bits(x.dv_commanded_cov, y.dv_commanded_cov) ||
        !same_bits(x.dv_applied_cov, y.dv_applied_cov) ||
        !same_bits(x.dv_commanded_mean, y.dv_commanded_mean) ||
        !same_bits(x.dv_applied_mean, y.dv_applied_mean)) {
      return false;
    }
  }
  for (std::size_t k = 0; k < a.grid.size(); ++k) {
    const GridPointResult& x = a.grid[k];
    const GridPointResult& y = b.grid[k];
    if (x.t_s != y.t_s || !same_bits(x.report_D_true, y.report_D_true) ||
        !same_bits(x.report_D_nav, y.report_D_nav) ||
        !same_bits(x.report_P_true, y.report_P_true) ||
        !same_bits(x.report_P_hat, y.report_P_hat)) {
      return false;
    }
  }
  return true;
}

}  // namespace lincov_mc::core
