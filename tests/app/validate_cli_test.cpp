// `lincov-mc validate` through the real executable: exit 0 and a summary for the shipped
// scenarios; exit 2, nothing on stdout and ONE line on stderr naming file, line and key for every
// kind of bad input.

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

using ::lincov_mc::testing::apply;
using ::lincov_mc::testing::error_cases;
using ::lincov_mc::testing::MutatedFile;
using ::lincov_mc::testing::Mutation;
using ::lincov_mc::testing::scratch_dir;
using ::lincov_mc::testing::shipped;

using testing::CountLines;
using testing::Quoted;
using testing::RunResult;

// Runs `lincov-mc validate FILE`, its output in the scratch folder.
RunResult Validate(const std::filesystem::path& file, const std::string& tag) {
  return testing::RunCli("validate " + Quoted(file.string()), scratch_dir(), tag);
}

TEST(ValidateCli, ShippedScenariosAreValid) {
  for (const char* name : {"example_a.toml", "example_a_paper.toml", "example_b.toml"}) {
    const RunResult r = Validate(shipped(name), std::string("ok_") + name);
    EXPECT_EQ(r.status, 0) << name << "\n" << r.err;
    EXPECT_TRUE(r.err.empty()) << r.err;
    for (const char* part : {"gyro", "star camera", "optical tracking camera", "thrusters",
                             "momentum wheels", "Maneuvers:", "transfer", "midcourse", "arrival",
                             "cw_target", "null_velocity", "Key times:"}) {
      EXPECT_NE(r.out.find(part), std::string::npos) << name << ": no '" << part << "'\n" << r.out;
    }
  }
}

TEST(ValidateCli, TranslationalScenarioIsValid) {
  const RunResult r = Validate(shipped("translational.toml"), "ok_translational");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  for (const char* part : {"translational_3dof", "Truth dynamics", "range + focal-plane-angle",
                           "thrusters", "Maneuvers:", "transfer", "midcourse", "arrival",
                           "cw_target", "null_velocity", "Key times:"}) {
    EXPECT_NE(r.out.find(part), std::string::npos) << "no '" << part << "'\n" << r.out;
  }
}

class ValidateCliErrorTest : public ::testing::TestWithParam<Mutation> {};

TEST_P(ValidateCliErrorTest, ExitTwoOneLineNamingFileLineKey) {
  const Mutation& m = GetParam();
  const MutatedFile f = apply(m);
  const RunResult r = Validate(f.path, m.name);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(r.out.empty()) << "stdout: " << r.out;
  ASSERT_EQ(CountLines(r.err), 1u) << r.err;
  ASSERT_EQ(r.err.back(), '\n');
  const std::string prefix = f.path.string() + ":" + std::to_string(f.expected_line) + ":";
  EXPECT_EQ(r.err.rfind(prefix, 0), 0u) << r.err;
  if (!m.key.empty()) {
    EXPECT_NE(r.err.find("'" + m.key + "'"), std::string::npos) << r.err;
  }
  EXPECT_NE(r.err.find(m.message_part), std::string::npos) << r.err;
}

INSTANTIATE_TEST_SUITE_P(AllKinds, ValidateCliErrorTest, ::testing::ValuesIn(error_cases()),
                         [](const ::testing::TestParamInfo<Mutation>& info) {
                           return info.param.name;
                         });

TEST(ValidateCli, MissingFileIsBadInput) {
  const RunResult r = Validate(scratch_dir() / "does_not_exist.toml", "missing_file");
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(CountLines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("does_not_exist.toml"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace lincov_mc::app
