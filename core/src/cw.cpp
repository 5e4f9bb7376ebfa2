#include "lincov_mc/core/cw.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace lincov_mc::core {

template CwBlocks<double> cw_blocks<double>(double, double);
template Eigen::Matrix<double, 6, 6> cw_stm<double>(double, double);
template Eigen::Vector3d cw_targeting_dv<double>(double, double, const Eigen::Vector3d&,
                                                 const Eigen::Vector3d&, const Eigen::Vector3d&);

namespace {

constexpr int kGaussPoints = 10;

/// Gauss–Legendre nodes and weights on [−1, 1].
struct GaussLegendreRule {
  std::array<double, kGaussPoints> node;
  std::array<double, kGaussPoints> weight;
};

/// Nodes by Newton's method on P_m in long double (converged to its precision, then rounded),
/// weights w = 2 / ((1 − x²) P_m'(x)²).
GaussLegendreRule make_gauss_legendre_rule() {
  GaussLegendreRule rule{};
  constexpr int m = kGaussPoints;
  const long double pi = 3.141592653589793238462643383279502884L;
  for (int i = 0; i < m; ++i) {
    long double x = std::cos(pi * (static_cast<long double>(i) + 0.75L) / (m + 0.5L));
    long double dp = 0.0L;
    for (int iter = 0; iter < 100; ++iter) {
      long double p0 = 1.0L;
      long double p1 = x;
      for (int k = 2; k <= m; ++k) {
        const long double p2 = ((2.0L * k - 1.0L) * x * p1 - (k - 1.0L) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = m * (x * p1 - p0) / (x * x - 1.0L);
      const long double dx = p1 / dp;
      x -= dx;
      if (std::fabs(dx) <= 1e-19L * std::fabs(x) + 1e-300L) {
        break;
      }
    }
    // Recompute P_m' at the converged node for the weight.
    long double p0 = 1.0L;
    long double p1 = x;
    for (int k = 2; k <= m; ++k) {
      const long double p2 = ((2.0L * k - 1.0L) * x * p1 - (k - 1.0L) * p0) / k;
      p0 = p1;
      p1 = p2;
    }
    dp = m * (x * p1 - p0) / (x * x - 1.0L);
    rule.node[i] = static_cast<double>(x);
    rule.weight[i] = static_cast<double>(2.0L / ((1.0L - x * x) * dp * dp));
  }
  return rule;
}

const GaussLegendreRule& gauss_legendre_rule() {
  static const GaussLegendreRule rule = make_gauss_legendre_rule();
  return rule;
}

}  // namespace

Eigen::Matrix<double, 6, 6> cw_dynamics_matrix(double n) {
  Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Zero();
  a.topRightCorner<3, 3>().setIdentity();
  a(4, 1) = -n * n;       // ÿ = −n² y
  a(5, 2) = 3.0 * n * n;  // z̈ = … + 3n² z
  a(3, 5) = -2.0 * n;     // ẍ = −2n ż
  a(5, 3) = 2.0 * n;      // z̈ = 2n ẋ + …
  return a;
}

Eigen::Matrix<double, 6, 6> cw_process_noise(double n, double t,
                                             const Eigen::Vector3d& accel_psd_lvlh) {
  if (!(n > 0.0) || !std::isfinite(n)) {
    throw std::invalid_argument(
        fmt::format("cw_process_noise: mean motion n = {} rad/s, expected finite and > 0", n));
  }
  if (!(t >= 0.0) || !std::isfinite(t)) {
    throw std::invalid_argument(
        fmt::format("cw_process_noise: duration t = {} s, expected finite and >= 0", t));
  }
  for (int k = 0; k < 3; ++k) {
    if (!(accel_psd_lvlh(k) >= 0.0) || !std::isfinite(accel_psd_lvlh(k))) {
      throw std::invalid_argument(
          fmt::format("cw_process_noise: accel_psd_lvlh({}) = {} m^2/s^3, expected finite and >= 0",
                      k, accel_psd_lvlh(k)));
    }
  }
  Eigen::Matrix<double, 6, 6> qd = Eigen::Matrix<double, 6, 6>::Zero();
  if (t == 0.0) {
    return qd;
  }
  const GaussLegendreRule& rule = gauss_legendre_rule();
  const int intervals = std::max(1, static_cast<int>(std::ceil(n * t)));
  const double h = t / intervals;
  const Eigen::Vector3d sqrt_psd = accel_psd_lvlh.cwiseSqrt();
  for (int j = 0; j < intervals; ++j) {
    const double mid = (j + 0.5) * h;
    Eigen::Matrix<double, 6, 6> qd_j = Eigen::Matrix<double, 6, 6>::Zero();
    for (int i = 0; i < kGaussPoints; ++i) {
      const double s = mid + 0.5 * h * rule.node[i];
      const CwBlocks<double> b = cw_blocks(n, s);
      // G = Φ(s)[:, v] diag(√psd): the integrand is G Gᵀ.
      Eigen::Matrix<double, 6, 3> g;
      g.topRows<3>() = b.rv * sqrt_psd.asDiagonal();
      g.bottomRows<3>() = b.vv * sqrt_psd.asDiagonal();
      qd_j.noalias() += rule.weight[i] * (g * g.transpose());
    }
    qd += (0.5 * h) * qd_j;
  }
  return 0.5 * (qd + qd.transpose());
}

}  // namespace lincov_mc::core
