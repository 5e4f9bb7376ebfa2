#include "lincov_mc/lincov/lincov.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCore>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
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

/// One error source of a budget (LinCovOptions::budget): the system with only its truth inputs,
/// its share of the carried covariance, its noise PSD of the current step and its step cache.
struct SourceTrack {
  std::unique_ptr<core::ClosedLoopSystem> system;
  MatrixXd C;
  MatrixXd Q_c;  ///< the step's noise PSD in the carried coordinates (start, or the average)
  StepCache cache;
  core::ManeuverResultStats pending;
};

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

  /// One track per error source, from the source system's own D₀ and P₀ (the drawn ones).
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
      t.C = initial_carried(D0, P0, dM);
      tracks_.push_back(std::move(t));
      SourceShare share;
      share.engine = "lincov";
      share.name = names[g];
      results_.budget.push_back(std::move(share));
    }
  }

  /// The carried state, for a checkpoint (run_lincov_until()).
  ObserverState save() const {
    return {
        C_,     M_,       M_T_,     M_T_sparse_, start_model_, end_model_,           cache_model_,
        cache_, scratch_, pending_, dC_,         dC_pending_,  next_step_validity_s_};
  }

  /// Continues from a checkpoint's carried state instead of initialize() (resume_lincov()).
  void restore(const ObserverState& o) {
    C_ = o.C;
    M_ = o.M;
    M_T_ = o.M_T;
    M_T_sparse_ = o.M_T_sparse;
    start_model_ = o.start_model;
    end_model_ = o.end_model;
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
    if (end_jacobians_valid_ && same_state(s, end_state_)) {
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
    for (SourceTrack& t : tracks_) source_noise(t, s, start_F_hat_y_, t.Q_c);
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
      const StepModel& end = end_model_;
      start_model_.F = 0.5 * (start_model_.F + end.F);
      start_model_.Q_c = 0.5 * (start_model_.Q_c + end.Q_c);
      for (SourceTrack& t : tracks_) {
        source_noise(t, s, end_jacobians_.F_hat_y, noise_scratch_);
        t.Q_c = 0.5 * (t.Q_c + noise_scratch_);
      }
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
      for (SourceTrack& t : tracks_) {
        propagate(phi_only_, t.C);
        if (t.Q_c.isZero(0.0)) continue;
        if (options_.exploit_structure) {
          // The run's own series, replayed on the source's Q_c: the shares' Q_d sum to the
          // run's to round-off (core::step_noise()).
          t.C += core::step_noise(d.structured, t.Q_c);
        } else {
          track_model_.F = start_model_.F;
          track_model_.Q_c = t.Q_c;
          t.C += discretize_in(track_model_, dt, t.cache, results_.budget_exponentials).Q_d;
        }
      }
    }
    ++results_.steps;
    if (options_.health_check_every_steps > 0 &&
        results_.steps % options_.health_check_every_steps == 0) {
      check_health(s.t_s, "propagation step");
    }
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
    update(C_, L, J.K_hat, J.R_nu);
    if (options_.validity) update(dC_, L, J.K_hat, R_second);
    check_health(s.t_s, "after measurement '" + name_of(timeline_.sensor_names, sensor) + "'");
    for (SourceTrack& t : tracks_) {
      const MatrixXd R = t.system->measurement_noise(s, sensor);
      expect_size(R, nz, nz, "only_source().measurement_noise()", "R_nu", "n_z x n_z");
      update(t.C, L, J.K_hat, R);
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
    pending_.name = name_of(timeline_.maneuver_names, maneuver);
    pending_.t_s = s.t_s;
    pending_.dv_commanded_cov = (L_com * C_) * L_com.transpose();
    core::symmetrize(pending_.dv_commanded_cov);
    pending_.dv_applied_cov = (L_app * C_) * L_app.transpose() + J.dv_app_noise;
    core::symmetrize(pending_.dv_applied_cov);
    pending_.dv_commanded_mean = VectorXd::Zero(ndv);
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
    pending_.dv_applied_mean = VectorXd::Zero(ndv);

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
    const auto apply = [&](MatrixXd& C, const MatrixXd& S_dw, const MatrixXd& S_deta) {
      C = (D * C) * D.transpose() + (Nm * S_dw) * Nm.transpose();
      C.bottomRightCorner(nh_, nh_) += (J.D_hat_dy * S_deta) * J.D_hat_dy.transpose();
      core::symmetrize(C);
    };
    for (SourceTrack& t : tracks_) {
      // The source's Δv dispersions before the burn, then the burn with its noise alone.
      const core::ManeuverJacobians Jg =
          t.system->maneuver_jacobians(s, maneuver, core::JacobianSource::kHandWritten);
      const char* src = "only_source().maneuver_jacobians()";
      expect_size(Jg.S_dw, n_, n_, src, "S_dw", "n x n");
      expect_size(Jg.S_deta, ndy, ndy, src, "S_deta", "n_dy x n_dy");
      expect_size(Jg.dv_app_noise, ndv, ndv, src, "dv_app_noise", "n_dv x n_dv");
      t.pending.name = pending_.name;
      t.pending.t_s = s.t_s;
      t.pending.dv_commanded_cov = (L_com * t.C) * L_com.transpose();
      core::symmetrize(t.pending.dv_commanded_cov);
      t.pending.dv_applied_cov = (L_app * t.C) * L_app.transpose() + Jg.dv_app_noise;
      core::symmetrize(t.pending.dv_applied_cov);
      t.pending.dv_commanded_mean = VectorXd::Zero(ndv);
      t.pending.dv_applied_mean = VectorXd::Zero(ndv);
      apply(t.C, Jg.S_dw, Jg.S_deta);
    }
    if (options_.validity) {
      // δΔv_com += δu; δΔv_app += A_u δu with A_u from dv_app_xhat = A_u ΔĜ (least squares:
      // exact when ΔĜ has full row rank); the state: truth D_Δu δu, carried nav (D̂_Δu − M_T D_Δu)
      // δu.
      const MatrixXd A_u = J.DeltaG_hat_xhat.transpose()
                               .completeOrthogonalDecomposition()
                               .solve(J.dv_app_xhat.transpose())
                               .transpose();
      dC_pending_.name = pending_.name;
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
    apply(C_, J.S_dw, J.S_deta);
    check_health(s.t_s, "after maneuver '" + pending_.name + "'");
  }

  void after_maneuver(const core::ClosedLoopState& /*s*/, int /*maneuver*/,
                      const core::ManeuverResult& result) override {
    pending_.dv_commanded_reference = result.dv_commanded;
    pending_.dv_applied_reference = result.dv_applied;
    results_.maneuvers.push_back(pending_);
    pending_ = {};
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
    check_health(s.t_s, "key time '" + name + "'");
    core::KeyTimeResult kt;
    kt.name = name;
    kt.t_s = s.t_s;
    const core::ReportJacobians R = report_jacobians(s);
    kt.stats = outputs(s, C_, R);
    results_.key_times.push_back(kt);
    if (options_.validity) {
      core::KeyTimeResult second = kt;
      second.stats = outputs(s, dC_, R);
      results_.second_order.key_times.push_back(std::move(second));
    }
    if (!tracks_.empty()) {
      MatrixXd sum = MatrixXd::Zero(C_.rows(), C_.cols());
      for (std::size_t g = 0; g < tracks_.size(); ++g) {
        sum += tracks_[g].C;
        kt.stats = outputs(s, tracks_[g].C, R);
        results_.budget[g].key_times.push_back(kt);
      }
      results_.budget_closure.push_back(closure(sum));
    }
    if (options_.keep_augmented) {
      AugmentedSnapshot snap;
      snap.name = name;
      snap.t_s = s.t_s;
      snap.carried = C_;
      // X = T⁻¹ Y with T⁻¹ = [[I, 0], [M_T, I]].
      MatrixXd Tinv = MatrixXd::Identity(n_ + nh_, n_ + nh_);
      Tinv.bottomLeftCorner(nh_, n_) = M_T_;
      snap.C_A = (Tinv * C_) * Tinv.transpose();
      core::symmetrize(snap.C_A);
      results_.augmented.push_back(std::move(snap));
    }
  }

  void at_grid(const core::ClosedLoopState& s, int /*grid_index*/) override {
    if (!options_.keep_grid) return;
    sync_map(s);
    const core::ReportJacobians R = report_jacobians(s);
    const auto point = [&](const MatrixXd& C) {
      core::CovarianceSet c = outputs(s, C, R);
      core::GridPointResult g;
      g.t_s = s.t_s;
      g.report_D_true = std::move(c.report_D_true);
      g.report_D_nav = std::move(c.report_D_nav);
      g.report_P_true = std::move(c.report_P_true);
      g.report_P_hat = std::move(c.report_P_hat);
      return g;
    };
    results_.grid.push_back(point(C_));
    if (options_.validity) results_.second_order.grid.push_back(point(dC_));
    for (std::size_t g = 0; g < tracks_.size(); ++g) {
      results_.budget[g].grid.push_back(point(tracks_[g].C));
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
    C_ = (T * C_) * T.transpose();
    core::symmetrize(C_);
    for (SourceTrack& t : tracks_) {
      t.C = (T * t.C) * T.transpose();
      core::symmetrize(t.C);
    }
    if (options_.validity) {
      dC_ = (T * dC_) * T.transpose();
      core::symmetrize(dC_);
    }
    M_T_ = M_;
    M_T_sparse_ = M_T_.sparseView();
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
  void source_noise(const SourceTrack& t, const core::ClosedLoopState& s, const MatrixXd& F_hat_y,
                    MatrixXd& Q_c) const {
    const core::ContinuousNoise w = t.system->continuous_noise(s);
    const char* where = "only_source().continuous_noise()";
    expect_size(w.S_w, n_, n_, where, "S_w", "n x n");
    expect_size(w.S_eta, F_hat_y.cols(), F_hat_y.cols(), where, "S_eta", "n_y x n_y");
    if (w.S_w.isZero(0.0) && w.S_eta.isZero(0.0)) {
      Q_c.setZero(n_ + nh_, n_ + nh_);  // most sources have no continuous noise
      return;
    }
    assemble_noise(F_hat_y, w.S_w, w.S_eta, Q_c);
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

  void exponentiate(const StepModel& m, double dt, CachedStep& out) const {
    if (options_.exploit_structure) {
      discretize_structured(m.F, m.Q_c, dt, out.structured, options_.budget);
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

  /// D_true, D_nav, P_true (Eqs. 39–42), P̂ and the report versions at the reference state s,
  /// from the carried covariance C (the run's, or a source's share).
  core::CovarianceSet outputs(const core::ClosedLoopState& s, const MatrixXd& C,
                              const core::ReportJacobians& R) const {
    core::CovarianceSet c;
    c.D_true = C.topLeftCorner(n_, n_);
    // δx̂ = Y₂ + M_T Y₁; δe = Y₂ + (M_T − M_x) Y₁.
    MatrixXd L_nav(nh_, n_ + nh_);
    L_nav << M_T_, MatrixXd::Identity(nh_, nh_);
    c.D_nav = (L_nav * C) * L_nav.transpose();
    core::symmetrize(c.D_nav);
    if (error_coords_) {
      c.P_true = C.bottomRightCorner(nh_, nh_);  // M_T == M_x after sync_map()
    } else {
      MatrixXd L_err(nh_, n_ + nh_);
      L_err << M_T_ - M_, MatrixXd::Identity(nh_, nh_);  // Eq. 42: [−M_x I]
      c.P_true = (L_err * C) * L_err.transpose();
      core::symmetrize(c.P_true);
    }
    expect_size(s.P_hat, nh_, nh_, "reference state", "P_hat", "nav n x nav n");
    c.P_hat = s.P_hat;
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
  MatrixXd start_F_hat_y_;  ///< F̂_ỹ at the current step's start
  MatrixXd noise_scratch_;
  StepModel track_model_;  ///< a source's step model (the run's F, the source's Q_c)
  CachedStep phi_only_;    ///< the run's step without its Q_d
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
  core::fly(system, s, nullptr, observer);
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
  core::fly_until(system, state->s, t_branch_s, nullptr, observer);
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
  core::resume_fly(system, out.s, nullptr, observer, t_until_s);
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
