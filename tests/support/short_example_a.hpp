#pragma once

// Example A cut to 400 s for CI (a LinCov run of it takes about a fifth of the full scenario's
// 1900 steps): the transfer burn at 40 s from x = −1300 m (the initial position moved back along
// the coelliptic drift, 1.5·n·1000 m/s × 40 s), a 5-min transfer arriving at 340 s, the
// midcourse at 280 s, and the planning options `options` (minutes before the arrival, a TOML
// array). Shared by the plan tests (tests/app, tests/systems).

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "../core/scenario_mutation.hpp"

namespace lincov_mc::testing {

/// Writes the short Example A into `dir` and returns its path.
inline std::filesystem::path short_example_a(const std::filesystem::path& dir,
                                             const std::string& options) {
  std::vector<std::string> lines = read_lines(shipped("example_a.toml"));
  const auto replace = [&](const std::string& after, const std::string& prefix,
                           const std::string& text) {
    std::size_t i = 0;
    if (!after.empty()) {
      while (i < lines.size() && lines[i].rfind(after, 0) != 0) ++i;
    }
    while (i < lines.size() && lines[i].rfind(prefix, 0) != 0) ++i;
    if (i == lines.size()) throw std::runtime_error("example_a.toml: no line " + prefix);
    lines[i] = text;
  };
  replace("", "duration_s =", "duration_s = 400.0");
  replace("", "t_s = 1900.0", "t_s = 400.0");
  replace("[initial]",
          "position_lvlh_m =", "position_lvlh_m = [-1367.8819992166614, 0.0, -1000.0]");
  replace("[[maneuvers]]", "t_s = 600.0", "t_s = 40.0");
  replace("[[maneuvers]]", "arrival_t_s = 1800.0", "arrival_t_s = 340.0");
  replace("[[maneuvers]]", "t_s = 1500.0", "t_s = 280.0");
  replace("[planning]", "midcourse_options_min_before_arrival",
          "midcourse_options_min_before_arrival = " + options);
  const std::filesystem::path file = dir / "example_a_short.toml";
  write_lines(file, lines);
  return file;
}

}  // namespace lincov_mc::testing
