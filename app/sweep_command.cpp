#include "sweep_command.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "lincov_mc/core/output_folder.hpp"
#include "lincov_mc/studies/sweep.hpp"
#include "lincov_mc/studies/sweep_grid.hpp"
#include "lincov_mc/studies/sweep_output.hpp"
#include "outputs.hpp"

namespace lincov_mc::app {

int run_sweep_command(const SweepCommand& command) {
  studies::SweepRequest request;
  request.axes = studies::parse_sweep_axes(command.sets);
  for (const std::string& o : command.outputs) {
    request.outputs.push_back(studies::parse_output_spec(o));
  }
  request.engine = command.plan ? studies::SweepEngine::kPlan : studies::SweepEngine::kLinCov;
  request.threads = command.threads;
  request.lincov.jacobian_source =
      command.autodiff ? core::JacobianSource::kAutodiff : core::JacobianSource::kHandWritten;
  const studies::SystemFactory factory = [&](const core::Scenario& s) {
    return make_system(s, command.request);
  };
  // Every point loaded, validated and built before anything runs or is written.
  studies::PreparedSweep prepared = studies::prepare_sweep(command.scenario, request, factory);
  core::check_output_folder(command.out_dir, command.force);

  core::Provenance provenance = command.provenance;
  nlohmann::json axes = nlohmann::json::array();
  for (const studies::SweepAxis& a : request.axes) {
    axes.push_back(
        {{"key", a.key}, {"values", a.values}, {"spacing", studies::spacing_name(a.spacing)}});
  }
  provenance.settings["sweep_axes"] = axes;
  provenance.settings["sweep_engine"] = studies::engine_name(request.engine);
  provenance.settings["sweep_outputs"] = command.outputs;
  provenance.settings["threads"] = command.threads;

  const studies::SweepResult sweep = studies::run_sweep(prepared, factory);
  const std::filesystem::path out(command.out_dir);
  core::prepare_output_folder(out, command.force);
  studies::write_sweep_outputs(sweep, out);
  finish_outputs(out, provenance);
  std::cout << studies::sweep_markdown(sweep);
  std::cout << fmt::format(
      "sweep: {} point{} ({}), {} threads, {:.2f} s; wrote {}/{{sweep.json,sweep.csv,report.html,"
      "summary.md}} and {}/sweep/<i>/\n",
      sweep.points.size(), sweep.points.size() == 1 ? "" : "s",
      studies::engine_name(request.engine), sweep.threads, sweep.timing_s, command.out_dir,
      command.out_dir);
  return 0;
}

}  // namespace lincov_mc::app
