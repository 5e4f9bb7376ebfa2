// Tests of the LinCov engine (lincov/) on the linear toy system, for which LinCov is exact.

#include "lincov_mc/lincov/lincov.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>
#include <utility>
#include <vector>

#include "lincov_mc/core/closed_loop_driver.hpp"
#include "linear_toy_system.hpp"
#include "test_support.hpp"

namespace lincov_mc::lincov {
namespace {

namespace toy = lincov_mc::testing;
// The discretisation lives in core (core/discretization.hpp: LinCov's step and the flight's P̂).
using core::discretize_structured;
using core::propagate_structured;
using core::StructuredStep;
using core::taylor_discretize_sparse;
using core::van_loan;
using core::van_loan_decoupled;
using core::van_loan_taylor;
using Eigen::MatrixXd;
using Eigen::VectorXd;

/// Covariance comparison relative to the variances: |a_ij − b_ij| ≤ tol·√(v_i v_j) with
/// v_i = max(a_ii, b_ii) (the diagonal compared relatively, off-diagonals relative to the scale
/// of their correlation; exact zeros on both sides pass).
::testing::AssertionResult CovClose(const MatrixXd& a, const MatrixXd& b, double tol) {
  if (a.rows() != b.rows() || a.cols() != b.cols() || a.rows() != a.cols()) {
    return ::testing::AssertionFailure() << "sizes differ: " << a.rows() << "x" << a.cols()
                                         << " vs " << b.rows() << "x" << b.cols();
  }
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      const double scale = std::sqrt(std::max(a(i, i), b(i, i)) * std::max(a(j, j), b(j, j)));
      const double d = std::abs(a(i, j) - b(i, j));
      if (!(d <= tol * scale)) {
        return ::testing::AssertionFailure()
               << "entry (" << i << "," << j << "): " << a(i, j) << " vs " << b(i, j) << ", |diff| "
               << d << " > " << tol << " x " << scale << "\na =\n"
               << a << "\nb =\n"
               << b;
      }
    }
  }
  return ::testing::AssertionSuccess();
}

/// The largest |a_ij − b_ij| / √(v_i v_j) (the measure CovClose bounds).
double max_rel_diff(const MatrixXd& a, const MatrixXd& b) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      const double scale = std::sqrt(std::max(a(i, i), b(i, i)) * std::max(a(j, j), b(j, j)));
      if (scale > 0.0) worst = std::max(worst, std::abs(a(i, j) - b(i, j)) / scale);
    }
  }
  return worst;
}

/// Forwards every call to an inner LinearToySystem; tests override what they change.
class ForwardingSystem : public core::ClosedLoopSystem {
 public:
  explicit ForwardingSystem(const toy::LinearToyOptions& options = {})
      : inner_(options), timeline_(inner_.timeline()) {}

  std::string name() const override { return "forwarding_" + inner_.name(); }
  const core::StateLayout& truth_layout() const override { return inner_.truth_layout(); }
  const core::StateLayout& nav_layout() const override { return inner_.nav_layout(); }
  const core::StateLayout& report_layout() const override { return inner_.report_layout(); }
  const core::EventTimeline& timeline() const override { return timeline_; }
  std::vector<std::string> noise_streams() const override { return inner_.noise_streams(); }
  std::vector<std::string> dv_labels() const override { return inner_.dv_labels(); }
  core::ClosedLoopState reference_initial_state() const override {
    return inner_.reference_initial_state();
  }
  MatrixXd initial_dispersion_covariance() const override {
    return inner_.initial_dispersion_covariance();
  }
  MatrixXd initial_knowledge_covariance() const override {
    return inner_.initial_knowledge_covariance();
  }
  void propagate(core::ClosedLoopState& s, double t_end_s,
                 core::RandomDraws* draws) const override {
    inner_.propagate(s, t_end_s, draws);
  }
  void measure_and_update(core::ClosedLoopState& s, int sensor,
                          core::RandomDraws* draws) const override {
    inner_.measure_and_update(s, sensor, draws);
  }
  core::ManeuverResult maneuver(core::ClosedLoopState& s, int maneuver,
                                core::RandomDraws* draws) const override {
    return inner_.maneuver(s, maneuver, draws);
  }
  VectorXd map_to_nav(const VectorXd& x) const override { return inner_.map_to_nav(x); }
  VectorXd report_truth(const VectorXd& x) const override { return inner_.report_truth(x); }
  VectorXd report_nav(const VectorXd& x_hat) const override { return inner_.report_nav(x_hat); }
  core::ContinuousJacobians continuous_jacobians(const core::ClosedLoopState& ref,
                                                 core::JacobianSource source) const override {
    return inner_.continuous_jacobians(ref, source);
  }
  core::MeasurementJacobians measurement_jacobians(const core::ClosedLoopState& ref, int sensor,
                                                   core::JacobianSource source) const override {
    return inner_.measurement_jacobians(ref, sensor, source);
  }
  core::ManeuverJacobians maneuver_jacobians(const core::ClosedLoopState& ref, int maneuver,
                                             core::JacobianSource source) const override {
    return inner_.maneuver_jacobians(ref, maneuver, source);
  }
  MatrixXd nav_map_jacobian(const core::ClosedLoopState& ref,
                            core::JacobianSource source) const override {
    return inner_.nav_map_jacobian(ref, source);
  }
  core::ReportJacobians report_jacobians(const core::ClosedLoopState& ref,
                                         core::JacobianSource source) const override {
    return inner_.report_jacobians(ref, source);
  }

  const toy::LinearToyOptions& options() const { return inner_.options(); }

 protected:
  toy::LinearToySystem inner_;
  core::EventTimeline timeline_;
};

/// The toy with its navigation filter ignored: no measurements and no maneuver (key times kept).
class NoFilterToy final : public ForwardingSystem {
 public:
  NoFilterToy() {
    std::vector<core::Event> kept;
    for (const core::Event& e : timeline_.events) {
      if (e.kind == core::EventKind::kKeyTime) kept.push_back(e);
    }
    timeline_.events = kept;
  }
};

/// Options under which the toy's filter models the truth exactly: no bias (σ_b = 0), q̂ = q,
/// R̂ = R, and no execution noise (the toy's filter adds nothing to P̂ at the burn, i.e. its
/// Ŝ_Δw = 0, so σ_Δv = 0 is part of "matching").
toy::LinearToyOptions matched_options() {
  toy::LinearToyOptions o;
  o.sigma_b_m = 0.0;
  o.q_a_hat = o.q_a;
  o.R_hat_m2 = o.R_m2;
  o.sigma_dv_m_per_s = 0.0;
  return o;
}

LinCovOptions with_coordinates(AugmentedCoordinates c) {
  LinCovOptions o;
  o.coordinates = c;
  return o;
}

const AugmentedCoordinates kBothCoordinates[] = {AugmentedCoordinates::kNavigationError,
                                                 AugmentedCoordinates::kNavigationDispersion};

// (a) With no measurements and no maneuver, D_true(t) = Φ(t) D₀ Φ(t)ᵀ + Q_d(t) in closed form:
// Φ = [[1, t, 0], [0, 1, 0], [0, 0, e^(−t/τ)]],
// Q_d = q [[t³/3, t²/2], [t²/2, t]] ⊕ σ_b² (1 − e^(−2t/τ)).
TEST(LinCovTest, OpenLoopDispersionMatchesClosedForm) {
  const NoFilterToy system;
  const toy::LinearToyOptions& o = system.options();
  for (const AugmentedCoordinates c : kBothCoordinates) {
    const LinCovResults r = run_lincov(system, with_coordinates(c));
    ASSERT_EQ(r.key_times.size(), 3u);
    EXPECT_TRUE(r.maneuvers.empty());
    for (const core::KeyTimeResult& k : r.key_times) {
      const double t = k.t_s;
      MatrixXd Phi = MatrixXd::Identity(3, 3);
      Phi(0, 1) = t;
      Phi(2, 2) = std::exp(-t / o.tau_b_s);
      MatrixXd Qd = MatrixXd::Zero(3, 3);
      Qd(0, 0) = o.q_a * t * t * t / 3.0;
      Qd(0, 1) = Qd(1, 0) = o.q_a * t * t / 2.0;
      Qd(1, 1) = o.q_a * t;
      Qd(2, 2) = o.sigma_b_m * o.sigma_b_m * (1.0 - std::exp(-2.0 * t / o.tau_b_s));
      const MatrixXd expected = Phi * system.initial_dispersion_covariance() * Phi.transpose() + Qd;
      EXPECT_TRUE(CovClose(k.stats.D_true, expected, 1e-10)) << k.name << " " << to_string(c);
    }
  }
}

// (b) Filter matching the truth: P_true equals the filter's own P̂ at every key time and grid point.
TEST(LinCovTest, MatchedFilterTrueErrorEqualsFilterCovariance) {
  const toy::LinearToySystem system(matched_options());
  for (const AugmentedCoordinates c : kBothCoordinates) {
    const LinCovResults r = run_lincov(system, with_coordinates(c));
    ASSERT_EQ(r.key_times.size(), 3u);
    for (const core::KeyTimeResult& k : r.key_times) {
      EXPECT_TRUE(CovClose(k.stats.P_true, k.stats.P_hat, 1e-9)) << k.name << " " << to_string(c);
    }
    ASSERT_EQ(r.grid.size(), 12u);
    for (const core::GridPointResult& g : r.grid) {
      EXPECT_TRUE(CovClose(g.report_P_true, g.report_P_hat, 1e-9)) << g.t_s;
    }
  }
}

// (b) With the bias on (the filter ignores it), the true navigation error exceeds P̂ on position.
TEST(LinCovTest, UnmodelledBiasMakesTrueErrorExceedFilterCovariance) {
  const toy::LinearToySystem system;  // σ_b = 2 m, not in the filter
  const LinCovResults r = run_lincov(system);
  const core::StateLayout& nav = system.nav_layout();
  for (const core::KeyTimeResult& k : r.key_times) {
    const double p_true = nav.error_block(k.stats.P_true, "p")(0, 0);
    const double p_hat = nav.error_block(k.stats.P_hat, "p")(0, 0);
    EXPECT_GT(p_true, 1.5 * p_hat) << k.name << ": P_true " << p_true << ", P_hat " << p_hat;
  }
}

// (b, docs/numerics.md "Cancellation") Dispersions 10⁵ times the navigation error in σ: carrying
// [δx; δe] keeps P_true = P̂ to 1e-9; the paper's [δx; δx̂] loses digits in Eq. 42.
class LargeDispersionToy final : public ForwardingSystem {
 public:
  LargeDispersionToy() : ForwardingSystem(matched_options()) {}
  MatrixXd initial_dispersion_covariance() const override {
    return 1e10 * inner_.initial_dispersion_covariance();
  }
};

TEST(LinCovTest, NavigationErrorCoordinatesAvoidCancellation) {
  const LargeDispersionToy system;
  double err[2] = {0.0, 0.0};
  for (int i = 0; i < 2; ++i) {
    const LinCovResults r = run_lincov(system, with_coordinates(kBothCoordinates[i]));
    for (const core::KeyTimeResult& k : r.key_times) {
      err[i] = std::max(err[i], max_rel_diff(k.stats.P_true, k.stats.P_hat));
    }
  }
  std::printf("[ measured ] P_true vs P_hat, D0 x 1e10: [dx; de] %.3g, [dx; dx_hat] %.3g\n", err[0],
              err[1]);
  EXPECT_LT(err[0], 1e-9);
  EXPECT_GT(err[1], 10.0 * err[0]);  // the cancellation is real and measurable
}

// (c) An independent hand propagation of the augmented covariance X = [δx; δx̂] for the toy:
// exact discrete Φ and Q_d over each 1 s between measurements, the Kalman update with the
// filter's own gain (its P̂ propagated here too), and the burn's correction, written out.
TEST(LinCovTest, MatchesHandPropagatedAugmentedCovariance) {
  const toy::LinearToySystem system;
  const toy::LinearToyOptions& o = system.options();
  ASSERT_EQ(o.measurement_interval_s, 1.0);
  const int n_seconds = static_cast<int>(o.duration_s);
  const int burn_second = static_cast<int>(o.maneuver_t_s);

  MatrixXd D0 = system.initial_dispersion_covariance();
  MatrixXd P0 = system.initial_knowledge_covariance();
  MatrixXd M = MatrixXd::Zero(2, 3);
  M(0, 0) = M(1, 1) = 1.0;
  MatrixXd C(5, 5);
  C << D0, D0 * M.transpose(), M * D0, M * D0 * M.transpose() + P0;
  MatrixXd P_hat = P0;

  const double dt = 1.0;
  MatrixXd Phi = MatrixXd::Identity(5, 5);
  Phi(0, 1) = dt;
  Phi(2, 2) = std::exp(-dt / o.tau_b_s);
  Phi(3, 4) = dt;
  MatrixXd Qd = MatrixXd::Zero(5, 5);
  Qd(0, 0) = o.q_a * dt * dt * dt / 3.0;
  Qd(0, 1) = Qd(1, 0) = o.q_a * dt * dt / 2.0;
  Qd(1, 1) = o.q_a * dt;
  Qd(2, 2) = o.sigma_b_m * o.sigma_b_m * (1.0 - std::exp(-2.0 * dt / o.tau_b_s));
  const MatrixXd Phi_nav = Phi.bottomRightCorner(2, 2);
  MatrixXd Q_hat(2, 2);
  Q_hat << dt * dt * dt / 3.0, dt * dt / 2.0, dt * dt / 2.0, dt;
  Q_hat *= o.q_a_hat;
  MatrixXd H_x(1, 3);
  H_x << 1.0, 0.0, 1.0;
  MatrixXd H_hat(1, 2);
  H_hat << 1.0, 0.0;
  MatrixXd G(1, 2);  // ΔĜ_x̂ of Δv = −(v̂ + p̂/t_go)
  G << -1.0 / o.t_go_s, -1.0;

  struct Expected {
    std::string name;
    MatrixXd D_true, D_nav, P_true, P_hat;
  };
  std::vector<Expected> expected;
  auto record = [&](const std::string& name) {
    MatrixXd L(2, 5);
    L << -M, MatrixXd::Identity(2, 2);
    expected.push_back(
        {name, C.topLeftCorner(3, 3), C.bottomRightCorner(2, 2), L * C * L.transpose(), P_hat});
  };
  MatrixXd dv_com_cov, dv_app_cov;
  for (int k = 1; k <= n_seconds; ++k) {
    C = Phi * C * Phi.transpose() + Qd;
    P_hat = Phi_nav * P_hat * Phi_nav.transpose() + Q_hat;
    // Update: K̂ from the filter's P̂⁻; X⁺ = 𝓐X + 𝓑ν (Eq. 34).
    const MatrixXd K_exact =
        P_hat * H_hat.transpose() / ((H_hat * P_hat * H_hat.transpose())(0, 0) + o.R_hat_m2);
    MatrixXd A = MatrixXd::Identity(5, 5);
    A.bottomLeftCorner(2, 3) = K_exact * H_x;
    A.bottomRightCorner(2, 2) -= K_exact * H_hat;
    MatrixXd B = MatrixXd::Zero(5, 1);
    B.bottomRows(2) = K_exact;
    C = A * C * A.transpose() + B * o.R_m2 * B.transpose();
    const MatrixXd I_KH = MatrixXd::Identity(2, 2) - K_exact * H_hat;
    P_hat = I_KH * P_hat * I_KH.transpose() + K_exact * o.R_hat_m2 * K_exact.transpose();
    if (k == burn_second) {
      record("burn-");
      dv_com_cov = G * C.bottomRightCorner(2, 2) * G.transpose();
      dv_app_cov = dv_com_cov + MatrixXd::Constant(1, 1, o.sigma_dv_m_per_s * o.sigma_dv_m_per_s);
      // Correction: δv += ΔĜ δx̂ + Δw (truth), δv̂ += ΔĜ δx̂ (navigation).
      MatrixXd D = MatrixXd::Identity(5, 5);
      D.block(1, 3, 1, 2) += G;
      D.block(4, 3, 1, 2) += G;
      C = D * C * D.transpose();
      C(1, 1) += o.sigma_dv_m_per_s * o.sigma_dv_m_per_s;
      record("burn+");
    }
    if (k == n_seconds) record("end");
  }

  for (const AugmentedCoordinates c : kBothCoordinates) {
    const LinCovResults r = run_lincov(system, with_coordinates(c));
    ASSERT_EQ(r.key_times.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
      const core::CovarianceSet& s = r.key_times[i].stats;
      const std::string what = expected[i].name + " " + to_string(c);
      EXPECT_EQ(r.key_times[i].name, expected[i].name);
      EXPECT_TRUE(CovClose(s.D_true, expected[i].D_true, 1e-9)) << what;
      EXPECT_TRUE(CovClose(s.D_nav, expected[i].D_nav, 1e-9)) << what;
      EXPECT_TRUE(CovClose(s.P_true, expected[i].P_true, 1e-9)) << what;
      EXPECT_TRUE(CovClose(s.P_hat, expected[i].P_hat, 1e-9)) << what;
      EXPECT_TRUE(CovClose(s.report_D_true, expected[i].D_true.topLeftCorner(2, 2), 1e-9));
      EXPECT_EQ(s.mean_dx.size(), 3);
      EXPECT_EQ(s.mean_de.size(), 2);
      EXPECT_EQ(s.mean_dx.norm(), 0.0);
    }
    ASSERT_EQ(r.maneuvers.size(), 1u);
    EXPECT_EQ(r.maneuvers[0].name, "burn");
    EXPECT_TRUE(CovClose(r.maneuvers[0].dv_commanded_cov, dv_com_cov, 1e-9));
    EXPECT_TRUE(CovClose(r.maneuvers[0].dv_applied_cov, dv_app_cov, 1e-9));
    ASSERT_EQ(r.maneuvers[0].dv_commanded_reference.size(), 1);
    // Reference: Δv = −(v̄ + p̄/t_go) from the reference run.
    EXPECT_NEAR(r.maneuvers[0].dv_applied_reference(0), r.maneuvers[0].dv_commanded_reference(0),
                0.0);
  }
}

// (d) C_A (and the carried covariance) symmetric and positive semi-definite at every key time.
// The no-filter toy is included because there the last operation before a key time is a
// propagation step (elsewhere an update, which also symmetrises).
TEST(LinCovTest, AugmentedCovarianceStaysSymmetricPositiveSemidefinite) {
  const toy::LinearToySystem with_filter;
  const NoFilterToy no_filter;
  for (const core::ClosedLoopSystem* system :
       {static_cast<const core::ClosedLoopSystem*>(&with_filter),
        static_cast<const core::ClosedLoopSystem*>(&no_filter)})
    for (const AugmentedCoordinates c : kBothCoordinates) {
      LinCovOptions options = with_coordinates(c);
      options.keep_augmented = true;
      options.health_check_every_steps = 1;
      const LinCovResults r = run_lincov(*system, options);
      ASSERT_EQ(r.augmented.size(), r.key_times.size());
      EXPECT_EQ(r.augmented_layout.error_size(), 5);
      for (const AugmentedSnapshot& a : r.augmented) {
        for (const MatrixXd* m : {&a.C_A, &a.carried}) {
          EXPECT_EQ(*m, m->transpose()) << a.name;  // exactly symmetric
          const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(*m);
          EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-12 * eig.eigenvalues().maxCoeff()) << a.name;
        }
      }
      // C_A's blocks are the outputs: D_true = C_A[truth], D_nav = C_A[nav] (Eqs. 39–40).
      for (std::size_t i = 0; i < r.augmented.size(); ++i) {
        EXPECT_TRUE(
            CovClose(r.augmented[i].C_A.topLeftCorner(3, 3), r.key_times[i].stats.D_true, 1e-12));
        EXPECT_TRUE(CovClose(r.augmented[i].C_A.bottomRightCorner(2, 2), r.key_times[i].stats.D_nav,
                             1e-12));
      }
    }
}

/// Negative truth measurement noise: the update makes C_A indefinite.
class NegativeNoiseToy final : public ForwardingSystem {
 public:
  core::MeasurementJacobians measurement_jacobians(const core::ClosedLoopState& ref, int sensor,
                                                   core::JacobianSource source) const override {
    core::MeasurementJacobians J = inner_.measurement_jacobians(ref, sensor, source);
    J.R_nu(0, 0) = -50.0;
    return J;
  }
};

TEST(LinCovTest, HealthCheckNamesTimeEventAndBlock) {
  const NegativeNoiseToy system;
  try {
    run_lincov(system);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("not positive semi-definite at t = 1 s"), std::string::npos) << what;
    EXPECT_NE(what.find("after measurement 'position_sensor'"), std::string::npos) << what;
    EXPECT_NE(what.find("nav_error.p"), std::string::npos) << what;
  }
}

/// NegativeNoiseToy's failure at t = 1 s, and after t = 1.5 s a Jacobian of the wrong size: the
/// flight ahead of the covariance thread fails later in the flight than the covariance does.
class TwoFailuresToy final : public ForwardingSystem {
 public:
  core::MeasurementJacobians measurement_jacobians(const core::ClosedLoopState& ref, int sensor,
                                                   core::JacobianSource source) const override {
    return negative_.measurement_jacobians(ref, sensor, source);
  }
  core::ContinuousJacobians continuous_jacobians(const core::ClosedLoopState& ref,
                                                 core::JacobianSource source) const override {
    core::ContinuousJacobians J = inner_.continuous_jacobians(ref, source);
    if (ref.t_s > 1.5) J.S_w = MatrixXd::Zero(2, 2);
    return J;
  }

 private:
  NegativeNoiseToy negative_;
};

// With the covariance on a thread of its own (LinCovOptions::covariance_thread), the error is
// the one the run on one thread throws: the first in flight order. Checked to fail when the
// run rethrows the flight's own error without draining the covariance thread first.
TEST(LinCovTest, CovarianceThreadReportsTheFirstFailureInFlightOrder) {
  const TwoFailuresToy system;
  for (const bool thread : {false, true}) {
    SCOPED_TRACE(thread ? "covariance thread" : "one thread");
    LinCovOptions options;
    options.covariance_thread = thread;
    try {
      run_lincov(system, options);
      FAIL() << "expected std::runtime_error";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("not positive semi-definite at t = 1 s"), std::string::npos) << what;
      EXPECT_NE(what.find("after measurement 'position_sensor'"), std::string::npos) << what;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "the later failure was reported: " << e.what();
    }
  }
}

/// A Jacobian of the wrong size.
class WrongSizeToy final : public ForwardingSystem {
 public:
  core::ContinuousJacobians continuous_jacobians(const core::ClosedLoopState& ref,
                                                 core::JacobianSource source) const override {
    core::ContinuousJacobians J = inner_.continuous_jacobians(ref, source);
    J.S_w = MatrixXd::Zero(2, 2);
    return J;
  }
};

TEST(LinCovTest, WrongJacobianSizeIsNamed) {
  const WrongSizeToy system;
  try {
    run_lincov(system);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("continuous_jacobians().S_w is 2x2, expected 3x3"),
              std::string::npos)
        << e.what();
  }
}

/// Records which Jacobian source the engine asked for.
class RecordingToy final : public ForwardingSystem {
 public:
  core::ContinuousJacobians continuous_jacobians(const core::ClosedLoopState& ref,
                                                 core::JacobianSource source) const override {
    count(source);
    return inner_.continuous_jacobians(ref, source);
  }
  core::MeasurementJacobians measurement_jacobians(const core::ClosedLoopState& ref, int sensor,
                                                   core::JacobianSource source) const override {
    count(source);
    return inner_.measurement_jacobians(ref, sensor, source);
  }
  core::ManeuverJacobians maneuver_jacobians(const core::ClosedLoopState& ref, int maneuver,
                                             core::JacobianSource source) const override {
    count(source);
    return inner_.maneuver_jacobians(ref, maneuver, source);
  }
  MatrixXd nav_map_jacobian(const core::ClosedLoopState& ref,
                            core::JacobianSource source) const override {
    count(source);
    return inner_.nav_map_jacobian(ref, source);
  }
  core::ReportJacobians report_jacobians(const core::ClosedLoopState& ref,
                                         core::JacobianSource source) const override {
    count(source);
    return inner_.report_jacobians(ref, source);
  }
  mutable std::atomic<int> hand{0};
  mutable std::atomic<int> autodiff{0};

 private:
  void count(core::JacobianSource s) const {
    (s == core::JacobianSource::kAutodiff ? autodiff : hand)++;
  }
};

// (e) Hand-written and autodiff Jacobian sources give the same result (the toy returns the same
// matrices for both); the flag reaches every Jacobian call.
TEST(LinCovTest, HandWrittenAndAutodiffSourcesAgree) {
  RecordingToy system;
  LinCovOptions hand_options;
  const LinCovResults hand = run_lincov(system, hand_options);
  EXPECT_GT(system.hand.load(), 0);
  EXPECT_EQ(system.autodiff.load(), 0);
  system.hand = 0;
  LinCovOptions ad_options;
  ad_options.jacobian_source = core::JacobianSource::kAutodiff;
  const LinCovResults ad = run_lincov(system, ad_options);
  EXPECT_EQ(system.hand.load(), 0);
  EXPECT_GT(system.autodiff.load(), 0);
  EXPECT_EQ(ad.jacobian_source, core::JacobianSource::kAutodiff);
  ASSERT_EQ(hand.key_times.size(), ad.key_times.size());
  for (std::size_t i = 0; i < hand.key_times.size(); ++i) {
    const core::CovarianceSet& a = hand.key_times[i].stats;
    const core::CovarianceSet& b = ad.key_times[i].stats;
    EXPECT_TRUE(CovClose(a.D_true, b.D_true, 1e-9));
    EXPECT_TRUE(CovClose(a.D_nav, b.D_nav, 1e-9));
    EXPECT_TRUE(CovClose(a.P_true, b.P_true, 1e-9));
  }
}

// (f) The toy is time-invariant between events and Van Loan is exact per step, so halving
// max_step changes nothing beyond round-off: bound 1e-10 relative (≈ 4.5e5 ε; 240–960 steps of
// a 10×10 exponential and a product each, each a few ε).
TEST(LinCovTest, HalvingStepOnTimeInvariantToyChangesOnlyRoundOff) {
  double worst = 0.0;
  LinCovResults coarse;
  for (const double dt : {0.5, 0.25, 0.125}) {
    toy::LinearToyOptions o;
    o.max_step_s = dt;
    const LinCovResults r = run_lincov(toy::LinearToySystem(o));
    if (!coarse.key_times.empty()) {
      for (std::size_t i = 0; i < r.key_times.size(); ++i) {
        worst = std::max(
            {worst, max_rel_diff(r.key_times[i].stats.D_true, coarse.key_times[i].stats.D_true),
             max_rel_diff(r.key_times[i].stats.P_true, coarse.key_times[i].stats.P_true)});
      }
    }
    coarse = r;
  }
  std::printf("[ measured ] time-invariant toy, largest change on halving max_step: %.3g\n", worst);
  EXPECT_LT(worst, 1e-10);
}

/// The toy with a time-varying bias time constant τ(t) = τ₀(1 + t/60 s) and process PSD
/// q(t) = q₀(1 + t/30 s) in its Jacobians, so the step evaluation matters.
class TimeVaryingToy final : public ForwardingSystem {
 public:
  explicit TimeVaryingToy(const toy::LinearToyOptions& o) : ForwardingSystem(o) {}
  core::ContinuousJacobians continuous_jacobians(const core::ClosedLoopState& ref,
                                                 core::JacobianSource source) const override {
    core::ContinuousJacobians J = inner_.continuous_jacobians(ref, source);
    const double tau = options().tau_b_s * (1.0 + ref.t_s / 60.0);
    J.F_x(2, 2) = -1.0 / tau;
    J.S_w(2, 2) = 2.0 * options().sigma_b_m * options().sigma_b_m / tau;
    J.S_w(1, 1) = options().q_a * (1.0 + ref.t_s / 30.0);
    return J;
  }
};

/// Largest relative change (max_rel_diff) of D_true and P_true over all key times.
double key_time_change(const LinCovResults& a, const LinCovResults& b) {
  double worst = 0.0;
  for (std::size_t i = 0; i < a.key_times.size(); ++i) {
    worst = std::max({worst, max_rel_diff(a.key_times[i].stats.D_true, b.key_times[i].stats.D_true),
                      max_rel_diff(a.key_times[i].stats.P_true, b.key_times[i].stats.P_true)});
  }
  return worst;
}

// (f) On a time-varying system, halving max_step converges: first order with the Jacobians at
// the step start (the change halves with each halving: ratio 2 ± 20 %), second order with the
// midpoint average (ratio 4 ± 20 %), and the midpoint change from 0.25 s to 0.125 s is < 1e-5
// relative (second-order error ~ (Δt²/12)·|d²F/dt²| terms, with τ, q varying over 30–60 s).
TEST(LinCovTest, HalvingStepConvergesOnTimeVaryingSystem) {
  const double steps[] = {1.0, 0.5, 0.25, 0.125};
  for (const StepEvaluation ev : {StepEvaluation::kStart, StepEvaluation::kMidpoint}) {
    std::vector<LinCovResults> runs;
    for (const double dt : steps) {
      toy::LinearToyOptions o;
      o.max_step_s = dt;
      LinCovOptions options;
      options.step_evaluation = ev;
      runs.push_back(run_lincov(TimeVaryingToy(o), options));
    }
    const double c1 = key_time_change(runs[0], runs[1]);
    const double c2 = key_time_change(runs[1], runs[2]);
    const double c3 = key_time_change(runs[2], runs[3]);
    std::printf(
        "[ measured ] %s: change on halving 1->0.5 %.3g, 0.5->0.25 %.3g, 0.25->0.125 %.3g"
        " (ratios %.3f, %.3f)\n",
        to_string(ev).c_str(), c1, c2, c3, c1 / c2, c2 / c3);
    const double order = ev == StepEvaluation::kStart ? 2.0 : 4.0;
    EXPECT_NEAR(c2 / c3, order, 0.2 * order);
    if (ev == StepEvaluation::kMidpoint) {
      EXPECT_LT(c3, 1e-5);
    } else {
      EXPECT_LT(c3, 1e-2);
    }
  }
}

/// The toy, counting its continuous_jacobians() calls.
class CountingToy final : public ForwardingSystem {
 public:
  explicit CountingToy(const toy::LinearToyOptions& o) : ForwardingSystem(o) {}
  core::ContinuousJacobians continuous_jacobians(const core::ClosedLoopState& ref,
                                                 core::JacobianSource source) const override {
    ++calls;
    return inner_.continuous_jacobians(ref, source);
  }
  mutable long calls = 0;
};

// The midpoint step evaluates the Jacobians at both ends of a step, but a step's end is the next
// one's start: with LinCovOptions::reuse_end_jacobians they are evaluated again only where an
// event (here a measurement update every 2 s, the burn at 60 s with one) changed the reference
// state in between. 240 steps of 0.5 s: 240 ends + the first start + the 59 starts after the
// updates at 2, 4, …, 118 s = 300 calls, against 480 without the reuse and 240 at the start.
TEST(LinCovTest, MidpointReusesTheStepEndJacobians) {
  toy::LinearToyOptions o;
  o.measurement_interval_s = 2.0;
  const auto calls = [&](StepEvaluation ev, bool reuse, long* steps = nullptr) {
    const CountingToy sys(o);
    LinCovOptions options;
    options.step_evaluation = ev;
    options.reuse_end_jacobians = reuse;
    const LinCovResults r = run_lincov(sys, options);
    if (steps != nullptr) *steps = r.steps;
    return sys.calls;
  };
  long steps = 0;
  EXPECT_EQ(calls(StepEvaluation::kMidpoint, true, &steps), 300);
  EXPECT_EQ(steps, 240);
  EXPECT_EQ(calls(StepEvaluation::kMidpoint, false), 480);
  EXPECT_EQ(calls(StepEvaluation::kStart, true), 240);
}

// The covariance thread on the toy: the same bits as one thread with the cache of Φ/Q_d hit at
// every step after the first few (each job completes its own copy of a cached step's deferred
// noise), without the cache, on the dense reference path (nothing deferred) and in the X
// coordinates. Checked to fail when a cached step's deferred noise is left out (Q_d zero).
TEST(LinCovTest, CovarianceThreadGivesTheSameBitsOnTheToy) {
  const toy::LinearToySystem system;
  std::vector<LinCovOptions> variants(4);
  variants[1].cache_time_invariant = false;
  variants[2].exploit_structure = false;
  variants[3].coordinates = AugmentedCoordinates::kNavigationDispersion;
  for (std::size_t v = 0; v < variants.size(); ++v) {
    SCOPED_TRACE("variant " + std::to_string(v));
    LinCovOptions one = variants[v];
    one.covariance_thread = false;
    LinCovOptions two = variants[v];
    two.covariance_thread = true;
    const LinCovResults a = run_lincov(system, one);
    const LinCovResults b = run_lincov(system, two);
    EXPECT_TRUE(core::results_identical(a, b));
    EXPECT_EQ(a.steps, b.steps);
    EXPECT_EQ(a.exponentials, b.exponentials);
  }
}

// The cache of Φ/Q_d for time-invariant steps: same results as without it, far fewer
// exponentials.
TEST(LinCovTest, TimeInvariantCacheGivesSameResult) {
  const toy::LinearToySystem system;
  LinCovOptions cached;
  LinCovOptions uncached;
  uncached.cache_time_invariant = false;
  const LinCovResults a = run_lincov(system, cached);
  const LinCovResults b = run_lincov(system, uncached);
  EXPECT_EQ(a.steps, 240);
  EXPECT_EQ(b.exponentials, b.steps);
  EXPECT_LT(a.exponentials, 5);
  EXPECT_LT(key_time_change(a, b), 1e-12);
}

/// Every hook it sees, in order, as one line each: the kind, the time and the id.
struct HookLog final : core::FlightObserver {
  std::vector<std::string> lines;
  void add(const char* what, double t_s, int id = -1) {
    lines.push_back(std::string(what) + " " + std::to_string(t_s) + " " + std::to_string(id));
  }
  void before_step(const core::ClosedLoopState& s, double) override { add("step", s.t_s); }
  void after_step(const core::ClosedLoopState& s, double) override { add("stepped", s.t_s); }
  void before_measurement(const core::ClosedLoopState& s, int k) override {
    add("measure", s.t_s, k);
  }
  void after_measurement(const core::ClosedLoopState& s, int k) override {
    add("measured", s.t_s, k);
  }
  void before_maneuver(const core::ClosedLoopState& s, int k) override { add("burn", s.t_s, k); }
  void after_maneuver(const core::ClosedLoopState& s, int k, const core::ManeuverResult&) override {
    add("burnt", s.t_s, k);
  }
  void at_key_time(const core::ClosedLoopState& s, int k) override { add("key", s.t_s, k); }
  void at_grid(const core::ClosedLoopState& s, int k) override { add("grid", s.t_s, k); }
};

// LinCovOptions::flight_observer sees every hook of the reference flight, in fly()'s order — the
// hooks of a plain fly() of the reference — with and without the covariance thread, and
// watching changes nothing. Checked to fail when the after_step hook is not passed on.
TEST(LinCovTest, FlightObserverSeesTheReferenceFlight) {
  const toy::LinearToySystem system;
  HookLog alone;
  core::ClosedLoopState s = system.reference_initial_state();
  core::fly(system, s, nullptr, alone);
  ASSERT_FALSE(alone.lines.empty());
  const LinCovResults plain = run_lincov(system);
  for (const bool thread : {false, true}) {
    SCOPED_TRACE(thread ? "covariance thread" : "one thread");
    HookLog log;
    LinCovOptions options;
    options.covariance_thread = thread;
    options.flight_observer = &log;
    const LinCovResults r = run_lincov(system, options);
    EXPECT_EQ(log.lines, alone.lines);
    EXPECT_TRUE(core::results_identical(r, plain));
  }
}

// LinCovOptions::step_observer sees every propagation step once, with the step's model in the
// carried coordinates and the covariance before it (the benchmark of one Example-A step relies
// on it).
TEST(LinCovTest, StepObserverSeesEveryStep) {
  const toy::LinearToySystem system;
  struct Count final : StepObserver {
    long calls = 0;
    bool shapes = true;
    void on_step(const MatrixXd& F, const MatrixXd& Q_c, double dt_s, const MatrixXd& C) override {
      ++calls;
      shapes = shapes && F.rows() == C.rows() && Q_c.rows() == C.rows() && dt_s > 0.0;
    }
  } count;
  LinCovOptions options;
  options.step_observer = &count;
  const LinCovResults r = run_lincov(system, options);
  EXPECT_EQ(count.calls, r.steps);
  EXPECT_TRUE(count.shapes);
  EXPECT_LT(key_time_change(r, run_lincov(system)), 1e-15);  // watching changes nothing
}

// Van Loan against the scalar closed form of a first-order Markov state (docs/numerics.md):
// φ = e^(fΔt), q_d = q (e^(2fΔt) − 1) / (2f), f = −1/τ.
TEST(LinCovTest, VanLoanMatchesScalarMarkovClosedForm) {
  const double tau = 50.0, q = 2.0 * 4.0 / tau, dt = 7.0, f = -1.0 / tau;
  MatrixXd Phi, Qd;
  van_loan(MatrixXd::Constant(1, 1, f), MatrixXd::Constant(1, 1, q), dt, Phi, Qd);
  EXPECT_NEAR(Phi(0, 0), std::exp(f * dt), 1e-15);
  EXPECT_NEAR(Qd(0, 0), q * (std::exp(2.0 * f * dt) - 1.0) / (2.0 * f), 1e-14);
}

/// Φ and Q_d by Eigen's Padé exponential of the 2n×2n Van Loan matrix: the reference.
void pade_van_loan(const MatrixXd& F, const MatrixXd& Q, double dt, MatrixXd& Phi, MatrixXd& Qd) {
  const long n = F.rows();
  MatrixXd M = MatrixXd::Zero(2 * n, 2 * n);
  M.topLeftCorner(n, n) = -F * dt;
  M.topRightCorner(n, n) = Q * dt;
  M.bottomRightCorner(n, n) = F.transpose() * dt;
  const MatrixXd E = M.exp();
  Phi = E.bottomRightCorner(n, n).transpose();
  Qd = Phi * E.topRightCorner(n, n);
}

// The Taylor forms (van_loan_taylor() and the sparse series of taylor_discretize_sparse()) against
// Eigen's Padé exponential of the 2n×2n Van Loan matrix, on the
// position-velocity structure of orbital dynamics (gravity gradients ~n², 1-s steps) and on a
// dense random F with ‖FΔt‖ ~ 1: agreement to 1e-13 relative (rounding of the sums), and the
// series gives up (returns false) when ‖FΔt‖ is large.
TEST(LinCovTest, VanLoanTaylorMatchesPadeExponential) {
  lincov_mc::testing::TestRng rng(7);
  MatrixXd F_orbit = MatrixXd::Zero(6, 6);
  F_orbit.topRightCorner(3, 3).setIdentity();
  const MatrixXd G = 1.3e-6 * MatrixXd::Random(3, 3);
  F_orbit.bottomLeftCorner(3, 3) = G + G.transpose();
  MatrixXd Q_orbit = MatrixXd::Zero(6, 6);
  Q_orbit.bottomRightCorner(3, 3) = 1.6e-9 * MatrixXd::Identity(3, 3);
  MatrixXd F_dense(8, 8);
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 8; ++j) F_dense(i, j) = rng.uniform(-0.3, 0.3);
  }
  MatrixXd L(8, 8);
  for (int i = 0; i < 8; ++i) {
    for (int j = 0; j < 8; ++j) L(i, j) = rng.uniform(-1.0, 1.0);
  }
  const MatrixXd Q_dense = L * L.transpose();
  for (const auto& [F, Q] : {std::pair{F_orbit, Q_orbit}, std::pair{F_dense, Q_dense}}) {
    MatrixXd Phi_t, Qd_t, Phi_p, Qd_p, Phi_s, Qd_s;
    ASSERT_TRUE(van_loan_taylor(F, Q, 1.0, Phi_t, Qd_t));
    ASSERT_TRUE(taylor_discretize_sparse(F, Q, 1.0, Phi_s, Qd_s));
    pade_van_loan(F, Q, 1.0, Phi_p, Qd_p);
    for (const auto& [Phi, Qd] : {std::pair{Phi_t, Qd_t}, std::pair{Phi_s, Qd_s}}) {
      EXPECT_TRUE(lincov_mc::testing::CompareMatrices(
          Phi, Phi_p, 1e-13, lincov_mc::testing::MatrixCompareType::kNormRelative));
      EXPECT_TRUE(lincov_mc::testing::CompareMatrices(
          Qd, Qd_p, 1e-13, lincov_mc::testing::MatrixCompareType::kNormRelative));
    }
  }
  MatrixXd Phi, Qd;
  EXPECT_FALSE(van_loan_taylor(50.0 * F_dense, Q_dense, 1.0, Phi, Qd));
  EXPECT_FALSE(taylor_discretize_sparse(50.0 * F_dense, Q_dense, 1.0, Phi, Qd));
}

/// A block-structured (F, Q_c) of size n: states i with i % 5 < 3 form `coupled` interleaved
/// groups (i % 3 of them), the rest are independent scalar Markov states; seeded entries.
void structured_model(int n, int coupled, MatrixXd& F, MatrixXd& Q) {
  lincov_mc::testing::TestRng rng(12345);
  F = MatrixXd::Zero(n, n);
  MatrixXd L = MatrixXd::Zero(n, n);
  auto group = [coupled](int i) { return i % 5 < 3 ? i % coupled : -1 - i; };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i == j || group(i) == group(j)) {
        F(i, j) = rng.uniform(-0.05, 0.05);
        L(i, j) = rng.uniform(-0.1, 0.1);
      }
    }
    F(i, i) -= 0.02;
  }
  Q = L * L.transpose();
}

TEST(LinCovTest, DecoupledVanLoanMatchesMonolithic) {
  MatrixXd F, Q;
  structured_model(30, 3, F, Q);
  MatrixXd Phi_full, Qd_full, Phi_dec, Qd_dec;
  van_loan(F, Q, 2.0, Phi_full, Qd_full);
  const int groups = van_loan_decoupled(F, Q, 2.0, Phi_dec, Qd_dec);
  EXPECT_EQ(groups, 3 + 12);  // 18 states in 3 groups, 12 scalar states
  EXPECT_TRUE(lincov_mc::testing::CompareMatrices(
      Phi_dec, Phi_full, 1e-12, lincov_mc::testing::MatrixCompareType::kNormRelative));
  EXPECT_TRUE(lincov_mc::testing::CompareMatrices(
      Qd_dec, Qd_full, 1e-12, lincov_mc::testing::MatrixCompareType::kNormRelative));
  // And through the engine: same statistics with and without decoupling.
  const toy::LinearToySystem system;
  LinCovOptions monolithic;
  monolithic.exploit_structure = false;
  EXPECT_LT(key_time_change(run_lincov(system), run_lincov(system, monolithic)), 1e-12);
}

/// The shape of Example A's coupled group (docs/lincov.md "Cost"), 18 states: a position-velocity
/// pair r, v (0–5; gravity gradient G ~ 1e-6; v also driven by constant parameters c, 15–17, whose
/// own rows are zero) and an attitude loop θ, ω (6–11; ζ = 0.707, ω_n = 0.5 rad/s) driven one way
/// by r (a gravity-gradient-like torque ~1e-4) and by first-order Markov biases b (12–14,
/// τ = 1 h). Nothing flows back out of the attitude loop, so the rows of r, v, b and c of the
/// series stop after a few terms while those of θ, ω go on. Q_c on v, ω and b, of comparable
/// size so that every block of Q_d is seen by a test relative to the largest entry.
void one_way_coupled_model(MatrixXd& F, MatrixXd& Q) {
  lincov_mc::testing::TestRng rng(2006);
  F = MatrixXd::Zero(18, 18);
  Q = MatrixXd::Zero(18, 18);
  for (int i = 0; i < 3; ++i) {
    F(i, 3 + i) = 1.0;                  // ṙ = v
    F(6 + i, 9 + i) = 1.0;              // θ̇ = ω
    F(9 + i, 6 + i) = -0.25;            // ω_n²
    F(9 + i, 9 + i) = -0.707;           // 2ζω_n
    F(9 + i, 12 + i) = 0.5;             // bias into the loop
    F(12 + i, 12 + i) = -1.0 / 3600.0;  // Markov bias
    for (int j = 0; j < 3; ++j) {
      F(3 + i, j) += rng.uniform(-1.3e-6, 1.3e-6);  // gravity gradient
      F(9 + i, j) = rng.uniform(-2e-4, 2e-4);       // torque from position
      F(3 + i, 15 + j) = rng.uniform(-1e-3, 1e-3);  // constant parameters into v
    }
    Q(3 + i, 3 + i) = 1.6e-9;
    Q(9 + i, 9 + i) = 4e-10;
    Q(12 + i, 12 + i) = 2.0 * 1e-7 / 3600.0;
  }
}

/// discretize_structured() against the monolithic van_loan(), and propagate_structured() against
/// the dense Φ C Φᵀ + Q_d with a random symmetric C, to `tol` of the largest entry; C stays
/// exactly symmetric.
void expect_structured_step_matches_dense(const MatrixXd& F, const MatrixXd& Q, double dt,
                                          double tol, StructuredStep& step) {
  MatrixXd Phi, Qd;
  van_loan(F, Q, dt, Phi, Qd);
  discretize_structured(F, Q, dt, step);
  EXPECT_EQ(step.pade_groups, 0);
  const auto rel = lincov_mc::testing::MatrixCompareType::kNormRelative;
  EXPECT_TRUE(lincov_mc::testing::CompareMatrices(step.dense_Phi(), Phi, tol, rel));
  EXPECT_TRUE(lincov_mc::testing::CompareMatrices(step.dense_Q_d(), Qd, tol, rel));
  const long n = F.rows();
  lincov_mc::testing::TestRng rng(99);
  MatrixXd L(n, n);
  for (long i = 0; i < n; ++i) {
    for (long j = 0; j < n; ++j) L(i, j) = rng.uniform(-1.0, 1.0);
  }
  const MatrixXd C0 = L * L.transpose();
  MatrixXd C = C0;
  propagate_structured(step, C);
  const MatrixXd dense = (Phi * C0) * Phi.transpose() + Qd;
  EXPECT_TRUE(lincov_mc::testing::CompareMatrices(C, dense, tol, rel));
  EXPECT_TRUE(C == C.transpose());
}

// The structured step at the paper's augmented size (126 states: 76 in 3 coupled groups, 50
// independent Markov states): discretize_structured() equals the monolithic van_loan() and
// propagate_structured() equals the dense Φ C Φᵀ + Q_d, to 1e-12 of the largest entry (round-off
// of sums of ~100 terms, far below; a dropped term of either series or a wrong closed form moves
// entries by > 1e-4 of it), and keeps C exactly symmetric.
TEST(LinCovTest, StructuredStepMatchesDenseVanLoanAndPropagation) {
  MatrixXd F, Q;
  structured_model(126, 3, F, Q);
  StructuredStep step;
  expect_structured_step_matches_dense(F, Q, 1.5, 1e-12, step);
  EXPECT_EQ(step.groups, 3 + 50);
  EXPECT_EQ(step.coupled.size(), 76u);
}

// The budget's step (docs/budget.md "Cost") at the paper's augmented size. add_step_noise() of
// three noise PSDs that split Q gives each the bits step_noise() gives it (the same operations,
// stacked), and their sum is the step's own Q_d to 1e-12 of its largest entry (round-off of
// sums of ~100 terms; a lost term or a wrong row of the replay moves entries by > 1e-4).
// propagate_factor() on a factor U of C (C = UᵀU) gives the dense Φ C Φᵀ to 1e-12 likewise.
TEST(LinCovTest, BudgetStepNoiseAndFactorStepEqualTheStep) {
  MatrixXd F, Q;
  structured_model(126, 3, F, Q);
  StructuredStep step;
  discretize_structured(F, Q, 1.5, step, /*keep_plans=*/true);
  const long n = F.rows();
  std::vector<MatrixXd> parts(3, MatrixXd::Zero(n, n));
  for (long j = 0; j < n; ++j) {
    for (long i = 0; i < n; ++i)
      parts[static_cast<std::size_t>(std::max(i, j) % 3)](i, j) = Q(i, j);
  }
  std::vector<MatrixXd> C(3, MatrixXd::Zero(n, n));
  core::add_step_noise(step, {&parts[0], &parts[1], &parts[2]}, {&C[0], &C[1], &C[2]});
  const auto rel = lincov_mc::testing::MatrixCompareType::kNormRelative;
  for (std::size_t g = 0; g < 3; ++g) {
    EXPECT_TRUE(C[g] == core::step_noise(step, parts[g])) << g;
  }
  EXPECT_TRUE(lincov_mc::testing::CompareMatrices(MatrixXd(C[0] + C[1] + C[2]), step.dense_Q_d(),
                                                  1e-12, rel));

  lincov_mc::testing::TestRng rng(7);
  MatrixXd U(9, n);
  for (long i = 0; i < U.rows(); ++i) {
    for (long j = 0; j < n; ++j) U(i, j) = rng.uniform(-1.0, 1.0);
  }
  const MatrixXd Phi = step.dense_Phi();
  const MatrixXd dense = (Phi * (U.transpose() * U)) * Phi.transpose();
  core::propagate_factor(step, U);
  EXPECT_TRUE(lincov_mc::testing::CompareMatrices(MatrixXd(U.transpose() * U), dense, 1e-12, rel));
}

// add_step_noise() replays a noise that reaches only part of a group (one-way couplings: the
// velocity noise reaches r, v, θ, ω; the rate noise θ, ω; the bias noise b, θ, ω) on those rows
// alone, and a noise on every state stacked with the others: each C_g gets exactly the bits of
// step_noise()'s replay over the whole group (the terms left out multiply exact zeros), on top of
// what C_g held. A reach that missed a coupled state would lose its terms (≥ 1e-6 of the entry).
TEST(LinCovTest, BudgetStepNoiseOnPartOfAGroupKeepsTheBits) {
  MatrixXd F, Q;
  one_way_coupled_model(F, Q);
  const long n = F.rows();
  for (const double dt : {1.0, 4.0}) {
    SCOPED_TRACE("dt " + std::to_string(dt));
    StructuredStep step;
    discretize_structured(F, Q, dt, step, /*keep_plans=*/true);
    ASSERT_EQ(step.plans.size(), 1u);
    std::vector<MatrixXd> parts(4, MatrixXd::Zero(n, n));
    for (int i = 0; i < 3; ++i) {
      parts[0](3 + i, 3 + i) = Q(3 + i, 3 + i);
      parts[1](9 + i, 9 + i) = Q(9 + i, 9 + i);
      parts[2](12 + i, 12 + i) = Q(12 + i, 12 + i);
    }
    parts[3] = 1e-12 * MatrixXd::Identity(n, n);
    std::vector<MatrixXd> C(4, MatrixXd::Constant(n, n, 0.25));
    core::add_step_noise(step, {&parts[0], &parts[1], &parts[2], &parts[3]},
                         {&C[0], &C[1], &C[2], &C[3]});
    for (std::size_t g = 0; g < 4; ++g) {
      const MatrixXd expected = MatrixXd::Constant(n, n, 0.25) + core::step_noise(step, parts[g]);
      EXPECT_TRUE(C[g] == expected) << g;
    }
  }
}

// The sparse series on one-way couplings (one_way_coupled_model()), where rows stop at different
// terms and rows of Φ are short ranges of columns: taylor_discretize_sparse() against Eigen's
// Padé exponential, every block (r v, θ ω, b c and their cross blocks) relative to its own
// largest entry, to 1e-12 (Padé and the sums round at ~1e-15 of an entry's block; the series
// stops at 1e-17 of the largest entry, and the blocks of Q_d are within 1e3 of each other), Q_d
// exactly symmetric. At
// Δt = 1 s (‖FΔt‖₁ ≈ 1.7, as Example A) and 4 s (more terms). Then the same group with 12
// uncoupled Markov states interleaved, through discretize_structured() and
// propagate_structured() against the dense path.
TEST(LinCovTest, SparseSeriesOnOneWayCouplingsMatchesPade) {
  MatrixXd F, Q;
  one_way_coupled_model(F, Q);
  const std::vector<std::pair<int, int>> blocks = {{0, 6}, {6, 6}, {12, 6}};
  for (const double dt : {1.0, 4.0}) {
    MatrixXd Phi, Qd, Phi_p, Qd_p;
    ASSERT_TRUE(taylor_discretize_sparse(F, Q, dt, Phi, Qd));
    EXPECT_TRUE(Qd == Qd.transpose());  // a dropped row is dropped from both sides
    pade_van_loan(F, Q, dt, Phi_p, Qd_p);
    for (const auto& [i0, ni] : blocks) {
      for (const auto& [j0, nj] : blocks) {
        SCOPED_TRACE("dt " + std::to_string(dt) + ", block at " + std::to_string(i0) + ", " +
                     std::to_string(j0));
        const auto rel = lincov_mc::testing::MatrixCompareType::kNormRelative;
        if (Phi_p.block(i0, j0, ni, nj).cwiseAbs().maxCoeff() > 0.0) {
          EXPECT_TRUE(lincov_mc::testing::CompareMatrices(Phi.block(i0, j0, ni, nj),
                                                          Phi_p.block(i0, j0, ni, nj), 1e-12, rel));
        } else {
          EXPECT_TRUE(Phi.block(i0, j0, ni, nj).isZero(0.0));  // nothing flows back
        }
        EXPECT_TRUE(lincov_mc::testing::CompareMatrices(Qd.block(i0, j0, ni, nj),
                                                        Qd_p.block(i0, j0, ni, nj), 1e-12, rel));
      }
    }
  }
  // Interleaved with 12 scalar Markov states: i % 5 = 1 or 3.
  const int n = 30;
  std::vector<int> coupled, single;
  for (int i = 0; i < n; ++i) (i % 5 == 1 || i % 5 == 3 ? single : coupled).push_back(i);
  ASSERT_EQ(coupled.size(), 18u);
  MatrixXd F_all = MatrixXd::Zero(n, n), Q_all = MatrixXd::Zero(n, n);
  F_all(coupled, coupled) = F;
  Q_all(coupled, coupled) = Q;
  for (std::size_t k = 0; k < single.size(); ++k) {
    F_all(single[k], single[k]) = -1.0 / (60.0 * static_cast<double>(k + 1));
    Q_all(single[k], single[k]) = 1e-6 / static_cast<double>(k + 1);
  }
  StructuredStep step;
  expect_structured_step_matches_dense(F_all, Q_all, 1.0, 1e-12, step);
  EXPECT_EQ(step.groups, 1 + 12);
  EXPECT_EQ(step.coupled, coupled);
}

// Not a check: the cost of one step's exponential at the paper's augmented size (N = 126:
// Van Loan on 252×252) monolithic vs decoupled, with 76 states in 3 coupled groups and 50
// independent Markov states (median of 5).
TEST(LinCovTest, TimingVanLoanAtPaperSize) {
  MatrixXd F, Q, Phi, Qd;
  structured_model(126, 3, F, Q);
  auto median_ms = [&](bool decoupled) {
    std::vector<double> t;
    for (int i = 0; i < 5; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      if (decoupled) {
        van_loan_decoupled(F, Q, 1.0, Phi, Qd);
      } else {
        van_loan(F, Q, 1.0, Phi, Qd);
      }
      t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(t.begin(), t.end());
    return 1e3 * t[2];
  };
  const double full = median_ms(false);
  const double dec = median_ms(true);
  std::printf("[ measured ] Van Loan N = 126: monolithic %.2f ms, decoupled %.2f ms\n", full, dec);
}

// Not a check: the time run_lincov takes on the toy (median of 9 runs), for the report.
TEST(LinCovTest, TimingOnToy) {
  const toy::LinearToySystem system;
  std::vector<double> times;
  for (int i = 0; i < 9; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const LinCovResults r = run_lincov(system);
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    EXPECT_GT(r.timing_s, 0.0);
  }
  std::sort(times.begin(), times.end());
  std::printf(
      "[ measured ] run_lincov on the toy (240 steps, 120 updates, 1 burn): median %.3f ms"
      " (min %.3f, max %.3f)\n",
      1e3 * times[4], 1e3 * times.front(), 1e3 * times.back());
}

}  // namespace
}  // namespace lincov_mc::lincov
