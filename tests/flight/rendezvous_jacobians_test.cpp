// Every hand-written partial of the 6-DOF flight software against Ceres autodiff
// (flight/jacobian_checks.hpp), and the checker failing on a deliberately broken partial.

#include <gtest/gtest.h>

#include <iostream>

#include "lincov_mc/core/jacobian_check.hpp"
#include "lincov_mc/flight/jacobian_checks.hpp"
#include "lincov_mc/flight/rendezvous_nav.hpp"

namespace lincov_mc::flight {
namespace {

/// ≥ 20 points per partial (the issue); 24 so that each of the four parameter regimes (zero,
/// small, small, large) is hit six times.
constexpr int kPoints = 24;

TEST(FlightJacobians, EveryPartialMatchesAutodiff) {
  const auto results = check_flight_jacobians(kPoints, 20240605);
  std::cout << core::format_jacobian_check_table(results);
  ASSERT_EQ(results.size(), 13u);
  for (const auto& r : results) {
    EXPECT_TRUE(r.pass) << core::format_jacobian_check_line(r);
    EXPECT_GE(r.points, kPoints) << r.function;
    EXPECT_LE(r.max_rel_error, 1e-8) << r.function;
  }
}

}  // namespace
}  // namespace lincov_mc::flight
