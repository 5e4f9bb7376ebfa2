// The worked example of docs/adding_a_model.md, end to end: the point_mass_1dof scenario read by
// its own schema alone (values, description, bad input), every hand-written Jacobian against the
// ones derived from its functions, and Monte Carlo against LinCov (exact for this linear system).

#include "point_mass.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "check_jacobians.hpp"
#include "forwarding_system.hpp"
#include "lincov_mc/core/input_error.hpp"
#include "lincov_mc/lincov/lincov.hpp"
#include "lincov_mc/montecarlo/monte_carlo.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/validation/comparison.hpp"

namespace lincov_mc::examples {
namespace {

const std::filesystem::path kFile =
    std::filesystem::path(LINCOV_MC_SOURCE_DIR) / "examples" / "point_mass" / "point_mass.toml";

// The example's schema is the only one the loader is given: nothing is registered anywhere.
const core::SystemSchema* const kSchemas[] = {&point_mass_schema()};

core::Scenario load(const std::filesystem::path& file) {
  return core::load_scenario(file, kSchemas);
}

// A scratch folder of this test process's own.
std::filesystem::path scratch_dir() {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("lincov_mc_point_mass_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

// The file with `line_start`'s line replaced by `replacement`, in a scratch folder.
std::filesystem::path mutated(const std::string& name, const std::string& line_start,
                              const std::string& replacement) {
  std::ifstream in(kFile);
  const std::filesystem::path out = scratch_dir() / (name + ".toml");
  std::ofstream os(out);
  bool found = false;
  for (std::string line; std::getline(in, line);) {
    if (!found && line.rfind(line_start, 0) == 0) {
      line = replacement;
      found = true;
    }
    os << line << "\n";
  }
  EXPECT_TRUE(found) << line_start;
  return out;
}

core::InputError load_error(const std::filesystem::path& file) {
  try {
    (void)load(file);
  } catch (const core::InputError& e) {
    return e;
  }
  ADD_FAILURE() << file << " loaded without error";
  return core::InputError({}, "", "", "");
}

TEST(PointMassScenario, ItsOwnSchemaReadsItsSectionsAsOneSigmaSi) {
  const core::Scenario s = load(kFile);
  EXPECT_EQ(s.info.system_name, "point_mass_1dof");
  const PointMassOptions o = point_mass_options(s);
  EXPECT_EQ(o.p0_m, 50.0);
  EXPECT_NEAR(o.sigma_p0_m, 1.0, 1e-15);                 // 3 m 3σ
  EXPECT_NEAR(o.sensor_noise_sigma_m, 0.1, 1e-15);       // 0.3 m 3σ
  EXPECT_NEAR(o.burn_noise_sigma_m_per_s, 1e-3, 1e-18);  // 3 mm/s 3σ
  EXPECT_EQ(o.bias_time_constant_s, 600.0);
  ASSERT_EQ(o.key_times.size(), 1u);
  EXPECT_EQ(o.key_times[0].name, "mid_approach");
  // Each 3σ value is shown in its key's unit, from the schema.
  const std::string text = core::describe(s);
  for (const char* part : {"point_mass_1dof", "Range sensor, every 2 s (3σ): noise 0.3 m",
                           "execution noise 3 mm/s", "mid_approach"}) {
    EXPECT_NE(text.find(part), std::string::npos) << "no '" << part << "' in\n" << text;
  }
  // The registry's systems do not know it: it was added without editing them.
  EXPECT_THROW((void)systems::load_scenario(kFile), core::InputError);
}

TEST(PointMassScenario, BadInputNamesFileLineAndKey) {
  const core::InputError negative =
      load_error(mutated("negative_noise", "noise_sigma3_m", "noise_sigma3_m = -0.3"));
  EXPECT_EQ(negative.key(), "sensor.noise_sigma3_m");
  EXPECT_GT(negative.where().line, 0);
  EXPECT_NE(std::string(negative.what()).find("expected a non-negative number"), std::string::npos)
      << negative.what();
  const core::InputError unknown =
      load_error(mutated("unknown_key", "noise_sigma3_m", "noise_sigma_3m = 0.3"));
  EXPECT_NE(std::string(unknown.what()).find("did you mean 'noise_sigma3_m'"), std::string::npos)
      << unknown.what();
  const core::InputError late = load_error(mutated("late_burn", "t_s = 60.0", "t_s = 300.0"));
  EXPECT_EQ(late.key(), "burn.t_s");
  // CW-targeted [[maneuvers]] need an [orbit], which this system's files do not have.
  const core::InputError maneuver = load_error(
      mutated("cw_maneuver", "[burn]",
              "[[maneuvers]]\nname = \"x\"\nkind = \"cw_target\"\nt_s = 10.0\naim_lvlh_m = [0.0, "
              "0.0, 0.0]\narrival_t_s = 100.0\n\n[burn]"));
  EXPECT_EQ(maneuver.key(), "maneuvers[0].kind");
}

TEST(PointMassSystem, HandWrittenJacobiansMatchTheDerivedOnes) {
  const PointMassSystem sys(point_mass_options(load(kFile)));
  const std::vector<core::JacobianCheckResult> checks =
      app::check_system_jacobians(sys, "point_mass", 20);
  EXPECT_GE(checks.size(), 8u);
  for (const core::JacobianCheckResult& c : checks) EXPECT_TRUE(c.pass) << c.function;

  // Broken once: a measurement sensitivity that misses the bias fails the comparison.
  class MissingBias final : public test::ForwardingSystem {
   public:
    using ForwardingSystem::ForwardingSystem;
    core::MeasurementJacobians measurement_jacobians(const core::ClosedLoopState& ref, int sensor,
                                                     core::JacobianSource source) const override {
      core::MeasurementJacobians J = ForwardingSystem::measurement_jacobians(ref, sensor, source);
      if (source == core::JacobianSource::kHandWritten) J.H_x(0, 2) = 0.0;
      return J;
    }
  };
  const MissingBias broken(sys);
  bool any_fails = false;
  for (const core::JacobianCheckResult& c : app::check_system_jacobians(broken, "broken", 20)) {
    any_fails = any_fails || !c.pass;
  }
  EXPECT_TRUE(any_fails);
}

// LinCov is exact for this linear system: every σ of D_true, D_nav, P_true and Δv at every key
// time must fall inside the χ²(N − 1) interval of N = 2000 samples (seed 11), Bonferroni over
// the rows (validation::compare, α = 0.01 family-wise: a false alarm 1 % of seeds). The same
// samples against a LinCov told twice the sensor noise disagree.
TEST(PointMassSystem, MonteCarloAgreesWithLinCov) {
  const PointMassOptions options = point_mass_options(load(kFile));
  const PointMassSystem sys(options);
  const lincov::LinCovResults lc = lincov::run_lincov(sys);
  montecarlo::MonteCarloOptions mo;
  mo.seed = 11;
  mo.end_sample = 2000;
  mo.threads = 2;
  mo.kept_samples = 0;
  const montecarlo::MonteCarloRun mc = montecarlo::run_monte_carlo(sys, mo);
  const validation::ComparisonSetup setup =
      validation::make_setup(sys, static_cast<int>(mc.sample_count()), mo.seed, "point_mass");
  const validation::Comparison c = validation::compare(lc, mc.results, setup);
  EXPECT_EQ(c.verdict(), validation::Verdict::kAgree)
      << c.rows_outside_family << " of " << c.rows_compared << " rows outside";
  EXPECT_GT(c.rows_compared, 20);

  PointMassOptions wrong = options;
  wrong.sensor_noise_sigma_m *= 2.0;
  const validation::Comparison w =
      validation::compare(lincov::run_lincov(PointMassSystem(wrong)), mc.results, setup);
  EXPECT_EQ(w.verdict(), validation::Verdict::kDisagree);
}

}  // namespace
}  // namespace lincov_mc::examples
