#include "lincov_mc/validation/comparison_json.hpp"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace lincov_mc::validation {
namespace {

using json = nlohmann::ordered_json;

/// A number, or null when it is not finite (JSON has no NaN or infinity).
json num(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

json interval(const Interval& i) { return json::array({num(i.lo), num(i.hi)}); }

json reason(const std::string& excluded) {
  return excluded.empty() ? json(nullptr) : json(excluded);
}

/// `inside` of a test: null when it is excluded.
json inside(bool in, const std::string& excluded) {
  return excluded.empty() ? json(in) : json(nullptr);
}

}  // namespace

json to_json(const Comparison& c) {
  json rows = json::array();
  for (const auto& r : c.rows) {
    rows.push_back({{"key_time", r.key_time},
                    {"t_s", num(r.t_s)},
                    {"matrix", r.matrix},
                    {"block", r.block},
                    {"component", r.label.empty() ? json(r.component) : json(r.label)},
                    {"lincov_sigma", num(r.lincov_sigma)},
                    {"mc_sigma", num(r.mc_sigma)},
                    {"ratio", num(r.ratio)},
                    {"interval_95", interval(r.interval_95)},
                    {"interval_997", interval(r.interval_997)},
                    {"inside", inside(r.inside, r.excluded)},
                    {"excluded", reason(r.excluded)},
                    {"same_as", reason(r.same_as)}});
    if (r.validity_index >= 0.0) {
      rows.back()["validity_index"] = num(r.validity_index);
      rows.back()["validity_event"] = r.validity_event;
    }
    if (r.predicted_ratio >= 0.0) {
      rows.back()["predicted_ratio"] = num(r.predicted_ratio);
      rows.back()["predicted_outside"] = r.predicted_outside;
    }
  }

  json tests = json::array();
  for (const auto& b : c.blocks) {
    json means = json::array();
    for (const auto& m : b.means) {
      means.push_back({{"component", m.component},
                       {"lincov_mean", num(m.lincov_mean)},
                       {"mc_mean", num(m.mc_mean)},
                       {"bound", num(m.bound)},
                       {"inside", inside(m.inside, m.excluded)},
                       {"excluded", reason(m.excluded)}});
    }
    const bool tested = b.excluded.empty();
    tests.push_back({{"key_time", b.key_time},
                     {"t_s", num(b.t_s)},
                     {"matrix", b.matrix},
                     {"block", b.block},
                     {"components", b.components},
                     {"statistic", tested ? num(b.lr.statistic) : json(nullptr)},
                     {"dof", b.lr.dof},
                     {"p_value", tested ? num(b.lr.p_value) : json(nullptr)},
                     {"inside", inside(b.inside, b.excluded)},
                     {"excluded", reason(b.excluded)},
                     {"means", means}});
  }

  json pairs = json::array();
  for (const auto& k : c.correlations) {
    pairs.push_back({{"key_time", k.key_time},
                     {"t_s", num(k.t_s)},
                     {"matrix", k.matrix},
                     {"block", k.block},
                     {"i", k.i},
                     {"j", k.j},
                     {"lincov_rho", num(k.lincov_rho)},
                     {"mc_rho", num(k.mc_rho)},
                     {"z", k.excluded.empty() ? num(k.z) : json(nullptr)},
                     {"inside", inside(k.inside, k.excluded)},
                     {"excluded", reason(k.excluded)}});
  }

  const auto verdict = [](bool ok) { return verdict_of(ok); };
  return {
      {"scenario", c.scenario},
      {"samples", c.samples},
      {"seed", c.seed},
      {"verdict", c.verdict()},
      {"timing_s", {{"lincov", num(c.lincov_time_s)}, {"montecarlo", num(c.montecarlo_time_s)}}},
      {"family_wise",
       {{"method", "bonferroni"},
        {"alpha", c.family_alpha},
        {"rows_compared", c.rows_compared},
        {"row_confidence", num(c.row_confidence)},
        {"interval", interval(c.family_interval)}}},
      {"outside_95",
       {{"count", c.outside_95},
        {"distinct_rows", c.rows_distinct},
        {"expected", num(c.expected_outside_95)},
        {"binomial_p", num(c.binomial_p)}}},
      {"rows", rows},
      {"blocks",
       {{"method", "likelihood_ratio"},
        {"alpha", c.family_alpha},
        {"tests_compared", c.blocks_compared},
        {"p_value_threshold", c.family_alpha / (c.blocks_compared > 0 ? c.blocks_compared : 1)},
        {"verdict", verdict(c.blocks_agree)},
        {"means",
         {{"compared", c.means_compared},
          {"z", num(c.mean_z)},
          {"verdict", verdict(c.means_agree)}}},
        {"tests", tests}}},
      {"correlations",
       {{"method", "fisher_z"},
        {"alpha", c.family_alpha},
        {"compared", c.correlations_compared},
        {"z_bound", num(c.correlation_z)},
        {"verdict", verdict(c.correlations_agree)},
        {"pairs", pairs}}},
  };
}

void write_comparison_json(const Comparison& comparison, const std::filesystem::path& path) {
  write_file_atomically(path, to_json(comparison).dump(2) + "\n");
}

}  // namespace lincov_mc::validation
