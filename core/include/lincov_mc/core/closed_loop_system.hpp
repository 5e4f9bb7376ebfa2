#pragma once

/// @file
/// The closed-loop system interface (docs/architecture.md; paper Sec. II).
///
/// A closed-loop system is one set of truth models and one set of flight software, wired together
/// with their event timeline. Both engines run any system behind this interface and know nothing
/// else of it:
///
/// - the Monte Carlo flies it: propagate(), measure_and_update() and maneuver() with random draws;
/// - LinCov flies it once with every error and noise zero (the same calls with `draws == nullptr`)
///   to get the reference trajectory, and along that reference asks for the Jacobians of Sec. II.B
///   (continuous_jacobians(), measurement_jacobians(), maneuver_jacobians(), nav_map_jacobian(),
///   report_jacobians()), from which it assembles Eqs. 30–38.
///
/// All Jacobians are in error coordinates of the StateLayouts (`x ⊕ δ`, `y ⊖ x`): additive for
/// vector blocks, `q = δq(δθ) ⊗ q̄` for attitude blocks. Dispersions and errors are, in both engines
/// (docs/architecture.md, "Keeping the two engines one system"):
///   δx = x ⊖ x̄,   δx̂ = x̂ ⊖ m(x̄),   δe = x̂ ⊖ m(x).
///
/// Implementations must be safe to call concurrently from several threads on distinct states
/// (all methods are const and keep no mutable state).

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "lincov_mc/core/state_layout.hpp"

namespace lincov_mc::core {

/// What an event on the timeline is.
enum class EventKind {
  kMeasurement,  ///< a discrete non-inertial measurement update (Eq. 6, 15–17); id = sensor index
  kManeuver,     ///< an impulsive correction (Eqs. 10, 18–19, 21); id = maneuver index
  kKeyTime,      ///< an output time; id = key-time index
};

/// One event. Events at the same time are processed in increasing `order`:
/// measurements (0), key times named before a maneuver (1), maneuvers (2), other key times (3).
struct Event {
  double t_s = 0.0;  ///< time on the scenario's clock [s]
  EventKind kind = EventKind::kKeyTime;
  int id = 0;     ///< index into the timeline's sensor, maneuver or key-time names
  int order = 0;  ///< tie-break at equal times (see above)
};

/// Order of events at coincident times: propagate → measurement → key "before" → maneuver → key.
inline constexpr int kOrderMeasurement = 0;
inline constexpr int kOrderKeyBefore = 1;
inline constexpr int kOrderManeuver = 2;
inline constexpr int kOrderKeyAfter = 3;

/// The event timeline shared by both engines.
struct EventTimeline {
  double duration_s = 0.0;                  ///< the run ends here [s]
  double max_step_s = 1.0;                  ///< largest propagation step between events [s]
  std::vector<Event> events;                ///< sorted by (t_s, order, id)
  std::vector<std::string> sensor_names;    ///< indexed by Event::id of measurements
  std::vector<std::string> maneuver_names;  ///< indexed by Event::id of maneuvers
  std::vector<std::string> key_time_names;  ///< indexed by Event::id of key times
  std::vector<double> output_grid_s;        ///< coarse grid for time histories [s]
};

/// Sorts events by (t_s, order, id), the one order both engines use.
void sort_events(std::vector<Event>& events);

/// The state of one closed-loop run: truth, flight software's navigation state and covariance.
struct ClosedLoopState {
  double t_s = 0.0;          ///< current time [s]
  Eigen::VectorXd x;         ///< true state x (truth_layout() value coordinates)
  Eigen::VectorXd x_hat;     ///< navigation state x̂ (nav_layout() value coordinates)
  Eigen::MatrixXd P_hat;     ///< flight computer covariance P̂ (nav error coordinates)
  Eigen::VectorXd discrete;  ///< system-owned flight-software memory (modes, latched commands)
};

/// Source of independent standard normal draws for one sample, one stream per purpose (the
/// system names its streams in noise_streams(); the Monte Carlo keys each on (seed, sample,
/// stream) so adding a stream leaves the others' draws unchanged).
class RandomDraws {
 public:
  virtual ~RandomDraws() = default;
  /// The next `n` standard normal draws of stream `stream`.
  virtual Eigen::VectorXd normal(int stream, int n) = 0;
  /// The next `out.size()` draws of stream `stream` into `out`: the values normal() would give.
  /// An implementation overrides it to draw without a heap allocation (the Monte Carlo's step
  /// loop calls it); this default copies normal()'s result.
  virtual void normal_into(int stream, Eigen::Ref<Eigen::VectorXd> out) {
    out = normal(stream, static_cast<int>(out.size()));
  }
  /// normal_into() for a caller that reads only the entries i with `needed[i] != 0` (needed has
  /// out.size() entries): the stream advances by out.size() draws all the same, so every draw
  /// keeps its index and value, and an implementation may skip computing the others (it sets them
  /// to 0). This default draws them all.
  virtual void normal_into_needed(int stream, Eigen::Ref<Eigen::VectorXd> out,
                                  const std::vector<char>& needed) {
    (void)needed;
    normal_into(stream, out);
  }
};

/// Result of one impulsive maneuver in the Monte Carlo (and on the reference).
struct ManeuverResult {
  Eigen::VectorXd dv_commanded;  ///< Δv the flight software commanded (from x̂), system's Δv frame
  Eigen::VectorXd dv_applied;    ///< Δv actually applied (with execution errors), same frame
};

/// Which Jacobians to return: the hand-written ones (default; what LinCov uses and flight
/// software would carry) or Ceres autodiff of the same model functions (a new model works before
/// its partials are derived; the two must agree to 1e-9 relative).
enum class JacobianSource { kHandWritten, kAutodiff };

/// Continuous-time partials along the reference (Eqs. 13, 22–23, 33, 36), error coordinates.
/// n = truth error size, n̂ = nav error size, n_u continuous commands, n_y inertial measurements.
struct ContinuousJacobians {
  Eigen::MatrixXd F_x;         ///< ∂f/∂x, n×n (Eq. 22)
  Eigen::MatrixXd F_u;         ///< ∂f/∂û, n×n_u (Eq. 22)
  Eigen::MatrixXd G_hat_xhat;  ///< ∂ĝ/∂x̂, n_u×n̂ (Eq. 20)
  Eigen::MatrixXd F_hat_xhat;  ///< ∂f̂/∂x̂, n̂×n̂ (Eq. 23)
  Eigen::MatrixXd F_hat_u;     ///< ∂f̂/∂û, n̂×n_u (Eq. 23)
  Eigen::MatrixXd F_hat_y;     ///< ∂f̂/∂ỹ, n̂×n_y (Eq. 23)
  Eigen::MatrixXd C_x;         ///< ∂c/∂x, n_y×n (Eq. 4)
  Eigen::MatrixXd S_w;         ///< truth process-noise PSD, n×n (Eq. 3)
  Eigen::MatrixXd S_eta;       ///< truth inertial-measurement noise PSD, n_y×n_y (Eq. 7)
  Eigen::MatrixXd C_hat_xhat;  ///< flight model ∂ĉ/∂x̂, n_y×n̂ (Eq. 13)
  Eigen::MatrixXd S_hat_w;     ///< flight computer's process-noise PSD, n̂×n̂ (Eq. 13)
  Eigen::MatrixXd S_hat_eta;   ///< flight computer's inertial noise PSD, n_y×n_y (Eq. 13)
};

/// The truth's continuous noise along the reference: ContinuousJacobians::S_w and S_eta.
struct ContinuousNoise {
  Eigen::MatrixXd S_w;    ///< n×n
  Eigen::MatrixXd S_eta;  ///< n_y×n_y
};

/// Partials of one discrete measurement along the reference (Eqs. 6, 16–17, 25, 34).
struct MeasurementJacobians {
  Eigen::MatrixXd H_x;         ///< ∂h/∂x, n_z×n (truth measurement model)
  Eigen::MatrixXd H_hat_xhat;  ///< ∂ĥ/∂x̂, n_z×n̂ (flight model)
  Eigen::MatrixXd R_nu;        ///< truth measurement noise covariance, n_z×n_z (Eq. 9)
  Eigen::MatrixXd R_hat_nu;    ///< flight computer's measurement covariance, n_z×n_z
  Eigen::MatrixXd K_hat;       ///< the flight software's gain at this update from the
                               ///< reference P̂⁻ (Eq. 17), n̂×n_z
};

/// Partials of one impulsive correction along the reference (Eqs. 10, 18–19, 26–28, 35).
struct ManeuverJacobians {
  Eigen::MatrixXd D_x;              ///< ∂d/∂x, n×n (Eq. 26)
  Eigen::MatrixXd D_du;             ///< ∂d/∂Δû, n×n_Δu (Eq. 26)
  Eigen::MatrixXd DeltaG_hat_xhat;  ///< ∂Δĝ/∂x̂, n_Δu×n̂ (Eq. 21)
  Eigen::MatrixXd D_hat_xhat;       ///< ∂d̂/∂x̂, n̂×n̂ (Eq. 27)
  Eigen::MatrixXd D_hat_du;         ///< ∂d̂/∂Δû, n̂×n_Δu (Eq. 27)
  Eigen::MatrixXd D_hat_dy;         ///< ∂d̂/∂Δỹ, n̂×n_Δy (Eq. 27)
  Eigen::MatrixXd DeltaC_x;         ///< ∂Δc/∂x, n_Δy×n (Eq. 27)
  Eigen::MatrixXd S_dw;             ///< truth correction noise covariance, n×n (Eq. 11)
  Eigen::MatrixXd S_deta;           ///< discrete inertial measurement noise, n_Δy×n_Δy (Eq. 8)
  /// Δv dispersions in the system's Δv frame: δΔv_com = dv_com_xhat δx̂ (= ΔĜ_x̂ mapped to the
  /// report frame), δΔv_app = dv_app_x δx + dv_app_xhat δx̂ + noise of covariance dv_app_noise.
  Eigen::MatrixXd dv_com_xhat;   ///< 3×n̂ (or n_dv×n̂)
  Eigen::MatrixXd dv_app_x;      ///< n_dv×n
  Eigen::MatrixXd dv_app_xhat;   ///< n_dv×n̂
  Eigen::MatrixXd dv_app_noise;  ///< n_dv×n_dv
};

/// Jacobians of the report quantities (derived quantities an analyst reads, e.g. relative
/// position in LVLH) along the reference.
struct ReportJacobians {
  Eigen::MatrixXd R_x;         ///< ∂report_truth/∂x, n_r×n
  Eigen::MatrixXd R_hat_xhat;  ///< ∂report_nav/∂x̂, n_r×n̂
};

/// The quantity a second-order term is quadratic in (LinCov's validity index, docs/validity.md).
enum class SecondOrderArgument {
  kTruthDispersion,       ///< δx = x ⊖ x̄, truth error coordinates (covariance D_true)
  kNavigationDispersion,  ///< δx̂ = x̂ ⊖ m(x̄), navigation error coordinates (D_nav)
  kNavigationError,       ///< δe = x̂ ⊖ m(x), navigation error coordinates (P_true)
  /// An EKF's update: ĥ and its Jacobian evaluated at x̂ = x̂̄ ⊕ δx̂ against LinCov's at x̂̄; the
  /// term is δx̂ᵀ H δe + ½ δeᵀ H δe (the Jacobian's change over the navigation dispersion
  /// applied to the navigation error, and the EKF's own second-order residual), H over x̂.
  kEkfUpdate,
};

/// Second derivatives of a measurement or a Δv command along the reference: the term
/// ½ δᵀ H_i δ of output component i, δ the `argument` restricted to the error indices `active`
/// (increasing); hessians[i] is |active|×|active| and symmetric (core/hessian.hpp).
struct SecondOrderTerms {
  SecondOrderArgument argument = SecondOrderArgument::kTruthDispersion;
  std::vector<int> active;
  std::vector<Eigen::MatrixXd> hessians;
};

/// Standard deviations of the three arguments at an event (diagonals of D_true, D_nav, P_true),
/// from which a system takes its difference steps.
struct ArgumentSigmas {
  Eigen::VectorXd dx;      ///< n
  Eigen::VectorXd dx_hat;  ///< n̂
  Eigen::VectorXd de;      ///< n̂
};

/// The closed-loop system interface. See the file comment.
/// Counter-name prefixes of the NIS sums (ClosedLoopSystem::counter_names).
inline constexpr const char* kNisSumCounterPrefix = "nis_sum.";
inline constexpr const char* kNisDofCounterPrefix = "nis_dof.";

class ClosedLoopSystem {
 public:
  virtual ~ClosedLoopSystem() = default;

  /// A short name ("translational_3dof", "rendezvous_6dof").
  virtual std::string name() const = 0;

  // --- Structure -------------------------------------------------------------------------------
  /// Layout of the true state x (Eq. 43).
  virtual const StateLayout& truth_layout() const = 0;
  /// Layout of the navigation state x̂ (Eq. 81).
  virtual const StateLayout& nav_layout() const = 0;
  /// Layout of the report quantities (error coordinates are what statistics are taken of).
  virtual const StateLayout& report_layout() const = 0;
  /// The event timeline (measurements, maneuvers, key times).
  virtual const EventTimeline& timeline() const = 0;
  /// Names of the random streams the system draws from, indexed by RandomDraws stream id.
  virtual std::vector<std::string> noise_streams() const = 0;
  /// Names of the event counters the system keeps in ClosedLoopState::discrete: entry i of
  /// `discrete` (i < the returned size) counts the events of that name over a flight, e.g. the
  /// measurements its residual gate rejected. The Monte Carlo reports them per sample and in
  /// total (docs/montecarlo.md). Counters named kNisSumCounterPrefix + sensor and
  /// kNisDofCounterPrefix + sensor (Σ νᵀS⁻¹ν and Σ dim ν over that sensor's updates) give the
  /// Monte Carlo's NIS check (montecarlo/consistency.hpp). Default: none.
  virtual std::vector<std::string> counter_names() const { return {}; }
  /// Labels of the Δv components reported per maneuver (e.g. LVLH downrange, crosstrack,
  /// altitude).
  virtual std::vector<std::string> dv_labels() const = 0;

  // --- Initial conditions (docs/architecture.md, "Keeping the two engines one system") ------
  /// The reference initial state: x̄(0), x̂ = m(x̄(0)), P̂(0) as the flight computer has it.
  virtual ClosedLoopState reference_initial_state() const = 0;
  /// D₀: covariance of the initial true dispersions δx₀ (truth error coordinates).
  virtual Eigen::MatrixXd initial_dispersion_covariance() const = 0;
  /// Covariance of the initial navigation knowledge errors δe₀ (nav error coordinates), drawn
  /// independently of δx₀: x̂₀ = m(x₀) ⊕ δe₀, so C_A(0) = [[D₀, D₀M_xᵀ], [M_x D₀, M_x D₀ M_xᵀ +
  /// P₀]].
  virtual Eigen::MatrixXd initial_knowledge_covariance() const = 0;

  // --- Flying it (Monte Carlo, and the reference with draws == nullptr) -------------------------
  /// Propagates truth, navigation state and P̂ from s.t_s to t_end_s with no event in between
  /// (t_end_s − s.t_s ≤ timeline().max_step_s). With `draws`, process and inertial-sensor noise
  /// enter as their exact discrete equivalents over the step; without, every noise is zero.
  virtual void propagate(ClosedLoopState& s, double t_end_s, RandomDraws* draws) const = 0;
  /// Takes sensor `sensor`'s measurement of the truth (with noise from `draws`, none if null)
  /// and updates x̂ and P̂ (Eqs. 15–17, Joseph form).
  virtual void measure_and_update(ClosedLoopState& s, int sensor, RandomDraws* draws) const = 0;
  /// Computes maneuver `maneuver`'s command from x̂ (Eq. 21), applies it with execution errors to
  /// the truth (Eq. 10) and corrects x̂ and P̂ (Eqs. 18–19).
  virtual ManeuverResult maneuver(ClosedLoopState& s, int maneuver, RandomDraws* draws) const = 0;
  /// m(x): the navigation state's true value (Eq. 14).
  virtual Eigen::VectorXd map_to_nav(const Eigen::VectorXd& x) const = 0;
  /// Report quantities computed from the truth, and the same computed from a navigation state
  /// (report_nav(m(x)) == report_truth(x)).
  virtual Eigen::VectorXd report_truth(const Eigen::VectorXd& x) const = 0;
  virtual Eigen::VectorXd report_nav(const Eigen::VectorXd& x_hat) const = 0;

  // --- Linearizing it (LinCov, along the reference state `ref`) ---------------------------------
  virtual ContinuousJacobians continuous_jacobians(const ClosedLoopState& ref,
                                                   JacobianSource source) const = 0;
  virtual MeasurementJacobians measurement_jacobians(const ClosedLoopState& ref, int sensor,
                                                     JacobianSource source) const = 0;
  virtual ManeuverJacobians maneuver_jacobians(const ClosedLoopState& ref, int maneuver,
                                               JacobianSource source) const = 0;
  /// M_x = ∂m/∂x (Eq. 42), n̂×n.
  virtual Eigen::MatrixXd nav_map_jacobian(const ClosedLoopState& ref,
                                           JacobianSource source) const = 0;
  virtual ReportJacobians report_jacobians(const ClosedLoopState& ref,
                                           JacobianSource source) const = 0;

  // --- Error sources (LinCov's error budget, docs/budget.md) -----------------------------------
  /// The groups the system's input errors fall into, in a fixed order: every truth error and
  /// noise (initial dispersion and knowledge, each sensor's and actuator's errors, disturbances,
  /// environment) belongs to exactly one. Default: none (no budget for this system).
  virtual std::vector<std::string> error_sources() const { return {}; }
  /// This system with every truth error and noise outside source `group` zero and its flight
  /// software unchanged: the same models, parameters and P̂₀, so on the reference the same gains,
  /// gates and decisions. Its truth inputs (initial_dispersion_covariance(),
  /// initial_knowledge_covariance(), S_w, S_η, R_ν, S_Δw, S_Δη, dv_app_noise) are that group's
  /// share of this system's; summed over the groups they are this system's.
  /// @throws std::out_of_range if `group` is not an index of error_sources().
  virtual std::unique_ptr<ClosedLoopSystem> only_source(int group) const {
    throw std::out_of_range("system '" + name() + "' has no error source " + std::to_string(group));
  }
  /// S_w and S_η of continuous_jacobians() at `ref` (what the budget asks of every source
  /// system at every step). Default: from continuous_jacobians(); override when cheaper.
  virtual ContinuousNoise continuous_noise(const ClosedLoopState& ref) const {
    ContinuousJacobians J = continuous_jacobians(ref, JacobianSource::kHandWritten);
    return {std::move(J.S_w), std::move(J.S_eta)};
  }
  /// R_ν of measurement_jacobians() at `ref`. Default: from measurement_jacobians().
  virtual Eigen::MatrixXd measurement_noise(const ClosedLoopState& ref, int sensor) const {
    return measurement_jacobians(ref, sensor, JacobianSource::kHandWritten).R_nu;
  }

  // --- Where the linearization is not to be trusted (docs/validity.md) ------------------------
  /// The second-order term of sensor `sensor`'s measurement as its filter sees it: in the
  /// navigation error for a filter that evaluates ĥ at x̂ (EKF), in the dispersion for one that
  /// evaluates it at the reference. Output components are those of MeasurementJacobians::R_nu.
  /// Default: none (no index for this system).
  virtual std::optional<SecondOrderTerms> measurement_second_order(
      const ClosedLoopState& /*ref*/, int /*sensor*/, const ArgumentSigmas& /*sigma*/) const {
    return std::nullopt;
  }
  /// The second-order term of maneuver `maneuver`'s commanded Δv (Eq. 21) in the navigation
  /// dispersion, components as ManeuverJacobians::dv_com_xhat's rows. Default: none.
  virtual std::optional<SecondOrderTerms> maneuver_second_order(
      const ClosedLoopState& /*ref*/, int /*maneuver*/, const ArgumentSigmas& /*sigma*/) const {
    return std::nullopt;
  }
  /// The second-order term of the truth's closed-loop error rate (the rows of
  /// ContinuousJacobians::F_x: the rate of δx with the flight software's continuous commands
  /// reading the dispersed truth, x̂ held) in the truth dispersion δx (kTruthDispersion);
  /// components those of the truth's error state. Default: none.
  virtual std::optional<SecondOrderTerms> propagation_second_order(
      const ClosedLoopState& /*ref*/, const ArgumentSigmas& /*sigma*/) const {
    return std::nullopt;
  }
};

}  // namespace lincov_mc::core
