#pragma once

// Private to core/src: the scenario schema (which tables and keys exist, their types, units and
// range checks) and the registries of sections and systems, over the generic reader of
// lincov_mc/core/schema.hpp. scenario_schema.cpp defines them; scenario.cpp loads a file with
// them, checks what spans sections (the timeline), and describes the result.
//
// Adding a section or a system: docs/scenarios.md, "Extending the schema".

#include <span>
#include <string_view>

#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/core/schema.hpp"

namespace lincov_mc::core::schema {

/// Whether a section must, may, or must not appear for a system.
enum class Presence { kRequired, kOptional };

/// A table of the schema: its dotted path, keys, and the function that reads it into the
/// scenario (nullptr for a group such as [sensors] that holds only sub-tables).
///
/// A *variant* is a second definition of the same table for a system that uses fewer of its keys
/// (translational_3dof's [initial] has no attitude keys): same path, a non-empty `variant` name,
/// its own keys and reader, and `without` saying why the other keys of the shared (unnamed)
/// definition are not allowed. A key of the shared definition that the variant lacks is then
/// rejected as "key '...': expected no such key with system = \"...\" (<without>), found ...";
/// any other unknown key gets the usual "unknown key ..., did you mean ...?".
struct SectionDef {
  std::string_view path;
  std::span<const KeySpec> keys;
  void (*read)(const TableReader& table, Scenario& out);
  std::string_view variant = {};  // "" for the shared definition
  std::string_view without = {};  // variants: why the shared keys it lacks are not allowed
};

/// One use of a section by a system (`variant`: which definition of that path, "" the shared).
struct SectionUse {
  std::string_view path;
  Presence presence;
  std::string_view variant = {};
};

/// A closed-loop system and the sections its scenarios have.
struct SystemDef {
  std::string_view name;
  std::string_view summary;
  SystemKind kind;
  std::span<const SectionUse> sections;
};

/// Every section of every system, parents before children, in reading order.
std::span<const SectionDef> all_sections();
/// The section of that path and variant ("" the shared definition), or nullptr.
const SectionDef* find_section(std::string_view path, std::string_view variant = {});
/// Every registered system.
std::span<const SystemDef> all_systems();
/// The system of that name, or nullptr.
const SystemDef* find_system(std::string_view name);

/// Keys of the root table itself (the [[maneuvers]] array).
std::span<const KeySpec> root_keys();
/// Keys of [scenario] (read first: it names the system).
std::span<const KeySpec> scenario_section_keys();
/// Keys of one [[timeline.key_times]] entry.
std::span<const KeySpec> key_time_keys();
/// Keys of one [[sensors.optical_camera.features]] entry.
std::span<const KeySpec> feature_keys();
/// Keys common to every [[maneuvers]] entry (name, kind), and those of each kind.
std::span<const KeySpec> maneuver_common_keys();
std::span<const KeySpec> maneuver_keys(ManeuverKind kind);

/// Spellings of the enumerations, in file form.
std::span<const std::string_view> system_choices();
std::span<const std::string_view> filter_choices();
std::span<const std::string_view> side_choices();
std::span<const std::string_view> maneuver_kind_choices();
std::span<const std::string_view> tracking_choices();
std::span<const std::string_view> translational_model_choices();
std::span<const std::string_view> truth_dynamics_choices();

/// Reads [scenario] into out.info (name, description, system, filter).
void read_scenario_info(const TableReader& table, Scenario& out);
/// Reads the [[maneuvers]] entries of the root table (times and names only; their consistency
/// is checked in scenario.cpp).
void read_maneuvers(const TableReader& root, Scenario& out);

}  // namespace lincov_mc::core::schema
