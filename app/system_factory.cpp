#include "system_factory.hpp"

#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "cli_values.hpp"
#include "lincov_mc/core/input_error.hpp"
#include "lincov_mc/systems/registry.hpp"

namespace lincov_mc::app {

namespace {

/// Line of the `system = ...` key in the scenario file (0 if not found), for the message.
int system_key_line(const std::filesystem::path& path) {
  std::ifstream in(path);
  const std::regex key(R"(^\s*system\s*=)");
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (std::regex_search(line, key)) return number;
  }
  return 0;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + ("\"" + n + "\"");
  return out.empty() ? "none yet" : out;
}

}  // namespace

std::vector<std::string> buildable_systems() {
  std::vector<std::string> names;
  for (const systems::SystemEntry& e : systems::system_registry()) names.emplace_back(e.name());
  return names;
}

std::unique_ptr<core::ClosedLoopSystem> make_system(const core::Scenario& scenario,
                                                    const SystemRequest& request) {
  if (const systems::SystemEntry* entry = systems::find_system(scenario.info.system_name)) {
    auto system = entry->make(scenario, request.filter, request.error_scale);
    if (request.only_source.empty()) return system;
    const std::vector<std::string> sources = system->error_sources();
    for (std::size_t g = 0; g < sources.size(); ++g) {
      if (sources[g] == request.only_source) return system->only_source(static_cast<int>(g));
    }
    throw bad_option("--only-source",
                     "an error source of " + system->name() + " (" + joined(sources) + ")",
                     "\"" + request.only_source + "\"");
  }
  const std::string file = scenario.source_path.string();
  throw core::InputError(
      {file, system_key_line(scenario.source_path), 1}, "scenario.system",
      "a system with a closed-loop implementation (" + joined(buildable_systems()) + ")",
      "\"" + scenario.info.system_name + "\"",
      "key 'scenario.system': the closed-loop system \"" + scenario.info.system_name +
          "\" is described but not implemented yet; systems that run: " +
          joined(buildable_systems()));
}

}  // namespace lincov_mc::app
