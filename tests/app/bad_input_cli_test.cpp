// Every documented class of bad input through every command that flies a scenario (validate,
// lincov, montecarlo, compare, plan) of the real executable: exit 2, one line on stderr naming
// file:line: and the key, nothing on stdout, and no --out folder created. Then the strict
// command line: every numeric option out of range or malformed exits 2 naming the option, before
// any work. The scenario cases are tests/core/scenario_mutation.hpp's error_cases() (the schema's
// kinds) and range_cases() (physical ranges and derived quantities, docs/scenarios.md).

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../core/scenario_mutation.hpp"
#include "cli_support.hpp"

namespace lincov_mc::app {
namespace {

namespace fs = std::filesystem;
using ::lincov_mc::testing::apply;
using ::lincov_mc::testing::MutatedFile;
using ::lincov_mc::testing::Mutation;
using ::lincov_mc::testing::scratch_dir;

using testing::CountLines;
using testing::Quoted;
using testing::RunResult;

// Runs `lincov-mc ARGS` (ARGS shell-quoted by the caller), its output in the scratch folder.
RunResult RunCli(const std::string& args, const std::string& tag) {
  return testing::RunCli(args, scratch_dir(), tag);
}

std::vector<Mutation> AllCases() {
  std::vector<Mutation> all = ::lincov_mc::testing::error_cases();
  for (Mutation& m : ::lincov_mc::testing::range_cases()) all.push_back(std::move(m));
  return all;
}

const char* const kCommands[] = {"validate", "lincov", "montecarlo", "compare", "plan"};

class BadScenarioTest : public ::testing::TestWithParam<Mutation> {};

TEST_P(BadScenarioTest, EveryCommandExitsTwoNamingFileLineKeyAndWritesNothing) {
  const Mutation& m = GetParam();
  const MutatedFile f = apply(m);
  for (const std::string command : kCommands) {
    SCOPED_TRACE(command);
    const fs::path out_dir = scratch_dir() / (m.name + "_" + command + "_out");
    fs::remove_all(out_dir);
    std::string args = command + " " + Quoted(f.path.string());
    if (command != "validate") args += " --out " + Quoted(out_dir.string());
    if (command == "montecarlo" || command == "compare") args += " --samples 10 --quiet";
    const RunResult r = RunCli(args, m.name + "_" + command);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_TRUE(r.out.empty()) << "stdout: " << r.out;
    ASSERT_EQ(CountLines(r.err), 1u) << r.err;
    const std::string prefix = f.path.string() + ":" + std::to_string(f.expected_line) + ":";
    EXPECT_EQ(r.err.rfind(prefix, 0), 0u) << r.err;
    if (!m.key.empty()) {
      EXPECT_NE(r.err.find("'" + m.key + "'"), std::string::npos) << r.err;
    }
    EXPECT_NE(r.err.find(m.message_part), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out_dir)) << out_dir;
  }
}

INSTANTIATE_TEST_SUITE_P(AllKinds, BadScenarioTest, ::testing::ValuesIn(AllCases()),
                         [](const ::testing::TestParamInfo<Mutation>& info) {
                           return info.param.name;
                         });

// A bad command-line value: the command, its arguments, the option the message must name, and a
// piece of the expectation.
struct BadOption {
  std::string name;
  std::string args;  // after the subcommand; SCENARIO is replaced by the scenario path
  std::string option;
  std::string message_part;
};

void PrintTo(const BadOption& b, std::ostream* os) { *os << b.name; }

std::vector<BadOption> BadOptions() {
  return {
      {"seed_negative", "montecarlo SCENARIO --seed -1", "--seed", "an integer in [0, "},
      {"seed_above_2_64", "montecarlo SCENARIO --seed 18446744073709551616", "--seed",
       "18446744073709551615]"},
      {"seed_not_a_number", "compare SCENARIO --seed 12x", "--seed", "found \"12x\""},
      {"seed_plus_sign", "montecarlo SCENARIO --seed +5", "--seed", "found \"+5\""},
      {"samples_int64_max", "montecarlo SCENARIO --samples 9223372036854775807", "--samples",
       "B <= 1000000000000"},
      {"samples_shard_too_many", "montecarlo SCENARIO --samples 0:2000000", "--samples",
       "B - A <= 1000000"},
      {"samples_negative", "montecarlo SCENARIO --samples -5", "--samples", "found \"-5\""},
      {"samples_empty_shard", "montecarlo SCENARIO --samples 5:5", "--samples", "A < B"},
      {"compare_samples_1", "compare SCENARIO --samples 1", "--samples", "in [4, 1000000]"},
      {"compare_samples_3", "compare SCENARIO --samples 3", "--samples", "in [4, 1000000]"},
      {"compare_samples_shard", "compare SCENARIO --samples 0:10", "--samples", "for compare"},
      {"threads_negative", "montecarlo SCENARIO --threads -1", "--threads", "in [0, 1024]"},
      {"threads_too_many", "compare SCENARIO --threads 100000", "--threads", "in [0, 1024]"},
      {"threads_int_overflow", "montecarlo SCENARIO --threads 99999999999999999999", "--threads",
       "in [0, 1024]"},
      {"points_zero", "check-jacobians SCENARIO --points 0", "--points", "in [1, 1000000]"},
      {"points_too_many", "check-jacobians SCENARIO --points 1000000000", "--points",
       "in [1, 1000000]"},
      {"study_index_negative", "lincov STUDY --study-index -1", "--study-index", "in [0, 2]"},
      {"study_index_too_large", "montecarlo STUDY --study-index 3", "--study-index", "in [0, 2]"},
      {"study_index_without_study", "lincov SCENARIO --study-index 0", "--study-index",
       "has no [study]"},
      {"error_scale_1e300", "montecarlo SCENARIO --error-scale 1e300", "--error-scale",
       "within its range"},
      {"error_scale_zero", "lincov SCENARIO --error-scale 0", "--error-scale", "a factor K in"},
      {"error_scale_nan", "plan PLAN --error-scale nan", "--error-scale", "found \"nan\""},
      {"error_scale_too_small", "compare SCENARIO --error-scale 1e-9", "--error-scale",
       "a factor K in [1e-06, "},
  };
}

class BadOptionTest : public ::testing::TestWithParam<BadOption> {};

TEST_P(BadOptionTest, ExitsTwoNamingTheOptionBeforeAnyWork) {
  const BadOption& b = GetParam();
  const std::string source = LINCOV_MC_SOURCE_DIR;
  std::string args = b.args;
  const auto replace = [&](const std::string& word, const std::string& file) {
    const std::size_t at = args.find(word);
    if (at != std::string::npos) args.replace(at, word.size(), Quoted(source + "/" + file));
  };
  replace("SCENARIO", "scenarios/translational.toml");
  replace("STUDY", "scenarios/example_b_short.toml");
  replace("PLAN", "scenarios/example_a.toml");
  const fs::path out_dir = scratch_dir() / (b.name + "_out");
  fs::remove_all(out_dir);
  if (args.rfind("check-jacobians", 0) != 0) args += " --out " + Quoted(out_dir.string());
  const RunResult r = RunCli(args, b.name);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(r.out.empty()) << "stdout: " << r.out;
  ASSERT_EQ(CountLines(r.err), 1u) << r.err;
  EXPECT_EQ(r.err.rfind("command line: option '" + b.option + "'", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(b.message_part), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out_dir)) << out_dir;
}

INSTANTIATE_TEST_SUITE_P(AllOptions, BadOptionTest, ::testing::ValuesIn(BadOptions()),
                         [](const ::testing::TestParamInfo<BadOption>& info) {
                           return info.param.name;
                         });

TEST(StrictCommandLine, UnknownSubcommandIsNamed) {
  const RunResult r = RunCli("valdate scenarios/example_a.toml", "unknown_subcommand");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(r.out.empty());
  ASSERT_EQ(CountLines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("unknown subcommand \"valdate\""), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("validate"), std::string::npos) << r.err;
}

TEST(StrictCommandLine, HelpShowsEveryOptionsDefault) {
  const RunResult r = RunCli("montecarlo --help", "help_montecarlo");
  EXPECT_EQ(r.status, 0) << r.err;
  for (const char* part : {"--samples N|A:B=1000", "--seed S=1", "--threads T=0",
                           "--error-scale K=1", "--out TEXT=out"}) {
    EXPECT_NE(r.out.find(part), std::string::npos) << "no '" << part << "' in\n" << r.out;
  }
}

}  // namespace
}  // namespace lincov_mc::app
