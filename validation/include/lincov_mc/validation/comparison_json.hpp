#pragma once

/// @file
/// comparison.json: the machine-readable contract of a comparison (docs/outputs.md).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "lincov_mc/validation/comparison.hpp"

namespace lincov_mc::validation {

/// The comparison as the comparison.json document (docs/outputs.md). Keys keep the contract's
/// order; non-finite numbers are written as null.
nlohmann::ordered_json to_json(const Comparison& comparison);

/// Writes `content` to `path` atomically: a temporary file in the same folder, then rename().
/// @throws std::runtime_error naming the path if it cannot be written.
void write_file_atomically(const std::filesystem::path& path, const std::string& content);

/// Writes to_json(comparison) (indented) to `path`, atomically.
/// @throws std::runtime_error naming the path if it cannot be written.
void write_comparison_json(const Comparison& comparison, const std::filesystem::path& path);

}  // namespace lincov_mc::validation
