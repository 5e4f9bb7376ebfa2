// `lincov-mc campaign` (campaign.hpp).

#include "campaign.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_values.hpp"
#include "lincov_mc/core/atomic_file.hpp"
#include "lincov_mc/core/campaign_file.hpp"
#include "lincov_mc/core/input_error.hpp"
#include "lincov_mc/core/output_folder.hpp"
#include "lincov_mc/core/provenance.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/montecarlo/run_folder.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/validation/campaign_report.hpp"
#include "mpi_run.hpp"
#include "outputs.hpp"

namespace lincov_mc::app {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;

constexpr int kExitOk = 0;
constexpr int kExitVerdictFailed = 1;

/// K as the command line gives it: the shortest text that reads back to the same double.
std::string number_text(double v) { return fmt::format("{}", v); }

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

/// What the campaign checked of a case before any work.
struct CheckedCase {
  std::string filter;         ///< effective: the case's, else the scenario's
  std::string scenario_name;  ///< [scenario].name
  std::string scenario_sha256;
};

/// Every case's scenario, error scale and sample count, before any work.
std::vector<CheckedCase> check_cases(const core::Campaign& campaign) {
  std::vector<CheckedCase> out;
  for (const core::CampaignCase& c : campaign.cases) {
    const core::Scenario s = systems::load_scenario(c.scenario);
    try {
      (void)check_error_scale(number_text(c.error_scale), s);
    } catch (const core::InputError& e) {
      throw core::InputError(c.where, "error_scales", e.expected(), e.found(),
                             "case " + c.id + ": " + e.message());
    }
    try {
      check_samples_memory(parse_compare_samples(std::to_string(c.samples)), s);
    } catch (const core::InputError& e) {
      throw core::InputError(c.where, "samples", e.expected(), e.found(),
                             "case " + c.id + ": " + e.message());
    }
    out.push_back({c.filter.empty() ? std::string(core::to_string(s.info.filter)) : c.filter,
                   s.info.name, core::sha256_file(c.scenario)});
  }
  return out;
}

/// The campaign's output folder: new or empty, or this campaign's (to continue it).
void check_campaign_folder(const fs::path& out, const core::Campaign& campaign) {
  std::error_code ec;
  if (fs::is_directory(out, ec) && !fs::is_empty(out, ec)) {
    const bool ours = fs::is_directory(out / "cases", ec) || fs::exists(out / "campaign.json", ec);
    if (!ours) {
      throw bad_option("--out", "a new or empty folder, or this campaign's folder (to continue it)",
                       "'" + out.string() + "', a folder holding other files");
    }
    if (fs::exists(out / "campaign.json", ec)) {
      std::string name;
      try {
        name = Json::parse(read_text(out / "campaign.json")).value("name", "");
      } catch (const std::exception&) {
      }
      if (name != campaign.name) {
        throw bad_option("--out", "this campaign's folder (to continue it)",
                         "'" + out.string() + "', the folder of campaign \"" + name + "\"");
      }
    }
    return;
  }
  core::check_output_folder(out, false);
}

enum CaseState { kFresh = 0, kResume = 1, kComplete = 2 };

/// A complete case made with the case's settings (its comparison.json's provenance).
bool made_as(const fs::path& dir, const core::CampaignCase& c, const CheckedCase& k,
             const std::string& store) {
  try {
    const Json p = Json::parse(read_text(dir / "comparison.json")).at("provenance");
    const Json& s = p.at("settings");
    return p.at("scenario").at("sha256") == k.scenario_sha256 && s.at("filter") == k.filter &&
           s.at("error_scale") == c.error_scale && s.at("seed") == c.seed &&
           s.at("sample_range") == Json::array({0, c.samples}) && s.at("store") == store;
  } catch (const std::exception&) {
    return false;
  }
}

CaseState case_state(const fs::path& dir, const core::CampaignCase& c, const CheckedCase& k,
                     const std::string& store) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return kFresh;
  if (montecarlo::has_checkpoint(dir) || mpi::interrupted_under_mpi(dir)) return kResume;
  if (fs::exists(dir / core::kManifestFile, ec)) {
    try {
      core::verify_manifest(dir);
      if (made_as(dir, c, k, store)) return kComplete;
    } catch (const core::InputError&) {
    }
  }
  return kFresh;  // incomplete without a checkpoint, changed, or another case's: run again
}

/// The verdict of a case's comparison.json: "agree" or "disagree" (written by this program; any
/// other value is a damaged case folder).
validation::Verdict read_verdict(const Json& comparison, const std::string& case_id) {
  const std::string word = comparison.at("verdict").get<std::string>();
  if (const std::optional<validation::Verdict> v = validation::verdict_from_string(word)) return *v;
  throw std::runtime_error("campaign case " + case_id + ": comparison.json verdict \"" + word +
                           "\" is neither agree nor disagree");
}

/// A case's entry in campaign.json, from its outputs.
Json case_json(const core::CampaignCase& c, const CheckedCase& k, const fs::path& out,
               const std::string& status, double wall_s, validation::CampaignReportCase& report) {
  const fs::path dir = out / "cases" / c.id;
  const Json cmp = Json::parse(read_text(dir / "comparison.json"));
  Json mc;
  if (fs::exists(dir / "montecarlo.json")) mc = Json::parse(read_text(dir / "montecarlo.json"));
  int outside = 0;
  double deviation = 0.0;
  for (const Json& row : cmp.at("rows")) {
    if (row.at("inside").is_null()) continue;
    if (!row.at("inside").get<bool>()) ++outside;
    if (row.at("ratio").is_number()) {
      deviation = std::max(deviation, std::abs(row.at("ratio").get<double>() - 1.0));
    }
  }
  const Json& interval = cmp.at("family_wise").at("interval");
  const double band = interval.at(0).is_number() ? std::max(interval.at(1).get<double>() - 1.0,
                                                            1.0 - interval.at(0).get<double>())
                                                 : 0.0;
  Json failures = Json::array();
  if (mc.contains("failures")) {
    for (const Json& f : mc.at("failures")) {
      if (failures.size() >= 10) break;
      failures.push_back(f);
    }
  }
  const long failed = mc.value("failed_samples", 0L);
  report = {c.id,
            c.family,
            "cases/" + c.id + "/report.html",
            status,
            read_verdict(cmp, c.id),
            k.scenario_name,
            k.filter,
            c.error_scale,
            c.seed,
            cmp.at("samples").get<long>(),
            failed,
            cmp.at("family_wise").at("rows_compared").get<int>(),
            outside,
            deviation,
            band,
            wall_s};
  return {{"id", c.id},
          {"family", c.family},
          {"dir", "cases/" + c.id},
          {"scenario", c.scenario.string()},
          {"scenario_name", k.scenario_name},
          {"filter", k.filter},
          {"error_scale", c.error_scale},
          {"seed", c.seed},
          {"samples", c.samples},
          {"status", status},
          {"verdict", cmp.at("verdict")},
          {"rows_compared", cmp.at("family_wise").at("rows_compared")},
          {"rows_outside", outside},
          {"family_wise_interval", interval},
          {"max_abs_ratio_minus_1", deviation},
          {"sampling_band", band},
          {"completed_samples", cmp.at("samples")},
          {"failed_samples", failed},
          {"failures_first", failures},
          {"timing_s",
           {{"lincov", cmp.at("timing_s").at("lincov")},
            {"montecarlo", cmp.at("timing_s").at("montecarlo")},
            {"wall", wall_s > 0 ? Json(wall_s) : Json()}}},
          {"provenance", cmp.contains("provenance") ? cmp.at("provenance") : Json()}};
}

/// The families' convergence: per family, its cases by decreasing K.
Json families_json(const std::vector<validation::CampaignReportCase>& cases) {
  Json out = Json::array();
  std::vector<std::string> names;
  for (const auto& c : cases) {
    if (std::find(names.begin(), names.end(), c.family) == names.end()) names.push_back(c.family);
  }
  for (const std::string& name : names) {
    std::vector<const validation::CampaignReportCase*> cs;
    for (const auto& c : cases) {
      if (c.family == name) cs.push_back(&c);
    }
    std::stable_sort(cs.begin(), cs.end(),
                     [](const auto* a, const auto* b) { return a->error_scale > b->error_scale; });
    Json f = {{"name", name},
              {"cases", Json::array()},
              {"error_scales", Json::array()},
              {"max_abs_ratio_minus_1", Json::array()},
              {"sampling_band", Json::array()},
              {"verdicts", Json::array()}};
    for (const auto* c : cs) {
      f["cases"].push_back(c->id);
      f["error_scales"].push_back(c->error_scale);
      f["max_abs_ratio_minus_1"].push_back(c->max_deviation);
      f["sampling_band"].push_back(c->band);
      f["verdicts"].push_back(c->verdict);
    }
    out.push_back(std::move(f));
  }
  return out;
}

std::string summary_markdown(const core::Campaign& campaign,
                             const std::vector<validation::CampaignReportCase>& cases) {
  std::string m = "# Campaign " + campaign.name + "\n\n";
  m += "| case | verdict | outside / compared | max \\|σ ratio − 1\\| | band | status |\n";
  m += "|---|---|---|---|---|---|\n";
  for (const auto& c : cases) {
    m += fmt::format("| {} | {} | {} / {} | {:.4g} | {:.4g} | {} |\n", c.id, to_string(c.verdict),
                     c.rows_outside, c.rows_compared, c.max_deviation, c.band, c.status);
  }
  return m;
}

}  // namespace

int run_campaign(const CampaignOptions& o) {
  const auto t_start = Clock::now();
  const core::Campaign campaign = core::load_campaign(o.file);
  const std::vector<CheckedCase> checked = check_cases(campaign);
  (void)parse_integer("--threads", o.threads, 0, kMaxThreads, "a count (0: all cores)");
  if (!(std::isfinite(o.checkpoint_every_s) && o.checkpoint_every_s > 0.0)) {
    throw bad_option("--checkpoint-every", "a finite number of seconds > 0",
                     fmt::format("{}", o.checkpoint_every_s));
  }
  const fs::path out = o.out_dir;
  check_campaign_folder(out, campaign);
  const core::Provenance provenance = core::make_provenance("campaign", o.argv, o.file);
  mpi::inputs_checked();
  if (mpi::root()) {
    fs::create_directories(out / "cases");
    std::error_code ec;
    for (const char* f : {core::kManifestFile, "campaign.json", "report.html", "summary.md"}) {
      fs::remove(out / f, ec);  // rewritten at the end: until then the folder is incomplete
    }
  }
  mpi::barrier();

  std::vector<std::string> status(campaign.cases.size());
  std::vector<double> wall(campaign.cases.size(), 0.0);
  bool all_agree = true;
  for (std::size_t i = 0; i < campaign.cases.size(); ++i) {
    const core::CampaignCase& c = campaign.cases[i];
    const fs::path dir = out / "cases" / c.id;
    int state = mpi::root() ? case_state(dir, c, checked[i], campaign.store) : kFresh;
    state = mpi::broadcast(state);
    if (mpi::root()) {
      std::cout << fmt::format("campaign: case {} of {}: {}{}\n", i + 1, campaign.cases.size(),
                               c.id,
                               state == kComplete ? ", complete: skipped"
                               : state == kResume ? ", interrupted: resumed"
                                                  : "");
      std::cout.flush();
    }
    if (state == kComplete) {
      status[i] = "skipped (complete)";
      continue;
    }
    CompareRequest r;
    r.scenario = c.scenario.string();
    r.out_dir = dir.string();
    r.filter = c.filter;
    r.error_scale = number_text(c.error_scale);
    r.samples = std::to_string(c.samples);
    r.seed = std::to_string(c.seed);
    r.threads = o.threads;
    r.store = campaign.store;
    r.resume = state == kResume;
    r.force = state == kFresh;
    r.quiet = o.quiet;
    r.checkpoint_every_s = o.checkpoint_every_s;
    r.argv = {"lincov-mc", "compare", r.scenario};
    if (!r.filter.empty()) r.argv.insert(r.argv.end(), {"--filter", r.filter});
    r.argv.insert(r.argv.end(), {"--error-scale", r.error_scale, "--seed", r.seed, "--samples",
                                 r.samples, "--store", r.store, "--out", r.out_dir});
    const auto t0 = Clock::now();
    const int result = run_campaign_compare(r);
    wall[i] = std::chrono::duration<double>(Clock::now() - t0).count();
    if (result >= 128) {
      if (mpi::root()) {
        std::cerr << "campaign: interrupted in case " << c.id
                  << "; run the same command again to continue (complete cases are skipped, "
                     "this one resumes)\n";
      }
      return result;
    }
    status[i] = state == kResume ? "resumed" : "ran";
  }
  if (!mpi::root()) return kExitOk;

  Json cases = Json::array();
  std::vector<validation::CampaignReportCase> report_cases;
  for (std::size_t i = 0; i < campaign.cases.size(); ++i) {
    validation::CampaignReportCase rc;
    cases.push_back(case_json(campaign.cases[i], checked[i], out, status[i], wall[i], rc));
    all_agree = all_agree && rc.verdict == validation::Verdict::kAgree;
    report_cases.push_back(std::move(rc));
  }
  long agree = 0;
  for (const auto& c : report_cases) agree += c.verdict == validation::Verdict::kAgree ? 1 : 0;
  const Json j = {
      {"format", "lincov-mc campaign"},
      {"format_version", 1},
      {"name", campaign.name},
      {"description", campaign.description},
      {"file", o.file},
      {"verdict", all_agree ? validation::Verdict::kAgree : validation::Verdict::kDisagree},
      {"cases_total", campaign.cases.size()},
      {"cases_agree", agree},
      {"cases_disagree", static_cast<long>(campaign.cases.size()) - agree},
      {"timing_s", std::chrono::duration<double>(Clock::now() - t_start).count()},
      {"cases", cases},
      {"families", families_json(report_cases)}};
  core::write_file_atomically(out / "campaign.json", j.dump(1) + "\n");
  validation::CampaignReportData data{campaign.name, campaign.description, report_cases};
  core::write_file_atomically(out / "report.html", validation::campaign_html_report(data));
  const std::string md = summary_markdown(campaign, report_cases);
  core::write_file_atomically(out / "summary.md", md);
  finish_outputs(out, provenance);
  std::cout << md;
  std::cout << "campaign: " << agree << " of " << campaign.cases.size() << " cases agree; wrote "
            << out.string() << "/{campaign.json,report.html,summary.md}\n";
  return all_agree ? kExitOk : kExitVerdictFailed;
}

}  // namespace lincov_mc::app
