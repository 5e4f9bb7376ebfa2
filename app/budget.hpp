#pragma once

/// @file
/// `lincov-mc budget SCENARIO`: LinCov's error budget (docs/budget.md, outputs in
/// docs/outputs.md "Budget"). One LinCov run with LinCovOptions::budget: each error source of the
/// system carried alone through the run's linear closed loop, its share of every reported
/// variance at each key time, each maneuver's Δv and along the output grid.
///
/// - `budget.json`: the sources, the closure at each key time, and per key time and statistic
///   (D_true, D_nav, P_true of the report quantities) and per maneuver (Δv commanded and
///   applied) the total σ and each source's variance and share of it;
/// - `budget_history.csv`: per grid time, each source's share of the P_true and D_true variance
///   of every report component;
/// - `summary.md` and `report.html`: per key time and maneuver the top contributors of the key
///   quantities, and stacked bars of the shares.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "lincov_mc/lincov/lincov.hpp"

namespace lincov_mc::app {

/// Version of the budget.json format.
inline constexpr int kBudgetJsonVersion = 1;

/// The budget.json document (without provenance, which finish_outputs() adds).
nlohmann::json budget_json(const lincov::LinCovResults& results);

/// The budget_history.csv text.
std::string budget_history_csv(const lincov::LinCovResults& results);

/// summary.md: the largest `top` contributors to each key quantity.
std::string budget_markdown(const lincov::LinCovResults& results, const std::string& scenario,
                            int top = 5);

/// report.html: the same tables and, per statistic, stacked bars of the shares at each key time.
std::string budget_html(const lincov::LinCovResults& results, const std::string& scenario);

/// Writes budget.json, budget_history.csv, summary.md and report.html into `dir`, atomically.
void write_budget_outputs(const lincov::LinCovResults& results, const std::string& scenario,
                          const std::filesystem::path& dir);

}  // namespace lincov_mc::app
