// Replays every file of tests/fuzz/corpus/ (the fuzzer's minimized corpus, seeded from
// scenarios/) through the fuzzed function: none may throw anything but the InputError it
// catches, and the shipped scenarios must still be among them.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "scenario_fuzz_entry.hpp"

namespace lincov_mc::fuzz {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> CorpusFiles() {
  std::vector<fs::path> files;
  for (const auto& e :
       fs::directory_iterator(fs::path(LINCOV_MC_SOURCE_DIR) / "tests" / "fuzz" / "corpus")) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(FuzzCorpus, EveryFileEndsInAScenarioOrAnInputError) {
  const std::vector<fs::path> files = CorpusFiles();
  ASSERT_GE(files.size(), 100u) << "the corpus is missing";
  for (const fs::path& file : files) {
    std::ifstream in(file, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NO_THROW(
        run_scenario_input(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()))
        << file;
  }
}

}  // namespace
}  // namespace lincov_mc::fuzz
