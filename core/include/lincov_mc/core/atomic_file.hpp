#pragma once

/// @file
/// Results are written atomically: a temporary file in the same folder, then rename(), so a
/// reader never sees half a file and a failed run leaves nothing half-written.

#include <filesystem>
#include <string>

namespace lincov_mc::core {

/// Writes `contents` to `path` through a uniquely named temporary file in the same folder
/// (`<name>.tmp.<pid>.<n>`) and a rename. The temporary file is removed on failure.
/// @throws std::runtime_error naming the file if it cannot be written or renamed
void write_file_atomically(const std::filesystem::path& path, const std::string& contents);

}  // namespace lincov_mc::core
