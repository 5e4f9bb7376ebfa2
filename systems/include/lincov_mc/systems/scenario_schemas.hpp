#pragma once

/// @file
/// The scenario schemas of the systems a file may name, and the reader that uses them. Reading
/// and validating a scenario needs only these: they depend on core/ alone, not on the truth
/// models or the flight software (library lincov_mc::systems_schemas). The systems that can be
/// built from a scenario are listed in registry.hpp, one entry per schema here.

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/core/scenario_error_keys.hpp"

namespace lincov_mc::systems {

/// Every system's scenario schema, in a fixed order (what core::load_scenario is given). The one
/// list of them: a new system adds its schema here (docs/adding_a_model.md).
core::SystemSchemas system_schemas();

/// core::load_scenario() with every system's schema: reads and fully validates a scenario file,
/// with numeric values replaced by `overrides` before validation.
/// @throws core::InputError for the first problem found, naming file, line, column and key
core::Scenario load_scenario(const std::filesystem::path& path,
                             std::span<const core::ScenarioOverride> overrides = {});

/// load_scenario() of a file's text already in memory (the fuzzer's entry, tests/fuzz).
core::Scenario load_scenario_text(std::string_view text, const std::filesystem::path& shown);

/// The names of the systems a scenario may name in `scenario.system`.
std::vector<std::string> known_systems();

/// Every key (full dotted path, arrays of tables as `name[]`) that a scenario for `system` may
/// contain, in schema order; tables appear as their own entries. For docs and tooling.
/// @throws std::invalid_argument for an unknown system
std::vector<std::string> scenario_keys(std::string_view system);

/// Every error key of a system's sections (core::scenario_error_keys).
/// @throws std::invalid_argument for an unknown system
std::vector<core::ErrorKey> scenario_error_keys(std::string_view system);

}  // namespace lincov_mc::systems
