// lincov-mc: the command-line tool. Thin: parses arguments, calls the layers, writes results.
//
// Exit status: 0 success, 1 a failed verdict (compare, check-jacobians), 2 bad input,
// 3 an internal error.

#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "budget.hpp"
#include "campaign.hpp"
#include "check_jacobians.hpp"
#include "cli_values.hpp"
#include "lincov_mc/core/allocator.hpp"
#include "lincov_mc/core/atomic_file.hpp"
#include "lincov_mc/core/input_error.hpp"
#include "lincov_mc/core/jacobian_check.hpp"
#include "lincov_mc/core/output_folder.hpp"
#include "lincov_mc/core/provenance.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/core/text_escape.hpp"
#include "lincov_mc/core/version.hpp"
#include "lincov_mc/flight/jacobian_checks.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/lincov/lincov_output.hpp"
#include "lincov_mc/montecarlo/monte_carlo.hpp"
#include "lincov_mc/montecarlo/montecarlo_json.hpp"
#include "lincov_mc/montecarlo/replay.hpp"
#include "lincov_mc/montecarlo/run_folder.hpp"
#include "lincov_mc/montecarlo/sample_store.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/systems/rendezvous_scenario.hpp"
#include "lincov_mc/systems/translational_system.hpp"
#include "lincov_mc/truth/jacobian_checks.hpp"
#include "lincov_mc/truth/rendezvous_checks.hpp"
#include "lincov_mc/truth/rendezvous_truth.hpp"
#include "lincov_mc/validation/comparison.hpp"
#include "lincov_mc/validation/comparison_json.hpp"
#include "lincov_mc/validation/report.hpp"
#include "mpi_run.hpp"
#include "outputs.hpp"
#include "plan_command.hpp"
#include "report_inputs.hpp"
#include "run_settings.hpp"
#include "study.hpp"
#include "sweep_command.hpp"
#include "system_factory.hpp"

namespace {

namespace core = lincov_mc::core;
namespace systems = lincov_mc::systems;

constexpr int kExitOk = 0;
constexpr int kExitVerdictFailed = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitInternal = 3;

using lincov_mc::app::bad_option;
using lincov_mc::app::SampleRange;

std::optional<core::FilterMode> parse_filter(const std::string& text) {
  if (text.empty()) return std::nullopt;
  if (text == "ekf") return core::FilterMode::kEkf;
  if (text == "reference") return core::FilterMode::kReference;
  if (text == "iekf") return core::FilterMode::kIekf;
  throw bad_option("--filter", "\"ekf\", \"reference\" or \"iekf\"", "\"" + text + "\"");
}

/// Options shared by the commands that fly a scenario.
struct RunOptions {
  std::string scenario;
  std::string out_dir = "out";
  std::string filter;
  // Numbers as given, checked before any work by cli_values.hpp (check_run_values()).
  std::string error_scale = "1";
  bool autodiff = false;
  std::string samples = "1000";
  std::string seed = "1";
  std::string threads = "0";
  bool quiet = false;
  std::string study_index;           ///< `--study-index I`: value I of the [study]; "": none
  bool force = false;                ///< `--force`: replace another run's outputs in --out
  std::string store = "keytimes";    ///< `--store none|keytimes|full`
  std::string resume;                ///< `--resume DIR`: continue the interrupted run in DIR
  std::string montecarlo_dir;        ///< compare `--montecarlo DIR`: an existing run
  std::optional<long> replay;        ///< montecarlo `--replay I`
  long max_failures = -1;            ///< `--max-failures F` (-1: no limit)
  double checkpoint_every_s = 30.0;  ///< `--checkpoint-every S`
  std::vector<std::string> argv;     ///< the command line, for the provenance
  bool validity = false;    ///< `--validity`: LinCov's second-order index (docs/validity.md)
  std::string only_source;  ///< montecarlo, compare `--only-source NAME` (docs/budget.md)
};

/// The checked numbers of a run (cli_values.hpp): every one in range before any work.
struct RunValues {
  double error_scale = 1.0;
  std::uint64_t seed = 1;
  int threads = 0;
  int study_index = -1;
};

RunValues check_run_values(const RunOptions& o, const core::Scenario& file_scenario) {
  RunValues v;
  v.study_index = lincov_mc::app::parse_study_index(o.study_index, file_scenario);
  v.error_scale = lincov_mc::app::check_error_scale(o.error_scale, file_scenario);
  v.seed = lincov_mc::app::parse_seed("--seed", o.seed);
  v.threads = static_cast<int>(lincov_mc::app::parse_integer(
      "--threads", o.threads, 0, lincov_mc::app::kMaxThreads, "a count (0: all cores)"));
  return v;
}

constexpr int kExitInterrupted = 128;  ///< + the signal number (SIGINT 130, SIGTERM 143)

lincov_mc::montecarlo::StoreLevel store_level(const RunOptions& o) {
  const auto level = lincov_mc::montecarlo::parse_store_level(o.store);
  if (!level) throw bad_option("--store", "none, keytimes or full", "\"" + o.store + "\"");
  if (!(std::isfinite(o.checkpoint_every_s) && o.checkpoint_every_s > 0.0)) {
    throw bad_option("--checkpoint-every", "a finite number of seconds > 0",
                     fmt::format("{}", o.checkpoint_every_s));
  }
  if (o.max_failures < -1) {
    throw bad_option("--max-failures", "a count >= 0, or -1 (no limit)",
                     std::to_string(o.max_failures));
  }
  return *level;
}

/// The provenance of a run of `command`: program, scenario digest, every effective setting.
core::Provenance run_provenance(const std::string& command, const RunOptions& o, const RunValues& v,
                                const core::Scenario& scenario) {
  core::Provenance p = lincov_mc::app::run_provenance(
      command, o.argv, o.scenario, {o.filter, v.error_scale, v.study_index, o.autodiff, o.validity},
      scenario);
  if (!o.only_source.empty()) p.settings["only_source"] = o.only_source;  // docs/budget.md
  return p;
}

void add_montecarlo_settings(core::Provenance& p, const RunOptions& o, const RunValues& v,
                             long first, long end) {
  lincov_mc::app::add_montecarlo_settings(
      p, {v.seed, first, end, v.threads, o.store, o.max_failures, o.checkpoint_every_s,
          !o.resume.empty()});
  if (lincov_mc::app::mpi::active()) p.settings["mpi_ranks"] = lincov_mc::app::mpi::size();
}

/// The output folder of a command that flies the Monte Carlo: --out (checked empty unless
/// --force), or --resume DIR (which must hold an interrupted run or nothing).
std::filesystem::path run_folder(const RunOptions& o) {
  if (o.resume.empty()) {
    core::check_output_folder(o.out_dir, o.force);
    return o.out_dir;
  }
  const std::filesystem::path dir = o.resume;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw bad_option("--resume", "the output folder of an interrupted run",
                     "'" + o.resume + "', no such folder");
  }
  if (std::filesystem::exists(dir / core::kManifestFile) &&
      !lincov_mc::montecarlo::has_checkpoint(dir)) {
    throw bad_option("--resume", "the output folder of an interrupted run",
                     "'" + o.resume + "', a complete run (its manifest is written)");
  }
  return dir;
}

/// Failed samples as one line (empty if none).
std::string failures_text(const lincov_mc::montecarlo::MonteCarloRun& run) {
  if (run.failed_samples() == 0) return {};
  const auto& f = run.sums.failures.front();
  return fmt::format(
      "{} of {} samples failed and are left out of the statistics (first: sample "
      "{} at t = {:g} s: {})",
      run.failed_samples(), run.next_sample - run.first_sample, f.index, f.t_s, f.reason);
}

/// The scenario of a run: the file, with `--study-index`'s value of its [study] applied if given;
/// `values` receives the checked numeric options.
core::Scenario load_run_scenario(const RunOptions& o, RunValues& values) {
  const core::Scenario scenario = systems::load_scenario(o.scenario);
  values = check_run_values(o, scenario);
  (void)parse_filter(o.filter);
  if (values.study_index < 0) return scenario;
  return lincov_mc::app::load_study_case(o.scenario, scenario, values.study_index);
}

lincov_mc::app::SystemRequest system_request(const RunOptions& o, const RunValues& values) {
  return {parse_filter(o.filter), values.error_scale, o.only_source};
}

/// `lincov-mc validate SCENARIO`: checks the file fully and prints what it describes.
int run_validate(const RunOptions& o) {
  const core::Scenario scenario = systems::load_scenario(o.scenario);
  std::cout << core::describe(scenario);
  return kExitOk;
}

/// `lincov-mc lincov SCENARIO [--out DIR]`: one LinCov run, lincov.json + CSV histories; a
/// scenario with a [study] runs every value (study.hpp) unless `--study-index` picks one.
int run_lincov_command(const RunOptions& o) {
  RunValues v;
  const core::Scenario scenario = load_run_scenario(o, v);
  core::check_output_folder(o.out_dir, o.force);
  const core::Provenance provenance = run_provenance("lincov", o, v, scenario);
  lincov_mc::lincov::LinCovOptions options;
  options.jacobian_source =
      o.autodiff ? core::JacobianSource::kAutodiff : core::JacobianSource::kHandWritten;
  options.validity = o.validity;
  if (scenario.study && v.study_index < 0) {
    const auto study = lincov_mc::app::run_lincov_study(scenario, system_request(o, v), options);
    core::prepare_output_folder(o.out_dir, o.force);
    lincov_mc::app::write_study_outputs(study, scenario, o.out_dir);
    lincov_mc::app::finish_outputs(o.out_dir, provenance);
    std::cout << lincov_mc::app::study_markdown(study);
    std::cout << "lincov: " << scenario.info.name << ", study of " << study.cases.size()
              << " values; wrote " << o.out_dir << "/{study.json,study.md,report.html} and "
              << o.out_dir << "/study/<value>/lincov.json\n";
    return kExitOk;
  }
  const auto system = lincov_mc::app::make_system(scenario, system_request(o, v));
  const auto results = lincov_mc::lincov::run_lincov(*system, options);
  core::prepare_output_folder(o.out_dir, o.force);
  lincov_mc::lincov::write_lincov_outputs(results, o.out_dir);
  lincov_mc::app::finish_outputs(o.out_dir, provenance);
  std::cout << "lincov: " << scenario.info.name << ", " << results.steps << " steps in "
            << results.timing_s << " s; wrote " << o.out_dir << "/lincov.json\n";
  return kExitOk;
}

/// `lincov-mc budget SCENARIO [--out DIR]`: LinCov with the error budget (budget.hpp).
int run_budget_command(const RunOptions& o) {
  RunValues v;
  const core::Scenario scenario = load_run_scenario(o, v);
  core::check_output_folder(o.out_dir, o.force);
  const auto system = lincov_mc::app::make_system(scenario, system_request(o, v));
  const core::Provenance provenance = run_provenance("budget", o, v, scenario);
  lincov_mc::lincov::LinCovOptions options;
  options.jacobian_source =
      o.autodiff ? core::JacobianSource::kAutodiff : core::JacobianSource::kHandWritten;
  options.budget = true;
  const auto results = lincov_mc::lincov::run_lincov(*system, options);
  core::prepare_output_folder(o.out_dir, o.force);
  lincov_mc::lincov::write_lincov_outputs(results, o.out_dir);
  lincov_mc::app::write_budget_outputs(results, scenario.info.name, o.out_dir);
  lincov_mc::app::finish_outputs(o.out_dir, provenance);
  const double closure =
      results.budget_closure.empty()
          ? 0.0
          : *std::max_element(results.budget_closure.begin(), results.budget_closure.end());
  std::cout << "budget: " << scenario.info.name << ", " << results.budget.size()
            << " error sources in " << results.timing_s << " s, closure " << closure << "; wrote "
            << o.out_dir << "/{budget.json,budget_history.csv,summary.md,"
            << "report.html,lincov.json}\n";
  return kExitOk;
}

/// The system's event counters over the samples, one phrase each ("measurements_gated: 66 in 27
/// of 30 samples, at most 12 in one"); empty if the system keeps none.
std::string counters_text(const lincov_mc::montecarlo::MonteCarloRun& run) {
  std::string text;
  for (const auto& c : run.counters) {
    if (c.name.starts_with(core::kNisSumCounterPrefix) ||
        c.name.starts_with(core::kNisDofCounterPrefix)) {
      continue;  // the NIS sums: consistency_text()
    }
    if (!text.empty()) text += "; ";
    text += fmt::format("{}: {:g} in {} of {} samples, at most {:g} in one", c.name, c.total,
                        c.samples_with_any, run.sample_count(), c.max);
  }
  return text;
}

/// The filter-consistency check in one line (montecarlo/consistency.hpp): key times whose
/// average NEES is inside its 99 % χ² band, the NIS per sensor, the diverged samples.
std::string consistency_text(const lincov_mc::montecarlo::MonteCarloRun& run) {
  const auto& c = run.consistency;
  long inside = 0;
  std::string outside;
  for (const auto& k : c.nees) {
    if (k.all.verdict == lincov_mc::montecarlo::Consistency::kConsistent) {
      ++inside;
    } else {
      outside +=
          fmt::format("{}{} {:.3g} ({}, band {:.3g}–{:.3g})", outside.empty() ? "" : ", ", k.name,
                      k.all.mean, to_string(k.all.verdict), k.all.band.low, k.all.band.high);
    }
  }
  std::string text =
      fmt::format("NEES inside its 99 % band at {} of {} key times", inside, c.nees.size());
  if (!outside.empty()) text += " (outside: " + outside + ")";
  for (const auto& r : c.nis) {
    text += fmt::format("; NIS/dof {} {:.3g} ({}, band {:.3g}–{:.3g})", r.sensor, r.mean_per_dof,
                        to_string(r.verdict), r.band.low, r.band.high);
  }
  text += fmt::format("; {} diverged samples (kept in the statistics)", c.diverged_samples.size());
  return text;
}

/// The Monte Carlo options of a run.
lincov_mc::montecarlo::MonteCarloOptions montecarlo_options(const RunOptions& o, const RunValues& v,
                                                            const SampleRange& range) {
  lincov_mc::montecarlo::MonteCarloOptions options;
  options.seed = v.seed;
  options.first_sample = range.first;
  options.end_sample = range.end;
  options.threads = v.threads;
  options.progress = !o.quiet;
  options.max_failures = o.max_failures;
  return options;
}

/// Flies (or resumes) the Monte Carlo of `system` in `dir`. An interrupted run has left its
/// checkpoint: the caller exits with 128 + the signal.
lincov_mc::montecarlo::MonteCarloRun fly_in_folder(const core::ClosedLoopSystem& system,
                                                   const RunOptions& o, const RunValues& v,
                                                   const SampleRange& range,
                                                   const std::filesystem::path& dir,
                                                   const core::Provenance& provenance,
                                                   const lincov_mc::app::StopOnSignal& stop) {
  lincov_mc::montecarlo::FolderRunOptions folder;
  folder.dir = dir;
  folder.store = store_level(o);
  folder.checkpoint_every_s = o.checkpoint_every_s;
  folder.resume = !o.resume.empty();
  folder.stop = stop.flag();
  try {
    return lincov_mc::app::mpi::run_in_folder(system, montecarlo_options(o, v, range), folder,
                                              provenance);
  } catch (const std::invalid_argument& e) {
    if (!o.resume.empty()) throw bad_option("--resume", "a folder of the same run", e.what());
    throw;
  }
}

/// Why an incomplete run stopped, and the exit status it ends with.
int incomplete_run(const char* command, const lincov_mc::montecarlo::MonteCarloRun& run,
                   const std::filesystem::path& dir) {
  if (lincov_mc::app::mpi::root()) {
    std::cerr << command << ": " << run.stop_reason << "; samples [" << run.first_sample << ", "
              << run.next_sample << ") are checkpointed in " << dir.string()
              << " (continue with --resume " << dir.string() << ")\n";
  }
  const int sig = lincov_mc::app::StopOnSignal::signal_received();
  return sig != 0 ? kExitInterrupted + sig : kExitVerdictFailed;
}

/// `lincov-mc montecarlo SCENARIO --replay I [--seed S] [--out DIR]`: sample I alone, with its
/// own streams, and its whole time history in replay.json.
int run_replay_command(const RunOptions& o, const RunValues& v, const core::Scenario& scenario) {
  core::check_output_folder(o.out_dir, o.force);
  const auto system = lincov_mc::app::make_system(scenario, system_request(o, v));
  core::Provenance provenance = run_provenance("montecarlo --replay", o, v, scenario);
  provenance.settings["seed"] = v.seed;
  provenance.settings["replay"] = *o.replay;
  const auto replay = lincov_mc::montecarlo::replay_sample(*system, v.seed, *o.replay);
  core::prepare_output_folder(o.out_dir, o.force);
  core::write_file_atomically(std::filesystem::path(o.out_dir) / "replay.json",
                              replay.dump(1) + "\n");
  lincov_mc::app::finish_outputs(o.out_dir, provenance);
  std::cout << "montecarlo: replayed sample " << *o.replay << " (" << replay.at("history").size()
            << " steps and events"
            << (replay.contains("failure")
                    ? ", FAILED: " + replay.at("failure").at("reason").get<std::string>()
                    : std::string())
            << "); wrote " << o.out_dir << "/replay.json\n";
  return kExitOk;
}

/// `lincov-mc montecarlo SCENARIO [--samples N|A:B] [--seed S] [--threads T] [--store L]
/// [--resume DIR] [--out DIR]`.
int run_montecarlo_command(const RunOptions& o) {
  RunValues v;
  const core::Scenario scenario = load_run_scenario(o, v);
  (void)store_level(o);
  if (o.replay) {
    if (*o.replay < 0) {
      throw bad_option("--replay", "a sample index >= 0", std::to_string(*o.replay));
    }
    if (!lincov_mc::app::mpi::root()) return kExitOk;  // a replay runs on rank 0
    return run_replay_command(o, v, scenario);
  }
  const SampleRange range = lincov_mc::app::parse_samples(o.samples);
  lincov_mc::app::check_samples_memory(range, scenario);
  const std::filesystem::path dir = run_folder(o);
  const auto system = lincov_mc::app::make_system(scenario, system_request(o, v));
  core::Provenance provenance = run_provenance("montecarlo", o, v, scenario);
  add_montecarlo_settings(provenance, o, v, range.first, range.end);
  lincov_mc::app::mpi::prepare_run_folder(dir, o.force, !o.resume.empty(), provenance);
  const lincov_mc::app::StopOnSignal stop;
  const auto run = fly_in_folder(*system, o, v, range, dir, provenance, stop);
  if (!run.complete) return incomplete_run("montecarlo", run, dir);
  if (!lincov_mc::app::mpi::root()) return kExitOk;  // rank 0 writes the outputs
  lincov_mc::app::finish_outputs(dir, run.provenance);
  lincov_mc::montecarlo::finish_folder(dir);
  std::cout << "montecarlo: " << scenario.info.name << ", samples [" << range.first << ", "
            << range.end << ") in " << run.timing_s << " s; wrote " << dir.string()
            << "/{montecarlo.json,sums.bin" << (o.store != "none" ? ",store.h5" : "")
            << ",manifest.json}\n";
  if (run.failed_samples() > 0) std::cout << "montecarlo: " << failures_text(run) << "\n";
  if (!run.counters.empty()) std::cout << "montecarlo: counters: " << counters_text(run) << "\n";
  std::cout << "montecarlo: filter consistency: " << consistency_text(run) << "\n";
  if (!run.draws_consistent()) {
    std::cerr << "montecarlo: WARNING: the drawn initial dispersions or errors do not match the "
                 "scenario's covariances (see draw_check in montecarlo.json)\n";
  }
  return kExitOk;
}

/// What the report shows beyond the statistics: the samples and the scenario summary.
/// `data` with LinCov's validity events for the report's validity section (docs/validity.md).
lincov_mc::validation::ReportData with_validity(lincov_mc::validation::ReportData data,
                                                std::vector<lincov_mc::lincov::ValidityEvent> v,
                                                const core::EngineResults* second_order) {
  data.validity = std::move(v);
  data.second_order = second_order;
  return data;
}

lincov_mc::validation::ReportData report_data(const core::Scenario& scenario, const RunOptions& o,
                                              const RunValues& v,
                                              const lincov_mc::montecarlo::MonteCarloRun& mc) {
  lincov_mc::validation::ReportData data;
  data.samples = &mc.samples;
  data.consistency = &mc.consistency;
  data.scenario = lincov_mc::app::scenario_summary(scenario, o.filter, o.autodiff);
  data.scenario.inputs.insert(
      data.scenario.inputs.end(),
      {{"Monte Carlo threads",
        v.threads == 0 ? std::string("all cores") : std::to_string(v.threads)},
       {"Monte Carlo draw check",
        mc.draws_consistent()
            ? std::string("the drawn initial dispersions and knowledge errors match D0 and P0 "
                          "(every σ inside its family-wise 99.73 % interval)")
            : std::string("WARNING: the drawn initial dispersions or errors do not match D0 and "
                          "P0 (draw_check in montecarlo.json)")}});
  if (!mc.counters.empty()) {
    // Events LinCov does not model (residual-gate rejections): a nonzero count is a reason to
    // expect the engines to differ.
    data.scenario.inputs.push_back({"Monte Carlo counters", counters_text(mc)});
  }
  return data;
}

/// The kept records of an existing run, from its sample store (none without one).
std::vector<lincov_mc::montecarlo::SampleRecord> stored_samples(const std::filesystem::path& dir) {
  const std::filesystem::path file = dir / lincov_mc::montecarlo::kStoreFile;
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return {};
  const lincov_mc::montecarlo::StoreReader store(file);
  auto records = store.read(0, std::min<long>(store.rows(), 300));
  for (std::size_t k = 20; k < records.size(); ++k) records[k].grid.clear();
  return records;
}

/// An existing Monte Carlo run for `compare --montecarlo DIR`: complete (its manifest checks),
/// and made from this scenario with this command's settings.
lincov_mc::montecarlo::MonteCarloRun existing_run(const RunOptions& o,
                                                  const core::Provenance& provenance) {
  const std::filesystem::path dir = o.montecarlo_dir;
  core::verify_manifest(dir);
  lincov_mc::montecarlo::MonteCarloRun run;
  try {
    run = lincov_mc::montecarlo::read_monte_carlo_outputs(dir);
  } catch (const std::exception& e) {
    throw bad_option("--montecarlo", "the folder of a complete Monte Carlo run", e.what());
  }
  core::Provenance want = provenance;
  want.settings["seed"] = run.provenance.settings.value("seed", nlohmann::ordered_json());
  const std::string mismatch = core::statistics_mismatch(run.provenance, want);
  if (!mismatch.empty()) {
    throw bad_option("--montecarlo", "a run of this scenario with this command's settings",
                     "a run that differs in " + mismatch);
  }
  run.samples = stored_samples(dir);
  return run;
}

/// `lincov-mc compare SCENARIO [--samples N | --montecarlo DIR] [--seed S] [--threads T]
/// [--resume DIR] [--out DIR]`: both engines on one system (or LinCov against an existing
/// run), then the comparison (comparison.json, report.html, summary.md). Exit 1 when the verdict
/// is "disagree".
int run_compare_command(const RunOptions& o) {
  RunValues v;
  const core::Scenario scenario = load_run_scenario(o, v);
  const SampleRange range = lincov_mc::app::parse_compare_samples(o.samples);
  lincov_mc::app::check_samples_memory(range, scenario);
  (void)store_level(o);
  if (!o.montecarlo_dir.empty() && !o.resume.empty()) {
    throw bad_option("--montecarlo", "either --montecarlo DIR or --resume DIR", "both");
  }
  const auto system = lincov_mc::app::make_system(scenario, system_request(o, v));
  core::Provenance provenance = run_provenance("compare", o, v, scenario);
  lincov_mc::montecarlo::MonteCarloRun mc;
  std::filesystem::path out;
  if (!o.montecarlo_dir.empty()) {
    mc = existing_run(o, provenance);
    provenance.settings["montecarlo_dir"] = o.montecarlo_dir;
    provenance.settings["seed"] = mc.seed;
    provenance.settings["sample_range"] = {mc.first_sample, mc.end_sample};
    core::check_output_folder(o.out_dir, o.force);
    out = o.out_dir;
    lincov_mc::app::mpi::prepare_output(out, o.force);
  } else {
    out = run_folder(o);
    add_montecarlo_settings(provenance, o, v, 0, range.end);
    lincov_mc::app::mpi::prepare_run_folder(out, o.force, !o.resume.empty(), provenance);
  }

  lincov_mc::lincov::LinCovOptions lincov_options;
  lincov_options.jacobian_source =
      o.autodiff ? core::JacobianSource::kAutodiff : core::JacobianSource::kHandWritten;
  lincov_options.validity = o.validity;
  lincov_mc::lincov::LinCovResults lincov;  // on rank 0 alone under MPI: it compares
  if (lincov_mc::app::mpi::root()) lincov = lincov_mc::lincov::run_lincov(*system, lincov_options);

  if (o.montecarlo_dir.empty()) {
    const lincov_mc::app::StopOnSignal stop;
    mc = fly_in_folder(*system, o, v, range, out, provenance, stop);
    if (!mc.complete) return incomplete_run("compare", mc, out);
  }
  if (!lincov_mc::app::mpi::root()) return kExitOk;  // rank 0 compares and writes
  if (mc.completed_samples() < 4) {
    throw bad_option("--samples", "enough samples for a comparison (at least 4 completed)",
                     std::to_string(mc.completed_samples()) + " completed");
  }

  auto setup = lincov_mc::validation::make_setup(*system, static_cast<int>(mc.completed_samples()),
                                                 mc.seed, scenario.info.name);
  setup.lincov_time_s = lincov.timing_s;
  setup.montecarlo_time_s = mc.timing_s;
  auto comparison = lincov_mc::validation::compare(lincov, mc.results, setup);
  lincov_mc::validation::annotate_validity(comparison, lincov.validity);
  lincov_mc::validation::annotate_second_order(comparison, lincov, lincov.second_order, setup);

  lincov_mc::lincov::write_lincov_outputs(lincov, out);
  if (o.montecarlo_dir.empty()) lincov_mc::montecarlo::write_monte_carlo_outputs(mc, out);
  lincov_mc::validation::write_comparison_outputs(
      comparison, lincov, mc.results, setup,
      with_validity(report_data(scenario, o, v, mc), lincov.validity, &lincov.second_order), out);
  provenance.settings["completed_samples"] = mc.completed_samples();
  provenance.settings["failed_samples"] = mc.failed_samples();
  lincov_mc::app::finish_outputs(out, provenance);
  lincov_mc::montecarlo::finish_folder(out);
  std::cout << lincov_mc::validation::markdown_summary(comparison);
  std::cout << "compare: verdict " << comparison.verdict() << " over " << mc.completed_samples()
            << " samples (LinCov " << lincov.timing_s << " s, Monte Carlo " << mc.timing_s
            << " s); wrote " << out.string() << "/{comparison.json,report.html,summary.md}\n";
  if (mc.failed_samples() > 0) {
    std::cout << "compare: " << failures_text(mc) << "; the verdict is over the "
              << mc.completed_samples() << " completed samples\n";
  }
  if (!mc.counters.empty())
    std::cout << "compare: Monte Carlo counters: " << counters_text(mc) << "\n";
  std::cout << "compare: filter consistency: " << consistency_text(mc) << "\n";
  if (!mc.draws_consistent()) {
    std::cerr << "compare: WARNING: the drawn initial dispersions or errors do not match the "
                 "scenario's covariances (see draw_check in montecarlo.json)\n";
  }
  return comparison.verdict() == lincov_mc::validation::Verdict::kAgree ? kExitOk
                                                                        : kExitVerdictFailed;
}

}  // namespace

int lincov_mc::app::run_campaign_compare(const CompareRequest& r) {
  RunOptions o;
  o.scenario = r.scenario;
  o.out_dir = r.out_dir;
  o.filter = r.filter;
  o.error_scale = r.error_scale;
  o.samples = r.samples;
  o.seed = r.seed;
  o.threads = r.threads;
  o.store = r.store;
  o.quiet = r.quiet;
  o.force = r.force;
  if (r.resume) o.resume = r.out_dir;
  o.checkpoint_every_s = r.checkpoint_every_s;
  o.argv = r.argv;
  return run_compare_command(o);
}

namespace {

/// `lincov-mc check-jacobians [SCENARIO] [--points K] [--json FILE]`: every hand-written
/// Jacobian against Ceres autodiff, one line per function (points, max abs error, max rel error,
/// verdict); exit 1 if any fails. Checked: the truth layer's model functions at K random points
/// along and around rendezvous conditions; the flight software's 6-DOF partials at K random
/// points; the assembled 6-DOF truth model (F_x, F_u, G_w, C_x, H_x, D_x, D_du, D_w) at K random
/// states of the scenario's model (rendezvous_6dof) or, without a scenario, of K random models;
/// and the closed-loop system's hand-written vs autodiff Jacobians along its reference run (the
/// scenario's system if it runs, or, without a scenario, the translational 3-DOF system with its
/// default options).
int run_check_jacobians(const std::string& scenario_path, const std::string& points_text,
                        const std::string& seed_text, const std::string& json_path) {
  std::optional<core::Scenario> scenario;
  if (!scenario_path.empty()) scenario = systems::load_scenario(scenario_path);
  const int points = static_cast<int>(lincov_mc::app::parse_integer(
      "--points", points_text, 1, lincov_mc::app::kMaxPoints, "a count of random points"));
  const std::uint64_t seed = lincov_mc::app::parse_seed("--seed", seed_text);
  std::vector<core::JacobianCheckResult> results =
      lincov_mc::truth::check_truth_jacobians(points, seed);
  auto append = [&](const std::vector<core::JacobianCheckResult>& more) {
    results.insert(results.end(), more.begin(), more.end());
  };
  append(lincov_mc::flight::check_flight_jacobians(points, seed));
  if (!scenario) {
    append(lincov_mc::truth::check_rendezvous_truth_jacobians(points, seed));
    const lincov_mc::systems::TranslationalSystem translational;
    append(lincov_mc::app::check_system_jacobians(translational, translational.name(), points));
  } else {
    if (const systems::SystemEntry* entry = systems::find_system(scenario->info.system_name)) {
      append(entry->check_model_jacobians(*scenario, points, seed));
    }
    const std::vector<std::string> runnable = lincov_mc::app::buildable_systems();
    if (std::find(runnable.begin(), runnable.end(), scenario->info.system_name) != runnable.end()) {
      const auto system = lincov_mc::app::make_system(*scenario, {});
      append(lincov_mc::app::check_system_jacobians(*system, system->name(), points));
    }
  }
  std::cout << core::format_jacobian_check_table(results);
  bool all_pass = true;
  nlohmann::json list = nlohmann::json::array();
  for (const core::JacobianCheckResult& r : results) {
    all_pass = all_pass && r.pass;
    list.push_back({{"function", r.function},
                    {"points", r.points},
                    {"max_abs_error", r.max_abs_error},
                    {"max_rel_error", r.max_rel_error},
                    {"pass", r.pass}});
  }
  if (!json_path.empty()) core::write_file_atomically(json_path, list.dump(2) + "\n");
  std::cout << "check-jacobians: " << results.size() << " functions, "
            << (all_pass ? "all pass" : "FAILURES") << "\n";
  return all_pass ? kExitOk : kExitVerdictFailed;
}

/// `lincov-mc merge DIR... --out DIR`: merges Monte Carlo shards exactly, one at a time (its
/// memory does not grow with the number of samples), after checking each shard's manifest and
/// that every shard was made from the same scenario with the same statistics settings.
int run_merge(const std::vector<std::string>& dirs, const std::string& out_dir, bool force,
              const std::vector<std::string>& argv) {
  namespace mc = lincov_mc::montecarlo;
  core::check_output_folder(out_dir, force);
  struct Shard {
    std::string dir;
    long first = 0;
  };
  std::vector<Shard> order;
  std::optional<core::Provenance> first_provenance;
  for (const std::string& dir : dirs) {
    core::verify_manifest(dir);
    const std::filesystem::path file = std::filesystem::path(dir) / mc::kMonteCarloFile;
    mc::MonteCarloRun shard;
    try {
      shard = mc::read_monte_carlo_json(file);
    } catch (const std::exception& e) {
      throw core::InputError({file.string(), 0, 0}, "", "a montecarlo.json written by lincov-mc",
                             e.what(), std::string("not a readable montecarlo.json: ") + e.what());
    }
    if (!first_provenance) {
      first_provenance = shard.provenance;
    } else {
      const std::string mismatch = core::statistics_mismatch(*first_provenance, shard.provenance);
      if (!mismatch.empty()) {
        throw core::InputError(
            {file.string(), 0, 0}, "provenance", "shards of one campaign", mismatch,
            "cannot merge '" + dir + "' with '" + dirs.front() + "': they differ in " + mismatch);
      }
    }
    order.push_back({dir, shard.first_sample});
  }
  std::sort(order.begin(), order.end(),
            [](const Shard& a, const Shard& b) { return a.first < b.first; });
  core::Provenance provenance = core::make_provenance("merge", argv, "");
  provenance.scenario_path = first_provenance->scenario_path;
  provenance.scenario_sha256 = first_provenance->scenario_sha256;
  provenance.settings = first_provenance->settings;
  provenance.settings["merged_from"] = dirs;

  mc::MonteCarloRun merged;
  std::vector<std::filesystem::path> stores;
  std::optional<std::string> store_level;
  for (std::size_t i = 0; i < order.size(); ++i) {
    mc::MonteCarloRun shard;
    try {
      shard = mc::read_monte_carlo_outputs(order[i].dir);
      if (i == 0) {
        merged = std::move(shard);
      } else {
        mc::merge_into(merged, shard);
      }
    } catch (const std::invalid_argument& e) {
      throw core::InputError({order[i].dir, 0, 0}, "DIR", "shards of one campaign", e.what(),
                             std::string("cannot merge: ") + e.what());
    }
    const std::filesystem::path store = std::filesystem::path(order[i].dir) / mc::kStoreFile;
    const std::string level = std::filesystem::exists(store) ? "store" : "none";
    if (store_level && *store_level != level) {
      throw core::InputError(
          {order[i].dir, 0, 0}, "DIR", "shards that all have a sample store or none", level,
          "cannot merge: '" + order[i].dir + "' " +
              (level == "none" ? "has no sample store" : "has a sample store") + " and '" +
              order.front().dir + "' " + (level == "none" ? "has one" : "has none"));
    }
    store_level = level;
    if (level == "store") {
      if (!stores.empty()) {
        const mc::StoreReader a(stores.front());
        const mc::StoreReader b(store);
        if (!a.layout().compatible(b.layout())) {
          throw core::InputError({store.string(), 0, 0}, "DIR", "shards of one campaign",
                                 "another store",
                                 "cannot merge: '" + store.string() +
                                     "' is a sample store of another level or layout");
        }
      }
      stores.push_back(store);
    }
  }
  provenance.settings["sample_range"] = {merged.first_sample, merged.end_sample};
  merged.provenance = provenance;
  core::prepare_output_folder(out_dir, force);
  if (!stores.empty()) {
    const mc::StoreReader first(stores.front());
    mc::StoreLayout layout = first.layout();
    layout.first_sample = merged.first_sample;
    layout.end_sample = merged.end_sample;
    layout.provenance = core::to_json(provenance).dump();
    mc::concatenate_stores(stores, std::filesystem::path(out_dir) / mc::kStoreFile, layout);
  }
  mc::write_monte_carlo_outputs(merged, out_dir);
  lincov_mc::app::finish_outputs(out_dir, provenance);
  std::cout << "merge: " << dirs.size() << " shards, samples [" << merged.first_sample << ", "
            << merged.end_sample << "); wrote " << out_dir << "/montecarlo.json\n";
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  lincov_mc::core::keep_freed_memory();
  const lincov_mc::app::mpi::Session mpi_session(argc, argv);
  CLI::App app{
      "lincov-mc: linear covariance (LinCov) and Monte Carlo analysis of a closed-loop "
      "spacecraft GN&C system (Geller 2006), and their comparison.",
      "lincov-mc"};
  app.set_version_flag("--version", std::string("lincov-mc ") + lincov_mc::kVersion);
  app.require_subcommand(1);
  app.option_defaults()->always_capture_default();  // --help shows every option's default

  RunOptions o;
  o.argv.assign(argv, argv + argc);
  auto add_force = [&](CLI::App* cmd) {
    cmd->add_flag("--force", o.force,
                  "Replace another run's outputs in the output folder (never other files)");
  };
  auto add_scenario = [&](CLI::App* cmd) {
    cmd->add_option("SCENARIO", o.scenario, "Scenario file (TOML)")->required();
  };
  auto add_filter = [&](CLI::App* cmd) {
    cmd->add_option("--filter", o.filter,
                    "Navigation filter linearization, overriding the scenario: ekf | reference | "
                    "iekf (default: the scenario's filter; iekf iterates "
                    "scenario.iekf_iterations times)");
    cmd->add_option("--error-scale", o.error_scale,
                    "Scale every input error (initial, parameter, noise) by K, reference "
                    "unchanged: the nonlinearity diagnostic (1e-6 <= K <= the limit validate "
                    "prints)")
        ->type_name("K");
    cmd->add_option("--study-index", o.study_index,
                    "Run value I of the scenario's [study] alone (default: lincov runs every "
                    "value; montecarlo and compare the file's own value)");
  };
  auto add_mc = [&](CLI::App* cmd) {
    cmd->add_option("--samples", o.samples, "N samples, or a shard A:B (samples A..B-1)")
        ->type_name("N|A:B");
    cmd->add_option("--seed", o.seed, "Master random seed, 0 to 2^64-1")->type_name("S");
    cmd->add_option("--threads", o.threads, "Worker threads, 0 to 1024 (0: all cores)")
        ->type_name("T");
    cmd->add_flag("--quiet", o.quiet, "No progress lines on stderr");
    cmd->add_option("--store", o.store,
                    "Per-sample values kept in store.h5: none, keytimes (default) or full "
                    "(with the output grid)");
    cmd->add_option("--resume", o.resume,
                    "Continue the interrupted run in this folder (the same scenario and options)");
    cmd->add_option("--max-failures", o.max_failures,
                    "Stop after more than F samples failed (default -1: never)");
    cmd->add_option("--checkpoint-every", o.checkpoint_every_s,
                    "Seconds between checkpoints (default 30; also on SIGINT/SIGTERM)");
  };

  CLI::App* validate =
      app.add_subcommand("validate", "Check a scenario file and print what it describes");
  add_scenario(validate);

  CLI::App* lincov = app.add_subcommand("lincov", "Run the linear covariance analysis");
  add_scenario(lincov);
  add_filter(lincov);
  lincov->add_option("--out", o.out_dir, "Output folder");
  lincov->add_flag("--autodiff", o.autodiff,
                   "Use Ceres autodiff Jacobians instead of the hand-written ones");
  add_force(lincov);

  CLI::App* montecarlo = app.add_subcommand("montecarlo", "Run the Monte Carlo analysis");
  add_scenario(montecarlo);
  add_filter(montecarlo);
  add_mc(montecarlo);
  montecarlo->add_option("--out", o.out_dir, "Output folder");
  montecarlo->add_option("--replay", o.replay,
                         "Fly sample I alone and write its whole time history (replay.json)");
  add_force(montecarlo);

  CLI::App* compare =
      app.add_subcommand("compare", "Run LinCov and Monte Carlo and compare their statistics");
  add_scenario(compare);
  add_filter(compare);
  add_mc(compare);
  compare->add_option("--out", o.out_dir, "Output folder");
  compare->add_flag("--autodiff", o.autodiff,
                    "LinCov with Ceres autodiff Jacobians instead of the hand-written ones");
  compare->add_option("--montecarlo", o.montecarlo_dir,
                      "Compare this existing Monte Carlo run (whole, merged or resumed) instead "
                      "of flying one");
  add_force(compare);
  for (CLI::App* cmd : {lincov, compare}) {
    cmd->add_flag("--validity", o.validity,
                  "LinCov's second-order validity index at every update, burn and step, and "
                  "the σ ratio it predicts per row (docs/validity.md)");
  }

  for (CLI::App* cmd : {montecarlo, compare}) {
    cmd->add_option("--only-source", o.only_source,
                    "Fly only this error source in the truth, the flight software as in the "
                    "full run (a budget row, docs/budget.md)")
        ->type_name("NAME");
  }

  CLI::App* budget = app.add_subcommand(
      "budget",
      "Error budget by LinCov: each error source's share of every reported variance "
      "(budget.json, budget_history.csv, summary.md, report.html; docs/budget.md)");
  add_scenario(budget);
  add_filter(budget);
  budget->add_option("--out", o.out_dir, "Output folder");
  budget->add_flag("--autodiff", o.autodiff,
                   "Use Ceres autodiff Jacobians instead of the hand-written ones");
  add_force(budget);

  CLI::App* plan = app.add_subcommand(
      "plan",
      "Choose the midcourse by LinCov: each [planning] option, the least-Δv one that meets "
      "the arrival requirement (plan.json, report.html, summary.md)");
  add_scenario(plan);
  add_filter(plan);
  plan->add_option("--out", o.out_dir, "Output folder");
  plan->add_flag("--autodiff", o.autodiff,
                 "Use Ceres autodiff Jacobians instead of the hand-written ones");
  add_force(plan);
  plan->add_flag("--validity", o.validity,
                 "Each option's validity index and the arrival 3σ and Δv its second-order terms "
                 "predict (docs/validity.md)");

  std::vector<std::string> sweep_sets;
  std::vector<std::string> sweep_outputs;
  bool sweep_plan = false;
  CLI::App* sweep = app.add_subcommand(
      "sweep",
      "Trade study: LinCov (or the plan, --plan) at every point of a 1-D or 2-D grid of scenario "
      "values (sweep.json, sweep.csv, report.html, summary.md; docs/sweeps.md)");
  add_scenario(sweep);
  sweep
      ->add_option("--set", sweep_sets,
                   "A swept key and its values: KEY=V1,V2,... or KEY=lo:hi:n[:lin|:log]; once for "
                   "a 1-D grid, twice for 2-D (KEY: a dotted key, maneuvers.midcourse.t_s or "
                   "maneuvers[1].t_s)")
      ->type_name("KEY=VALUES")
      ->allow_extra_args(false)  // one value per --set: a following SCENARIO stays SCENARIO
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->required();
  sweep->add_flag("--plan", sweep_plan,
                  "Run the plan of the scenario's [planning] at each point instead of LinCov");
  sweep
      ->add_option("--output", sweep_outputs,
                   "LinCov outputs: arrival, dv or KEYTIME:MATRIX:BLOCK (MATRIX D_true, D_nav, "
                   "P_true, P_hat); repeatable (default: arrival and dv)")
      ->type_name("O")
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  sweep->add_option("--threads", o.threads, "Worker threads, 0 to 1024 (0: all cores)")
      ->type_name("T");
  sweep->add_option("--filter", o.filter,
                    "Navigation filter linearization, overriding the scenario: ekf | reference | "
                    "iekf");
  sweep->add_option("--error-scale", o.error_scale, "Scale every input error by K, as for lincov")
      ->type_name("K");
  sweep->add_option("--out", o.out_dir, "Output folder");
  sweep->add_flag("--autodiff", o.autodiff,
                  "Use Ceres autodiff Jacobians instead of the hand-written ones");
  add_force(sweep);

  std::string check_scenario;
  std::string check_points = "20";
  std::string check_json;
  CLI::App* check = app.add_subcommand("check-jacobians",
                                       "Check every hand-written Jacobian against Ceres autodiff");
  check->add_option("SCENARIO", check_scenario, "Scenario file (validated; optional)");
  check->add_option("--points", check_points, "Random points per function, 1 to 10^6")
      ->type_name("K");
  check->add_option("--seed", o.seed, "Seed of the random points, 0 to 2^64-1")->type_name("S");
  check->add_option("--json", check_json, "Also write the results as JSON to this file");

  std::vector<std::string> merge_dirs;
  std::string merge_out;
  CLI::App* merge =
      app.add_subcommand("merge", "Merge Monte Carlo shards (their output folders) exactly");
  merge->add_option("DIR", merge_dirs, "Shard output folders")->required();
  merge->add_option("--out", merge_out, "Output folder")->required();
  add_force(merge);

  lincov_mc::app::CampaignOptions campaign_options;
  campaign_options.argv = o.argv;
  CLI::App* campaign = app.add_subcommand(
      "campaign",
      "Run every case of a campaign file (a compare each), skipping complete cases and resuming "
      "an interrupted one; campaign.json and report.html (docs/campaigns.md)");
  campaign->add_option("CAMPAIGN", campaign_options.file, "Campaign file (TOML)")->required();
  campaign->add_option("--out", campaign_options.out_dir,
                       "Output folder (a new one, or this campaign's to continue it)");
  campaign
      ->add_option("--threads", campaign_options.threads,
                   "Worker threads, 0 to 1024 (0: all cores)")
      ->type_name("T");
  campaign->add_flag("--quiet", campaign_options.quiet, "No progress lines on stderr");
  campaign->add_option("--checkpoint-every", campaign_options.checkpoint_every_s,
                       "Seconds between checkpoints (default 30; also on SIGINT/SIGTERM)");

  try {
    // An unknown first word is named (CLI11 would only say "not expected").
    if (argc > 1 && argv[1][0] != '-') {
      std::vector<std::string> names;
      for (const CLI::App* sub : app.get_subcommands({})) names.push_back(sub->get_name());
      lincov_mc::app::check_subcommand(argv[1], names);
    }
  } catch (const core::InputError& e) {
    return lincov_mc::app::mpi::bad_input(e.what());
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; usage errors are bad input.
    const int status = lincov_mc::app::mpi::root() ? app.exit(e) : e.get_exit_code();
    return status == 0 ? kExitOk : kExitBadInput;
  }

  // Under MPI the Monte Carlo commands use every rank; the others run on rank 0 alone.
  if (!lincov_mc::app::mpi::root() && !montecarlo->parsed() && !compare->parsed() &&
      !campaign->parsed()) {
    return kExitOk;
  }
  try {
    if (validate->parsed()) return run_validate(o);
    if (lincov->parsed()) return run_lincov_command(o);
    if (budget->parsed()) return run_budget_command(o);
    if (montecarlo->parsed()) return run_montecarlo_command(o);
    if (compare->parsed()) return run_compare_command(o);
    if (plan->parsed()) {
      RunValues v;
      const core::Scenario scenario = load_run_scenario(o, v);  // checked before any work
      return lincov_mc::app::run_plan_command({o.scenario, o.out_dir, system_request(o, v),
                                               o.filter, o.autodiff, o.force,
                                               run_provenance("plan", o, v, scenario), o.validity});
    }
    if (sweep->parsed()) {
      RunValues v;
      const core::Scenario scenario = load_run_scenario(o, v);  // checked before any work
      return lincov_mc::app::run_sweep_command(
          {o.scenario, o.out_dir, sweep_sets, sweep_outputs, sweep_plan, v.threads,
           system_request(o, v), o.autodiff, o.force, run_provenance("sweep", o, v, scenario)});
    }
    if (campaign->parsed()) return lincov_mc::app::run_campaign(campaign_options);
    if (merge->parsed()) return run_merge(merge_dirs, merge_out, o.force, o.argv);
    if (check->parsed())
      return run_check_jacobians(check_scenario, check_points, o.seed, check_json);
  } catch (const core::InputError& e) {
    return lincov_mc::app::mpi::bad_input(e.what());
  } catch (const std::exception& e) {
    return lincov_mc::app::mpi::internal_error(std::string("lincov-mc: internal error: ") +
                                               core::escape_terminal(e.what()));
  }
  return kExitBadInput;
}
