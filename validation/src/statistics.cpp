#include "lincov_mc/validation/statistics.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <boost/math/distributions/binomial.hpp>
#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace lincov_mc::validation {
namespace {

void check_confidence(double confidence, const char* what) {
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw std::invalid_argument(std::string(what) + ": confidence is " +
                                std::to_string(confidence) + ", expected a value in (0, 1)");
  }
}

}  // namespace

Interval sigma_ratio_interval(int samples, double confidence) {
  if (samples < 2) {
    throw std::invalid_argument("sigma_ratio_interval: samples is " + std::to_string(samples) +
                                ", expected at least 2");
  }
  check_confidence(confidence, "sigma_ratio_interval");
  const double dof = samples - 1.0;
  const boost::math::chi_squared chi2(dof);
  const double alpha = 1.0 - confidence;
  return {std::sqrt(boost::math::quantile(chi2, 0.5 * alpha) / dof),
          std::sqrt(boost::math::quantile(boost::math::complement(chi2, 0.5 * alpha)) / dof)};
}

double two_sided_normal_z(double confidence) {
  check_confidence(confidence, "two_sided_normal_z");
  const boost::math::normal n01;
  return boost::math::quantile(boost::math::complement(n01, 0.5 * (1.0 - confidence)));
}

double bonferroni_confidence(double family_alpha, int tests) {
  return 1.0 - family_alpha / (tests < 1 ? 1 : tests);
}

double fisher_z_statistic(double r, double rho, int samples) {
  if (!(std::abs(r) < 1.0) || !(std::abs(rho) < 1.0) || samples <= 3) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return (std::atanh(r) - std::atanh(rho)) * std::sqrt(samples - 3.0);
}

LikelihoodRatioResult covariance_likelihood_ratio(const Eigen::MatrixXd& sigma0,
                                                  const Eigen::MatrixXd& S, int samples) {
  LikelihoodRatioResult result;
  const long p = sigma0.rows();
  result.dof = static_cast<int>(p * (p + 1) / 2);
  if (p < 1 || sigma0.cols() != p || S.rows() != p || S.cols() != p || samples < 2) return result;
  const Eigen::LLT<Eigen::MatrixXd> llt(sigma0);
  if (llt.info() != Eigen::Success) return result;
  // W = L⁻¹ S L⁻ᵀ has the eigenvalues of Σ₀⁻¹S and is symmetric.
  const Eigen::MatrixXd a = llt.matrixL().solve(S);
  const Eigen::MatrixXd w0 = llt.matrixL().solve(a.transpose());
  const Eigen::MatrixXd w = 0.5 * (w0 + w0.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(w, Eigen::EigenvaluesOnly);
  if (eig.info() != Eigen::Success) return result;
  result.valid = true;
  const double n = samples - 1.0;
  double sum = 0.0;
  for (long i = 0; i < p; ++i) {
    const double lambda = eig.eigenvalues()(i);
    if (!(lambda > 0.0)) {
      sum = std::numeric_limits<double>::infinity();
      break;
    }
    sum += lambda - std::log(lambda) - 1.0;
  }
  // Each term is ≥ 0; rounding can leave −1e-16 where S = Σ₀, which χ² would reject.
  result.statistic = std::max(0.0, n * sum);
  if (std::isfinite(result.statistic)) {
    const boost::math::chi_squared chi2(result.dof);
    result.p_value = boost::math::cdf(boost::math::complement(chi2, result.statistic));
  } else {
    result.p_value = 0.0;
  }
  return result;
}

double binomial_upper_tail(int count, int trials, double p) {
  if (count <= 0) return 1.0;
  if (count > trials) return 0.0;
  const boost::math::binomial_distribution<double> binomial(trials, p);
  return boost::math::cdf(boost::math::complement(binomial, count - 1));
}

}  // namespace lincov_mc::validation
