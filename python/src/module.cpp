// lincov_mc._core: the Python binding of the command flows (docs/python.md). It calls what the
// command line calls — load_scenario (with overrides), make_system, run_lincov,
// run_monte_carlo(_in_folder), compare, run_plan — so its numbers are the CLI's to the bit.
// Every run releases the GIL; bad input raises lincov_mc.InputError (file, line, key).

#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/eval.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli_values.hpp"
#include "lincov_mc/core/input_error.hpp"
#include "lincov_mc/core/output_folder.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/core/statistic.hpp"
#include "lincov_mc/core/version.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/lincov/lincov_output.hpp"
#include "lincov_mc/montecarlo/monte_carlo.hpp"
#include "lincov_mc/montecarlo/montecarlo_json.hpp"
#include "lincov_mc/montecarlo/run_folder.hpp"
#include "lincov_mc/montecarlo/sample_store.hpp"
#include "lincov_mc/studies/planning.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/validation/comparison.hpp"
#include "lincov_mc/validation/comparison_json.hpp"
#include "lincov_mc/validation/report.hpp"
#include "outputs.hpp"
#include "run_settings.hpp"
#include "system_factory.hpp"

namespace py = pybind11;
namespace core = lincov_mc::core;
namespace systems = lincov_mc::systems;
namespace app = lincov_mc::app;
namespace mc = lincov_mc::montecarlo;
namespace lc = lincov_mc::lincov;
namespace studies = lincov_mc::studies;
namespace val = lincov_mc::validation;

namespace {

// ---------------------------------------------------------------------------------------------
// The exception

py::object& input_error_class() {
  static py::object* cls = nullptr;  // created once at import, never freed (interpreter-wide)
  if (cls == nullptr) {
    py::dict scope;
    scope["__builtins__"] = py::module_::import("builtins");
    py::exec(R"(
class InputError(ValueError):
    """Bad input: a scenario file, an override or an argument. str(e) is the command line's
    one-line message; file, line, column, key, expected, found and message its parts
    (line and column 0: not known; file "command line" for an argument)."""
    def __init__(self, text, file, line, column, key, expected, found, message):
        super().__init__(text)
        self.file, self.line, self.column, self.key = file, line, column, key
        self.expected, self.found, self.message = expected, found, message
InputError.__module__ = "lincov_mc"
)",
             scope);
    cls = new py::object(scope["InputError"]);
  }
  return *cls;
}

// ---------------------------------------------------------------------------------------------
// Scenarios

/// A loaded and validated scenario, with what it was loaded with.
struct Scenario {
  std::filesystem::path path;
  std::vector<core::ScenarioOverride> overrides;  ///< in the order given
  int study_index = -1;
  core::Scenario scenario;
};

Scenario load(const std::filesystem::path& path, const std::optional<py::dict>& overrides,
              const std::optional<int>& study_index) {
  Scenario s;
  s.path = path;
  if (overrides) {
    for (const auto& [k, v] : *overrides) {
      if (py::isinstance<py::bool_>(v) ||
          !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v))) {
        const std::string key = py::str(k);
        throw core::InputError({path.string(), 0, 0}, key, "a number",
                               std::string(py::str(py::repr(v))),
                               "override of key '" + key + "': expected a number, found " +
                                   std::string(py::str(py::repr(v))));
      }
      s.overrides.push_back({py::str(k), v.cast<double>()});
    }
  }
  py::gil_scoped_release release;
  core::Scenario base = systems::load_scenario(path, s.overrides);
  if (study_index) {
    s.study_index = app::parse_study_index(std::to_string(*study_index), base);
    std::vector<core::ScenarioOverride> with = s.overrides;
    with.push_back({base.study->key, base.study->values[static_cast<std::size_t>(s.study_index)]});
    base = systems::load_scenario(path, with);
  }
  s.scenario = std::move(base);
  return s;
}

std::optional<core::FilterMode> parse_filter(const std::optional<std::string>& text) {
  if (!text) return std::nullopt;
  if (*text == "ekf") return core::FilterMode::kEkf;
  if (*text == "reference") return core::FilterMode::kReference;
  if (*text == "iekf") return core::FilterMode::kIekf;
  throw app::bad_option("filter", "\"ekf\", \"reference\" or \"iekf\"", "\"" + *text + "\"");
}

/// The checked settings of a run and the system they build.
struct Run {
  app::RunSettings settings;
  app::SystemRequest request;
};

Run checked_run(const Scenario& s, const std::optional<std::string>& filter, double error_scale,
                bool autodiff, bool validity) {
  Run r;
  r.request.filter = parse_filter(filter);
  r.request.error_scale = app::check_error_scale(fmt::format("{}", error_scale), s.scenario);
  r.settings = {filter.value_or(""), r.request.error_scale, s.study_index, autodiff, validity};
  return r;
}

lc::LinCovOptions lincov_options(bool autodiff, bool validity) {
  lc::LinCovOptions o;
  o.jacobian_source =
      autodiff ? core::JacobianSource::kAutodiff : core::JacobianSource::kHandWritten;
  o.validity = validity;
  return o;
}

py::object json_object(const std::string& text) {
  return py::module_::import("json").attr("loads")(text);
}

// ---------------------------------------------------------------------------------------------
// Results: the common EngineResults, addressed by matrix, key-time and block names

struct Block {
  std::string name;
  int offset = 0;
  int size = 0;
};

struct Layouts {
  std::vector<Block> truth, nav, report;
  std::vector<std::string> dv_labels;
};

std::vector<Block> blocks_of(const core::StateLayout& l) {
  std::vector<Block> out;
  for (const core::StateBlock& b : l.blocks())
    out.push_back({b.name, b.error_offset, b.error_size});
  return out;
}

std::vector<Block> blocks_of(const std::vector<mc::BlockInfo>& l) {
  std::vector<Block> out;
  for (const mc::BlockInfo& b : l) out.push_back({b.name, b.error_offset, b.error_size});
  return out;
}

/// What every engine's results answer (the Python class Results).
class Results {
 public:
  Results(std::shared_ptr<const core::EngineResults> r, Layouts l)
      : r_(std::move(r)), l_(std::move(l)) {}
  virtual ~Results() = default;

  const core::EngineResults& results() const { return *r_; }
  std::string engine() const { return r_->engine; }

  std::vector<std::string> key_times() const { return names_of(r_->key_times); }
  Eigen::VectorXd key_time_t_s() const { return times_of(r_->key_times); }

  const std::vector<Block>& layout(const std::string& name) const {
    if (name == "truth") return l_.truth;
    if (name == "nav") return l_.nav;
    if (name == "report") return l_.report;
    throw py::value_error("layout '" + name + "': expected \"truth\", \"nav\" or \"report\"");
  }
  std::vector<std::tuple<std::string, int, int>> blocks(const std::string& name) const {
    std::vector<std::tuple<std::string, int, int>> out;
    for (const Block& b : layout(name)) out.emplace_back(b.name, b.offset, b.size);
    return out;
  }
  std::vector<std::string> components(const std::string& name) const {
    std::vector<std::string> out;
    for (const Block& b : layout(name)) {
      if (b.size == 1) {
        out.push_back(b.name);
      } else {
        for (int i = 0; i < b.size; ++i) out.push_back(b.name + "[" + std::to_string(i) + "]");
      }
    }
    return out;
  }

  /// The covariance `matrix` at key time `key` (a name or an index), whole or one block.
  Eigen::MatrixXd covariance(const std::string& matrix, const py::object& key,
                             const std::optional<std::string>& block) const {
    const core::CovarianceSet& c = key_time(key).stats;
    const auto [m, layout] = matrix_of(c, matrix);
    return sub_block(*m, layout, block, matrix);
  }
  /// σ per component, √max(P_ii, 0) (as the JSON files).
  Eigen::VectorXd sigma(const std::string& matrix, const py::object& key,
                        const std::optional<std::string>& block) const {
    return sigmas(covariance(matrix, key, block));
  }
  /// The sample mean `quantity` (dx, dx_hat, de, report_dx, ...; zeros from LinCov).
  Eigen::VectorXd mean(const std::string& quantity, const py::object& key,
                       const std::optional<std::string>& block) const {
    const core::CovarianceSet& c = key_time(key).stats;
    const std::pair<const Eigen::VectorXd*, const std::vector<Block>*> q =
        quantity == "dx"              ? std::pair{&c.mean_dx, &l_.truth}
        : quantity == "dx_hat"        ? std::pair{&c.mean_dx_hat, &l_.nav}
        : quantity == "de"            ? std::pair{&c.mean_de, &l_.nav}
        : quantity == "report_dx"     ? std::pair{&c.report_mean_dx, &l_.report}
        : quantity == "report_dx_hat" ? std::pair{&c.report_mean_dx_hat, &l_.report}
        : quantity == "report_de"
            ? std::pair{&c.report_mean_de, &l_.report}
            : std::pair<const Eigen::VectorXd*, const std::vector<Block>*>{nullptr, nullptr};
    if (q.first == nullptr) {
      throw py::value_error("mean '" + quantity +
                            "': expected dx, dx_hat, de, report_dx, report_dx_hat or report_de");
    }
    if (!block) return *q.first;
    const Block& b = find_block(*q.second, *block, quantity);
    return q.first->segment(b.offset, b.size);
  }

  std::vector<std::string> maneuvers() const { return names_of(r_->maneuvers); }
  Eigen::VectorXd maneuver_t_s() const { return times_of(r_->maneuvers); }
  const std::vector<std::string>& dv_labels() const { return l_.dv_labels; }
  /// A maneuver's Δv `what` ("reference", "covariance", "mean", "sigma"), `kind` applied or
  /// commanded.
  py::object dv(const py::object& maneuver, const std::string& kind,
                const std::string& what) const {
    const core::ManeuverResultStats& m = find_maneuver(maneuver);
    const bool applied = kind == "applied";
    if (!applied && kind != "commanded") {
      throw py::value_error("kind '" + kind + "': expected \"applied\" or \"commanded\"");
    }
    if (what == "reference")
      return py::cast(Eigen::VectorXd(applied ? m.dv_applied_reference : m.dv_commanded_reference));
    if (what == "covariance")
      return py::cast(Eigen::MatrixXd(applied ? m.dv_applied_cov : m.dv_commanded_cov));
    if (what == "mean")
      return py::cast(Eigen::VectorXd(applied ? m.dv_applied_mean : m.dv_commanded_mean));
    return py::cast(sigmas(applied ? m.dv_applied_cov : m.dv_commanded_cov));
  }

  Eigen::VectorXd grid_t_s() const { return times_of(r_->grid); }
  /// report_* covariances on the output grid: G × n_r × n_r.
  py::array_t<double> grid_covariance(const std::string& matrix) const {
    const std::size_t n =
        l_.report.empty()
            ? 0
            : static_cast<std::size_t>(l_.report.back().offset + l_.report.back().size);
    py::array_t<double> out({r_->grid.size(), n, n});
    auto a = out.mutable_unchecked<3>();
    for (std::size_t g = 0; g < r_->grid.size(); ++g) {
      const Eigen::MatrixXd& m = grid_matrix(r_->grid[g], matrix);
      for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = 0; j < n; ++j)
          a(g, i, j) = m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
      }
    }
    return out;
  }
  /// σ of report_* components on the output grid: G × (n_r or the block's size).
  Eigen::MatrixXd grid_sigma(const std::string& matrix,
                             const std::optional<std::string>& block) const {
    const int n = l_.report.empty() ? 0 : l_.report.back().offset + l_.report.back().size;
    const Block whole{"", 0, n};
    const Block& b = block ? find_block(l_.report, *block, matrix) : whole;
    Eigen::MatrixXd out(static_cast<Eigen::Index>(r_->grid.size()), b.size);
    for (std::size_t g = 0; g < r_->grid.size(); ++g) {
      const Eigen::MatrixXd& m = grid_matrix(r_->grid[g], matrix);
      out.row(static_cast<Eigen::Index>(g)) = sigmas(m).segment(b.offset, b.size).transpose();
    }
    return out;
  }

 private:
  template <class T>
  static std::vector<std::string> names_of(const std::vector<T>& v) {
    std::vector<std::string> names;
    for (const T& e : v) names.push_back(e.name);
    return names;
  }
  template <class T>
  static Eigen::VectorXd times_of(const std::vector<T>& v) {
    Eigen::VectorXd t(static_cast<Eigen::Index>(v.size()));
    for (std::size_t k = 0; k < v.size(); ++k) t(static_cast<Eigen::Index>(k)) = v[k].t_s;
    return t;
  }
  static Eigen::VectorXd sigmas(const Eigen::MatrixXd& P) {
    return P.diagonal().cwiseMax(0.0).cwiseSqrt();
  }

  /// Element `index` (a Python int, negative from the end) of `v`; IndexError naming `what`.
  template <class T>
  static const T& at_index(const std::vector<T>& v, const py::object& index, const char* what) {
    const long n = static_cast<long>(v.size());
    const long given = index.cast<long>();
    const long i = given < 0 ? given + n : given;  // -1: the last, as Python's sequences
    if (i < 0 || i >= n) {
      throw py::index_error(std::string(what) + " " + std::to_string(given) +
                            ": expected an index in [-" + std::to_string(n) + ", " +
                            std::to_string(n) + ")");
    }
    return v[static_cast<std::size_t>(i)];
  }

  const core::KeyTimeResult& key_time(const py::object& key) const {
    const auto& k = r_->key_times;
    if (py::isinstance<py::int_>(key)) return at_index(k, key, "key time");
    const std::string name = key.cast<std::string>();
    for (const auto& kt : k) {
      if (kt.name == name) return kt;
    }
    std::string names;
    for (const auto& kt : k) names += (names.empty() ? "" : ", ") + kt.name;
    throw py::key_error("key time '" + name + "': not one of " + names);
  }

  const core::ManeuverResultStats& find_maneuver(const py::object& maneuver) const {
    const auto& ms = r_->maneuvers;
    if (py::isinstance<py::int_>(maneuver)) return at_index(ms, maneuver, "maneuver");
    const std::string name = maneuver.cast<std::string>();
    const core::ManeuverResultStats* found = nullptr;
    int count = 0;
    for (const auto& m : ms) {
      if (m.name == name) {
        if (found == nullptr) found = &m;
        ++count;
      }
    }
    if (found == nullptr) throw py::key_error("maneuver '" + name + "': not in the results");
    if (count > 1) {
      throw py::key_error("maneuver '" + name + "' occurs " + std::to_string(count) +
                          " times: pass its index (maneuvers(), maneuver_t_s())");
    }
    return *found;
  }

  std::pair<const Eigen::MatrixXd*, const std::vector<Block>*> matrix_of(
      const core::CovarianceSet& c, const std::string& name) const {
    const bool report = name.rfind("report_", 0) == 0;
    const std::optional<core::Statistic> q =
        core::statistic_from_string(report ? std::string_view(name).substr(7) : name);
    if (q && core::is_covariance(*q)) {
      const core::Space space = report ? core::Space::kReport : core::Space::kState;
      const std::vector<Block>* blocks = report                           ? &l_.report
                                         : core::in_truth_coordinates(*q) ? &l_.truth
                                                                          : &l_.nav;
      return {&core::covariance(c, *q, space), blocks};
    }
    throw py::value_error("matrix '" + name +
                          "': expected D_true, D_nav, P_true, P_hat or report_ of one of them");
  }

  static const Eigen::MatrixXd& grid_matrix(const core::GridPointResult& g,
                                            const std::string& name) {
    if (name == "report_D_true") return g.report_D_true;
    if (name == "report_D_nav") return g.report_D_nav;
    if (name == "report_P_true") return g.report_P_true;
    if (name == "report_P_hat") return g.report_P_hat;
    throw py::value_error("grid matrix '" + name +
                          "': expected report_D_true, report_D_nav, report_P_true or report_P_hat");
  }

  static const Block& find_block(const std::vector<Block>& layout, const std::string& name,
                                 const std::string& of) {
    for (const Block& b : layout) {
      if (b.name == name) return b;
    }
    std::string names;
    for (const Block& b : layout) names += (names.empty() ? "" : ", ") + b.name;
    throw py::key_error("block '" + name + "' of " + of + ": not one of " + names);
  }

  static Eigen::MatrixXd sub_block(const Eigen::MatrixXd& m, const std::vector<Block>* layout,
                                   const std::optional<std::string>& block, const std::string& of) {
    if (!block) return m;
    const Block& b = find_block(*layout, *block, of);
    return m.block(b.offset, b.offset, b.size, b.size);
  }

  std::shared_ptr<const core::EngineResults> r_;
  Layouts l_;
};

Layouts layouts_of(const lc::LinCovResults& r) {
  return {blocks_of(r.truth_layout), blocks_of(r.nav_layout), blocks_of(r.report_layout),
          r.dv_labels};
}

class LinCovResults : public Results {
 public:
  explicit LinCovResults(std::shared_ptr<const lc::LinCovResults> r)
      : Results(r, layouts_of(*r)), lincov_(std::move(r)) {}
  const lc::LinCovResults& lincov() const { return *lincov_; }
  py::object json() const { return json_object(lc::lincov_json(*lincov_).dump()); }

 private:
  std::shared_ptr<const lc::LinCovResults> lincov_;
};

class MonteCarloResults : public Results {
 public:
  MonteCarloResults(std::shared_ptr<const mc::MonteCarloRun> run,
                    std::optional<std::filesystem::path> folder)
      : Results(std::shared_ptr<const core::EngineResults>(run, &run->results),
                {blocks_of(run->truth_blocks), blocks_of(run->nav_blocks),
                 blocks_of(run->report_blocks), run->dv_labels}),
        run_(std::move(run)),
        folder_(std::move(folder)) {}
  const mc::MonteCarloRun& run() const { return *run_; }
  const std::optional<std::filesystem::path>& folder() const { return folder_; }
  py::object json() const { return json_object(mc::monte_carlo_to_json(*run_).dump()); }

 private:
  std::shared_ptr<const mc::MonteCarloRun> run_;
  std::optional<std::filesystem::path> folder_;
};

// ---------------------------------------------------------------------------------------------
// Progress and interruption

/// Told of every Monte Carlo block (on the calling thread): calls the Python progress callback
/// and checks for Ctrl-C, with the GIL held; an exception from either stops the run after the
/// block and is raised when the run returns.
class Progress final : public mc::RunObserver {
 public:
  Progress(py::object callback, long first, long end)
      : callback_(std::move(callback)), first_(first), end_(end) {}
  ~Progress() override {
    py::gil_scoped_acquire gil;
    error_.reset();
  }
  void after_block(const std::vector<mc::SampleRecord>& /*block*/,
                   const mc::MonteCarloCheckpoint& state) override {
    py::gil_scoped_acquire gil;
    if (error_) return;
    try {
      if (!callback_.is_none()) callback_(state.next_sample - first_, end_ - first_);
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    } catch (py::error_already_set& e) {
      error_.emplace(std::move(e));
      stop_.store(true);
    }
  }
  bool stop_requested() override { return stop_.load(); }
  const std::atomic<bool>* flag() const { return &stop_; }
  /// Raises the callback's exception or KeyboardInterrupt, if any (GIL held).
  void rethrow() {
    if (error_) {
      py::error_already_set e = std::move(*error_);
      error_.reset();
      throw e;
    }
  }

 private:
  py::object callback_;
  long first_, end_;
  std::atomic<bool> stop_{false};
  std::optional<py::error_already_set> error_;
};

std::string samples_text(const py::object& samples) {
  if (py::isinstance<py::tuple>(samples) || py::isinstance<py::list>(samples)) {
    const auto v = samples.cast<std::vector<py::object>>();
    if (v.size() != 2) throw py::value_error("samples: expected N or (A, B)");
    return std::string(py::str(v[0])) + ":" + std::string(py::str(v[1]));
  }
  return py::str(samples);
}

struct MonteCarloRequest {
  std::string samples = "1000";
  std::uint64_t seed = 1;
  int threads = 0;
  std::optional<std::filesystem::path> out;
  std::string store = "keytimes";
  bool force = false;
  long max_failures = -1;
  double checkpoint_every_s = 30.0;
};

/// The equivalent command line, for the provenance.
std::vector<std::string> python_argv(const std::string& command, const Scenario& s,
                                     const std::vector<std::string>& more) {
  std::vector<std::string> argv = {"lincov_mc (Python)", command, s.path.string()};
  argv.insert(argv.end(), more.begin(), more.end());
  return argv;
}

core::Provenance provenance_of(const std::string& command, const Scenario& s, const Run& r,
                               const std::vector<std::string>& argv_more) {
  core::Provenance p = app::run_provenance(command, python_argv(command, s, argv_more), s.path,
                                           r.settings, s.scenario);
  if (!s.overrides.empty()) {
    nlohmann::ordered_json o = nlohmann::ordered_json::object();
    for (const auto& ov : s.overrides) o[ov.key] = ov.value;
    p.settings["overrides"] = o;
  }
  return p;
}

/// Flies the Monte Carlo of `system`: in memory, or (request.out) in its output folder as
/// `lincov-mc montecarlo --out` does (statistics, sums.bin, store.h5, manifest).
std::shared_ptr<mc::MonteCarloRun> fly_montecarlo(const core::ClosedLoopSystem& system,
                                                  const Scenario& s, const Run& r,
                                                  const MonteCarloRequest& q,
                                                  const app::SampleRange& range,
                                                  const py::object& progress_callback,
                                                  bool stderr_progress) {
  mc::MonteCarloOptions options;
  options.seed = q.seed;
  options.first_sample = range.first;
  options.end_sample = range.end;
  options.threads = q.threads;
  options.progress = stderr_progress;
  options.max_failures = q.max_failures;
  Progress progress(progress_callback, range.first, range.end);
  options.observer = &progress;
  std::shared_ptr<mc::MonteCarloRun> run;
  {
    py::gil_scoped_release release;
    if (!q.out) {
      run = std::make_shared<mc::MonteCarloRun>(mc::run_monte_carlo(system, options));
    } else {
      core::Provenance p =
          provenance_of("montecarlo", s, r,
                        {"--samples", q.samples, "--seed", std::to_string(q.seed), "--threads",
                         std::to_string(q.threads), "--store", q.store, "--out", q.out->string()});
      app::add_montecarlo_settings(p, {q.seed, range.first, range.end, q.threads, q.store,
                                       q.max_failures, q.checkpoint_every_s, false});
      core::prepare_output_folder(*q.out, q.force);
      mc::FolderRunOptions folder;
      folder.dir = *q.out;
      folder.store = *mc::parse_store_level(q.store);
      folder.checkpoint_every_s = q.checkpoint_every_s;
      folder.stop = progress.flag();
      run = std::make_shared<mc::MonteCarloRun>(
          mc::run_monte_carlo_in_folder(system, options, folder, p));
      if (run->complete) {
        app::finish_outputs(*q.out, run->provenance);
        mc::finish_folder(*q.out);
      }
    }
  }
  progress.rethrow();
  return run;
}

/// Checks a Monte Carlo request before any work (the command line's checks).
app::SampleRange checked_montecarlo(const Scenario& s, const MonteCarloRequest& q, bool compare) {
  const app::SampleRange range =
      compare ? app::parse_compare_samples(q.samples) : app::parse_samples(q.samples);
  app::check_samples_memory(range, s.scenario);
  (void)app::parse_integer("--threads", std::to_string(q.threads), 0, app::kMaxThreads,
                           "a count (0: all cores)");
  if (!mc::parse_store_level(q.store)) {
    throw app::bad_option("store", "none, keytimes or full", "\"" + q.store + "\"");
  }
  if (!(std::isfinite(q.checkpoint_every_s) && q.checkpoint_every_s > 0.0)) {
    throw app::bad_option("checkpoint_every_s", "a finite number of seconds > 0",
                          fmt::format("{}", q.checkpoint_every_s));
  }
  if (q.max_failures < -1) {
    throw app::bad_option("max_failures", "a count >= 0, or -1 (no limit)",
                          std::to_string(q.max_failures));
  }
  if (q.out) core::check_output_folder(*q.out, q.force);
  return range;
}

// ---------------------------------------------------------------------------------------------
// The commands

std::shared_ptr<LinCovResults> run_lincov(const Scenario& s,
                                          const std::optional<std::string>& filter,
                                          double error_scale, bool autodiff, bool validity) {
  const Run r = checked_run(s, filter, error_scale, autodiff, validity);
  py::gil_scoped_release release;
  const auto system = app::make_system(s.scenario, r.request);
  auto results = std::make_shared<const lc::LinCovResults>(
      lc::run_lincov(*system, lincov_options(autodiff, validity)));
  return std::make_shared<LinCovResults>(std::move(results));
}

std::shared_ptr<MonteCarloResults> run_montecarlo(
    const Scenario& s, const py::object& samples, std::uint64_t seed, int threads,
    const std::optional<std::string>& filter, double error_scale,
    const std::optional<std::filesystem::path>& out, const std::string& store, bool force,
    const py::object& progress, long max_failures, double checkpoint_every_s) {
  const Run r = checked_run(s, filter, error_scale, false, false);
  const MonteCarloRequest q{samples_text(samples), seed, threads, out, store, force, max_failures,
                            checkpoint_every_s};
  const app::SampleRange range = checked_montecarlo(s, q, false);
  std::unique_ptr<core::ClosedLoopSystem> system;
  {
    py::gil_scoped_release release;
    system = app::make_system(s.scenario, r.request);
  }
  const bool stderr_progress = py::isinstance<py::bool_>(progress) && progress.cast<bool>();
  const py::object callback = py::isinstance<py::bool_>(progress) ? py::none() : progress;
  auto run = fly_montecarlo(*system, s, r, q, range, callback, stderr_progress);
  return std::make_shared<MonteCarloResults>(std::move(run), out);
}

/// `compare`: LinCov and a Monte Carlo of one system, and their comparison.
struct Comparison {
  val::Comparison comparison;
  std::shared_ptr<LinCovResults> lincov;
  std::shared_ptr<MonteCarloResults> montecarlo;
};

Comparison run_compare(const Scenario& s, const py::object& samples, std::uint64_t seed,
                       int threads, const std::optional<std::string>& filter, double error_scale,
                       bool autodiff, bool validity, const py::object& progress) {
  const Run r = checked_run(s, filter, error_scale, autodiff, validity);
  MonteCarloRequest q;
  q.samples = samples_text(samples);
  q.seed = seed;
  q.threads = threads;
  const app::SampleRange range = checked_montecarlo(s, q, true);
  std::unique_ptr<core::ClosedLoopSystem> system;
  std::shared_ptr<const lc::LinCovResults> lincov;
  {
    py::gil_scoped_release release;
    system = app::make_system(s.scenario, r.request);
    lincov = std::make_shared<const lc::LinCovResults>(
        lc::run_lincov(*system, lincov_options(autodiff, validity)));
  }
  const bool stderr_progress = py::isinstance<py::bool_>(progress) && progress.cast<bool>();
  const py::object callback = py::isinstance<py::bool_>(progress) ? py::none() : progress;
  auto run = fly_montecarlo(*system, s, r, q, range, callback, stderr_progress);
  if (!run->complete)
    throw std::runtime_error("compare: the Monte Carlo stopped: " + run->stop_reason);
  if (run->completed_samples() < 4) {
    throw app::bad_option("samples", "enough samples for a comparison (at least 4 completed)",
                          std::to_string(run->completed_samples()) + " completed");
  }
  Comparison c;
  {
    py::gil_scoped_release release;
    auto setup = val::make_setup(*system, static_cast<int>(run->completed_samples()), run->seed,
                                 s.scenario.info.name);
    setup.lincov_time_s = lincov->timing_s;
    setup.montecarlo_time_s = run->timing_s;
    c.comparison = val::compare(*lincov, run->results, setup);
    val::annotate_validity(c.comparison, lincov->validity);
    val::annotate_second_order(c.comparison, *lincov, lincov->second_order, setup);
  }
  c.lincov = std::make_shared<LinCovResults>(lincov);
  c.montecarlo = std::make_shared<MonteCarloResults>(std::move(run), std::nullopt);
  return c;
}

py::dict row_dict(const val::ComparisonRow& row) {
  py::dict d;
  d["key_time"] = row.key_time;
  d["t_s"] = row.t_s;
  d["matrix"] = std::string(to_string(row.matrix));
  d["block"] = row.block;
  d["component"] = row.component;
  d["label"] = row.label;
  d["lincov_sigma"] = row.lincov_sigma;
  d["mc_sigma"] = row.mc_sigma;
  d["ratio"] = row.ratio;
  d["inside"] = row.excluded.empty() ? py::object(py::bool_(row.inside)) : py::object(py::none());
  d["excluded"] = row.excluded.empty() ? py::object(py::none()) : py::object(py::str(row.excluded));
  d["same_as"] = row.same_as.empty() ? py::object(py::none()) : py::object(py::str(row.same_as));
  // With validity=True, as comparison.json's rows of `compare --validity`.
  if (row.validity_index >= 0.0) {
    d["validity_index"] = row.validity_index;
    d["validity_event"] = row.validity_event;
  }
  if (row.predicted_ratio >= 0.0) {
    d["predicted_ratio"] = row.predicted_ratio;
    d["predicted_outside"] = row.predicted_outside;
  }
  return d;
}

/// `plan`: the [planning] options by LinCov.
struct Plan {
  studies::PlanResult plan;
  std::vector<std::shared_ptr<LinCovResults>> lincov;
};

std::shared_ptr<Plan> run_plan(const Scenario& s, const std::optional<std::string>& filter,
                               double error_scale, bool autodiff) {
  const Run r = checked_run(s, filter, error_scale, autodiff, false);
  auto plan = std::make_shared<Plan>();
  {
    py::gil_scoped_release release;
    (void)studies::plan_candidates(s.scenario);  // a scenario without [planning]: bad input, now
    studies::PlanOptions options;
    options.lincov = lincov_options(autodiff, false);
    plan->plan = studies::run_plan(
        s.scenario, [&](const core::Scenario& c) { return app::make_system(c, r.request); },
        options);
  }
  for (const lc::LinCovResults& l : plan->plan.lincov) {
    plan->lincov.push_back(
        std::make_shared<LinCovResults>(std::make_shared<const lc::LinCovResults>(l)));
  }
  return plan;
}

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "lincov-mc's engines for Python (docs/python.md); use the package lincov_mc.";
  m.attr("__version__") = lincov_mc::kVersion;
  m.attr("InputError") = input_error_class();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const core::InputError& e) {
      py::object err = input_error_class()(e.what(), e.file(), e.line(), e.column(), e.key(),
                                           e.expected(), e.found(), e.message());
      PyErr_SetObject(input_error_class().ptr(), err.ptr());
    }
  });

  py::class_<Scenario>(m, "Scenario", "A validated scenario (lincov_mc.load()).")
      .def_property_readonly("path", [](const Scenario& s) { return s.path; })
      .def_property_readonly("name", [](const Scenario& s) { return s.scenario.info.name; })
      .def_property_readonly("system",
                             [](const Scenario& s) { return s.scenario.info.system_name; })
      .def_property_readonly(
          "filter",
          [](const Scenario& s) { return std::string(core::to_string(s.scenario.info.filter)); })
      .def_property_readonly("overrides",
                             [](const Scenario& s) {
                               py::dict d;
                               for (const auto& o : s.overrides) d[py::str(o.key)] = o.value;
                               return d;
                             })
      .def_property_readonly("study_index",
                             [](const Scenario& s) -> std::optional<int> {
                               if (s.study_index < 0) return std::nullopt;
                               return s.study_index;
                             })
      .def_property_readonly("study",
                             [](const Scenario& s) -> py::object {
                               if (!s.scenario.study) return py::none();
                               py::dict d;
                               d["key"] = s.scenario.study->key;
                               d["values"] = s.scenario.study->values;
                               d["file_value"] = s.scenario.study->file_value;
                               return d;
                             })
      .def_property_readonly("has_planning",
                             [](const Scenario& s) { return s.scenario.planning.has_value(); })
      .def_property_readonly("key_times",
                             [](const Scenario& s) {
                               std::vector<std::pair<std::string, double>> k;
                               for (const auto& kt : s.scenario.timeline.key_times)
                                 k.emplace_back(kt.name, kt.t_s);
                               return k;
                             })
      .def_property_readonly("error_scale_limit",
                             [](const Scenario& s) { return s.scenario.error_scale_limit; })
      .def(
          "describe", [](const Scenario& s) { return core::describe(s.scenario); },
          "What `lincov-mc validate` prints.")
      .def("__repr__", [](const Scenario& s) {
        return "<lincov_mc.Scenario " + s.scenario.info.name + " (" + s.scenario.info.system_name +
               ") from " + s.path.string() + ">";
      });

  m.def("load", &load, py::arg("path"), py::arg("overrides") = py::none(),
        py::arg("study_index") = py::none(),
        "Reads and fully validates a scenario file; `overrides` {dotted key: number} replace "
        "numbers of the file before validation; `study_index` applies one value of its [study].");

  py::class_<Results, std::shared_ptr<Results>>(m, "Results", "What both engines report.")
      .def_property_readonly("engine", &Results::engine)
      .def_property_readonly("key_times", &Results::key_times)
      .def_property_readonly("key_time_t_s", &Results::key_time_t_s)
      .def("blocks", &Results::blocks, py::arg("layout"))
      .def("components", &Results::components, py::arg("layout"))
      .def("covariance", &Results::covariance, py::arg("matrix"), py::arg("key_time"),
           py::arg("block") = py::none())
      .def("sigma", &Results::sigma, py::arg("matrix"), py::arg("key_time"),
           py::arg("block") = py::none())
      .def("mean", &Results::mean, py::arg("quantity"), py::arg("key_time"),
           py::arg("block") = py::none())
      .def_property_readonly("maneuvers", &Results::maneuvers)
      .def_property_readonly("maneuver_t_s", &Results::maneuver_t_s)
      .def_property_readonly("dv_labels", &Results::dv_labels)
      .def("dv", &Results::dv, py::arg("maneuver"), py::arg("kind") = "applied",
           py::arg("what") = "covariance")
      .def_property_readonly("grid_t_s", &Results::grid_t_s)
      .def("grid_covariance", &Results::grid_covariance, py::arg("matrix"))
      .def("grid_sigma", &Results::grid_sigma, py::arg("matrix"), py::arg("block") = py::none());

  py::class_<LinCovResults, Results, std::shared_ptr<LinCovResults>>(m, "LinCovResults")
      .def_property_readonly("system",
                             [](const LinCovResults& r) { return r.lincov().system_name; })
      .def_property_readonly("timing_s", [](const LinCovResults& r) { return r.lincov().timing_s; })
      .def_property_readonly("steps", [](const LinCovResults& r) { return r.lincov().steps; })
      .def("json", &LinCovResults::json, "The lincov.json document (without provenance).");

  py::class_<MonteCarloResults, Results, std::shared_ptr<MonteCarloResults>>(m, "MonteCarloResults")
      .def_property_readonly("system", [](const MonteCarloResults& r) { return r.run().system; })
      .def_property_readonly("seed", [](const MonteCarloResults& r) { return r.run().seed; })
      .def_property_readonly("sample_range",
                             [](const MonteCarloResults& r) {
                               return std::pair{r.run().first_sample, r.run().end_sample};
                             })
      .def_property_readonly("completed_samples",
                             [](const MonteCarloResults& r) { return r.run().completed_samples(); })
      .def_property_readonly("failed_samples",
                             [](const MonteCarloResults& r) { return r.run().failed_samples(); })
      .def_property_readonly("failures",
                             [](const MonteCarloResults& r) {
                               py::list l;
                               for (const auto& f : r.run().sums.failures) {
                                 py::dict d;
                                 d["index"] = f.index;
                                 d["t_s"] = f.t_s;
                                 d["reason"] = f.reason;
                                 l.append(d);
                               }
                               return l;
                             })
      .def_property_readonly("complete",
                             [](const MonteCarloResults& r) { return r.run().complete; })
      .def_property_readonly("stop_reason",
                             [](const MonteCarloResults& r) { return r.run().stop_reason; })
      .def_property_readonly("draws_consistent",
                             [](const MonteCarloResults& r) { return r.run().draws_consistent(); })
      .def_property_readonly("timing_s",
                             [](const MonteCarloResults& r) { return r.run().timing_s; })
      .def_property_readonly("threads", [](const MonteCarloResults& r) { return r.run().threads; })
      .def_property_readonly("folder", &MonteCarloResults::folder,
                             "The output folder (montecarlo(out=...)), or None.")
      .def("json", &MonteCarloResults::json, "The montecarlo.json document.");

  py::class_<Comparison>(m, "Comparison", "LinCov against the Monte Carlo (lincov_mc.compare()).")
      .def_property_readonly(
          "verdict",
          [](const Comparison& c) { return std::string(to_string(c.comparison.verdict())); })
      .def_property_readonly("rows",
                             [](const Comparison& c) {
                               py::list l;
                               for (const auto& row : c.comparison.rows) l.append(row_dict(row));
                               return l;
                             })
      .def_property_readonly("rows_compared",
                             [](const Comparison& c) { return c.comparison.rows_compared; })
      .def_property_readonly(
          "family_interval",
          [](const Comparison& c) {
            return std::pair{c.comparison.family_interval.lo, c.comparison.family_interval.hi};
          })
      .def_property_readonly("blocks_agree",
                             [](const Comparison& c) { return c.comparison.blocks_agree; })
      .def_property_readonly("correlations_agree",
                             [](const Comparison& c) { return c.comparison.correlations_agree; })
      .def_property_readonly("lincov", [](const Comparison& c) { return c.lincov; })
      .def_property_readonly("montecarlo", [](const Comparison& c) { return c.montecarlo; })
      .def(
          "summary", [](const Comparison& c) { return val::markdown_summary(c.comparison); },
          "The summary.md text of the comparison.")
      .def(
          "json",
          [](const Comparison& c) { return json_object(val::to_json(c.comparison).dump()); },
          "The comparison.json document.");

  py::class_<Plan, std::shared_ptr<Plan>>(m, "Plan",
                                          "The [planning] options by LinCov (lincov_mc.plan()).")
      .def_property_readonly("options",
                             [](const Plan& p) {
                               std::vector<std::string> n;
                               for (const auto& o : p.plan.options) n.push_back(o.name);
                               return n;
                             })
      .def_property_readonly("selected",
                             [](const Plan& p) -> std::optional<std::string> {
                               if (!p.plan.selected) return std::nullopt;
                               return p.plan.options[*p.plan.selected].name;
                             })
      .def_property_readonly("timing_s", [](const Plan& p) { return p.plan.timing_s; })
      .def(
          "lincov",
          [](const Plan& p, const std::string& option) {
            for (std::size_t i = 0; i < p.plan.options.size(); ++i) {
              if (p.plan.options[i].name == option) return p.lincov[i];
            }
            throw py::key_error("plan option '" + option + "': not an option");
          },
          py::arg("option"), "The option's LinCov results.")
      .def(
          "table", [](const Plan& p) { return studies::plan_table(p.plan); },
          "The table `plan` prints.")
      .def(
          "json", [](const Plan& p) { return json_object(studies::plan_json(p.plan).dump()); },
          "The plan.json document (without provenance).");

  m.def("lincov", &run_lincov, py::arg("scenario"), py::kw_only(), py::arg("filter") = py::none(),
        py::arg("error_scale") = 1.0, py::arg("autodiff") = false, py::arg("validity") = false,
        "LinCov of the scenario's system (lincov-mc lincov).");
  m.def("montecarlo", &run_montecarlo, py::arg("scenario"), py::arg("samples") = 1000,
        py::kw_only(), py::arg("seed") = 1, py::arg("threads") = 0, py::arg("filter") = py::none(),
        py::arg("error_scale") = 1.0, py::arg("out") = py::none(), py::arg("store") = "keytimes",
        py::arg("force") = false, py::arg("progress") = py::none(), py::arg("max_failures") = -1,
        py::arg("checkpoint_every_s") = 30.0,
        "The Monte Carlo (lincov-mc montecarlo): samples N or (A, B); with out=DIR the output "
        "folder the command writes (montecarlo.json, sums.bin, store.h5, manifest.json).");
  m.def("compare", &run_compare, py::arg("scenario"), py::arg("samples") = 1000, py::kw_only(),
        py::arg("seed") = 1, py::arg("threads") = 0, py::arg("filter") = py::none(),
        py::arg("error_scale") = 1.0, py::arg("autodiff") = false, py::arg("validity") = false,
        py::arg("progress") = py::none(),
        "LinCov and the Monte Carlo of one system and their comparison (lincov-mc compare).");
  m.def("plan", &run_plan, py::arg("scenario"), py::kw_only(), py::arg("filter") = py::none(),
        py::arg("error_scale") = 1.0, py::arg("autodiff") = false,
        "The [planning] options by LinCov, and the selection (lincov-mc plan).");
}
