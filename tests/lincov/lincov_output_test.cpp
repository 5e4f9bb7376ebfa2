// Tests of LinCov's output files (lincov.json, lincov_history.csv).

#include "lincov_mc/lincov/lincov_output.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "lincov_mc/lincov/lincov.hpp"
#include "linear_toy_system.hpp"

namespace lincov_mc::lincov {
namespace {

namespace fs = std::filesystem;

/// A fresh folder under the system's temporary directory, removed at the end of the test.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(fs::temp_directory_path() /
              (name + "_" + std::to_string(static_cast<long>(::getpid())))) {
    fs::remove_all(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string read(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(LinCovOutputTest, ComponentLabels) {
  core::StateLayout layout;
  layout.add_vector("r", 3).add_attitude("q").add_vector("m", 1);
  const std::vector<std::string> expected = {"r[0]", "r[1]", "r[2]", "q[0]", "q[1]", "q[2]", "m"};
  EXPECT_EQ(component_labels(layout), expected);
}

TEST(LinCovOutputTest, WritesJsonAndCsvAtomically) {
  const lincov_mc::testing::LinearToySystem system;
  LinCovOptions options;
  options.keep_augmented = true;
  const LinCovResults r = run_lincov(system, options);
  const TempDir dir("lincov_output_test");
  write_lincov_outputs(r, dir.path() / "out");

  // Only the two files, no temporary left behind.
  std::vector<std::string> files;
  for (const fs::directory_entry& e : fs::directory_iterator(dir.path() / "out")) {
    files.push_back(e.path().filename().string());
  }
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files, (std::vector<std::string>{"lincov.json", "lincov_history.csv"}));

  const nlohmann::json j = nlohmann::json::parse(read(dir.path() / "out" / "lincov.json"));
  EXPECT_EQ(j["format_version"], kLinCovJsonVersion);
  EXPECT_EQ(j["engine"], "lincov");
  EXPECT_EQ(j["system"], "linear_toy");
  EXPECT_EQ(j["jacobian_source"], "hand_written");
  EXPECT_EQ(j["coordinates"], "navigation_error");
  EXPECT_GT(j["timing_s"].get<double>(), 0.0);
  EXPECT_EQ(j["layouts"]["truth"].size(), 3u);
  EXPECT_EQ(j["layouts"]["truth"][2]["name"], "b");

  ASSERT_EQ(j["key_times"].size(), 3u);
  const nlohmann::json& k = j["key_times"][1];
  EXPECT_EQ(k["name"], "burn+");
  EXPECT_DOUBLE_EQ(k["t_s"].get<double>(), 60.0);
  const Eigen::MatrixXd& P = r.key_times[1].stats.P_true;
  EXPECT_DOUBLE_EQ(k["P_true"]["matrix"][0][1].get<double>(), P(0, 1));
  EXPECT_DOUBLE_EQ(k["P_true"]["blocks"]["p"]["sigma"][0].get<double>(), std::sqrt(P(0, 0)));
  EXPECT_DOUBLE_EQ(k["D_true"]["blocks"]["b"]["cov"][0][0].get<double>(),
                   r.key_times[1].stats.D_true(2, 2));
  EXPECT_EQ(k["report"]["P_hat"]["layout"], "report");
  EXPECT_EQ(k["means"]["dx"].size(), 3u);
  EXPECT_EQ(k["augmented"]["C_A"]["blocks"].size(), 5u);  // truth.p, truth.v, truth.b, nav.p, nav.v
  EXPECT_TRUE(k["augmented"]["C_A"]["blocks"].contains("nav.v"));

  ASSERT_EQ(j["maneuvers"].size(), 1u);
  const nlohmann::json& m = j["maneuvers"][0];
  EXPECT_EQ(m["name"], "burn");
  EXPECT_EQ(m["labels"][0], "x");
  EXPECT_DOUBLE_EQ(m["dv_applied_cov"][0][0].get<double>(), r.maneuvers[0].dv_applied_cov(0, 0));
  EXPECT_DOUBLE_EQ(m["dv_applied_sigma3"][0].get<double>(),
                   3.0 * std::sqrt(r.maneuvers[0].dv_applied_cov(0, 0)));
  EXPECT_DOUBLE_EQ(m["dv_commanded_reference"][0].get<double>(),
                   r.maneuvers[0].dv_commanded_reference(0));

  ASSERT_EQ(j["grid"]["t_s"].size(), 12u);
  EXPECT_EQ(j["grid"]["components"][1], "v");
  EXPECT_DOUBLE_EQ(j["grid"]["sigma"]["report_P_true"]["v"][11].get<double>(),
                   std::sqrt(r.grid[11].report_P_true(1, 1)));

  // CSV: header and one row per grid point; 3σ of each report component.
  std::istringstream csv(read(dir.path() / "out" / "lincov_history.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line,
            "t_s,D_true.p_3sigma,D_true.v_3sigma,D_nav.p_3sigma,D_nav.v_3sigma,P_true.p_3sigma,"
            "P_true.v_3sigma,P_hat.p_3sigma,P_hat.v_3sigma");
  std::vector<std::string> rows;
  while (std::getline(csv, line)) rows.push_back(line);
  ASSERT_EQ(rows.size(), 12u);
  std::vector<double> values;
  std::stringstream row(rows[0]);
  for (std::string cell; std::getline(row, cell, ',');) values.push_back(std::stod(cell));
  ASSERT_EQ(values.size(), 9u);
  EXPECT_DOUBLE_EQ(values[0], 10.0);
  EXPECT_DOUBLE_EQ(values[5], 3.0 * std::sqrt(r.grid[0].report_P_true(0, 0)));
  EXPECT_DOUBLE_EQ(values[7], 3.0 * std::sqrt(r.grid[0].report_P_hat(0, 0)));
}

TEST(LinCovOutputTest, UnwritableFileIsNamed) {
  const TempDir dir("lincov_output_unwritable");
  const fs::path target = dir.path() / "missing_folder" / "lincov.json";
  try {
    write_file_atomically(target, "{}");
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("lincov.json"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(target));
}

}  // namespace
}  // namespace lincov_mc::lincov
