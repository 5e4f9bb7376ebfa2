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

namespace {
/// The residual gate of both updates: fills out.gate, out.nis and out.dof; true if r passes.
bool passes_gate(const Eigen::MatrixXd& P, const Eigen::VectorXd& r, const Eigen::MatrixXd& H,
                 const Eigen::MatrixXd& R, double gate_probability, UpdateOutcome& out) {
  out.gate = residual_gate(static_cast<int>(r.size()), gate_probability);
  const Eigen::MatrixXd S = H * P * H.transpose() + R;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return false;
  out.nis = r.dot(ldlt.solve(r));
  out.dof = static_cast<int>(r.size());
  return out.nis <= out.gate;
}
}  // namespace

UpdateOutcome gated_update(const core::StateLayout& nav, Eigen::VectorXd& xh, Eigen::MatrixXd& P,
                           const Eigen::VectorXd& r, const Eigen::MatrixXd& H,
                           const Eigen::MatrixXd& R, double gate_probability) {
  UpdateOutcome out;
  if (!passes_gate(P, r, H, R, gate_probability, out)) return out;
  Eigen::MatrixXd K;
  if (!core::kalman_gain(P, H, R, K)) return out;
  xh = nav.plus(xh, Eigen::VectorXd(K * r));
  P = core::joseph_update(P, K, H, R);
  out.accepted = true;
  return out;
}

UpdateOutcome iterated_update(const core::StateLayout& nav, Eigen::VectorXd& xh, Eigen::MatrixXd& P,
                              const MeasurementAt& measurement, const Eigen::MatrixXd& R,
                              double gate_probability, int iterations) {
  if (iterations < 1) {
    throw std::invalid_argument("iterated_update: iterations " + std::to_string(iterations) +
                                " < 1");
  }
  Eigen::VectorXd r;
  Eigen::MatrixXd H;
  measurement(xh, r, H);  // at x_0 = x̂⁻
  if (iterations == 1) return gated_update(nav, xh, P, r, H, R, gate_probability);
  UpdateOutcome out;
  if (!passes_gate(P, r, H, R, gate_probability, out)) return out;  // the EKF's gate
  Eigen::MatrixXd K;
  if (!core::kalman_gain(P, H, R, K)) return out;
  const Eigen::VectorXd x_prior = xh;
  Eigen::VectorXd x = nav.plus(x_prior, Eigen::VectorXd(K * r));  // x_1: the EKF's x̂⁺
  Eigen::VectorXd r_i;
  Eigen::MatrixXd H_i;
  Eigen::MatrixXd K_i;
  for (int i = 1; i < iterations; ++i) {
    measurement(x, r_i, H_i);
    if (!core::kalman_gain(P, H_i, R, K_i)) break;  // keep x_i with the K, H that gave it
    x = nav.plus(x_prior, Eigen::VectorXd(K_i * (r_i - H_i * nav.minus(x_prior, x))));
    H.swap(H_i);
    K.swap(K_i);
  }
  xh = x;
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
