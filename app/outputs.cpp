#include "outputs.hpp"

#include <csignal>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "lincov_mc/core/atomic_file.hpp"
#include "lincov_mc/core/output_folder.hpp"
#include "lincov_mc/core/text_escape.hpp"

namespace lincov_mc::app {

namespace fs = std::filesystem;

namespace {

using Json = nlohmann::ordered_json;

std::atomic<bool> g_stop{false};
volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_stop_signal(int sig) {
  if (g_stop.load()) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_signal = sig;
  g_stop.store(true);
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

std::string html_escape(const std::string& s) { return core::escape_html(s); }

std::string command_line_text(const core::Provenance& p) {
  std::string text;
  for (const std::string& a : p.command_line) {
    if (!text.empty()) text += ' ';
    const bool quote = a.find_first_of(" \t\"'") != std::string::npos || a.empty();
    text += quote ? "'" + a + "'" : a;
  }
  return text;
}

/// stamped_json_text() without parsing, for a file in the form `dump(1)` writes (an object, one
/// space of indent per level, so its keys are the lines that start with one space and a quote):
/// the field is written as `dump(1)` of the parsed file would write it, its lines one space
/// deeper — appended last when the file has none, or in place of the value when "provenance" is
/// its last field (montecarlo.json carries the run's own). Empty when the text is not in that
/// form, or its "provenance" is followed by another field.
std::string stamped_by_text(const std::string& text, const Json& provenance) {
  static const std::string head = "{\n \"";
  static const std::string tail = "\n}\n";
  static const std::string key = "\n \"provenance\": ";
  if (text.size() < head.size() + tail.size() || text.compare(0, head.size(), head) != 0 ||
      text.compare(text.size() - tail.size(), tail.size(), tail) != 0) {
    return {};
  }
  // dump() escapes newlines inside strings, so "\n \"" starts a line: a top-level key.
  const std::size_t at = text.find(key);
  std::size_t keep = text.size() - tail.size();
  std::string_view separator = ",\n \"provenance\": ";
  if (at != std::string::npos) {
    if (text.find("\n \"", at + key.size()) != std::string::npos) return {};
    keep = at + key.size();
    separator = {};
  }
  const std::string p = provenance.dump(1);
  std::string out;
  out.reserve(keep + p.size() + p.size() / 8 + 32);
  out.append(text, 0, keep);
  out += separator;
  for (const char c : p) {
    out += c;
    if (c == '\n') out += ' ';
  }
  out += tail;
  return out;
}

void stamp_json(const fs::path& file, const Json& provenance) {
  const std::string text = stamped_json_text(read_text(file), provenance.dump());
  if (!text.empty()) core::write_file_atomically(file, text);
}

}  // namespace

std::string stamped_json_text(const std::string& text, const std::string& provenance_json) {
  const Json provenance = Json::parse(provenance_json);
  std::string fast = stamped_by_text(text, provenance);
  if (!fast.empty()) return fast;
  Json j;
  try {
    j = Json::parse(text);
  } catch (const nlohmann::json::exception&) {
    return {};  // not a JSON document of ours
  }
  if (!j.is_object()) {
    Json wrapped;
    wrapped["provenance"] = provenance;
    wrapped["data"] = std::move(j);
    j = std::move(wrapped);
  } else {
    j["provenance"] = provenance;
  }
  return j.dump(1) + "\n";
}

std::string provenance_html(const core::Provenance& p) {
  std::string h = "<section id=\"provenance\"><h2>Provenance</h2><table>\n";
  auto row = [&](const std::string& k, const std::string& v) {
    h += "<tr><th>" + html_escape(k) + "</th><td><code>" + html_escape(v) + "</code></td></tr>\n";
  };
  row("program", p.program + " " + p.version + " (" + p.revision + ")");
  row("command line", command_line_text(p));
  row("scenario", p.scenario_path + " (SHA-256 " + p.scenario_sha256 + ")");
  row("settings", p.settings.dump());
  row("started (UTC)", p.started_utc);
  row("finished (UTC)", p.finished_utc);
  h += "</table></section>\n";
  return h;
}

std::string provenance_markdown(const core::Provenance& p) {
  std::string m = "\n## Provenance\n\n";
  m += "- program: " + p.program + " " + p.version + " (" + p.revision + ")\n";
  m += "- command line: `" + command_line_text(p) + "`\n";
  m += "- scenario: " + core::escape_markdown(p.scenario_path) + " (SHA-256 " + p.scenario_sha256 +
       ")\n";
  m += "- settings: `" + p.settings.dump() + "`\n";
  m += "- started " + p.started_utc + ", finished " + p.finished_utc + " (UTC)\n";
  return m;
}

void finish_outputs(const fs::path& dir, core::Provenance provenance) {
  provenance.finished_utc = core::utc_now();
  const Json pj = core::to_json(provenance);
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator();
       ++it) {
    const std::string name = it->path().filename().string();
    // .partial, and a folder with its own manifest (a campaign's case: another run).
    if (it->is_directory() &&
        (name == core::kPartialFolder || fs::exists(it->path() / core::kManifestFile))) {
      it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file() || name == core::kManifestFile ||
        name.find(".tmp.") != std::string::npos) {
      continue;
    }
    const std::string ext = it->path().extension().string();
    if (ext == ".json") {
      stamp_json(it->path(), pj);
    } else if (ext == ".html") {
      std::string text = read_text(it->path());
      const auto body = text.rfind("</body>");
      const std::string section = provenance_html(provenance);
      if (body == std::string::npos) {
        text += section;
      } else {
        text.insert(body, section);
      }
      core::write_file_atomically(it->path(), text);
    } else if (ext == ".md") {
      core::write_file_atomically(it->path(),
                                  read_text(it->path()) + provenance_markdown(provenance));
    }
  }
  core::write_manifest(dir, provenance);
}

StopOnSignal::StopOnSignal() {
  g_stop.store(false);
  g_signal = 0;
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
}

StopOnSignal::~StopOnSignal() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

const std::atomic<bool>* StopOnSignal::flag() const { return &g_stop; }

int StopOnSignal::signal_received() { return static_cast<int>(g_signal); }

}  // namespace lincov_mc::app
