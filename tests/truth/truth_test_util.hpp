#pragma once

/// @file
/// Helpers of the truth-model tests: the library's seeded random source and check points
/// (lincov_mc/truth/check_points.hpp). The per-block Jacobian check is the library's
/// (truth::accumulate_block_checks, jacobian_checks.hpp).

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <lincov_mc/core/jacobian_check.hpp>
#include <lincov_mc/core/rotation.hpp>
#include <lincov_mc/core/state_layout.hpp>
#include <lincov_mc/truth/check_points.hpp>
#include <map>
#include <string>
#include <vector>

namespace lincov_mc::truth::testing {

// The seeded random source, the point generators and the constants live in the library
// (lincov_mc/truth/check_points.hpp), shared with truth::check_truth_jacobians().
using checks::kDeg;
using checks::kJacobianRelTol;
using checks::kPi;
using checks::kPoints;
using checks::Rng;

}  // namespace lincov_mc::truth::testing
