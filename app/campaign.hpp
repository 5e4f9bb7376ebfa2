#pragma once

/// @file
/// `lincov-mc campaign CAMPAIGN.toml` (docs/campaigns.md): every case of a campaign file, a
/// compare each, in order, into `OUT/cases/<id>/`; a complete case (its manifest verified, made
/// with the case's settings) is skipped, an interrupted one resumed; then campaign.json (each
/// case's verdict, rows outside, failures, timings, provenance) and report.html (the verdict
/// matrix, the error-scale convergence per family, links to each case's report). Under MPI every
/// case's Monte Carlo uses every rank; rank 0 writes.

#include <string>
#include <vector>

namespace lincov_mc::app {

/// One compare, as its command line would give it (main.cpp runs it).
struct CompareRequest {
  std::string scenario;
  std::string out_dir;
  std::string filter;  ///< "" : the scenario's
  std::string error_scale;
  std::string samples;
  std::string seed;
  std::string threads;
  std::string store;
  bool resume = false;  ///< continue the interrupted compare in out_dir
  bool force = false;   ///< replace what is in out_dir
  bool quiet = false;
  double checkpoint_every_s = 30.0;
  std::vector<std::string> argv;  ///< the equivalent compare command line (provenance)
};

/// Runs a compare (main.cpp): its exit status (0 agree, 1 disagree, 128 + signal interrupted).
int run_campaign_compare(const CompareRequest& request);

struct CampaignOptions {
  std::string file;
  std::string out_dir = "out";
  std::string threads = "0";
  bool quiet = false;
  double checkpoint_every_s = 30.0;
  std::vector<std::string> argv;
};

/// The command. Exit status: 0 every case agrees, 1 a case disagrees, 2 bad input (nothing
/// written), 128 + signal when interrupted (run it again to continue).
int run_campaign(const CampaignOptions& options);

}  // namespace lincov_mc::app
