#pragma once

/// @file
/// The σ ratio LinCov's second-order terms predict for one component (docs/validity.md,
/// "Predicted σ ratio"): the one formula lincov.json, the plan and the report use.

#include <algorithm>
#include <cmath>

namespace lincov_mc::lincov {

/// √(1 + ΔC_ii / C_ii) of a variance C_ii > 0 and its second-order covariance ΔC_ii
/// (LinCovResults::second_order); a ΔC that would take the variance below zero gives 0, a NaN
/// stays NaN.
/// @pre variance > 0.
inline double predicted_sigma_ratio(double variance, double second_order_variance) {
  return std::sqrt(std::max(1.0 + second_order_variance / variance, 0.0));
}

}  // namespace lincov_mc::lincov
