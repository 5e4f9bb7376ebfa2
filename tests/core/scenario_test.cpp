// Scenario files: both shipped examples load with the values the paper and docs/defaults.md give,
// their geometry is what the docs derive, and every kind of bad input gives an InputError naming
// the file, line and key.

#include "lincov_mc/core/scenario.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "lincov_mc/core/cw.hpp"
#include "lincov_mc/core/frames.hpp"
#include "lincov_mc/core/input_error.hpp"
#include "lincov_mc/core/rotation.hpp"
#include "lincov_mc/core/units.hpp"
#include "lincov_mc/systems/rendezvous_sections.hpp"
#include "lincov_mc/systems/scenario_schemas.hpp"
#include "lincov_mc/systems/translational_sections.hpp"
#include "scenario_mutation.hpp"

namespace lincov_mc::core {
namespace {

using ::lincov_mc::testing::apply;
using ::lincov_mc::testing::error_cases;
using ::lincov_mc::testing::MutatedFile;
using ::lincov_mc::testing::Mutation;
using ::lincov_mc::testing::read_lines;
using ::lincov_mc::testing::scratch_dir;
using ::lincov_mc::testing::shipped;
using ::lincov_mc::testing::write_lines;
using systems::AttitudeControl;
using systems::Disturbances;
using systems::Feature;
using systems::Gyro;
using systems::InitialDispersion;
using systems::InitialKnowledge;
using systems::known_systems;
using systems::load_scenario;
using systems::OpticalCamera;
using systems::Proximity;
using systems::scenario_keys;
using systems::Thrusters;
using systems::TrackingMode;
using systems::TranslationalDisturbanceModel;
using systems::Wheels;

// The rendezvous_6dof sections of a shipped example.
const systems::RendezvousSection& R(const Scenario& s) { return systems::rendezvous_section(s); }

// Conversions are a multiplication or a division by an exact power of ten or by 3; a few ulps.
constexpr double kConversionTol = 1e-14;

Scenario LoadA() { return load_scenario(shipped("example_a.toml")); }
Scenario LoadB() { return load_scenario(shipped("example_b.toml")); }
Scenario LoadAPaper() { return load_scenario(shipped("example_a_paper.toml")); }

// Loads a file that must fail and returns the error.
InputError LoadError(const std::filesystem::path& path) {
  try {
    (void)load_scenario(path);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << path << " loaded without error";
  return InputError({}, "", "", "");
}

// Writes `text` lines into a scratch file.
std::filesystem::path Write(const std::string& name, const std::vector<std::string>& lines) {
  const std::filesystem::path path = scratch_dir() / (name + ".toml");
  write_lines(path, lines);
  return path;
}

// The lines of a shipped file with one TOML table (header to the next header) removed.
std::vector<std::string> WithoutTable(const std::string& file, const std::string& header) {
  std::vector<std::string> in = read_lines(shipped(file));
  std::vector<std::string> out;
  bool skipping = false;
  for (const std::string& line : in) {
    if (!line.empty() && line[0] == '[') skipping = line.rfind(header, 0) == 0;
    out.push_back(skipping ? std::string() : line);
  }
  return out;
}

// --- The shipped files ----------------------------------------------------------------------

TEST(ShippedScenarios, BothLoad) {
  const Scenario a = LoadA();
  const Scenario b = LoadB();
  EXPECT_EQ(a.info.name, "example_a");
  EXPECT_EQ(b.info.name, "example_b");
  EXPECT_EQ(a.info.system_name, "rendezvous_6dof");
  EXPECT_EQ(a.system_schema, &systems::rendezvous_schema());
  EXPECT_EQ(a.info.filter, FilterMode::kEkf);
  EXPECT_EQ(a.source_path, shipped("example_a.toml"));
  for (const Scenario* s : {&a, &b}) {
    EXPECT_NE(s->system_section.get<systems::RendezvousSection>(), nullptr);
    EXPECT_EQ(s->system_section.get<systems::TranslationalSection>(), nullptr);
    EXPECT_TRUE(s->environment.atmosphere.has_value());
  }
}

TEST(ShippedScenarios, Table1ValuesBecomeOneSigmaSi) {
  const Scenario s = LoadA();
  const Gyro& g = R(s).sensors.gyro;
  // 3 deg/h 3σ → 1 deg/h = π/180/3600 rad/s.
  EXPECT_NEAR(g.bias_sigma_rad_per_s, units::kPi / 180.0 / 3600.0, 1e-20);
  EXPECT_NEAR(g.scale_factor_sigma, 100e-6, kConversionTol * 1e-4);
  EXPECT_NEAR(g.misalignment_sigma_rad, 0.1e-3, kConversionTol * 1e-4);
  const double arw = 0.05e-3 / 3.0;  // rad/√s
  EXPECT_NEAR(g.random_walk_sigma_rad_per_sqrt_s, arw, 1e-20);
  EXPECT_NEAR(g.random_walk_psd_rad2_per_s, arw * arw, 1e-24);  // Eq. 75: S_η = σ²

  const InitialDispersion& d = R(s).errors.initial_dispersion;
  EXPECT_NEAR((d.relative_position_sigma_m - Eigen::Vector3d(100, 100, 10)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((d.relative_velocity_sigma_m_per_s - Eigen::Vector3d(0.01, 0.1, 0.1)).norm(), 0.0,
              1e-15);
  EXPECT_NEAR(d.object_attitude_sigma_rad, 0.1 / 3.0, 1e-16);
  EXPECT_NEAR(d.chaser_rate_sigma_rad_per_s, 0.01e-3 / 3.0, 1e-19);
  const InitialKnowledge& k = R(s).errors.initial_knowledge;
  EXPECT_EQ(k.relative_position_sigma_m, d.relative_position_sigma_m);  // Table 1: the same

  EXPECT_NEAR(R(s).sensors.star_camera.noise_sigma_rad, 1e-3 / 3.0, 1e-18);
  EXPECT_DOUBLE_EQ(R(s).sensors.star_camera.interval_s, 10.0);
  EXPECT_NEAR(R(s).sensors.optical_camera.misalignment_sigma_rad, 1e-3 / 3.0, 1e-18);
  EXPECT_DOUBLE_EQ(R(s).sensors.optical_camera.interval_s, 10.0);
  EXPECT_TRUE(std::isinf(R(s).sensors.optical_camera.parameter_time_constant_s));

  const Thrusters& t = R(s).actuators.thrusters;
  EXPECT_NEAR(t.bias_sigma_m_per_s, 1e-3 / 3.0, 1e-18);
  EXPECT_NEAR(t.scale_factor_sigma, 1000e-6 / 3.0, 1e-18);
  EXPECT_NEAR(t.noise_sigma_m_per_s, 0.1e-3 / 3.0, 1e-19);
  EXPECT_NEAR(t.direction_sigma_rad, 1e-3 / 3.0, 1e-18);
  const Wheels& w = R(s).actuators.wheels;
  EXPECT_NEAR(w.bias_sigma_n_m, 0.1e-3 / 3.0, 1e-19);
  EXPECT_NEAR(w.scale_factor_sigma, 100e-6 / 3.0, 1e-19);
  EXPECT_NEAR(w.noise_psd_n2_m2_s, std::pow(0.01e-3 / 3.0, 2), 1e-25);

  EXPECT_NEAR(R(s).object.aero.drag_coefficient_sigma, 0.05, 1e-15);  // 15 % 3σ
  EXPECT_NEAR(s.environment.atmosphere->density_sigma, 0.2, 1e-15);   // 60 % 3σ
  EXPECT_NEAR(s.environment.atmosphere->scale_height_m, 58515.0, 1e-9);
}

TEST(ShippedScenarios, OrbitIsDerivedFromAltitudeAndMu) {
  const Scenario s = LoadA();
  const double a = 6378137.0 + 400e3;
  EXPECT_DOUBLE_EQ(s.orbit.semi_major_axis_m, a);
  EXPECT_NEAR(s.orbit.mean_motion_rad_per_s, std::sqrt(3.986004418e14 / (a * a * a)), 1e-18);
  EXPECT_NEAR(s.orbit.period_s, 5553.6243, 1e-3);
  EXPECT_NEAR(s.orbit.inclination_rad, units::deg_to_rad(51.6), 1e-15);
}

// The chaser starts on the 1-km CW coelliptic and is exactly at x = −1300 m, z = −1000 m at the
// transfer burn (docs/defaults.md, "Example A geometry").
TEST(ShippedScenarios, InitialStateReachesTheBurnPointUnderCw) {
  for (const Scenario& s : {LoadA(), LoadB(), LoadAPaper()}) {
    const double n = s.orbit.mean_motion_rad_per_s;
    const Maneuver& burn = s.maneuvers.at(0);
    ASSERT_EQ(burn.name, "transfer");
    Eigen::Matrix<double, 6, 1> x0;
    x0 << R(s).initial.position_lvlh_m, R(s).initial.velocity_lvlh_m_per_s;
    const Eigen::Matrix<double, 6, 1> x = cw_stm(n, burn.t_s) * x0;
    // Written to 15 digits: sub-micrometre at the burn.
    EXPECT_NEAR(x(0), -1300.0, 1e-6) << s.info.name;
    EXPECT_NEAR(x(1), 0.0, 1e-12);
    EXPECT_NEAR(x(2), -1000.0, 1e-6);
    EXPECT_NEAR(x(3), 1.5 * n * 1000.0, 1e-9);  // the coelliptic drift rate
    EXPECT_NEAR(x(4), 0.0, 1e-12);
    EXPECT_NEAR(x(5), 0.0, 1e-9);
  }
}

TEST(ShippedScenarios, DisturbancePsdsFollowTheirDefinitions) {
  const Scenario s = LoadA();
  const Disturbances& d = R(s).errors.disturbances;
  EXPECT_EQ(d.translational_model, TranslationalDisturbanceModel::kCwDownrange);
  const double n = s.orbit.mean_motion_rad_per_s;
  const double sigma = 100.0 / 3.0;
  EXPECT_DOUBLE_EQ(d.relative_accel_psd_m2_per_s3, cw_downrange_accel_psd(sigma, n));
  EXPECT_NEAR(d.relative_accel_psd_m2_per_s3, 1.637e-9, 0.001e-9);  // docs/numerics.md: 1.6e-9
  EXPECT_DOUBLE_EQ(d.vehicle_accel_psd_m2_per_s3, 0.5 * d.relative_accel_psd_m2_per_s3);
  const double q = 3.0 * std::pow(0.05 / 3.0, 2) / std::pow(s.orbit.period_s, 3);
  EXPECT_NEAR(d.angular_accel_psd_rad2_per_s3, q, 1e-12 * q);
  const Eigen::Matrix3d expected = R(s).chaser.inertia_kg_m2 * R(s).chaser.inertia_kg_m2 * q;
  EXPECT_LT((d.chaser_torque_psd_n2_m2_s - expected).norm(), 1e-12 * expected.norm());

  // The other reading, through an override of the model is not possible (a string); the
  // double-integrator value is units.hpp's, about 11.9× the CW one.
  const double q_di = units::double_integrator_psd_from_sigma_per_rev(sigma, s.orbit.period_s);
  EXPECT_NEAR(d.relative_accel_psd_m2_per_s3 / q_di, 0.0841, 0.0005);
}

TEST(ShippedScenarios, AttitudeGainsComeFromFrequencyDampingAndInertia) {
  const Scenario s = LoadA();
  const AttitudeControl& c = R(s).control.attitude;
  const double wn = 0.5;
  EXPECT_LT((c.attitude_gain_n_m_per_rad - wn * wn * R(s).chaser.inertia_kg_m2).norm(), 1e-12);
  EXPECT_LT((c.rate_gain_n_m_s_per_rad + 2.0 * 0.707 * wn * R(s).chaser.inertia_kg_m2).norm(),
            1e-12);
  EXPECT_DOUBLE_EQ(R(LoadA()).control.attitude.pointing_range_m, 5.0);
  EXPECT_DOUBLE_EQ(R(LoadB()).control.attitude.pointing_range_m, 26.0);
}

// Mountings: the tracking camera's boresight (camera +z, Eq. 78) is the chaser's +x, along the
// camera's position (Eq. 118 reads it that way); the star camera looks along chaser −y.
TEST(ShippedScenarios, CameraMountings) {
  const Scenario s = LoadA();
  const OpticalCamera& cam = R(s).sensors.optical_camera;
  const Eigen::Matrix3d T_cam_body = rotvec_to_dcm(Eigen::Vector3d(cam.mounting_rotvec_rad));
  const Eigen::Matrix3d expected =
      (Eigen::Matrix3d() << 0, 1, 0, 0, 0, 1, 1, 0, 0).finished();  // rows: camera axes in body
  EXPECT_LT((T_cam_body - expected).norm(), 1e-14);
  EXPECT_LT((cam.position_body_m.normalized() - Eigen::Vector3d::UnitX()).norm(), 1e-15);
  const Eigen::Matrix3d T_star_body =
      rotvec_to_dcm(Eigen::Vector3d(R(s).sensors.star_camera.mounting_rotvec_rad));
  EXPECT_LT((T_star_body.transpose() * Eigen::Vector3d::UnitZ() + Eigen::Vector3d::UnitY()).norm(),
            1e-15);
}

TEST(ShippedScenarios, ExampleAManeuversAndPlanning) {
  const Scenario s = LoadA();
  ASSERT_EQ(s.maneuvers.size(), 3u);
  const Maneuver& transfer = s.maneuvers[0];
  const Maneuver& midcourse = s.maneuvers[1];
  const Maneuver& arrival = s.maneuvers[2];
  EXPECT_EQ(transfer.kind, ManeuverKind::kCwTarget);
  EXPECT_EQ(transfer.aim_lvlh_m, Eigen::Vector3d(-10.0, 0.0, 0.0));
  EXPECT_DOUBLE_EQ(transfer.arrival_t_s - transfer.t_s, 1200.0);  // 20 min
  EXPECT_EQ(midcourse.kind, ManeuverKind::kCwMidcourse);
  EXPECT_EQ(midcourse.targeting_index, 0u);
  EXPECT_DOUBLE_EQ(midcourse.arrival_t_s - midcourse.t_s, 300.0);  // T−5 min
  EXPECT_EQ(midcourse.aim_lvlh_m, transfer.aim_lvlh_m);
  EXPECT_EQ(arrival.kind, ManeuverKind::kNullVelocity);
  EXPECT_DOUBLE_EQ(arrival.t_s, 1800.0);

  ASSERT_TRUE(s.planning.has_value());
  EXPECT_EQ(s.planning->maneuver_index, 1u);
  EXPECT_EQ(s.planning->options_before_arrival_s, (std::vector<double>{120.0, 300.0, 600.0}));
  EXPECT_NEAR(s.planning->arrival_position_dispersion_sigma_m, 4.0 / 3.0, 1e-15);
  EXPECT_FALSE(R(s).proximity.has_value());
  EXPECT_FALSE(s.study.has_value());

  std::map<std::string, double> t;
  for (const KeyTime& k : s.timeline.key_times) t[k.name] = k.t_s;
  EXPECT_DOUBLE_EQ(t.at("transfer-"), 600.0);
  EXPECT_DOUBLE_EQ(t.at("midcourse+"), 1500.0);
  EXPECT_DOUBLE_EQ(t.at("arrival-"), 1800.0);
  EXPECT_DOUBLE_EQ(t.at("end"), 1900.0);
  EXPECT_EQ(s.timeline.key_times[1].side, EventSide::kBefore);
  EXPECT_EQ(s.timeline.key_times[2].side, EventSide::kAfter);
}

// example_a_paper.toml is example_a.toml with the readings docs/defaults.md gives ("Example A as
// the paper's results read it"): 3000 s more tracking before the transfer (every time moved, the
// start further back on the coelliptic: the burn point test above) and the translational
// disturbance at 35 m/rev. Every other line, comments aside, is the same.
TEST(ShippedScenarios, ExampleAPaperIsExampleAWithTheStudiedReadings) {
  const auto values = [](const char* file) {
    std::vector<std::string> out;
    for (std::string line : read_lines(shipped(file))) {
      const std::size_t hash = line.find('#');
      if (hash != std::string::npos) line.erase(hash);
      while (!line.empty() && line.back() == ' ') line.pop_back();
      if (!line.empty()) out.push_back(line);
    }
    return out;
  };
  const std::vector<std::string> a = values("example_a.toml");
  const std::vector<std::string> p = values("example_a_paper.toml");
  ASSERT_EQ(a.size(), p.size());
  std::set<std::string> differing;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] != p[i]) differing.insert(a[i].substr(0, a[i].find(" =")));
  }
  EXPECT_EQ(differing,
            (std::set<std::string>{"name", "description", "duration_s", "t_s", "position_lvlh_m",
                                   "arrival_t_s", "translational_downrange_sigma3_m_per_rev"}));

  const Scenario sa = LoadA();
  const Scenario sp = LoadAPaper();
  EXPECT_EQ(sp.info.name, "example_a_paper");
  EXPECT_DOUBLE_EQ(sp.timeline.duration_s, sa.timeline.duration_s + 3000.0);
  ASSERT_EQ(sp.maneuvers.size(), sa.maneuvers.size());
  for (std::size_t i = 0; i < sa.maneuvers.size(); ++i) {
    EXPECT_DOUBLE_EQ(sp.maneuvers[i].t_s, sa.maneuvers[i].t_s + 3000.0) << i;
    EXPECT_DOUBLE_EQ(sp.maneuvers[i].arrival_t_s, sa.maneuvers[i].arrival_t_s + 3000.0) << i;
  }
  ASSERT_EQ(sp.timeline.key_times.size(), sa.timeline.key_times.size());
  for (std::size_t i = 1; i < sa.timeline.key_times.size(); ++i) {
    EXPECT_DOUBLE_EQ(sp.timeline.key_times[i].t_s, sa.timeline.key_times[i].t_s + 3000.0) << i;
  }
  EXPECT_EQ(sp.maneuvers[0].t_s, 3600.0);  // 60 min of tracking before the transfer burn
  const Disturbances& d = R(sp).errors.disturbances;
  EXPECT_EQ(d.translational_model, TranslationalDisturbanceModel::kCwDownrange);
  EXPECT_DOUBLE_EQ(d.relative_accel_psd_m2_per_s3,
                   cw_downrange_accel_psd(35.0 / 3.0, sp.orbit.mean_motion_rad_per_s));
  EXPECT_NEAR(d.relative_accel_psd_m2_per_s3, 2.0e-10, 0.01e-10);  // docs/defaults.md
}

// Three features 20 cm apart (equilateral, so isosceles), normal at 55° to the line of sight
// along the approach axis (docs/defaults.md, "Example B features").
TEST(ShippedScenarios, ExampleBFeatureTriangle) {
  const Scenario s = LoadB();
  const OpticalCamera& cam = R(s).sensors.optical_camera;
  EXPECT_EQ(cam.tracking, TrackingMode::kFeatures);
  EXPECT_DOUBLE_EQ(cam.interval_s, 60.0);
  EXPECT_NEAR(cam.feature_knowledge_sigma_m, 0.001 / 3.0, 1e-18);
  ASSERT_EQ(cam.features.size(), 3u);
  const Eigen::Vector3d p0 = cam.features[0].position_object_m;
  const Eigen::Vector3d p1 = cam.features[1].position_object_m;
  const Eigen::Vector3d p2 = cam.features[2].position_object_m;
  // Coordinates written to 1 nm.
  EXPECT_NEAR((p1 - p0).norm(), 0.2, 2e-9);
  EXPECT_NEAR((p2 - p1).norm(), 0.2, 2e-9);
  EXPECT_NEAR((p0 - p2).norm(), 0.2, 2e-9);
  const Eigen::Vector3d normal = (p1 - p0).cross(p2 - p0).normalized();
  const Eigen::Vector3d los = Eigen::Vector3d::UnitX();  // chaser → object on the −x approach
  EXPECT_NEAR(units::rad_to_deg(std::acos(std::abs(normal.dot(los)))), 55.0, 1e-6);
  // Centred on the line of sight through the docking-port height of the camera (y = z = 0).
  const Eigen::Vector3d centroid = (p0 + p1 + p2) / 3.0;
  EXPECT_NEAR(centroid.y(), 0.0, 1e-9);
  EXPECT_NEAR(centroid.z(), 0.0, 1e-9);
}

// The transfer's aim point is where the proximity trajectory starts, and the camera (on the
// chaser's x axis) sees the feature centroid at the proximity range.
TEST(ShippedScenarios, ExampleBApproachGeometry) {
  const Scenario s = LoadB();
  ASSERT_TRUE(R(s).proximity.has_value());
  ASSERT_TRUE(R(s).control.translation.has_value());
  const Proximity& p = R(s).proximity.value();
  // Object and chaser nominally aligned with LVLH on the v-bar.
  const Eigen::Vector3d start =
      p.docking_port_object_m + p.start_range_m * p.approach_axis_object - p.attach_point_chaser_m;
  EXPECT_LT((start - s.maneuvers[0].aim_lvlh_m).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(p.start_t_s, s.maneuvers[0].arrival_t_s);
  EXPECT_NEAR(p.end_t_s, 3020.0, 1e-9);
  EXPECT_NEAR(p.end_t_s, s.timeline.duration_s, 1e-9);
  const Eigen::Vector3d camera_at_start = start + R(s).sensors.optical_camera.position_body_m;
  const Eigen::Vector3d feature_centroid(-1.5, 0.0, 0.0);
  EXPECT_NEAR((feature_centroid - camera_at_start).norm(), p.start_range_m, 1e-9);
  ASSERT_TRUE(s.study.has_value());
  EXPECT_EQ(s.study->key, "sensors.optical_camera.feature_knowledge_sigma3_m");
  EXPECT_EQ(s.study->values, (std::vector<double>{0.0, 0.001, 0.01}));
  EXPECT_EQ(s.study->file_value, 0.001);  // the file's own value: the nominal case
}

TEST(ShippedScenarios, OverrideReplacesANumberBeforeValidation) {
  const std::vector<ScenarioOverride> o = {
      {"sensors.optical_camera.feature_knowledge_sigma3_m", 0.01}};
  const Scenario s = load_scenario(shipped("example_b.toml"), o);
  EXPECT_NEAR(R(s).sensors.optical_camera.feature_knowledge_sigma_m, 0.01 / 3.0, 1e-18);
  const std::vector<ScenarioOverride> bad = {{"sensors.gyro.no_such_key", 1.0}};
  EXPECT_THROW((void)load_scenario(shipped("example_b.toml"), bad), InputError);
  const std::vector<ScenarioOverride> negative = {
      {"sensors.optical_camera.feature_knowledge_sigma3_m", -0.01}};
  try {
    (void)load_scenario(shipped("example_b.toml"), negative);
    FAIL() << "a negative override was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "sensors.optical_camera.feature_knowledge_sigma3_m");
    EXPECT_GT(e.line(), 0);  // the key's own line in the file
  }
}

TEST(ShippedScenarios, OverridePathsReachArrayEntriesByNameAndIndex) {
  const std::filesystem::path file = shipped("translational.toml");
  // By the entry's name, by its index, and an element of a numeric array; an integer in the
  // file (none here) would become a float.
  const std::vector<ScenarioOverride> by_name = {{"maneuvers.midcourse.t_s", 1400.0}};
  EXPECT_EQ(load_scenario(file, by_name).maneuvers.at(1).t_s, 1400.0);
  const std::vector<ScenarioOverride> by_index = {{"maneuvers[1].t_s", 1450.0}};
  EXPECT_EQ(load_scenario(file, by_index).maneuvers.at(1).t_s, 1450.0);
  const std::vector<ScenarioOverride> element = {{"maneuvers.transfer.aim_lvlh_m[0]", -12.0}};
  EXPECT_EQ(load_scenario(file, element).maneuvers.at(0).aim_lvlh_m.x(), -12.0);
  const std::vector<ScenarioOverride> key_time = {{"timeline.key_times.start.t_s", 5.0}};
  EXPECT_EQ(load_scenario(file, key_time).timeline.key_times.at(0).t_s, 5.0);
  // The overrides are recorded: loading the file with them gives the scenario again.
  EXPECT_EQ(load_scenario(file, key_time).overrides.size(), 1u);
  EXPECT_EQ(load_scenario(file, key_time).overrides.at(0).key, "timeline.key_times.start.t_s");
  // `remove`: a table, or an entry of an array of tables by name (with what names it).
  const Scenario a = LoadA();
  const std::vector<ScenarioOverride> no_planning = {{.key = "planning", .remove = true}};
  EXPECT_FALSE(load_scenario(shipped("example_a.toml"), no_planning).planning.has_value());
  std::vector<ScenarioOverride> no_midcourse = no_planning;
  no_midcourse.push_back({.key = "maneuvers.midcourse", .remove = true});
  for (const KeyTime& k : a.timeline.key_times) {
    if (k.event == "midcourse") {
      no_midcourse.push_back({.key = "timeline.key_times." + k.name, .remove = true});
    }
  }
  const Scenario without = load_scenario(shipped("example_a.toml"), no_midcourse);
  EXPECT_EQ(without.maneuvers.size(), a.maneuvers.size() - 1);
  EXPECT_EQ(without.maneuvers.at(1).name, "arrival");
  try {
    (void)load_scenario(
        shipped("example_a.toml"),
        std::vector<ScenarioOverride>{{.key = "timeline.duration_s", .remove = true}});
    ADD_FAILURE() << "removing a number loaded";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "timeline.duration_s");
    EXPECT_NE(e.message().find("expected a table or a named entry to remove, found"),
              std::string::npos)
        << e.message();
  }
  // Each wrong path is refused naming the key and where the path stopped.
  const std::vector<std::pair<std::string, std::string>> wrong = {
      {"maneuvers.no_such.t_s",
       "no entry named 'no_such' in 'maneuvers' (entries: transfer, "
       "midcourse, arrival)"},
      {"maneuvers[7].t_s", "no element [7]: 'maneuvers' has 3 element(s)"},
      {"maneuvers.midcourse.targeting", "expected a number in the file, found \"transfer\""},
      {"maneuvers.midcourse.nothing", "('maneuvers.midcourse' has no 'nothing')"},
      {"timeline.duration_s[0]", "not an array"},
      {"maneuvers[x].t_s", "expected a dotted key"},
      {"maneuvers..t_s", "expected a dotted key"},
  };
  for (const auto& [key, why] : wrong) {
    const std::vector<ScenarioOverride> o = {{key, 1.0}};
    try {
      (void)load_scenario(file, o);
      ADD_FAILURE() << key << " was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), key);
      EXPECT_NE(e.message().find("override of key '" + key + "'"), std::string::npos) << e.what();
      EXPECT_NE(e.message().find(why), std::string::npos) << e.what();
    }
  }
}

TEST(ShippedScenarios, DescribeNamesWhatAnAnalystChecks) {
  const std::string text = describe(LoadA());
  for (const char* part : {"example_a",
                           "rendezvous_6dof",
                           "ekf",
                           "altitude 400 km",
                           "period 5553.62 s",
                           "mean motion 1.131367e-03 rad/s",
                           "gyro",
                           "bias 3 deg/h",
                           "star camera, every 10 s",
                           "optical tracking camera, every 10 s",
                           "thrusters",
                           "momentum wheels",
                           "transfer",
                           "midcourse",
                           "arrival",
                           "aim [-10, 0, 0] m",
                           "T−5 min",
                           "[300, 300, 30]",
                           "100 m/rev",
                           "duration 1900 s",
                           "boresight (camera +z) [1, 0, 0]"}) {
    EXPECT_NE(text.find(part), std::string::npos) << "missing '" << part << "' in\n" << text;
  }
  const std::string b = describe(LoadB());
  for (const char* part : {"every 60 s: tracks 3 features", "Proximity approach", "Study",
                           "range_0.6m", "translation PD"}) {
    EXPECT_NE(b.find(part), std::string::npos) << "missing '" << part << "' in\n" << b;
  }
}

TEST(ShippedScenarios, TimeConstantsMayBeInf) {
  // inf (a random constant) is accepted for Markov time constants only.
  const Scenario s = LoadA();
  EXPECT_TRUE(std::isinf(R(s).actuators.thrusters.parameter_time_constant_s));
  EXPECT_TRUE(std::isinf(R(s).sensors.star_camera.parameter_time_constant_s));
  EXPECT_DOUBLE_EQ(R(s).sensors.gyro.parameter_time_constant_s, 3600.0);
}

// --- One test per error kind ----------------------------------------------------------------

class ScenarioErrorTest : public ::testing::TestWithParam<Mutation> {};

TEST_P(ScenarioErrorTest, NamesFileLineAndKey) {
  const Mutation& m = GetParam();
  const MutatedFile f = apply(m);
  const InputError e = LoadError(f.path);
  EXPECT_EQ(e.file(), f.path.string());
  EXPECT_EQ(e.line(), f.expected_line) << e.what();
  EXPECT_GE(e.column(), 1) << e.what();
  EXPECT_EQ(e.key(), m.key) << e.what();
  const std::string what = e.what();
  EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  const std::string prefix = f.path.string() + ":" + std::to_string(f.expected_line) + ":";
  EXPECT_EQ(what.rfind(prefix, 0), 0u) << what;
  if (!m.key.empty()) {
    EXPECT_NE(what.find("'" + m.key + "'"), std::string::npos) << what;
  }
  EXPECT_NE(what.find(m.message_part), std::string::npos) << what;
}

INSTANTIATE_TEST_SUITE_P(AllKinds, ScenarioErrorTest, ::testing::ValuesIn(error_cases()),
                         [](const ::testing::TestParamInfo<Mutation>& info) {
                           return info.param.name;
                         });
INSTANTIATE_TEST_SUITE_P(Ranges, ScenarioErrorTest,
                         ::testing::ValuesIn(::lincov_mc::testing::range_cases()),
                         [](const ::testing::TestParamInfo<Mutation>& info) {
                           return info.param.name;
                         });

TEST(ScenarioErrors, ExampleMessageFormat) {
  const Mutation m{"format",
                   "example_a.toml",
                   "[sensors.gyro]",
                   "bias_sigma3_deg_per_hr",
                   "bias_sigma3_deg_per_hr = -3.0",
                   "",
                   false,
                   ""};
  const MutatedFile f = apply(m);
  const InputError e = LoadError(f.path);
  EXPECT_EQ(std::string(e.what()),
            f.path.string() + ":" + std::to_string(f.expected_line) +
                ":1: key 'sensors.gyro.bias_sigma3_deg_per_hr': expected a non-negative number "
                "≤ 3600 [deg/h], found -3.0");
  EXPECT_EQ(e.expected(), "a non-negative number ≤ 3600 [deg/h]");
  EXPECT_EQ(e.found(), "-3.0");
}

TEST(ScenarioErrors, MissingTableNamesTheParentTable) {
  const std::vector<std::string> lines = WithoutTable("example_a.toml", "[sensors.star_camera]");
  const InputError e = LoadError(Write("missing_table", lines));
  EXPECT_EQ(e.key(), "sensors.star_camera");
  // [sensors] is implicit: it starts at its first sub-table, [sensors.gyro].
  std::size_t gyro = 0;
  while (lines[gyro].rfind("[sensors.gyro]", 0) != 0) ++gyro;
  EXPECT_EQ(e.line(), static_cast<int>(gyro) + 1) << e.what();
  EXPECT_NE(std::string(e.what()).find("missing table [sensors.star_camera]"), std::string::npos);
}

TEST(ScenarioErrors, MissingFile) {
  const InputError e = LoadError(scratch_dir() / "no_such_file.toml");
  EXPECT_EQ(e.line(), 0);
  EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos);
}

TEST(ScenarioErrors, SyntaxErrorReportsTheTomlLineAndColumn) {
  std::vector<std::string> lines = read_lines(shipped("example_a.toml"));
  lines.push_back("[orbit]");  // redefinition
  const InputError e = LoadError(Write("redefined_table", lines));
  EXPECT_EQ(e.line(), static_cast<int>(lines.size()));
  EXPECT_NE(std::string(e.what()).find("TOML syntax error"), std::string::npos) << e.what();
}

TEST(ScenarioErrors, KeyTimeWithBothTimeAndEvent) {
  const Mutation m{"both",
                   "example_a.toml",
                   "",
                   "name = \"start\"",
                   "name = \"start\"\nevent = \"transfer\"",
                   "",
                   false,
                   ""};
  const MutatedFile f = apply(m);
  const InputError e = LoadError(f.path);
  EXPECT_EQ(e.key(), "timeline.key_times[0].event");
  EXPECT_NE(std::string(e.what()).find("not both"), std::string::npos) << e.what();
}

TEST(ScenarioErrors, FeaturesNeedFeatureTracking) {
  const Mutation m{"features_with_center",
                   "example_b.toml",
                   "",
                   "tracking = \"features\"",
                   "tracking = \"center\"",
                   "",
                   false,
                   ""};
  const MutatedFile f = apply(m);
  const InputError e = LoadError(f.path);
  EXPECT_EQ(e.key(), "sensors.optical_camera.feature_knowledge_sigma3_m") << e.what();
  EXPECT_EQ(e.line(), f.expected_line + 1) << e.what();
}

TEST(ScenarioErrors, StudyValuesAreValidatedAsTheirKey) {
  const Mutation m{"study_negative",
                   "example_b.toml",
                   "[study]",
                   "values",
                   "values = [0.0, -0.001, 0.01]",
                   "",
                   false,
                   ""};
  const MutatedFile f = apply(m);
  const InputError e = LoadError(f.path);
  EXPECT_EQ(e.key(), "study.values[1]") << e.what();
  EXPECT_EQ(e.line(), f.expected_line) << e.what();
  EXPECT_NE(std::string(e.what()).find("non-negative"), std::string::npos) << e.what();
}

TEST(ScenarioErrors, StudyKeyMustBeANumberOfTheFile) {
  const Mutation m{"study_key",
                   "example_b.toml",
                   "[study]",
                   "key",
                   "key = \"sensors.optical_camera.feature_knowledge_sigma3\"",
                   "",
                   false,
                   ""};
  const MutatedFile f = apply(m);
  const InputError e = LoadError(f.path);
  EXPECT_EQ(e.key(), "study.key");
  EXPECT_EQ(e.line(), f.expected_line);
  EXPECT_NE(std::string(e.what()).find("did you mean"), std::string::npos) << e.what();
}

TEST(ScenarioErrors, ProximityNeedsTranslationControl) {
  const std::vector<std::string> lines = WithoutTable("example_b.toml", "[control.translation]");
  const InputError e = LoadError(Write("no_translation", lines));
  EXPECT_EQ(e.key(), "control.translation") << e.what();
}

TEST(ScenarioErrors, UnstableTranslationGains) {
  const Mutation m{"unstable",
                   "example_b.toml",
                   "[control.translation]",
                   "velocity_gain",
                   "velocity_gain = 2.5",
                   "control.translation.velocity_gain",
                   false,
                   ""};
  const MutatedFile f = apply(m);
  const InputError e = LoadError(f.path);
  EXPECT_EQ(e.key(), m.key);
  EXPECT_EQ(e.line(), f.expected_line);
}

TEST(ScenarioErrors, ApproachMustEndWithinTheDuration) {
  const Mutation m{"slow_approach",
                   "example_b.toml",
                   "[proximity]",
                   "approach_speed_m_per_s",
                   "approach_speed_m_per_s = 0.01",
                   "",
                   false,
                   ""};
  const InputError e = LoadError(apply(m).path);
  EXPECT_EQ(e.key(), "proximity.end_range_m") << e.what();
}

TEST(ScenarioErrors, UnitVectorChecked) {
  const Mutation m{"axis",
                   "example_b.toml",
                   "[proximity]",
                   "approach_axis_object",
                   "approach_axis_object = [-1.0, 0.1, 0.0]",
                   "",
                   false,
                   ""};
  const MutatedFile f = apply(m);
  const InputError e = LoadError(f.path);
  EXPECT_EQ(e.key(), "proximity.approach_axis_object");
  EXPECT_EQ(e.line(), f.expected_line);
}

TEST(ScenarioErrors, SingularCwTransferTime) {
  // n Δt = π in the crosstrack axis: Δt = P/2 ≈ 2776.8 s. Use a long scenario.
  std::vector<std::string> lines = read_lines(shipped("example_a.toml"));
  const double half_period = 0.5 * 5553.624271252229;
  for (std::string& line : lines) {
    if (line.rfind("duration_s", 0) == 0) line = "duration_s = 9000.0";
    if (line.rfind("t_s = 1900.0", 0) == 0) line = "t_s = 9000.0";
    if (line.rfind("arrival_t_s", 0) == 0) {
      std::ostringstream os;
      os.precision(17);
      os << "arrival_t_s = " << 600.0 + half_period;
      line = os.str();
    }
  }
  const InputError e = LoadError(Write("singular", lines));
  EXPECT_EQ(e.key(), "maneuvers[0].arrival_t_s") << e.what();
  EXPECT_NE(std::string(e.what()).find("singular"), std::string::npos) << e.what();
}

TEST(ScenarioErrors, UnknownKeyWithoutCloseMatchListsValidKeys) {
  const Mutation m{"far_key",
                   "example_a.toml",
                   "[simulation]",
                   "covariance_step_s",
                   "covariance_step_s = 1.0\nzzz = 1",
                   "simulation.zzz",
                   false,
                   ""};
  const InputError e = LoadError(apply(m).path);
  EXPECT_EQ(e.key(), "simulation.zzz");
  EXPECT_NE(std::string(e.what()).find("valid keys: integration_step_s, covariance_step_s"),
            std::string::npos)
      << e.what();
}

// --- The documentation covers the schema ----------------------------------------------------

// docs/scenarios.md has a heading `### [table]` (or `### [[array]]`) per table and a row
// "| `key` |" per key under it.
TEST(ScenarioDocs, EveryKeyIsDocumented) {
  std::ifstream in(::lincov_mc::testing::source_dir() / "docs" / "scenarios.md");
  ASSERT_TRUE(in) << "docs/scenarios.md is missing";
  std::map<std::string, std::set<std::string>> documented;
  std::string section;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("### [[", 0) == 0) {
      section = line.substr(6, line.find("]]") - 6) + "[]";
      documented[section];
    } else if (line.rfind("### [", 0) == 0) {
      section = line.substr(5, line.find(']') - 5);
      documented[section];
    } else if (line.rfind("| `", 0) == 0 && !section.empty()) {
      documented[section].insert(line.substr(3, line.find('`', 3) - 3));
    }
  }
  std::vector<std::string> all_keys;
  for (const std::string& system : known_systems()) {
    const std::vector<std::string> keys = scenario_keys(system);
    all_keys.insert(all_keys.end(), keys.begin(), keys.end());
  }
  for (const std::string& key : all_keys) {
    const std::size_t bracket = key.find("[].");
    std::string table;
    std::string leaf;
    if (bracket != std::string::npos) {
      table = key.substr(0, bracket) + "[]";
      leaf = key.substr(bracket + 3);
    } else if (documented.count(key) != 0) {
      continue;  // a table with its own heading
    } else if (std::any_of(documented.begin(), documented.end(),
                           [&](const auto& d) { return d.first.rfind(key + ".", 0) == 0; })) {
      continue;  // a group such as [sensors], documented by its sub-tables
    } else {
      const std::size_t dot = key.rfind('.');
      table = dot == std::string::npos ? std::string("(top level)") : key.substr(0, dot);
      leaf = dot == std::string::npos ? key : key.substr(dot + 1);
    }
    if (table == "(top level)" && leaf == "maneuvers") continue;  // the [[maneuvers]] heading
    const bool found = documented.count(table) != 0 && documented[table].count(leaf) != 0;
    EXPECT_TRUE(found) << "docs/scenarios.md does not document '" << key << "' (table '" << table
                       << "', row `" << leaf << "`)";
  }
}

TEST(ScenarioSchema, KnownSystemsAndKeys) {
  EXPECT_EQ(known_systems(), (std::vector<std::string>{"rendezvous_6dof", "translational_3dof"}));
  const std::vector<std::string> keys = scenario_keys("rendezvous_6dof");
  const auto has = [&](const std::string& k) {
    return std::find(keys.begin(), keys.end(), k) != keys.end();
  };
  EXPECT_TRUE(has("sensors.gyro.bias_sigma3_deg_per_hr"));
  EXPECT_TRUE(has("maneuvers[].arrival_t_s"));
  EXPECT_TRUE(has("timeline.key_times[].side"));
  EXPECT_TRUE(has("sensors.optical_camera.features[].position_object_m"));
  EXPECT_THROW((void)scenario_keys("no_such_system"), std::invalid_argument);
}

TEST(ScenarioSchema, TranslationalKeysHaveNoAttitudeAndTheRangeCamera) {
  const std::vector<std::string> keys = scenario_keys("translational_3dof");
  const auto has = [&](const std::string& k) {
    return std::find(keys.begin(), keys.end(), k) != keys.end();
  };
  EXPECT_TRUE(has("truth.dynamics"));
  EXPECT_TRUE(has("sensors.range_camera.residual_gate_sigma"));
  EXPECT_TRUE(has("errors.initial_dispersion.object_position_sigma3_m"));
  EXPECT_TRUE(has("actuators.thrusters.parameter_time_constant_s"));
  EXPECT_TRUE(has("maneuvers[].targeting"));
  for (const char* absent :
       {"initial.object_attitude_lvlh_rotvec_deg",
        "errors.initial_dispersion.chaser_rate_sigma3_mrad_per_s",
        "errors.initial_knowledge.object_position_sigma3_m",
        "errors.disturbances.rotational_sigma3_rad_per_rev", "orbit.eccentricity",
        "simulation.covariance_step_s", "environment.atmosphere", "sensors.gyro", "object",
        "chaser", "actuators.wheels", "control", "planning"}) {
    EXPECT_FALSE(has(absent)) << absent;
  }
}

// `filter = "iekf"` with `iekf_iterations`: read into ScenarioInfo, described; the iterations
// default to kDefaultIekfIterations when the key is left out (docs/defaults.md).
TEST(ScenarioFilter, IekfIsAcceptedWithItsIterationsAndTheirDefault) {
  std::vector<std::string> lines = read_lines(shipped("example_a.toml"));
  std::vector<std::string> without = lines;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].rfind("filter", 0) == 0) {
      lines[i] = "filter = \"iekf\"\niekf_iterations = 4";
      without[i] = "filter = \"iekf\"";
      break;
    }
  }
  const Scenario s = load_scenario(Write("iekf_4", lines));
  EXPECT_EQ(s.info.filter, FilterMode::kIekf);
  EXPECT_EQ(s.info.iekf_iterations, 4);
  EXPECT_EQ(to_string(s.info.filter), "iekf");
  EXPECT_NE(describe(s).find("iekf (iterated extended Kalman filter: 4 Gauss–Newton iterations"),
            std::string::npos)
      << describe(s);
  const Scenario d = load_scenario(Write("iekf_default", without));
  EXPECT_EQ(d.info.filter, FilterMode::kIekf);
  EXPECT_EQ(d.info.iekf_iterations, kDefaultIekfIterations);
  EXPECT_EQ(LoadA().info.iekf_iterations, kDefaultIekfIterations);  // read with every filter
}

// scenarios/translational.toml: the Example-A-like default of docs/models/translational.md, as
// 1σ SI values (the systems test checks it equals translational_example_a_options()).
TEST(TranslationalScenarioFile, LoadsWithItsValues) {
  const Scenario s = load_scenario(shipped("translational.toml"));
  EXPECT_EQ(s.info.system_name, "translational_3dof");
  const systems::TranslationalSection& t = systems::translational_section(s);
  EXPECT_EQ(s.info.filter, FilterMode::kEkf);
  EXPECT_EQ(t.truth.dynamics, systems::TruthDynamics::kTwoBodyJ2);
  EXPECT_EQ(s.simulation.integration_step_s, 1.0);
  EXPECT_EQ(s.simulation.covariance_step_s, 1.0);  // derived: the same driver step
  EXPECT_EQ(s.orbit.eccentricity, 0.0);
  EXPECT_NEAR(s.orbit.altitude_m, 400e3, 1e-9);
  EXPECT_NEAR(t.errors.initial_dispersion.relative_position_sigma_m(2), 10.0, 1e-12);
  EXPECT_NEAR(t.errors.initial_knowledge.relative_velocity_sigma_m_per_s(0), 0.01, 1e-16);
  EXPECT_EQ(t.errors.initial_knowledge.object_position_sigma_m, Eigen::Vector3d::Zero());
  EXPECT_EQ(t.errors.disturbances.rotational_sigma_rad_per_rev, 0.0);
  EXPECT_NEAR(t.errors.disturbances.relative_accel_psd_m2_per_s3, 1.6e-9, 1e-23);
  EXPECT_NEAR(t.errors.disturbances.vehicle_accel_psd_m2_per_s3, 8e-10, 1e-23);
  const systems::RangeCamera& c = t.range_camera;
  EXPECT_EQ(c.interval_s, 10.0);
  EXPECT_NEAR(c.range_noise_sigma_m, 1.0 / 3.0, kConversionTol);
  EXPECT_NEAR(c.angle_bias_sigma_rad, 1e-3 / 3.0, kConversionTol);
  EXPECT_TRUE(std::isinf(c.range_bias_time_constant_s));
  EXPECT_TRUE(std::isinf(c.angle_bias_time_constant_s));
  EXPECT_EQ(c.residual_gate_sigma, 5.0);
  EXPECT_EQ(s.system_section.get<systems::RendezvousSection>(), nullptr);
  EXPECT_FALSE(s.environment.atmosphere || s.planning);
  EXPECT_THROW((void)systems::rendezvous_section(s), std::invalid_argument);
  ASSERT_EQ(s.maneuvers.size(), 3u);
  EXPECT_EQ(s.maneuvers[2].kind, ManeuverKind::kNullVelocity);
  EXPECT_EQ(s.maneuvers[2].t_s, 1800.0);
  EXPECT_EQ(s.timeline.key_times.size(), 7u);

  const std::string text = describe(s);
  for (const char* part :
       {"translational_3dof", "Truth dynamics: two_body_j2", "range + focal-plane-angle camera",
        "residual gate 5σ", "thrusters", "cw_target", "null_velocity", "Key times:"}) {
    EXPECT_NE(text.find(part), std::string::npos) << "no '" << part << "' in\n" << text;
  }
  for (const char* part :
       {"atmosphere", "Vehicles:", "gyro", "star camera", "wheels", "object attitude"}) {
    EXPECT_EQ(text.find(part), std::string::npos) << "'" << part << "' in\n" << text;
  }
}

}  // namespace
}  // namespace lincov_mc::core
