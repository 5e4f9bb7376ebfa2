#include "plan_command.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>

#include "lincov_mc/core/atomic_file.hpp"
#include "lincov_mc/core/output_folder.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/studies/planning.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/validation/report.hpp"
#include "outputs.hpp"
#include "report_inputs.hpp"

namespace lincov_mc::app {

namespace {

/// The option whose LinCov the report's histories, ellipses and Δv show: the selected one, or
/// (none selected) the one closest to the requirement — the least largest-axis arrival 3σ.
std::size_t shown_option(const studies::PlanResult& plan) {
  if (plan.selected) return *plan.selected;
  const auto worst = [](const studies::PlanOptionResult& o) {
    return o.arrival_sigma3_m.maxCoeff();
  };
  return static_cast<std::size_t>(
      std::min_element(plan.options.begin(), plan.options.end(),
                       [&](const auto& a, const auto& b) { return worst(a) < worst(b); }) -
      plan.options.begin());
}

validation::PlanSection plan_section(const studies::PlanResult& plan) {
  validation::PlanSection p;
  p.requirement =
      "arrival position dispersion within ±" + fmt::format("{:g}", plan.requirement_sigma3_m) +
      " m 3σ on each LVLH axis at '" + plan.arrival_key_time +
      "'; Δv is the total 3σ: the sum of every maneuver's 3σ Δv cost (docs/planning.md)";
  p.requirement_3sigma_m = plan.requirement_sigma3_m;
  if (plan.selected) p.chosen = plan.options[*plan.selected].name;
  for (const studies::PlanOptionResult& o : plan.options) {
    p.options.push_back({o.name, o.total_dv_sigma3_m_s, o.arrival_cov_m2, o.meets_requirement});
  }
  return p;
}

}  // namespace

int run_plan_command(const PlanCommand& command) {
  const core::Scenario scenario = systems::load_scenario(command.scenario);
  (void)studies::plan_candidates(scenario);  // a scenario without [planning]: bad input, now
  core::check_output_folder(command.out_dir, command.force);
  studies::PlanOptions options;
  options.lincov.jacobian_source =
      command.autodiff ? core::JacobianSource::kAutodiff : core::JacobianSource::kHandWritten;
  options.lincov.validity = command.validity;
  const studies::PlanResult plan = studies::run_plan(
      scenario, [&](const core::Scenario& s) { return make_system(s, command.request); }, options);

  const lincov::LinCovResults& shown = plan.lincov[shown_option(plan)];
  validation::ComparisonSetup setup;
  setup.truth_layout = shown.truth_layout;
  setup.nav_layout = shown.nav_layout;
  setup.report_layout = shown.report_layout;
  setup.dv_labels = shown.dv_labels;
  setup.scenario = scenario.info.name;
  setup.lincov_time_s = plan.timing_s;
  validation::ReportData data;
  data.scenario = scenario_summary(scenario, command.filter, command.autodiff);
  data.scenario.inputs.push_back(
      {"plan", "LinCov of each option; the histories, ellipses and Δv below are option '" +
                   plan.options[shown_option(plan)].name + "'"});
  data.plan = plan_section(plan);
  if (command.validity) {  // the shown option's validity (--validity)
    data.validity = shown.validity;
    data.second_order = &shown.second_order;
  }

  const std::filesystem::path out(command.out_dir);
  core::prepare_output_folder(out, command.force);
  core::write_file_atomically(out / "plan.json", studies::plan_json(plan).dump(2) + "\n");
  validation::write_lincov_outputs(shown, setup, data, out);
  std::cout << studies::plan_table(plan);
  std::cout << "plan: " << plan.options.size() << " options, LinCov " << plan.timing_s << " s ("
            << (plan.branched_at_s ? fmt::format("branched at t = {:g} s", *plan.branched_at_s)
                                   : std::string("full runs"))
            << "); wrote " << command.out_dir << "/{plan.json,report.html,summary.md}\n";
  finish_outputs(out, command.provenance);
  return 0;
}

}  // namespace lincov_mc::app
