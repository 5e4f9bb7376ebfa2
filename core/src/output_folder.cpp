#include "lincov_mc/core/output_folder.hpp"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <system_error>

#include "lincov_mc/core/atomic_file.hpp"
#include "lincov_mc/core/input_error.hpp"

namespace lincov_mc::core {

namespace fs = std::filesystem;

namespace {

using Json = nlohmann::ordered_json;

InputError folder_error(const std::string& option, const fs::path& dir, const std::string& expected,
                        const std::string& found) {
  return InputError(
      {"command line", 0, 0}, option, expected, found,
      "option '" + option + "' (" + dir.string() + "): expected " + expected + ", found " + found);
}

bool writable(const fs::path& dir) { return ::access(dir.c_str(), W_OK | X_OK) == 0; }

/// The entries of `dir` that lincov-mc did not write (none if all are its own).
std::vector<std::string> foreign_entries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (!is_lincov_output_name(name)) out.push_back(name);
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool is_empty_folder(const fs::path& dir) {
  return fs::directory_iterator(dir) == fs::directory_iterator();
}

}  // namespace

bool is_lincov_output_name(const std::string& name) {
  static const std::vector<std::string> kNames = {
      kManifestFile,     kPartialFolder, "lincov.json",       "lincov_history.csv",
      "montecarlo.json", "sums.bin",     "store.h5",          "comparison.json",
      "report.html",     "summary.md",   "plan.json",         "study.json",
      "study.md",        "study",        "replay.json",       "replay.csv",
      "failures.csv",    "lincov",       "sweep.json",        "sweep.csv",
      "sweep",           "budget.json",  "budget_history.csv"};
  if (std::find(kNames.begin(), kNames.end(), name) != kNames.end()) return true;
  return name.find(".tmp.") != std::string::npos;
}

void check_output_folder(const fs::path& dir, bool force, const std::string& option) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) {
      throw folder_error(option, dir, "a folder (or a path to create one at)", "an existing file");
    }
    if (!writable(dir)) throw folder_error(option, dir, "a writable folder", "no write permission");
    if (is_empty_folder(dir)) return;
    const std::vector<std::string> foreign = foreign_entries(dir);
    if (!foreign.empty()) {
      throw folder_error(option, dir,
                         "an empty folder or one holding only lincov-mc outputs (--force replaces "
                         "those)",
                         "'" + foreign.front() + "', which lincov-mc did not write");
    }
    if (!force) {
      throw folder_error(option, dir,
                         "an empty or new folder (this one holds another run's files: --force "
                         "replaces them, --resume continues an interrupted run)",
                         "a non-empty folder");
    }
    return;
  }
  // The nearest existing ancestor must be a writable folder.
  fs::path parent = dir.has_parent_path() ? dir.parent_path() : fs::path(".");
  while (!parent.empty() && !fs::exists(parent, ec)) {
    parent = parent.has_parent_path() && parent.parent_path() != parent ? parent.parent_path()
                                                                        : fs::path();
  }
  if (parent.empty()) parent = ".";
  if (!fs::is_directory(parent, ec)) {
    throw folder_error(option, dir, "a path whose parent is a folder",
                       "'" + parent.string() + "', a file");
  }
  if (!writable(parent)) {
    throw folder_error(option, dir, "a path in a writable folder",
                       "no write permission in '" + parent.string() + "'");
  }
}

void prepare_output_folder(const fs::path& dir, bool force, const std::string& option) {
  check_output_folder(dir, force, option);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw folder_error(option, dir, "a folder that can be created", ec.message());
  }
  if (!force) return;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (is_lincov_output_name(e.path().filename().string())) fs::remove_all(e.path());
  }
}

int remove_temporaries(const fs::path& dir) {
  int removed = 0;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  std::vector<fs::path> doomed;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp.") != std::string::npos) doomed.push_back(e.path());
  }
  for (const fs::path& p : doomed) removed += fs::remove(p, ec) ? 1 : 0;
  return removed;
}

void write_manifest(const fs::path& dir, const Provenance& provenance) {
  std::vector<fs::path> files;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator();
       ++it) {
    const std::string name = it->path().filename().string();
    if (it->is_directory() && name == kPartialFolder) {
      it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file()) continue;
    if (name == kManifestFile || name.find(".tmp.") != std::string::npos) continue;
    files.push_back(fs::relative(it->path(), dir));
  }
  std::sort(files.begin(), files.end());
  Json list = Json::array();
  for (const fs::path& f : files) {
    list.push_back({{"path", f.generic_string()},
                    {"bytes", fs::file_size(dir / f)},
                    {"sha256", sha256_file(dir / f)}});
  }
  Json j;
  j["format"] = "lincov_mc.manifest/1";
  j["complete"] = true;
  j["provenance"] = to_json(provenance);
  j["files"] = std::move(list);
  write_file_atomically(dir / kManifestFile, j.dump(1) + "\n");
}

Json verify_manifest(const fs::path& dir) {
  const fs::path file = dir / kManifestFile;
  auto bad = [&](const std::string& expected, const std::string& found) {
    return InputError(
        {file.string(), 0, 0}, "", expected, found,
        "output folder '" + dir.string() + "': expected " + expected + ", found " + found);
  };
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw bad("a complete lincov-mc output folder (its manifest.json is written last)",
              "no manifest.json: an incomplete run (resume it with --resume) or not an output "
              "folder");
  }
  Json j;
  try {
    j = Json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw bad("a readable manifest.json", std::string("invalid JSON (") + e.what() + ")");
  }
  if (!j.is_object() || j.value("format", "") != "lincov_mc.manifest/1" || !j.contains("files") ||
      !j.at("files").is_array()) {
    throw bad("a manifest of format lincov_mc.manifest/1", "another format");
  }
  for (const Json& f : j.at("files")) {
    const std::string path = f.value("path", "");
    const fs::path p = dir / path;
    std::error_code ec;
    if (path.empty() || !fs::is_regular_file(p, ec)) {
      throw bad("every file the manifest lists", "'" + path + "' missing");
    }
    if (fs::file_size(p) != f.value("bytes", std::uintmax_t{0}) ||
        sha256_file(p) != f.value("sha256", "")) {
      throw bad("every file as the manifest lists it (size and SHA-256)",
                "'" + path + "' changed since the run wrote it");
    }
  }
  return j;
}

}  // namespace lincov_mc::core
