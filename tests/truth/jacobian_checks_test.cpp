// Tests of truth/jacobian_checks.hpp: the library entry point of the truth-model Jacobian checks
// (what `lincov-mc check-jacobians` runs) passes on every Jacobian, covers at least every
// function × input block that the other truth tests check, and catches a deliberately wrong one.
//
// Not statistical: each check is deterministic at its points (fixed seed), the verdict is
// core::compare_jacobians' relative norm ≤ 1e-8 (see jacobian_check.hpp).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <lincov_mc/truth/actuators.hpp>
#include <lincov_mc/truth/check_points.hpp>
#include <lincov_mc/truth/jacobian_checks.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace lincov_mc::truth {
namespace {

constexpr std::uint64_t kSeed = 20261214;

/// Function × input block pairs of check_truth_jacobians(), the only autodiff check of the
/// function-level truth Jacobians (the other truth tests test the models' physics): J_y 4, J_rho 2,
/// J_force 4, J_rcp 1, J_torque_aero 5, J_accel 1, J_torque_gg 2, J_omegadot 2, J_attstep 2,
/// J_torque_wheel 2, J_dv 4, J_gyro 2, J_starcam 3, J_los 6, J_z 6.
constexpr int kBlocks = 46;

const core::JacobianCheckResult* find(const std::vector<core::JacobianCheckResult>& rs,
                                      const std::string& name) {
  for (const auto& r : rs) {
    if (r.function == name) return &r;
  }
  return nullptr;
}

TEST(CheckTruthJacobians, EveryJacobianPassesAtEveryPoint) {
  const std::vector<core::JacobianCheckResult> results =
      check_truth_jacobians(checks::kPoints, kSeed);
  std::printf("\n%s", core::format_jacobian_check_table(results).c_str());
  EXPECT_EQ(static_cast<int>(results.size()), kBlocks);
  std::set<std::string> names;
  for (const auto& r : results) {
    EXPECT_TRUE(r.pass) << core::format_jacobian_check_line(r);
    EXPECT_EQ(r.points, checks::kPoints) << r.function;
    EXPECT_EQ(r.rel_tol, checks::kJacobianRelTol) << r.function;
    EXPECT_TRUE(names.insert(r.function).second) << "duplicate " << r.function;
  }
  for (const char* expected :
       {"gravity.J_accel_r", "aero.J_force_p_aero", "sensors.J_focal_plane_theta_c",
        "actuators.J_impulsive_dv_theta_c", "sensors.J_line_of_sight_eps_optrk",
        "rigid_body.J_attitude_step_omega", "atmosphere.J_rho_p_atm"}) {
    EXPECT_TRUE(names.count(expected)) << "missing " << expected;
  }
}

TEST(CheckTruthJacobians, IsDeterministicAndHonoursOptions) {
  const auto a = check_truth_jacobians(3, kSeed);
  const auto b = check_truth_jacobians(3, kSeed);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].function, b[i].function);
    EXPECT_EQ(a[i].max_rel_error, b[i].max_rel_error) << a[i].function;
  }
  // A tolerance below rounding (1e-300) must make the rounding-level errors fail somewhere.
  core::JacobianCheckOptions strict;
  strict.rel_tol = 1e-300;
  const auto s = check_truth_jacobians(3, kSeed, strict);
  EXPECT_TRUE(std::any_of(s.begin(), s.end(), [](const auto& r) { return !r.pass; }));
  EXPECT_THROW(check_truth_jacobians(0, kSeed), std::invalid_argument);
}

TEST(CheckTruthJacobians, BlockCheckCatchesDvAttitudeJacobianWithWrongSign) {
  // The classic sign error: ∂Δv_i/∂δθ_c = +T_c_iᵀ [Δv_c×] instead of
  // −T_c_iᵀ [Δv_c×]. Through the same per-block check as check_truth_jacobians(), only the θ_c
  // block must fail (by orders of magnitude: rel error 2 on the dominant entries), the others
  // still pass.
  checks::Rng rng(310);
  const core::StateLayout in = checks::dv_input_layout();
  core::StateLayout out;
  out.add_vector("dv_i", 3);
  std::vector<core::JacobianCheckResult> results;
  for (int k = 0; k < 20; ++k) {
    const Eigen::VectorXd x = checks::random_dv_point(rng, k);
    auto J = impulsive_dv_jacobians(Eigen::Vector3d(x.head<3>()), Eigen::Vector4d(x.segment<4>(3)),
                                    ScaleMisalignBias<double>::from_vector(x.segment<9>(7)),
                                    Eigen::Vector3d(x.segment<3>(16)));
    J.J_dv_theta = -J.J_dv_theta;  // wrong
    Eigen::MatrixXd J_hand(3, 18);
    J_hand << J.J_dv_com, J.J_dv_theta, J.J_dv_p, J.J_dv_noise;
    auto f = [](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return core::VecX<T>(
          impulsive_dv_i(Vec3<T>(xx.template head<3>()), Quat<T>(xx.template segment<4>(3)),
                         ScaleMisalignBias<T>::from_vector(xx.template segment<9>(7)),
                         Vec3<T>(xx.template segment<3>(16))));
    };
    accumulate_block_checks(results, "actuators.J_impulsive_dv", f, in, out, x, J_hand);
  }
  ASSERT_EQ(results.size(), 4u);
  const auto* theta = find(results, "actuators.J_impulsive_dv_theta_c");
  ASSERT_NE(theta, nullptr);
  EXPECT_FALSE(theta->pass) << core::format_jacobian_check_line(*theta);
  EXPECT_GT(theta->max_rel_error, 1.0);
  EXPECT_EQ(theta->points, 20);
  for (const char* ok : {"actuators.J_impulsive_dv_dv_com", "actuators.J_impulsive_dv_p_dv",
                         "actuators.J_impulsive_dv_w"}) {
    const auto* r = find(results, ok);
    ASSERT_NE(r, nullptr) << ok;
    EXPECT_TRUE(r->pass) << core::format_jacobian_check_line(*r);
  }
}

}  // namespace
}  // namespace lincov_mc::truth
