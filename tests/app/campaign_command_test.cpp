// `lincov-mc campaign` through the real executable (docs/campaigns.md): every case a compare in
// its own folder, complete cases skipped, an interrupted campaign continued to the same bits,
// campaign.json and report.html; a bad campaign file refused before any work.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "cli_support.hpp"
#include "lincov_mc/core/input_error.hpp"
#include "lincov_mc/core/output_folder.hpp"
#include "run_outputs.hpp"

namespace lincov_mc::app {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using testing::Q;
using testing::ReadAll;
using testing::RunCli;
using testing::RunResult;
using testing::Scratch;

/// A campaign file in `dir` over the translational scenario.
fs::path WriteCampaign(const fs::path& dir, const std::string& cases,
                       const std::string& extra = "") {
  const fs::path file = dir / "campaign.toml";
  std::ofstream(file) << "[campaign]\nname = \"test\"\nstore = \"none\"\n"
                      << extra << "\n[[cases]]\nname = \"t\"\nscenario = \"" << LINCOV_MC_SOURCE_DIR
                      << "/scenarios/translational.toml\"\n"
                      << cases << "\n";
  return file;
}

TEST(CampaignCommand, RunsEveryCaseAndSkipsCompleteOnes) {
  const fs::path dir = Scratch("campaign_cmd");
  const fs::path out = dir / "out";
  const RunResult r =
      RunCli("campaign campaigns/ci_translational.toml --quiet --out " + Q(out), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const Json j = Json::parse(ReadAll(out / "campaign.json"));
  EXPECT_EQ(j.at("verdict"), "agree");
  ASSERT_EQ(j.at("cases").size(), 2u);
  EXPECT_EQ(j.at("provenance").at("command"), "campaign");
  EXPECT_EQ(j.at("families").at(0).at("error_scales"), Json::array({1.0, 0.1}));
  for (const Json& c : j.at("cases")) {
    EXPECT_EQ(c.at("status"), "ran");
    EXPECT_EQ(c.at("provenance").at("command"), "compare");
    EXPECT_NO_THROW(core::verify_manifest(out / c.at("dir").get<std::string>()));
    EXPECT_LE(c.at("max_abs_ratio_minus_1").get<double>(), c.at("sampling_band").get<double>());
  }
  EXPECT_NO_THROW(core::verify_manifest(out));
  const std::string html = ReadAll(out / "report.html");
  EXPECT_NE(html.find("cases/translational-K0.1-seed3-N60/report.html"), std::string::npos);
  EXPECT_NE(html.find("<svg"), std::string::npos);

  // A case is the compare its command line in the provenance gives.
  const RunResult direct = RunCli(
      "compare scenarios/translational.toml --error-scale 0.1 --seed 3 --samples 60 "
      "--store none --quiet --out " +
          Q(dir / "direct"),
      dir);
  ASSERT_EQ(direct.status, 0) << direct.err;
  EXPECT_EQ(ReadAll(dir / "direct" / "sums.bin"),
            ReadAll(out / "cases" / "translational-K0.1-seed3-N60" / "sums.bin"));

  // Again: both complete, skipped; a case whose manifest is gone runs again.
  const RunResult again =
      RunCli("campaign campaigns/ci_translational.toml --quiet --out " + Q(out), dir);
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_NE(again.out.find("case 2 of 2: translational-K0.1-seed3-N60, complete: skipped"),
            std::string::npos)
      << again.out;
  fs::remove(out / "cases" / "translational-K1-seed3-N60" / "manifest.json");
  const RunResult third =
      RunCli("campaign campaigns/ci_translational.toml --quiet --out " + Q(out), dir);
  ASSERT_EQ(third.status, 0) << third.err;
  const Json k = Json::parse(ReadAll(out / "campaign.json"));
  EXPECT_EQ(k.at("cases").at(0).at("status"), "ran");
  EXPECT_EQ(k.at("cases").at(1).at("status"), "skipped (complete)");
}

TEST(CampaignCommand, ABadCampaignFileIsRefusedBeforeAnyWork) {
  const fs::path dir = Scratch("campaign_bad");
  struct Case {
    std::string cases, extra, names;
  };
  for (const Case& c : {
           Case{"error_scale = [1]\nsamples = [10]", "", "did you mean 'error_scales'"},
           Case{"error_scales = [1e7]\nsamples = [10]", "", "cases[0].error_scales"},
           Case{"error_scales = [1]\nsamples = [10.5]", "", "cases[0].samples[0]"},
           Case{"error_scales = [1]\nsamples = [10]\nfilter = \"ekff\"", "", "filter"},
           Case{"error_scales = [1]\nsamples = [10]", "stor = \"none\"", "did you mean 'store'"},
           Case{"error_scales = [1]\nsamples = [2000000]", "", "'--samples'"},
       }) {
    const fs::path file = WriteCampaign(dir, c.cases, c.extra);
    const RunResult r = RunCli("campaign " + Q(file) + " --out " + Q(dir / "out"), dir);
    EXPECT_EQ(r.status, 2) << c.cases << "\n" << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("campaign.toml:"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out")) << c.cases;
  }
  const RunResult missing =
      RunCli("campaign " + Q(dir / "none.toml") + " --out " + Q(dir / "out"), dir);
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("does not exist"), std::string::npos) << missing.err;
  // A folder holding something else is refused.
  fs::create_directories(dir / "other");
  std::ofstream(dir / "other" / "notes.txt") << "mine";
  const fs::path file = WriteCampaign(dir, "error_scales = [1]\nsamples = [10]");
  const RunResult other = RunCli("campaign " + Q(file) + " --out " + Q(dir / "other"), dir);
  EXPECT_EQ(other.status, 2) << other.err;
  EXPECT_NE(other.err.find("--out"), std::string::npos) << other.err;
}

// SIGTERM during a case, then the same command: the interrupted case resumes and the campaign
// completes with the sums of uninterrupted runs.
TEST(CampaignCommand, AnInterruptedCampaignContinues) {
  const fs::path dir = Scratch("campaign_resume");
  const fs::path file = WriteCampaign(dir, "error_scales = [1, 0.5]\nseeds = [9]\nsamples = [150]");
  const fs::path out = dir / "out";
  const std::string command = std::string("'") + LINCOV_MC_EXE + "' campaign " + Q(file) +
                              " --quiet --threads 1 --checkpoint-every 0.05 --out " + Q(out);
  const std::string cut =
      "(" + command + " >/dev/null 2>&1 & pid=$!; sleep 2.5; kill -TERM $pid; wait $pid)";
  const int raw = std::system(cut.c_str());
  (void)raw;
  if (fs::exists(out / "manifest.json")) GTEST_SKIP() << "the campaign finished before the signal";
  EXPECT_FALSE(fs::exists(out / "campaign.json"));
  const RunResult again =
      RunCli("campaign " + Q(file) + " --quiet --threads 1 --out " + Q(out), dir);
  ASSERT_EQ(again.status, 0) << again.err;
  for (const char* k : {"1", "0.5"}) {
    const fs::path one = dir / (std::string("mc") + k);
    const RunResult mc =
        RunCli(std::string("montecarlo scenarios/translational.toml --error-scale ") + k +
                   " --seed 9 --samples 150 --store none --quiet --out " + Q(one),
               dir);
    ASSERT_EQ(mc.status, 0) << mc.err;
    EXPECT_EQ(ReadAll(one / "sums.bin"),
              ReadAll(out / "cases" / (std::string("t-K") + k + "-seed9-N150") / "sums.bin"))
        << k;
  }
  EXPECT_NO_THROW(core::verify_manifest(out));
}

}  // namespace
}  // namespace lincov_mc::app
