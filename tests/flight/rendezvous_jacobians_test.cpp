// Every hand-written partial of the 6-DOF flight software against Ceres autodiff
// (flight/jacobian_checks.hpp), the checker failing on a deliberately broken partial, and the
// gated update every filter uses (flight/measurement_update.hpp).

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>

#include "lincov_mc/core/jacobian_check.hpp"
#include "lincov_mc/flight/jacobian_checks.hpp"
#include "lincov_mc/flight/measurement_update.hpp"
#include "lincov_mc/flight/rendezvous_guidance.hpp"
#include "lincov_mc/flight/rendezvous_nav.hpp"
#include "lincov_mc/flight/rendezvous_proximity.hpp"

namespace lincov_mc::flight {
namespace {

/// ≥ 20 points per partial (the issue); 24 so that each of the four parameter regimes (zero,
/// small, small, large) is hit six times.
constexpr int kPoints = 24;

TEST(FlightJacobians, EveryPartialMatchesAutodiff) {
  const auto results = check_flight_jacobians(kPoints, 20240605);
  std::cout << core::format_jacobian_check_table(results);
  ASSERT_EQ(results.size(), 15u);
  for (const auto& r : results) {
    EXPECT_TRUE(r.pass) << core::format_jacobian_check_line(r);
    EXPECT_GE(r.points, kPoints) << r.function;
    EXPECT_LE(r.max_rel_error, 1e-8) << r.function;
  }
}

TEST(FlightJacobians, CheckerCatchesABrokenPartial) {
  // The same autodiff oracle against two deliberately wrong partials: F̂_x̂ with +[ω̂×] in the
  // chaser attitude row (the classic sign error of the error-state kinematics), and ΔĜ_x̂
  // without the rotation of the LVLH axes with the object's position (r_o columns short).
  RendezvousNavParams p;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(NavIndex::kSize);
  x << 6.778e6, 1e3, -2e3, 10.0, 7.6e3, 1.0, 0.1, 0.2, 0.3, 0.927, 1e-3, -2e-3, 5e-4,
      6.778e6 - 800.0, 1e3 + 300.0, -2e3 - 500.0, 10.5, 7.6e3, 1.2, -0.3, 0.1, 0.2, 0.927,
      Eigen::VectorXd::Constant(24, 1e-4);
  for (const int q : {NavIndex::kOq, NavIndex::kCq}) x.segment<4>(q).normalize();
  const Eigen::Vector3d w_meas(0.01, -0.02, 0.03);
  const Eigen::VectorXd rate_bar = nav_tangent_rate<double>(x, w_meas, p);
  const Eigen::Vector3d w_hat = compensated_rate<double>(x, w_meas);
  auto f = [&](const auto& xx) {
    using T = typename std::decay_t<decltype(xx)>::Scalar;
    return nav_error_rate<T>(xx, nav_tangent_rate_given_rate<T>(xx, Vec3<T>(w_hat.cast<T>()), p), x,
                             rate_bar);
  };
  core::StateLayout out;
  out.add_vector("x", NavIndex::kErrorSize);
  Eigen::MatrixXd F = nav_rate_jacobian(x, w_meas, p);
  EXPECT_TRUE(core::check_jacobian("F", f, rendezvous_nav_layout(), out, x, F).pass);
  F.block<3, 3>(NavIndex::eCth, NavIndex::eCth) *= -1.0;
  EXPECT_FALSE(core::check_jacobian("F broken", f, rendezvous_nav_layout(), out, x, F).pass);

  CwTargeting g{1.13e-3, 1200.0, Eigen::Vector3d(-10.0, 0.0, 0.0)};
  auto fg = [&](const auto& xx) {
    using T = typename std::decay_t<decltype(xx)>::Scalar;
    return VecX<T>(cw_dv_command<T>(xx, 0.0, g));
  };
  core::StateLayout out3;
  out3.add_vector("x", 3);
  Eigen::MatrixXd G = cw_dv_command_jacobian(x, 0.0, g);
  EXPECT_TRUE(core::check_jacobian("G", fg, rendezvous_nav_layout(), out3, x, G).pass);
  G.block<3, 3>(0, NavIndex::eOr) = -G.block<3, 3>(0, NavIndex::eCr);  // frame rotation dropped
  EXPECT_FALSE(core::check_jacobian("G broken", fg, rendezvous_nav_layout(), out3, x, G).pass);

  // Proximity ΔĜ_x̂ (Eqs. 113-116) with the commanded attitude of Eq. 120 (so the attach-point
  // terms of Eqs. 114-115 move with the object's attitude and rate): broken by taking the
  // partial of the given-attitude mode, i.e. forgetting that q̂_com and ω̂_com depend on x̂,
  // and separately by a sign error in the ω̂_o × ρ term's column.
  ProximityControlParams pc;
  pc.k_r = -0.01 * Eigen::Matrix3d::Identity();
  pc.k_v = -0.3 * Eigen::Matrix3d::Identity();
  pc.r_dock_o = Eigen::Vector3d(-2.0, 0.5, 0.0);
  pc.r_attach_c = Eigen::Vector3d(0.0, 0.0, 1.5);
  pc.q_des_o = Eigen::Vector4d(0.1, -0.3, 0.2, 0.9).normalized();
  const ProximityTrajectoryPoint d{Eigen::Vector3d(20.0, -3.0, 5.0), Eigen::Vector3d(-0.1, 0, 0)};
  auto fp = [&](const auto& xx) {
    using T = typename std::decay_t<decltype(xx)>::Scalar;
    return VecX<T>(proximity_dv_command<T>(xx, d, pc));
  };
  const Eigen::MatrixXd Gp = proximity_dv_command_jacobian(x, d, pc);
  EXPECT_TRUE(core::check_jacobian("Gp", fp, rendezvous_nav_layout(), out3, x, Gp).pass);
  ProximityControlParams given = pc;
  given.attitude_from_object = false;
  given.q_com_i = core::quat_multiply(pc.q_des_o, Eigen::Vector4d(x.segment<4>(NavIndex::kOq)));
  given.w_com_c = core::quat_to_dcm(pc.q_des_o) * x.segment<3>(NavIndex::kOw);
  const Eigen::MatrixXd Gp_given = proximity_dv_command_jacobian(x, d, given);
  EXPECT_LT(
      (proximity_dv_command<double>(x, d, given) - proximity_dv_command<double>(x, d, pc)).norm(),
      1e-15);  // same command, so only the partial differs
  EXPECT_FALSE(
      core::check_jacobian("Gp broken: q_com fixed", fp, rendezvous_nav_layout(), out3, x, Gp_given)
          .pass);
  Eigen::MatrixXd Gp_sign = Gp;
  Gp_sign.block<3, 3>(0, NavIndex::eOw) *= -1.0;
  EXPECT_FALSE(
      core::check_jacobian("Gp broken: w_o sign", fp, rendezvous_nav_layout(), out3, x, Gp_sign)
          .pass);
}

TEST(FlightRendezvousFilter, ResidualGateRejectsOutliersAndLeavesStateAlone) {
  // Gate: NIS ≤ χ²_m(0.9999). A star-camera residual of 3σ per axis (NIS ≈ 27 with P̂ ≪ R̂) is
  // beyond χ²_3(0.9999) = 21.1 and must be rejected; 1σ per axis (NIS ≈ 3) accepted.
  RendezvousNavParams p;
  p.sigma_starcam_rad = 1e-4;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(NavIndex::kSize);
  x(NavIndex::kOq + 3) = 1.0;
  x(NavIndex::kCq + 3) = 1.0;
  x(NavIndex::kOr + 2) = 7e6;
  x(NavIndex::kCr + 2) = 7e6;
  Eigen::MatrixXd P = 1e-14 * Eigen::MatrixXd::Identity(45, 45);
  const Eigen::MatrixXd H = star_camera_jacobian(x, p);
  const Eigen::MatrixXd R = 1e-8 * Eigen::MatrixXd::Identity(3, 3);
  EXPECT_NEAR(residual_gate(3, 0.9999), 21.108, 1e-3);
  Eigen::VectorXd x1 = x;
  Eigen::MatrixXd P1 = P;
  const UpdateOutcome rejected = gated_update(
      rendezvous_nav_layout(), x1, P1, Eigen::Vector3d::Constant(3e-4), H, R, p.gate_probability);
  EXPECT_FALSE(rejected.accepted);
  EXPECT_GT(rejected.nis, rejected.gate);
  EXPECT_EQ(x1, x);
  EXPECT_EQ(P1, P);
  const UpdateOutcome accepted = gated_update(
      rendezvous_nav_layout(), x1, P1, Eigen::Vector3d::Constant(1e-4), H, R, p.gate_probability);
  EXPECT_TRUE(accepted.accepted);
  EXPECT_LT(P1.trace(), P.trace());
  EXPECT_NEAR(x1.segment<4>(NavIndex::kCq).norm(), 1.0, 1e-15);  // multiplicative update
}

TEST(FlightUpdate, ASigmaGateIsTheNisGateAtItsNormalProbability) {
  // The translational system's "k σ" gate: χ²₁ at erf(k/√2) is exactly k² (a scalar residual is
  // rejected beyond k √S), and +∞ gates nothing.
  for (const double k : {1.0, 3.0, 5.0}) {
    EXPECT_NEAR(residual_gate(1, gate_probability_of_sigma(k)), k * k, 1e-9 * k * k) << k;
  }
  EXPECT_EQ(gate_probability_of_sigma(std::numeric_limits<double>::infinity()), 1.0);
  EXPECT_TRUE(std::isinf(residual_gate(3, 1.0)));
  // On an all-vector layout the update is additive. A scalar state with P = R = H = 1 has S = 2,
  // so the 5σ gate rejects |r| > 5√2 and accepts just inside it, with K = 1/2.
  core::StateLayout scalar;
  scalar.add_vector("x", 1);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(1);
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(1, 1);
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(1, 1);
  const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(1, 1);
  const double p5 = gate_probability_of_sigma(5.0);
  const double edge = 5.0 * std::sqrt(2.0);
  EXPECT_FALSE(
      gated_update(scalar, x, P, Eigen::VectorXd::Constant(1, edge * 1.001), H, R, p5).accepted);
  EXPECT_EQ(x(0), 0.0);
  EXPECT_TRUE(
      gated_update(scalar, x, P, Eigen::VectorXd::Constant(1, edge * 0.999), H, R, p5).accepted);
  EXPECT_DOUBLE_EQ(x(0), 0.5 * edge * 0.999);  // K = P/(P + R) = 1/2
  EXPECT_DOUBLE_EQ(P(0, 0), 0.5);
}

}  // namespace
}  // namespace lincov_mc::flight
