#pragma once

/// @file
/// Output folders hold one complete run (docs/outputs.md, "Output folders"):
/// - a run refuses a folder that holds another run's files unless told to replace them
///   (`--force`), and checks before any work that it can write there;
/// - `manifest.json`, written last, lists every file of the run with its size and SHA-256: a
///   folder without one is incomplete (a run interrupted while writing), and a file whose digest
///   differs from its entry has been changed since (verify_manifest()).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "lincov_mc/core/provenance.hpp"

namespace lincov_mc::core {

/// The manifest's file name.
inline constexpr const char* kManifestFile = "manifest.json";
/// The folder inside an output folder where a running Monte Carlo keeps its checkpoint and
/// store segments; it is removed when the run completes.
inline constexpr const char* kPartialFolder = ".partial";

/// Makes `dir` ready for a new run of a command: creates it if missing and checks that it is a
/// folder this process can write to. A folder that holds anything is refused unless `force`, in
/// which case the files lincov-mc writes (and their temporaries) are removed first; a file
/// lincov-mc does not write is never removed: its presence is refused even with `force`.
/// @throws InputError naming `option` (e.g. "--out") and what was found.
void prepare_output_folder(const std::filesystem::path& dir, bool force,
                           const std::string& option = "--out");

/// Checks, creating nothing, that `dir` could be prepared (prepare_output_folder()): not a file,
/// its nearest existing ancestor a writable folder, empty unless `force`.
/// @throws InputError as prepare_output_folder().
void check_output_folder(const std::filesystem::path& dir, bool force,
                         const std::string& option = "--out");

/// Whether a name is one lincov-mc writes in an output folder (or a temporary of one).
bool is_lincov_output_name(const std::string& name);

/// Removes the temporary files (`*.tmp.*`) an interrupted write left in `dir` (not recursive
/// into `.partial`, which the Monte Carlo cleans itself). Returns how many were removed.
int remove_temporaries(const std::filesystem::path& dir);

/// Writes `dir/manifest.json`: the provenance and, for every regular file below `dir` (the
/// manifest itself, temporaries and `.partial` excepted), its path relative to `dir`, its size
/// and its SHA-256 — the last file a run writes.
void write_manifest(const std::filesystem::path& dir, const Provenance& provenance);

/// Reads `dir/manifest.json` and checks every file it lists (present, same size and SHA-256).
/// Returns the manifest. @throws InputError naming the folder and the first file that is
/// missing or changed, or a missing manifest ("an incomplete or foreign output folder").
nlohmann::ordered_json verify_manifest(const std::filesystem::path& dir);

}  // namespace lincov_mc::core
