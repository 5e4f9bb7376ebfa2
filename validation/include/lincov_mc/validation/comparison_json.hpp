#pragma once

/// @file
/// comparison.json: the machine-readable contract of a comparison (docs/outputs.md).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "lincov_mc/core/atomic_file.hpp"
#include "lincov_mc/validation/comparison.hpp"

namespace lincov_mc::validation {

/// The comparison as the comparison.json document (docs/outputs.md). Keys keep the contract's
/// order; non-finite numbers are written as null.
nlohmann::ordered_json to_json(const Comparison& comparison);

/// Writes a file atomically (core/atomic_file.hpp: a temporary file in the same folder, then
/// rename()).
using core::write_file_atomically;  // core/atomic_file.hpp

/// Writes to_json(comparison) (indented) to `path`, atomically.
/// @throws std::runtime_error naming the path if it cannot be written.
void write_comparison_json(const Comparison& comparison, const std::filesystem::path& path);

}  // namespace lincov_mc::validation
