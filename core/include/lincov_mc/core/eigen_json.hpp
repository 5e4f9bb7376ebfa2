#pragma once

/// @file
/// Eigen vectors and matrices as JSON arrays, and back: the one conversion every output file
/// uses. A vector is [v₀, v₁, …]; a matrix is its rows, [[m₀₀, m₀₁, …], …]; NaN is written as
/// null (nlohmann's rule for non-finite numbers) and read back as NaN. Templated on the JSON type
/// (nlohmann::json or nlohmann::ordered_json).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace lincov_mc::core {

/// [v₀, v₁, …]
template <class Json = nlohmann::ordered_json, class Derived>
Json vector_json(const Eigen::DenseBase<Derived>& v) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(static_cast<double>(v(i)));
  return a;
}

/// [[m₀₀, m₀₁, …], [m₁₀, …], …]
template <class Json = nlohmann::ordered_json, class Derived>
Json matrix_json(const Eigen::DenseBase<Derived>& m) {
  Json rows = Json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    Json row = Json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(static_cast<double>(m(i, j)));
    rows.push_back(std::move(row));
  }
  return rows;
}

/// [√C₀₀, √C₁₁, …] of a covariance (a negative rounding residue on the diagonal as 0).
template <class Json = nlohmann::ordered_json, class Derived>
Json sigma_json(const Eigen::MatrixBase<Derived>& cov) {
  Json a = Json::array();
  for (Eigen::Index i = 0; i < cov.rows(); ++i) a.push_back(std::sqrt(std::max(cov(i, i), 0.0)));
  return a;
}

/// A number; null reads as NaN.
/// @throws std::invalid_argument "<what>: expected a number, got …".
template <class Json>
double number_from_json(const Json& j, const std::string& what) {
  if (j.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!j.is_number()) throw std::invalid_argument(what + ": expected a number, got " + j.dump());
  return j.template get<double>();
}

/// A vector from [v₀, v₁, …].
/// @throws std::invalid_argument naming `what` when `j` is no array of numbers.
template <class Json>
Eigen::VectorXd vector_from_json(const Json& j, const std::string& what) {
  if (!j.is_array()) throw std::invalid_argument(what + ": expected an array, got " + j.dump());
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) {
    v(static_cast<Eigen::Index>(i)) = number_from_json(j[i], what);
  }
  return v;
}

/// A matrix from its rows.
/// @throws std::invalid_argument naming `what` when `j` is no array of equal-length rows.
template <class Json>
Eigen::MatrixXd matrix_from_json(const Json& j, const std::string& what) {
  if (!j.is_array()) throw std::invalid_argument(what + ": expected rows, got " + j.dump());
  const auto rows = static_cast<Eigen::Index>(j.size());
  const auto cols = rows > 0 ? static_cast<Eigen::Index>(j[0].size()) : 0;
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const Json& row = j[static_cast<std::size_t>(i)];
    if (!row.is_array() || static_cast<Eigen::Index>(row.size()) != cols) {
      throw std::invalid_argument(what + ": ragged matrix row " + row.dump());
    }
    for (Eigen::Index c = 0; c < cols; ++c) {
      m(i, c) = number_from_json(row[static_cast<std::size_t>(c)], what);
    }
  }
  return m;
}

}  // namespace lincov_mc::core
