#pragma once

/// @file
/// Helpers of the truth-model tests: the library's seeded random source and check points
/// (lincov_mc/truth/check_points.hpp), a registry of the worst Jacobian-check error per function,
/// printed at the end, and the per-block check().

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

/// Worst result per Jacobian over the whole test binary, printed at exit.
class CheckRegistry {
 public:
  static CheckRegistry& instance() {
    static CheckRegistry registry;
    return registry;
  }
  void add(const core::JacobianCheckResult& r) { core::accumulate(results_[r.function], r); }
  ~CheckRegistry() {
    if (results_.empty()) return;
    std::vector<core::JacobianCheckResult> rows;
    for (const auto& [name, r] : results_) rows.push_back(r);
    std::printf("\n%s", core::format_jacobian_check_table(rows).c_str());
  }

 private:
  std::map<std::string, core::JacobianCheckResult> results_;
};

/// Checks j_hand against autodiff of f at x_bar with the core checker (rel_tol 1e-8): the
/// autodiff Jacobian is computed once and compared block by block of the input layout, so each
/// partial (e.g. J_force_r, J_force_v) is judged against its own scale, not against the largest
/// entry of a row that mixes units. Each block is recorded as "<base>_<block> <tag>"; the merged
/// result is returned (pass iff every block passes).
template <typename F>
core::JacobianCheckResult check(const std::string& base, const std::string& tag, F&& f,
                                const core::StateLayout& in, const core::StateLayout& out,
                                const Eigen::VectorXd& x_bar, const Eigen::MatrixXd& j_hand) {
  core::JacobianCheckOptions options;
  options.rel_tol = kJacobianRelTol;
  const Eigen::MatrixXd j_ad = core::autodiff_jacobian(f, in, out, x_bar);
  core::JacobianCheckResult total;
  total.function = base + " " + tag;
  for (const core::StateBlock& b : in.blocks()) {
    const core::JacobianCheckResult r = core::compare_jacobians(
        base + "_" + b.name + " " + tag, j_ad.middleCols(b.error_offset, b.error_size),
        j_hand.middleCols(b.error_offset, b.error_size), options);
    CheckRegistry::instance().add(r);
    core::accumulate(total, r);
  }
  return total;
}

/// gtest assertion on a check result, printing the worst matrices on failure.
inline ::testing::AssertionResult Passed(const core::JacobianCheckResult& r) {
  if (r.pass) return ::testing::AssertionSuccess();
  Eigen::IOFormat fmt(Eigen::FullPrecision, 0, ", ", "\n", "[", "]");
  return ::testing::AssertionFailure() << core::format_jacobian_check_line(r) << "\nautodiff:\n"
                                       << r.worst_autodiff.format(fmt) << "\nhand:\n"
                                       << r.worst_hand.format(fmt);
}

}  // namespace lincov_mc::truth::testing
