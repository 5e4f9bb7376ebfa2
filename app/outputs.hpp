#pragma once

/// @file
/// What every command does with its output folder (docs/outputs.md, "Provenance" and "Output
/// folders"): checks it before any work, stamps the run's provenance into every output it wrote
/// (JSON files get a "provenance" field, report.html and summary.md a provenance section; the
/// sample store carries it as an attribute), and writes the manifest last.

#include <atomic>
#include <filesystem>
#include <string>

#include "lincov_mc/core/provenance.hpp"

namespace lincov_mc::app {

/// Stamps `provenance` (finished now) into the outputs in `dir` and writes its manifest.
void finish_outputs(const std::filesystem::path& dir, core::Provenance provenance);

/// A JSON output's text with the field "provenance" (the JSON text `provenance_json`) set, as
/// `dump(1)` writes it; empty when `text` is not JSON. A text in `dump(1)`'s form without the
/// field gets it appended without being parsed (the same bytes).
std::string stamped_json_text(const std::string& text, const std::string& provenance_json);

/// The provenance as a small HTML section (escaped) and as Markdown lines.
std::string provenance_html(const core::Provenance& p);
std::string provenance_markdown(const core::Provenance& p);

/// Installs SIGINT and SIGTERM handlers for the lifetime of the object: the first signal sets
/// stop() (the Monte Carlo checkpoints after its current block and returns), a second one
/// ends the process at once with the default action.
class StopOnSignal {
 public:
  StopOnSignal();
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;
  const std::atomic<bool>* flag() const;
  /// The signal received (0 if none): the process then exits with 128 + signal.
  static int signal_received();
};

}  // namespace lincov_mc::app
