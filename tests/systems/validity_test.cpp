// LinCov's second-order validity index (lincov/validity.hpp, docs/validity.md): the systems'
// Hessians against finite differences of their hand-written Jacobians, the Gaussian variance
// formula against sampling, and the index's exact proportionality to the error scale.

#include "lincov_mc/lincov/validity.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "../support/forwarding_system.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/lincov/lincov_output.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/systems/rendezvous_scenario.hpp"
#include "lincov_mc/systems/rendezvous_system.hpp"
#include "lincov_mc/systems/translational_scenario.hpp"
#include "lincov_mc/systems/translational_system.hpp"

namespace lincov_mc::systems {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

core::Scenario scenario(const char* file) {
  return systems::load_scenario(std::filesystem::path(LINCOV_MC_SOURCE_DIR) / "scenarios" / file);
}

RendezvousOptions example_a(core::FilterMode filter) {
  RendezvousOptions o = rendezvous_options_from_scenario(scenario("example_a.toml"));
  o.filter = filter;
  return o;
}

/// The argument σ at t = 0 from the scenario's initial covariances (δe = δe₀, δx̂ = M δx₀ + δe₀).
core::ArgumentSigmas initial_sigmas(const core::ClosedLoopSystem& sys) {
  const MatrixXd D0 = sys.initial_dispersion_covariance();
  const MatrixXd P0 = sys.initial_knowledge_covariance();
  const MatrixXd M =
      sys.nav_map_jacobian(sys.reference_initial_state(), core::JacobianSource::kHandWritten);
  core::ArgumentSigmas s;
  s.dx = D0.diagonal().cwiseSqrt();
  s.de = P0.diagonal().cwiseSqrt();
  s.dx_hat = (M * D0 * M.transpose() + P0).diagonal().cwiseSqrt();
  return s;
}

/// Hessians by central differences of a hand-written error-coordinate Jacobian `jac` (rows:
/// output error components, columns: all input error components) over the columns `cols`, step
/// `factor`·σ_j, symmetrized. For an attitude input or output the difference of Jacobians at
/// x̄ ⊕ ±h e_j differs from ∂²g by a term antisymmetric in the two columns (docs/validity.md),
/// which the symmetrization removes.
template <typename Jac>
std::vector<MatrixXd> fd_of_hand_jacobian(Jac&& jac, const core::StateLayout& in, const VectorXd& x,
                                          const VectorXd& sigma, const std::vector<int>& cols,
                                          double factor) {
  const auto na = static_cast<long>(cols.size());
  std::vector<MatrixXd> H;
  for (long a = 0; a < na; ++a) {
    const int j = cols[static_cast<std::size_t>(a)];
    VectorXd d = VectorXd::Zero(in.error_size());
    d(j) = factor * sigma(j);
    const VectorXd xp = in.plus(x, d);
    const VectorXd xm = in.plus(x, VectorXd(-d));
    const double h = in.minus(xp, x)(j) - in.minus(xm, x)(j);
    const MatrixXd dJ = (jac(xp) - jac(xm)) / h;
    if (H.empty()) H.assign(static_cast<std::size_t>(dJ.rows()), MatrixXd::Zero(na, na));
    for (long i = 0; i < dJ.rows(); ++i) {
      for (long b = 0; b < na; ++b) {
        H[static_cast<std::size_t>(i)](b, a) = dJ(i, cols[static_cast<std::size_t>(b)]);
      }
    }
  }
  for (MatrixXd& m : H) m = (0.5 * (m + m.transpose())).eval();
  return H;
}

/// Every entry of S H S within `rel` of the largest, S = diag(σ) on the active columns: each
/// entry weighted by what it contributes to ½ δᵀHδ under the covariance (so a 1/ρ² position
/// entry counts as much as an attitude one ten million times larger in value).
/// With `allow_zero`, a component whose Hessians are both zero is skipped (a rate linear in
/// every argument, as a Markov parameter's), and at least one must be nonzero.
void expect_hessians_close(const std::vector<MatrixXd>& ad, const std::vector<MatrixXd>& fd,
                           const VectorXd& sigma, const std::vector<int>& active, double rel,
                           const std::string& what, bool allow_zero = false) {
  ASSERT_EQ(ad.size(), fd.size()) << what;
  VectorXd s(static_cast<long>(active.size()));
  for (std::size_t a = 0; a < active.size(); ++a) s(static_cast<long>(a)) = sigma(active[a]);
  int nonzero = 0;
  for (std::size_t i = 0; i < ad.size(); ++i) {
    const MatrixXd w_ad = s.asDiagonal() * ad[i] * s.asDiagonal();
    const MatrixXd w_fd = s.asDiagonal() * fd[i] * s.asDiagonal();
    const double scale = w_ad.cwiseAbs().maxCoeff();
    if (allow_zero && scale == 0.0 && w_fd.cwiseAbs().maxCoeff() == 0.0) continue;
    ++nonzero;
    ASSERT_GT(scale, 0.0) << what << " component " << i << " has a zero Hessian";
    const double err = (w_ad - w_fd).cwiseAbs().maxCoeff();
    EXPECT_LE(err, rel * scale) << what << " component " << i << ": max |H - H_fd| " << err
                                << " against max |H| " << scale;
  }
  EXPECT_GT(nonzero, 0) << what;
}

// The tolerance: the witness differences the hand-written Jacobian with steps of 3 % of σ, so its
// truncation error is (h/L)²/6 relative for a model varying on the length L: at t = 0 below
// (0.03·100 m / 2.4 km)² ≈ 2e-6 for the camera, (0.03·0.04 rad)² for attitude; the autodiff side
// is ~1e-8 (hessian.hpp). 1e-4 of the largest weighted entry passes both and fails a Hessian off
// by 0.1 % (checked once: every Hessian ×1.001 fails every component).
constexpr double kHessianRel = 1e-4;
constexpr double kFdFactor = 0.03;

TEST(Validity, RendezvousMeasurementHessiansMatchDifferencesOfTheHandWrittenJacobians) {
  for (core::FilterMode filter : {core::FilterMode::kEkf, core::FilterMode::kReference}) {
    const RendezvousSystem sys(example_a(filter));
    const core::ClosedLoopState s = sys.reference_initial_state();
    const core::ArgumentSigmas sig = initial_sigmas(sys);
    const flight::RendezvousNavParams& p = sys.options().nav;
    const bool lkf = filter == core::FilterMode::kReference;
    for (int sensor :
         {RendezvousSystem::kSensorStarCamera, RendezvousSystem::kSensorOpticalCamera}) {
      const auto terms = sys.measurement_second_order(s, sensor, sig);
      ASSERT_TRUE(terms.has_value());
      ASSERT_FALSE(terms->active.empty());
      const std::string what =
          std::string(lkf ? "truth" : "nav") + " sensor " + std::to_string(sensor);
      std::vector<MatrixXd> fd;
      if (lkf) {
        EXPECT_EQ(terms->argument, core::SecondOrderArgument::kTruthDispersion);
        const auto jac = [&](const VectorXd& x) {
          return sensor == RendezvousSystem::kSensorStarCamera
                     ? sys.truth().star_camera_jacobian(x)
                     : sys.truth().optical_camera_jacobian(x, 0);
        };
        fd = fd_of_hand_jacobian(jac, sys.truth_layout(), s.x, sig.dx, terms->active, kFdFactor);
      } else {
        EXPECT_EQ(terms->argument, core::SecondOrderArgument::kEkfUpdate);
        const auto jac = [&](const VectorXd& xh) {
          return sensor == RendezvousSystem::kSensorStarCamera
                     ? flight::star_camera_jacobian(xh, p)
                     : flight::optical_jacobian(xh, Eigen::Vector3d::Zero(), p);
        };
        fd = fd_of_hand_jacobian(jac, sys.nav_layout(), s.x_hat, sig.de.cwiseMax(sig.dx_hat),
                                 terms->active, kFdFactor);
      }
      expect_hessians_close(terms->hessians, fd,
                            lkf ? sig.dx : VectorXd(sig.de.cwiseMax(sig.dx_hat)), terms->active,
                            kHessianRel, what);
    }
  }
}

// The truth's closed-loop error rate (propagation steps): its Hessians against differences of
// the hand-written F_x of continuous_jacobians() (x̂ held, as the system's F_x holds it).
TEST(Validity, RendezvousPropagationHessiansMatchDifferencesOfTheHandWrittenJacobians) {
  const RendezvousSystem sys(example_a(core::FilterMode::kEkf));
  const core::ClosedLoopState s = sys.reference_initial_state();
  const core::ArgumentSigmas sig = initial_sigmas(sys);
  const auto terms = sys.propagation_second_order(s, sig);
  ASSERT_TRUE(terms.has_value());
  EXPECT_EQ(terms->argument, core::SecondOrderArgument::kTruthDispersion);
  ASSERT_FALSE(terms->active.empty());
  ASSERT_EQ(static_cast<int>(terms->hessians.size()), sys.truth_layout().error_size());
  const auto jac = [&](const VectorXd& x) {
    core::ClosedLoopState r = s;
    r.x = x;
    return sys.continuous_jacobians(r, core::JacobianSource::kHandWritten).F_x;
  };
  const std::vector<MatrixXd> fd =
      fd_of_hand_jacobian(jac, sys.truth_layout(), s.x, sig.dx, terms->active, kFdFactor);
  expect_hessians_close(terms->hessians, fd, sig.dx, terms->active, kHessianRel, "truth rate",
                        true);
}

TEST(Validity, TranslationalHessiansMatchDifferencesOfTheHandWrittenJacobians) {
  for (core::FilterMode filter : {core::FilterMode::kEkf, core::FilterMode::kReference}) {
    TranslationalOptions o =
        translational_options_from_scenario(scenario("translational_coast.toml"));
    o.filter = filter;
    const TranslationalSystem sys(o);
    const core::ClosedLoopState s = sys.reference_initial_state();
    const core::ArgumentSigmas sig = initial_sigmas(sys);
    const Eigen::Matrix3d T_cam = sys.camera_frame(s.t_s);
    const auto terms = sys.measurement_second_order(s, 0, sig);
    ASSERT_TRUE(terms.has_value());
    std::vector<MatrixXd> fd;
    if (filter == core::FilterMode::kReference) {
      const auto jac = [&](const VectorXd& x) {
        return truth::translational_measurement_jacobian(x, T_cam, sys.truth_params());
      };
      fd = fd_of_hand_jacobian(jac, sys.truth_layout(), s.x, sig.dx, terms->active, kFdFactor);
    } else {
      const auto jac = [&](const VectorXd& xh) {
        return flight::nav_measurement_jacobian(xh, T_cam);
      };
      fd = fd_of_hand_jacobian(jac, sys.nav_layout(), s.x_hat, sig.de.cwiseMax(sig.dx_hat),
                               terms->active, kFdFactor);
    }
    expect_hessians_close(
        terms->hessians, fd,
        filter == core::FilterMode::kReference ? sig.dx : VectorXd(sig.de.cwiseMax(sig.dx_hat)),
        terms->active, kHessianRel, "translational measurement");
  }
}

// var(½ δᵀHδ) = ½ tr((HC)²) and E = ½ tr(HC) for δ ~ N(0, C) (Isserlis), against 200000 seeded
// samples of a 5-state quadratic form. The sample variance of q has relative standard error
// √((κ − 1)/N) with κ ≤ 15 the kurtosis of a quadratic form in Gaussians (χ²₁ is the worst),
// 0.0084 at N = 200000; the bound 0.04 is 4.8 of those, and a formula off by a factor (tr(HC)²,
// or ¼ for ½) fails it by far.
TEST(Validity, GaussianVarianceFormulaMatchesSampling) {
  const int n = 5;
  std::mt19937_64 gen(20261220);
  const auto uniform = [&]() { return (static_cast<double>(gen() >> 11) + 0.5) * 0x1.0p-53; };
  const auto normal = [&]() {
    return std::sqrt(-2.0 * std::log(uniform())) * std::cos(2.0 * M_PI * uniform());
  };
  MatrixXd A(n, n);
  MatrixXd B(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      A(i, j) = normal();
      B(i, j) = normal();
    }
  }
  const MatrixXd C = A * A.transpose() + 0.1 * MatrixXd::Identity(n, n);
  core::SecondOrderTerms terms;
  terms.argument = core::SecondOrderArgument::kTruthDispersion;
  for (int j = 0; j < n; ++j) terms.active.push_back(j);
  terms.hessians = {0.5 * (B + B.transpose())};
  const double sigma = 0.7;
  const lincov::ValidityEvent e =
      lincov::validity_of(terms, MatrixXd::Constant(1, 1, sigma * sigma), C, MatrixXd::Zero(0, n),
                          MatrixXd::Zero(0, n));
  const MatrixXd L = C.llt().matrixL();
  const long N = 200000;
  double sum = 0.0;
  double sum2 = 0.0;
  for (long k = 0; k < N; ++k) {
    VectorXd z(n);
    for (int i = 0; i < n; ++i) z(i) = normal();
    const VectorXd d = L * z;
    const double q = 0.5 * d.dot(terms.hessians[0] * d);
    sum += q;
    sum2 += q * q;
  }
  const double mean = sum / N;
  const double sd = std::sqrt((sum2 - N * mean * mean) / (N - 1));
  EXPECT_NEAR(e.index(0) * sigma / sd, 1.0, 0.04);
  // The mean's standard error is sd/√N; 5 of them.
  EXPECT_NEAR(e.bias(0) * sigma, mean, 5.0 * sd / std::sqrt(static_cast<double>(N)));
}

/// The validity events of a LinCov run of `sys`.
std::vector<lincov::ValidityEvent> validity_run(const core::ClosedLoopSystem& sys) {
  lincov::LinCovOptions o;
  o.validity = true;
  return lincov::run_lincov(sys, o).validity;
}

/// Every event's index at K = 0.1 is 0.1 of its index at K = 1 (C ∝ K², σ ∝ K, the reference
/// unchanged): to 1e-4, the difference steps (∝ K) changing the central differences' truncation
/// error only.
void expect_index_scales(const std::vector<lincov::ValidityEvent>& k1,
                         const std::vector<lincov::ValidityEvent>& k01, const std::string& what) {
  ASSERT_EQ(k1.size(), k01.size()) << what;
  ASSERT_FALSE(k1.empty()) << what;
  int measured = 0;
  for (std::size_t i = 0; i < k1.size(); ++i) {
    ASSERT_EQ(k1[i].name, k01[i].name);
    ASSERT_EQ(k1[i].t_s, k01[i].t_s);
    if (k1[i].max_index < 1e-12) continue;
    ++measured;
    EXPECT_NEAR(k01[i].max_index / k1[i].max_index, 0.1, 1e-5)
        << what << ": " << k1[i].name << " at " << k1[i].t_s << " s";
  }
  EXPECT_GT(measured, 0) << what;
}

TEST(Validity, IndexScalesWithTheErrorScaleOnTheCoast) {
  const TranslationalOptions o =
      translational_options_from_scenario(scenario("translational_coast.toml"));
  expect_index_scales(validity_run(TranslationalSystem(o)),
                      validity_run(TranslationalSystem(scale_errors(o, 0.1))), "coast");
}

TEST(Validity, IndexScalesWithTheErrorScaleOnShortExampleA) {
  for (core::FilterMode filter : {core::FilterMode::kEkf, core::FilterMode::kReference}) {
    RendezvousOptions o = example_a(filter);
    o.duration_s = 250.0;
    RendezvousManeuverOptions transfer = o.maneuvers.front();
    transfer.t_s = 240.0;
    transfer.t_arrival_s = 240.0 + 1200.0;
    o.maneuvers = {transfer};
    const std::vector<lincov::ValidityEvent> k1 = validity_run(RendezvousSystem(o));
    expect_index_scales(k1, validity_run(RendezvousSystem(scale_errors(o, 0.1))),
                        filter == core::FilterMode::kEkf ? "example A, ekf" : "example A, lkf");
    bool maneuver = false;
    for (const auto& e : k1) maneuver |= e.kind == lincov::ValidityEvent::Kind::kManeuver;
    EXPECT_TRUE(maneuver);
  }
}

TEST(Validity, OutputsCarryTheIndex) {
  const TranslationalOptions o =
      translational_options_from_scenario(scenario("translational_coast.toml"));
  const TranslationalSystem sys(o);
  lincov::LinCovOptions opt;
  const lincov::LinCovResults off = lincov::run_lincov(sys, opt);
  EXPECT_FALSE(lincov::lincov_json(off).contains("validity"));
  EXPECT_EQ(lincov::lincov_history_csv(off).find("validity."), std::string::npos);
  opt.validity = true;
  const lincov::LinCovResults on = lincov::run_lincov(sys, opt);
  const nlohmann::json j = lincov::lincov_json(on);
  ASSERT_TRUE(j.contains("validity"));
  EXPECT_EQ(j["validity"]["threshold"].get<double>(), lincov::kValidityThreshold);
  ASSERT_EQ(j["validity"]["events"].size(), on.validity.size());
  EXPECT_EQ(j["validity"]["events"][0]["max_index"].get<double>(), on.validity[0].max_index);
  const std::string csv = lincov::lincov_history_csv(on);
  EXPECT_NE(csv.find("validity." + on.validity[0].name + "_max"), std::string::npos);
  // The statistics are the same with and without the index.
  ASSERT_EQ(on.key_times.size(), off.key_times.size());
  for (std::size_t k = 0; k < on.key_times.size(); ++k) {
    EXPECT_EQ(on.key_times[k].stats.P_true, off.key_times[k].stats.P_true);
  }
}

/// The translational system with synthetic second-order terms: at every update of every sensor,
/// var[q_i] = c·R_ν,ii exactly (one active truth state j, H_i = √(2c R_ii) / C_jj, so
/// ½ tr((H_i C_jj)²) = c R_ii); no maneuver terms.
class NoiseLikeTerms final : public ::lincov_mc::test::ForwardingSystem {
 public:
  NoiseLikeTerms(const core::ClosedLoopSystem& base, double c) : ForwardingSystem(base), c_(c) {}
  std::optional<core::SecondOrderTerms> measurement_second_order(
      const core::ClosedLoopState& ref, int sensor,
      const core::ArgumentSigmas& sigma) const override {
    const MatrixXd R = base().measurement_noise(ref, sensor);
    int j = 0;
    while (j < sigma.dx.size() && !(sigma.dx(j) > 0.0)) ++j;
    core::SecondOrderTerms t;
    t.argument = core::SecondOrderArgument::kTruthDispersion;
    t.active = {j};
    const double var = sigma.dx(j) * sigma.dx(j);
    for (Eigen::Index i = 0; i < R.rows(); ++i) {
      t.hessians.push_back(MatrixXd::Constant(1, 1, std::sqrt(2.0 * c_ * R(i, i)) / var));
    }
    return t;
  }

 private:
  double c_;
};

/// max |a − b|_ii / b_ii over the diagonal (b_ii > 0).
double diagonal_gap(const MatrixXd& a, const MatrixXd& b) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < b.rows(); ++i) {
    if (b(i, i) > 0.0) worst = std::max(worst, std::abs(a(i, i) - b(i, i)) / b(i, i));
  }
  return worst;
}

// LinCovResults::second_order carries each event's var[q] through the run's closed loop as a
// noise of that variance. With terms whose variance is c·R_ν at every update, it must equal c
// times the budget's measurement-noise shares (the sources whose R_ν is nonzero), which the
// budget tests check against closure and the Monte Carlo. Bound 1e-9 relative: the two are the
// same linear maps in another order of summation (round-off ~1e-14 over 200 updates). Fails if
// ΔC missed a propagation step, an update's 𝓐, a re-map of the coordinates or the scaling.
TEST(Validity, SecondOrderCovarianceIsTheNoiseItStandsFor) {
  const TranslationalOptions o =
      translational_options_from_scenario(scenario("translational_coast.toml"));
  const TranslationalSystem inner(o);
  const double c = 0.37;
  const NoiseLikeTerms sys(inner, c);
  lincov::LinCovOptions opt;
  opt.validity = true;
  opt.budget = true;
  const lincov::LinCovResults r = lincov::run_lincov(sys, opt);
  ASSERT_FALSE(r.second_order.key_times.empty());
  ASSERT_EQ(r.second_order.key_times.size(), r.key_times.size());
  ASSERT_EQ(r.second_order.maneuvers.size(), r.maneuvers.size());
  const core::ClosedLoopState s0 = sys.reference_initial_state();
  std::vector<std::size_t> noise_sources;
  for (std::size_t g = 0; g < r.budget.size(); ++g) {
    if (!sys.only_source(static_cast<int>(g))->measurement_noise(s0, 0).isZero(0.0)) {
      noise_sources.push_back(g);
    }
  }
  ASSERT_FALSE(noise_sources.empty());
  for (std::size_t k = 0; k < r.key_times.size(); ++k) {
    MatrixXd P =
        MatrixXd::Zero(r.key_times[k].stats.P_true.rows(), r.key_times[k].stats.P_true.cols());
    MatrixXd D =
        MatrixXd::Zero(r.key_times[k].stats.D_true.rows(), r.key_times[k].stats.D_true.cols());
    for (std::size_t g : noise_sources) {
      P += c * r.budget[g].key_times[k].stats.P_true;
      D += c * r.budget[g].key_times[k].stats.D_true;
    }
    const core::CovarianceSet& d = r.second_order.key_times[k].stats;
    EXPECT_LE(diagonal_gap(d.P_true, P), 1e-9) << r.key_times[k].name;
    EXPECT_LE(diagonal_gap(d.D_true, D), 1e-9) << r.key_times[k].name;
  }
  bool measured = false;
  for (std::size_t m = 0; m < r.maneuvers.size(); ++m) {
    MatrixXd A =
        MatrixXd::Zero(r.maneuvers[m].dv_applied_cov.rows(), r.maneuvers[m].dv_applied_cov.cols());
    for (std::size_t g : noise_sources) A += c * r.budget[g].maneuvers[m].dv_applied_cov;
    EXPECT_LE(diagonal_gap(r.second_order.maneuvers[m].dv_applied_cov, A), 1e-9)
        << r.maneuvers[m].name;
    measured |= A.diagonal().maxCoeff() > 0.0;
  }
  EXPECT_TRUE(measured);
}

// Without second-order terms the second-order covariance is exactly zero, and the predicted ratio
// of every row exactly 1.
TEST(Validity, SecondOrderCovarianceIsZeroWithoutTerms) {
  const TranslationalOptions o =
      translational_options_from_scenario(scenario("translational_coast.toml"));
  const TranslationalSystem inner(o);
  const ::lincov_mc::test::ForwardingSystem sys(inner);  // forwards no second-order terms
  lincov::LinCovOptions opt;
  opt.validity = true;
  const lincov::LinCovResults r = lincov::run_lincov(sys, opt);
  EXPECT_TRUE(r.validity.empty());
  ASSERT_EQ(r.second_order.key_times.size(), r.key_times.size());
  for (const auto& k : r.second_order.key_times) {
    EXPECT_TRUE(k.stats.D_true.isZero(0.0)) << k.name;
    EXPECT_TRUE(k.stats.P_true.isZero(0.0)) << k.name;
    EXPECT_TRUE(k.stats.D_nav.isZero(0.0)) << k.name;
  }
  const nlohmann::json j = lincov::lincov_json(r);
  EXPECT_FALSE(j.contains("validity"));  // no events: nothing to report
}

// The second-order variances scale as K⁴ (var[q] ∝ C² ∝ K⁴, carried by the reference's linear
// maps), so ΔC/C and predicted ratio² − 1 as K²: at K = 0.1, 0.01 of K = 1 to 1e-4 (the
// difference steps, ∝ K, change the central differences' truncation error only).
TEST(Validity, PredictedVarianceExcessScalesAsTheErrorScaleSquared) {
  const TranslationalOptions o =
      translational_options_from_scenario(scenario("translational_coast.toml"));
  lincov::LinCovOptions opt;
  opt.validity = true;
  const lincov::LinCovResults k1 = lincov::run_lincov(TranslationalSystem(o), opt);
  const lincov::LinCovResults k01 =
      lincov::run_lincov(TranslationalSystem(scale_errors(o, 0.1)), opt);
  ASSERT_EQ(k1.second_order.key_times.size(), k01.second_order.key_times.size());
  int measured = 0;
  for (std::size_t k = 0; k < k1.key_times.size(); ++k) {
    const MatrixXd& c1 = k1.key_times[k].stats.report_P_true;
    const MatrixXd& d1 = k1.second_order.key_times[k].stats.report_P_true;
    const MatrixXd& c01 = k01.key_times[k].stats.report_P_true;
    const MatrixXd& d01 = k01.second_order.key_times[k].stats.report_P_true;
    for (Eigen::Index i = 0; i < c1.rows(); ++i) {
      if (!(c1(i, i) > 0.0) || !(d1(i, i) > 1e-12 * c1(i, i))) continue;
      ++measured;
      EXPECT_NEAR((d01(i, i) / c01(i, i)) / (d1(i, i) / c1(i, i)), 0.01, 1e-6)
          << k1.key_times[k].name << " component " << i;
    }
  }
  EXPECT_GT(measured, 0);
}

}  // namespace
}  // namespace lincov_mc::systems
