#pragma once

/// @file
/// The statistics section both engines' files carry (lincov.json, montecarlo.json; docs/outputs.md,
/// "Statistics"): one writer and one reader of an EngineResults and the layouts it is in.
///
/// The section is the document's keys "engine", "layouts", "dv_labels", "key_times", "maneuvers"
/// and "grid". Every covariance is written as a statistic entry
/// {"layout", "mean" (not for P̂), "cov", "sigma", "blocks": {name: {"mean", "cov", "sigma"}}};
/// a key time holds one entry per statistic and space ("D_true", …, "report_D_true", …). Doubles
/// are written in nlohmann_json's shortest round-trip form, so what the reader returns equals
/// what was written to the bit (results_identical()). Templated on the JSON type
/// (nlohmann::json or nlohmann::ordered_json; both are instantiated in engine_results_json.cpp).

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lincov_mc/core/engine_results.hpp"
#include "lincov_mc/core/state_layout.hpp"

namespace lincov_mc::core {

/// What the statistics section holds beyond the key times and maneuvers.
struct ResultsJsonOptions {
  /// Write the report covariances of every grid point ("grid"."cov"), not only their σ. The
  /// reader needs them to give the grid back; without them it gives the grid's times only.
  bool grid_covariances = true;
};

/// The blocks of a state layout, by name, offset and size.
std::vector<ResultBlock> result_blocks(const StateLayout& layout);

/// One label per error component: the block name for a 1-component block, `name[i]` otherwise
/// (e.g. "rel.r[0]").
std::vector<std::string> component_labels(const std::vector<ResultBlock>& blocks);

/// A statistic entry: {"layout", "mean" (when `mean` is given), "cov", "sigma", "blocks"}.
/// Blocks that do not fit `cov` are left out.
template <class Json>
Json statistic_entry_json(const std::string& layout_name, const Eigen::VectorXd* mean,
                          const Eigen::MatrixXd& cov, const std::vector<ResultBlock>& blocks);

/// Puts the statistics section of `results` into the object `doc` (keys in the order above).
template <class Json>
void put_engine_results(Json& doc, const EngineResults& results, const ResultLayouts& layouts,
                        const ResultsJsonOptions& options = {});

/// A statistics section read back.
struct EngineResultsRead {
  EngineResults results;
  ResultLayouts layouts;
  /// Whether the grid's covariances were in the file (ResultsJsonOptions::grid_covariances);
  /// if not, results.grid holds the times with empty matrices.
  bool grid_covariances = false;
};

/// The statistics section of `doc`.
/// @throws std::invalid_argument "<file>: …" naming the missing or malformed field.
template <class Json>
EngineResultsRead engine_results_from_json(const Json& doc, const std::string& file);

}  // namespace lincov_mc::core
