// Strict command-line values (cli_values.hpp).

#include "cli_values.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <system_error>

namespace lincov_mc::app {

namespace {

std::string quoted(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u == 0x7f) {
      out += fmt::format("\\u{:04x}", u);
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace

core::InputError bad_option(const std::string& option, const std::string& expected,
                            const std::string& found) {
  return core::InputError({"command line", 0, 0}, option, expected, found,
                          "option '" + option + "': expected " + expected + ", found " + found);
}

std::int64_t parse_integer(const std::string& option, std::string_view text, std::int64_t lo,
                           std::int64_t hi, const std::string& what) {
  const std::string expected = fmt::format("{} in [{}, {}]", what, lo, hi);
  std::int64_t value = 0;
  const char* first = text.data();
  const char* last = text.data() + text.size();
  // from_chars accepts a leading '-' only; a '+' or a space fails, as does any trailing text.
  const auto [ptr, ec] = std::from_chars(first, last, value);
  if (text.empty() || ec != std::errc() || ptr != last) {
    throw bad_option(option, expected, quoted(text));
  }
  if (value < lo || value > hi) throw bad_option(option, expected, std::string(text));
  return value;
}

std::uint64_t parse_seed(const std::string& option, std::string_view text) {
  const std::string expected =
      fmt::format("an integer in [0, {}]", std::numeric_limits<std::uint64_t>::max());
  std::uint64_t value = 0;
  const char* last = text.data() + text.size();
  // An unsigned from_chars rejects '-', and reports result_out_of_range beyond 2⁶⁴ − 1.
  const auto [ptr, ec] = std::from_chars(text.data(), last, value);
  if (text.empty() || ec != std::errc() || ptr != last) {
    throw bad_option(option, expected, quoted(text));
  }
  return value;
}

double parse_number(const std::string& option, std::string_view text, const std::string& what) {
  double value = 0.0;
  const char* last = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), last, value);
  if (text.empty() || ec != std::errc() || ptr != last || !std::isfinite(value)) {
    throw bad_option(option, what, quoted(text));
  }
  return value;
}

SampleRange parse_samples(std::string_view text) {
  const std::string what =
      fmt::format("N or A:B with 0 <= A < B <= {} and B - A <= {} (sample indices)",
                  kMaxSampleIndex, kMaxSamplesPerRun);
  const auto index = [&](std::string_view part) {
    std::int64_t value = 0;
    const char* last = part.data() + part.size();
    const auto [ptr, ec] = std::from_chars(part.data(), last, value);
    if (part.empty() || ec != std::errc() || ptr != last || value < 0 || value > kMaxSampleIndex) {
      throw bad_option("--samples", what, quoted(text));
    }
    return value;
  };
  SampleRange range;
  const std::size_t colon = text.find(':');
  if (colon == std::string_view::npos) {
    range.end = index(text);
  } else {
    range.first = index(text.substr(0, colon));
    range.end = index(text.substr(colon + 1));
  }
  if (range.end <= range.first || range.end - range.first > kMaxSamplesPerRun) {
    throw bad_option("--samples", what, quoted(text));
  }
  return range;
}

SampleRange parse_compare_samples(std::string_view text) {
  const std::string what =
      fmt::format("a sample count N in [{}, {}] for compare (shards: montecarlo + merge)",
                  kMinCompareSamples, kMaxSamplesPerRun);
  if (text.find(':') != std::string_view::npos) throw bad_option("--samples", what, quoted(text));
  SampleRange range;
  range.end = parse_integer("--samples", text, kMinCompareSamples, kMaxSamplesPerRun,
                            "a sample count N for compare (shards: montecarlo + merge)");
  return range;
}

void check_samples_memory(const SampleRange& range, const core::Scenario& scenario) {
  // The Monte Carlo streams its statistics: it holds the records of its first kept samples only
  // (MonteCarloOptions::kept_samples, 300), whatever N (docs/montecarlo.md).
  constexpr double kKeptSamples = 300.0;
  const double n = std::min(static_cast<double>(range.end - range.first), kKeptSamples);
  if (core::estimated_run_bytes(scenario, n) <= core::kMaxRunBytes) return;
  throw bad_option(
      "--samples",
      fmt::format("a scenario whose {:g} output points fit in memory with the {:g} samples the "
                  "Monte Carlo keeps ({:g} GiB at most; a coarser output grid)",
                  scenario.output_points, n, core::kMaxRunBytes / (1024.0 * 1024.0 * 1024.0)),
      fmt::format("{:.3g} GiB",
                  core::estimated_run_bytes(scenario, n) / (1024.0 * 1024.0 * 1024.0)));
}

double check_error_scale(std::string_view text, const core::Scenario& scenario) {
  const double limit = scenario.error_scale_limit;
  const std::string expected =
      std::isinf(limit)
          ? fmt::format("a factor K >= {:g} (every error of this scenario is zero)", kMinErrorScale)
          : fmt::format(
                "a factor K in [{:g}, {:.6g}] (the largest that keeps '{}' within its "
                "range; docs/scenarios.md, Physical ranges)",
                kMinErrorScale, limit, scenario.error_scale_limit_key);
  const double k = parse_number("--error-scale", text, expected);
  if (!(k >= kMinErrorScale && k <= limit)) {
    throw bad_option("--error-scale", expected, fmt::format("{:g}", k));
  }
  return k;
}

int parse_study_index(std::string_view text, const core::Scenario& scenario) {
  if (text.empty()) return -1;
  if (!scenario.study) {
    throw core::InputError({"command line", 0, 0}, "--study-index", "a scenario with a [study]",
                           "no [study] in " + scenario.source_path.string(),
                           "option '--study-index': the scenario " + scenario.source_path.string() +
                               " has no [study]");
  }
  const auto n = static_cast<std::int64_t>(scenario.study->values.size());
  return static_cast<int>(
      parse_integer("--study-index", text, 0, n - 1, "an index of study.values"));
}

void check_subcommand(std::string_view name, const std::vector<std::string>& known) {
  if (std::find(known.begin(), known.end(), name) != known.end()) return;
  std::string list;
  for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
  throw core::InputError(
      {"command line", 0, 0}, "SUBCOMMAND", "one of " + list, quoted(name),
      fmt::format("unknown subcommand {}: expected one of {}", quoted(name), list));
}

}  // namespace lincov_mc::app
