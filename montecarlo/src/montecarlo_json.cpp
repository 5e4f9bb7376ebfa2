#include "lincov_mc/montecarlo/montecarlo_json.hpp"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "lincov_mc/core/atomic_file.hpp"
#include "lincov_mc/core/eigen_json.hpp"
#include "lincov_mc/core/engine_results_json.hpp"
#include "lincov_mc/core/provenance.hpp"
#include "lincov_mc/core/statistic.hpp"
#include "lincov_mc/montecarlo/binary_io.hpp"

namespace lincov_mc::montecarlo {

namespace {

using Json = nlohmann::ordered_json;

using core::matrix_json;
using core::vector_json;

constexpr const char* kFile = "montecarlo.json";

/// A NEES or NIS verdict by name.
Consistency read_consistency(const Json& j) {
  const std::string word = j.get<std::string>();
  if (const std::optional<Consistency> c = consistency_from_string(word)) return *c;
  throw std::invalid_argument(std::string(kFile) + ": unknown consistency verdict \"" + word +
                              "\"");
}

// --- Reading ------------------------------------------------------------------------------------

const Json& at(const Json& j, const char* key) {
  if (!j.is_object() || !j.contains(key)) {
    throw std::invalid_argument(std::string("montecarlo.json: missing field \"") + key + "\"");
  }
  return j.at(key);
}

Json nees_json(const NeesRow& r) {
  Json j;
  if (!r.block.empty()) j["block"] = r.block;
  j["mean"] = r.mean;
  j["dof_total"] = r.dof_total;
  j["mean_dof"] = r.mean_dof;
  j["band"] = {r.band.low, r.band.high};
  j["verdict"] = r.verdict;
  j["beyond_threshold"] = r.beyond_threshold;
  return j;
}

/// consistency.hpp's summary: NEES per key time (whole state, per block), NIS per sensor and the
/// diverged samples (docs/montecarlo.md, "Filter consistency").
Json consistency_json(const ConsistencySummary& c) {
  Json nees = Json::array();
  for (const NeesKeyTime& k : c.nees) {
    Json row = nees_json(k.all);
    Json blocks = Json::array();
    for (const NeesRow& b : k.blocks) blocks.push_back(nees_json(b));
    nees.push_back({{"name", k.name}, {"t_s", k.t_s}});
    for (auto& [key, value] : row.items()) nees.back()[key] = value;
    nees.back()["blocks"] = std::move(blocks);
  }
  Json nis = Json::array();
  for (const NisRow& r : c.nis) {
    nis.push_back({{"sensor", r.sensor},
                   {"nis_sum", r.nis_sum},
                   {"dof_sum", r.dof_sum},
                   {"mean_per_dof", r.mean_per_dof},
                   {"band", {r.band.low, r.band.high}},
                   {"verdict", r.verdict}});
  }
  return {{"confidence", kConsistencyConfidence},
          {"consistent", c.consistent()},
          {"nees", std::move(nees)},
          {"nis", std::move(nis)},
          {"divergence",
           {{"tail_probability", kDivergenceTailProbability},
            {"diverged_samples", c.diverged_samples.size()},
            {"indices", c.diverged_samples}}}};
}

/// The layouts of the run's statistics (core/engine_results_json.hpp).
core::ResultLayouts result_layouts(const MonteCarloRun& run) {
  return {run.truth_blocks, run.nav_blocks, run.report_blocks, run.dv_labels};
}

}  // namespace

nlohmann::ordered_json monte_carlo_to_json(const MonteCarloRun& run) {
  Json j;
  j["format"] = kMonteCarloFormat;
  j["samples"] = run.sample_count();
  j["sample_range"] = {run.first_sample, run.end_sample};
  j["completed_samples"] = run.completed_samples();
  j["failed_samples"] = run.failed_samples();
  j["complete"] = run.complete;
  j["seed"] = run.seed;
  j["threads"] = run.threads;
  j["timing_s"] = run.timing_s;
  j["system"] = run.system;
  j["initial_dispersion_covariance"] = matrix_json(run.initial_dispersion_covariance);
  j["initial_knowledge_covariance"] = matrix_json(run.initial_knowledge_covariance);
  core::put_engine_results(j, run.results, result_layouts(run));

  Json check = Json::array();
  for (const DrawCheckRow& r : run.draw_check) {
    check.push_back({{"quantity", r.quantity},
                     {"block", r.block},
                     {"component", r.component},
                     {"expected_sigma", r.expected_sigma},
                     {"sample_sigma", r.sample_sigma},
                     {"ratio_interval", {r.ratio_low, r.ratio_high}},
                     {"inside", r.inside}});
  }
  j["draw_check"] = {{"confidence", kDrawCheckConfidence},
                     {"consistent", run.draws_consistent()},
                     {"rows", std::move(check)}};

  Json counters = Json::array();
  for (const CounterSummary& c : run.counters) {
    counters.push_back({{"name", c.name},
                        {"total", c.total},
                        {"samples_with_any", c.samples_with_any},
                        {"max", c.max}});
  }
  j["counters"] = std::move(counters);
  j["consistency"] = consistency_json(run.consistency);

  const ReferenceEvents& ev = run.reference;
  Json ref;
  Json rk = Json::array();
  for (std::size_t k = 0; k < ev.key_names.size(); ++k) {
    rk.push_back({{"name", ev.key_names[k]}, {"t_s", ev.key_t_s[k]}});
  }
  Json rm = Json::array();
  for (std::size_t k = 0; k < ev.maneuver_names.size(); ++k) {
    rm.push_back({{"name", ev.maneuver_names[k]},
                  {"t_s", ev.maneuver_t_s[k]},
                  {"dv_commanded", vector_json(ev.dv_commanded[k])},
                  {"dv_applied", vector_json(ev.dv_applied[k])}});
  }
  ref["key_times"] = std::move(rk);
  ref["maneuvers"] = std::move(rm);
  ref["grid_t_s"] = ev.grid_t_s;
  j["reference"] = std::move(ref);

  Json failures = Json::array();
  for (const SampleFailure& f : run.sums.failures) {
    failures.push_back({{"index", f.index}, {"t_s", f.t_s}, {"reason", f.reason}});
  }
  j["failures"] = std::move(failures);
  j["provenance"] = core::to_json(run.provenance);
  return j;
}

MonteCarloRun monte_carlo_from_json(const nlohmann::ordered_json& j) {
  MonteCarloRun run;
  const std::string format = at(j, "format").is_string() ? at(j, "format").get<std::string>() : "";
  if (format != kMonteCarloFormat) {
    throw std::invalid_argument("montecarlo.json: format \"" + format + "\", expected \"" +
                                kMonteCarloFormat + "\"");
  }
  const Json& range = at(j, "sample_range");
  if (!range.is_array() || range.size() != 2) {
    throw std::invalid_argument("montecarlo.json: sample_range must be [A, B]");
  }
  run.first_sample = range[0].get<long>();
  run.end_sample = range[1].get<long>();
  run.seed = at(j, "seed").get<std::uint64_t>();
  run.threads = at(j, "threads").get<int>();
  run.timing_s = core::number_from_json(at(j, "timing_s"), kFile);
  run.system = at(j, "system").get<std::string>();
  run.initial_dispersion_covariance =
      core::matrix_from_json(at(j, "initial_dispersion_covariance"), kFile);
  run.initial_knowledge_covariance =
      core::matrix_from_json(at(j, "initial_knowledge_covariance"), kFile);

  const Json& ref = at(j, "reference");
  for (const Json& k : at(ref, "key_times")) {
    run.reference.key_names.push_back(at(k, "name").get<std::string>());
    run.reference.key_t_s.push_back(core::number_from_json(at(k, "t_s"), kFile));
  }
  for (const Json& m : at(ref, "maneuvers")) {
    run.reference.maneuver_names.push_back(at(m, "name").get<std::string>());
    run.reference.maneuver_t_s.push_back(core::number_from_json(at(m, "t_s"), kFile));
    run.reference.dv_commanded.push_back(core::vector_from_json(at(m, "dv_commanded"), kFile));
    run.reference.dv_applied.push_back(core::vector_from_json(at(m, "dv_applied"), kFile));
  }
  for (const Json& t : at(ref, "grid_t_s"))
    run.reference.grid_t_s.push_back(core::number_from_json(t, kFile));

  core::EngineResultsRead read = core::engine_results_from_json(j, kFile);
  if (!read.grid_covariances) {
    throw std::invalid_argument("montecarlo.json: missing field \"cov\" of \"grid\"");
  }
  run.results = std::move(read.results);
  run.truth_blocks = std::move(read.layouts.truth);
  run.nav_blocks = std::move(read.layouts.nav);
  run.report_blocks = std::move(read.layouts.report);
  run.dv_labels = std::move(read.layouts.dv_labels);
  for (const Json& r : at(at(j, "draw_check"), "rows")) {
    DrawCheckRow row;
    row.quantity = at(r, "quantity").get<std::string>();
    row.block = at(r, "block").get<std::string>();
    row.component = at(r, "component").get<int>();
    row.expected_sigma = core::number_from_json(at(r, "expected_sigma"), kFile);
    row.sample_sigma = core::number_from_json(at(r, "sample_sigma"), kFile);
    const Json& interval = at(r, "ratio_interval");
    row.ratio_low = core::number_from_json(interval.at(0), kFile);
    row.ratio_high = core::number_from_json(interval.at(1), kFile);
    row.inside = at(r, "inside").get<bool>();
    run.draw_check.push_back(std::move(row));
  }
  for (const Json& c : at(j, "counters")) {
    CounterSummary summary;
    summary.name = at(c, "name").get<std::string>();
    summary.total = core::number_from_json(at(c, "total"), kFile);
    summary.samples_with_any = at(c, "samples_with_any").get<long>();
    summary.max = core::number_from_json(at(c, "max"), kFile);
    run.counter_names.push_back(summary.name);
    run.counters.push_back(std::move(summary));
  }
  const Json& consistency = at(j, "consistency");
  const auto read_band = [&](const Json& b) {
    return ConsistencyBand{core::number_from_json(b.at(0), kFile),
                           core::number_from_json(b.at(1), kFile)};
  };
  const auto read_nees = [&](const Json& r) {
    NeesRow row;
    row.block = r.contains("block") ? r.at("block").get<std::string>() : "";
    row.mean = core::number_from_json(at(r, "mean"), kFile);
    row.dof_total = at(r, "dof_total").get<long>();
    row.mean_dof = core::number_from_json(at(r, "mean_dof"), kFile);
    row.band = read_band(at(r, "band"));
    row.verdict = read_consistency(at(r, "verdict"));
    row.beyond_threshold = at(r, "beyond_threshold").get<long>();
    return row;
  };
  for (const Json& k : at(consistency, "nees")) {
    NeesKeyTime row;
    row.name = at(k, "name").get<std::string>();
    row.t_s = core::number_from_json(at(k, "t_s"), kFile);
    row.all = read_nees(k);
    for (const Json& b : at(k, "blocks")) row.blocks.push_back(read_nees(b));
    run.consistency.nees.push_back(std::move(row));
  }
  for (const Json& r : at(consistency, "nis")) {
    NisRow row;
    row.sensor = at(r, "sensor").get<std::string>();
    row.nis_sum = core::number_from_json(at(r, "nis_sum"), kFile);
    row.dof_sum = core::number_from_json(at(r, "dof_sum"), kFile);
    row.mean_per_dof = core::number_from_json(at(r, "mean_per_dof"), kFile);
    row.band = read_band(at(r, "band"));
    row.verdict = read_consistency(at(r, "verdict"));
    run.consistency.nis.push_back(std::move(row));
  }
  run.consistency.diverged_samples =
      at(at(consistency, "divergence"), "indices").get<std::vector<long>>();
  run.sums.diverged = run.consistency.diverged_samples;
  for (const Json& f : at(j, "failures")) {
    run.sums.failures.push_back({at(f, "index").get<long>(),
                                 core::number_from_json(at(f, "t_s"), kFile),
                                 at(f, "reason").get<std::string>()});
  }
  run.sums.samples = at(j, "completed_samples").get<long>();
  run.complete = at(j, "complete").get<bool>();
  run.next_sample = run.complete ? run.end_sample
                                 : run.first_sample + run.sums.samples +
                                       static_cast<long>(run.sums.failures.size());
  run.provenance = core::provenance_from_json(at(j, "provenance"));
  return run;
}

std::string monte_carlo_json_text(const MonteCarloRun& run) {
  return monte_carlo_to_json(run).dump(1);
}

void write_monte_carlo_json(const MonteCarloRun& run, const std::filesystem::path& file) {
  core::write_file_atomically(file, monte_carlo_json_text(run) + '\n');
}

void write_monte_carlo_outputs(const MonteCarloRun& run, const std::filesystem::path& dir) {
  BinaryWriter w;
  run.sums.write(w);
  core::write_file_atomically(dir / kSumsFile, w.take());
  write_monte_carlo_json(run, dir / kMonteCarloFile);
}

MonteCarloRun read_monte_carlo_outputs(const std::filesystem::path& dir) {
  MonteCarloRun run = read_monte_carlo_json(dir / kMonteCarloFile);
  const std::filesystem::path sums_file = dir / kSumsFile;
  std::ifstream in(sums_file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + sums_file.string());
  std::ostringstream bytes;
  bytes << in.rdbuf();
  const std::string data = bytes.str();
  BinaryReader r(data);
  RunSums sums;
  try {
    sums = RunSums::read(r);
  } catch (const std::exception& e) {
    throw std::invalid_argument(sums_file.string() + ": " + e.what());
  }
  if (!r.at_end()) throw std::invalid_argument(sums_file.string() + ": trailing bytes");
  const core::EngineResults from_json = run.results;
  const std::vector<SampleFailure> failures = run.sums.failures;
  const ConsistencySummary consistency_from_json = run.consistency;
  if (!sums.same_shape(zero_sums(run)) || sums.samples != run.sums.samples ||
      !(sums.failures == failures) || sums.diverged != run.sums.diverged) {
    throw std::invalid_argument(sums_file.string() + " does not belong to " +
                                (dir / kMonteCarloFile).string() +
                                " (another shape, sample count or failures)");
  }
  run.sums = std::move(sums);
  reduce_statistics(run);
  if (!core::results_identical(run.results, from_json) ||
      !(run.consistency == consistency_from_json)) {
    throw std::invalid_argument(sums_file.string() + " and " + (dir / kMonteCarloFile).string() +
                                " give different statistics (one of them was changed)");
  }
  return run;
}

MonteCarloRun read_monte_carlo_json(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + file.string());
  Json j;
  try {
    j = Json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(file.string() + ": not valid JSON: " + e.what());
  }
  return monte_carlo_from_json(j);
}

}  // namespace lincov_mc::montecarlo
