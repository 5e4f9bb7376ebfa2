#include "lincov_mc/lincov/lincov.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstddef>
#include <cstring>
#include <deque>
#include <exception>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "lincov_mc/core/closed_loop_driver.hpp"
#include "lincov_mc/core/kalman.hpp"
#include "lincov_mc/core/time_tolerance.hpp"

namespace lincov_mc::lincov {

namespace {

using core::discretize_structured;
using core::propagate_structured;
using core::StructuredStep;
using core::van_loan;
using Eigen::MatrixXd;
using Eigen::VectorXd;

/// Throws std::invalid_argument unless m is rows×cols.
void expect_size(const MatrixXd& m, long rows, long cols, const char* where, const char* what,
                 const char* shape) {
  if (m.rows() == rows && m.cols() == cols) return;
  std::ostringstream msg;
  msg << "LinCov: " << where << "." << what << " is " << m.rows() << "x" << m.cols()
      << ", expected " << rows << "x" << cols << " (" << shape << ")";
  throw std::invalid_argument(msg.str());
}

/// The continuous-time augmented system of one step in the carried coordinates:
/// Ẏ = F Y + noise of PSD Q_c.
struct StepModel {
  MatrixXd F;
  MatrixXd Q_c;
};

/// One cached discretisation: step length and its Φ, Q_d (dense, or structured when
/// LinCovOptions::exploit_structure).
struct CachedStep {
  double dt_s = 0.0;
  MatrixXd Phi;
  MatrixXd Q_d;
  StructuredStep structured;
};

constexpr std::size_t kMaxCachedSteps = 4;

/// What LinCovObserver carries from one hook to the next (a checkpoint's engine state,
/// LinCovObserver::save() and restore()): the covariance and its coordinates, the step models,
/// the discretisation cache, a maneuver's pending Δv.
struct ObserverState {
  MatrixXd C;
  MatrixXd M;
  MatrixXd M_T;
  Eigen::SparseMatrix<double> M_T_sparse;
  StepModel start_model;
  StepModel end_model;
  StepModel cache_model;
  std::vector<CachedStep> cache;
  CachedStep scratch;
  core::ManeuverResultStats pending;
  MatrixXd second_order;  ///< LinCovOptions::validity: ΔC of LinCovResults::second_order
  core::ManeuverResultStats second_order_pending;
  double next_step_validity_s = -std::numeric_limits<double>::infinity();
};

/// The step cache of one covariance (the run's, or an error source's of a budget).
struct StepCache {
  StepModel model;
  std::vector<CachedStep> steps;
  CachedStep scratch;
};

/// The inputs a source's noise PSD was assembled from when it has no S_η (it then does not depend
/// on F̂_ỹ): its S_w and the map it was taken in (LinCovObserver's count of M_T changes; −1:
/// not reusable — an S_η part, or an average).
struct NoiseOf {
  MatrixXd S_w;
  long map = -1;
};

/// One error source of a budget (LinCovOptions::budget): the system with only its truth inputs,
/// its share of the carried covariance, its noise PSD of the current step and its step cache.
/// The share is held as a factor, C = UᵀU with U the rows [offset, offset + rank) of the
/// observer's stacked factors, until the source's continuous noise first enters a step; from
/// then on as the dense C.
struct SourceTrack {
  std::unique_ptr<core::ClosedLoopSystem> system;
  MatrixXd C;  ///< the dense share (when not `factored`)
  /// When not empty: the dense C is zero outside these rows and columns, all of them states
  /// nothing couples (so far); LinCovObserver::step_on_singles().
  std::vector<int> singles;
  bool factored = false;
  long offset = 0;     ///< first row of its factor (when `factored`)
  long rank = 0;       ///< rows of its factor (when `factored`)
  MatrixXd Q_c;        ///< the step's noise PSD in the carried coordinates (start, or the average)
  bool noisy = false;  ///< Q_c is nonzero
  MatrixXd Q_c_end;    ///< kMidpoint: the noise PSD at the step's end
  bool noisy_end = false;
  /// What Q_c and Q_c_end were assembled from, when that alone decides them (NoiseOf).
  NoiseOf Q_c_of;
  NoiseOf Q_c_end_of;
  bool end_is_start = false;  ///< kMidpoint: the step's end noise is its start's (Q_c_end unused)
  StepCache cache;
  core::ManeuverResultStats pending;
};

/// One thread that runs the jobs pushed to it, one after another in the order pushed, while the
/// caller works on; drain() waits for them. The carried covariance's own thread
/// (LinCovOptions::covariance_thread: the jobs that read or write it — each step's Q_d series and
/// Φ C Φᵀ + Q_d, the updates, the burns, the outputs — while the caller flies the reference and
/// assembles the next steps ahead of them), and the budget's helper (LinCovOptions::
/// budget_threads: half of a step's dense shares). A job's operations and inputs are those it
/// would have on the caller's thread: the results are the same bits.
class JobThread {
 public:
  /// Thrown by push() once a job has failed: the caller stops (the lane: the flight); drain()
  /// then rethrows the job's exception.
  struct Stopped {};

  JobThread() : thread_([this] { loop(); }) {}
  ~JobThread() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }
  JobThread(const JobThread&) = delete;
  JobThread& operator=(const JobThread&) = delete;

  /// Queues `job`; waits while kCapacity jobs are queued (the lane's hold a step each).
  /// @throws Stopped if a job has failed.
  void push(std::function<void()> job) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return error_ || jobs_.size() < kCapacity; });
    if (error_) throw Stopped{};
    jobs_.push_back(std::move(job));
    if (jobs_.size() == 1) changed_.notify_all();  // the thread may be waiting for work
  }

  /// Waits until every job pushed has run; rethrows the first failed job's exception (the jobs
  /// after it are not run).
  void drain() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return error_ || (jobs_.empty() && !busy_); });
    if (error_) std::rethrow_exception(error_);
  }

 private:
  static constexpr std::size_t kCapacity = 32;

  void loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      changed_.wait(lock, [this] { return stop_ || (!jobs_.empty() && !error_); });
      if (stop_) return;
      const bool was_full = jobs_.size() == kCapacity;
      std::function<void()> job = std::move(jobs_.front());
      jobs_.pop_front();
      busy_ = true;
      if (was_full) changed_.notify_all();
      lock.unlock();
      std::exception_ptr error;
      try {
        job();
      } catch (...) {
        error = std::current_exception();
      }
      job = nullptr;  // its captures released off the lock
      lock.lock();
      busy_ = false;
      if (error) {
        error_ = error;
        jobs_.clear();
      }
      if (error || jobs_.empty()) changed_.notify_all();  // drain() or a blocked push()
    }
  }

  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::function<void()>> jobs_;
  std::exception_ptr error_;
  bool busy_ = false;
  bool stop_ = false;
  std::thread thread_;  // last: starts after the members it uses
};

/// F (r × m) with FᵀF = P for a symmetric positive semi-definite P, r its rank, on the rows of P
/// that hold a nonzero: √ of a diagonal P exactly; else, with s = √diag(P), the eigenvectors of
/// positive eigenvalue of the correlation K = P / (s sᵀ), scaled by √λ and by s (the eigenvalues
/// ≤ 0 are round-off of a PSD matrix: dropped). Through K, each entry of FᵀF is P's to
/// ~m·ε·√(P_ii P_jj), the scale the budget's closure is measured in, even when the variances of
/// P span many orders (inertial and relative states).
MatrixXd factor_of(const MatrixXd& P) {
  std::vector<int> support;
  for (Eigen::Index i = 0; i < P.rows(); ++i) {
    if (!P.col(i).isZero(0.0)) support.push_back(static_cast<int>(i));
  }
  const MatrixXd Ps = P(support, support);
  const auto m = static_cast<Eigen::Index>(support.size());
  const auto col = [&](Eigen::Index i) { return support[static_cast<std::size_t>(i)]; };
  MatrixXd F = MatrixXd::Zero(m, P.cols());
  Eigen::Index r = 0;
  if (Ps.isDiagonal(0.0)) {
    for (Eigen::Index i = 0; i < m; ++i) {
      if (Ps(i, i) > 0.0) F(r++, col(i)) = std::sqrt(Ps(i, i));
    }
  } else {
    const Eigen::VectorXd sd = Ps.diagonal().cwiseMax(0.0).cwiseSqrt();
    MatrixXd K = Ps;
    for (Eigen::Index j = 0; j < m; ++j) {
      for (Eigen::Index i = 0; i < m; ++i) {
        K(i, j) = sd(i) > 0.0 && sd(j) > 0.0 ? Ps(i, j) / (sd(i) * sd(j)) : 0.0;
      }
    }
    const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(K);
    for (Eigen::Index k = 0; k < m; ++k) {
      const double lambda = eig.eigenvalues()(k);
      if (!(lambda > 0.0)) continue;
      const double root = std::sqrt(lambda);
      for (Eigen::Index i = 0; i < m; ++i) F(r, col(i)) = root * eig.eigenvectors()(i, k) * sd(i);
      ++r;
    }
  }
  F.conservativeResize(r, Eigen::NoChange);
  return F;
}

/// C_A(0) in the carried coordinates from D₀, P₀ and ΔM = M_x − M_T (LinCovObserver::initialize).
MatrixXd initial_carried(const MatrixXd& D0, const MatrixXd& P0, const MatrixXd& dM) {
  const long n = D0.rows();
  const long nh = P0.rows();
  MatrixXd C(n + nh, n + nh);
  C.topLeftCorner(n, n) = D0;
  C.topRightCorner(n, nh) = D0 * dM.transpose();
  C.bottomLeftCorner(nh, n) = dM * D0;
  C.bottomRightCorner(nh, nh) = (dM * D0) * dM.transpose() + P0;
  core::symmetrize(C);
  return C;
}

class LinCovObserver final : public core::FlightObserver {
 public:
  LinCovObserver(const core::ClosedLoopSystem& system, const LinCovOptions& options,
                 LinCovResults& results)
      : system_(system),
        options_(options),
        results_(results),
        timeline_(system.timeline()),
        n_(system.truth_layout().error_size()),
        nh_(system.nav_layout().error_size()),
        nr_(system.report_layout().error_size()),
        error_coords_(options.coordinates == AugmentedCoordinates::kNavigationError) {}

  /// C_A(0) = [[D₀, D₀M_xᵀ], [M_x D₀, M_x D₀ M_xᵀ + P₀]] in X; in Y = [δx; δe] it is
  /// [[D₀, D₀ΔMᵀ], [ΔM D₀, ΔM D₀ ΔMᵀ + P₀]] with ΔM = M_x − M_T (zero in Y: block-diagonal,
  /// exactly, with no subtraction).
  void initialize(const core::ClosedLoopState& s0) {
    const MatrixXd D0 = system_.initial_dispersion_covariance();
    const MatrixXd P0 = system_.initial_knowledge_covariance();
    expect_size(D0, n_, n_, "initial_dispersion_covariance()", "D0", "n x n");
    expect_size(P0, nh_, nh_, "initial_knowledge_covariance()", "P0", "nav n x nav n");
    M_ = system_.nav_map_jacobian(s0, options_.jacobian_source);
    expect_size(M_, nh_, n_, "nav_map_jacobian()", "M_x", "nav n x n");
    M_T_ = error_coords_ ? M_ : MatrixXd::Zero(nh_, n_);
    M_T_sparse_ = M_T_.sparseView();
    const MatrixXd dM = M_ - M_T_;
    C_ = initial_carried(D0, P0, dM);
    check_health(s0.t_s, "initial covariance");
    if (options_.validity) {
      dC_ = MatrixXd::Zero(n_ + nh_, n_ + nh_);
      results_.second_order.engine = "lincov";
    }
    if (options_.budget) initialize_budget(dM);
  }

  /// One track per error source, from the source system's own D₀ and P₀ (the drawn ones), as the
  /// factor of C(0): with D₀ = AᵀA, P₀ = BᵀB, U = [[A, A ΔMᵀ], [0, B]] (UᵀU is
  /// initial_carried()).
  void initialize_budget(const MatrixXd& dM) {
    const std::vector<std::string> names = system_.error_sources();
    if (names.empty()) {
      throw std::invalid_argument("LinCov: system '" + system_.name() +
                                  "' has no error sources, so no budget");
    }
    for (std::size_t g = 0; g < names.size(); ++g) {
      SourceTrack t;
      t.system = system_.only_source(static_cast<int>(g));
      const MatrixXd D0 = t.system->initial_dispersion_covariance();
      const MatrixXd P0 = t.system->initial_knowledge_covariance();
      expect_size(D0, n_, n_, "only_source().initial_dispersion_covariance()", "D0", "n x n");
      expect_size(P0, nh_, nh_, "only_source().initial_knowledge_covariance()", "P0",
                  "nav n x nav n");
      const MatrixXd A = factor_of(D0);
      const MatrixXd B = factor_of(P0);
      MatrixXd U = MatrixXd::Zero(A.rows() + B.rows(), n_ + nh_);
      U.topLeftCorner(A.rows(), n_) = A;
      U.topRightCorner(A.rows(), nh_) = A * dM.transpose();
      U.bottomRightCorner(B.rows(), nh_) = B;
      compress(U);
      t.factored = true;
      t.offset = factors_.rows();
      t.rank = U.rows();
      MatrixXd grown(factors_.rows() + U.rows(), n_ + nh_);
      grown << factors_, U;
      factors_.swap(grown);
      tracks_.push_back(std::move(t));
      SourceShare share;
      share.engine = "lincov";
      share.name = names[g];
      results_.budget.push_back(std::move(share));
    }
  }

  /// From now on, the jobs on the carried covariance run on `lane` (fly_on_lane(): a plain run,
  /// lane_used()); nullptr: on the calling thread again. The lane must outlive the flight, and
  /// drain() before the results are read.
  void use_lane(JobThread* lane) { lane_ = lane; }

  /// The carried state, for a checkpoint (run_lincov_until()); after the lane's drain(). The
  /// cached steps' noise is completed, so that a resume with or without a lane can use them.
  ObserverState save() const {
    ObserverState o{
        C_,     M_,       M_T_,     M_T_sparse_, start_model_, end_model_,           cache_model_,
        cache_, scratch_, pending_, dC_,         dC_pending_,  next_step_validity_s_};
    for (CachedStep& c : o.cache) core::finish_noise(c.structured);
    core::finish_noise(o.scratch.structured);
    return o;
  }

  /// Continues from a checkpoint's carried state instead of initialize() (resume_lincov()).
  void restore(const ObserverState& o) {
    C_ = o.C;
    M_ = o.M;
    M_T_ = o.M_T;
    M_T_sparse_ = o.M_T_sparse;
    start_model_ = o.start_model;
    end_model_ = o.end_model;
    end_model_map_ = -1;
    cache_model_ = o.cache_model;
    cache_ = o.cache;
    scratch_ = o.scratch;
    pending_ = o.pending;
    dC_ = o.second_order;
    dC_pending_ = o.second_order_pending;
    next_step_validity_s_ = o.next_step_validity_s;
  }

  void before_step(const core::ClosedLoopState& s, double /*t_end_s*/) override {
    sync_map(s);
    // kMidpoint: the previous step's end is this step's start when no event changed the
    // reference in between; its Jacobians are reused (the M_T-dependent algebra is redone).
    const auto step_validity = [&](const MatrixXd& F_x) {
      if (!options_.validity || s.t_s < next_step_validity_s_ - core::kTimeTolerance_s) return;
      next_step_validity_s_ = s.t_s + options_.validity_step_every_s;
      if (auto v = propagation_validity(system_, s, F_x, C_, M_T_, M_)) {
        results_.validity.push_back(std::move(*v));
      }
    };
    const bool reuse = end_jacobians_valid_ && same_state(s, end_state_);
    if (reuse && end_model_map_ == map_changes_) {
      // The end model of the last step is this start's: the same Jacobians and M_T.
      std::swap(start_model_, end_model_);
      end_model_map_ = -1;
      if (!tracks_.empty()) start_F_hat_y_ = end_jacobians_.F_hat_y;
      step_validity(end_jacobians_.F_x);
    } else if (reuse) {
      assemble(end_jacobians_, start_model_);
      if (!tracks_.empty()) start_F_hat_y_ = end_jacobians_.F_hat_y;
      step_validity(end_jacobians_.F_x);
    } else {
      const core::ContinuousJacobians J = jacobians(s);
      assemble(J, start_model_);
      if (!tracks_.empty()) start_F_hat_y_ = J.F_hat_y;
      step_validity(J.F_x);
    }
    end_jacobians_valid_ = false;
    // The sources' noise at the start: the last step's end noise when its inputs are the same
    // (the state, F̂_ỹ and M_T), as for the run's Jacobians.
    if (reuse && noise_end_map_ == map_changes_) {
      for (SourceTrack& t : tracks_) {
        if (t.end_is_start) continue;  // Q_c is already the end's
        t.Q_c.swap(t.Q_c_end);
        std::swap(t.Q_c_of, t.Q_c_end_of);
        t.noisy = t.noisy_end;
      }
    } else {
      for (SourceTrack& t : tracks_) {
        const core::ContinuousNoise w = continuous_noise(t, s);
        if (assembled_from(t.Q_c_of, w)) continue;  // Q_c, noisy are those of the last step
        t.noisy = source_noise(w, start_F_hat_y_, t.Q_c, t.Q_c_of);
      }
    }
  }

  void after_step(const core::ClosedLoopState& s, double t_start_s) override {
    const double dt = s.t_s - t_start_s;
    if (options_.step_evaluation == StepEvaluation::kMidpoint) {
      // The step is propagated in the coordinates fixed at its start (M_T of the start), so the
      // end model is assembled with the same M_T; sync_map() re-maps at the next hook.
      end_jacobians_ = jacobians(s);
      end_state_ = s;
      end_jacobians_valid_ = options_.reuse_end_jacobians;
      assemble(end_jacobians_, end_model_);
      end_model_map_ = map_changes_;
      const StepModel& end = end_model_;
      start_model_.F = 0.5 * (start_model_.F + end.F);
      start_model_.Q_c = 0.5 * (start_model_.Q_c + end.Q_c);
      for (SourceTrack& t : tracks_) {
        const core::ContinuousNoise w = continuous_noise(t, s);
        // The same inputs as the start's: the end's noise is Q_c, and so is their average.
        t.end_is_start = assembled_from(t.Q_c_of, w);
        if (t.end_is_start) continue;
        t.noisy_end = source_noise(w, end_jacobians_.F_hat_y, t.Q_c_end, t.Q_c_end_of);
        if (!t.noisy && !t.noisy_end) continue;  // the average is zero: Q_c, the start's
        t.Q_c = 0.5 * (t.Q_c + t.Q_c_end);
        t.Q_c_of.map = -1;
        t.noisy = !t.Q_c.isZero(0.0);
      }
      noise_end_map_ = map_changes_;
    }
    ++results_.steps;
    const bool check = options_.health_check_every_steps > 0 &&
                       results_.steps % options_.health_check_every_steps == 0;
    if (lane_ != nullptr) {
      // A plain run (no step observer, budget or validity: lane_used()): Φ here, the step's Q_d
      // series and C ← Φ C Φᵀ + Q_d on the lane, from its own copy of the step.
      lane_->push([this, d = discretize(start_model_, dt), t_s = s.t_s, check]() mutable {
        core::finish_noise(d.structured);
        propagate(d, C_);
        if (check) check_health(t_s, "propagation step");
      });
      return;
    }
    if (options_.step_observer != nullptr) {
      options_.step_observer->on_step(start_model_.F, start_model_.Q_c, dt, C_);
    }
    const CachedStep& d = discretize(start_model_, dt);
    propagate(d, C_);
    if (!tracks_.empty() || options_.validity) {
      // Each source alone, and the second-order covariance, through the run's own Φ (exactly:
      // the shares then close to the round-off of the sum, even on quantities that are small
      // differences of large states), plus the source's own Q_d.
      phi_only_.dt_s = d.dt_s;
      if (options_.exploit_structure) {
        phi_only_.structured = d.structured;
        phi_only_.structured.Q_d_c.setZero();
        phi_only_.structured.q_d_s.setZero();
      } else {
        phi_only_.Phi = d.Phi;
        phi_only_.Q_d.setZero(d.Q_d.rows(), d.Q_d.cols());
      }
      if (options_.validity) propagate(phi_only_, dC_);
      // A factored share without noise in this step: U ← U Φᵀ, all factors at once; one with
      // noise becomes dense first.
      for (SourceTrack& t : tracks_) {
        if (t.factored && t.noisy) densify(t);
      }
      if (options_.exploit_structure) {
        core::propagate_factor(d.structured, factors_);
      } else if (factors_.rows() > 0) {
        factors_ = factors_ * d.Phi.transpose();
      }
      if (options_.exploit_structure) {
        single_pos_.assign(static_cast<std::size_t>(n_ + nh_), -1);
        for (std::size_t i = 0; i < d.structured.single.size(); ++i) {
          single_pos_[static_cast<std::size_t>(d.structured.single[i])] = static_cast<int>(i);
        }
      }
      dense_.clear();
      for (SourceTrack& t : tracks_) {
        if (t.factored) continue;
        if (options_.exploit_structure) {
          if (!step_on_singles(d.structured, t)) dense_.push_back(&t);
          continue;
        }
        propagate(phi_only_, t.C);
        if (!t.noisy) continue;
        track_model_.F = start_model_.F;
        track_model_.Q_c = t.Q_c;
        t.C += discretize_in(track_model_, dt, t.cache, results_.budget_exponentials).Q_d;
      }
      step_dense_shares(d.structured);
    }
    if (check) check_health(s.t_s, "propagation step");
  }

  /// Eq. 37 with 𝓐 = [[I, 0], [K̂H_x, I − K̂Ĥ_x̂]], 𝓑 = [0; K̂] (Eq. 34); in Y the lower-left
  /// block is K̂(H_x − Ĥ_x̂ M_T). 𝓐 = [[I, 0], E + K̂L] with E = [0, I], L = [H_x − Ĥ_x̂ M_T, −Ĥ_x̂]
  /// is the identity plus a rank-n_z term, so 𝓐 C 𝓐ᵀ is taken as: top rows unchanged,
  /// B = (𝓐C)₂ = C₂ + K̂(L C), lower-left B₁, lower-right B₂ + (B Lᵀ)K̂ᵀ — O(n_z N²) instead of
  /// the dense O(N³) (docs/lincov.md "Cost").
  void before_measurement(const core::ClosedLoopState& s, int sensor) override {
    sync_map(s);
    const core::MeasurementJacobians J =
        system_.measurement_jacobians(s, sensor, options_.jacobian_source);
    const long nz = J.H_x.rows();
    const char* where = "measurement_jacobians()";
    expect_size(J.H_x, nz, n_, where, "H_x", "n_z x n");
    expect_size(J.H_hat_xhat, nz, nh_, where, "H_hat_xhat", "n_z x nav n");
    expect_size(J.R_nu, nz, nz, where, "R_nu", "n_z x n_z");
    expect_size(J.K_hat, nh_, nz, where, "K_hat", "nav n x n_z");
    // The second-order terms as a noise of their own variance (zero where the system gives
    // none): ΔC goes through the same 𝓐 and K̂ as C (LinCovResults::second_order).
    MatrixXd R_second = MatrixXd::Zero(nz, nz);
    if (options_.validity) {
      if (auto v = measurement_validity(system_, s, sensor, J.R_nu, C_, M_T_, M_)) {
        R_second.diagonal() = v->variance;
        results_.validity.push_back(std::move(*v));
      }
    }
    MatrixXd L(nz, n_ + nh_);
    L << J.H_x - J.H_hat_xhat * M_T_sparse_, -J.H_hat_xhat;
    on_covariance([this, L, K = J.K_hat, R = J.R_nu, t_s = s.t_s,
                   name = name_of(timeline_.sensor_names, sensor)] {
      update(C_, L, K, R);
      check_health(t_s, "after measurement '" + name + "'");
    });
    if (options_.validity) update(dC_, L, J.K_hat, R_second);
    // The factors: UᵀU ← 𝓐 UᵀU 𝓐ᵀ is U ← U𝓐ᵀ, U₂ += (U Lᵀ) K̂ᵀ; a source's R adds the rows
    // F K̂ᵀ (FᵀF = R) to its navigation columns.
    if (factors_.rows() > 0) {
      const MatrixXd ULt = factors_ * L.transpose();
      factors_.rightCols(nh_).noalias() += ULt * J.K_hat.transpose();
    }
    for (SourceTrack& t : tracks_) {
      const MatrixXd R = t.system->measurement_noise(s, sensor);
      expect_size(R, nz, nz, "only_source().measurement_noise()", "R_nu", "n_z x n_z");
      if (!t.factored) {
        // A share on uncoupled states the measurement does not see, without noise in it: 𝓐 C 𝓐ᵀ
        // is C (L C = 0 exactly).
        const bool unseen = !t.singles.empty() && R.isZero(0.0) &&
                            std::all_of(t.singles.begin(), t.singles.end(),
                                        [&](int j) { return L.col(j).isZero(0.0); });
        if (unseen) continue;
        t.singles.clear();
        update(t.C, L, J.K_hat, R);
      } else if (!R.isZero(0.0)) {
        const MatrixXd F = factor_of(R);
        if (F.rows() == 0) continue;
        MatrixXd rows = MatrixXd::Zero(F.rows(), n_ + nh_);
        rows.rightCols(nh_).noalias() = F * J.K_hat.transpose();
        add_factor_rows(t, rows);
      }
    }
  }

  /// C ← 𝓐 C 𝓐ᵀ + 𝓑 R 𝓑ᵀ of Eq. 37 with 𝓐 = I + [0; K̂ L], 𝓑 = [0; K̂] (before_measurement()).
  void update(MatrixXd& C, const MatrixXd& L, const MatrixXd& K, const MatrixXd& R) const {
    if (!options_.exploit_structure) {
      MatrixXd A = MatrixXd::Identity(n_ + nh_, n_ + nh_);
      A.bottomRows(nh_) += K * L;
      C = (A * C) * A.transpose();
      C.bottomRightCorner(nh_, nh_) += (K * R) * K.transpose();
      core::symmetrize(C);
      return;
    }
    const MatrixXd LC = L * C;
    MatrixXd B = C.bottomRows(nh_);
    B.noalias() += K * LC;
    const MatrixXd BLt = B * L.transpose();
    C.bottomLeftCorner(nh_, n_) = B.leftCols(n_);
    C.topRightCorner(n_, nh_) = B.leftCols(n_).transpose();
    C.bottomRightCorner(nh_, nh_) = B.rightCols(nh_);
    C.bottomRightCorner(nh_, nh_).noalias() += BLt * K.transpose();
    C.bottomRightCorner(nh_, nh_).noalias() += (K * R) * K.transpose();
    core::symmetrize(C);
  }

  /// Δv covariances from C_A just before the maneuver, then Eq. 38 with 𝓓, 𝓜, 𝓝 of Eq. 35.
  void before_maneuver(const core::ClosedLoopState& s, int maneuver) override {
    sync_map(s);
    const core::ManeuverJacobians J =
        system_.maneuver_jacobians(s, maneuver, options_.jacobian_source);
    const long ndu = J.D_du.cols();
    const long ndy = J.D_hat_dy.cols();
    const long ndv = J.dv_com_xhat.rows();
    const char* where = "maneuver_jacobians()";
    expect_size(J.D_x, n_, n_, where, "D_x", "n x n");
    expect_size(J.D_du, n_, ndu, where, "D_du", "n x n_du");
    expect_size(J.DeltaG_hat_xhat, ndu, nh_, where, "DeltaG_hat_xhat", "n_du x nav n");
    expect_size(J.D_hat_xhat, nh_, nh_, where, "D_hat_xhat", "nav n x nav n");
    expect_size(J.D_hat_du, nh_, ndu, where, "D_hat_du", "nav n x n_du");
    expect_size(J.D_hat_dy, nh_, ndy, where, "D_hat_dy", "nav n x n_dy");
    expect_size(J.DeltaC_x, ndy, n_, where, "DeltaC_x", "n_dy x n");
    expect_size(J.S_dw, n_, n_, where, "S_dw", "n x n");
    expect_size(J.S_deta, ndy, ndy, where, "S_deta", "n_dy x n_dy");
    expect_size(J.dv_com_xhat, ndv, nh_, where, "dv_com_xhat", "n_dv x nav n");
    expect_size(J.dv_app_x, ndv, n_, where, "dv_app_x", "n_dv x n");
    expect_size(J.dv_app_xhat, ndv, nh_, where, "dv_app_xhat", "n_dv x nav n");
    expect_size(J.dv_app_noise, ndv, ndv, where, "dv_app_noise", "n_dv x n_dv");

    // δΔv_com = dv_com_xhat δx̂ and δΔv_app = dv_app_x δx + dv_app_xhat δx̂ + noise; with
    // δx̂ = Y₂ + M_T Y₁ the row blocks in the carried coordinates are [L_x̂ M_T, L_x̂] and
    // [L_x + L_x̂ M_T, L_x̂].
    MatrixXd L_com(ndv, n_ + nh_);
    L_com << J.dv_com_xhat * M_T_, J.dv_com_xhat;
    MatrixXd L_app(ndv, n_ + nh_);
    L_app << J.dv_app_x + J.dv_app_xhat * M_T_, J.dv_app_xhat;
    const std::string name = name_of(timeline_.maneuver_names, maneuver);
    on_covariance([this, L_com, L_app, noise = J.dv_app_noise, name, t_s = s.t_s, ndv] {
      pending_.name = name;
      pending_.t_s = t_s;
      pending_.dv_commanded_cov = (L_com * C_) * L_com.transpose();
      core::symmetrize(pending_.dv_commanded_cov);
      pending_.dv_applied_cov = (L_app * C_) * L_app.transpose() + noise;
      core::symmetrize(pending_.dv_applied_cov);
      pending_.dv_commanded_mean = VectorXd::Zero(ndv);
      pending_.dv_applied_mean = VectorXd::Zero(ndv);
    });
    // The command's second-order term as an error δu of variance var[q] added to Δu (zero where
    // the system gives none).
    MatrixXd V_second = MatrixXd::Zero(ndu, ndu);
    if (options_.validity) {
      if (auto v =
              maneuver_validity(system_, s, maneuver, pending_.dv_commanded_cov, C_, M_T_, M_)) {
        if (v->variance.size() != ndu) {
          throw std::invalid_argument(
              "maneuver_second_order(): " + std::to_string(v->variance.size()) +
              " components, expected n_du = " + std::to_string(ndu) +
              " (the commanded Δv is Δu, dv_com_xhat = DeltaG_hat_xhat)");
        }
        V_second.diagonal() = v->variance;
        results_.validity.push_back(std::move(*v));
      }
    }

    // 𝓓 in the carried coordinates (T 𝓓 T⁻¹, the ±M_T terms cancelled analytically):
    //   UL = I + D_x + D_Δu ΔĜ M_T,   UR = D_Δu ΔĜ,
    //   LL = D̂_Δỹ ΔC_x + (D̂_x̂ M_T − M_T D_x) + (D̂_Δu − M_T D_Δu) ΔĜ M_T,
    //   LR = I + D̂_x̂ + (D̂_Δu − M_T D_Δu) ΔĜ.
    const MatrixXd DuG = J.D_du * J.DeltaG_hat_xhat;
    const MatrixXd Dhu_minus = J.D_hat_du - M_T_ * J.D_du;
    const MatrixXd DhuG = Dhu_minus * J.DeltaG_hat_xhat;
    MatrixXd D(n_ + nh_, n_ + nh_);
    D.topLeftCorner(n_, n_) = MatrixXd::Identity(n_, n_) + J.D_x + DuG * M_T_;
    D.topRightCorner(n_, nh_) = DuG;
    D.bottomLeftCorner(nh_, n_) =
        J.D_hat_dy * J.DeltaC_x + (J.D_hat_xhat * M_T_ - M_T_ * J.D_x) + DhuG * M_T_;
    D.bottomRightCorner(nh_, nh_) = MatrixXd::Identity(nh_, nh_) + J.D_hat_xhat + DhuG;
    // 𝓝 = [I; −M_T] (T𝓝), 𝓜 = [0; D̂_Δỹ].
    MatrixXd Nm(n_ + nh_, n_);
    Nm << MatrixXd::Identity(n_, n_), -M_T_;
    // The factors' Δv dispersions (U L_comᵀ, U L_appᵀ), then the burn: U ← U 𝓓ᵀ and a source's
    // noise as the rows F_w 𝓝ᵀ (F_wᵀF_w = S_Δw) and F_η 𝓜ᵀ (F_ηᵀF_η = S_Δη).
    MatrixXd U_com = MatrixXd::Zero(factors_.rows(), ndv);
    MatrixXd U_app = U_com;
    if (factors_.rows() > 0) {
      U_com.noalias() = factors_ * L_com.transpose();
      U_app.noalias() = factors_ * L_app.transpose();
      factors_ = factors_ * D.transpose();
    }
    std::vector<MatrixXd> burn_rows(tracks_.size());
    for (std::size_t g = 0; g < tracks_.size(); ++g) {
      SourceTrack& t = tracks_[g];
      // The source's Δv dispersions before the burn, then the burn with its noise alone.
      const core::ManeuverJacobians Jg =
          t.system->maneuver_jacobians(s, maneuver, core::JacobianSource::kHandWritten);
      const char* src = "only_source().maneuver_jacobians()";
      expect_size(Jg.S_dw, n_, n_, src, "S_dw", "n x n");
      expect_size(Jg.S_deta, ndy, ndy, src, "S_deta", "n_dy x n_dy");
      expect_size(Jg.dv_app_noise, ndv, ndv, src, "dv_app_noise", "n_dv x n_dv");
      t.pending.name = name;
      t.pending.t_s = s.t_s;
      if (t.factored) {
        const auto com = U_com.middleRows(t.offset, t.rank);
        const auto app = U_app.middleRows(t.offset, t.rank);
        t.pending.dv_commanded_cov = MatrixXd::Zero(ndv, ndv);
        t.pending.dv_applied_cov = Jg.dv_app_noise;
        if (t.rank > 0) {
          t.pending.dv_commanded_cov.noalias() += com.transpose() * com;
          t.pending.dv_applied_cov.noalias() += app.transpose() * app;
        }
      } else {
        t.pending.dv_commanded_cov = (L_com * t.C) * L_com.transpose();
        t.pending.dv_applied_cov = (L_app * t.C) * L_app.transpose() + Jg.dv_app_noise;
      }
      core::symmetrize(t.pending.dv_commanded_cov);
      core::symmetrize(t.pending.dv_applied_cov);
      t.pending.dv_commanded_mean = VectorXd::Zero(ndv);
      t.pending.dv_applied_mean = VectorXd::Zero(ndv);
      if (!t.factored) {
        // A share on uncoupled states the burn leaves alone (𝓓's columns there are those of I)
        // and without burn noise: 𝓓 C 𝓓ᵀ is C.
        const bool untouched = !t.singles.empty() && Jg.S_dw.isZero(0.0) && Jg.S_deta.isZero(0.0) &&
                               std::all_of(t.singles.begin(), t.singles.end(), [&](int j) {
                                 VectorXd e = D.col(j);
                                 e(j) -= 1.0;
                                 return D(j, j) == 1.0 && e.isZero(0.0);
                               });
        if (untouched) continue;
        t.singles.clear();
        burn(t.C, D, Nm, J.D_hat_dy, Jg.S_dw, Jg.S_deta);
        continue;
      }
      const MatrixXd Fw = factor_of(Jg.S_dw);
      const MatrixXd Fe = factor_of(Jg.S_deta);
      MatrixXd& rows = burn_rows[g];
      rows = MatrixXd::Zero(Fw.rows() + Fe.rows(), n_ + nh_);
      if (Fw.rows() > 0) rows.topRows(Fw.rows()).noalias() = Fw * Nm.transpose();
      if (Fe.rows() > 0) {
        rows.bottomRightCorner(Fe.rows(), nh_).noalias() = Fe * J.D_hat_dy.transpose();
      }
    }
    // After the loop: adding rows moves the later factors' offsets.
    for (std::size_t g = 0; g < tracks_.size(); ++g) {
      if (burn_rows[g].rows() > 0) add_factor_rows(tracks_[g], burn_rows[g]);
    }
    if (options_.validity) {
      // δΔv_com += δu; δΔv_app += A_u δu with A_u from dv_app_xhat = A_u ΔĜ (least squares:
      // exact when ΔĜ has full row rank); the state: truth D_Δu δu, carried nav (D̂_Δu − M_T D_Δu)
      // δu.
      const MatrixXd A_u = J.DeltaG_hat_xhat.transpose()
                               .completeOrthogonalDecomposition()
                               .solve(J.dv_app_xhat.transpose())
                               .transpose();
      dC_pending_.name = name;
      dC_pending_.t_s = s.t_s;
      dC_pending_.dv_commanded_cov = (L_com * dC_) * L_com.transpose() + V_second;
      core::symmetrize(dC_pending_.dv_commanded_cov);
      dC_pending_.dv_applied_cov =
          (L_app * dC_) * L_app.transpose() + (A_u * V_second) * A_u.transpose();
      core::symmetrize(dC_pending_.dv_applied_cov);
      dC_pending_.dv_commanded_mean = VectorXd::Zero(ndv);
      dC_pending_.dv_applied_mean = VectorXd::Zero(ndv);
      MatrixXd N_u(n_ + nh_, ndu);
      N_u << J.D_du, Dhu_minus;
      dC_ = (D * dC_) * D.transpose() + (N_u * V_second) * N_u.transpose();
      core::symmetrize(dC_);
    }
    on_covariance([this, D = std::move(D), Nm = std::move(Nm), D_hat_dy = J.D_hat_dy, S_dw = J.S_dw,
                   S_deta = J.S_deta, t_s = s.t_s, name] {
      burn(C_, D, Nm, D_hat_dy, S_dw, S_deta);
      check_health(t_s, "after maneuver '" + name + "'");
    });
  }

  /// C ← 𝓓 C 𝓓ᵀ + 𝓝 S_Δw 𝓝ᵀ + 𝓜 S_Δη 𝓜ᵀ (Eq. 38), 𝓜 = [0; D̂_Δỹ] (before_maneuver()).
  void burn(MatrixXd& C, const MatrixXd& D, const MatrixXd& Nm, const MatrixXd& D_hat_dy,
            const MatrixXd& S_dw, const MatrixXd& S_deta) const {
    C = (D * C) * D.transpose() + (Nm * S_dw) * Nm.transpose();
    C.bottomRightCorner(nh_, nh_) += (D_hat_dy * S_deta) * D_hat_dy.transpose();
    core::symmetrize(C);
  }

  void after_maneuver(const core::ClosedLoopState& /*s*/, int /*maneuver*/,
                      const core::ManeuverResult& result) override {
    on_covariance([this, commanded = result.dv_commanded, applied = result.dv_applied] {
      pending_.dv_commanded_reference = commanded;
      pending_.dv_applied_reference = applied;
      results_.maneuvers.push_back(std::move(pending_));
      pending_ = {};
    });
    if (options_.validity) {
      dC_pending_.dv_commanded_reference = result.dv_commanded;
      dC_pending_.dv_applied_reference = result.dv_applied;
      results_.second_order.maneuvers.push_back(std::move(dC_pending_));
      dC_pending_ = {};
    }
    for (std::size_t g = 0; g < tracks_.size(); ++g) {
      SourceTrack& t = tracks_[g];
      t.pending.dv_commanded_reference = result.dv_commanded;
      t.pending.dv_applied_reference = result.dv_applied;
      results_.budget[g].maneuvers.push_back(std::move(t.pending));
      t.pending = {};
    }
  }

  void at_key_time(const core::ClosedLoopState& s, int key) override {
    sync_map(s);
    const std::string name = name_of(timeline_.key_time_names, key);
    const core::ReportJacobians R = report_jacobians(s);
    const OutputPoint at = output_point(s);
    on_covariance([this, name, R, at] {
      check_health(at.t_s, "key time '" + name + "'");
      core::KeyTimeResult kt;
      kt.name = name;
      kt.t_s = at.t_s;
      kt.stats = outputs(at, C_, R);
      results_.key_times.push_back(std::move(kt));
      if (options_.keep_augmented) {
        AugmentedSnapshot snap;
        snap.name = name;
        snap.t_s = at.t_s;
        snap.carried = C_;
        // X = T⁻¹ Y with T⁻¹ = [[I, 0], [M_T, I]].
        MatrixXd Tinv = MatrixXd::Identity(n_ + nh_, n_ + nh_);
        Tinv.bottomLeftCorner(nh_, n_) = at.M_T;
        snap.C_A = (Tinv * C_) * Tinv.transpose();
        core::symmetrize(snap.C_A);
        results_.augmented.push_back(std::move(snap));
      }
    });
    // The validity and the budget are on this thread (no lane): the run's result is in.
    if (options_.validity) {
      core::KeyTimeResult second = results_.key_times.back();
      second.stats = outputs(at, dC_, R);
      results_.second_order.key_times.push_back(std::move(second));
    }
    if (!tracks_.empty()) {
      core::KeyTimeResult kt = results_.key_times.back();
      MatrixXd sum = MatrixXd::Zero(C_.rows(), C_.cols());
      for (std::size_t g = 0; g < tracks_.size(); ++g) {
        const MatrixXd& C = share(tracks_[g]);
        sum += C;
        kt.stats = outputs(at, C, R);
        results_.budget[g].key_times.push_back(kt);
      }
      results_.budget_closure.push_back(closure(sum));
    }
  }

  void at_grid(const core::ClosedLoopState& s, int /*grid_index*/) override {
    if (!options_.keep_grid) return;
    sync_map(s);
    const core::ReportJacobians R = report_jacobians(s);
    const OutputPoint at = output_point(s);
    on_covariance([this, R, at] { results_.grid.push_back(grid_point(at, C_, R)); });
    if (options_.validity) results_.second_order.grid.push_back(grid_point(at, dC_, R));
    if (tracks_.empty()) return;
    // The shares' report covariances with the maps of outputs() multiplied together first,
    // G C Gᵀ — or (U Gᵀ)ᵀ(U Gᵀ) from a factor — for G = [R_x, 0] (D_true), R̂ [M_T, I] (D_nav,
    // δx̂ = Y₂ + M_T Y₁) and R̂ [M_T − M_x, I] (P_true, Eq. 42): nr rows each instead of the
    // full D_nav and P_true.
    const long N = n_ + nh_;
    MatrixXd G(3 * nr_, N);
    G.topRows(nr_) << R.R_x, MatrixXd::Zero(nr_, nh_);
    G.middleRows(nr_, nr_) << R.R_hat_xhat * M_T_, R.R_hat_xhat;
    G.bottomRows(nr_) << R.R_hat_xhat * (M_T_ - M_), R.R_hat_xhat;
    // By its nonzeros: R_x, R̂ and M_T are selections and differences of a few states.
    const Eigen::SparseMatrix<double> Gs = G.sparseView();
    const Eigen::SparseMatrix<double> Gst = Gs.transpose();
    const MatrixXd& P_hat = results_.grid.back().report_P_hat;  // the flight's, every share's
    for (std::size_t g = 0; g < tracks_.size(); ++g) {
      const SourceTrack& t = tracks_[g];
      MatrixXd out[3];
      if (t.factored) {
        const MatrixXd X = t.rank > 0 ? MatrixXd(factors_.middleRows(t.offset, t.rank) * Gst)
                                      : MatrixXd::Zero(1, 3 * nr_);
        for (int k = 0; k < 3; ++k) {
          const auto Xk = X.middleCols(k * nr_, nr_);
          out[k] = Xk.transpose() * Xk;
        }
      } else {
        const MatrixXd GCGt = (Gs * t.C) * Gst;
        for (int k = 0; k < 3; ++k) out[k] = GCGt.block(k * nr_, k * nr_, nr_, nr_);
      }
      core::GridPointResult p;
      p.t_s = s.t_s;
      for (MatrixXd& o : out) core::symmetrize(o);
      p.report_D_true = std::move(out[0]);
      p.report_D_nav = std::move(out[1]);
      p.report_P_true = std::move(out[2]);
      p.report_P_hat = P_hat;
      results_.budget[g].grid.push_back(std::move(p));
    }
  }

 private:
  static std::string name_of(const std::vector<std::string>& names, int id) {
    if (id >= 0 && static_cast<std::size_t>(id) < names.size()) return names[id];
    std::string unnamed = "#";  // (not "#" + ...: GCC 12 -Wrestrict false positive)
    unnamed += std::to_string(id);
    return unnamed;
  }

  /// Re-evaluates M_x on the reference; in Y coordinates re-maps the carried covariance when it
  /// changed: Y' = [[I, 0], [−ΔM, I]] Y with ΔM = M_new − M_old (the exact change of
  /// δe = δx̂ − M_x δx; nothing is done when M_x is unchanged, as on the toy).
  void sync_map(const core::ClosedLoopState& s) {
    M_ = system_.nav_map_jacobian(s, options_.jacobian_source);
    expect_size(M_, nh_, n_, "nav_map_jacobian()", "M_x", "nav n x n");
    if (!error_coords_ || M_ == M_T_) return;
    const MatrixXd dM = M_ - M_T_;
    MatrixXd T = MatrixXd::Identity(n_ + nh_, n_ + nh_);
    T.bottomLeftCorner(nh_, n_) = -dM;
    on_covariance([this, T] {
      C_ = (T * C_) * T.transpose();
      core::symmetrize(C_);
    });
    for (SourceTrack& t : tracks_) {
      if (t.factored) continue;
      t.singles.clear();
      t.C = (T * t.C) * T.transpose();
      core::symmetrize(t.C);
    }
    if (options_.validity) {
      dC_ = (T * dC_) * T.transpose();
      core::symmetrize(dC_);
    }
    // U ← U Tᵀ: U₂ −= U₁ ΔMᵀ.
    if (factors_.rows() > 0)
      factors_.rightCols(nh_).noalias() -= factors_.leftCols(n_) * dM.transpose();
    M_T_ = M_;
    M_T_sparse_ = M_T_.sparseView();
    ++map_changes_;
  }

  /// 𝓕 and 𝓖S_η𝓖ᵀ + 𝓦S_w𝓦ᵀ (Eqs. 33, 36) in the carried coordinates, i.e. T𝓕T⁻¹ and
  /// T(·)Tᵀ with T = [[I, 0], [−M_T, I]] (M_T = M_x in Y, 0 in X), the ±M_T terms cancelled
  /// analytically:
  ///   UL = F_x + F_u Ĝ M_T,  UR = F_u Ĝ,
  ///   LL = F̂_ỹ C_x + (F̂_x̂ M_T − M_T F_x) + (F̂_u − M_T F_u) Ĝ M_T,
  ///   LR = F̂_x̂ + (F̂_u − M_T F_u) Ĝ;
  ///   Q_c = [[S_w, −S_w M_Tᵀ], [−M_T S_w, M_T S_w M_Tᵀ + F̂_ỹ S_η F̂_ỹᵀ]].
  /// Into `m`, reusing its storage.
  /// The system's continuous-time Jacobians at s, their sizes checked.
  core::ContinuousJacobians jacobians(const core::ClosedLoopState& s) const {
    core::ContinuousJacobians J = system_.continuous_jacobians(s, options_.jacobian_source);
    const long nu = J.F_u.cols();
    const long ny = J.C_x.rows();
    const char* where = "continuous_jacobians()";
    expect_size(J.F_x, n_, n_, where, "F_x", "n x n");
    expect_size(J.F_u, n_, nu, where, "F_u", "n x n_u");
    expect_size(J.G_hat_xhat, nu, nh_, where, "G_hat_xhat", "n_u x nav n");
    expect_size(J.F_hat_xhat, nh_, nh_, where, "F_hat_xhat", "nav n x nav n");
    expect_size(J.F_hat_u, nh_, nu, where, "F_hat_u", "nav n x n_u");
    expect_size(J.F_hat_y, nh_, ny, where, "F_hat_y", "nav n x n_y");
    expect_size(J.C_x, ny, n_, where, "C_x", "n_y x n");
    expect_size(J.S_w, n_, n_, where, "S_w", "n x n");
    expect_size(J.S_eta, ny, ny, where, "S_eta", "n_y x n_y");
    return J;
  }

  /// Exact equality of two reference states (the Jacobians are a function of the state).
  static bool same_state(const core::ClosedLoopState& a, const core::ClosedLoopState& b) {
    const auto equal = [](const auto& u, const auto& v) {
      return u.rows() == v.rows() && u.cols() == v.cols() && u == v;
    };
    return a.t_s == b.t_s && equal(a.x, b.x) && equal(a.x_hat, b.x_hat) &&
           equal(a.discrete, b.discrete) && equal(a.P_hat, b.P_hat);
  }

  void assemble(const core::ContinuousJacobians& J, StepModel& m) const {
    const Eigen::SparseMatrix<double>& Mt = M_T_sparse_;
    const MatrixXd FuG = J.F_u * J.G_hat_xhat;
    const MatrixXd FhuG = (J.F_hat_u - Mt * J.F_u) * J.G_hat_xhat;
    m.F.resize(n_ + nh_, n_ + nh_);
    m.F.topLeftCorner(n_, n_) = J.F_x + FuG * Mt;
    m.F.topRightCorner(n_, nh_) = FuG;
    m.F.bottomLeftCorner(nh_, n_) =
        J.F_hat_y * J.C_x + (J.F_hat_xhat * Mt - Mt * J.F_x) + FhuG * Mt;
    m.F.bottomRightCorner(nh_, nh_) = J.F_hat_xhat + FhuG;
    assemble_noise(J.F_hat_y, J.S_w, J.S_eta, m.Q_c);
  }

  /// Q_c = [[S_w, −S_w M_Tᵀ], [−M_T S_w, M_T S_w M_Tᵀ + F̂_ỹ S_η F̂_ỹᵀ]] (assemble()).
  void assemble_noise(const MatrixXd& F_hat_y, const MatrixXd& S_w, const MatrixXd& S_eta,
                      MatrixXd& Q_c) const {
    const Eigen::SparseMatrix<double>& Mt = M_T_sparse_;
    const MatrixXd SwMt = S_w * Mt.transpose();
    Q_c.resize(n_ + nh_, n_ + nh_);
    Q_c.topLeftCorner(n_, n_) = S_w;
    Q_c.topRightCorner(n_, nh_) = -SwMt;
    Q_c.bottomLeftCorner(nh_, n_) = -SwMt.transpose();
    Q_c.bottomRightCorner(nh_, nh_) = Mt * SwMt + (F_hat_y * S_eta) * F_hat_y.transpose();
    core::symmetrize(Q_c);
  }

  /// A source's noise PSD at s in the carried coordinates, with the run's F̂_ỹ.
  /// @return whether it is nonzero.
  /// With `of`, what it was assembled from (NoiseOf).
  bool source_noise(const core::ContinuousNoise& w, const MatrixXd& F_hat_y, MatrixXd& Q_c,
                    NoiseOf& of) const {
    const char* where = "only_source().continuous_noise()";
    expect_size(w.S_eta, F_hat_y.cols(), F_hat_y.cols(), where, "S_eta", "n_y x n_y");
    const bool no_eta = w.S_eta.isZero(0.0);
    of.map = no_eta ? map_changes_ : -1;
    if (no_eta) of.S_w = w.S_w;
    if (no_eta && w.S_w.isZero(0.0)) {
      Q_c.setZero(n_ + nh_, n_ + nh_);  // most sources have no continuous noise
      return false;
    }
    assemble_noise(F_hat_y, w.S_w, w.S_eta, Q_c);
    return !Q_c.isZero(0.0);
  }

  /// A source's continuous noise at s, its S_w's size checked.
  core::ContinuousNoise continuous_noise(const SourceTrack& t,
                                         const core::ClosedLoopState& s) const {
    core::ContinuousNoise w = t.system->continuous_noise(s);
    expect_size(w.S_w, n_, n_, "only_source().continuous_noise()", "S_w", "n x n");
    return w;
  }

  /// Whether a noise PSD assembled from `of` is the one of w now: no S_η (the PSD then does not
  /// depend on F̂_ỹ), the same S_w (bit for bit), the same M_T: assemble_noise() of the same
  /// inputs.
  bool assembled_from(const NoiseOf& of, const core::ContinuousNoise& w) const {
    return of.map == map_changes_ && w.S_eta.isZero(0.0) && w.S_w.rows() == of.S_w.rows() &&
           w.S_w.cols() == of.S_w.cols() &&
           std::memcmp(w.S_w.data(), of.S_w.data(),
                       static_cast<std::size_t>(w.S_w.size()) * sizeof(double)) == 0;
  }

  /// The rows a factor may reach before compress() takes it back to N (the carried states): a
  /// factor of N rows still steps for less than the dense share (N·nnz(Φ) against ~1.5 N·nnz(Φ)
  /// and the noise replay), and a compression every N/2 rows added costs ~2N³.
  long max_factor_rank() const { return 3 * (n_ + nh_) / 2; }

  /// A share's covariance: the dense C, or UᵀU of its factor (lower triangle, mirrored: exactly
  /// symmetric) into a scratch that the next call overwrites.
  const MatrixXd& share(const SourceTrack& t) {
    if (!t.factored) return t.C;
    const auto U = factors_.middleRows(t.offset, t.rank);
    share_scratch_.setZero(n_ + nh_, n_ + nh_);
    if (t.rank == 0) return share_scratch_;  // (Eigen's products divide by an empty inner size)
    share_scratch_.selfadjointView<Eigen::Lower>().rankUpdate(U.transpose());
    share_scratch_.triangularView<Eigen::StrictlyUpper>() = share_scratch_.transpose();
    return share_scratch_;
  }

  /// A factored share becomes dense: C = UᵀU, its rows leave the stacked factors.
  void densify(SourceTrack& t) {
    t.C = share(t);
    t.singles.clear();
    const auto U = factors_.middleRows(t.offset, t.rank);
    for (Eigen::Index j = 0; j < U.cols(); ++j) {
      if (!U.col(j).isZero(0.0)) t.singles.push_back(static_cast<int>(j));
    }
    resize_factor(t, 0, MatrixXd());
    t.factored = false;
  }

  /// The step of a dense share that lies on uncoupled states (SourceTrack::singles): while its
  /// rows and its noise are on this step's singles, C_ij ← φ_i C_ij φ_j + δ_ij Q_c,ii q_i on
  /// them — propagate_structured() and add_step_noise() on that share, the same operations on
  /// its nonzeros (every other entry stays an exact zero). @return false, and forgets the
  /// support, when that does not hold (then the full step is taken).
  bool step_on_singles(const StructuredStep& step, SourceTrack& t) {
    if (t.singles.empty()) return false;
    const auto on_singles = [&](int i) { return single_pos_[static_cast<std::size_t>(i)] >= 0; };
    bool ok = std::all_of(t.singles.begin(), t.singles.end(), on_singles);
    if (ok && t.noisy) {
      for (const int c : step.coupled) ok = ok && t.Q_c.col(c).isZero(0.0);
      for (const int i : step.single) {
        if (t.Q_c(i, i) != 0.0 && !std::binary_search(t.singles.begin(), t.singles.end(), i)) {
          t.singles.insert(std::lower_bound(t.singles.begin(), t.singles.end(), i), i);
        }
      }
    }
    if (!ok) {
      t.singles.clear();
      return false;
    }
    for (std::size_t b = 0; b < t.singles.size(); ++b) {
      const int j = t.singles[b];
      const double phi_j = step.phi_s(single_pos_[static_cast<std::size_t>(j)]);
      for (std::size_t a = b; a < t.singles.size(); ++a) {
        const int i = t.singles[a];
        const double x = step.phi_s(single_pos_[static_cast<std::size_t>(i)]) * t.C(i, j) * phi_j;
        t.C(i, j) = x;
        t.C(j, i) = x;
      }
    }
    if (t.noisy) {
      for (const int i : t.singles) {
        t.C(i, i) += t.Q_c(i, i) * step.q_factor_s(single_pos_[static_cast<std::size_t>(i)]);
      }
    }
    return true;
  }

  /// The step of the dense shares (dense_): C ← Φ C Φᵀ, then the run's own series replayed on
  /// their Q_c, all of a thread's shares in one pass (the shares' Q_d sum to the run's to
  /// round-off: core::step_noise(), core::add_step_noise()). With budget_threads = 2 the helper
  /// takes every other share; a share's operations do not depend on the others'.
  void step_dense_shares(const StructuredStep& step) {
    const auto part = [this, &step](std::size_t first, std::size_t stride,
                                    std::vector<const MatrixXd*>& Q_c, std::vector<MatrixXd*>& C) {
      Q_c.clear();
      C.clear();
      for (std::size_t i = first; i < dense_.size(); i += stride) {
        SourceTrack& t = *dense_[i];
        propagate(phi_only_, t.C);
        if (!t.noisy) continue;
        Q_c.push_back(&t.Q_c);
        C.push_back(&t.C);
      }
      core::add_step_noise(step, Q_c, C);
    };
    if (options_.budget_threads < 2 || dense_.size() < 2) {
      part(0, 1, noise_Q_c_, noise_C_);
      return;
    }
    if (!helper_) helper_ = std::make_unique<JobThread>();
    helper_->push([&] { part(1, 2, helper_Q_c_, helper_C_); });
    try {
      part(0, 2, noise_Q_c_, noise_C_);
    } catch (...) {
      helper_->drain();
      throw;
    }
    helper_->drain();
  }

  /// Appends `rows` to a factored share's factor (UᵀU += rowsᵀ rows). Beyond
  /// max_factor_rank() rows the factor is compressed to N: U = QR, UᵀU = RᵀR with R its N×N
  /// triangle (Householder QR, backward stable).
  void add_factor_rows(SourceTrack& t, const MatrixXd& rows) {
    if (rows.rows() == 0) return;
    MatrixXd U(t.rank + rows.rows(), n_ + nh_);
    U << factors_.middleRows(t.offset, t.rank), rows;
    compress(U);
    resize_factor(t, U.rows(), U);
  }

  /// U (r × N) with r > max_factor_rank() by the N×N triangle of its QR (UᵀU = RᵀR).
  void compress(MatrixXd& U) const {
    if (U.rows() <= max_factor_rank()) return;
    const Eigen::HouseholderQR<MatrixXd> qr(U);
    const long N = n_ + nh_;
    U = qr.matrixQR().topRows(N).triangularView<Eigen::Upper>();
  }

  /// Replaces the rows of t's factor by U (`rank` rows; 0: removes them), moving the offsets of
  /// the factors stacked after it (the tracks after t: factors_ holds them in track order).
  void resize_factor(SourceTrack& t, long rank, const MatrixXd& U) {
    const long before = t.offset;
    const long after = factors_.rows() - t.offset - t.rank;
    MatrixXd f(before + rank + after, n_ + nh_);
    f.topRows(before) = factors_.topRows(before);
    if (rank > 0) f.middleRows(before, rank) = U;
    f.bottomRows(after) = factors_.bottomRows(after);
    factors_.swap(f);
    const long moved = rank - t.rank;
    bool later = false;
    for (SourceTrack& h : tracks_) {
      if (later && h.factored) h.offset += moved;
      if (&h == &t) later = true;
    }
    t.rank = rank;
  }

  /// C ← Φ C Φᵀ + Q_d with the step `d`.
  void propagate(const CachedStep& d, MatrixXd& C) const {
    if (options_.exploit_structure) {
      propagate_structured(d.structured, C);
    } else {
      C = (d.Phi * C) * d.Phi.transpose() + d.Q_d;
      core::symmetrize(C);
    }
  }

  /// max |S − C|_ij / √(C_ii C_jj) (LinCovResults::budget_closure).
  double closure(const MatrixXd& S) const {
    double worst = 0.0;
    for (Eigen::Index j = 0; j < C_.cols(); ++j) {
      for (Eigen::Index i = 0; i < C_.rows(); ++i) {
        const double d = std::abs(S(i, j) - C_(i, j));
        if (d == 0.0) continue;
        const double scale = std::sqrt(C_(i, i) * C_(j, j));
        worst = std::max(worst, scale > 0.0 ? d / scale : std::numeric_limits<double>::infinity());
      }
    }
    return worst;
  }

  /// With the lane, each coupled group's Q_d series is left to the step's job (finish_noise()):
  /// Φ here, Q_d there, the two halves of the step's discretisation on the two threads.
  void exponentiate(const StepModel& m, double dt, CachedStep& out) const {
    if (options_.exploit_structure) {
      discretize_structured(m.F, m.Q_c, dt, out.structured, options_.budget, lane_ != nullptr);
    } else {
      van_loan(m.F, m.Q_c, dt, out.Phi, out.Q_d);
    }
  }

  /// Φ and Q_d of the step, from the cache when the model and step length repeat exactly.
  const CachedStep& discretize(const StepModel& m, double dt) {
    return discretize_in(m, dt, cache_model_, cache_, scratch_, results_.exponentials);
  }

  CachedStep& discretize_in(const StepModel& m, double dt, StepCache& c, long& count) {
    return discretize_in(m, dt, c.model, c.steps, c.scratch, count);
  }

  CachedStep& discretize_in(const StepModel& m, double dt, StepModel& cache_model,
                            std::vector<CachedStep>& cache, CachedStep& scratch, long& count) {
    if (options_.cache_time_invariant) {
      const bool same_model =
          cache_model.F.rows() == m.F.rows() && cache_model.F == m.F && cache_model.Q_c == m.Q_c;
      if (same_model) {
        for (CachedStep& c : cache) {
          if (c.dt_s == dt) return c;
        }
      } else {
        cache.clear();
        cache_model = m;
      }
      if (cache.size() >= kMaxCachedSteps) cache.erase(cache.begin());
      cache.push_back({dt, MatrixXd(), MatrixXd(), StructuredStep()});
      exponentiate(m, dt, cache.back());
      ++count;
      return cache.back();
    }
    scratch.dt_s = dt;
    if (options_.exploit_structure) scratch.Q_d.resize(0, 0);  // the dense Q_d is of another step
    exponentiate(m, dt, scratch);
    ++count;
    return scratch;
  }

  /// The report Jacobians at s, their sizes checked.
  core::ReportJacobians report_jacobians(const core::ClosedLoopState& s) const {
    core::ReportJacobians R = system_.report_jacobians(s, options_.jacobian_source);
    expect_size(R.R_x, nr_, n_, "report_jacobians()", "R_x", "n_r x n");
    expect_size(R.R_hat_xhat, nr_, nh_, "report_jacobians()", "R_hat_xhat", "n_r x nav n");
    return R;
  }

  /// What outputs() takes of the reference at a key time or grid point, by value (a job of the
  /// lane runs after the reference has moved on).
  struct OutputPoint {
    double t_s = 0.0;
    MatrixXd P_hat;  ///< the flight's P̂
    MatrixXd M_T;
    MatrixXd M;
  };

  OutputPoint output_point(const core::ClosedLoopState& s) const {
    expect_size(s.P_hat, nh_, nh_, "reference state", "P_hat", "nav n x nav n");
    return {s.t_s, s.P_hat, M_T_, M_};
  }

  /// A grid point's report covariances from C (outputs()).
  core::GridPointResult grid_point(const OutputPoint& at, const MatrixXd& C,
                                   const core::ReportJacobians& R) const {
    core::CovarianceSet c = outputs(at, C, R);
    core::GridPointResult g;
    g.t_s = at.t_s;
    g.report_D_true = std::move(c.report_D_true);
    g.report_D_nav = std::move(c.report_D_nav);
    g.report_P_true = std::move(c.report_P_true);
    g.report_P_hat = std::move(c.report_P_hat);
    return g;
  }

  /// D_true, D_nav, P_true (Eqs. 39–42), P̂ and the report versions at the reference point `at`,
  /// from the carried covariance C (the run's, or a source's share).
  core::CovarianceSet outputs(const OutputPoint& at, const MatrixXd& C,
                              const core::ReportJacobians& R) const {
    core::CovarianceSet c;
    c.D_true = C.topLeftCorner(n_, n_);
    // δx̂ = Y₂ + M_T Y₁; δe = Y₂ + (M_T − M_x) Y₁.
    MatrixXd L_nav(nh_, n_ + nh_);
    L_nav << at.M_T, MatrixXd::Identity(nh_, nh_);
    c.D_nav = (L_nav * C) * L_nav.transpose();
    core::symmetrize(c.D_nav);
    if (error_coords_) {
      c.P_true = C.bottomRightCorner(nh_, nh_);  // M_T == M_x after sync_map()
    } else {
      MatrixXd L_err(nh_, n_ + nh_);
      L_err << at.M_T - at.M, MatrixXd::Identity(nh_, nh_);  // Eq. 42: [−M_x I]
      c.P_true = (L_err * C) * L_err.transpose();
      core::symmetrize(c.P_true);
    }
    c.P_hat = at.P_hat;
    auto map = [](const MatrixXd& Rm, const MatrixXd& P) {
      MatrixXd out = (Rm * P) * Rm.transpose();
      core::symmetrize(out);
      return out;
    };
    c.report_D_true = map(R.R_x, c.D_true);
    c.report_D_nav = map(R.R_hat_xhat, c.D_nav);
    c.report_P_true = map(R.R_hat_xhat, c.P_true);
    c.report_P_hat = map(R.R_hat_xhat, c.P_hat);
    c.mean_dx = VectorXd::Zero(n_);
    c.mean_dx_hat = VectorXd::Zero(nh_);
    c.mean_de = VectorXd::Zero(nh_);
    c.report_mean_dx = VectorXd::Zero(nr_);
    c.report_mean_dx_hat = VectorXd::Zero(nr_);
    c.report_mean_de = VectorXd::Zero(nr_);
    return c;
  }

  /// Throws std::runtime_error if C is non-finite or its smallest eigenvalue is below
  /// −psd_tolerance·largest, naming the time, the event and the blocks concerned.
  void check_health(double t_s, const std::string& where) const {
    const core::StateLayout& layout = results_.carried_layout;
    if (!C_.allFinite()) {
      std::ostringstream msg;
      msg.precision(10);
      msg << "LinCov: augmented covariance has non-finite entries at t = " << t_s << " s (" << where
          << ") in the rows of block(s):";
      for (const core::StateBlock& b : layout.blocks()) {
        if (!C_.middleRows(b.error_offset, b.error_size).allFinite()) msg << " " << b.name;
      }
      throw std::runtime_error(msg.str());
    }
    // Fast path: with δ = psd_tolerance·max_i C_ii ≤ psd_tolerance·λ_max, a Cholesky factor of
    // C + δI proves λ_min > −δ ≥ −psd_tolerance·λ_max (up to the factorisation's own n·ε·λ_max
    // rounding): healthy, at n³/3 instead of the eigenvalues' ~4n³/3 + iterations. Otherwise
    // the eigenvalues decide, as before.
    const double shift = options_.psd_tolerance * std::max(C_.diagonal().maxCoeff(), 0.0);
    health_scratch_ = C_;
    health_scratch_.diagonal().array() += shift;
    if (shift > 0.0 && Eigen::LLT<Eigen::Ref<MatrixXd>>(health_scratch_).info() == Eigen::Success) {
      return;
    }
    const Eigen::SelfAdjointEigenSolver<MatrixXd> eig(C_, Eigen::EigenvaluesOnly);
    const double lmin = eig.eigenvalues().minCoeff();
    const double lmax = std::max(eig.eigenvalues().maxCoeff(), 0.0);
    const double bound = -options_.psd_tolerance * lmax;
    if (lmin >= bound) return;
    std::ostringstream msg;
    msg.precision(10);
    msg << "LinCov: augmented covariance is not positive semi-definite at t = " << t_s << " s ("
        << where << "): smallest eigenvalue " << lmin << " < -" << options_.psd_tolerance
        << " x largest (" << lmax << ")";
    std::string negative;
    for (const core::StateBlock& b : layout.blocks()) {
      const MatrixXd blk = C_.block(b.error_offset, b.error_offset, b.error_size, b.error_size);
      const Eigen::SelfAdjointEigenSolver<MatrixXd> be(blk, Eigen::EigenvaluesOnly);
      if (be.eigenvalues().minCoeff() < bound) negative += " " + b.name;
    }
    if (!negative.empty()) msg << "; diagonal blocks not PSD:" << negative;
    // Where the offending direction lies: blocks holding > 10 % of the eigenvector's norm².
    const Eigen::SelfAdjointEigenSolver<MatrixXd> full(C_);
    const VectorXd v = full.eigenvectors().col(0);
    msg << "; the negative direction lies in block(s):";
    for (const core::StateBlock& b : layout.blocks()) {
      const double share = v.segment(b.error_offset, b.error_size).squaredNorm();
      if (share > 0.1) msg << " " << b.name << " (" << share << ")";
    }
    throw std::runtime_error(msg.str());
  }

  /// Runs `job` — an operation on the carried covariance, its inputs captured by value — on the
  /// lane when there is one (the caller's members it may read: those the lane alone uses, such
  /// as C_, pending_, the step cache and results_' statistics), else now.
  template <class Job>
  void on_covariance(Job&& job) {
    if (lane_ != nullptr) {
      lane_->push(std::forward<Job>(job));
    } else {
      job();
    }
  }

  // Every member carried from hook to hook is in ObserverState (save(), restore()): a resumed
  // run must continue exactly as the unbroken one.
  const core::ClosedLoopSystem& system_;
  const LinCovOptions& options_;
  LinCovResults& results_;
  const core::EventTimeline& timeline_;
  const long n_;
  const long nh_;
  const long nr_;
  const bool error_coords_;
  MatrixXd C_;    ///< the carried augmented covariance (Y, or X)
  MatrixXd M_;    ///< M_x at the current reference state
  MatrixXd M_T_;  ///< the M of the carried coordinates (M_x in Y, 0 in X)
  /// M_T_ without its zeros (a 0/1 selection for the rendezvous system): the products with it
  /// in assemble() cost its nonzeros, not nh·n.
  Eigen::SparseMatrix<double> M_T_sparse_;
  StepModel start_model_;
  StepModel end_model_;  ///< kMidpoint's end of step
  /// map_changes_ when end_model_ was assembled from end_jacobians_ (−1: not since, or swapped
  /// into start_model_); before_step() then takes it as the next start's.
  long end_model_map_ = -1;
  /// kMidpoint: the Jacobians at the end of the last step and the state they are of, for the
  /// next step's start (before_step()); a cache only, not carried by a checkpoint.
  core::ContinuousJacobians end_jacobians_;
  core::ClosedLoopState end_state_;
  bool end_jacobians_valid_ = false;
  mutable MatrixXd health_scratch_;  ///< check_health()'s in-place Cholesky
  StepModel cache_model_;
  std::vector<CachedStep> cache_;
  CachedStep scratch_;
  core::ManeuverResultStats pending_;
  MatrixXd dC_;  ///< LinCovOptions::validity: the second-order covariance ΔC (carried coordinates)
  core::ManeuverResultStats dC_pending_;
  /// LinCovOptions::validity_step_every_s: the time of the next propagation step's index
  double next_step_validity_s_ = -std::numeric_limits<double>::infinity();
  // The budget (LinCovOptions::budget; not carried by a checkpoint).
  std::vector<SourceTrack> tracks_;
  MatrixXd start_F_hat_y_;   ///< F̂_ỹ at the current step's start
  long map_changes_ = 0;     ///< how many times sync_map() changed M_T
  long noise_end_map_ = -1;  ///< map_changes_ when the sources' end noise was taken
  StepModel track_model_;    ///< a source's step model (the run's F, the source's Q_c)
  CachedStep phi_only_;      ///< the run's step without its Q_d
  /// The factored shares' factors, stacked in track order (SourceTrack::factored): all are
  /// stepped, updated, re-mapped and burnt in one product.
  MatrixXd factors_;
  MatrixXd share_scratch_;                   ///< share()'s UᵀU
  std::vector<const MatrixXd*> noise_Q_c_;   ///< step_dense_shares(): the noisy dense shares' Q_c
  std::vector<MatrixXd*> noise_C_;           ///< and their C
  std::vector<const MatrixXd*> helper_Q_c_;  ///< the same, of the helper's shares
  std::vector<MatrixXd*> helper_C_;
  std::vector<SourceTrack*> dense_;    ///< after_step(): the shares stepped in full
  std::unique_ptr<JobThread> helper_;  ///< LinCovOptions::budget_threads = 2
  std::vector<int> single_pos_;  ///< after_step(): each state's index in the step's singles, or −1
  JobThread* lane_ = nullptr;    ///< use_lane(); not owned
};

}  // namespace

std::string to_string(core::JacobianSource source) {
  return source == core::JacobianSource::kAutodiff ? "autodiff" : "hand_written";
}

std::string to_string(AugmentedCoordinates coordinates) {
  return coordinates == AugmentedCoordinates::kNavigationError ? "navigation_error"
                                                               : "navigation_dispersion";
}

std::string to_string(StepEvaluation evaluation) {
  return evaluation == StepEvaluation::kMidpoint ? "midpoint" : "start";
}

namespace {

/// The results' header fields for `system` (no statistics yet).
LinCovResults empty_results(const core::ClosedLoopSystem& system, const LinCovOptions& options) {
  LinCovResults results;
  results.engine = "lincov";
  results.system_name = system.name();
  results.jacobian_source = options.jacobian_source;
  results.coordinates = options.coordinates;
  results.step_evaluation = options.step_evaluation;
  results.truth_layout = system.truth_layout();
  results.nav_layout = system.nav_layout();
  results.report_layout = system.report_layout();
  results.dv_labels = system.dv_labels();
  results.augmented_layout =
      core::StateLayout::concat({{"truth.", results.truth_layout}, {"nav.", results.nav_layout}});
  results.carried_layout = options.coordinates == AugmentedCoordinates::kNavigationError
                               ? core::StateLayout::concat({{"truth.", results.truth_layout},
                                                            {"nav_error.", results.nav_layout}})
                               : results.augmented_layout;
  return results;
}

/// Whether a run (run_lincov(), a checkpoint or its resume) steps the covariance on a lane of its
/// own (LinCovOptions::covariance_thread): a plain run on a machine of two cores or more. The
/// budget, the validity index and a step observer read the covariance between its jobs, so they
/// run without.
bool lane_used(const LinCovOptions& options) {
  return options.covariance_thread && !options.budget && !options.validity &&
         options.step_observer == nullptr && std::thread::hardware_concurrency() >= 2;
}

/// Each hook to LinCovOptions::flight_observer first (when there is one), then to LinCov's.
class TeeObserver final : public core::FlightObserver {
 public:
  TeeObserver(core::FlightObserver* first, core::FlightObserver& second)
      : first_(first), second_(second) {}
  void before_step(const core::ClosedLoopState& s, double t_end_s) override {
    if (first_ != nullptr) first_->before_step(s, t_end_s);
    second_.before_step(s, t_end_s);
  }
  void after_step(const core::ClosedLoopState& s, double t_start_s) override {
    if (first_ != nullptr) first_->after_step(s, t_start_s);
    second_.after_step(s, t_start_s);
  }
  void before_measurement(const core::ClosedLoopState& s, int sensor) override {
    if (first_ != nullptr) first_->before_measurement(s, sensor);
    second_.before_measurement(s, sensor);
  }
  void after_measurement(const core::ClosedLoopState& s, int sensor) override {
    if (first_ != nullptr) first_->after_measurement(s, sensor);
    second_.after_measurement(s, sensor);
  }
  void before_maneuver(const core::ClosedLoopState& s, int maneuver) override {
    if (first_ != nullptr) first_->before_maneuver(s, maneuver);
    second_.before_maneuver(s, maneuver);
  }
  void after_maneuver(const core::ClosedLoopState& s, int maneuver,
                      const core::ManeuverResult& result) override {
    if (first_ != nullptr) first_->after_maneuver(s, maneuver, result);
    second_.after_maneuver(s, maneuver, result);
  }
  void at_key_time(const core::ClosedLoopState& s, int key) override {
    if (first_ != nullptr) first_->at_key_time(s, key);
    second_.at_key_time(s, key);
  }
  void at_grid(const core::ClosedLoopState& s, int grid_index) override {
    if (first_ != nullptr) first_->at_grid(s, grid_index);
    second_.at_grid(s, grid_index);
  }

 private:
  core::FlightObserver* first_;
  core::FlightObserver& second_;
};

/// fly(hooks) — the flight `fly` makes, its hooks to `hooks` — with `observer`'s covariance jobs
/// on a lane of their own when lane_used(options), and LinCovOptions::flight_observer beside it;
/// every job has run when it returns.
template <class Fly>
void fly_on_lane(LinCovObserver& observer, const LinCovOptions& options, Fly fly) {
  TeeObserver hooks(options.flight_observer, observer);
  if (!lane_used(options)) {
    fly(hooks);
    return;
  }
  JobThread lane;
  observer.use_lane(&lane);
  try {
    fly(hooks);
  } catch (...) {
    // The jobs pushed before the failure are earlier in the flight: the first of them to fail
    // is the run's error, as in a run without the lane; else the flight's own.
    lane.drain();
    throw;
  }
  lane.drain();
  observer.use_lane(nullptr);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

LinCovResults run_lincov(const core::ClosedLoopSystem& system, const LinCovOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  LinCovResults results = empty_results(system, options);
  core::ClosedLoopState s = system.reference_initial_state();
  LinCovObserver observer(system, options, results);
  observer.initialize(s);
  fly_on_lane(observer, options,
              [&](core::FlightObserver& hooks) { core::fly(system, s, nullptr, hooks); });
  results.timing_s = seconds_since(t0);
  return results;
}

/// A checkpoint's content (lincov.hpp).
struct LinCovCheckpoint::State {
  LinCovOptions options;
  core::EventTimeline timeline;  ///< of the system flown to t_b
  core::ClosedLoopState s;       ///< the reference state at t_b
  LinCovResults results;         ///< up to t_b; timing_s: the time to t_b
  ObserverState observer;
};

double LinCovCheckpoint::t_s() const { return state_->s.t_s; }

const LinCovResults& LinCovCheckpoint::results() const { return state_->results; }

LinCovCheckpoint run_lincov_until(const core::ClosedLoopSystem& system, double t_branch_s,
                                  const LinCovOptions& options) {
  if (options.budget) {
    throw std::invalid_argument("LinCov: the error budget runs with run_lincov() only");
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto state = std::make_shared<LinCovCheckpoint::State>();
  state->options = options;
  state->timeline = system.timeline();
  state->results = empty_results(system, options);
  state->s = system.reference_initial_state();
  LinCovObserver observer(system, state->options, state->results);
  observer.initialize(state->s);
  fly_on_lane(observer, state->options, [&](core::FlightObserver& hooks) {
    core::fly_until(system, state->s, t_branch_s, nullptr, hooks);
  });
  state->observer = observer.save();
  state->results.timing_s = seconds_since(t0);
  return LinCovCheckpoint(std::move(state));
}

namespace {

/// resume_lincov() up to t_until_s (+∞: the end): the checks, then the flight; the state at the
/// stop into `out` (its results, reference state and engine state).
void resume(const LinCovCheckpoint& checkpoint, const core::ClosedLoopSystem& system,
            double t_until_s, LinCovCheckpoint::State& out) {
  const auto t0 = std::chrono::steady_clock::now();
  const LinCovCheckpoint::State& c = checkpoint.state();
  const auto refuse = [&](const std::string& why) {
    std::ostringstream msg;
    msg.precision(17);
    msg << "LinCov: cannot resume the checkpoint of system '" << c.results.system_name
        << "' at t = " << c.s.t_s << " s on system '" << system.name() << "': " << why;
    throw std::invalid_argument(msg.str());
  };
  const auto layout_size = [](const core::StateLayout& l) {
    return std::to_string(l.blocks().size()) + " blocks, " + std::to_string(l.error_size()) +
           " error states";
  };
  const std::pair<const char*, std::pair<const core::StateLayout*, const core::StateLayout*>>
      layouts[] = {{"truth", {&c.results.truth_layout, &system.truth_layout()}},
                   {"navigation", {&c.results.nav_layout, &system.nav_layout()}},
                   {"report", {&c.results.report_layout, &system.report_layout()}}};
  for (const auto& [what, pair] : layouts) {
    if (!(*pair.first == *pair.second)) {
      refuse(std::string("its ") + what + " layout differs (" + layout_size(*pair.second) +
             ", the checkpoint's " + layout_size(*pair.first) + ")");
    }
  }
  if (system.dv_labels() != c.results.dv_labels) refuse("its Δv labels differ");
  const std::string timeline = core::branch_mismatch(c.timeline, system.timeline(), c.s.t_s);
  if (!timeline.empty()) refuse(timeline);

  out.options = c.options;
  out.timeline = system.timeline();
  out.results = c.results;
  out.results.system_name = system.name();
  out.s = c.s;
  LinCovObserver observer(system, out.options, out.results);
  observer.restore(c.observer);
  fly_on_lane(observer, out.options, [&](core::FlightObserver& hooks) {
    core::resume_fly(system, out.s, nullptr, hooks, t_until_s);
  });
  out.observer = observer.save();
  out.results.timing_s = c.results.timing_s + seconds_since(t0);
}

}  // namespace

LinCovResults resume_lincov(const LinCovCheckpoint& checkpoint,
                            const core::ClosedLoopSystem& system) {
  LinCovCheckpoint::State end;
  resume(checkpoint, system, std::numeric_limits<double>::infinity(), end);
  return std::move(end.results);
}

LinCovCheckpoint resume_lincov_until(const LinCovCheckpoint& checkpoint,
                                     const core::ClosedLoopSystem& system, double t_branch_s) {
  auto state = std::make_shared<LinCovCheckpoint::State>();
  resume(checkpoint, system, t_branch_s, *state);
  return LinCovCheckpoint(std::move(state));
}

}  // namespace lincov_mc::lincov
