#pragma once

// Bad scenario files made from a shipped one by changing one line, and the error each must give.
// Shared by tests/core/scenario_test.cpp (the library's InputError) and
// tests/app/validate_cli_test.cpp (the same errors through `lincov-mc validate`).

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace lincov_mc::testing {

/// The repository root (tests run there, but the macro makes them independent of it).
inline std::filesystem::path source_dir() { return std::filesystem::path(LINCOV_MC_SOURCE_DIR); }

/// A shipped scenario file.
inline std::filesystem::path shipped(std::string_view name) {
  return source_dir() / "scenarios" / std::string(name);
}

inline std::vector<std::string> read_lines(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

inline void write_lines(const std::filesystem::path& path, const std::vector<std::string>& lines) {
  std::ofstream out(path);
  for (const std::string& line : lines) out << line << "\n";
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

/// A folder of its own for this test process (ctest runs tests in parallel processes).
inline std::filesystem::path scratch_dir() {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("lincov_mc_scenario_tests_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

/// A one-line change of a shipped scenario.
struct Mutation {
  std::string name;         ///< test name, also the temporary file's name
  std::string source;       ///< shipped file, e.g. "example_a.toml"
  std::string after;        ///< search starts after the first line starting with this ("" = top)
  std::string prefix;       ///< the first line (after `after`) starting with this is replaced
  std::string replacement;  ///< its new text ("" keeps the line count: an empty line)
  std::string key;          ///< the key the error must name ("" for a syntax error)
  bool at_table_header = false;  ///< the error names the line of `after` (a missing key)
  std::string message_part;      ///< a piece of text the message must contain
  /// A derived check reported at another key: the error names the first line starting with
  /// this ("" = the changed line).
  std::string error_line_prefix = {};
};

/// gtest prints a case by its name.
inline void PrintTo(const Mutation& m, std::ostream* os) { *os << m.name; }

/// The written file and the line the error must name.
struct MutatedFile {
  std::filesystem::path path;
  int expected_line = 0;  ///< 1-based
};

inline MutatedFile apply(const Mutation& m) {
  std::vector<std::string> lines = read_lines(shipped(m.source));
  std::size_t start = 0;
  std::size_t header = 0;
  if (!m.after.empty()) {
    while (start < lines.size() && lines[start].rfind(m.after, 0) != 0) ++start;
    if (start == lines.size()) throw std::runtime_error("no line '" + m.after + "'");
    header = start;
    ++start;
  }
  std::size_t i = start;
  while (i < lines.size() && lines[i].rfind(m.prefix, 0) != 0) ++i;
  if (i == lines.size()) throw std::runtime_error("no line starting with '" + m.prefix + "'");
  lines[i] = m.replacement;
  MutatedFile out;
  out.path = scratch_dir() / (m.name + ".toml");
  out.expected_line = static_cast<int>(m.at_table_header ? header : i) + 1;
  if (!m.error_line_prefix.empty()) {
    std::size_t k = 0;
    while (k < lines.size() && lines[k].rfind(m.error_line_prefix, 0) != 0) ++k;
    if (k == lines.size()) throw std::runtime_error("no line '" + m.error_line_prefix + "'");
    out.expected_line = static_cast<int>(k) + 1;
  }
  write_lines(out.path, lines);
  return out;
}

/// The error kinds every layer must report with file, line and key (example_a.toml, and the
/// translational_3dof sections of translational.toml).
inline std::vector<Mutation> error_cases() {
  const std::string a = "example_a.toml";
  const std::string t = "translational.toml";
  const std::string cam = "[sensors.range_camera]";
  const std::string gyro = "[sensors.gyro]";
  const std::string bias = "bias_sigma3_deg_per_hr";
  return {
      {"syntax_error", a, gyro, bias, "bias_sigma3_deg_per_hr = = 3.0", "", false,
       "TOML syntax error"},
      {"unknown_key", a, gyro, bias, "bias_sigma3_deg_per_hrr = 3.0",
       "sensors.gyro.bias_sigma3_deg_per_hrr", false, "did you mean 'bias_sigma3_deg_per_hr'?"},
      {"unknown_table", a, "", "[orbit]", "[orbitt]", "orbitt", false, "did you mean 'orbit'?"},
      {"missing_key", a, gyro, bias, "", "sensors.gyro.bias_sigma3_deg_per_hr", true,
       "missing key"},
      {"wrong_type", a, gyro, bias, "bias_sigma3_deg_per_hr = \"3.0\"",
       "sensors.gyro.bias_sigma3_deg_per_hr", false,
       "expected a non-negative number ≤ 3600 [deg/h], found \"3.0\""},
      {"negative_sigma", a, gyro, bias, "bias_sigma3_deg_per_hr = -3.0",
       "sensors.gyro.bias_sigma3_deg_per_hr", false,
       "expected a non-negative number ≤ 3600 [deg/h], found -3.0"},
      {"negative_vector_element", a, "[errors.initial_dispersion]", "relative_position_sigma3_m",
       "relative_position_sigma3_m = [300.0, -300.0, 30.0]",
       "errors.initial_dispersion.relative_position_sigma3_m", false, "element [1]"},
      {"nan", a, gyro, bias, "bias_sigma3_deg_per_hr = nan", "sensors.gyro.bias_sigma3_deg_per_hr",
       false, "found nan"},
      {"inf_not_allowed", a, gyro, bias, "bias_sigma3_deg_per_hr = inf",
       "sensors.gyro.bias_sigma3_deg_per_hr", false, "found inf"},
      {"negative_inf_time_constant", a, gyro, "parameter_time_constant_s",
       "parameter_time_constant_s = -inf", "sensors.gyro.parameter_time_constant_s", false,
       "a number in [1, 1e+09] or inf [s]"},
      {"unknown_enum_value", a, "[scenario]", "filter", "filter = \"ekff\"", "scenario.filter",
       false, "did you mean \"ekf\"?"},
      {"maneuvers_out_of_order", a, "", "t_s = 1500.0", "t_s = 500.0", "maneuvers[1].t_s", false,
       "strictly increasing"},
      {"measurement_interval_zero", a, "[sensors.optical_camera]", "interval_s", "interval_s = 0.0",
       "sensors.optical_camera.interval_s", false, "a number in [0.0001, 864000] [s]"},
      {"measurement_interval_negative", a, "[sensors.star_camera]", "interval_s",
       "interval_s = -10.0", "sensors.star_camera.interval_s", false,
       "a number in [0.0001, 864000] [s]"},
      {"maneuver_after_arrival", a, "", "t_s = 1500.0", "t_s = 1850.0", "maneuvers[1].t_s", false,
       "before the arrival of 'transfer'"},
      {"key_time_unknown_event", a, "", "event = \"midcourse\"", "event = \"midcourze\"",
       "timeline.key_times[3].event", false, "did you mean 'midcourse'?"},
      {"key_time_after_duration", a, "", "t_s = 1900.0", "t_s = 2000.0",
       "timeline.key_times[7].t_s", false, "within the duration"},
      {"arrival_after_duration", a, "", "arrival_t_s = 1800.0", "arrival_t_s = 2500.0",
       "maneuvers[0].arrival_t_s", false, "within the duration [0, 1900]"},
      {"duplicate_maneuver_name", a, "", "name = \"midcourse\"", "name = \"transfer\"",
       "maneuvers[1].name", false, "not used by an earlier maneuver"},
      {"unknown_targeting", a, "", "targeting = \"transfer\"       #", "targeting = \"transferr\"",
       "maneuvers[2].targeting", false, "did you mean 'transfer'?"},
      {"inertia_not_physical", a, "[chaser]", "inertia_kg_m2",
       "inertia_kg_m2 = [[450.0, 0.0, 0.0], [0.0, 200.0, 0.0], [0.0, 0.0, 180.0]]",
       "chaser.inertia_kg_m2", false, "triangle inequality"},
      {"inertia_not_positive_definite", a, "[object]", "inertia_kg_m2",
       "inertia_kg_m2 = [[2500.0, 0.0, 0.0], [0.0, -3000.0, 0.0], [0.0, 0.0, 1500.0]]",
       "object.inertia_kg_m2", false, "not positive-definite"},
      {"rotation_vector_too_large", a, "[sensors.star_camera]", "mounting_rotvec_deg",
       "mounting_rotvec_deg = [150.0, 150.0, 0.0]", "sensors.star_camera.mounting_rotvec_deg",
       false, "at most 180 deg"},
      {"rotation_vector_element_too_large", a, "[sensors.star_camera]", "mounting_rotvec_deg",
       "mounting_rotvec_deg = [190.0, 0.0, 0.0]", "sensors.star_camera.mounting_rotvec_deg", false,
       "element [0]: expected a number in [-180, 180] [deg]"},
      {"planning_option_before_transfer", a, "[planning]", "midcourse_options_min_before_arrival",
       "midcourse_options_min_before_arrival = [2.0, 25.0]",
       "planning.midcourse_options_min_before_arrival[1]", false, "25 min"},
      // translational_3dof
      {"tr_unknown_key", t, cam, "range_noise_sigma3_m", "range_noise_sigma3_mm = 1.0",
       "sensors.range_camera.range_noise_sigma3_mm", false, "did you mean 'range_noise_sigma3_m'?"},
      {"tr_negative_sigma", t, cam, "angle_noise_sigma3_mrad", "angle_noise_sigma3_mrad = -1.0",
       "sensors.range_camera.angle_noise_sigma3_mrad", false,
       "expected a non-negative number ≤ 1000 [mrad], found -1.0"},
      {"tr_missing_sensor_key", t, cam, "range_bias_time_constant_s", "",
       "sensors.range_camera.range_bias_time_constant_s", true, "missing key"},
      {"tr_attitude_key_not_allowed", t, "[initial]", "# placed so that",
       "object_attitude_lvlh_rotvec_deg = [0.0, 0.0, 0.0]",
       "initial.object_attitude_lvlh_rotvec_deg", false,
       "expected no such key with system = \"translational_3dof\" (a translation-only system has "
       "no attitude), found an array of 3 elements"},
      {"tr_chaser_rate_not_allowed", t, "[errors.initial_dispersion]", "# The object's inertial",
       "chaser_rate_sigma3_mrad_per_s = 0.01",
       "errors.initial_dispersion.chaser_rate_sigma3_mrad_per_s", false,
       "no such key with system = \"translational_3dof\""},
      {"tr_gyro_table_not_allowed", t, "", "[sensors.range_camera]", "[sensors.gyro]",
       "sensors.gyro", false, "unknown key 'sensors.gyro' in [sensors]"},
      {"tr_unknown_truth_dynamics", t, "[truth]", "dynamics", "dynamics = \"two_body\"",
       "truth.dynamics", false, "did you mean \"two_body_j2\"?"},
  };
}

/// Values that parse but cannot be flown: every number outside its physical range, and the
/// derived quantities (mean motion, perigee, atmosphere, step and grid counts, memory) out of
/// theirs (docs/scenarios.md, "Physical ranges" and "Derived checks"). Each must be rejected
/// before any work by every command (tests/app/bad_input_cli_test.cpp).
inline std::vector<Mutation> range_cases() {
  const std::string a = "example_a.toml";
  const std::string t = "translational.toml";
  const std::string b = "example_b_short.toml";
  return {
      // iekf_iterations (an optional key): written on the filter line's place, then the filter.
      {"iekf_iterations_zero", a, "[scenario]", "filter", "iekf_iterations = 0\nfilter = \"iekf\"",
       "scenario.iekf_iterations", false, "a number in [1, 20]"},
      {"iekf_iterations_too_many", a, "[scenario]", "filter",
       "iekf_iterations = 21\nfilter = \"iekf\"", "scenario.iekf_iterations", false,
       "a number in [1, 20]"},
      {"iekf_iterations_not_integer", t, "[scenario]", "filter",
       "iekf_iterations = 2.5\nfilter = \"iekf\"", "scenario.iekf_iterations", false,
       "an integer number of iterations, 1 to 20"},
      {"noise_too_large", a, "[sensors.optical_camera]", "noise_sigma3_mrad",
       "noise_sigma3_mrad = 1e308", "sensors.optical_camera.noise_sigma3_mrad", false,
       "expected a non-negative number ≤ 1000 [mrad], found 1e+308"},
      {"dispersion_too_large", a, "[errors.initial_dispersion]", "relative_position_sigma3_m",
       "relative_position_sigma3_m = [1e308, 300.0, 30.0]",
       "errors.initial_dispersion.relative_position_sigma3_m", false, "element [0]"},
      {"object_rate_too_large", a, "[initial]", "object_rate_wrt_lvlh_deg_per_s",
       "object_rate_wrt_lvlh_deg_per_s = [1e308, 0.0, 0.0]",
       "initial.object_rate_wrt_lvlh_deg_per_s", false, "a number in [-10, 10] [deg/s]"},
      {"gyro_tau_too_small", a, "[sensors.gyro]", "parameter_time_constant_s",
       "parameter_time_constant_s = 1e-300", "sensors.gyro.parameter_time_constant_s", false,
       "a number in [1, 1e+09] or inf [s]"},
      {"altitude_too_large", a, "[orbit]", "altitude_km", "altitude_km = 1e308",
       "orbit.altitude_km", false, "a number in [100, 400000] [km]"},
      {"duration_too_large", a, "[timeline]", "duration_s", "duration_s = 1e308",
       "timeline.duration_s", false, "a number in [0.001, 864000] [s]"},
      {"integration_step_too_small", a, "[simulation]", "integration_step_s",
       "integration_step_s = 1e-300", "simulation.integration_step_s", false,
       "a number in [0.0001, 1000] [s]"},
      {"too_many_integration_steps", a, "[simulation]", "integration_step_s",
       "integration_step_s = 0.0001", "simulation.integration_step_s", false,
       "at most 1e+07 steps"},
      {"too_many_covariance_steps", a, "[simulation]", "covariance_step_s",
       "covariance_step_s = 0.001", "simulation.covariance_step_s", false,
       "at most 1e+06 LinCov steps"},
      {"too_many_output_points", a, "[timeline]", "output_interval_s", "output_interval_s = 0.01",
       "timeline.output_interval_s", false, "at most 100000 output points"},
      {"histories_too_large", a, "[timeline]", "output_interval_s", "output_interval_s = 0.05",
       "timeline.output_interval_s", false, "whose histories fit in 4 GiB"},
      {"mean_motion_too_fast", a, "[environment]", "mu_m3_per_s2", "mu_m3_per_s2 = 1e18",
       "orbit.altitude_km", false, "mean motion", "altitude_km"},
      {"perigee_below_100km", a, "[orbit]", "eccentricity", "eccentricity = 0.1",
       "orbit.eccentricity", false, "perigee"},
      {"atmosphere_overflow", a, "[environment.atmosphere]", "reference_altitude_km",
       "reference_altitude_km = 400000.0", "environment.atmosphere.reference_altitude_km", false,
       "density ≤ 2 kg/m³"},
      {"inertia_too_small", a, "[chaser]", "inertia_kg_m2",
       "inertia_kg_m2 = [[1e-4, 0.0, 0.0], [0.0, 1e-4, 0.0], [0.0, 0.0, 1e-4]]",
       "chaser.inertia_kg_m2", false, "the smallest is below 0.001"},
      {"inertia_element_too_large", a, "[chaser]", "inertia_kg_m2",
       "inertia_kg_m2 = [[1e308, 0.0, 0.0], [0.0, 1e308, 0.0], [0.0, 0.0, 1e308]]",
       "chaser.inertia_kg_m2", false, "a number in [-1e+09, 1e+09] [kg·m²]"},
      {"mass_too_large", a, "[chaser]", "mass_kg", "mass_kg = 1e308", "chaser.mass_kg", false,
       "a number in [1, 1e+06] [kg]"},
      {"tr_maneuver_at_start", t, "", "t_s = 600.0", "t_s = 0.0", "maneuvers[0].t_s", false,
       "a time after the start"},
      {"study_value_out_of_range", b, "[study]", "values", "values = [0.0, 1e308]", "study.values",
       false, "element [1]"},
      {"tr_noise_too_large", t, "[sensors.range_camera]", "range_noise_sigma3_m",
       "range_noise_sigma3_m = 1e308", "sensors.range_camera.range_noise_sigma3_m", false,
       "a non-negative number ≤ 100000 [m]"},
      {"tr_integration_step_too_small", t, "[simulation]", "integration_step_s",
       "integration_step_s = 1e-300", "simulation.integration_step_s", false,
       "a number in [0.0001, 1000] [s]"},
      {"tr_gate_too_small", t, "[sensors.range_camera]", "residual_gate_sigma",
       "residual_gate_sigma = 0.5", "sensors.range_camera.residual_gate_sigma", false,
       "a number in [1, 1e+06] or inf"},
  };
}

}  // namespace lincov_mc::testing
