#include "lincov_mc/montecarlo/consistency.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace lincov_mc::montecarlo {

NormalizedError normalized_error_squared(const Eigen::VectorXd& e, const Eigen::MatrixXd& P) {
  if (P.rows() != e.size() || P.cols() != e.size()) {
    throw std::invalid_argument(
        "normalized_error_squared: error of size " + std::to_string(e.size()) + " against a " +
        std::to_string(P.rows()) + "×" + std::to_string(P.cols()) + " covariance");
  }
  std::vector<Eigen::Index> kept;  // states with a positive variance
  for (Eigen::Index j = 0; j < e.size(); ++j) {
    if (P(j, j) > 0.0) kept.push_back(j);
  }
  NormalizedError out;
  const auto m = static_cast<Eigen::Index>(kept.size());
  if (m == 0) return out;
  Eigen::VectorXd y(m);  // D⁻¹δe
  Eigen::MatrixXd C(m, m);
  for (Eigen::Index a = 0; a < m; ++a) {
    const double sa = std::sqrt(P(kept[a], kept[a]));
    y(a) = e(kept[a]) / sa;
    for (Eigen::Index b = 0; b < m; ++b) {
      C(a, b) = P(kept[a], kept[b]) / (sa * std::sqrt(P(kept[b], kept[b])));
    }
  }
  if (!y.allFinite() || !C.allFinite()) {
    return {std::numeric_limits<double>::infinity(), static_cast<int>(m)};
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (C + C.transpose()));
  const Eigen::VectorXd& lambda = eig.eigenvalues();  // increasing
  const double floor = 1e-12 * std::max(lambda(m - 1), 0.0);
  const Eigen::VectorXd u_y = eig.eigenvectors().transpose() * y;
  for (Eigen::Index a = 0; a < m; ++a) {
    if (!(lambda(a) > floor)) continue;
    out.value += u_y(a) * u_y(a) / lambda(a);
    ++out.dof;
  }
  return out;
}

double divergence_threshold(int dof) {
  if (dof <= 0) return std::numeric_limits<double>::infinity();
  const boost::math::chi_squared chi2(dof);
  return boost::math::quantile(boost::math::complement(chi2, kDivergenceTailProbability));
}

ConsistencyBand mean_chi2_band(double total_dof, double count) {
  if (!(total_dof > 0.0) || !(count > 0.0)) return {};
  const boost::math::chi_squared chi2(total_dof);
  const double tail = 0.5 * (1.0 - kConsistencyConfidence);
  return {boost::math::quantile(chi2, tail) / count,
          boost::math::quantile(boost::math::complement(chi2, tail)) / count};
}

Consistency consistency_verdict(double mean, const ConsistencyBand& band) {
  if (!(band.high > 0.0)) return Consistency::kNoData;
  if (mean > band.high || std::isnan(mean)) return Consistency::kOptimistic;
  if (mean < band.low) return Consistency::kPessimistic;
  return Consistency::kConsistent;
}

std::optional<Consistency> consistency_from_string(std::string_view name) {
  for (Consistency c : {Consistency::kConsistent, Consistency::kOptimistic,
                        Consistency::kPessimistic, Consistency::kNoData}) {
    if (to_string(c) == name) return c;
  }
  return std::nullopt;
}

bool ConsistencySummary::consistent() const {
  const bool nees_ok = std::all_of(nees.begin(), nees.end(),
                                   [](const NeesKeyTime& k) { return passes(k.all.verdict); });
  const bool nis_ok =
      std::all_of(nis.begin(), nis.end(), [](const NisRow& r) { return passes(r.verdict); });
  return nees_ok && nis_ok && diverged_samples.empty();
}

}  // namespace lincov_mc::montecarlo
