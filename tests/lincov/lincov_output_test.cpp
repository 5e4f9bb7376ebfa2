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
  EXPECT_DOUBLE_EQ(k["P_true"]["cov"][0][1].get<double>(), P(0, 1));
  EXPECT_DOUBLE_EQ(k["P_true"]["blocks"]["p"]["sigma"][0].get<double>(), std::sqrt(P(0, 0)));
  EXPECT_DOUBLE_EQ(k["D_true"]["blocks"]["b"]["cov"][0][0].get<double>(),
                   r.key_times[1].stats.D_true(2, 2));
  EXPECT_EQ(k["report_P_hat"]["layout"], "report");
  EXPECT_FALSE(k["report_P_hat"].contains("mean"));
  EXPECT_EQ(k["D_true"]["mean"].size(), 3u);
  const nlohmann::json& a = j["augmented"]["key_times"][1];
  EXPECT_EQ(a["name"], "burn+");
  EXPECT_EQ(a["C_A"]["blocks"].size(), 5u);  // truth.p, truth.v, truth.b, nav.p, nav.v
  EXPECT_TRUE(a["C_A"]["blocks"].contains("nav.v"));

  ASSERT_EQ(j["maneuvers"].size(), 1u);
  const nlohmann::json& m = j["maneuvers"][0];
  EXPECT_EQ(m["name"], "burn");
  EXPECT_EQ(m["labels"][0], "x");
  EXPECT_DOUBLE_EQ(m["applied"]["cov"][0][0].get<double>(), r.maneuvers[0].dv_applied_cov(0, 0));
  EXPECT_DOUBLE_EQ(m["applied"]["sigma"][0].get<double>(),
                   std::sqrt(r.maneuvers[0].dv_applied_cov(0, 0)));
  EXPECT_DOUBLE_EQ(m["commanded"]["reference"][0].get<double>(),
                   r.maneuvers[0].dv_commanded_reference(0));

  ASSERT_EQ(j["grid"]["t_s"].size(), 12u);
  EXPECT_EQ(j["grid"]["components"][1], "v");
  EXPECT_DOUBLE_EQ(j["grid"]["sigma"]["report_P_true"][11][1].get<double>(),
                   std::sqrt(r.grid[11].report_P_true(1, 1)));
  EXPECT_FALSE(j["grid"].contains("cov"));  // σ only by default (kLinCovJsonDefaults)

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

// lincov.json read back gives the statistics written, to the bit (core/engine_results_json.hpp):
// with the grid's covariances all of them; in the default file (σ only on the grid) all but the
// grid's matrices.
TEST(LinCovOutputTest, ReadsBackTheStatisticsItWrote) {
  const lincov_mc::testing::LinearToySystem system;
  const LinCovResults r = run_lincov(system, LinCovOptions{});
  ASSERT_FALSE(r.grid.empty());
  ASSERT_FALSE(r.maneuvers.empty());

  const nlohmann::json full =
      nlohmann::json::parse(lincov_json(r, {.grid_covariances = true}).dump(1));
  const core::EngineResultsRead back = lincov_results_from_json(full);
  EXPECT_TRUE(back.grid_covariances);
  EXPECT_TRUE(core::results_identical(back.results, r));
  EXPECT_EQ(back.layouts, result_layouts(r));

  const TempDir dir("lincov_output_read_back");
  write_lincov_outputs(r, dir.path());
  const core::EngineResultsRead file = read_lincov_json(dir.path() / "lincov.json");
  EXPECT_FALSE(file.grid_covariances);
  core::EngineResults without_grid_matrices = r;
  for (core::GridPointResult& g : without_grid_matrices.grid) g = {.t_s = g.t_s};
  EXPECT_TRUE(core::results_identical(file.results, without_grid_matrices));

  // A changed number is a different result; another version is refused, named.
  nlohmann::json changed = full;
  changed["key_times"][1]["P_true"]["cov"][0][0] =
      std::nextafter(r.key_times[1].stats.P_true(0, 0), 1.0);
  EXPECT_FALSE(core::results_identical(lincov_results_from_json(changed).results, r));
  nlohmann::json old = full;
  old["format_version"] = 1;
  try {
    lincov_results_from_json(old);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("version 1, expected"), std::string::npos) << e.what();
  }
  nlohmann::json missing = full;
  missing["maneuvers"][0]["applied"].erase("cov");
  try {
    lincov_results_from_json(missing);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("maneuver \"burn\": missing field \"cov\""),
              std::string::npos)
        << e.what();
  }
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
