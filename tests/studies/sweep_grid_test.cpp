// The grid of a sweep: `--set` and `--output` parsing, good and bad.

#include "lincov_mc/studies/sweep_grid.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "lincov_mc/core/input_error.hpp"
#include "lincov_mc/studies/sweep.hpp"

namespace lincov_mc::studies {
namespace {

TEST(SweepGrid, AListKeepsItsValuesInOrder) {
  const SweepAxis a = parse_sweep_axis("sensors.gyro.bias_sigma3_deg_per_hr=3,1,0.5e1");
  EXPECT_EQ(a.key, "sensors.gyro.bias_sigma3_deg_per_hr");
  EXPECT_EQ(a.values, (std::vector<double>{3.0, 1.0, 5.0}));
  EXPECT_EQ(a.spacing, Spacing::kList);
  EXPECT_EQ(parse_sweep_axis("maneuvers[1].t_s=1500").values, (std::vector<double>{1500.0}));
}

TEST(SweepGrid, ALinearRangeEndsExactlyAtItsBounds) {
  const SweepAxis a = parse_sweep_axis("maneuvers.midcourse.t_s=1200:1700:6");
  EXPECT_EQ(a.spacing, Spacing::kLinear);
  EXPECT_EQ(a.values, (std::vector<double>{1200, 1300, 1400, 1500, 1600, 1700}));
  EXPECT_EQ(parse_sweep_axis("k=0:1:3:lin").values, (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_EQ(parse_sweep_axis("k=1:0:2").values, (std::vector<double>{1.0, 0.0}));  // descending
}

TEST(SweepGrid, ALogRangeIsEvenInLog10) {
  const SweepAxis a = parse_sweep_axis("k=0.01:100:5:log");
  EXPECT_EQ(a.spacing, Spacing::kLog);
  ASSERT_EQ(a.values.size(), 5u);
  EXPECT_EQ(a.values.front(), 0.01);
  EXPECT_EQ(a.values.back(), 100.0);
  EXPECT_NEAR(a.values[1], 0.1, 1e-15);
  EXPECT_NEAR(a.values[2], 1.0, 1e-15);
  EXPECT_NEAR(a.values[3], 10.0, 1e-13);
}

TEST(SweepGrid, BadTextIsRefusedNamingTheOptionAndWhy) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"no_equals", "no '='"},
      {"=1,2", "expected a scenario key"},
      {"k=", "expected values"},
      {"k=1,,2", "each value to be a finite number, found \"\""},
      {"k=1,x", "found \"x\""},
      {"k=1,2,1", "the value 1 is given twice"},
      {"k=1,inf", "found \"inf\""},
      {"k=1:2", "expected a range lo:hi:n"},
      {"k=1:2:1", "n to be a count in [2, 1000]"},
      {"k=1:2:3.5", "n to be a count"},
      {"k=1:2:1001", "n to be a count"},
      {"k=1:1:3", "lo != hi"},
      {"k=0:1:3:log", "lo > 0 and hi > 0 for log"},
      {"k=1:10:3:cubic", "spacing lin or log, found \"cubic\""},
      {"k=a:2:3", "lo to be a finite number"},
  };
  for (const auto& [text, why] : bad) {
    try {
      (void)parse_sweep_axis(text);
      ADD_FAILURE() << text << " was accepted";
    } catch (const core::InputError& e) {
      EXPECT_EQ(e.key(), "--set") << text;
      EXPECT_NE(e.message().find("option '--set " + text + "'"), std::string::npos) << e.what();
      EXPECT_NE(e.message().find(why), std::string::npos) << e.what();
    }
  }
}

TEST(SweepGrid, OneOrTwoAxesWithDifferentKeys) {
  EXPECT_THROW((void)parse_sweep_axes({}), core::InputError);
  EXPECT_THROW((void)parse_sweep_axes({"a=1", "b=1", "c=1"}), core::InputError);
  EXPECT_THROW((void)parse_sweep_axes({"a=1,2", "a=3"}), core::InputError);
  EXPECT_EQ(parse_sweep_axes({"a=1,2", "b=3"}).size(), 2u);
  EXPECT_EQ(parse_sweep_axes({"a=1:2:1000"}).front().values.size(), 1000u);
  EXPECT_EQ(parse_sweep_axes({"a=1:2:40", "b=1:2:25"}).size(), 2u);  // 1000 points
  try {
    (void)parse_sweep_axes({"a=1:2:40", "b=1:2:26"});
    ADD_FAILURE() << "1040 points were accepted";
  } catch (const core::InputError& e) {
    EXPECT_NE(e.message().find("at most 1000 points, found 1040"), std::string::npos) << e.what();
  }
}

TEST(SweepGrid, TwoAxesRunRowMajorWithTheFirstSlowest) {
  const std::vector<SweepAxis> axes = parse_sweep_axes({"a=1,2", "b=10,20,30"});
  const std::vector<std::vector<std::size_t>> g = grid_indices(axes);
  const std::vector<std::vector<std::size_t>> expected = {{0, 0}, {0, 1}, {0, 2},
                                                          {1, 0}, {1, 1}, {1, 2}};
  EXPECT_EQ(g, expected);
  EXPECT_EQ(grid_indices({axes[1]}).size(), 3u);
}

TEST(SweepOutputs, TheThreeFormsAndTheirErrors) {
  EXPECT_EQ(parse_output_spec("arrival").kind, OutputSpec::Kind::kArrival);
  EXPECT_EQ(parse_output_spec("dv").kind, OutputSpec::Kind::kDv);
  const OutputSpec o = parse_output_spec("midcourse-:P_hat:rel.v");
  EXPECT_EQ(o.kind, OutputSpec::Kind::kBlock);
  EXPECT_EQ(o.key_time, "midcourse-");
  EXPECT_EQ(o.matrix, core::Statistic::kPHat);
  EXPECT_EQ(o.block, "rel.v");
  for (const char* bad :
       {"arrivals", "a:b", "a:D_true:", ":D_true:rel.r", "a:Q:rel.r", "a:D_true:rel.r:x"}) {
    try {
      (void)parse_output_spec(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const core::InputError& e) {
      EXPECT_EQ(e.key(), "--output");
    }
  }
}

}  // namespace
}  // namespace lincov_mc::studies
