// The registry of buildable closed-loop systems (registry.hpp).

#include "lincov_mc/systems/registry.hpp"

#include <algorithm>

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
    {&rendezvous_schema, &make_rendezvous_system, &check_rendezvous_model},
    {&translational_schema, &make_translational_system, &no_model_checks},
};

}  // namespace

std::span<const SystemEntry> system_registry() { return kSystems; }

const SystemEntry* find_system(std::string_view name) {
  const auto* it = std::find_if(std::begin(kSystems), std::end(kSystems),
                                [&](const SystemEntry& e) { return e.name() == name; });
  return it == std::end(kSystems) ? nullptr : it;
}

}  // namespace lincov_mc::systems
