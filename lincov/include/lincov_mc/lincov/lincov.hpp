#pragma once

/// @file
/// The LinCov engine (docs/lincov.md; paper Sec. II.C–E, Eqs. 29–42).
///
/// run_lincov() flies the system's reference trajectory once with core::fly() (every error and
/// noise zero, the same event loop the Monte Carlo uses) and carries the augmented covariance
/// alongside it on the FlightObserver hooks:
///
/// - C_A(0) = [[D₀, D₀M_xᵀ], [M_x D₀, M_x D₀ M_xᵀ + P₀]] (docs/architecture.md, "Keeping
///   the two engines one system");
/// - each propagation step: Eq. 36 discretised exactly for the step (Φ = e^{𝓕Δt} and
///   Q_d = ∫Φ Q_c Φᵀ; core/discretization.hpp: by groups of coupled states and sparse Taylor
///   series, or one Van Loan exponential), 𝓕 and the noise PSD evaluated at the step start (or the
///   average of start and end);
/// - each measurement: Eq. 37 with the flight software's own gain K̂ along the reference;
/// - each maneuver: Eq. 38, and the commanded and applied Δv covariances just before it;
/// - at key times and grid times: D_true, D_nav, P_true (Eqs. 39–42), the reference P̂, and the
///   same mapped to the report quantities.
///
/// The engine is carried by default in navigation-error coordinates Y = [δx; δe] with
/// δe = δx̂ − M_x δx (a congruence Y = T X, T = [[I, 0], [−M_x, I]], of the paper's
/// X = [δx; δx̂]), so P_true is read off a diagonal block instead of being the small difference
/// of large numbers (docs/numerics.md "Cancellation"). docs/lincov.md has every equation as
/// implemented.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "lincov_mc/core/closed_loop_driver.hpp"
#include "lincov_mc/core/closed_loop_system.hpp"
#include "lincov_mc/core/discretization.hpp"
#include "lincov_mc/core/engine_results.hpp"
#include "lincov_mc/core/state_layout.hpp"
#include "lincov_mc/lincov/validity.hpp"

namespace lincov_mc::lincov {

/// Where the continuous-time Jacobians of a propagation step are evaluated.
enum class StepEvaluation {
  kStart,     ///< at the reference state at the step start (first order in the step length)
  kMidpoint,  ///< average of the start and end Jacobians (second order in the step length)
};

/// Which augmented state the engine carries (both give the same statistics up to round-off).
enum class AugmentedCoordinates {
  /// Y = [δx; δe], δe = δx̂ − M_x δx (default: no cancellation in P_true).
  kNavigationError,
  /// X = [δx; δx̂], the paper's Eq. 29 (P_true by Eq. 42, with cancellation).
  kNavigationDispersion,
};

/// What LinCovOptions::step_observer is handed at every propagation step, before it.
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  /// The step's 𝓕 and Q_c (carried coordinates), its length [s] and the carried covariance.
  virtual void on_step(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q_c, double dt_s,
                       const Eigen::MatrixXd& C) = 0;
};

/// Options of run_lincov().
struct LinCovOptions {
  /// Hand-written Jacobians (default) or Ceres autodiff of the same models.
  core::JacobianSource jacobian_source = core::JacobianSource::kHandWritten;
  /// Record report-quantity covariances at every EventTimeline::output_grid_s point.
  bool keep_grid = true;
  /// Record the full augmented covariance at every key time (LinCovResults::augmented).
  bool keep_augmented = false;
  /// Midpoint by default: on Example A it is as fast at 2-s steps as the start evaluation at
  /// 1 s (the end's Jacobians are the next step's start's) and ten times closer to the
  /// step-converged result (docs/lincov.md "Step length and evaluation").
  StepEvaluation step_evaluation = StepEvaluation::kMidpoint;
  /// kMidpoint: reuse a step's end Jacobians for the next step's start when the reference state
  /// is exactly the same (no event changed it in between); exact for any system whose
  /// continuous_jacobians() is a function of the ClosedLoopState. false: both ends of every step
  /// are evaluated.
  bool reuse_end_jacobians = true;
  AugmentedCoordinates coordinates = AugmentedCoordinates::kNavigationError;
  /// Health check (smallest eigenvalue ≥ −psd_tolerance · largest) every this many propagation
  /// steps, and after every measurement update, maneuver and at every key time. 0: events only.
  int health_check_every_steps = 20;
  /// Relative tolerance of the positive semi-definiteness check. a tighter 1e-12 is too strict; C_A
  /// is legitimately near-singular (true and navigation states strongly correlated) and the
  /// symmetric eigen-solver's own error is ~n·ε·largest, so 1e-9 leaves room for n ≈ 250 states
  /// and long runs while still catching a real loss of definiteness.
  double psd_tolerance = 1e-9;
  /// Reuse Φ and Q_d of the previous steps when the step's assembled 𝓕 and noise PSD are equal
  /// (entry by entry) to the previous step's and the step length is one seen since (exact test,
  /// O(N²) per step against the O(N³) exponential it saves).
  bool cache_time_invariant = true;
  /// Use the structure of the augmented system (exact to round-off; docs/lincov.md "Cost"):
  /// each step discretised by discretize_structured() (groups of coupled states by sparse Taylor
  /// series, uncoupled parameters in closed form) and propagated block by block
  /// (propagate_structured()); measurement updates as identity plus a rank-n_z term. false: the
  /// dense reference path — one Van Loan exponential of the whole 2N×2N matrix (van_loan()),
  /// dense Φ C Φᵀ and dense 𝓐 C 𝓐ᵀ.
  bool exploit_structure = true;
  /// Sees every propagation step (diagnostics, bench/discretization_bench.cpp); not owned: it
  /// must outlive the run (and the resumes of a checkpoint, which keep these options). nullptr:
  /// none.
  StepObserver* step_observer = nullptr;
  /// The second-order validity index at every measurement update and maneuver the system gives
  /// second-order terms for (validity.hpp, docs/validity.md): LinCovResults::validity.
  bool validity = false;
  /// With `validity`: the propagation steps' index at the first step and then at the first step
  /// at least this long after the last one [s] (0: every step). Each costs a Hessian of the
  /// truth's rate over its whole state (docs/validity.md "Cost").
  double validity_step_every_s = 60.0;
  /// The error budget (docs/budget.md): each of the system's error sources
  /// (ClosedLoopSystem::error_sources()) carried alone through this run's linear closed loop —
  /// the same Φ, gains, maneuver and measurement matrices, with only that source's inputs
  /// (from ClosedLoopSystem::only_source()) — in LinCovResults::budget. The shares sum to the
  /// run's covariance (LinCovResults::budget_closure). run_lincov() only (not the checkpoints).
  bool budget = false;
  /// With `budget` and exploit_structure: the threads that step the dense shares (Φ C Φᵀ and
  /// their replayed Q_d) — the caller's and, with 2, one helper, each taking every other share.
  /// Each share sees the same operations whichever thread steps it: the results are the same
  /// bits for 1 and 2.
  int budget_threads = 2;
  /// Without `budget`, `validity` or a step_observer, on a machine of two cores or more: the
  /// operations on the carried covariance (each step's Q_d series and Φ C Φᵀ + Q_d, the updates,
  /// the burns, the outputs) on a thread of their own, in flight order, while the calling thread
  /// flies the reference, assembles the next steps' models and sums their Φ series ahead of
  /// them. The same operations on the same inputs: the results are the same bits as with false
  /// (docs/lincov.md "How it runs"). For run_lincov(), the checkpoints and their resumes alike.
  bool covariance_thread = true;
  /// Also sees every hook of the reference flight, on the calling thread and before LinCov's
  /// own (the reference states; a study's ranges); not owned: it must outlive the run (and the
  /// resumes of a checkpoint, which keep these options). nullptr: none.
  core::FlightObserver* flight_observer = nullptr;
};

/// One error source's share of a run (LinCovOptions::budget): the statistics its inputs alone
/// give through the run's closed loop, in the layout of the run's own (P̂ is the run's).
struct SourceShare : core::EngineResults {
  std::string name;  ///< ClosedLoopSystem::error_sources() entry
};

/// Full augmented covariance at one key time.
struct AugmentedSnapshot {
  std::string name;  ///< key-time name
  double t_s = 0.0;  ///< [s]
  /// C_A of Eq. 36 in the paper's coordinates X = [δx; δx̂] (layout augmented_layout).
  Eigen::MatrixXd C_A;
  /// The covariance the engine carries: equal to C_A for kNavigationDispersion, the covariance of
  /// Y = [δx; δe] for kNavigationError (layout carried_layout).
  Eigen::MatrixXd carried;
};

/// What run_lincov() returns: the common EngineResults (engine == "lincov"; zero means; P̂ is
/// the flight computer's covariance along the reference) and LinCov's extras. Derives from
/// core::EngineResults so it can be passed wherever one is expected.
struct LinCovResults : core::EngineResults {
  std::string system_name;
  core::JacobianSource jacobian_source = core::JacobianSource::kHandWritten;
  AugmentedCoordinates coordinates = AugmentedCoordinates::kNavigationError;
  StepEvaluation step_evaluation = StepEvaluation::kMidpoint;
  double timing_s = 0.0;  ///< wall-clock time of run_lincov() [s]
  long steps = 0;         ///< propagation steps taken
  long exponentials = 0;  ///< Van Loan exponentials computed (steps − cache hits)
  core::StateLayout truth_layout;
  core::StateLayout nav_layout;
  core::StateLayout report_layout;
  std::vector<std::string> dv_labels;
  /// "truth." + truth blocks, "nav." + navigation blocks: the layout of AugmentedSnapshot::C_A.
  core::StateLayout augmented_layout;
  /// The layout of AugmentedSnapshot::carried ("nav_error." blocks in kNavigationError).
  core::StateLayout carried_layout;
  std::vector<AugmentedSnapshot> augmented;  ///< one per key time if keep_augmented
  /// With LinCovOptions::validity: the index at each event, in flight order, from C just
  /// before the event.
  std::vector<ValidityEvent> validity;
  /// With LinCovOptions::validity: the covariance the left-out second-order terms add when each
  /// is taken as an independent noise of variance var[q_i] (ValidityEvent::variance) where it
  /// occurs, carried through this run's own linear closed loop (Φ, 𝓐 and K̂, 𝓓; docs/validity.md
  /// "Predicted σ ratio"): its key times, Δv and grid, in the layout of the run's own (P̂ is the
  /// run's). √(1 + ΔC_ii / C_ii) is the σ ratio the second-order terms predict for each row.
  core::EngineResults second_order;
  /// With LinCovOptions::budget: one share per error source, in error_sources() order.
  std::vector<SourceShare> budget;
  /// With LinCovOptions::budget, per key time: max over i, j of |Σ_g C_g − C|_ij / √(C_ii C_jj)
  /// of the carried covariance (0 where C_ii C_jj = 0 and both are 0) — how well the shares close.
  std::vector<double> budget_closure;
  long budget_exponentials = 0;  ///< exponentials the shares took beyond the run's
};

/// Runs LinCov on `system` (see the file comment).
/// @throws std::invalid_argument if a Jacobian the system returns has the wrong size (the message
///   names the Jacobian, its size and the expected one).
/// @throws std::runtime_error if the augmented covariance becomes non-finite or loses positive
///   semi-definiteness beyond LinCovOptions::psd_tolerance (the message names the time, the
///   event and the blocks where it happened).
LinCovResults run_lincov(const core::ClosedLoopSystem& system, const LinCovOptions& options = {});

/// A LinCov run stopped at a branch time t_b (run_lincov_until()): the reference state at t_b
/// (after the steps to it, before its events and grid point), the carried covariance and the
/// engine's state (M_T, the discretisation cache, the step count), the results up to t_b, the
/// options and the timeline flown. resume_lincov() continues it on any system whose layouts are
/// the same and whose timeline agrees before t_b — the same run, or another plan option, so the
/// flight the options share is flown once (docs/planning.md). Copies are cheap (shared, const).
class LinCovCheckpoint {
 public:
  struct State;  ///< lincov.cpp
  explicit LinCovCheckpoint(std::shared_ptr<const State> state) : state_(std::move(state)) {}
  double t_s() const;                    ///< the branch time t_b [s]
  const LinCovResults& results() const;  ///< the results up to t_b (key times, grid, Δv before it)
  const State& state() const { return *state_; }

 private:
  std::shared_ptr<const State> state_;
};

/// run_lincov() up to `t_branch_s` (core::fly_until()): every event and grid point before it,
/// and the steps to it.
/// @throws std::invalid_argument if t_branch_s is not a stop of the system's timeline
///   (core::is_stop()); otherwise as run_lincov().
LinCovCheckpoint run_lincov_until(const core::ClosedLoopSystem& system, double t_branch_s,
                                  const LinCovOptions& options = {});

/// Continues `checkpoint` on `system` from t_b to the end of `system`'s timeline, with the
/// checkpoint's options (core::resume_fly(): the events and grid points at t_b first). The
/// results are the whole run's: those up to t_b, then `system`'s; timing_s includes the time to
/// t_b. On the system the checkpoint was made on, the results equal run_lincov()'s exactly; on
/// another, they are that system's run_lincov() whenever its flight before t_b is the
/// checkpoint's (same reference, Jacobians and covariance: what the caller knows, e.g. plan
/// options that differ only in a maneuver at or after t_b).
/// @throws std::invalid_argument if `system`'s truth, navigation or report layout or Δv labels
///   differ from the checkpoint's, or its timeline does not agree with the checkpoint's before
///   t_b or has no stop at t_b (core::branch_mismatch()); the message names what differs.
LinCovResults resume_lincov(const LinCovCheckpoint& checkpoint,
                            const core::ClosedLoopSystem& system);

/// resume_lincov() up to `t_branch_s` (core::resume_fly() with an end): the checkpoint of
/// `system`'s run there, for a branch of a branch (plan options that share more of their flight
/// with each other than with the rest).
/// @throws std::invalid_argument as resume_lincov(), and if t_branch_s is before the
///   checkpoint's time or not a stop of `system`'s timeline.
LinCovCheckpoint resume_lincov_until(const LinCovCheckpoint& checkpoint,
                                     const core::ClosedLoopSystem& system, double t_branch_s);

/// "hand_written" or "autodiff".
std::string to_string(core::JacobianSource source);
/// "navigation_error" or "navigation_dispersion".
std::string to_string(AugmentedCoordinates coordinates);
/// "start" or "midpoint".
std::string to_string(StepEvaluation evaluation);

}  // namespace lincov_mc::lincov
