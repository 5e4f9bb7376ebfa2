// The iterated EKF's measurement update (flight/measurement_update.hpp iterated_update()): one
// iteration is the EKF's gated update bit for bit; the iterates converge to the Gauss–Newton MAP
// (a scalar toy against its closed form, and the 6-DOF optical camera at short range with a large
// prior error, through the normal equations); the gate is decided on the first residual.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <iostream>
#include <stdexcept>
#include <vector>

#include "lincov_mc/core/rotation.hpp"
#include "lincov_mc/flight/measurement_update.hpp"
#include "lincov_mc/flight/rendezvous_nav.hpp"

namespace lincov_mc::flight {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using I = NavIndex;

// --- scalar toy: h(x) = x³/3 + x, a closed-form MAP -----------------------------------------

// With z = 2, P = R = 1 and the prior mean m = x* − P h'(x*)(z − h(x*))/R = −1/3, the MAP (the
// zero of the normal equation h'(x)(z − h(x))/R − (x − m)/P, convex there) is x* = 1 exactly.
// Gauss–Newton drops the (z − h)h'' term of the Hessian, so near x* its error contracts linearly
// by ρ = |(z − h(x*)) h''(x*)| / (h'(x*)²/R + 1/P) = (2/3 · 2)/(4 + 1) = 4/15.
struct Toy {
  core::StateLayout layout;
  MeasurementAt at = [](const VectorXd& x, VectorXd& r, MatrixXd& H) {
    r = VectorXd::Constant(1, 2.0 - (x(0) * x(0) * x(0) / 3.0 + x(0)));
    H = MatrixXd::Constant(1, 1, x(0) * x(0) + 1.0);
  };
  Toy() { layout.add_vector("x", 1); }
  double iterate(int n) const {
    VectorXd x = VectorXd::Constant(1, -1.0 / 3.0);
    MatrixXd P = MatrixXd::Identity(1, 1);
    const UpdateOutcome out = iterated_update(layout, x, P, at, MatrixXd::Identity(1, 1), 1.0, n);
    EXPECT_TRUE(out.accepted);
    return x(0);
  }
};

TEST(IteratedUpdate, ScalarToyConvergesToTheClosedFormMapAtGaussNewtonsRate) {
  const Toy toy;
  std::vector<double> err;
  for (int n = 1; n <= 20; ++n) err.push_back(std::abs(toy.iterate(n) - 1.0));
  for (std::size_t i = 0; i < err.size(); ++i) std::cout << i + 1 << " " << err[i] << "\n";
  // The first iterate is the EKF's, 0.167 off (a strongly curved h); each further iteration
  // contracts the error, and by 20 it is 1.9e-12 (measured; (4/15)^19 · 0.17 ≈ 2.3e-12).
  EXPECT_GT(err[0], 0.1);
  for (std::size_t i = 1; i < err.size(); ++i) EXPECT_LT(err[i], err[i - 1]) << i;
  EXPECT_LT(err.back(), 1e-11);
  // The contraction of late iterations is ρ = 4/15 to 1 % (the linear rate, second-order terms
  // of the error ≈ 1e-4 relative at iteration 8).
  EXPECT_NEAR(err[8] / err[7], 4.0 / 15.0, 0.01 * 4.0 / 15.0);
}

/// The EKF's gated update and iterated_update() with `iterations` of the toy from its prior.
struct ToyUpdates {
  UpdateOutcome ekf, iekf;
  VectorXd x_ekf, x_iekf;
  MatrixXd P_ekf, P_iekf;
};
ToyUpdates toy_updates(double probability, int iterations) {
  const Toy toy;
  ToyUpdates u;
  u.x_ekf = u.x_iekf = VectorXd::Constant(1, -1.0 / 3.0);
  u.P_ekf = u.P_iekf = MatrixXd::Identity(1, 1);
  const MatrixXd R = MatrixXd::Identity(1, 1);
  VectorXd r;
  MatrixXd H;
  toy.at(u.x_ekf, r, H);
  u.ekf = gated_update(toy.layout, u.x_ekf, u.P_ekf, r, H, R, probability);
  u.iekf = iterated_update(toy.layout, u.x_iekf, u.P_iekf, toy.at, R, probability, iterations);
  return u;
}

TEST(IteratedUpdate, OneIterationIsTheGatedUpdateBitForBit) {
  const ToyUpdates u = toy_updates(0.9999, 1);
  EXPECT_TRUE(u.ekf.accepted);
  EXPECT_EQ(u.ekf.accepted, u.iekf.accepted);
  EXPECT_EQ(u.ekf.nis, u.iekf.nis);
  EXPECT_EQ(u.x_ekf, u.x_iekf);
  EXPECT_EQ(u.P_ekf, u.P_iekf);
  const Toy toy;
  VectorXd x = u.x_iekf;
  MatrixXd P = u.P_iekf;
  EXPECT_THROW(iterated_update(toy.layout, x, P, toy.at, P, 0.9999, 0), std::invalid_argument);
}

TEST(IteratedUpdate, GateIsDecidedOnTheFirstResidualAsTheEkf) {
  // z = 2 from m = −1/3: r_0 = 2 + 1/3 + 1/81 ≈ 2.35, S_0 = 2.23, NIS 2.47. A 1σ gate (χ²₁ = 1)
  // rejects it, although the iterated residual at x* is 2/3: nothing changes, and the outcome
  // is the EKF's (same NIS, same threshold).
  const ToyUpdates u = toy_updates(gate_probability_of_sigma(1.0), 5);
  EXPECT_FALSE(u.ekf.accepted);
  EXPECT_FALSE(u.iekf.accepted);
  EXPECT_EQ(u.iekf.nis, u.ekf.nis);
  EXPECT_EQ(u.iekf.gate, u.ekf.gate);
  EXPECT_EQ(u.x_iekf(0), -1.0 / 3.0);
  EXPECT_EQ(u.P_iekf(0, 0), 1.0);
}

// --- 6-DOF optical camera at 10 m with a 2.7-m, 4-deg prior error --------------------------

struct OpticalCase {
  RendezvousNavParams p;
  VectorXd x_true = VectorXd::Zero(I::kSize);
  VectorXd x_prior;
  MatrixXd P = MatrixXd::Zero(I::kErrorSize, I::kErrorSize);
  MatrixXd R;
  std::vector<Vector3d> features{
      {0.0, 0.5, 0.5}, {0.0, -0.5, 0.5}, {0.0, 0.5, -0.5}, {0.3, -0.5, -0.5}};
  std::vector<Eigen::Vector2d> z;
  MeasurementAt at;

  OpticalCase() {
    p.sigma_optrk = 1e-3;
    x_true.segment<3>(I::kOr) = Vector3d(7e6, 0.0, 0.0);
    x_true.segment<3>(I::kOv) = Vector3d(0.0, 7.5e3, 0.0);
    x_true(I::kOq + 3) = 1.0;
    x_true.segment<3>(I::kCr) = Vector3d(7e6 - 10.0, 0.0, 0.0);
    x_true.segment<3>(I::kCv) = Vector3d(0.0, 7.5e3, 0.0);
    Eigen::Matrix3d T_c;  // camera boresight (chaser z) along inertial +x, at the object
    T_c << 0, 1, 0, 0, 0, 1, 1, 0, 0;
    x_true.segment<4>(I::kCq) = core::dcm_to_quat(T_c);
    VectorXd e = VectorXd::Zero(I::kErrorSize);
    e.segment<3>(I::eCr) = Vector3d(1.5, -2.0, 1.0);      // 2.7 m at 10 m range
    e.segment<3>(I::eCth) = Vector3d(0.03, -0.05, 0.04);  // 4 deg
    e.segment<3>(I::eOth) = Vector3d(-0.02, 0.01, 0.015);
    x_prior = rendezvous_nav_layout().plus(x_true, e);
    VectorXd sd = VectorXd::Constant(I::kErrorSize, 1e-4);
    sd.segment<3>(I::eOr).setConstant(0.5);
    sd.segment<3>(I::eCr).setConstant(2.0);
    sd.segment<3>(I::eCth).setConstant(0.05);
    sd.segment<3>(I::eOth).setConstant(0.02);
    P = sd.cwiseProduct(sd).asDiagonal();
    const int K = static_cast<int>(features.size());
    R = p.sigma_optrk * p.sigma_optrk * MatrixXd::Identity(2 * K, 2 * K);
    for (const Vector3d& f : features) z.push_back(optical_prediction<double>(x_true, f, p));
    at = [this, K](const VectorXd& x, VectorXd& r, MatrixXd& H) {
      r.resize(2 * K);
      H.resize(2 * K, I::kErrorSize);
      for (int k = 0; k < K; ++k) {
        const std::size_t ku = static_cast<std::size_t>(k);
        H.middleRows(2 * k, 2) = optical_jacobian(x, features[ku], p);
        r.segment<2>(2 * k) = z[ku] - optical_prediction<double>(x, features[ku], p);
      }
    };
  }

  /// The iterate after n iterations.
  VectorXd iterate(int n) const {
    VectorXd x = x_prior;
    MatrixXd Pn = P;
    EXPECT_TRUE(iterated_update(rendezvous_nav_layout(), x, Pn, at, R, 1.0, n).accepted);
    return x;
  }

  /// The normal equation's residual at x, whitened by P̂⁻^½ (Lᵀ g with P̂⁻ = L Lᵀ, units of
  /// measurement σ): g = Hᵀ R⁻¹ r(x) − P̂⁻⁻¹ (x ⊖ x̂⁻), H at x. Zero at the Gauss–Newton MAP.
  double normal_residual(const VectorXd& x) const {
    VectorXd r;
    MatrixXd H;
    at(x, r, H);
    const Eigen::LLT<MatrixXd> llt(P);
    const VectorXd g =
        H.transpose() * (R.ldlt().solve(r)) - llt.solve(rendezvous_nav_layout().minus(x, x_prior));
    return (MatrixXd(llt.matrixL()).transpose() * g).norm();
  }
};

TEST(IteratedUpdate, OpticalCameraAtShortRangeConvergesToTheGaussNewtonMap) {
  const OpticalCase c;
  const double g0 = c.normal_residual(c.x_prior);
  std::vector<double> g;
  for (int n = 1; n <= 8; ++n) g.push_back(c.normal_residual(c.iterate(n)));
  std::cout << "g0 " << g0 << "\n";
  for (std::size_t i = 0; i < g.size(); ++i) std::cout << i + 1 << " " << g[i] << "\n";
  // The EKF's single step leaves a tenth of the prior's normal-equation residual (the curvature
  // of l/l_z over a 2.7-m error at 10 m; measured 0.096); every further iteration reduces it
  // (3.3e-4 of the prior's after 3), and after 8 it is below 1e-9 of it (measured 5e-11, where
  // rounding of the 1e6-sized whitened terms begins): the iterate solves the normal equations.
  EXPECT_GT(g[0], 1e-2 * g0);
  for (std::size_t i = 1; i < g.size(); ++i) EXPECT_LT(g[i], g[i - 1]) << i + 1;
  EXPECT_LT(g.back(), 1e-9 * g0);
  // The MAP's estimate is closer to the (noise-free) truth than the EKF's in the chaser position.
  const core::StateLayout& nav = rendezvous_nav_layout();
  const double e_ekf = nav.minus(c.iterate(1), c.x_true).segment<3>(I::eCr).norm();
  const double e_map = nav.minus(c.iterate(8), c.x_true).segment<3>(I::eCr).norm();
  std::cout << "chaser position error: ekf " << e_ekf << " m, iterated " << e_map << " m\n";
  EXPECT_LT(e_map, e_ekf);
}

TEST(IteratedUpdate, AttitudeDifferenceOfTheIterateIsMinusItsCorrection) {
  // x_i = x̂⁻ ⊕ δ_i composes q_i = δq(δ_i) ⊗ q̂⁻, so x̂⁻ ⊖ x_i = Log(q̂⁻ ⊗ q_i*) = Log(δq(−δ_i)):
  // exactly −δ_i (rounding), a perturbation at x_i, the point H_i is taken at.
  const OpticalCase c;
  VectorXd d = VectorXd::Zero(I::kErrorSize);
  d.segment<3>(I::eCth) = Vector3d(0.3, -0.2, 0.1);
  d.segment<3>(I::eOth) = Vector3d(-0.05, 0.02, 0.4);
  d.segment<3>(I::eCr) = Vector3d(1.0, 2.0, -3.0);
  const core::StateLayout& nav = rendezvous_nav_layout();
  const VectorXd back = nav.minus(c.x_prior, nav.plus(c.x_prior, d));
  EXPECT_LT((back + d).cwiseAbs().maxCoeff(), 1e-12);
}

}  // namespace
}  // namespace lincov_mc::flight
