// The flight software's gated Kalman update (measurement_update.hpp).

#include "lincov_mc/flight/measurement_update.hpp"

#include <Eigen/Cholesky>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "lincov_mc/core/closed_loop_system.hpp"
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
  out.dof = static_cast<int>(r.size());
  if (!(out.nis <= out.gate)) return out;
  Eigen::MatrixXd K;
  if (!core::kalman_gain(P, H, R, K)) return out;
  xh = nav.plus(xh, Eigen::VectorXd(K * r));
  P = core::joseph_update(P, K, H, R);
  out.accepted = true;
  return out;
}

std::vector<std::string> update_counter_names(const std::vector<std::string>& sensor_names) {
  std::vector<std::string> names{"measurements_gated"};
  for (const std::string& s : sensor_names) {
    names.push_back(core::kNisSumCounterPrefix + s);
    names.push_back(core::kNisDofCounterPrefix + s);
  }
  return names;
}

Eigen::VectorXd zero_update_counters(std::size_t sensors) {
  return Eigen::VectorXd::Zero(static_cast<Eigen::Index>(1 + 2 * sensors));
}

void count_update(Eigen::VectorXd& discrete, int sensor, const UpdateOutcome& out) {
  const Eigen::Index nis = 1 + 2 * static_cast<Eigen::Index>(sensor);
  if (sensor < 0 || nis + 1 >= discrete.size()) {
    throw std::out_of_range("count_update: no counters for sensor " + std::to_string(sensor) +
                            " in " + std::to_string(discrete.size()) + " entries");
  }
  if (!out.accepted) discrete(0) += 1.0;
  if (out.dof > 0) {
    discrete(nis) += out.nis;
    discrete(nis + 1) += out.dof;
  }
}

}  // namespace lincov_mc::flight
