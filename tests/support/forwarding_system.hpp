#pragma once

// A closed-loop system that forwards every call to another one: tests derive from it and
// override the one thing they change (a misreported noise, a lost error source).

#include <memory>
#include <string>
#include <vector>

#include "lincov_mc/core/closed_loop_system.hpp"

namespace lincov_mc::test {

class ForwardingSystem : public core::ClosedLoopSystem {
 public:
  explicit ForwardingSystem(const core::ClosedLoopSystem& base) : b_(base) {}
  std::string name() const override { return b_.name(); }
  const core::StateLayout& truth_layout() const override { return b_.truth_layout(); }
  const core::StateLayout& nav_layout() const override { return b_.nav_layout(); }
  const core::StateLayout& report_layout() const override { return b_.report_layout(); }
  const core::EventTimeline& timeline() const override { return b_.timeline(); }
  std::vector<std::string> noise_streams() const override { return b_.noise_streams(); }
  std::vector<std::string> counter_names() const override { return b_.counter_names(); }
  std::vector<std::string> dv_labels() const override { return b_.dv_labels(); }
  core::ClosedLoopState reference_initial_state() const override {
    return b_.reference_initial_state();
  }
  Eigen::MatrixXd initial_dispersion_covariance() const override {
    return b_.initial_dispersion_covariance();
  }
  Eigen::MatrixXd initial_knowledge_covariance() const override {
    return b_.initial_knowledge_covariance();
  }
  void propagate(core::ClosedLoopState& s, double t, core::RandomDraws* d) const override {
    b_.propagate(s, t, d);
  }
  void measure_and_update(core::ClosedLoopState& s, int k, core::RandomDraws* d) const override {
    b_.measure_and_update(s, k, d);
  }
  core::ManeuverResult maneuver(core::ClosedLoopState& s, int m,
                                core::RandomDraws* d) const override {
    return b_.maneuver(s, m, d);
  }
  Eigen::VectorXd map_to_nav(const Eigen::VectorXd& x) const override { return b_.map_to_nav(x); }
  Eigen::VectorXd report_truth(const Eigen::VectorXd& x) const override {
    return b_.report_truth(x);
  }
  Eigen::VectorXd report_nav(const Eigen::VectorXd& x) const override { return b_.report_nav(x); }
  core::ContinuousJacobians continuous_jacobians(const core::ClosedLoopState& r,
                                                 core::JacobianSource j) const override {
    return b_.continuous_jacobians(r, j);
  }
  core::MeasurementJacobians measurement_jacobians(const core::ClosedLoopState& r, int k,
                                                   core::JacobianSource j) const override {
    return b_.measurement_jacobians(r, k, j);
  }
  core::ManeuverJacobians maneuver_jacobians(const core::ClosedLoopState& r, int m,
                                             core::JacobianSource j) const override {
    return b_.maneuver_jacobians(r, m, j);
  }
  Eigen::MatrixXd nav_map_jacobian(const core::ClosedLoopState& r,
                                   core::JacobianSource j) const override {
    return b_.nav_map_jacobian(r, j);
  }
  core::ReportJacobians report_jacobians(const core::ClosedLoopState& r,
                                         core::JacobianSource j) const override {
    return b_.report_jacobians(r, j);
  }
  std::vector<std::string> error_sources() const override { return b_.error_sources(); }
  std::unique_ptr<core::ClosedLoopSystem> only_source(int g) const override {
    return b_.only_source(g);
  }

 protected:
  const core::ClosedLoopSystem& base() const { return b_; }

 private:
  const core::ClosedLoopSystem& b_;
};

}  // namespace lincov_mc::test
