#pragma once

// Eigen values as JSON arrays, for the Monte Carlo's JSON writers (montecarlo_json.cpp,
// replay.cpp). Internal to montecarlo/.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

namespace lincov_mc::montecarlo::detail {

/// [v₀, v₁, ...]
inline nlohmann::ordered_json vec(const Eigen::VectorXd& v) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

/// [√C₀₀, √C₁₁, ...] (negative rounding residue as 0)
inline nlohmann::ordered_json sigma(const Eigen::MatrixXd& cov) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (Eigen::Index i = 0; i < cov.rows(); ++i) a.push_back(std::sqrt(std::max(cov(i, i), 0.0)));
  return a;
}

}  // namespace lincov_mc::montecarlo::detail
