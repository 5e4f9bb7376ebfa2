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

#include "check_jacobians.hpp"
#include "lincov_mc/core/allocator.hpp"
#include "lincov_mc/core/atomic_file.hpp"
#include "lincov_mc/core/input_error.hpp"
#include "lincov_mc/core/jacobian_check.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/core/version.hpp"
#include "lincov_mc/flight/jacobian_checks.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/lincov/lincov_output.hpp"
#include "lincov_mc/montecarlo/monte_carlo.hpp"
#include "lincov_mc/montecarlo/montecarlo_json.hpp"
#include "lincov_mc/systems/translational_system.hpp"
#include "lincov_mc/truth/jacobian_checks.hpp"
#include "lincov_mc/truth/rendezvous_checks.hpp"
#include "lincov_mc/truth/rendezvous_truth.hpp"
#include "lincov_mc/validation/comparison.hpp"
#include "lincov_mc/validation/comparison_json.hpp"
#include "lincov_mc/validation/report.hpp"
#include "plan_command.hpp"
#include "report_inputs.hpp"
#include "study.hpp"
#include "system_factory.hpp"

namespace {

namespace core = lincov_mc::core;

constexpr int kExitOk = 0;
constexpr int kExitVerdictFailed = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitInternal = 3;

/// A command-line value that is wrong: reported like a scenario error, naming the option.
core::InputError bad_option(const std::string& option, const std::string& expected,
                            const std::string& found) {
  return core::InputError({"command line", 0, 0}, option, expected, found,
                          "option '" + option + "': expected " + expected + ", found " + found);
}

/// `--samples N` (samples [0, N)) or `--samples A:B` (the shard [A, B)).
struct SampleRange {
  long first = 0;
  long end = 1000;
};

SampleRange parse_samples(const std::string& text) {
  auto parse_long = [&](std::string_view s) {
    long value = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
    if (ec != std::errc() || ptr != s.data() + s.size() || value < 0) {
      throw bad_option("--samples", "N or A:B with 0 <= A < B (sample indices)", text);
    }
    return value;
  };
  SampleRange range;
  const auto colon = text.find(':');
  if (colon == std::string::npos) {
    range.end = parse_long(text);
  } else {
    range.first = parse_long(std::string_view(text).substr(0, colon));
    range.end = parse_long(std::string_view(text).substr(colon + 1));
  }
  if (range.end <= range.first) {
    throw bad_option("--samples", "N or A:B with 0 <= A < B (sample indices)", text);
  }
  return range;
}

std::optional<core::FilterMode> parse_filter(const std::string& text) {
  if (text.empty()) return std::nullopt;
  if (text == "ekf") return core::FilterMode::kEkf;
  if (text == "reference") return core::FilterMode::kReference;
  throw bad_option("--filter", "\"ekf\" or \"reference\"", "\"" + text + "\"");
}

/// `--error-scale K`: a finite K > 0.
double parse_error_scale(double k) {
  if (!(std::isfinite(k) && k > 0.0)) {
    throw bad_option("--error-scale", "a finite factor > 0", fmt::format("{}", k));
  }
  return k;
}

/// Options shared by the commands that fly a scenario.
struct RunOptions {
  std::string scenario;
  std::string out_dir = "out";
  std::string filter;
  double error_scale = 1.0;
  bool autodiff = false;
  std::string samples = "1000";
  std::uint64_t seed = 1;
  int threads = 0;
  bool quiet = false;
  int study_index = -1;   ///< `--study-index I`: value I of the [study]; -1: none (docs/outputs.md)
  bool validity = false;  ///< `--validity`: LinCov's second-order index (docs/validity.md)
};

/// The scenario of a run: the file, with `--study-index`'s value of its [study] applied if given.
core::Scenario load_run_scenario(const RunOptions& o) {
  const core::Scenario scenario = core::load_scenario(o.scenario);
  if (o.study_index < 0) return scenario;
  return lincov_mc::app::load_study_case(o.scenario, scenario, o.study_index);
}

lincov_mc::app::SystemRequest system_request(const RunOptions& o) {
  return {parse_filter(o.filter), parse_error_scale(o.error_scale)};
}

/// `lincov-mc validate SCENARIO`: checks the file fully and prints what it describes.
int run_validate(const RunOptions& o) {
  const core::Scenario scenario = core::load_scenario(o.scenario);
  std::cout << core::describe(scenario);
  return kExitOk;
}

/// `lincov-mc lincov SCENARIO [--out DIR]`: one LinCov run, lincov.json + CSV histories; a
/// scenario with a [study] runs every value (study.hpp) unless `--study-index` picks one.
int run_lincov_command(const RunOptions& o) {
  const core::Scenario scenario = load_run_scenario(o);
  lincov_mc::lincov::LinCovOptions options;
  options.jacobian_source =
      o.autodiff ? core::JacobianSource::kAutodiff : core::JacobianSource::kHandWritten;
  options.validity = o.validity;
  if (scenario.study && o.study_index < 0) {
    const auto study = lincov_mc::app::run_lincov_study(scenario, system_request(o), options);
    lincov_mc::app::write_study_outputs(study, scenario, o.out_dir);
    std::cout << lincov_mc::app::study_markdown(study);
    std::cout << "lincov: " << scenario.info.name << ", study of " << study.cases.size()
              << " values; wrote " << o.out_dir << "/{study.json,study.md,report.html} and "
              << o.out_dir << "/study/<value>/lincov.json\n";
    return kExitOk;
  }
  const auto system = lincov_mc::app::make_system(scenario, system_request(o));
  const auto results = lincov_mc::lincov::run_lincov(*system, options);
  lincov_mc::lincov::write_lincov_outputs(results, o.out_dir);
  std::cout << "lincov: " << scenario.info.name << ", " << results.steps << " steps in "
            << results.timing_s << " s; wrote " << o.out_dir << "/lincov.json\n";
  return kExitOk;
}

/// The system's event counters over the samples, one phrase each ("measurements_gated: 66 in 27
/// of 30 samples, at most 12 in one"); empty if the system keeps none.
std::string counters_text(const lincov_mc::montecarlo::MonteCarloRun& run) {
  std::string text;
  for (const auto& c : run.counters) {
    if (!text.empty()) text += "; ";
    text += fmt::format("{}: {:g} in {} of {} samples, at most {:g} in one", c.name, c.total,
                        c.samples_with_any, run.sample_count(), c.max);
  }
  return text;
}

/// `lincov-mc montecarlo SCENARIO [--samples N|A:B] [--seed S] [--threads T] [--out DIR]`.
int run_montecarlo_command(const RunOptions& o) {
  const core::Scenario scenario = load_run_scenario(o);
  const SampleRange range = parse_samples(o.samples);
  if (o.threads < 0)
    throw bad_option("--threads", "a count >= 0 (0: all cores)", std::to_string(o.threads));
  const auto system = lincov_mc::app::make_system(scenario, system_request(o));
  lincov_mc::montecarlo::MonteCarloOptions options;
  options.seed = o.seed;
  options.first_sample = range.first;
  options.end_sample = range.end;
  options.threads = o.threads;
  options.progress = !o.quiet;
  const auto run = lincov_mc::montecarlo::run_monte_carlo(*system, options);
  std::filesystem::create_directories(o.out_dir);
  lincov_mc::montecarlo::write_monte_carlo_json(
      run, std::filesystem::path(o.out_dir) / "montecarlo.json");
  std::cout << "montecarlo: " << scenario.info.name << ", samples [" << range.first << ", "
            << range.end << ") in " << run.timing_s << " s; wrote " << o.out_dir
            << "/montecarlo.json\n";
  if (!run.counters.empty()) std::cout << "montecarlo: counters: " << counters_text(run) << "\n";
  if (!run.draws_consistent()) {
    std::cerr << "montecarlo: WARNING: the drawn initial dispersions or errors do not match the "
                 "scenario's covariances (see draw_check in montecarlo.json)\n";
  }
  return kExitOk;
}

/// What the report shows beyond the statistics: the samples and the scenario summary.
/// `data` with LinCov's validity events for the report's validity section (docs/validity.md).
lincov_mc::validation::ReportData with_validity(lincov_mc::validation::ReportData data,
                                                std::vector<lincov_mc::lincov::ValidityEvent> v) {
  data.validity = std::move(v);
  return data;
}

lincov_mc::validation::ReportData report_data(const core::Scenario& scenario, const RunOptions& o,
                                              const lincov_mc::montecarlo::MonteCarloRun& mc) {
  lincov_mc::validation::ReportData data;
  data.samples = &mc.samples;
  data.scenario = lincov_mc::app::scenario_summary(scenario, o.filter, o.autodiff);
  data.scenario.inputs.insert(
      data.scenario.inputs.end(),
      {{"Monte Carlo threads",
        o.threads == 0 ? std::string("all cores") : std::to_string(o.threads)},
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

/// `lincov-mc compare SCENARIO [--samples N] [--seed S] [--threads T] [--out DIR]`: both engines
/// on one system, then the comparison (comparison.json, report.html, summary.md). Exit 1 when
/// the verdict is "disagree".
int run_compare_command(const RunOptions& o) {
  const core::Scenario scenario = load_run_scenario(o);
  const SampleRange range = parse_samples(o.samples);
  if (range.first != 0) {
    throw bad_option("--samples", "a sample count N for compare (shards: montecarlo + merge)",
                     o.samples);
  }
  if (o.threads < 0) {
    throw bad_option("--threads", "a count >= 0 (0: all cores)", std::to_string(o.threads));
  }
  const auto system = lincov_mc::app::make_system(scenario, system_request(o));

  lincov_mc::lincov::LinCovOptions lincov_options;
  lincov_options.jacobian_source =
      o.autodiff ? core::JacobianSource::kAutodiff : core::JacobianSource::kHandWritten;
  lincov_options.validity = o.validity;
  const auto lincov = lincov_mc::lincov::run_lincov(*system, lincov_options);

  lincov_mc::montecarlo::MonteCarloOptions mc_options;
  mc_options.seed = o.seed;
  mc_options.first_sample = 0;
  mc_options.end_sample = range.end;
  mc_options.threads = o.threads;
  mc_options.progress = !o.quiet;
  const auto mc = lincov_mc::montecarlo::run_monte_carlo(*system, mc_options);

  auto setup = lincov_mc::validation::make_setup(*system, static_cast<int>(range.end), o.seed,
                                                 scenario.info.name);
  setup.lincov_time_s = lincov.timing_s;
  setup.montecarlo_time_s = mc.timing_s;
  auto comparison = lincov_mc::validation::compare(lincov, mc.results, setup);
  lincov_mc::validation::annotate_validity(comparison, lincov.validity);

  const std::filesystem::path out(o.out_dir);
  std::filesystem::create_directories(out);
  lincov_mc::lincov::write_lincov_outputs(lincov, out);
  lincov_mc::montecarlo::write_monte_carlo_json(mc, out / "montecarlo.json");
  lincov_mc::validation::write_comparison_outputs(
      comparison, lincov, mc.results, setup,
      with_validity(report_data(scenario, o, mc), lincov.validity), out);
  std::cout << lincov_mc::validation::markdown_summary(comparison);
  std::cout << "compare: verdict " << comparison.verdict() << " (LinCov " << lincov.timing_s
            << " s, Monte Carlo " << mc.timing_s << " s for " << range.end << " samples); wrote "
            << o.out_dir << "/{comparison.json,report.html,summary.md}\n";
  if (!mc.counters.empty())
    std::cout << "compare: Monte Carlo counters: " << counters_text(mc) << "\n";
  if (!mc.draws_consistent()) {
    std::cerr << "compare: WARNING: the drawn initial dispersions or errors do not match the "
                 "scenario's covariances (see draw_check in montecarlo.json)\n";
  }
  return comparison.verdict() == "agree" ? kExitOk : kExitVerdictFailed;
}

/// `lincov-mc check-jacobians [SCENARIO] [--points K] [--json FILE]`: every hand-written
/// Jacobian against Ceres autodiff, one line per function (points, max abs error, max rel error,
/// verdict); exit 1 if any fails. Checked: the truth layer's model functions at K random points
/// along and around rendezvous conditions; the flight software's 6-DOF partials at K random
/// points; the assembled 6-DOF truth model (F_x, F_u, G_w, C_x, H_x, D_x, D_du, D_w) at K random
/// states of the scenario's model (rendezvous_6dof) or, without a scenario, of K random models;
/// and the closed-loop system's hand-written vs autodiff Jacobians along its reference run (the
/// scenario's system if it runs, or, without a scenario, the translational 3-DOF system with its
/// default options).
int run_check_jacobians(const std::string& scenario_path, int points, std::uint64_t seed,
                        const std::string& json_path) {
  std::optional<core::Scenario> scenario;
  if (!scenario_path.empty()) scenario = core::load_scenario(scenario_path);
  if (points < 1) throw bad_option("--points", "a count >= 1", std::to_string(points));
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
    if (scenario->info.system == core::SystemKind::kRendezvous6Dof) {
      const lincov_mc::truth::RendezvousTruth model(
          lincov_mc::truth::make_rendezvous_truth_options(*scenario));
      append(lincov_mc::truth::check_rendezvous_truth_jacobians(model, points, seed));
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

/// `lincov-mc merge DIR... --out DIR`: merges Monte Carlo shards exactly.
int run_merge(const std::vector<std::string>& dirs, const std::string& out_dir) {
  std::vector<lincov_mc::montecarlo::MonteCarloRun> shards;
  for (const std::string& dir : dirs) {
    const std::filesystem::path file = std::filesystem::path(dir) / "montecarlo.json";
    if (!std::filesystem::exists(file)) {
      throw core::InputError({file.string(), 0, 0}, "", "a montecarlo.json written by lincov-mc",
                             "no such file", "no montecarlo.json in '" + dir + "'");
    }
    try {
      shards.push_back(lincov_mc::montecarlo::read_monte_carlo_json(file));
    } catch (const std::exception& e) {
      throw core::InputError({file.string(), 0, 0}, "", "a montecarlo.json written by lincov-mc",
                             e.what(), std::string("not a readable montecarlo.json: ") + e.what());
    }
  }
  lincov_mc::montecarlo::MonteCarloRun merged;
  try {
    merged = lincov_mc::montecarlo::merge_monte_carlo(std::move(shards));
  } catch (const std::invalid_argument& e) {
    throw core::InputError({"command line", 0, 0}, "DIR", "shards of one campaign", e.what(),
                           std::string("cannot merge: ") + e.what());
  }
  std::filesystem::create_directories(out_dir);
  lincov_mc::montecarlo::write_monte_carlo_json(merged,
                                                std::filesystem::path(out_dir) / "montecarlo.json");
  std::cout << "merge: " << dirs.size() << " shards, samples [" << merged.first_sample << ", "
            << merged.end_sample << "); wrote " << out_dir << "/montecarlo.json\n";
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  lincov_mc::core::keep_freed_memory();
  CLI::App app{
      "lincov-mc: linear covariance (LinCov) and Monte Carlo analysis of a closed-loop "
      "spacecraft GN&C system (Geller 2006), and their comparison.",
      "lincov-mc"};
  app.set_version_flag("--version", std::string("lincov-mc ") + lincov_mc::kVersion);
  app.require_subcommand(1);

  RunOptions o;
  auto add_scenario = [&](CLI::App* cmd) {
    cmd->add_option("SCENARIO", o.scenario, "Scenario file (TOML)")->required();
  };
  auto add_filter = [&](CLI::App* cmd) {
    cmd->add_option("--filter", o.filter,
                    "Navigation filter linearization, overriding the scenario: ekf | reference");
    cmd->add_option("--error-scale", o.error_scale,
                    "Scale every input error (initial, parameter, noise) by K, reference "
                    "unchanged: the nonlinearity diagnostic");
    cmd->add_option("--study-index", o.study_index,
                    "Run value I of the scenario's [study] alone (default: lincov runs every "
                    "value; montecarlo and compare the file's own value)");
  };
  auto add_mc = [&](CLI::App* cmd) {
    cmd->add_option("--samples", o.samples, "N samples, or a shard A:B (samples A..B-1)");
    cmd->add_option("--seed", o.seed, "Master random seed");
    cmd->add_option("--threads", o.threads, "Worker threads (0: all cores)");
    cmd->add_flag("--quiet", o.quiet, "No progress lines on stderr");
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

  CLI::App* montecarlo = app.add_subcommand("montecarlo", "Run the Monte Carlo analysis");
  add_scenario(montecarlo);
  add_filter(montecarlo);
  add_mc(montecarlo);
  montecarlo->add_option("--out", o.out_dir, "Output folder");

  CLI::App* compare =
      app.add_subcommand("compare", "Run LinCov and Monte Carlo and compare their statistics");
  add_scenario(compare);
  add_filter(compare);
  add_mc(compare);
  compare->add_option("--out", o.out_dir, "Output folder");
  compare->add_flag("--autodiff", o.autodiff,
                    "LinCov with Ceres autodiff Jacobians instead of the hand-written ones");
  for (CLI::App* cmd : {lincov, compare}) {
    cmd->add_flag("--validity", o.validity,
                  "LinCov's second-order validity index at every update and burn "
                  "(docs/validity.md)");
  }

  CLI::App* plan = app.add_subcommand(
      "plan",
      "Choose the midcourse by LinCov: each [planning] option, the least-Δv one that meets "
      "the arrival requirement (plan.json, report.html, summary.md)");
  add_scenario(plan);
  add_filter(plan);
  plan->add_option("--out", o.out_dir, "Output folder");
  plan->add_flag("--autodiff", o.autodiff,
                 "Use Ceres autodiff Jacobians instead of the hand-written ones");

  std::string check_scenario;
  int check_points = 20;
  std::string check_json;
  CLI::App* check = app.add_subcommand("check-jacobians",
                                       "Check every hand-written Jacobian against Ceres autodiff");
  check->add_option("SCENARIO", check_scenario, "Scenario file (validated; optional)");
  check->add_option("--points", check_points, "Random points per function");
  check->add_option("--seed", o.seed, "Seed of the random points");
  check->add_option("--json", check_json, "Also write the results as JSON to this file");

  std::vector<std::string> merge_dirs;
  std::string merge_out;
  CLI::App* merge =
      app.add_subcommand("merge", "Merge Monte Carlo shards (their output folders) exactly");
  merge->add_option("DIR", merge_dirs, "Shard output folders")->required();
  merge->add_option("--out", merge_out, "Output folder")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; usage errors are bad input.
    const int status = app.exit(e);
    return status == 0 ? kExitOk : kExitBadInput;
  }

  try {
    if (validate->parsed()) return run_validate(o);
    if (lincov->parsed()) return run_lincov_command(o);
    if (montecarlo->parsed()) return run_montecarlo_command(o);
    if (compare->parsed()) return run_compare_command(o);
    if (plan->parsed()) {
      return lincov_mc::app::run_plan_command(
          {o.scenario, o.out_dir, system_request(o), o.filter, o.autodiff});
    }
    if (merge->parsed()) return run_merge(merge_dirs, merge_out);
    if (check->parsed())
      return run_check_jacobians(check_scenario, check_points, o.seed, check_json);
  } catch (const core::InputError& e) {
    std::cerr << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "lincov-mc: internal error: " << e.what() << "\n";
    return kExitInternal;
  }
  return kExitBadInput;
}
