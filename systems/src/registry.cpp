// The registry of buildable closed-loop systems (registry.hpp).

#include "lincov_mc/systems/registry.hpp"

#include <algorithm>

#include "lincov_mc/systems/rendezvous_scenario.hpp"
#include "lincov_mc/systems/translational_scenario.hpp"

namespace lincov_mc::systems {

namespace {

const SystemEntry kSystems[] = {
    {"rendezvous_6dof", &make_rendezvous_system},
    {"translational_3dof", &make_translational_system},
};

}  // namespace

std::span<const SystemEntry> system_registry() { return kSystems; }

const SystemEntry* find_system(std::string_view name) {
  const auto* it = std::find_if(std::begin(kSystems), std::end(kSystems),
                                [&](const SystemEntry& e) { return e.name == name; });
  return it == std::end(kSystems) ? nullptr : it;
}

}  // namespace lincov_mc::systems
