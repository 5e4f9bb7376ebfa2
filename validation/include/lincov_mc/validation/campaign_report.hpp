#pragma once

/// @file
/// The report of a campaign of compares (`lincov-mc campaign`, docs/campaigns.md): the verdict
/// matrix (case families × error scale K, each cell linking to its case's report.html) and the
/// error-scale convergence of each family — the largest |MC σ / LinCov σ − 1| over the compared
/// rows against K, beside the sampling band (the family-wise interval's half-width at that N:
/// a correct LinCov stays below it) — one inline SVG drawn by gnuplot.

#include <cstdint>
#include <string>
#include <vector>

#include "lincov_mc/validation/comparison.hpp"

namespace lincov_mc::validation {

/// One case as the campaign report shows it.
struct CampaignReportCase {
  std::string id;
  std::string family;
  std::string link;    ///< relative path of the case's report.html ("" if none)
  std::string status;  ///< "ran", "resumed", "skipped (complete)"
  Verdict verdict = Verdict::kDisagree;
  std::string scenario;  ///< scenario name
  std::string filter;
  double error_scale = 1.0;
  std::uint64_t seed = 1;
  long samples = 0;  ///< completed samples the verdict is over
  long failed_samples = 0;
  int rows_compared = 0;
  int rows_outside = 0;
  double max_deviation = 0.0;  ///< max over compared rows of |ratio − 1|
  double band = 0.0;           ///< max(hi − 1, 1 − lo) of the family-wise interval
  double wall_s = 0.0;         ///< the case's wall time (0: not run by this invocation)
};

struct CampaignReportData {
  std::string name;
  std::string description;
  std::vector<CampaignReportCase> cases;  ///< in campaign order
  std::string gnuplot = "gnuplot";
};

/// The self-contained HTML page (no provenance section: the caller stamps it).
std::string campaign_html_report(const CampaignReportData& data);

}  // namespace lincov_mc::validation
