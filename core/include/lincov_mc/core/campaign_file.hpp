#pragma once

/// @file
/// A campaign file (docs/campaigns.md, "Campaign files"): a validated TOML list of cases, each a
/// `compare` of one scenario with one filter, error scale, seed and sample count. It is read
/// with the scenario reader's machinery: unknown keys with a suggestion, types, ranges, every
/// error one line naming file:line:column and the key.
///
///   [campaign]
///   name = "example_a_nonlinearity"
///   description = "..."
///   store = "none"                   # optional: none | keytimes (default) | full
///
///   [[cases]]                        # a family: the product of its lists, one scenario/filter
///   name = "ekf"
///   scenario = "../scenarios/example_a.toml"   # relative to the campaign file
///   filter = "ekf"                   # optional: the scenario's own filter
///   error_scales = [1, 0.1, 0.01, 0.001]
///   seeds = [1]                      # optional, default [1]
///   samples = [1000]

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "lincov_mc/core/input_error.hpp"

namespace lincov_mc::core {

/// One case: one compare.
struct CampaignCase {
  std::string id;                  ///< unique; its folder under the campaign's `cases/`
  std::string family;              ///< the [[cases]] entry's name (cases differing only in K)
  std::filesystem::path scenario;  ///< resolved against the campaign file's folder
  std::string filter;              ///< "ekf", "reference", "iekf", or "" (the scenario's)
  double error_scale = 1.0;
  std::uint64_t seed = 1;
  long samples = 0;
  SourceLocation where;  ///< the [[cases]] entry, for messages about the case
};

struct Campaign {
  std::string name;
  std::string description;
  std::string store = "keytimes";
  std::filesystem::path source_path;
  std::vector<CampaignCase> cases;  ///< in file order: entry by entry, scale, seed, samples
};

/// Reads and validates a campaign file. @throws InputError (file:line:column, key).
Campaign load_campaign(const std::filesystem::path& path);

}  // namespace lincov_mc::core
