#include "lincov_mc/montecarlo/exact_sum.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace lincov_mc::montecarlo {

void ExactSum::add(double x) {
  if (!std::isfinite(x)) {
    special_ += x;
    return;
  }
  // Shewchuk's grow-expansion: x + partials is re-expressed exactly as non-overlapping partials.
  std::size_t i = 0;
  for (double y : partials_) {
    if (std::abs(x) < std::abs(y)) std::swap(x, y);
    const double hi = x + y;
    const double lo = y - (hi - x);
    if (lo != 0.0) partials_[i++] = lo;
    x = hi;
  }
  partials_.resize(i);
  partials_.push_back(x);
}

void ExactSum::add(const ExactSum& other) {
  for (double p : other.partials_) add(p);
  special_ += other.special_;
}

double ExactSum::value() const {
  if (special_ != 0.0 || std::isnan(special_)) return special_;
  // Correct rounding of the sum of the partials (Python's math.fsum, final stage).
  std::size_t n = partials_.size();
  if (n == 0) return 0.0;
  double hi = partials_[--n];
  double lo = 0.0;
  while (n > 0) {
    const double x = hi;
    const double y = partials_[--n];
    hi = x + y;
    const double yr = hi - x;
    lo = y - yr;
    if (lo != 0.0) break;
  }
  // Round half to even: if the rest has the same sign as lo, hi must move one ulp.
  if (n > 0 && ((lo < 0.0 && partials_[n - 1] < 0.0) || (lo > 0.0 && partials_[n - 1] > 0.0))) {
    const double y = lo * 2.0;
    const double x = hi + y;
    const double yr = x - hi;
    if (y == yr) hi = x;
  }
  return hi;
}

std::vector<double> ExactSum::canonical_terms() const {
  std::vector<double> terms;
  if (special_ != 0.0 || std::isnan(special_)) {
    terms.push_back(special_);
    return terms;
  }
  ExactSum rest = *this;
  // Each step removes the correctly rounded value exactly; the remainder is at most half an ulp
  // of it, so this ends after a few terms (about 2100 bits cover every double's exponent range).
  for (int k = 0; k < 64; ++k) {
    const double t = rest.value();
    if (t == 0.0) break;
    terms.push_back(t);
    rest.add(-t);
  }
  return terms;
}

ExactSum ExactSum::from_terms(const std::vector<double>& terms) {
  ExactSum s;
  for (double t : terms) s.add(t);
  return s;
}

ExactSum ExactSum::from_raw(std::vector<double> partials, double special) {
  ExactSum s;
  // Re-adding keeps the invariant (non-overlapping, increasing) even for a damaged input.
  for (double p : partials) s.add(p);
  s.special_ = special;
  return s;
}

void ExactSumMatrix::add(const Eigen::MatrixXd& m) {
  if (m.rows() != rows_ || m.cols() != cols_) {
    throw std::invalid_argument("ExactSumMatrix::add: matrix is " + std::to_string(m.rows()) + "x" +
                                std::to_string(m.cols()) + ", expected " + std::to_string(rows_) +
                                "x" + std::to_string(cols_));
  }
  for (Eigen::Index k = 0; k < m.size(); ++k) sums_[static_cast<std::size_t>(k)].add(m.data()[k]);
}

void ExactSumMatrix::add(const ExactSumMatrix& other) {
  if (other.rows_ != rows_ || other.cols_ != cols_) {
    throw std::invalid_argument("ExactSumMatrix::add: sum is " + std::to_string(other.rows_) + "x" +
                                std::to_string(other.cols_) + ", expected " +
                                std::to_string(rows_) + "x" + std::to_string(cols_));
  }
  for (std::size_t k = 0; k < sums_.size(); ++k) sums_[k].add(other.sums_[k]);
}

Eigen::MatrixXd ExactSumMatrix::value() const {
  Eigen::MatrixXd m(rows_, cols_);
  for (Eigen::Index k = 0; k < m.size(); ++k)
    m.data()[k] = sums_[static_cast<std::size_t>(k)].value();
  return m;
}

}  // namespace lincov_mc::montecarlo
