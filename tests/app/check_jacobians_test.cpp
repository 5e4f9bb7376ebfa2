// Tests of app/check_jacobians.cpp (the closed-loop part of `lincov-mc check-jacobians`): on the
// translational 3-DOF system every hand-written Jacobian agrees with autodiff along the reference,
// and a system whose hand-written F_x has one wrong block is caught at that function only.
// Deterministic (the reference run has no noise); verdicts by core::compare_jacobians (1e-8).

#include "check_jacobians.hpp"

#include <gtest/gtest.h>

#include <lincov_mc/systems/translational_system.hpp>
#include <string>

namespace lincov_mc::app {
namespace {

using core::ClosedLoopState;
using core::JacobianSource;

/// The translational system with the sign of the hand-written gravity gradient
/// ∂v̇_o/∂r_o flipped (a plausible slip), everything else forwarded unchanged.
class WrongGravityGradient final : public core::ClosedLoopSystem {
 public:
  std::string name() const override { return inner_.name(); }
  const core::StateLayout& truth_layout() const override { return inner_.truth_layout(); }
  const core::StateLayout& nav_layout() const override { return inner_.nav_layout(); }
  const core::StateLayout& report_layout() const override { return inner_.report_layout(); }
  const core::EventTimeline& timeline() const override { return inner_.timeline(); }
  std::vector<std::string> noise_streams() const override { return inner_.noise_streams(); }
  std::vector<std::string> dv_labels() const override { return inner_.dv_labels(); }
  ClosedLoopState reference_initial_state() const override {
    return inner_.reference_initial_state();
  }
  Eigen::MatrixXd initial_dispersion_covariance() const override {
    return inner_.initial_dispersion_covariance();
  }
  Eigen::MatrixXd initial_knowledge_covariance() const override {
    return inner_.initial_knowledge_covariance();
  }
  void propagate(ClosedLoopState& s, double t, core::RandomDraws* d) const override {
    inner_.propagate(s, t, d);
  }
  void measure_and_update(ClosedLoopState& s, int k, core::RandomDraws* d) const override {
    inner_.measure_and_update(s, k, d);
  }
  core::ManeuverResult maneuver(ClosedLoopState& s, int k, core::RandomDraws* d) const override {
    return inner_.maneuver(s, k, d);
  }
  Eigen::VectorXd map_to_nav(const Eigen::VectorXd& x) const override {
    return inner_.map_to_nav(x);
  }
  Eigen::VectorXd report_truth(const Eigen::VectorXd& x) const override {
    return inner_.report_truth(x);
  }
  Eigen::VectorXd report_nav(const Eigen::VectorXd& x) const override {
    return inner_.report_nav(x);
  }
  core::ContinuousJacobians continuous_jacobians(const ClosedLoopState& ref,
                                                 JacobianSource source) const override {
    core::ContinuousJacobians J = inner_.continuous_jacobians(ref, source);
    if (source == JacobianSource::kHandWritten) {
      const core::StateLayout& L = truth_layout();
      L.error_block(J.F_x, "object.v", "object.r") *= -1.0;  // wrong
    }
    return J;
  }
  core::MeasurementJacobians measurement_jacobians(const ClosedLoopState& ref, int k,
                                                   JacobianSource source) const override {
    return inner_.measurement_jacobians(ref, k, source);
  }
  core::ManeuverJacobians maneuver_jacobians(const ClosedLoopState& ref, int k,
                                             JacobianSource source) const override {
    return inner_.maneuver_jacobians(ref, k, source);
  }
  Eigen::MatrixXd nav_map_jacobian(const ClosedLoopState& ref,
                                   JacobianSource source) const override {
    return inner_.nav_map_jacobian(ref, source);
  }
  core::ReportJacobians report_jacobians(const ClosedLoopState& ref,
                                         JacobianSource source) const override {
    return inner_.report_jacobians(ref, source);
  }

 private:
  systems::TranslationalSystem inner_;
};

TEST(CheckSystemJacobians, TranslationalSystemPassesAlongItsReference) {
  const systems::TranslationalSystem sys;
  const auto results = check_system_jacobians(sys, "t", 20);
  ASSERT_FALSE(results.empty());
  for (const auto& r : results) {
    EXPECT_TRUE(r.pass) << core::format_jacobian_check_line(r);
    EXPECT_GE(r.points, 1) << r.function;
    EXPECT_LE(r.points, 20) << r.function;
  }
}

TEST(CheckSystemJacobians, CatchesAWrongBlockInTheHandWrittenFx) {
  const WrongGravityGradient sys;
  const auto results = check_system_jacobians(sys, "t", 20);
  bool found = false;
  for (const auto& r : results) {
    if (r.function == "t.F_x") {
      found = true;
      EXPECT_FALSE(r.pass) << core::format_jacobian_check_line(r);
      EXPECT_GT(r.max_rel_error, 1.0);
    } else {
      EXPECT_TRUE(r.pass) << core::format_jacobian_check_line(r);
    }
  }
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace lincov_mc::app
