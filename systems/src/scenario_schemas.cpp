// The systems' scenario schemas and the reader that uses them (scenario_schemas.hpp).

#include "lincov_mc/systems/scenario_schemas.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <stdexcept>

#include "lincov_mc/systems/rendezvous_sections.hpp"
#include "lincov_mc/systems/translational_sections.hpp"

namespace lincov_mc::systems {

namespace {

const core::SystemSchema* const kSchemas[] = {&rendezvous_schema(), &translational_schema()};

const core::SystemSchema& schema_named(std::string_view name, std::string_view caller) {
  const auto* it = std::find_if(std::begin(kSchemas), std::end(kSchemas),
                                [&](const core::SystemSchema* s) { return s->name == name; });
  if (it == std::end(kSchemas))
    throw std::invalid_argument(fmt::format("{}: unknown system '{}'", caller, name));
  return **it;
}

}  // namespace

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
  for (const core::SystemSchema* s : kSchemas) out.emplace_back(s->name);
  return out;
}

std::vector<std::string> scenario_keys(std::string_view system) {
  return core::scenario_keys(schema_named(system, "scenario_keys"));
}

std::vector<core::ErrorKey> scenario_error_keys(std::string_view system) {
  return core::scenario_error_keys(schema_named(system, "scenario_error_keys"));
}

}  // namespace lincov_mc::systems
