// LinCov's error budget (LinCovOptions::budget, docs/budget.md): the sources' shares close on the
// run's covariance, each share is the LinCov of the system with that source alone, and a budget
// that loses a source is seen not to close.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "../support/forwarding_system.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/systems/rendezvous_system.hpp"

namespace lincov_mc::systems {
namespace {

using Eigen::MatrixXd;

std::unique_ptr<core::ClosedLoopSystem> make(const char* file,
                                             std::optional<core::FilterMode> filter = {}) {
  const core::Scenario s =
      systems::load_scenario(std::filesystem::path(LINCOV_MC_SOURCE_DIR) / "scenarios" / file);
  return find_system(s.info.system_name)->make(s, filter, 1.0);
}

/// max |A − B|_ij / √(b_i b_j), b_i = max(B_ii, 1e-12 · max_k B_kk): relative to each entry's
/// own scale, except for variances below 1e-12 of the largest (those are round-off of it).
double relative_gap(const MatrixXd& A, const MatrixXd& B) {
  EXPECT_EQ(A.rows(), B.rows());
  EXPECT_EQ(A.cols(), B.cols());
  if (B.size() == 0) return 0.0;
  const Eigen::VectorXd b = B.diagonal().cwiseMax(1e-12 * B.diagonal().maxCoeff());
  double worst = 0.0;
  for (Eigen::Index j = 0; j < B.cols(); ++j) {
    for (Eigen::Index i = 0; i < B.rows(); ++i) {
      const double d = std::abs(A(i, j) - B(i, j));
      if (d == 0.0) continue;
      const double scale = std::sqrt(b(i) * b(j));
      worst = std::max(worst, scale > 0.0 ? d / scale : std::numeric_limits<double>::infinity());
    }
  }
  return worst;
}

/// max |A_ii − B_ii| / b_i, b_i = max(B_ii, 1e-8 · max_k B_kk): the gap in each reported
/// variance, relative to it — except for a σ below 1e-4 of the largest of its matrix (e.g. the
/// relative velocity just after the velocity-nulling burn, zero to round-off: −1.5e-16 m²/s²).
double variance_gap(const MatrixXd& A, const MatrixXd& B) {
  if (B.size() == 0) return 0.0;
  const Eigen::VectorXd b = B.diagonal().cwiseMax(1e-8 * B.diagonal().maxCoeff());
  return ((A.diagonal() - B.diagonal()).cwiseAbs().array() / b.array()).maxCoeff();
}

/// The largest relative gap between the sum of the shares and the run in a variance, over every
/// key-time statistic (state and report), every grid point and every maneuver's Δv.
double worst_closure(const lincov::LinCovResults& r) {
  double worst = 0.0;
  for (std::size_t k = 0; k < r.key_times.size(); ++k) {
    const core::CovarianceSet& total = r.key_times[k].stats;
    using Member = MatrixXd core::CovarianceSet::*;
    for (Member m : {&core::CovarianceSet::D_true, &core::CovarianceSet::D_nav,
                     &core::CovarianceSet::P_true, &core::CovarianceSet::report_D_true,
                     &core::CovarianceSet::report_D_nav, &core::CovarianceSet::report_P_true}) {
      MatrixXd acc = MatrixXd::Zero((total.*m).rows(), (total.*m).cols());
      for (const lincov::SourceShare& s : r.budget) acc += s.key_times[k].stats.*m;
      worst = std::max(worst, variance_gap(acc, total.*m));
    }
  }
  for (std::size_t k = 0; k < r.grid.size(); ++k) {
    MatrixXd acc = MatrixXd::Zero(r.grid[k].report_P_true.rows(), r.grid[k].report_P_true.cols());
    MatrixXd acc_d = acc;
    for (const lincov::SourceShare& s : r.budget) {
      acc += s.grid[k].report_P_true;
      acc_d += s.grid[k].report_D_true;
    }
    worst = std::max(worst, variance_gap(acc, r.grid[k].report_P_true));
    worst = std::max(worst, variance_gap(acc_d, r.grid[k].report_D_true));
  }
  for (std::size_t k = 0; k < r.maneuvers.size(); ++k) {
    MatrixXd com = MatrixXd::Zero(3, 3);
    MatrixXd app = MatrixXd::Zero(3, 3);
    for (const lincov::SourceShare& s : r.budget) {
      com += s.maneuvers[k].dv_commanded_cov;
      app += s.maneuvers[k].dv_applied_cov;
    }
    worst = std::max(worst, variance_gap(com, r.maneuvers[k].dv_commanded_cov));
    worst = std::max(worst, variance_gap(app, r.maneuvers[k].dv_applied_cov));
  }
  return worst;
}

lincov::LinCovResults budget_of(const core::ClosedLoopSystem& system) {
  lincov::LinCovOptions o;
  o.budget = true;
  return lincov::run_lincov(system, o);
}

// Bounds. The shares are the run's own linear maps applied to parts of its inputs (the same Φ,
// the same Q_d series replayed, the same gains), so what is left is round-off, at the level the
// engine's own round-off has in each system (docs/budget.md "Closure"):
// - translational, carried covariance: 1e-9 (measured 5.2e-12);
// - translational, report quantities and Δv: 1e-6 (measured 2.2e-7; the relative position is a
//   difference of inertial states 1e3 times larger, so 1e-14 of those is 1e-8 of it);
// - 6-DOF (Example A, B): 1e-4. The engine's round-off itself is that large there: the same run
//   with the structured and the dense algebra (the same mathematics in another order) differs by
//   1.3e-5 in a D_true variance and 1.0e-4 in a P_true variance at Example A's end; the budget's
//   closure, 5.3e-6 on the carried covariance (5.3e-5 over the report quantities, grid and Δv),
//   lies below it.
constexpr double kClosure = 1e-9;
constexpr double kClosureReport = 1e-6;
constexpr double kClosure6Dof = 1e-4;

TEST(Budget, ClosesOnTheTranslationalSystem) {
  const auto system = make("translational.toml");
  const lincov::LinCovResults r = budget_of(*system);
  ASSERT_EQ(r.budget.size(), system->error_sources().size());
  ASSERT_EQ(r.budget_closure.size(), r.key_times.size());
  for (double c : r.budget_closure) EXPECT_LE(c, kClosure);
  EXPECT_LE(worst_closure(r), kClosureReport);
  // The budget leaves the run's own statistics as they are.
  EXPECT_TRUE(core::results_identical(r, lincov::run_lincov(*system)));
}

TEST(Budget, ClosesOnTheDensePath) {
  // LinCovOptions::exploit_structure = false: the factors stepped by the dense Φ, the noisy
  // shares by their own Van Loan exponentials; the same bound as the structured path.
  const auto system = make("translational.toml");
  lincov::LinCovOptions o;
  o.budget = true;
  o.exploit_structure = false;
  const lincov::LinCovResults r = lincov::run_lincov(*system, o);
  for (double c : r.budget_closure) EXPECT_LE(c, kClosure);
  EXPECT_LE(worst_closure(r), kClosureReport);
}

TEST(Budget, EachShareIsTheLinCovOfItsSourceAlone) {
  // The share of source g is the run's closed loop with only g's inputs: LinCov of
  // only_source(g), whose flight software (P̂, gains) is the full system's.
  const auto system = make("translational.toml");
  const lincov::LinCovResults r = budget_of(*system);
  for (std::size_t g = 0; g < r.budget.size(); ++g) {
    const auto alone = system->only_source(static_cast<int>(g));
    const lincov::LinCovResults a = lincov::run_lincov(*alone);
    double worst = 0.0;
    for (std::size_t k = 0; k < a.key_times.size(); ++k) {
      const core::CovarianceSet& x = r.budget[g].key_times[k].stats;
      const core::CovarianceSet& y = a.key_times[k].stats;
      // Relative to the full run's scale: a source's share may be exactly zero in places.
      const core::CovarianceSet& t = r.key_times[k].stats;
      for (const auto& [u, v, w] : {std::tuple{&x.D_true, &y.D_true, &t.D_true},
                                    std::tuple{&x.P_true, &y.P_true, &t.P_true},
                                    std::tuple{&x.D_nav, &y.D_nav, &t.D_nav}}) {
        worst = std::max(worst, relative_gap(MatrixXd(*u - *v + *w), *w));
      }
      EXPECT_EQ(y.P_hat, t.P_hat) << r.budget[g].name << ": the flight's P̂ differs";
    }
    EXPECT_LE(worst, kClosureReport) << r.budget[g].name;
  }
}

/// A system that forwards everything to `base` but returns source 0's system for source
/// `lost`: a budget that counts one source twice and loses another.
class LosingSystem final : public ::lincov_mc::test::ForwardingSystem {
 public:
  LosingSystem(const core::ClosedLoopSystem& base, int lost)
      : ForwardingSystem(base), lost_(lost) {}
  std::unique_ptr<core::ClosedLoopSystem> only_source(int g) const override {
    return base().only_source(g == lost_ ? 0 : g);
  }

 private:
  int lost_;
};

TEST(Budget, ALostSourceIsSeen) {
  // Broken on purpose: every source but one, and one twice. The closure measure must see it.
  const auto system = make("translational.toml");
  const auto sources = system->error_sources();
  for (const char* lost : {"angle_noise", "thruster_bias", "initial_knowledge"}) {
    const auto it = std::find(sources.begin(), sources.end(), lost);
    ASSERT_NE(it, sources.end()) << lost;
    const LosingSystem losing(*system, static_cast<int>(it - sources.begin()));
    const lincov::LinCovResults r = budget_of(losing);
    EXPECT_GT(*std::max_element(r.budget_closure.begin(), r.budget_closure.end()), 1e-3) << lost;
    EXPECT_GT(worst_closure(r), 1e-3) << lost;
  }
}

TEST(Budget, RendezvousNoiseShortcutsEqualTheJacobians) {
  // continuous_noise() and measurement_noise() are computed once; they must be the Jacobians'
  // S_w, S_η and R_ν to the bit along the flight (here every 100 s of Example A's reference).
  const auto system = make("example_a.toml");
  core::ClosedLoopState s = system->reference_initial_state();
  for (int k = 0; k < 8; ++k) {
    const core::ContinuousJacobians J =
        system->continuous_jacobians(s, core::JacobianSource::kHandWritten);
    const core::ContinuousNoise w = system->continuous_noise(s);
    EXPECT_EQ(w.S_w, J.S_w) << s.t_s;
    EXPECT_EQ(w.S_eta, J.S_eta) << s.t_s;
    for (int sensor = 0; sensor < 2; ++sensor) {
      EXPECT_EQ(system->measurement_noise(s, sensor),
                system->measurement_jacobians(s, sensor, core::JacobianSource::kHandWritten).R_nu);
    }
    for (int i = 0; i < 50; ++i) system->propagate(s, s.t_s + 2.0, nullptr);
  }
}

/// Every share of a budget stepped on one thread and on two (LinCovOptions::budget_threads).
void threads_give_the_same_bits(const core::ClosedLoopSystem& system) {
  lincov::LinCovOptions one;
  one.budget = true;
  one.budget_threads = 1;
  lincov::LinCovOptions two = one;
  two.budget_threads = 2;
  const lincov::LinCovResults a = lincov::run_lincov(system, one);
  const lincov::LinCovResults b = lincov::run_lincov(system, two);
  EXPECT_TRUE(core::results_identical(a, b));
  ASSERT_EQ(a.budget.size(), b.budget.size());
  for (std::size_t g = 0; g < a.budget.size(); ++g) {
    EXPECT_TRUE(core::results_identical(a.budget[g], b.budget[g])) << a.budget[g].name;
  }
  EXPECT_EQ(a.budget_closure, b.budget_closure);
}

// Example B's short run: several dense shares, so the helper thread steps some of them (on the
// translational system this check did not see the break below: the helper has nothing to do
// there). Checked to fail when the helper's shares are scaled by 1 + 4e-16 after their step.
TEST(Budget, OneThreadAndTwoGiveTheSameBits) {
  threads_give_the_same_bits(*make("example_b_short.toml"));
}

TEST(Budget, ClosesOnExampleA) {
  const auto system = make("example_a.toml");
  const lincov::LinCovResults r = budget_of(*system);
  ASSERT_EQ(r.budget.size(), system->error_sources().size());
  for (double c : r.budget_closure) EXPECT_LE(c, kClosure6Dof);
  EXPECT_LE(worst_closure(r), kClosure6Dof);
}

TEST(Budget, ClosesOnExampleB) {
  const auto system = make("example_b_short.toml");
  const lincov::LinCovResults r = budget_of(*system);
  for (double c : r.budget_closure) EXPECT_LE(c, kClosure6Dof);
  EXPECT_LE(worst_closure(r), kClosure6Dof);
}

void share_is_source_alone(const std::unique_ptr<core::ClosedLoopSystem>& system) {
  const lincov::LinCovResults r = budget_of(*system);
  const auto sources = system->error_sources();
  // Each way a share is carried (docs/budget.md "Cost"): a factor that grows with measurement
  // noise and is compressed (optical_camera_noise), a factor that takes burn noise
  // (thruster_noise), a dense share with noise on coupled states (gyro_bias) and one that stays
  // on uncoupled states (aerodynamics).
  for (const char* name : {"optical_camera_noise", "thruster_noise", "gyro_bias", "aerodynamics"}) {
    const auto g =
        static_cast<std::size_t>(std::find(sources.begin(), sources.end(), name) - sources.begin());
    ASSERT_LT(g, sources.size()) << name;
    const lincov::LinCovResults a = lincov::run_lincov(*system->only_source(static_cast<int>(g)));
    // only_source() takes the parent's reference; a system built with that source alone flies
    // its own: the same LinCov, to the bit.
    RendezvousOptions alone = dynamic_cast<const RendezvousSystem&>(*system).options();
    alone.only_source = static_cast<int>(g);
    EXPECT_TRUE(core::results_identical(lincov::run_lincov(RendezvousSystem(alone)), a)) << name;
    for (std::size_t k = 0; k < a.key_times.size(); ++k) {
      const core::CovarianceSet& t = r.key_times[k].stats;
      const MatrixXd d = r.budget[g].key_times[k].stats.P_true - a.key_times[k].stats.P_true;
      EXPECT_LE(relative_gap(MatrixXd(d + t.P_true), t.P_true), kClosure6Dof) << name << " " << k;
    }
  }
}

TEST(Budget, ExampleAShareIsItsSourceAlone) {
  // Two sources of the 6-DOF system against the LinCov of the system with that source alone,
  // for each filter (the linearized filter's source systems take the parent's reference).
  for (const core::FilterMode filter : {core::FilterMode::kEkf, core::FilterMode::kReference}) {
    SCOPED_TRACE(filter == core::FilterMode::kEkf ? "ekf" : "reference");
    share_is_source_alone(make("example_a.toml", filter));
  }
}

}  // namespace
}  // namespace lincov_mc::systems
