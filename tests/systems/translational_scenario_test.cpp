// scenarios/translational.toml builds exactly systems::translational_example_a_options(), and the
// factory honours the file's filter and the --filter override.

#include "lincov_mc/systems/translational_scenario.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>

#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/systems/registry.hpp"

namespace lincov_mc::systems {
namespace {

std::filesystem::path Shipped(const std::string& name) {
  return std::filesystem::path(LINCOV_MC_SOURCE_DIR) / "scenarios" / name;
}

// Doubles compare to 4 ulps (EXPECT_DOUBLE_EQ): the file holds 3σ in file units, the options 1σ
// in SI, and e.g. (1/3)·1e-3 and 1e-3/3 may differ in the last bit. The disturbance PSD is
// derived through the CW process noise (cw_downrange_accel_psd) from a σ/rev written to 17
// digits, so it is compared to 1e-14 relative.
void ExpectVecEq(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const char* what) {
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(a(i), b(i)) << what << "[" << i << "]";
}

void ExpectFileReproduces(const char* file, const TranslationalOptions& want) {
  SCOPED_TRACE(file);
  const core::Scenario s = systems::load_scenario(Shipped(file));
  ASSERT_EQ(s.info.system_name, "translational_3dof");
  const TranslationalOptions got = translational_options_from_scenario(s);

  EXPECT_EQ(got.dynamics, want.dynamics);
  EXPECT_EQ(got.filter, want.filter);
  EXPECT_DOUBLE_EQ(got.mu_m3_per_s2, want.mu_m3_per_s2);
  EXPECT_DOUBLE_EQ(got.earth_radius_m, want.earth_radius_m);
  EXPECT_DOUBLE_EQ(got.j2, want.j2);
  EXPECT_DOUBLE_EQ(got.altitude_m, want.altitude_m);
  EXPECT_DOUBLE_EQ(got.inclination_rad, want.inclination_rad);
  EXPECT_DOUBLE_EQ(got.raan_rad, want.raan_rad);
  EXPECT_DOUBLE_EQ(got.arg_latitude_rad, want.arg_latitude_rad);
  ExpectVecEq(got.r0_lvlh_m, want.r0_lvlh_m, "r0_lvlh_m");
  ExpectVecEq(got.v0_lvlh_m_per_s, want.v0_lvlh_m_per_s, "v0_lvlh_m_per_s");
  EXPECT_DOUBLE_EQ(got.duration_s, want.duration_s);
  EXPECT_DOUBLE_EQ(got.max_step_s, want.max_step_s);
  EXPECT_DOUBLE_EQ(got.measurement_interval_s, want.measurement_interval_s);
  EXPECT_DOUBLE_EQ(got.output_interval_s, want.output_interval_s);
  ASSERT_EQ(got.maneuvers.size(), want.maneuvers.size());
  for (std::size_t i = 0; i < want.maneuvers.size(); ++i) {
    const TranslationalManeuverOptions& g = got.maneuvers[i];
    const TranslationalManeuverOptions& w = want.maneuvers[i];
    EXPECT_EQ(g.name, w.name);
    EXPECT_DOUBLE_EQ(g.t_s, w.t_s) << w.name;
    EXPECT_EQ(g.guidance.kind, w.guidance.kind) << w.name;
    ExpectVecEq(g.guidance.aim_lvlh_m, w.guidance.aim_lvlh_m, "aim_lvlh_m");
    EXPECT_DOUBLE_EQ(g.guidance.t_arrival_s, w.guidance.t_arrival_s) << w.name;
  }
  ExpectVecEq(got.sigma_rel_r_m, want.sigma_rel_r_m, "sigma_rel_r_m");
  ExpectVecEq(got.sigma_rel_v_m_per_s, want.sigma_rel_v_m_per_s, "sigma_rel_v_m_per_s");
  ExpectVecEq(got.sigma_object_r_m, want.sigma_object_r_m, "sigma_object_r_m");
  ExpectVecEq(got.sigma_object_v_m_per_s, want.sigma_object_v_m_per_s, "sigma_object_v_m_per_s");
  ExpectVecEq(got.sigma_knowledge_r_m, want.sigma_knowledge_r_m, "sigma_knowledge_r_m");
  ExpectVecEq(got.sigma_knowledge_v_m_per_s, want.sigma_knowledge_v_m_per_s,
              "sigma_knowledge_v_m_per_s");
  EXPECT_NEAR(got.accel_psd_per_vehicle, want.accel_psd_per_vehicle,
              1e-14 * want.accel_psd_per_vehicle);
  EXPECT_NEAR(got.filter_accel_psd_rel, want.filter_accel_psd_rel,
              1e-14 * want.filter_accel_psd_rel);
  EXPECT_DOUBLE_EQ(got.sigma_dv_scale, want.sigma_dv_scale);
  EXPECT_DOUBLE_EQ(got.sigma_dv_misalign_rad, want.sigma_dv_misalign_rad);
  EXPECT_DOUBLE_EQ(got.sigma_dv_bias_m_per_s, want.sigma_dv_bias_m_per_s);
  EXPECT_DOUBLE_EQ(got.sigma_dv_noise_m_per_s, want.sigma_dv_noise_m_per_s);
  EXPECT_EQ(got.tau_dv_s, want.tau_dv_s);  // +inf
  EXPECT_DOUBLE_EQ(got.sigma_range_noise_m, want.sigma_range_noise_m);
  EXPECT_DOUBLE_EQ(got.sigma_range_bias_m, want.sigma_range_bias_m);
  EXPECT_EQ(got.tau_range_bias_s, want.tau_range_bias_s);
  EXPECT_DOUBLE_EQ(got.sigma_angle_noise, want.sigma_angle_noise);
  EXPECT_DOUBLE_EQ(got.sigma_angle_bias, want.sigma_angle_bias);
  EXPECT_EQ(got.tau_angle_bias_s, want.tau_angle_bias_s);
  EXPECT_DOUBLE_EQ(got.residual_gate_sigma, want.residual_gate_sigma);
}

TEST(TranslationalScenario, FileReproducesExampleAOptions) {
  ExpectFileReproduces("translational.toml", translational_example_a_options());
}

// translational_coast.toml: the same plus 100 s on station after the arrival.
TEST(TranslationalScenario, CoastFileIsExampleAOptionsPlusTheCoast) {
  TranslationalOptions want = translational_example_a_options();
  want.duration_s = 1900.0;
  ExpectFileReproduces("translational_coast.toml", want);
}

TEST(TranslationalScenario, FactoryBuildsTheSystemWithFilterOverride) {
  const core::Scenario s = systems::load_scenario(Shipped("translational.toml"));
  const std::unique_ptr<core::ClosedLoopSystem> from_file = make_translational_system(s, {});
  ASSERT_NE(from_file, nullptr);
  EXPECT_EQ(from_file->name(), "translational_3dof");
  const auto* sys = dynamic_cast<const TranslationalSystem*>(from_file.get());
  ASSERT_NE(sys, nullptr);
  EXPECT_EQ(sys->options().filter, core::FilterMode::kEkf);
  EXPECT_EQ(sys->timeline().max_step_s, 1.0);

  const std::unique_ptr<core::ClosedLoopSystem> overridden =
      make_translational_system(s, core::FilterMode::kReference);
  const auto* ref = dynamic_cast<const TranslationalSystem*>(overridden.get());
  ASSERT_NE(ref, nullptr);
  EXPECT_EQ(ref->options().filter, core::FilterMode::kReference);
}

TEST(TranslationalScenario, RejectsOtherSystems) {
  const core::Scenario s = systems::load_scenario(Shipped("example_a.toml"));
  EXPECT_THROW((void)translational_options_from_scenario(s), std::invalid_argument);
  EXPECT_THROW((void)make_translational_system(s, {}), std::invalid_argument);
}

}  // namespace
}  // namespace lincov_mc::systems
