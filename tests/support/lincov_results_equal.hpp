#pragma once

// Exact equality of two LinCov runs (a resumed run against the unbroken one): every key time's
// statistics, every maneuver's Δv, every grid point, the step and exponential counts, the
// augmented snapshots. Header-only: for the test targets that link lincov_mc::lincov.

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <sstream>
#include <string>

#include "lincov_mc/lincov/lincov.hpp"

namespace lincov_mc::testing {

namespace detail {

/// Appends to `diff` the first of a sequence of named exact comparisons that fails.
class FirstDifference {
 public:
  template <typename A>
  void matrix(const std::string& what, const A& a, const A& b) {
    if (!diff_.empty()) return;
    if (a.rows() != b.rows() || a.cols() != b.cols()) {
      diff_ = what + ": sizes differ";
    } else if (a != b) {
      std::ostringstream m;
      m.precision(17);
      m << what << ": max |difference| " << (a - b).cwiseAbs().maxCoeff() << " (largest entry "
        << a.cwiseAbs().maxCoeff() << ")";
      diff_ = m.str();
    }
  }
  template <typename T>
  void value(const std::string& what, const T& a, const T& b) {
    if (diff_.empty() && !(a == b)) diff_ = what + " differs";
  }
  const std::string& result() const { return diff_; }

 private:
  std::string diff_;
};

}  // namespace detail

/// Every statistic of `a` equals `b`'s exactly (==), or the first that does not.
inline ::testing::AssertionResult SameLinCovResults(const lincov::LinCovResults& a,
                                                    const lincov::LinCovResults& b) {
  detail::FirstDifference d;
  // The report covariances of a key time's CovarianceSet or a GridPointResult.
  const auto report = [&](const std::string& at, const auto& x, const auto& y) {
    d.matrix(at + "report D_true", x.report_D_true, y.report_D_true);
    d.matrix(at + "report D_nav", x.report_D_nav, y.report_D_nav);
    d.matrix(at + "report P_true", x.report_P_true, y.report_P_true);
    d.matrix(at + "report P_hat", x.report_P_hat, y.report_P_hat);
  };
  d.value("steps", a.steps, b.steps);
  d.value("exponentials", a.exponentials, b.exponentials);
  d.value("number of key times", a.key_times.size(), b.key_times.size());
  for (std::size_t k = 0; k < a.key_times.size() && k < b.key_times.size(); ++k) {
    const core::KeyTimeResult& x = a.key_times[k];
    const core::KeyTimeResult& y = b.key_times[k];
    const std::string at = "key time " + x.name + " ";
    d.value(at + "name", x.name, y.name);
    d.value(at + "t_s", x.t_s, y.t_s);
    d.matrix(at + "D_true", x.stats.D_true, y.stats.D_true);
    d.matrix(at + "D_nav", x.stats.D_nav, y.stats.D_nav);
    d.matrix(at + "P_true", x.stats.P_true, y.stats.P_true);
    d.matrix(at + "P_hat", x.stats.P_hat, y.stats.P_hat);
    report(at, x.stats, y.stats);
  }
  d.value("number of maneuvers", a.maneuvers.size(), b.maneuvers.size());
  for (std::size_t m = 0; m < a.maneuvers.size() && m < b.maneuvers.size(); ++m) {
    const core::ManeuverResultStats& x = a.maneuvers[m];
    const core::ManeuverResultStats& y = b.maneuvers[m];
    const std::string at = "maneuver " + x.name + " ";
    d.value(at + "name", x.name, y.name);
    d.value(at + "t_s", x.t_s, y.t_s);
    d.matrix(at + "commanded Δv", x.dv_commanded_reference, y.dv_commanded_reference);
    d.matrix(at + "applied Δv", x.dv_applied_reference, y.dv_applied_reference);
    d.matrix(at + "commanded Δv covariance", x.dv_commanded_cov, y.dv_commanded_cov);
    d.matrix(at + "applied Δv covariance", x.dv_applied_cov, y.dv_applied_cov);
  }
  d.value("number of grid points", a.grid.size(), b.grid.size());
  for (std::size_t g = 0; g < a.grid.size() && g < b.grid.size(); ++g) {
    const core::GridPointResult& x = a.grid[g];
    const core::GridPointResult& y = b.grid[g];
    const std::string at = "grid point " + std::to_string(g) + " ";
    d.value(at + "t_s", x.t_s, y.t_s);
    report(at, x, y);
  }
  d.value("number of augmented snapshots", a.augmented.size(), b.augmented.size());
  for (std::size_t k = 0; k < a.augmented.size() && k < b.augmented.size(); ++k) {
    d.matrix("augmented " + a.augmented[k].name, a.augmented[k].carried, b.augmented[k].carried);
  }
  if (d.result().empty()) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << d.result();
}

}  // namespace lincov_mc::testing
