// The fuzzed function (scenario_fuzz_entry.hpp).

#include "scenario_fuzz_entry.hpp"

#include <string_view>

#include "lincov_mc/core/input_error.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/systems/scenario_schemas.hpp"

namespace lincov_mc::fuzz {

int run_scenario_input(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const core::Scenario scenario = systems::load_scenario_text(text, "fuzz.toml");
    const std::string summary = core::describe(scenario);
    (void)summary;
  } catch (const core::InputError&) {
    // The expected outcome of bad input.
  }
  return 0;
}

}  // namespace lincov_mc::fuzz
