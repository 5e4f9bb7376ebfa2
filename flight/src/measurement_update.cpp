// The flight software's gated Kalman update (measurement_update.hpp).

#include "lincov_mc/flight/measurement_update.hpp"

#include <Eigen/Cholesky>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <limits>

#include "lincov_mc/core/kalman.hpp"

namespace lincov_mc::flight {

double residual_gate(int m, double probability) {
  if (probability >= 1.0) return std::numeric_limits<double>::infinity();
  const boost::math::chi_squared dist(static_cast<double>(m));
  return boost::math::quantile(dist, probability);
}

double gate_probability_of_sigma(double k_sigma) {
  if (std::isinf(k_sigma)) return 1.0;
  return std::erf(k_sigma / std::sqrt(2.0));
}

UpdateOutcome gated_update(const core::StateLayout& nav, Eigen::VectorXd& xh, Eigen::MatrixXd& P,
                           const Eigen::VectorXd& r, const Eigen::MatrixXd& H,
                           const Eigen::MatrixXd& R, double gate_probability) {
  UpdateOutcome out;
  out.gate = residual_gate(static_cast<int>(r.size()), gate_probability);
  const Eigen::MatrixXd S = H * P * H.transpose() + R;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return out;
  out.nis = r.dot(ldlt.solve(r));
  if (!(out.nis <= out.gate)) return out;
  Eigen::MatrixXd K;
  if (!core::kalman_gain(P, H, R, K)) return out;
  xh = nav.plus(xh, Eigen::VectorXd(K * r));
  P = core::joseph_update(P, K, H, R);
  out.accepted = true;
  return out;
}

}  // namespace lincov_mc::flight
