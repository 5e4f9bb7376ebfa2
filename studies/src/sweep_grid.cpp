// The grid of a sweep: `--set KEY=VALUES` parsing (sweep_grid.hpp).

#include "lincov_mc/studies/sweep_grid.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>

#include "lincov_mc/core/input_error.hpp"

namespace lincov_mc::studies {

namespace {

constexpr const char* kExpected =
    "KEY=V1,V2,... or KEY=lo:hi:n[:lin|:log] (finite numbers, n >= 2, log: lo, hi > 0)";

core::InputError bad_set(std::string_view text, const std::string& why) {
  return core::InputError({"command line", 0, 0}, "--set", kExpected, fmt::format("\"{}\"", text),
                          fmt::format("option '--set {}': {}", text, why));
}

std::vector<std::string_view> split(std::string_view text, char sep) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t at = text.find(sep, start);
    parts.push_back(text.substr(start, at - start));
    if (at == std::string_view::npos) return parts;
    start = at + 1;
  }
}

/// A finite number, the whole text.
double number(std::string_view whole, std::string_view part, const char* what) {
  double v = 0.0;
  const char* last = part.data() + part.size();
  const auto [ptr, ec] = std::from_chars(part.data(), last, v);
  if (part.empty() || ec != std::errc() || ptr != last || !std::isfinite(v)) {
    throw bad_set(whole,
                  fmt::format("expected {} to be a finite number, found \"{}\"", what, part));
  }
  return v;
}

}  // namespace

std::string spacing_name(Spacing s) {
  switch (s) {
    case Spacing::kList:
      return "list";
    case Spacing::kLinear:
      return "lin";
    case Spacing::kLog:
      return "log";
  }
  return "list";
}

SweepAxis parse_sweep_axis(std::string_view text) {
  SweepAxis axis;
  axis.text = std::string(text);
  const std::size_t eq = text.find('=');
  if (eq == std::string_view::npos) throw bad_set(text, "expected KEY=VALUES, found no '='");
  axis.key = std::string(text.substr(0, eq));
  const std::string_view values = text.substr(eq + 1);
  if (axis.key.empty() || axis.key.find_first_of(" \t") != std::string::npos) {
    throw bad_set(text, "expected a scenario key before '=' (a dotted key, no spaces)");
  }
  if (values.empty()) throw bad_set(text, "expected values after '='");
  if (values.find(':') != std::string_view::npos) {
    const std::vector<std::string_view> parts = split(values, ':');
    if (parts.size() != 3 && parts.size() != 4) {
      throw bad_set(text, "expected a range lo:hi:n or lo:hi:n:lin|log");
    }
    const double lo = number(text, parts[0], "lo");
    const double hi = number(text, parts[1], "hi");
    long n = 0;
    const char* last = parts[2].data() + parts[2].size();
    const auto [ptr, ec] = std::from_chars(parts[2].data(), last, n);
    if (parts[2].empty() || ec != std::errc() || ptr != last || n < 2 ||
        n > static_cast<long>(kMaxAxisValues)) {
      throw bad_set(text, fmt::format("expected n to be a count in [2, {}], found \"{}\"",
                                      kMaxAxisValues, parts[2]));
    }
    axis.spacing = Spacing::kLinear;
    if (parts.size() == 4) {
      if (parts[3] == "log") {
        axis.spacing = Spacing::kLog;
      } else if (parts[3] != "lin") {
        throw bad_set(text, fmt::format("expected the spacing lin or log, found \"{}\"", parts[3]));
      }
    }
    if (lo == hi) throw bad_set(text, "expected lo != hi (n equal values sweep nothing)");
    if (axis.spacing == Spacing::kLog && !(lo > 0.0 && hi > 0.0)) {
      throw bad_set(text, "expected lo > 0 and hi > 0 for log spacing");
    }
    for (long i = 0; i < n; ++i) {
      const double f = static_cast<double>(i) / static_cast<double>(n - 1);
      double v = axis.spacing == Spacing::kLog
                     ? std::pow(10.0, std::log10(lo) + f * (std::log10(hi) - std::log10(lo)))
                     : lo + f * (hi - lo);
      if (i == 0) v = lo;  // the ends exactly as written
      if (i == n - 1) v = hi;
      axis.values.push_back(v);
    }
  } else {
    for (std::string_view part : split(values, ',')) {
      axis.values.push_back(number(text, part, "each value"));
    }
    if (axis.values.size() > kMaxAxisValues) {
      throw bad_set(text, fmt::format("expected at most {} values", kMaxAxisValues));
    }
  }
  std::vector<double> sorted = axis.values;
  std::sort(sorted.begin(), sorted.end());
  const auto twice = std::adjacent_find(sorted.begin(), sorted.end());
  if (twice != sorted.end())
    throw bad_set(text, fmt::format("the value {} is given twice", *twice));
  return axis;
}

std::vector<SweepAxis> parse_sweep_axes(const std::vector<std::string>& texts) {
  if (texts.empty() || texts.size() > kMaxSweepAxes) {
    throw core::InputError({"command line", 0, 0}, "--set", "one or two --set options",
                           std::to_string(texts.size()),
                           fmt::format("option '--set': expected one or two (a 1-D or 2-D grid), "
                                       "found {}",
                                       texts.size()));
  }
  std::vector<SweepAxis> axes;
  for (const std::string& t : texts) {
    axes.push_back(parse_sweep_axis(t));
    if (axes.size() == 2 && axes[0].key == axes[1].key) {
      throw bad_set(t, fmt::format("the key '{}' is set twice", axes[1].key));
    }
  }
  std::size_t points = 1;
  for (const SweepAxis& a : axes) points *= a.values.size();
  if (points > kMaxSweepPoints) {
    throw core::InputError({"command line", 0, 0}, "--set",
                           fmt::format("at most {} points", kMaxSweepPoints),
                           std::to_string(points),
                           fmt::format("option '--set': expected a grid of at most {} points, "
                                       "found {} (every point's results are kept until written)",
                                       kMaxSweepPoints, points));
  }
  return axes;
}

std::vector<std::vector<std::size_t>> grid_indices(const std::vector<SweepAxis>& axes) {
  std::vector<std::vector<std::size_t>> points{{}};
  for (const SweepAxis& axis : axes) {
    std::vector<std::vector<std::size_t>> next;
    for (const std::vector<std::size_t>& p : points) {
      for (std::size_t i = 0; i < axis.values.size(); ++i) {
        next.push_back(p);
        next.back().push_back(i);
      }
    }
    points = std::move(next);
  }
  return points;
}

}  // namespace lincov_mc::studies
