#pragma once

/// @file
/// The input errors of a system's scenarios, as the schema marks them: the keys `--error-scale K`
/// scales (a σ by K, a noise density by K²). Each system's error scaling is driven by a table
/// over these keys (systems/error_scaling.hpp), and its test walks this list, so a new error key
/// cannot escape `--error-scale`.

#include <string>
#include <string_view>
#include <vector>

namespace lincov_mc::core {

/// One error key of the schema.
struct ErrorKey {
  std::string key;  ///< full dotted path, e.g. "sensors.gyro.bias_sigma3_deg_per_hr"
  int power = 1;    ///< scaled by K^power: 1 for a σ, 2 for a noise density
  double hi = 0.0;  ///< the largest value the key allows, in its file unit (the range is [0, hi])
  bool required = true;  ///< false: present only with some values (e.g. tracking = "features")
  int components = 1;    ///< 3 for a vector of 3σ per axis (override its elements as key[i])
};

// scenario_error_keys(const SystemSchema&) lists them (system_schema.hpp).

}  // namespace lincov_mc::core
