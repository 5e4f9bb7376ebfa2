#pragma once

/// @file
/// `--error-scale K` from a table: each system lists the fields of its options that input errors
/// fill, with their power (a σ ×K, a noise density ×K²) and the scenario error keys
/// (core::scenario_error_keys()) that fill them. scale_errors() of each system walks its table;
/// tests/systems/error_scaling_test.cpp checks that every error key of the schema is claimed by
/// a field of each system that reads it, and that scaling the options is scaling the file.

#include <span>
#include <string_view>
#include <vector>

#include "lincov_mc/systems/rendezvous_system.hpp"
#include "lincov_mc/systems/translational_system.hpp"

namespace lincov_mc::systems {

/// One scaled field (or group of fields) of a system's options.
template <typename Options>
struct ErrorField {
  std::string_view name;  ///< the options member, e.g. "truth.gyro_b.sigma"
  int power = 1;          ///< scaled by K^power: 1 for a σ, 2 for a noise density
  /// The scenario error keys (full dotted paths) whose values the field holds; empty for a field
  /// no key fills (kept scaled so options built by hand scale whole).
  std::vector<std::string_view> keys;
  /// Appends a pointer to each double of the field (a vector or matrix field: every element).
  void (*values)(Options& options, std::vector<double*>& out);
};

/// Every field rendezvous scale_errors() scales.
std::span<const ErrorField<RendezvousOptions>> rendezvous_error_fields();
/// Every field translational scale_errors() scales.
std::span<const ErrorField<TranslationalOptions>> translational_error_fields();

/// Each field of `fields` multiplied by K (power 1) or K·K (power 2), once.
template <typename Options>
Options scale_error_fields(Options options, double k, std::span<const ErrorField<Options>> fields) {
  std::vector<double*> values;
  for (const ErrorField<Options>& f : fields) {
    values.clear();
    f.values(options, values);
    const double factor = f.power == 2 ? k * k : k;
    for (double* x : values) *x *= factor;
  }
  return options;
}

}  // namespace lincov_mc::systems
