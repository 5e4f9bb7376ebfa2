// The planning loop's parts (studies/planning.hpp) on the shipped Example A scenario and on
// synthetic LinCov figures: candidates, the candidate scenarios (the midcourse moved or removed),
// the figures of an option, the selection, and the plan.json contract. The whole loop on a real
// system runs in tests/app (plan_cli_test.cpp).

#include "lincov_mc/studies/planning.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "lincov_mc/core/input_error.hpp"
#include "lincov_mc/core/scenario.hpp"
#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/systems/rendezvous_sections.hpp"

namespace lincov_mc::studies {
namespace {

core::Scenario ExampleA() {
  return systems::load_scenario(std::filesystem::path(LINCOV_MC_SOURCE_DIR) / "scenarios" /
                                "example_a.toml");
}

const core::Maneuver* FindManeuver(const core::Scenario& s, const std::string& name) {
  const auto it = std::find_if(s.maneuvers.begin(), s.maneuvers.end(),
                               [&](const core::Maneuver& m) { return m.name == name; });
  return it == s.maneuvers.end() ? nullptr : &*it;
}

const core::KeyTime* FindKeyTime(const core::Scenario& s, const std::string& name) {
  const auto& k = s.timeline.key_times;
  const auto it = std::find_if(k.begin(), k.end(), [&](const auto& x) { return x.name == name; });
  return it == k.end() ? nullptr : &*it;
}

TEST(Planning, CandidatesAreNoneThenEachOptionInFileOrder) {
  const std::vector<PlanCandidate> c = plan_candidates(ExampleA());
  ASSERT_EQ(c.size(), 4u);
  EXPECT_EQ(c[0].name, "none");
  EXPECT_FALSE(c[0].midcourse_t_s.has_value());
  const char* names[] = {"T-2 min", "T-5 min", "T-10 min"};
  const double times_s[] = {1800.0 - 120.0, 1800.0 - 300.0, 1800.0 - 600.0};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(c[i + 1].name, names[i]);
    ASSERT_TRUE(c[i + 1].midcourse_t_s.has_value());
    EXPECT_DOUBLE_EQ(*c[i + 1].midcourse_t_s, times_s[i]);
  }
}

TEST(Planning, ACandidateMovesTheMidcourseAndItsKeyTimes) {
  const core::Scenario a = ExampleA();
  const core::Scenario s = candidate_scenario(a, {"T-10 min", 1200.0});
  EXPECT_FALSE(s.planning.has_value());
  ASSERT_EQ(s.maneuvers.size(), a.maneuvers.size());
  EXPECT_DOUBLE_EQ(FindManeuver(s, "midcourse")->t_s, 1200.0);
  EXPECT_DOUBLE_EQ(FindManeuver(s, "transfer")->t_s, 600.0);
  EXPECT_DOUBLE_EQ(FindManeuver(s, "arrival")->t_s, 1800.0);
  for (const char* k : {"midcourse-", "midcourse+"}) {
    ASSERT_NE(FindKeyTime(s, k), nullptr) << k;
    EXPECT_DOUBLE_EQ(FindKeyTime(s, k)->t_s, 1200.0) << k;
  }
  EXPECT_DOUBLE_EQ(FindKeyTime(s, "arrival-")->t_s, 1800.0);
}

// A candidate is the file loaded again with the scenario's own overrides and the candidate's:
// an input the scenario was loaded with stays.
TEST(Planning, ACandidateKeepsTheScenariosOwnOverrides) {
  const std::filesystem::path file =
      std::filesystem::path(LINCOV_MC_SOURCE_DIR) / "scenarios" / "example_a.toml";
  const std::vector<core::ScenarioOverride> noise = {
      {"sensors.star_camera.noise_sigma3_mrad", 2.0}};
  const core::Scenario a = systems::load_scenario(file, noise);
  for (const PlanCandidate& c : plan_candidates(a)) {
    const core::Scenario s = candidate_scenario(a, c);
    EXPECT_EQ(s.overrides.at(0).key, noise[0].key) << c.name;
    EXPECT_EQ(systems::rendezvous_section(s).sensors.star_camera.noise_sigma_rad,
              systems::rendezvous_section(a).sensors.star_camera.noise_sigma_rad)
        << c.name;
    EXPECT_NE(systems::rendezvous_section(s).sensors.star_camera.noise_sigma_rad,
              systems::rendezvous_section(ExampleA()).sensors.star_camera.noise_sigma_rad);
  }
}

// "none" removes the maneuver and its key times; every index that pointed past it is shifted, so
// each key time and targeting still names the maneuver it named.
TEST(Planning, TheNoneCandidateRemovesTheMidcourseAndKeepsIndicesRight) {
  const core::Scenario a = ExampleA();
  const core::Scenario s = candidate_scenario(a, {"none", std::nullopt});
  EXPECT_EQ(s.maneuvers.size(), a.maneuvers.size() - 1);
  EXPECT_EQ(FindManeuver(s, "midcourse"), nullptr);
  EXPECT_EQ(FindKeyTime(s, "midcourse-"), nullptr);
  EXPECT_EQ(FindKeyTime(s, "midcourse+"), nullptr);
  EXPECT_EQ(s.timeline.key_times.size(), a.timeline.key_times.size() - 2);
  for (const core::KeyTime& k : s.timeline.key_times) {
    if (k.side == core::EventSide::kNone) continue;
    ASSERT_LT(k.maneuver_index, s.maneuvers.size()) << k.name;
    EXPECT_EQ(s.maneuvers[k.maneuver_index].name, k.event) << k.name;
  }
  for (const core::Maneuver& m : s.maneuvers) {
    ASSERT_LT(m.targeting_index, s.maneuvers.size()) << m.name;
    EXPECT_EQ(s.maneuvers[m.targeting_index].name, m.targeting) << m.name;
  }
}

TEST(Planning, AScenarioWithoutPlanningIsBadInputNamingTheTable) {
  const std::filesystem::path file =
      std::filesystem::path(LINCOV_MC_SOURCE_DIR) / "scenarios" / "translational.toml";
  const core::Scenario s = systems::load_scenario(file);
  ASSERT_FALSE(s.planning.has_value());
  try {
    (void)plan_candidates(s);
    FAIL() << "expected an InputError";
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.key(), "planning");
    EXPECT_EQ(e.file(), file.string());
    EXPECT_NE(std::string(e.what()).find("missing table [planning]"), std::string::npos);
  }
}

TEST(Planning, MeetsRequirementOnEveryAxisIncludingTheBound) {
  EXPECT_TRUE(meets_requirement({4.0, 4.0, 4.0}, 4.0));
  EXPECT_TRUE(meets_requirement({0.1, 3.9, 0.0}, 4.0));
  for (int axis = 0; axis < 3; ++axis) {
    Eigen::Vector3d s(1.0, 1.0, 1.0);
    s(axis) = 4.0 + 1e-12;
    EXPECT_FALSE(meets_requirement(s, 4.0)) << "axis " << axis;
  }
}

PlanOptionResult Synthetic(const std::string& name, bool meets, double total_dv) {
  PlanOptionResult o;
  o.name = name;
  o.meets_requirement = meets;
  o.total_dv_sigma3_m_s = total_dv;
  return o;
}

// The selection against synthetic figures: the least total Δv among the options that meet the
// requirement — not the least Δv overall, not the best dispersion — the first on a tie, and none
// when none meets.
TEST(Planning, SelectsTheLeastTotalDvAmongTheOptionsThatMeet) {
  EXPECT_EQ(select_option({Synthetic("none", false, 0.01), Synthetic("T-2", true, 0.15),
                           Synthetic("T-5", true, 0.06), Synthetic("T-10", false, 0.03)}),
            std::optional<std::size_t>(2));
  EXPECT_EQ(select_option({Synthetic("a", true, 0.2), Synthetic("b", true, 0.1)}),
            std::optional<std::size_t>(1));
  EXPECT_EQ(select_option({Synthetic("a", true, 0.1), Synthetic("b", true, 0.1)}),
            std::optional<std::size_t>(0));
  EXPECT_EQ(select_option({Synthetic("a", false, 0.1), Synthetic("b", false, 0.2)}), std::nullopt);
  EXPECT_EQ(select_option({}), std::nullopt);
}

/// LinCov results made by hand: report layout rel.r, rel.v; key times "transfer-" (600 s),
/// "arrival-" and "arrival+" (1800 s); maneuvers transfer and arrival (deterministic: nominal
/// far above the dispersion along it) and a midcourse (optional; statistical).
lincov::LinCovResults SyntheticLinCov(
    const Eigen::Matrix3d& arrival_cov, bool with_midcourse,
    const Eigen::Vector3d& midcourse_dv = Eigen::Vector3d::Zero()) {
  lincov::LinCovResults r;
  r.report_layout.add_vector("rel.r", 3).add_vector("rel.v", 3);
  const auto key = [&](const std::string& name, double t_s, const Eigen::Matrix3d& cov_r) {
    core::KeyTimeResult k;
    k.name = name;
    k.t_s = t_s;
    k.stats.report_D_true = Eigen::MatrixXd::Identity(6, 6) * 1e-4;
    k.stats.report_D_true.topLeftCorner(3, 3) = cov_r;
    r.key_times.push_back(k);
  };
  key("transfer-", 600.0, Eigen::Matrix3d::Identity() * 100.0);
  key("arrival-", 1800.0, arrival_cov);
  key("arrival+", 1800.0, Eigen::Matrix3d::Identity() * 1e6);
  const auto burn = [&](const std::string& name, double t_s, const Eigen::Vector3d& dv_ref,
                        const Eigen::Vector3d& sigma) {
    core::ManeuverResultStats m;
    m.name = name;
    m.t_s = t_s;
    m.dv_applied_reference = dv_ref;
    m.dv_applied_cov = sigma.cwiseAbs2().asDiagonal();
    r.maneuvers.push_back(m);
  };
  burn("transfer", 600.0, {0.6, 0.0, 0.0}, {0.01, 0.02, 0.02});
  if (with_midcourse) burn("midcourse", 1500.0, midcourse_dv, {0.01, 0.01, 0.02});
  burn("arrival", 1800.0, {0.0, 0.0, -0.9}, {0.03, 0.04, 0.001});
  return r;
}

/// A covariance with known principal axes: R diag(λ) Rᵀ.
Eigen::Matrix3d Rotated(const Eigen::Vector3d& lambda, Eigen::Matrix3d& R) {
  R = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1.0, 2.0, 0.5).normalized()).toRotationMatrix();
  return R * lambda.asDiagonal() * R.transpose();
}

TEST(Planning, OptionFiguresFromLinCovResults) {
  Eigen::Matrix3d R;
  const Eigen::Vector3d lambda(1.0, 9.0, 0.25);  // [m²]
  const Eigen::Matrix3d cov = Rotated(lambda, R);
  const lincov::LinCovResults r = SyntheticLinCov(cov, true, {0.005, 0.0, 0.0});
  const PlanOptionResult o =
      option_figures({"T-5 min", 1500.0}, r, "midcourse", 1800.0, "rel.r", 4.0, "file.toml");
  EXPECT_EQ(o.name, "T-5 min");
  ASSERT_TRUE(o.midcourse_t_s.has_value());
  EXPECT_DOUBLE_EQ(*o.midcourse_t_s, 1500.0);
  // The arrival is the first key time at 1800 s ("arrival-", not "arrival+").
  EXPECT_TRUE(o.arrival_cov_m2.isApprox(cov, 1e-14));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(o.arrival_sigma3_m(i), 3.0 * std::sqrt(cov(i, i)), 1e-12);
  // The ellipsoid: semi-axes 3√λ largest first, unit directions with cov·a = λ a.
  const double semi[] = {9.0, 3.0, 1.5};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(o.ellipse_semi_axes_sigma3_m(i), semi[i], 1e-12) << i;
    const Eigen::Vector3d a = o.ellipse_axes_lvlh.col(i);
    EXPECT_NEAR(a.norm(), 1.0, 1e-12);
    EXPECT_TRUE((cov * a).isApprox(a * (semi[i] / 3.0) * (semi[i] / 3.0), 1e-12)) << i;
  }
  // Δv. The transfer (0.6 m/s along x, σ_x 1 cm/s) and the arrival burn (0.9 m/s along −z,
  // σ_z 1 mm/s) are deterministic: their cost is the first-order 3σ of |Δv|, the dispersion
  // along the burn only. The midcourse (5 mm/s nominal against σ_x 1 cm/s) is statistical: its
  // cost is the RSS 3σ, 3·√trace. The total is their sum.
  const double transfer_rss = 3.0 * std::sqrt(0.01 * 0.01 + 0.02 * 0.02 + 0.02 * 0.02);
  const double midcourse = 3.0 * std::sqrt(0.01 * 0.01 + 0.01 * 0.01 + 0.02 * 0.02);
  ASSERT_EQ(o.maneuvers.size(), 3u);
  EXPECT_EQ(o.maneuvers[1].name, "midcourse");
  EXPECT_TRUE(o.maneuvers[0].deterministic);
  EXPECT_FALSE(o.maneuvers[1].deterministic);
  EXPECT_TRUE(o.maneuvers[2].deterministic);
  EXPECT_NEAR(o.maneuvers[0].dv_rss_sigma3_m_s, transfer_rss, 1e-15);
  EXPECT_NEAR(*o.maneuvers[0].dv_magnitude_sigma3_m_s, 3.0 * 0.01, 1e-15);
  EXPECT_NEAR(o.maneuvers[0].dv_sigma3_m_s, 3.0 * 0.01, 1e-15);
  EXPECT_NEAR(*o.maneuvers[1].dv_magnitude_sigma3_m_s, 3.0 * 0.01, 1e-15);
  EXPECT_NEAR(o.maneuvers[1].dv_sigma3_m_s, midcourse, 1e-15);
  EXPECT_NEAR(o.maneuvers[2].dv_sigma3_m_s, 3.0 * 0.001, 1e-15);
  EXPECT_DOUBLE_EQ(o.maneuvers[2].dv_reference_m_s, 0.9);
  EXPECT_NEAR(o.midcourse_dv_sigma3_m_s, midcourse, 1e-15);
  EXPECT_NEAR(o.total_dv_sigma3_m_s, 3.0 * 0.01 + midcourse + 3.0 * 0.001, 1e-15);
  // A zero nominal Δv has no direction: no magnitude σ, statistical.
  const PlanOptionResult zero = option_figures({"T-5 min", 1500.0}, SyntheticLinCov(cov, true),
                                               "midcourse", 1800.0, "rel.r", 4.0, "f");
  EXPECT_FALSE(zero.maneuvers[1].dv_magnitude_sigma3_m_s.has_value());
  EXPECT_NEAR(zero.maneuvers[1].dv_sigma3_m_s, midcourse, 1e-15);
  EXPECT_EQ(o.meets_requirement, meets_requirement(o.arrival_sigma3_m, 4.0));
  EXPECT_TRUE(option_figures({"x", 1500.0}, SyntheticLinCov(Eigen::Matrix3d::Identity(), true),
                             "midcourse", 1800.0, "rel.r", 3.0, "f")
                  .meets_requirement);
  EXPECT_FALSE(option_figures({"x", 1500.0}, SyntheticLinCov(Eigen::Matrix3d::Identity(), true),
                              "midcourse", 1800.0, "rel.r", 2.9, "f")
                   .meets_requirement);
}

TEST(Planning, OptionFiguresWithoutTheMidcourse) {
  const lincov::LinCovResults r = SyntheticLinCov(Eigen::Matrix3d::Identity(), false);
  const PlanOptionResult o =
      option_figures({"none", std::nullopt}, r, "midcourse", 1800.0, "rel.r", 4.0, "f");
  EXPECT_FALSE(o.midcourse_t_s.has_value());
  EXPECT_EQ(o.midcourse_dv_sigma3_m_s, 0.0);
  EXPECT_EQ(o.maneuvers.size(), 2u);
  // A candidate and results that disagree on the midcourse are a program error.
  EXPECT_THROW(option_figures({"T-5 min", 1500.0}, r, "midcourse", 1800.0, "rel.r", 4.0, "f"),
               std::logic_error);
  // No key time at the arrival: bad input naming the planning maneuver.
  try {
    (void)option_figures({"none", std::nullopt}, r, "midcourse", 1700.0, "rel.r", 4.0, "f.toml");
    FAIL() << "expected an InputError";
  } catch (const core::InputError& e) {
    EXPECT_EQ(e.key(), "planning.maneuver");
    EXPECT_EQ(e.file(), "f.toml");
  }
  EXPECT_THROW(option_figures({"none", std::nullopt}, r, "midcourse", 1800.0, "rel.q", 4.0, "f"),
               std::out_of_range);
}

// plan.json's contract: the fields the issue names with their types, null for "no midcourse" and
// for "no option selected", and the definitions of the Δv figures.
TEST(Planning, PlanJsonContract) {
  PlanResult plan;
  plan.scenario = "synthetic";
  plan.maneuver = "midcourse";
  plan.arrival_key_time = "arrival-";
  plan.arrival_t_s = 1800.0;
  plan.position_block = "rel.r";
  plan.requirement_sigma3_m = 4.0;
  plan.options.push_back(option_figures({"none", std::nullopt},
                                        SyntheticLinCov(Eigen::Matrix3d::Identity() * 4.0, false),
                                        "midcourse", 1800.0, "rel.r", 4.0, "f"));
  plan.options.push_back(option_figures({"T-5 min", 1500.0},
                                        SyntheticLinCov(Eigen::Matrix3d::Identity(), true),
                                        "midcourse", 1800.0, "rel.r", 4.0, "f"));
  ASSERT_FALSE(plan.options[0].meets_requirement);  // 3σ = 6 m
  ASSERT_TRUE(plan.options[1].meets_requirement);   // 3σ = 3 m
  plan.selected = select_option(plan.options);

  const nlohmann::ordered_json j = plan_json(plan);
  EXPECT_EQ(j.at("format"), "lincov-mc/plan");
  EXPECT_EQ(j.at("format_version"), kPlanJsonVersion);
  ASSERT_TRUE(j.at("options").is_array());
  ASSERT_EQ(j.at("options").size(), 2u);
  for (const auto& o : j.at("options")) {
    EXPECT_TRUE(o.at("name").is_string());
    EXPECT_TRUE(o.at("midcourse_t_s").is_null() || o.at("midcourse_t_s").is_number());
    for (const char* axis : {"downrange", "crosstrack", "altitude"}) {
      EXPECT_TRUE(o.at("arrival_sigma3_m").at(axis).is_number()) << axis;
    }
    EXPECT_TRUE(o.at("midcourse_dv_sigma3_m_s").is_number());
    EXPECT_TRUE(o.at("total_dv_sigma3_m_s").is_number());
    EXPECT_TRUE(o.at("meets_requirement").is_boolean());
    EXPECT_EQ(o.at("arrival_ellipse_sigma3_m").at("semi_axes_m").size(), 3u);
    EXPECT_EQ(o.at("arrival_ellipse_sigma3_m").at("axes_lvlh").size(), 3u);
    EXPECT_TRUE(o.at("maneuvers").is_array());
  }
  EXPECT_TRUE(j["options"][0]["midcourse_t_s"].is_null());
  EXPECT_EQ(j["options"][1]["midcourse_t_s"], 1500.0);
  EXPECT_NEAR(j["options"][0]["arrival_sigma3_m"]["altitude"].get<double>(), 6.0, 1e-12);
  EXPECT_EQ(j["options"][1]["midcourse_dv_sigma3_m_s"].get<double>(),
            plan.options[1].midcourse_dv_sigma3_m_s);
  EXPECT_EQ(j.at("selected"), "T-5 min");
  EXPECT_TRUE(j.at("definitions").at("total_dv_sigma3_m_s").is_string());
  EXPECT_EQ(j.at("requirement").at("arrival_position_sigma3_m"), 4.0);
  // Full runs: branched_at_s null; a branch: its time, and the reason as text either way.
  EXPECT_TRUE(j.at("branched_at_s").is_null());
  EXPECT_TRUE(j.at("branching").is_string());
  plan.branched_at_s = 1200.0;
  EXPECT_EQ(plan_json(plan).at("branched_at_s"), 1200.0);
  // The horizon: null when the runs went to the scenario's end, else where they ended.
  EXPECT_TRUE(j.at("horizon_s").is_null());
  plan.horizon_s = 1800.0;
  EXPECT_EQ(plan_json(plan).at("horizon_s"), 1800.0);

  plan.options[1].meets_requirement = false;
  plan.selected = select_option(plan.options);
  EXPECT_TRUE(plan_json(plan).at("selected").is_null());
  // The table says so too.
  EXPECT_NE(plan_table(plan).find("selected: none"), std::string::npos);
}

}  // namespace
}  // namespace lincov_mc::studies
