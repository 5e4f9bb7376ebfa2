#pragma once

// Private to systems/src: the pieces of the two systems' schemas that read, derive and describe
// the sections of scenario_sections.hpp (the initial errors, the disturbances, the thrusters).

#include <span>
#include <string>
#include <string_view>

#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/core/system_schema.hpp"
#include "lincov_mc/systems/scenario_sections.hpp"

namespace lincov_mc::systems::section_io {

/// Spellings of [errors.disturbances].translational_model.
std::span<const std::string_view> translational_model_choices();

/// [actuators.thrusters]'s keys, reader and description.
std::span<const core::schema::KeySpec> thruster_keys();
Thrusters read_thrusters(const core::schema::TableReader& t);
void describe_thrusters(std::string& out, const Thrusters& t);

/// The translational part of [errors.disturbances] (model and downrange σ); `rotational` reads
/// rotational_sigma3_rad_per_rev as well.
Disturbances read_disturbances(const core::schema::TableReader& t, bool rotational);
/// The relative and per-vehicle acceleration PSDs from the downrange σ per revolution (Eq. 59-60).
void derive_translational_disturbance(const core::Orbit& orbit, Disturbances& d);

/// The initial errors' vector rows of describe() (relative and object inertial position and
/// velocity, dispersion | knowledge, 3σ in the file's units).
void describe_initial_errors(std::string& out, const Errors& e,
                             std::span<const core::schema::KeySpec> dispersion_keys);
/// The translational disturbance line of describe().
void describe_translational_disturbance(std::string& out, const Disturbances& d,
                                        std::span<const core::schema::KeySpec> keys);

}  // namespace lincov_mc::systems::section_io
