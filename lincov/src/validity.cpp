// LinCov's second-order validity index (validity.hpp; docs/validity.md).

#include "lincov_mc/lincov/validity.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "lincov_mc/core/time_tolerance.hpp"

namespace lincov_mc::lincov {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

/// Rows L of the argument in the carried coordinates: δ = L Y (validity.hpp).
MatrixXd argument_rows(core::SecondOrderArgument argument, const MatrixXd& M_T, const MatrixXd& M_x,
                       const std::vector<int>& active) {
  const long n = M_T.cols();
  const long nh = M_T.rows();
  const auto na = static_cast<long>(active.size());
  MatrixXd L = MatrixXd::Zero(na, n + nh);
  for (long a = 0; a < na; ++a) {
    const int j = active[static_cast<std::size_t>(a)];
    if (argument == core::SecondOrderArgument::kTruthDispersion) {
      L(a, j) = 1.0;
    } else if (argument == core::SecondOrderArgument::kNavigationDispersion) {
      L.row(a).head(n) = M_T.row(j);
      L(a, n + j) = 1.0;
    } else {
      L.row(a).head(n) = M_T.row(j) - M_x.row(j);
      L(a, n + j) = 1.0;
    }
  }
  return L;
}

/// kEkfUpdate: the stacked argument [δx̂; δe] on `active`, and the form A = [[0, H], [H, H]]
/// with ½ [δx̂; δe]ᵀ A [δx̂; δe] = δx̂ᵀHδe + ½ δeᵀHδe.
MatrixXd ekf_rows(const MatrixXd& M_T, const MatrixXd& M_x, const std::vector<int>& active) {
  const MatrixXd Lx =
      argument_rows(core::SecondOrderArgument::kNavigationDispersion, M_T, M_x, active);
  const MatrixXd Le = argument_rows(core::SecondOrderArgument::kNavigationError, M_T, M_x, active);
  MatrixXd L(Lx.rows() + Le.rows(), Lx.cols());
  L << Lx, Le;
  return L;
}

MatrixXd ekf_form(const MatrixXd& H) {
  const long na = H.rows();
  MatrixXd A = MatrixXd::Zero(2 * na, 2 * na);
  A.topRightCorner(na, na) = H;
  A.bottomLeftCorner(na, na) = H;
  A.bottomRightCorner(na, na) = H;
  return A;
}

/// diag(L C Lᵀ) for L = [A, I]: diag(A C₁₁ Aᵀ) + 2 diag(A C₁₂) + diag(C₂₂), A's zeros skipped.
VectorXd nav_diagonal(const MatrixXd& C, const MatrixXd& A) {
  const long n = A.cols();
  const long nh = A.rows();
  VectorXd d = C.diagonal().tail(nh);
  for (long i = 0; i < nh; ++i) {
    double s = 0.0;
    for (long j = 0; j < n; ++j) {
      const double a = A(i, j);
      if (a == 0.0) continue;
      s += 2.0 * a * C(j, n + i);
      for (long k = 0; k < n; ++k) {
        if (A(i, k) != 0.0) s += a * C(j, k) * A(i, k);
      }
    }
    d(i) += s;
  }
  return d;
}

VectorXd sqrt_nonnegative(const VectorXd& v) { return v.cwiseMax(0.0).cwiseSqrt(); }

void set_max(ValidityEvent& e) {
  e.max_index = 0.0;
  e.max_component = -1;
  for (Eigen::Index i = 0; i < e.index.size(); ++i) {
    if (e.max_component < 0 || e.index(i) > e.max_index) {
      e.max_index = e.index(i);
      e.max_component = static_cast<int>(i);
    }
  }
}

std::string name_of(const std::vector<std::string>& names, int id) {
  if (id >= 0 && static_cast<std::size_t>(id) < names.size()) {
    return names[static_cast<std::size_t>(id)];
  }
  std::string unnamed = "#";  // (not "#" + ...: GCC 12 -Wrestrict false positive)
  unnamed += std::to_string(id);
  return unnamed;
}

}  // namespace

std::string to_string(ValidityEvent::Kind kind) {
  switch (kind) {
    case ValidityEvent::Kind::kManeuver:
      return "maneuver";
    case ValidityEvent::Kind::kPropagation:
      return "propagation";
    case ValidityEvent::Kind::kMeasurement:
      break;
  }
  return "measurement";
}

std::string to_string(core::SecondOrderArgument argument) {
  switch (argument) {
    case core::SecondOrderArgument::kTruthDispersion:
      return "truth_dispersion";
    case core::SecondOrderArgument::kNavigationDispersion:
      return "navigation_dispersion";
    case core::SecondOrderArgument::kEkfUpdate:
      return "ekf_update";
    case core::SecondOrderArgument::kNavigationError:
      break;
  }
  return "navigation_error";
}

core::ArgumentSigmas argument_sigmas(const MatrixXd& C, const MatrixXd& M_T, const MatrixXd& M_x) {
  const long n = M_T.cols();
  core::ArgumentSigmas s;
  s.dx = sqrt_nonnegative(C.diagonal().head(n));
  s.dx_hat = sqrt_nonnegative(nav_diagonal(C, M_T));
  s.de = sqrt_nonnegative(nav_diagonal(C, M_T - M_x));
  return s;
}

ValidityEvent validity_of(const core::SecondOrderTerms& terms, const MatrixXd& noise,
                          const MatrixXd& C, const MatrixXd& M_T, const MatrixXd& M_x) {
  const auto m = static_cast<long>(terms.hessians.size());
  const auto na = static_cast<long>(terms.active.size());
  if (noise.rows() != m || noise.cols() != m) {
    std::ostringstream msg;
    msg << "validity: " << m << " second-order terms against a " << noise.rows() << "x"
        << noise.cols() << " noise covariance";
    throw std::invalid_argument(msg.str());
  }
  for (const MatrixXd& H : terms.hessians) {
    if (H.rows() != na || H.cols() != na) {
      throw std::invalid_argument("validity: a Hessian is not |active| x |active|");
    }
  }
  const bool ekf = terms.argument == core::SecondOrderArgument::kEkfUpdate;
  const MatrixXd L = ekf ? ekf_rows(M_T, M_x, terms.active)
                         : argument_rows(terms.argument, M_T, M_x, terms.active);
  const MatrixXd C_a = (L * C) * L.transpose();  // the argument's covariance on `active`
  ValidityEvent e;
  e.argument = terms.argument;
  e.index = VectorXd::Zero(m);
  e.bias = VectorXd::Zero(m);
  e.variance = VectorXd::Zero(m);
  e.sigma = sqrt_nonnegative(noise.diagonal());
  for (long i = 0; i < m; ++i) {
    const MatrixXd& H = terms.hessians[static_cast<std::size_t>(i)];
    const MatrixXd HC = (ekf ? ekf_form(H) : H) * C_a;
    const double var = 0.5 * HC.cwiseProduct(HC.transpose()).sum();  // ½ tr((HC)²)
    const double mean = 0.5 * HC.trace();
    const double sd = std::sqrt(std::max(var, 0.0));
    e.variance(i) = sd * sd;
    const double sigma = e.sigma(i);
    if (sigma > 0.0) {
      e.index(i) = sd / sigma;
      e.bias(i) = mean / sigma;
    } else {
      e.index(i) = sd > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
      e.bias(i) = mean != 0.0 ? std::copysign(std::numeric_limits<double>::infinity(), mean) : 0.0;
    }
  }
  set_max(e);
  return e;
}

std::optional<ValidityEvent> measurement_validity(const core::ClosedLoopSystem& system,
                                                  const core::ClosedLoopState& ref, int sensor,
                                                  const MatrixXd& R_nu, const MatrixXd& C,
                                                  const MatrixXd& M_T, const MatrixXd& M_x) {
  const std::optional<core::SecondOrderTerms> terms =
      system.measurement_second_order(ref, sensor, argument_sigmas(C, M_T, M_x));
  if (!terms) return std::nullopt;
  ValidityEvent e = validity_of(*terms, R_nu, C, M_T, M_x);
  e.kind = ValidityEvent::Kind::kMeasurement;
  e.t_s = ref.t_s;
  e.id = sensor;
  e.name = name_of(system.timeline().sensor_names, sensor);
  return e;
}

std::optional<ValidityEvent> maneuver_validity(const core::ClosedLoopSystem& system,
                                               const core::ClosedLoopState& ref, int maneuver,
                                               const MatrixXd& dv_commanded_cov, const MatrixXd& C,
                                               const MatrixXd& M_T, const MatrixXd& M_x) {
  const std::optional<core::SecondOrderTerms> terms =
      system.maneuver_second_order(ref, maneuver, argument_sigmas(C, M_T, M_x));
  if (!terms) return std::nullopt;
  ValidityEvent e = validity_of(*terms, dv_commanded_cov, C, M_T, M_x);
  e.kind = ValidityEvent::Kind::kManeuver;
  e.t_s = ref.t_s;
  e.id = maneuver;
  e.name = name_of(system.timeline().maneuver_names, maneuver);
  return e;
}

std::optional<ValidityEvent> propagation_validity(const core::ClosedLoopSystem& system,
                                                  const core::ClosedLoopState& ref,
                                                  const MatrixXd& F_x, const MatrixXd& C,
                                                  const MatrixXd& M_T, const MatrixXd& M_x) {
  const std::optional<core::SecondOrderTerms> terms =
      system.propagation_second_order(ref, argument_sigmas(C, M_T, M_x));
  if (!terms) return std::nullopt;
  const long n = M_T.cols();
  // diag(F_x D_true F_xᵀ): the variance of the first-order rate F_x δx.
  const MatrixXd FD = F_x * C.topLeftCorner(n, n);
  const VectorXd first = FD.cwiseProduct(F_x).rowwise().sum();
  const MatrixXd noise = MatrixXd(first.cwiseMax(0.0).asDiagonal());
  ValidityEvent e = validity_of(*terms, noise, C, M_T, M_x);
  for (Eigen::Index i = 0; i < e.index.size(); ++i) {
    if (!(e.sigma(i) > 0.0)) {  // no first-order rate to compare with (docs/validity.md)
      e.index(i) = 0.0;
      e.bias(i) = 0.0;
    }
  }
  set_max(e);
  e.kind = ValidityEvent::Kind::kPropagation;
  e.t_s = ref.t_s;
  e.id = -1;
  e.name = "propagation";
  return e;
}

const ValidityEvent* largest_before(const std::vector<ValidityEvent>& events, double t_s) {
  const ValidityEvent* best = nullptr;
  for (const ValidityEvent& e : events) {
    if (e.t_s > t_s + core::kTimeTolerance_s) continue;
    if (best == nullptr || e.max_index > best->max_index) best = &e;
  }
  return best;
}

}  // namespace lincov_mc::lincov
