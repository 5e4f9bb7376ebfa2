// The registry of buildable closed-loop systems (registry.hpp).

#include "lincov_mc/systems/registry.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "lincov_mc/systems/rendezvous_scenario.hpp"
#include "lincov_mc/systems/rendezvous_sections.hpp"
#include "lincov_mc/systems/translational_scenario.hpp"
#include "lincov_mc/systems/translational_sections.hpp"
#include "lincov_mc/truth/rendezvous_checks.hpp"
#include "lincov_mc/truth/rendezvous_truth.hpp"

namespace lincov_mc::systems {

namespace {

std::vector<core::JacobianCheckResult> check_rendezvous_model(const core::Scenario& scenario,
                                                              int points, std::uint64_t seed) {
  const truth::RendezvousTruth model(rendezvous_truth_options(scenario));
  return truth::check_rendezvous_truth_jacobians(model, points, seed);
}

std::vector<core::JacobianCheckResult> no_model_checks(const core::Scenario& /*scenario*/,
                                                       int /*points*/, std::uint64_t /*seed*/) {
  return {};
}

const SystemEntry kSystems[] = {
    {"rendezvous_6dof", &rendezvous_schema, &make_rendezvous_system, &check_rendezvous_model},
    {"translational_3dof", &translational_schema, &make_translational_system, &no_model_checks},
};

const core::SystemSchema* const kSchemas[] = {&rendezvous_schema(), &translational_schema()};

const core::SystemSchema& schema_named(std::string_view name, std::string_view caller) {
  const SystemEntry* e = find_system(name);
  if (e == nullptr)
    throw std::invalid_argument(fmt::format("{}: unknown system '{}'", caller, name));
  return e->schema();
}

}  // namespace

std::span<const SystemEntry> system_registry() { return kSystems; }

const SystemEntry* find_system(std::string_view name) {
  const auto* it = std::find_if(std::begin(kSystems), std::end(kSystems),
                                [&](const SystemEntry& e) { return e.name == name; });
  return it == std::end(kSystems) ? nullptr : it;
}

core::SystemSchemas system_schemas() { return kSchemas; }

core::Scenario load_scenario(const std::filesystem::path& path,
                             std::span<const core::ScenarioOverride> overrides) {
  return core::load_scenario(path, system_schemas(), overrides);
}

core::Scenario load_scenario_text(std::string_view text, const std::filesystem::path& shown) {
  return core::load_scenario_text(text, shown, system_schemas());
}

std::vector<std::string> known_systems() {
  std::vector<std::string> out;
  for (const SystemEntry& e : kSystems) out.emplace_back(e.name);
  return out;
}

std::vector<std::string> scenario_keys(std::string_view system) {
  return core::scenario_keys(schema_named(system, "scenario_keys"));
}

std::vector<core::ErrorKey> scenario_error_keys(std::string_view system) {
  return core::scenario_error_keys(schema_named(system, "scenario_error_keys"));
}

}  // namespace lincov_mc::systems
