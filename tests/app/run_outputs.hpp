#pragma once

// What the command-line tests compare between two Monte Carlo output folders.

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_support.hpp"
#include "lincov_mc/montecarlo/sample_store.hpp"

namespace lincov_mc::app::testing {

/// A path quoted for the shell.
inline std::string Q(const std::filesystem::path& p) { return Quoted(p.string()); }

/// montecarlo.json without what may differ between two runs of the same samples.
inline nlohmann::ordered_json Statistics(const std::filesystem::path& dir) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(ReadAll(dir / "montecarlo.json"));
  for (const char* key : {"threads", "timing_s", "provenance"}) j.erase(key);
  return j;
}

/// Every stored record and failure of two stores, bit for bit.
inline void ExpectSameStore(const std::filesystem::path& a, const std::filesystem::path& b) {
  const montecarlo::StoreReader x(a);
  const montecarlo::StoreReader y(b);
  ASSERT_EQ(x.rows(), y.rows());
  EXPECT_TRUE(x.layout().compatible(y.layout()));
  const auto rx = x.read(0, x.rows());
  const auto ry = y.read(0, y.rows());
  for (std::size_t k = 0; k < rx.size(); ++k) EXPECT_TRUE(rx[k] == ry[k]) << "row " << k;
  EXPECT_EQ(x.failures(), y.failures());
}

}  // namespace lincov_mc::app::testing
