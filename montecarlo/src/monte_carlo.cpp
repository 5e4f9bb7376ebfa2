#include "lincov_mc/montecarlo/monte_carlo.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <atomic>
#include <boost/math/distributions/chi_squared.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#include "lincov_mc/core/closed_loop_driver.hpp"
#include "lincov_mc/montecarlo/random_streams.hpp"

namespace lincov_mc::montecarlo {

namespace {

using Clock = std::chrono::steady_clock;

std::vector<BlockInfo> block_infos(const core::StateLayout& layout) {
  std::vector<BlockInfo> out;
  for (const core::StateBlock& b : layout.blocks()) {
    out.push_back({b.name, b.error_offset, b.error_size});
  }
  return out;
}

/// A square-root factor F with F Fᵀ = C: Cholesky (LLT) when C is positive definite, else a
/// pivoted LDLT (a positive semi-definite C, e.g. an error source switched off) with the
/// negative rounding-level pivots clamped to zero.
/// @throws std::invalid_argument if C is not square, or not positive semi-definite.
Eigen::MatrixXd sqrt_factor(const Eigen::MatrixXd& C, const char* what, Eigen::Index n) {
  if (C.rows() != n || C.cols() != n) {
    throw std::invalid_argument(std::string(what) + " is " + std::to_string(C.rows()) + "x" +
                                std::to_string(C.cols()) + ", expected " + std::to_string(n) + "x" +
                                std::to_string(n));
  }
  if (n == 0) return Eigen::MatrixXd(0, 0);
  const Eigen::LLT<Eigen::MatrixXd> llt(C);
  if (llt.info() == Eigen::Success) return llt.matrixL();
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(C);
  const double scale = std::max(C.diagonal().cwiseAbs().maxCoeff(), 1e-300);
  Eigen::VectorXd d = ldlt.vectorD();
  for (Eigen::Index i = 0; i < n; ++i) {
    if (d(i) < -1e-12 * scale || !std::isfinite(d(i))) {
      throw std::invalid_argument(std::string(what) +
                                  " is not positive semi-definite (LDLT pivot " +
                                  std::to_string(d(i)) + ")");
    }
    d(i) = std::max(d(i), 0.0);
  }
  const Eigen::MatrixXd L = ldlt.matrixL();
  Eigen::MatrixXd F = ldlt.transpositionsP().transpose() * (L * d.cwiseSqrt().asDiagonal()).eval();
  const double err = (F * F.transpose() - C).cwiseAbs().maxCoeff();
  if (!(err <= 1e-9 * scale)) {
    throw std::invalid_argument(std::string(what) +
                                " could not be factored (reconstruction error " +
                                std::to_string(err) + ")");
  }
  return F;
}

/// The reference flight: x̄, m(x̄), r(x̄) at key times and grid points, Δv̄ at maneuvers.
struct ReferenceFlight {
  core::ClosedLoopState initial;
  ReferenceEvents events;
  std::vector<Eigen::VectorXd> key_x, key_m, key_r;
  std::vector<Eigen::VectorXd> grid_r;
};

class ReferenceObserver final : public core::FlightObserver {
 public:
  ReferenceObserver(const core::ClosedLoopSystem& system, ReferenceFlight& ref)
      : system_(system), ref_(ref) {}
  void after_maneuver(const core::ClosedLoopState& s, int maneuver,
                      const core::ManeuverResult& result) override {
    ref_.events.maneuver_names.push_back(name(system_.timeline().maneuver_names, maneuver));
    ref_.events.maneuver_t_s.push_back(s.t_s);
    ref_.events.dv_commanded.push_back(result.dv_commanded);
    ref_.events.dv_applied.push_back(result.dv_applied);
  }
  void at_key_time(const core::ClosedLoopState& s, int key) override {
    ref_.events.key_names.push_back(name(system_.timeline().key_time_names, key));
    ref_.events.key_t_s.push_back(s.t_s);
    ref_.key_x.push_back(s.x);
    ref_.key_m.push_back(system_.map_to_nav(s.x));
    ref_.key_r.push_back(system_.report_truth(s.x));
  }
  void at_grid(const core::ClosedLoopState& s, int /*grid_index*/) override {
    ref_.events.grid_t_s.push_back(s.t_s);
    ref_.grid_r.push_back(system_.report_truth(s.x));
  }

 private:
  static std::string name(const std::vector<std::string>& names, int id) {
    return id >= 0 && static_cast<std::size_t>(id) < names.size()
               ? names[static_cast<std::size_t>(id)]
               : "#" + std::to_string(id);
  }
  const core::ClosedLoopSystem& system_;
  ReferenceFlight& ref_;
};

/// A sample whose flight broke the timeline contract (a system bug, not a failed sample).
class TimelineMismatch : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

/// A non-finite truth or navigation state: the sample has failed at `t_s`.
class NonFiniteState : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Records one sample's values against the reference.
class SampleObserver final : public core::FlightObserver {
 public:
  SampleObserver(const core::ClosedLoopSystem& system, const ReferenceFlight& ref,
                 SampleRecord& record)
      : system_(system), ref_(ref), record_(record) {}

  void after_step(const core::ClosedLoopState& s, double /*t_start_s*/) override {
    if (!s.x.allFinite()) throw NonFiniteState("non-finite true state after a propagation step");
    if (!s.x_hat.allFinite() || !s.P_hat.diagonal().allFinite()) {
      throw NonFiniteState("non-finite navigation state or covariance after a propagation step");
    }
  }
  void after_measurement(const core::ClosedLoopState& s, int sensor) override {
    if (!s.x_hat.allFinite() || !s.P_hat.diagonal().allFinite()) {
      throw NonFiniteState("non-finite navigation state or covariance after an update of sensor " +
                           sensor_name(sensor));
    }
  }
  void after_maneuver(const core::ClosedLoopState& s, int /*maneuver*/,
                      const core::ManeuverResult& result) override {
    const std::size_t k = record_.maneuvers.size();
    if (k >= ref_.events.dv_commanded.size()) fail("more maneuvers");
    if (!s.x.allFinite() || !s.x_hat.allFinite() || !result.dv_commanded.allFinite() ||
        !result.dv_applied.allFinite()) {
      throw NonFiniteState("non-finite state or Δv at a maneuver");
    }
    record_.maneuvers.push_back({result.dv_commanded - ref_.events.dv_commanded[k],
                                 result.dv_applied - ref_.events.dv_applied[k]});
  }
  void at_key_time(const core::ClosedLoopState& s, int /*key*/) override {
    const std::size_t k = record_.key_times.size();
    if (k >= ref_.key_x.size()) fail("more key times");
    const core::StateLayout& truth = system_.truth_layout();
    const core::StateLayout& nav = system_.nav_layout();
    const core::StateLayout& report = system_.report_layout();
    const Eigen::VectorXd m_x = system_.map_to_nav(s.x);
    const Eigen::VectorXd r_x = system_.report_truth(s.x);
    const Eigen::VectorXd r_hat = system_.report_nav(s.x_hat);
    KeyTimeSample v;
    v.dx = truth.minus(s.x, ref_.key_x[k]);
    v.dx_hat = nav.minus(s.x_hat, ref_.key_m[k]);
    v.de = nav.minus(s.x_hat, m_x);
    v.report_dx = report.minus(r_x, ref_.key_r[k]);
    v.report_dx_hat = report.minus(r_hat, ref_.key_r[k]);
    v.report_de = report.minus(r_hat, r_x);
    record_.key_times.push_back(std::move(v));
    record_.covariances.key_P_hat.push_back(s.P_hat);
    record_.covariances.key_report_P_hat.push_back(report_P_hat(s));
  }
  void at_grid(const core::ClosedLoopState& s, int /*grid_index*/) override {
    const std::size_t k = record_.grid.size();
    if (k >= ref_.grid_r.size()) fail("more grid points");
    const core::StateLayout& report = system_.report_layout();
    const Eigen::VectorXd r_x = system_.report_truth(s.x);
    const Eigen::VectorXd r_hat = system_.report_nav(s.x_hat);
    record_.grid.push_back({report.minus(r_x, ref_.grid_r[k]), report.minus(r_hat, ref_.grid_r[k]),
                            report.minus(r_hat, r_x)});
    record_.covariances.grid_report_P_hat.push_back(report_P_hat(s));
  }

  void check_complete() const {
    if (record_.key_times.size() != ref_.key_x.size()) fail("a different number of key times");
    if (record_.maneuvers.size() != ref_.events.dv_commanded.size()) {
      fail("a different number of maneuvers");
    }
    if (record_.grid.size() != ref_.grid_r.size()) fail("a different number of grid points");
  }

 private:
  std::string sensor_name(int sensor) const {
    const auto& names = system_.timeline().sensor_names;
    return sensor >= 0 && static_cast<std::size_t>(sensor) < names.size()
               ? names[static_cast<std::size_t>(sensor)]
               : std::to_string(sensor);
  }
  /// R̂ P̂ R̂ᵀ with R̂ = ∂report_nav/∂x̂ at the sample's state.
  Eigen::MatrixXd report_P_hat(const core::ClosedLoopState& s) const {
    const Eigen::MatrixXd R =
        system_.report_jacobians(s, core::JacobianSource::kHandWritten).R_hat_xhat;
    Eigen::MatrixXd C = (R * s.P_hat) * R.transpose();
    return 0.5 * (C + C.transpose()).eval();
  }
  [[noreturn]] void fail(const char* what) const {
    throw TimelineMismatch("Monte Carlo sample " + std::to_string(record_.index) + " of system " +
                           system_.name() + " visited " + what +
                           " than the reference flight (the timeline must not depend on the "
                           "dispersions)");
  }
  const core::ClosedLoopSystem& system_;
  const ReferenceFlight& ref_;
  SampleRecord& record_;
};

/// Progress on stderr: samples done / total, rate, time left; at most one line per second.
class Progress {
 public:
  Progress(bool enabled, long total) : enabled_(enabled), total_(total), start_(Clock::now()) {}
  void tick() {
    const long done = ++done_;
    if (!enabled_) return;
    const auto now = Clock::now();
    const long long now_ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(now - start_).count();
    long long last = last_ms_.load();
    if (now_ms - last < 1000 && done != total_) return;
    if (done != total_ && !last_ms_.compare_exchange_strong(last, now_ms)) return;
    if (done == total_) last_ms_ = now_ms;
    const double elapsed = 1e-3 * static_cast<double>(now_ms);
    const double rate = elapsed > 0.0 ? static_cast<double>(done) / elapsed : 0.0;
    const double left = rate > 0.0 ? static_cast<double>(total_ - done) / rate : 0.0;
    const std::lock_guard<std::mutex> lock(mutex_);
    std::fprintf(stderr, "montecarlo: %ld/%ld samples, %.1f samples/s, %.0f s left\n", done, total_,
                 rate, left);
  }

 private:
  bool enabled_;
  long total_;
  Clock::time_point start_;
  std::atomic<long> done_{0};
  std::atomic<long long> last_ms_{-1000};
  std::mutex mutex_;
};

void require_same(bool same, const std::string& what, const MonteCarloRun& a,
                  const MonteCarloRun& b) {
  if (!same) {
    throw std::invalid_argument("merge_monte_carlo: shards [" + std::to_string(a.first_sample) +
                                ", " + std::to_string(a.end_sample) + ") and [" +
                                std::to_string(b.first_sample) + ", " +
                                std::to_string(b.end_sample) + ") differ in " + what);
  }
}

bool matrices_equal(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.size() == 0 || a == b);
}

Eigen::Index report_size(const MonteCarloRun& run) {
  return run.report_blocks.empty()
             ? 0
             : run.report_blocks.back().error_offset + run.report_blocks.back().error_size;
}

/// Calls two observers in turn (the Monte Carlo's own first).
class BothObservers final : public core::FlightObserver {
 public:
  BothObservers(core::FlightObserver& a, core::FlightObserver& b) : a_(a), b_(b) {}
  void before_step(const core::ClosedLoopState& s, double t) override {
    a_.before_step(s, t);
    b_.before_step(s, t);
  }
  void after_step(const core::ClosedLoopState& s, double t) override {
    a_.after_step(s, t);
    b_.after_step(s, t);
  }
  void before_measurement(const core::ClosedLoopState& s, int k) override {
    a_.before_measurement(s, k);
    b_.before_measurement(s, k);
  }
  void after_measurement(const core::ClosedLoopState& s, int k) override {
    a_.after_measurement(s, k);
    b_.after_measurement(s, k);
  }
  void before_maneuver(const core::ClosedLoopState& s, int k) override {
    a_.before_maneuver(s, k);
    b_.before_maneuver(s, k);
  }
  void after_maneuver(const core::ClosedLoopState& s, int k,
                      const core::ManeuverResult& r) override {
    a_.after_maneuver(s, k, r);
    b_.after_maneuver(s, k, r);
  }
  void at_key_time(const core::ClosedLoopState& s, int k) override {
    a_.at_key_time(s, k);
    b_.at_key_time(s, k);
  }
  void at_grid(const core::ClosedLoopState& s, int k) override {
    a_.at_grid(s, k);
    b_.at_grid(s, k);
  }

 private:
  core::FlightObserver& a_;
  core::FlightObserver& b_;
};

/// One slot of a block: the sample's record, or its failure.
struct Slot {
  SampleRecord record;
  bool failed = false;
  SampleFailure failure;
};

NeesRow nees_row(const std::string& block, const NeesSums& s, long n) {
  NeesRow row;
  row.block = block;
  const double N = static_cast<double>(n);
  row.mean = n > 0 ? s.nees.value() / N : 0.0;
  row.dof_total = s.dof;
  row.mean_dof = n > 0 ? static_cast<double>(s.dof) / N : 0.0;
  row.band = mean_chi2_band(static_cast<double>(s.dof), N);
  row.verdict = consistency_verdict(row.mean, row.band);
  row.beyond_threshold = s.beyond_threshold;
  return row;
}

/// NEES rows from the key-time sums; NIS rows from the counters named core::kNisSumCounterPrefix +
/// sensor with a matching core::kNisDofCounterPrefix + sensor.
ConsistencySummary reduce_consistency(const MonteCarloRun& run) {
  const RunSums& S = run.sums;
  ConsistencySummary c;
  for (std::size_t k = 0; k < S.key_times.size() && k < run.reference.key_names.size(); ++k) {
    NeesKeyTime row;
    row.name = run.reference.key_names[k];
    row.t_s = run.reference.key_t_s[k];
    row.all = nees_row("", S.key_times[k].nees, S.samples);
    for (std::size_t b = 0; b < S.key_times[k].nees_blocks.size() && b < run.nav_blocks.size();
         ++b) {
      row.blocks.push_back(
          nees_row(run.nav_blocks[b].name, S.key_times[k].nees_blocks[b], S.samples));
    }
    c.nees.push_back(std::move(row));
  }
  const std::string sum_prefix = core::kNisSumCounterPrefix;
  for (std::size_t i = 0; i < run.counter_names.size() && i < S.counters.size(); ++i) {
    const std::string& name = run.counter_names[i];
    if (name.rfind(sum_prefix, 0) != 0) continue;
    const std::string sensor = name.substr(sum_prefix.size());
    const auto dof = std::find(run.counter_names.begin(), run.counter_names.end(),
                               std::string(core::kNisDofCounterPrefix) + sensor);
    if (dof == run.counter_names.end()) continue;
    const auto j = static_cast<std::size_t>(dof - run.counter_names.begin());
    if (j >= S.counters.size()) continue;
    NisRow r;
    r.sensor = sensor;
    r.nis_sum = S.counters[i].total.value();
    r.dof_sum = S.counters[j].total.value();
    r.mean_per_dof = r.dof_sum > 0.0 ? r.nis_sum / r.dof_sum : 0.0;
    r.band = mean_chi2_band(r.dof_sum, r.dof_sum);
    r.verdict = consistency_verdict(r.mean_per_dof, r.band);
    c.nis.push_back(std::move(r));
  }
  c.diverged_samples = S.diverged;
  return c;
}

}  // namespace

bool MonteCarloRun::draws_consistent() const {
  return std::all_of(draw_check.begin(), draw_check.end(),
                     [](const DrawCheckRow& r) { return r.inside; });
}

std::vector<DrawCheckRow> check_draws(const std::string& quantity,
                                      const std::vector<BlockInfo>& blocks,
                                      const Eigen::MatrixXd& expected_cov,
                                      const Eigen::MatrixXd& sample_cov, long samples,
                                      int family_size) {
  std::vector<DrawCheckRow> rows;
  if (samples < 2) return rows;
  if (family_size <= 0) {
    family_size = 0;
    for (const BlockInfo& b : blocks) family_size += b.error_size;
  }
  const double dof = static_cast<double>(samples - 1);
  const boost::math::chi_squared chi2(dof);
  // Two-sided, 99.73 % (±3σ-equivalent) for the whole family: Bonferroni, α/(2m) in each tail.
  const double tail = 0.5 * (1.0 - kDrawCheckConfidence) / std::max(family_size, 1);
  const double lo = std::sqrt(boost::math::quantile(chi2, tail) / dof);
  const double hi = std::sqrt(boost::math::quantile(boost::math::complement(chi2, tail)) / dof);
  const double max_sigma = std::sqrt(std::max(expected_cov.diagonal().maxCoeff(), 0.0));
  for (const BlockInfo& b : blocks) {
    for (int c = 0; c < b.error_size; ++c) {
      const Eigen::Index i = b.error_offset + c;
      DrawCheckRow row;
      row.quantity = quantity;
      row.block = b.name;
      row.component = c;
      row.expected_sigma = std::sqrt(std::max(expected_cov(i, i), 0.0));
      row.sample_sigma = std::sqrt(std::max(sample_cov(i, i), 0.0));
      row.ratio_low = lo;
      row.ratio_high = hi;
      if (row.expected_sigma > 0.0) {
        const double ratio = row.sample_sigma / row.expected_sigma;
        row.inside = ratio >= lo && ratio <= hi;
      } else {
        row.inside = row.sample_sigma <= 1e-12 * std::max(max_sigma, 1.0);
      }
      rows.push_back(row);
    }
  }
  return rows;
}

RunSums zero_sums(const MonteCarloRun& run) {
  std::vector<Eigen::Index> dv_sizes;
  for (const Eigen::VectorXd& dv : run.reference.dv_commanded) dv_sizes.push_back(dv.size());
  std::vector<std::pair<Eigen::Index, Eigen::Index>> nav_blocks;
  for (const BlockInfo& b : run.nav_blocks) nav_blocks.emplace_back(b.error_offset, b.error_size);
  return RunSums::zero(run.initial_dispersion_covariance.rows(),
                       run.initial_knowledge_covariance.rows(), report_size(run),
                       run.reference.key_names.size(), dv_sizes, run.reference.grid_t_s.size(),
                       run.counter_names.size(), std::move(nav_blocks));
}

void reduce_statistics(MonteCarloRun& run) {
  const RunSums& S = run.sums;
  const long N = S.samples;
  run.counters.clear();
  for (std::size_t c = 0; c < run.counter_names.size() && c < S.counters.size(); ++c) {
    run.counters.push_back({run.counter_names[c], S.counters[c].total.value(),
                            S.counters[c].samples_with_any, S.counters[c].max});
  }
  run.consistency = reduce_consistency(run);
  const double inv_n = N > 0 ? 1.0 / static_cast<double>(N) : 0.0;
  core::EngineResults& R = run.results;
  R = core::EngineResults{};
  R.engine = "montecarlo";
  const ReferenceEvents& ev = run.reference;
  for (std::size_t k = 0; k < ev.key_names.size(); ++k) {
    core::KeyTimeResult kr;
    kr.name = ev.key_names[k];
    kr.t_s = ev.key_t_s[k];
    core::CovarianceSet& c = kr.stats;
    const KeyTimeSums& t = S.key_times[k];
    t.dx.mean_cov(N, c.mean_dx, c.D_true);
    t.dx_hat.mean_cov(N, c.mean_dx_hat, c.D_nav);
    t.de.mean_cov(N, c.mean_de, c.P_true);
    t.report_dx.mean_cov(N, c.report_mean_dx, c.report_D_true);
    t.report_dx_hat.mean_cov(N, c.report_mean_dx_hat, c.report_D_nav);
    t.report_de.mean_cov(N, c.report_mean_de, c.report_P_true);
    c.P_hat = t.P_hat.value() * inv_n;
    c.report_P_hat = t.report_P_hat.value() * inv_n;
    R.key_times.push_back(std::move(kr));
  }
  for (std::size_t k = 0; k < ev.maneuver_names.size(); ++k) {
    core::ManeuverResultStats m;
    m.name = ev.maneuver_names[k];
    m.t_s = ev.maneuver_t_s[k];
    m.dv_commanded_reference = ev.dv_commanded[k];
    m.dv_applied_reference = ev.dv_applied[k];
    S.maneuvers[k].commanded.mean_cov(N, m.dv_commanded_mean, m.dv_commanded_cov);
    S.maneuvers[k].applied.mean_cov(N, m.dv_applied_mean, m.dv_applied_cov);
    R.maneuvers.push_back(std::move(m));
  }
  for (std::size_t k = 0; k < ev.grid_t_s.size(); ++k) {
    core::GridPointResult g;
    g.t_s = ev.grid_t_s[k];
    Eigen::VectorXd unused;
    S.grid[k].report_dx.mean_cov(N, unused, g.report_D_true);
    S.grid[k].report_dx_hat.mean_cov(N, unused, g.report_D_nav);
    S.grid[k].report_de.mean_cov(N, unused, g.report_P_true);
    g.report_P_hat = S.grid[k].report_P_hat.value() * inv_n;
    R.grid.push_back(std::move(g));
  }

  Eigen::VectorXd mean0;
  Eigen::MatrixXd cov_dx0;
  Eigen::MatrixXd cov_de0;
  S.dx0.mean_cov(N, mean0, cov_dx0);
  S.de0.mean_cov(N, mean0, cov_de0);
  const Eigen::Index n = run.initial_dispersion_covariance.rows();
  const Eigen::Index nn = run.initial_knowledge_covariance.rows();
  const int family = static_cast<int>(n + nn);  // every row of both checks, one 99.73 % family
  run.draw_check = check_draws("initial_dispersion", run.truth_blocks,
                               run.initial_dispersion_covariance, cov_dx0, N, family);
  const auto knowledge = check_draws("initial_knowledge", run.nav_blocks,
                                     run.initial_knowledge_covariance, cov_de0, N, family);
  run.draw_check.insert(run.draw_check.end(), knowledge.begin(), knowledge.end());
}

MonteCarloRun run_monte_carlo(const core::ClosedLoopSystem& system,
                              const MonteCarloOptions& options) {
  const auto t_start = Clock::now();
  if (options.first_sample < 0 || options.end_sample <= options.first_sample) {
    throw std::invalid_argument(
        "run_monte_carlo: sample range [" + std::to_string(options.first_sample) + ", " +
        std::to_string(options.end_sample) + ") is empty or negative; expected 0 <= A < B");
  }
  const auto n_streams = system.noise_streams().size();
  if (n_streams >= static_cast<std::size_t>(kStreamInitialDispersion)) {
    throw std::invalid_argument("run_monte_carlo: system " + system.name() + " names " +
                                std::to_string(n_streams) +
                                " noise streams, overlapping the initial-state stream ids");
  }
  const core::StateLayout& truth = system.truth_layout();
  const core::StateLayout& nav = system.nav_layout();

  MonteCarloRun run;
  run.system = system.name();
  run.seed = options.seed;
  run.first_sample = options.first_sample;
  run.end_sample = options.end_sample;
#if defined(LINCOV_MC_STD_THREADS)
  run.threads = options.threads > 0
                    ? options.threads
                    : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
#else
  run.threads = options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
#endif
  run.truth_blocks = block_infos(truth);
  run.nav_blocks = block_infos(nav);
  run.report_blocks = block_infos(system.report_layout());
  run.dv_labels = system.dv_labels();
  run.counter_names = system.counter_names();
  run.initial_dispersion_covariance = system.initial_dispersion_covariance();
  run.initial_knowledge_covariance = system.initial_knowledge_covariance();
  const Eigen::MatrixXd L_D = sqrt_factor(run.initial_dispersion_covariance,
                                          "initial_dispersion_covariance (D0)", truth.error_size());
  const Eigen::MatrixXd L_P = sqrt_factor(run.initial_knowledge_covariance,
                                          "initial_knowledge_covariance (P0)", nav.error_size());

  // The reference: every error and noise zero.
  ReferenceFlight ref;
  ref.initial = system.reference_initial_state();
  {
    core::ClosedLoopState s = ref.initial;
    ReferenceObserver observer(system, ref);
    core::fly(system, s, nullptr, observer);
  }
  run.reference = ref.events;

  MonteCarloCheckpoint state;
  state.next_sample = options.first_sample;
  state.sums = zero_sums(run);
  if (options.resume != nullptr) {
    const MonteCarloCheckpoint& r = *options.resume;
    if (r.next_sample < options.first_sample || r.next_sample > options.end_sample ||
        !r.sums.same_shape(state.sums) ||
        r.sums.samples + static_cast<long>(r.sums.failures.size()) !=
            r.next_sample - options.first_sample) {
      throw std::invalid_argument(
          "run_monte_carlo: the resumed state does not belong to this run (its sums or its "
          "sample count do not match the system and range)");
    }
    state = r;
  }
  if (options.observer != nullptr) {
    options.observer->on_start(run);
    options.observer->at_start_state(state);
  }
  const RunSums zero = zero_sums(run);
  const long remaining = options.end_sample - state.next_sample;
  Progress progress(options.progress, remaining);
  const long block_size =
      options.block_samples > 0 ? options.block_samples : std::max<long>(16, 8L * run.threads);

  auto fly_sample = [&](long index, Slot& slot, RunSums& sums) {
    SampleRecord& record = slot.record;
    record = SampleRecord{};
    record.index = index;
    core::ClosedLoopState s = ref.initial;
    try {
      std::unique_ptr<core::RandomDraws> draws =
          options.draws_factory
              ? options.draws_factory(options.seed, index)
              : std::make_unique<SampleDraws>(options.seed, static_cast<std::uint64_t>(index));
      const Eigen::VectorXd dx0 = L_D * draws->normal(kStreamInitialDispersion, truth.error_size());
      const Eigen::VectorXd de0 = L_P * draws->normal(kStreamInitialKnowledge, nav.error_size());
      s.x = truth.plus(ref.initial.x, dx0);
      s.x_hat = nav.plus(system.map_to_nav(s.x), de0);
      record.dx0 = truth.minus(s.x, ref.initial.x);
      record.de0 = nav.minus(s.x_hat, system.map_to_nav(s.x));
      if (!record.dx0.allFinite() || !record.de0.allFinite()) {
        throw NonFiniteState("non-finite initial dispersion or knowledge error");
      }
      SampleObserver observer(system, ref, record);
      if (options.sample_observer) {
        const std::unique_ptr<core::FlightObserver> extra = options.sample_observer(index);
        BothObservers both(observer, *extra);
        core::fly(system, s, draws.get(), both);
      } else {
        core::fly(system, s, draws.get(), observer);
      }
      observer.check_complete();
      if (s.discrete.size() < static_cast<Eigen::Index>(run.counter_names.size())) {
        throw TimelineMismatch(
            system.name() + ": counter_names() lists " + std::to_string(run.counter_names.size()) +
            " counters but ClosedLoopState::discrete holds " + std::to_string(s.discrete.size()));
      }
      record.counters = s.discrete.head(static_cast<Eigen::Index>(run.counter_names.size()));
      sums.add(record);
      slot.failed = false;
    } catch (const TimelineMismatch&) {
      throw;  // a system bug, not a failed sample
    } catch (const std::exception& e) {
      slot.failed = true;
      slot.failure = {index, s.t_s, e.what()};
    }
    record.covariances = SampleCovariances{};
    progress.tick();
  };

  // Each worker adds its samples to its own exact sums; after each block they are added to the
  // run's and cleared. Exact sums: the combination order (threads) cannot change the result.
  std::vector<Slot> slots;
#if defined(LINCOV_MC_STD_THREADS)
  // ThreadSanitizer builds: the same per-sample work on std::thread workers pulling slots from an
  // atomic counter, so that every hand-off is visible to TSan (Debian's oneTBB is not
  // instrumented; docs/montecarlo.md). Results are identical: sums are exact, records per slot.
  std::vector<RunSums> parts(static_cast<std::size_t>(run.threads), zero);
#else
  tbb::enumerable_thread_specific<RunSums> local_sums(zero);
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
#endif
  std::vector<SampleRecord> block_records;
  while (state.next_sample < options.end_sample) {
    const long first = state.next_sample;
    const long end = std::min(options.end_sample, first + block_size);
    const long count = end - first;
    slots.resize(static_cast<std::size_t>(count));
#if defined(LINCOV_MC_STD_THREADS)
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(run.threads));
    std::atomic<long> next_slot{0};
    std::vector<std::thread> pool;
    for (int w = 0; w < run.threads; ++w) {
      pool.emplace_back([&, w] {
        try {
          for (long k = next_slot++; k < count; k = next_slot++) {
            fly_sample(first + k, slots[static_cast<std::size_t>(k)],
                       parts[static_cast<std::size_t>(w)]);
          }
        } catch (...) {
          errors[static_cast<std::size_t>(w)] = std::current_exception();
        }
      });
    }
    for (std::thread& t : pool) t.join();
    for (const std::exception_ptr& e : errors) {
      if (e) std::rethrow_exception(e);
    }
    for (RunSums& part : parts) {
      state.sums.add(part);
      part.clear();
    }
#else
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<long>(0, count), [&](const tbb::blocked_range<long>& r) {
        RunSums& sums = local_sums.local();
        for (long k = r.begin(); k != r.end(); ++k) {
          fly_sample(first + k, slots[static_cast<std::size_t>(k)], sums);
        }
      });
    });
    for (RunSums& part : local_sums) {
      state.sums.add(part);
      part.clear();
    }
#endif
    // In sample order: failures, kept records, the block for the observer.
    block_records.clear();
    for (Slot& slot : slots) {
      if (slot.failed) {
        state.sums.failures.push_back(slot.failure);
        continue;
      }
      if (static_cast<long>(state.kept.size()) < options.kept_samples) {
        SampleRecord kept = slot.record;
        if (static_cast<long>(state.kept.size()) >= options.kept_grid_samples) kept.grid.clear();
        state.kept.push_back(std::move(kept));
      }
      if (options.observer != nullptr) block_records.push_back(std::move(slot.record));
    }
    state.sums.sort_failures();
    state.next_sample = end;
    if (options.observer != nullptr) options.observer->after_block(block_records, state);
    if (options.max_failures >= 0 &&
        static_cast<long>(state.sums.failures.size()) > options.max_failures) {
      run.stop_reason = std::to_string(state.sums.failures.size()) +
                        " samples failed, more than --max-failures " +
                        std::to_string(options.max_failures);
      break;
    }
    if (state.next_sample < options.end_sample && options.observer != nullptr &&
        options.observer->stop_requested()) {
      run.stop_reason =
          "stopped on request (a signal) after sample " + std::to_string(state.next_sample - 1);
      break;
    }
  }
  run.next_sample = state.next_sample;
  run.complete = state.next_sample == options.end_sample && run.stop_reason.empty();
  run.sums = std::move(state.sums);
  run.samples = std::move(state.kept);
  reduce_statistics(run);
  run.timing_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  return run;
}

void merge_into(MonteCarloRun& merged, const MonteCarloRun& s, long kept_samples) {
  const MonteCarloRun& f = merged;
  if (!s.complete) {
    throw std::invalid_argument("merge_monte_carlo: shard [" + std::to_string(s.first_sample) +
                                ", " + std::to_string(s.end_sample) +
                                ") is incomplete (resume it first)");
  }
  require_same(s.system == f.system, "system", f, s);
  require_same(s.seed == f.seed, "seed", f, s);
  require_same(s.truth_blocks == f.truth_blocks && s.nav_blocks == f.nav_blocks &&
                   s.report_blocks == f.report_blocks && s.dv_labels == f.dv_labels,
               "layouts", f, s);
  require_same(matrices_equal(s.initial_dispersion_covariance, f.initial_dispersion_covariance) &&
                   matrices_equal(s.initial_knowledge_covariance, f.initial_knowledge_covariance),
               "initial covariances", f, s);
  require_same(s.reference == f.reference, "reference flight", f, s);
  require_same(s.counter_names == f.counter_names, "counters", f, s);
  require_same(s.sums.same_shape(f.sums), "the shape of their sums", f, s);
  if (s.first_sample < merged.end_sample) {
    throw std::invalid_argument(
        "merge_monte_carlo: shards [" + std::to_string(merged.first_sample) + ", " +
        std::to_string(merged.end_sample) + ") and [" + std::to_string(s.first_sample) + ", " +
        std::to_string(s.end_sample) + ") overlap");
  }
  if (s.first_sample > merged.end_sample) {
    throw std::invalid_argument("merge_monte_carlo: samples [" + std::to_string(merged.end_sample) +
                                ", " + std::to_string(s.first_sample) + ") are missing");
  }
  merged.sums.add(s.sums);
  for (const SampleRecord& r : s.samples) {
    if (static_cast<long>(merged.samples.size()) >= kept_samples) break;
    merged.samples.push_back(r);
  }
  merged.end_sample = s.end_sample;
  merged.next_sample = s.end_sample;
  merged.timing_s += s.timing_s;
  reduce_statistics(merged);
}

MonteCarloRun merge_monte_carlo(std::vector<MonteCarloRun> shards, long kept_samples) {
  if (shards.empty()) throw std::invalid_argument("merge_monte_carlo: no shards");
  std::sort(shards.begin(), shards.end(), [](const MonteCarloRun& a, const MonteCarloRun& b) {
    return a.first_sample < b.first_sample;
  });
  if (!shards.front().complete) {
    throw std::invalid_argument(
        "merge_monte_carlo: shard [" + std::to_string(shards.front().first_sample) + ", " +
        std::to_string(shards.front().end_sample) + ") is incomplete (resume it first)");
  }
  MonteCarloRun merged = std::move(shards.front());
  if (static_cast<long>(merged.samples.size()) > kept_samples) merged.samples.resize(kept_samples);
  for (std::size_t i = 1; i < shards.size(); ++i) merge_into(merged, shards[i], kept_samples);
  reduce_statistics(merged);
  return merged;
}

}  // namespace lincov_mc::montecarlo

namespace lincov_mc::montecarlo {

namespace {

bool same(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a.size() == 0 || a == b);
}
bool same(const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!same(a[i], b[i])) return false;
  }
  return true;
}

}  // namespace

bool KeyTimeSample::operator==(const KeyTimeSample& o) const {
  return same(dx, o.dx) && same(dx_hat, o.dx_hat) && same(de, o.de) &&
         same(report_dx, o.report_dx) && same(report_dx_hat, o.report_dx_hat) &&
         same(report_de, o.report_de);
}

bool ManeuverSample::operator==(const ManeuverSample& o) const {
  return same(dv_commanded, o.dv_commanded) && same(dv_applied, o.dv_applied);
}

bool GridSample::operator==(const GridSample& o) const {
  return same(report_dx, o.report_dx) && same(report_dx_hat, o.report_dx_hat) &&
         same(report_de, o.report_de);
}

bool SampleRecord::operator==(const SampleRecord& o) const {  // covariances are transient
  return index == o.index && same(dx0, o.dx0) && same(de0, o.de0) && key_times == o.key_times &&
         maneuvers == o.maneuvers && grid == o.grid && same(counters, o.counters);
}

bool ReferenceEvents::operator==(const ReferenceEvents& o) const {
  return key_names == o.key_names && key_t_s == o.key_t_s && maneuver_names == o.maneuver_names &&
         maneuver_t_s == o.maneuver_t_s && same(dv_commanded, o.dv_commanded) &&
         same(dv_applied, o.dv_applied) && grid_t_s == o.grid_t_s;
}

}  // namespace lincov_mc::montecarlo
