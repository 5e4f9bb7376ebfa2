// Monte Carlo across MPI ranks through the real executable under mpirun on localhost
// (docs/campaigns.md, "MPI"): statistics, sums.bin and store bit-identical to one process for
// 1, 2 and 3 ranks and any thread count; compare under MPI; bad input exits 2 on every rank
// with nothing written; an interrupted run resumes under mpirun to the same bits.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_support.hpp"
#include "run_outputs.hpp"

namespace lincov_mc::app {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using testing::ExpectSameStore;
using testing::Q;
using testing::ReadAll;
using testing::RunCli;
using testing::RunResult;
using testing::Scratch;
using testing::Statistics;

const char* kScenario = "scenarios/translational.toml";

/// `mpirun -n R` with what a root user on one machine needs (docs/campaigns.md).
std::string Mpirun(int ranks) {
  return std::string("'") + LINCOV_MC_MPIEXEC + "' -n " + std::to_string(ranks) +
         " --oversubscribe --allow-run-as-root --bind-to none '" + LINCOV_MC_EXE + "' ";
}

/// Runs a shell command in the repository root, output to files in `dir`.
RunResult Shell(const std::string& command, const fs::path& dir) {
  const std::string full = command + " >'" + (dir / "stdout").string() + "' 2>'" +
                           (dir / "stderr").string() + "' </dev/null";
  const int raw = std::system(full.c_str());
  RunResult r;
  if (raw != -1 && WIFEXITED(raw)) r.status = WEXITSTATUS(raw);
  r.out = ReadAll(dir / "stdout");
  r.err = ReadAll(dir / "stderr");
  return r;
}

const std::string kRun = std::string("montecarlo ") + kScenario + " --samples 41 --seed 5 --quiet";

TEST(MpiCli, MonteCarloIsBitIdenticalForAnyRanksAndThreads) {
  const fs::path dir = Scratch("mpi_montecarlo");
  const RunResult whole = RunCli(kRun + " --threads 2 --out " + Q(dir / "whole"), dir);
  ASSERT_EQ(whole.status, 0) << whole.err;
  for (const auto& [ranks, threads] : {std::pair{1, 1}, {2, 1}, {3, 1}, {2, 2}}) {
    const fs::path out =
        dir / (std::string("r") + std::to_string(ranks) + "t" + std::to_string(threads));
    const RunResult r = Shell(
        Mpirun(ranks) + kRun + " --threads " + std::to_string(threads) + " --out " + Q(out), dir);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(Statistics(out).dump(1), Statistics(dir / "whole").dump(1)) << ranks << " ranks";
    EXPECT_EQ(ReadAll(out / "sums.bin"), ReadAll(dir / "whole" / "sums.bin")) << ranks;
    ExpectSameStore(out / "store.h5", dir / "whole" / "store.h5");
    EXPECT_FALSE(fs::exists(out / ".partial")) << ranks;
    EXPECT_TRUE(fs::exists(out / "manifest.json")) << ranks;
    const Json p = Json::parse(ReadAll(out / "montecarlo.json")).at("provenance");
    if (ranks > 1) {
      EXPECT_EQ(p.at("settings").at("mpi_ranks"), ranks);
    }
    // One process writes and prints: the summary line once.
    const std::string line = "montecarlo: translational, samples";
    EXPECT_EQ(r.out.find(line), r.out.rfind(line)) << r.out;
  }
}

TEST(MpiCli, CompareUnderMpiEqualsOneProcess) {
  const fs::path dir = Scratch("mpi_compare");
  const std::string run = std::string("compare ") + kScenario + " --samples 30 --seed 6 --quiet";
  const RunResult whole = RunCli(run + " --out " + Q(dir / "whole"), dir);
  ASSERT_LE(whole.status, 1) << whole.err;
  const RunResult r = Shell(Mpirun(2) + run + " --threads 1 --out " + Q(dir / "two"), dir);
  EXPECT_EQ(r.status, whole.status) << r.err;
  auto comparison = [](const fs::path& d) {
    Json j = Json::parse(ReadAll(d / "comparison.json"));
    j.erase("provenance");
    j.erase("timing_s");
    return j.dump(1);
  };
  EXPECT_EQ(comparison(dir / "two"), comparison(dir / "whole"));
  EXPECT_EQ(ReadAll(dir / "two" / "sums.bin"), ReadAll(dir / "whole" / "sums.bin"));
  EXPECT_TRUE(fs::exists(dir / "two" / "report.html"));
}

TEST(MpiCli, BadInputExitsTwoOnEveryRankWritingNothing) {
  const fs::path dir = Scratch("mpi_bad");
  struct Case {
    std::string args, names;
  };
  for (const Case& c :
       {Case{"montecarlo scenarios/none.toml --out " + Q(dir / "a"), "none.toml"},
        Case{kRun + " --seed x --out " + Q(dir / "a"), "--seed"},
        Case{std::string("montecarlo ") + kScenario + " --samples 2 --quiet --out " + Q(dir / "a"),
             "--samples"}}) {
    const RunResult r = Shell(Mpirun(3) + c.args, dir);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "a")) << c.args;
    // One message, not one per rank.
    EXPECT_EQ(r.err.find(c.names), r.err.rfind(c.names)) << r.err;
  }
}

// SIGTERM to mpirun while the ranks fly (it forwards the signal; each rank checkpoints, or is
// killed, which its last checkpoint survives), then --resume under mpirun with the same ranks:
// the uninterrupted run's bits. Resuming with another rank count, or without MPI, is refused.
TEST(MpiCli, AnInterruptedRunResumesUnderMpi) {
  const fs::path dir = Scratch("mpi_resume");
  const std::string run = std::string("montecarlo ") + kScenario +
                          " --samples 400 --seed 8 --quiet --threads 1 --checkpoint-every 0.05";
  const RunResult whole = RunCli(run + " --out " + Q(dir / "whole"), dir);
  ASSERT_EQ(whole.status, 0) << whole.err;
  const fs::path out = dir / "cut";
  const RunResult cut =
      Shell(std::string("(") + Mpirun(2) + run + " --out " + Q(out) +
                " & pid=$!; for i in $(seq 200); do " + "[ -f " +
                Q(out / ".partial/mpi/rank-1/.partial/checkpoint.bin") + " ] && [ -f " +
                Q(out / ".partial/mpi/rank-0/.partial/segment-000000001.h5") +
                " ] && break; sleep 0.02; done; kill -TERM $pid; wait $pid)",
            dir);
  if (fs::exists(out / "manifest.json")) GTEST_SKIP() << "the run finished before the signal";
  EXPECT_NE(cut.status, 0);
  const RunResult three = Shell(Mpirun(3) + run + " --resume " + Q(out), dir);
  EXPECT_EQ(three.status, 2) << three.err;
  EXPECT_NE(three.err.find("mpirun -n 2"), std::string::npos) << three.err;
  const RunResult single = RunCli(run + " --resume " + Q(out), dir);
  EXPECT_EQ(single.status, 2) << single.err;
  const RunResult again = Shell(Mpirun(2) + run + " --resume " + Q(out), dir);
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(Statistics(out).dump(1), Statistics(dir / "whole").dump(1));
  EXPECT_EQ(ReadAll(out / "sums.bin"), ReadAll(dir / "whole" / "sums.bin"));
  ExpectSameStore(out / "store.h5", dir / "whole" / "store.h5");
  EXPECT_FALSE(fs::exists(out / ".partial"));
}

TEST(MpiCli, CampaignUnderMpiEqualsOneProcess) {
  const fs::path dir = Scratch("mpi_campaign");
  const std::string run = "campaign campaigns/ci_translational.toml --quiet --threads 1";
  const RunResult one = RunCli(run + " --out " + Q(dir / "one"), dir);
  ASSERT_EQ(one.status, 0) << one.err;
  const RunResult two = Shell(Mpirun(2) + run + " --out " + Q(dir / "two"), dir);
  ASSERT_EQ(two.status, 0) << two.err;
  for (const char* c : {"translational-K1-seed3-N60", "translational-K0.1-seed3-N60"}) {
    EXPECT_EQ(ReadAll(dir / "two" / "cases" / c / "sums.bin"),
              ReadAll(dir / "one" / "cases" / c / "sums.bin"))
        << c;
  }
  Json a = Json::parse(ReadAll(dir / "one" / "campaign.json"));
  Json b = Json::parse(ReadAll(dir / "two" / "campaign.json"));
  EXPECT_EQ(a.at("families").dump(), b.at("families").dump());
}

}  // namespace
}  // namespace lincov_mc::app
