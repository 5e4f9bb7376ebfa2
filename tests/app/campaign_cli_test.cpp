// Campaign integrity through the real executable (docs/montecarlo.md, docs/outputs.md):
// provenance in every output, one run per output folder with its manifest, merge refusing what
// differs, compare of an existing run, checkpoint and resume after SIGKILL and SIGINT, replay.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "cli_support.hpp"
#include "lincov_mc/core/provenance.hpp"
#include "lincov_mc/montecarlo/sample_store.hpp"
#include "run_outputs.hpp"

extern char** environ;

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

Json ReadJson(const fs::path& file) { return Json::parse(ReadAll(file)); }

TEST(CampaignCli, EveryOutputSaysHowItWasMade) {
  const fs::path dir = Scratch("provenance");
  const RunResult r =
      RunCli(std::string("compare ") + kScenario +
                 " --samples 30 --seed 4 --error-scale 0.5 --quiet --out " + Q(dir / "out"),
             dir);
  ASSERT_LE(r.status, 1) << r.err;
  const std::string sha = core::sha256_file(kScenario);
  for (const char* file : {"comparison.json", "lincov.json", "montecarlo.json", "manifest.json"}) {
    const Json j = ReadJson(dir / "out" / file);
    ASSERT_TRUE(j.contains("provenance")) << file;
    const Json& p = j.at("provenance");
    EXPECT_EQ(p.at("scenario").at("sha256"), sha) << file;
    EXPECT_EQ(p.at("command"), "compare") << file;
    EXPECT_EQ(p.at("settings").at("error_scale"), 0.5) << file;
    EXPECT_EQ(p.at("settings").at("seed"), 4) << file;
    EXPECT_EQ(p.at("settings").at("filter"), "ekf") << file;
    EXPECT_EQ(p.at("settings").at("sample_range"), Json({0, 30})) << file;
    EXPECT_EQ(p.at("version"), "0.1.0") << file;
    EXPECT_FALSE(p.at("revision").get<std::string>().empty()) << file;
    EXPECT_FALSE(p.at("finished_utc").get<std::string>().empty()) << file;
    EXPECT_NE(p.at("command_line").dump().find("--error-scale"), std::string::npos) << file;
  }
  EXPECT_NE(ReadAll(dir / "out" / "report.html").find("id=\"provenance\""), std::string::npos);
  EXPECT_NE(ReadAll(dir / "out" / "summary.md").find("## Provenance"), std::string::npos);
  const montecarlo::StoreReader store(dir / "out" / "store.h5");
  EXPECT_EQ(Json::parse(store.layout().provenance).at("scenario").at("sha256"), sha);
  // The manifest lists every file with its digest; nothing of the run is left in .partial.
  const Json manifest = ReadJson(dir / "out" / "manifest.json");
  std::vector<std::string> listed;
  for (const Json& f : manifest.at("files")) {
    listed.push_back(f.at("path"));
    EXPECT_EQ(f.at("sha256"), core::sha256_file(dir / "out" / f.at("path").get<std::string>()));
  }
  for (const char* file :
       {"comparison.json", "lincov.json", "lincov_history.csv", "montecarlo.json", "report.html",
        "store.h5", "sums.bin", "summary.md"}) {
    EXPECT_NE(std::find(listed.begin(), listed.end(), file), listed.end()) << file;
  }
  EXPECT_FALSE(fs::exists(dir / "out" / ".partial"));
}

TEST(CampaignCli, AnOutputFolderHoldsOneRun) {
  const fs::path dir = Scratch("folder");
  const std::string run = std::string("lincov ") + kScenario + " --out " + Q(dir / "out");
  ASSERT_EQ(RunCli(run, dir).status, 0);
  // Again into the same folder: refused, naming --out, nothing changed.
  const std::string before = ReadAll(dir / "out" / "manifest.json");
  RunResult again = RunCli(run, dir);
  EXPECT_EQ(again.status, 2);
  EXPECT_NE(again.err.find("--out"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("--force"), std::string::npos) << again.err;
  EXPECT_EQ(ReadAll(dir / "out" / "manifest.json"), before);
  // --force replaces the run's files.
  EXPECT_EQ(RunCli(run + " --force", dir).status, 0);
  // A file lincov-mc did not write is never removed: refused even with --force.
  std::ofstream(dir / "out" / "notes.txt") << "mine";
  again = RunCli(run + " --force", dir);
  EXPECT_EQ(again.status, 2);
  EXPECT_NE(again.err.find("notes.txt"), std::string::npos) << again.err;
  EXPECT_TRUE(fs::exists(dir / "out" / "notes.txt"));
  // --out naming a file: refused before any work.
  std::ofstream(dir / "file") << "x";
  again =
      RunCli(std::string("montecarlo ") + kScenario + " --samples 5 --out " + Q(dir / "file"), dir);
  EXPECT_EQ(again.status, 2);
  EXPECT_NE(again.err.find("an existing file"), std::string::npos) << again.err;
  EXPECT_EQ(ReadAll(dir / "file"), "x");
}

TEST(CampaignCli, MergeRefusesShardsThatDiffer) {
  const fs::path dir = Scratch("merge_refuses");
  const std::string base = std::string("montecarlo ") + kScenario + " --quiet --store none ";
  auto shard = [&](const std::string& name, const std::string& args) {
    const RunResult r = RunCli(base + args + " --out " + Q(dir / name), dir);
    ASSERT_EQ(r.status, 0) << args << "\n" << r.err;
  };
  shard("a", "--samples 0:6 --seed 3");
  shard("b", "--samples 6:12 --seed 3");
  shard("filter", "--samples 6:12 --seed 3 --filter reference");
  shard("scale", "--samples 6:12 --seed 3 --error-scale 0.1");
  shard("seed", "--samples 6:12 --seed 4");
  shard("overlap", "--samples 4:12 --seed 3");
  shard("gap", "--samples 7:12 --seed 3");
  // The same scenario with one value changed: another digest.
  std::string text = ReadAll(kScenario);
  text += "\n# a comment changes the bytes, and so the digest\n";
  std::ofstream(dir / "edited.toml") << text;
  {
    const RunResult r =
        RunCli(std::string("montecarlo ") + Q(dir / "edited.toml") +
                   " --quiet --store none --samples 6:12 --seed 3 --out " + Q(dir / "digest"),
               dir);
    ASSERT_EQ(r.status, 0) << r.err;
  }
  auto merge = [&](const std::string& other) {
    return RunCli("merge " + Q(dir / "a") + " " + Q(dir / other) + " --out " + Q(dir / "m"), dir);
  };
  const RunResult good = merge("b");
  ASSERT_EQ(good.status, 0) << good.err;
  fs::remove_all(dir / "m");
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"filter", "filter"},   {"scale", "error_scale"}, {"seed", "seed"},
      {"overlap", "overlap"}, {"gap", "missing"},       {"digest", "scenario_sha256"}};
  for (const auto& [name, field] : refused) {
    const RunResult r = merge(name);
    EXPECT_EQ(r.status, 2) << name << "\n" << r.err;
    EXPECT_NE(r.err.find(field), std::string::npos) << name << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir / "m")) << name;
  }
  // One digit of a shard edited: its manifest no longer matches, refused.
  std::string mc = ReadAll(dir / "b" / "montecarlo.json");
  const auto at = mc.find("\"sigma\": [\n");
  ASSERT_NE(at, std::string::npos);
  const auto digit = mc.find_first_of("123456789", at + 12);
  mc[digit] = mc[digit] == '9' ? '8' : static_cast<char>(mc[digit] + 1);
  std::ofstream(dir / "b" / "montecarlo.json", std::ios::binary) << mc;
  const RunResult edited = merge("b");
  EXPECT_EQ(edited.status, 2) << edited.err;
  EXPECT_NE(edited.err.find("changed since the run wrote it"), std::string::npos) << edited.err;
}

TEST(CampaignCli, CompareOfAnExistingRunEqualsAFreshCompare) {
  const fs::path dir = Scratch("compare_existing");
  const std::string opts = " --samples 40 --seed 9 --quiet";
  const RunResult fresh =
      RunCli(std::string("compare ") + kScenario + opts + " --out " + Q(dir / "fresh"), dir);
  ASSERT_LE(fresh.status, 1) << fresh.err;
  ASSERT_EQ(
      RunCli(std::string("montecarlo ") + kScenario + opts + " --out " + Q(dir / "mc"), dir).status,
      0);
  const RunResult later = RunCli(std::string("compare ") + kScenario + " --montecarlo " +
                                     Q(dir / "mc") + " --out " + Q(dir / "later"),
                                 dir);
  EXPECT_EQ(later.status, fresh.status) << later.err;
  auto comparison = [](const fs::path& d) {
    Json j = ReadJson(d / "comparison.json");
    j.erase("provenance");
    j.erase("timing_s");
    return j;
  };
  EXPECT_EQ(comparison(dir / "fresh").dump(1), comparison(dir / "later").dump(1));
  // Shards merged and then compared: the same comparison.
  const std::string shard = std::string("montecarlo ") + kScenario + " --seed 9 --quiet";
  ASSERT_EQ(RunCli(shard + " --samples 0:15 --out " + Q(dir / "s0"), dir).status, 0);
  ASSERT_EQ(RunCli(shard + " --samples 15:40 --out " + Q(dir / "s1"), dir).status, 0);
  ASSERT_EQ(
      RunCli("merge " + Q(dir / "s1") + " " + Q(dir / "s0") + " --out " + Q(dir / "merged"), dir)
          .status,
      0);
  ExpectSameStore(dir / "mc" / "store.h5", dir / "merged" / "store.h5");
  EXPECT_EQ(ReadAll(dir / "mc" / "sums.bin"), ReadAll(dir / "merged" / "sums.bin"));
  const RunResult merged = RunCli(std::string("compare ") + kScenario + " --montecarlo " +
                                      Q(dir / "merged") + " --out " + Q(dir / "cmp_merged"),
                                  dir);
  EXPECT_EQ(merged.status, fresh.status) << merged.err;
  EXPECT_EQ(comparison(dir / "fresh").dump(1), comparison(dir / "cmp_merged").dump(1));
  // A run made with other settings is refused, naming the setting.
  const RunResult other =
      RunCli(std::string("compare ") + kScenario + " --error-scale 0.5 --montecarlo " +
                 Q(dir / "mc") + " --out " + Q(dir / "other"),
             dir);
  EXPECT_EQ(other.status, 2) << other.err;
  EXPECT_NE(other.err.find("error_scale"), std::string::npos) << other.err;
  EXPECT_FALSE(fs::exists(dir / "other"));
}

/// Starts `lincov-mc ARGS...` as a child process (stdout and stderr to files in `dir`).
pid_t Spawn(const std::vector<std::string>& args, const fs::path& dir) {
  std::vector<std::string> all{LINCOV_MC_EXE};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, (dir / "child.out").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, (dir / "child.err").c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

int WaitFor(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

// kill -9 at a random moment (a seeded draw in the run's first seconds), then --resume: the
// statistics, the sums and the store equal an uninterrupted run's to the bit. Then the same
// with SIGINT, which checkpoints and exits 130.
TEST(CampaignCli, ResumeAfterAnInterruptionIsBitIdentical) {
  const fs::path dir = Scratch("resume");
  const std::vector<std::string> run = {
      "montecarlo", kScenario, "--samples",          "96", "--seed", "11", "--threads",
      "2",          "--quiet", "--checkpoint-every", "0.2"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = run;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  {
    const pid_t pid = Spawn(with({"--out", (dir / "whole").string()}), dir);
    ASSERT_GT(pid, 0);
    ASSERT_EQ(WaitFor(pid), 0) << ReadAll(dir / "child.err");
  }
  std::mt19937 generator(20261220);  // the "random moment", reproducible
  std::uniform_int_distribution<int> delay_ms(300, 1500);
  for (int attempt = 0; attempt < 2; ++attempt) {
    const fs::path out = dir / ("killed" + std::to_string(attempt));
    const pid_t pid = Spawn(with({"--out", out.string()}), dir);
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(generator)));
    kill(pid, SIGKILL);
    const int status = WaitFor(pid);
    if (status == 0) continue;  // it finished first: nothing to resume
    EXPECT_EQ(status, 128 + SIGKILL);
    EXPECT_FALSE(fs::exists(out / "manifest.json"));
    std::vector<std::string> resume = with({"--resume", out.string()});
    const pid_t again = Spawn(resume, dir);
    ASSERT_EQ(WaitFor(again), 0) << ReadAll(dir / "child.err");
    EXPECT_EQ(Statistics(out).dump(1), Statistics(dir / "whole").dump(1));
    EXPECT_EQ(ReadAll(out / "sums.bin"), ReadAll(dir / "whole" / "sums.bin"));
    ExpectSameStore(out / "store.h5", dir / "whole" / "store.h5");
    EXPECT_FALSE(fs::exists(out / ".partial"));
    for (const auto& e : fs::recursive_directory_iterator(out)) {
      EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
    }
  }
  {
    const fs::path out = dir / "interrupted";
    const pid_t pid = Spawn(with({"--out", out.string()}), dir);
    std::this_thread::sleep_for(std::chrono::milliseconds(700));
    kill(pid, SIGINT);
    const int status = WaitFor(pid);
    if (status != 0) {
      EXPECT_EQ(status, 128 + SIGINT) << ReadAll(dir / "child.err");
      EXPECT_NE(ReadAll(dir / "child.err").find("--resume"), std::string::npos);
      // Resuming with another setting is refused, naming it; the right options resume.
      const RunResult wrong = RunCli(
          std::string("montecarlo ") + kScenario + " --samples 96 --seed 12 --resume " + Q(out),
          dir);
      EXPECT_EQ(wrong.status, 2) << wrong.err;
      EXPECT_NE(wrong.err.find("seed"), std::string::npos) << wrong.err;
      const pid_t again = Spawn(with({"--resume", out.string()}), dir);
      ASSERT_EQ(WaitFor(again), 0) << ReadAll(dir / "child.err");
      EXPECT_EQ(Statistics(out).dump(1), Statistics(dir / "whole").dump(1));
      ExpectSameStore(out / "store.h5", dir / "whole" / "store.h5");
    }
  }
}

// An interrupted compare resumes too, and its comparison equals an uninterrupted one's.
TEST(CampaignCli, InterruptedCompareResumes) {
  const fs::path dir = Scratch("compare_resume");
  const std::vector<std::string> run = {"compare", kScenario, "--samples",          "80", "--seed",
                                        "13",      "--quiet", "--checkpoint-every", "0.2"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = run;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const pid_t whole = Spawn(with({"--out", (dir / "whole").string()}), dir);
  const int whole_status = WaitFor(whole);
  ASSERT_LE(whole_status, 1) << ReadAll(dir / "child.err");
  const pid_t pid = Spawn(with({"--out", (dir / "cut").string()}), dir);
  std::this_thread::sleep_for(std::chrono::milliseconds(900));
  kill(pid, SIGTERM);
  const int status = WaitFor(pid);
  if (status == whole_status) GTEST_SKIP() << "the compare finished before the signal";
  EXPECT_EQ(status, 128 + SIGTERM) << ReadAll(dir / "child.err");
  EXPECT_FALSE(fs::exists(dir / "cut" / "comparison.json"));
  const pid_t again = Spawn(with({"--resume", (dir / "cut").string()}), dir);
  EXPECT_EQ(WaitFor(again), whole_status) << ReadAll(dir / "child.err");
  auto comparison = [](const fs::path& d) {
    Json j = ReadJson(d / "comparison.json");
    j.erase("provenance");
    j.erase("timing_s");
    return j.dump(1);
  };
  EXPECT_EQ(comparison(dir / "cut"), comparison(dir / "whole"));
  EXPECT_EQ(Statistics(dir / "cut").dump(1), Statistics(dir / "whole").dump(1));
}

// A damaged checkpoint is bad input to --resume (exit 2, naming the option), never a bug.
TEST(CampaignCli, ADamagedCheckpointIsRefused) {
  const fs::path dir = Scratch("damaged_checkpoint");
  fs::create_directories(dir / "run" / ".partial");
  std::ofstream(dir / "run" / ".partial" / "checkpoint.bin", std::ios::binary) << "not one";
  const RunResult r = RunCli(
      std::string("montecarlo ") + kScenario + " --samples 20 --quiet --resume " + Q(dir / "run"),
      dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--resume"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cannot be read"), std::string::npos) << r.err;
}

TEST(CampaignCli, ReplayFliesOneSampleAsInTheCampaign) {
  const fs::path dir = Scratch("replay");
  ASSERT_EQ(RunCli(std::string("montecarlo ") + kScenario +
                       " --samples 12 --seed 21 --quiet --out " + Q(dir / "mc"),
                   dir)
                .status,
            0);
  const RunResult r = RunCli(
      std::string("montecarlo ") + kScenario + " --replay 7 --seed 21 --out " + Q(dir / "replay"),
      dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const Json replay = ReadJson(dir / "replay" / "replay.json");
  EXPECT_EQ(replay.at("sample"), 7);
  const montecarlo::StoreReader store(dir / "mc" / "store.h5");
  const montecarlo::SampleRecord row = store.read(7, 1).front();
  ASSERT_EQ(row.index, 7);
  const Json& keys = replay.at("record").at("key_times");
  ASSERT_EQ(keys.size(), row.key_times.size());
  for (std::size_t k = 0; k < keys.size(); ++k) {
    for (Eigen::Index i = 0; i < row.key_times[k].dx.size(); ++i) {
      EXPECT_EQ(keys[k].at("dx")[static_cast<std::size_t>(i)].get<double>(),
                row.key_times[k].dx(i));
    }
    for (Eigen::Index i = 0; i < row.key_times[k].de.size(); ++i) {
      EXPECT_EQ(keys[k].at("de")[static_cast<std::size_t>(i)].get<double>(),
                row.key_times[k].de(i));
    }
  }
  // The history: steps and every kind of event, in time order.
  const Json& history = replay.at("history");
  std::set<std::string> kinds;
  double t = 0.0;
  for (const Json& e : history) {
    kinds.insert(e.at("event").get<std::string>());
    EXPECT_GE(e.at("t_s").get<double>(), t);
    t = e.at("t_s").get<double>();
  }
  for (const char* kind : {"step", "measurement", "maneuver", "key_time"}) {
    EXPECT_TRUE(kinds.count(kind)) << kind;
  }
}

// The store read back with h5py gives the σ montecarlo.json states (to 1e-12 relative: the
// same numbers summed in another order, in NumPy's two-pass arithmetic).
TEST(CampaignCli, StoreReadByH5pyMatchesTheStatistics) {
  const fs::path dir = Scratch("h5py");
  ASSERT_EQ(RunCli(std::string("montecarlo ") + kScenario +
                       " --samples 50 --seed 2 --quiet --out " + Q(dir / "mc"),
                   dir)
                .status,
            0);
  const fs::path script = dir / "check.py";
  std::ofstream(script) << R"(import sys, json, h5py, numpy as np
d = sys.argv[1]
mc = json.load(open(d + '/montecarlo.json'))
with h5py.File(d + '/store.h5', 'r') as f:
    assert f.attrs['format'] == 'lincov_mc.store/1'
    x = f['key/report_dx'][:]
    worst = 0.0
    for k, key in enumerate(mc['key_times']):
        s = np.std(x[:, k, :], axis=0, ddof=1)
        cov = np.array(key['report_D_true']['cov'])
        want = np.sqrt(np.diag(cov))
        worst = max(worst, float(np.max(np.abs(s - want) / np.maximum(want, 1e-300))))
print('worst relative difference %.3g' % worst)
sys.exit(0 if worst < 1e-12 else 1)
)";
  // Debian's interpreter, which has python3-h5py (scripts/install-deps.sh).
  const std::string command =
      "/usr/bin/python3 '" + script.string() + "' '" + (dir / "mc").string() + "'";
  EXPECT_EQ(std::system(command.c_str()), 0);
}

}  // namespace
}  // namespace lincov_mc::app
