#pragma once

// Private to core/src: the shared sections of the scenario schema (scenario_schema.cpp) and the
// lookups scenario.cpp's loader uses; each system's own sections come with its SystemSchema
// (lincov_mc/core/system_schema.hpp).
//
// Adding a section or a system: docs/scenarios.md, "Extending the schema".

#include <span>
#include <string_view>

#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/core/schema.hpp"
#include "lincov_mc/core/system_schema.hpp"

namespace lincov_mc::core::schema {

/// Core's shared sections, parents before children.
std::span<const SectionDef> shared_sections();
/// The definition a system reads `path` with: its own, else core's shared one, else nullptr.
const SectionDef* find_section(const SystemSchema& system, std::string_view path);
/// Core's shared definition of `path`, or nullptr.
const SectionDef* find_shared_section(std::string_view path);

/// Keys of the root table itself (the [[maneuvers]] array).
std::span<const KeySpec> root_keys();
/// Keys of [scenario] (read first: it names the system). `system`'s choices are empty here.
std::span<const KeySpec> scenario_section_keys();
/// Keys of one [[timeline.key_times]] entry.
std::span<const KeySpec> key_time_keys();
/// Keys common to every [[maneuvers]] entry (name, kind), and those of each kind.
std::span<const KeySpec> maneuver_common_keys();
std::span<const KeySpec> maneuver_keys(ManeuverKind kind);

/// Spellings of the enumerations, in file form.
std::span<const std::string_view> filter_choices();
std::span<const std::string_view> side_choices();
std::span<const std::string_view> maneuver_kind_choices();

/// Reads [scenario] into out.info (name, description, system, filter).
void read_scenario_info(const TableReader& table, Scenario& out);
/// Reads the [[maneuvers]] entries of the root table (times and names only; their consistency
/// is checked in scenario.cpp).
void read_maneuvers(const TableReader& root, Scenario& out);

}  // namespace lincov_mc::core::schema
