// core/closed_loop_functions.hpp: every block derived from a toy system's functions against its
// closed form, with attitude blocks in the truth, the navigation state and a measurement.

#include "lincov_mc/core/closed_loop_functions.hpp"

#include <gtest/gtest.h>

#include "lincov_mc/core/rotation.hpp"

namespace lincov_mc::core {
namespace {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;

/// A rigid body x = [q; ω] with ω̇ = u − k ω, a rate gyro y = ω, a PD law u = −K θ̂ − D y with
/// θ̂ = Log(q̂) of the navigation attitude q̂ (propagated with the gyro, q̂̇ ↔ ω̂ = y), a star camera
/// h(x) = q, ĥ(x̂) = q̂; an impulse Δω = Δu + Δw commanded as Δu = −θ̂, the navigation's
/// increment d̂ = Δu; reports ω and θ̂; m(x) = q.
struct ToyFunctions {
  ToyFunctions() {
    truth.add_attitude("q").add_vector("w", 3);
    nav.add_attitude("q");
    report.add_vector("y", 3);
    star.add_attitude("q");
  }
  StateLayout truth, nav, report, star;
  double k = 0.3, K = 2.0, D = 0.7;
  const StateLayout& truth_layout() const { return truth; }
  const StateLayout& nav_layout() const { return nav; }
  const StateLayout& report_layout() const { return report; }
  int command_size() const { return 3; }
  int inertial_size() const { return 3; }
  int dv_command_size(int) const { return 3; }
  int dv_noise_size(int) const { return 3; }
  template <typename T>
  VecX<T> truth_rate(const VecX<T>& x, const VecX<T>& u) const {
    VecX<T> t(6);
    t << x.template segment<3>(4), u - k * x.template segment<3>(4);
    return t;
  }
  template <typename T>
  VecX<T> inertial_measurement(const VecX<T>& x) const {
    return x.template segment<3>(4);
  }
  template <typename T>
  VecX<T> control(const VecX<T>& xh, const VecX<T>& y) const {
    return VecX<T>(-K * quat_to_rotvec(Quat<T>(xh.template head<4>())) - D * y);
  }
  template <typename T>
  VecX<T> nav_rate(const VecX<T>& /*xh*/, const VecX<T>& /*u*/, const VecX<T>& y) const {
    return y;
  }
  const StateLayout& measurement_layout(int) const { return star; }
  template <typename T>
  VecX<T> measurement(int, const VecX<T>& x) const {
    return x.template head<4>();
  }
  template <typename T>
  VecX<T> nav_measurement(int, const VecX<T>& xh) const {
    return xh;
  }
  template <typename T>
  VecX<T> dv_command(int, const VecX<T>& xh) const {
    return VecX<T>(-quat_to_rotvec(Quat<T>(xh.template head<4>())));
  }
  template <typename T>
  VecX<T> impulse(int, const VecX<T>& /*x*/, const VecX<T>& du, const VecX<T>& dw) const {
    VecX<T> d = VecX<T>::Zero(6);
    d.template tail<3>() = du + dw;
    return d;
  }
  template <typename T>
  VecX<T> applied_dv(int, const VecX<T>& /*x*/, const VecX<T>& du, const VecX<T>& dw) const {
    return du + dw;
  }
  template <typename T>
  VecX<T> nav_impulse(int, const VecX<T>& /*xh*/, const VecX<T>& du) const {
    return du;
  }
  MatrixXd dv_noise_covariance(int) const { return 0.04 * MatrixXd::Identity(3, 3); }
  template <typename T>
  VecX<T> nav_map(const VecX<T>& x) const {
    return x.template head<4>();
  }
  template <typename T>
  VecX<T> report_truth(const VecX<T>& x) const {
    return x.template segment<3>(4);
  }
  template <typename T>
  VecX<T> report_nav(const VecX<T>& xh) const {
    return VecX<T>(quat_to_rotvec(Quat<T>(xh.template head<4>())));
  }
};

/// The reference: the body at some attitude and rate, the navigation attitude at identity (so
/// ∂Log(q̂)/∂δθ̂ = I).
ClosedLoopState toy_reference() {
  ClosedLoopState s;
  s.x.resize(7);
  s.x << quat_normalized(Quat<double>(0.1, -0.2, 0.3, 0.9)), 0.02, -0.01, 0.03;
  s.x_hat = Quat<double>(0.0, 0.0, 0.0, 1.0);
  return s;
}

// Tolerance 1e-14: every closed form is exact (I, 0, −[ω×], −K, −D − k) and the Jets differ from
// it by a few roundings of O(1) numbers. A wrong sign of the attitude error rate, or the control
// not read through the gyro in F_x, would fail by O(1).
TEST(ClosedLoopFunctions, DerivedBlocksMatchTheToyClosedForms) {
  const ToyFunctions fn;
  const ClosedLoopState ref = toy_reference();
  const Vector3d w_bar = ref.x.tail<3>();
  const Matrix3d I = Matrix3d::Identity();
  const double tol = 1e-14;

  const ContinuousJacobians c = derive_continuous_jacobians(fn, ref);
  MatrixXd F_x = MatrixXd::Zero(6, 6);
  F_x.topLeftCorner<3, 3>() = -cross_matrix(w_bar);
  F_x.topRightCorner<3, 3>() = I;
  F_x.bottomRightCorner<3, 3>() = -(fn.D + fn.k) * I;  // ∂f/∂ω + F_u Ĝ_ỹ C_x
  EXPECT_TRUE(c.F_x.isApprox(F_x, tol)) << c.F_x;
  MatrixXd F_u = MatrixXd::Zero(6, 3);
  F_u.bottomRows<3>() = I;
  EXPECT_TRUE(c.F_u.isApprox(F_u, tol)) << c.F_u;
  MatrixXd C_x = MatrixXd::Zero(3, 6);
  C_x.rightCols<3>() = I;
  EXPECT_TRUE(c.C_x.isApprox(C_x, tol)) << c.C_x;
  EXPECT_TRUE(c.G_hat_xhat.isApprox(MatrixXd(-fn.K * I), tol)) << c.G_hat_xhat;
  EXPECT_TRUE(c.F_hat_xhat.isApprox(MatrixXd(-cross_matrix(w_bar)), tol)) << c.F_hat_xhat;
  EXPECT_EQ(c.F_hat_u, MatrixXd::Zero(3, 3));
  EXPECT_TRUE(c.F_hat_y.isApprox(MatrixXd(I), tol)) << c.F_hat_y;

  MeasurementJacobians m;
  derive_measurement_jacobians(fn, ref, 0, m);
  MatrixXd H_x = MatrixXd::Zero(3, 6);
  H_x.leftCols<3>() = I;
  EXPECT_TRUE(m.H_x.isApprox(H_x, tol)) << m.H_x;
  EXPECT_TRUE(m.H_hat_xhat.isApprox(MatrixXd(I), tol)) << m.H_hat_xhat;

  const ManeuverJacobians d = derive_maneuver_jacobians(fn, ref, 0);
  EXPECT_EQ(d.D_x, MatrixXd::Zero(6, 6));
  EXPECT_TRUE(d.D_du.isApprox(F_u, tol)) << d.D_du;
  EXPECT_TRUE(d.DeltaG_hat_xhat.isApprox(MatrixXd(-I), tol)) << d.DeltaG_hat_xhat;
  EXPECT_EQ(d.dv_com_xhat, d.DeltaG_hat_xhat);
  EXPECT_EQ(d.D_hat_xhat, MatrixXd::Zero(3, 3));
  EXPECT_TRUE(d.D_hat_du.isApprox(MatrixXd(I), tol)) << d.D_hat_du;
  EXPECT_TRUE(d.S_dw.isApprox(MatrixXd(F_u * 0.04 * F_u.transpose()), tol)) << d.S_dw;
  EXPECT_EQ(d.dv_app_x, MatrixXd::Zero(3, 6));
  EXPECT_TRUE(d.dv_app_xhat.isApprox(MatrixXd(-I), tol)) << d.dv_app_xhat;
  EXPECT_TRUE(d.dv_app_noise.isApprox(MatrixXd(0.04 * I), tol)) << d.dv_app_noise;
  EXPECT_EQ(d.D_hat_dy.rows(), 3);
  EXPECT_EQ(d.D_hat_dy.cols(), 0);
  EXPECT_EQ(d.DeltaC_x.rows(), 0);
  EXPECT_EQ(d.DeltaC_x.cols(), 6);

  EXPECT_TRUE(derive_nav_map_jacobian(fn, ref).isApprox(H_x, tol));
  const ReportJacobians r = derive_report_jacobians(fn, ref);
  EXPECT_TRUE(r.R_x.isApprox(C_x, tol)) << r.R_x;
  EXPECT_TRUE(r.R_hat_xhat.isApprox(MatrixXd(I), tol)) << r.R_hat_xhat;
}

// error_rate(): at x = x̄ ⊕ δ the rate of the error state is, to first order, δω − [ω̄×] δθ in
// the attitude block (the left perturbation q = δq(δθ) ⊗ q̄, q̇ ↔ q(t+h) = δq(hω) ⊗ q(t)),
// checked against a finite difference of the flow over h = 1e-6 s: truncation ≈ h|ω|²|δθ| and
// rounding ≈ 1e-16/h, both below 1e-7 of |e|; bound 1e-6 relative.
TEST(ClosedLoopFunctions, ErrorRateIsTheRateOfTheErrorState) {
  StateLayout l;
  l.add_attitude("q");
  const Quat<double> q_bar = quat_normalized(Quat<double>(0.2, 0.1, -0.3, 0.9));
  const Vector3d w_bar(0.3, -0.2, 0.5), w(0.31, -0.18, 0.52);
  const Vector3d dtheta(1e-3, -2e-3, 5e-4);
  const VectorXd x_bar = q_bar;
  const VectorXd x = l.plus(x_bar, VectorXd(dtheta));
  const double h = 1e-6;
  const auto flow = [&](const VectorXd& q, const Vector3d& rate) {
    return VectorXd(quat_multiply(delta_quat(Vector3d(h * rate)), Quat<double>(q)));
  };
  const VectorXd fd = (l.minus(flow(x, w), flow(x_bar, w_bar)) - l.minus(x, x_bar)) / h;
  const VectorXd e = error_rate<double>(l, x, w, x_bar, w_bar);
  EXPECT_LT((e - fd).norm(), 1e-6 * e.norm()) << e.transpose() << " vs " << fd.transpose();
}

}  // namespace
}  // namespace lincov_mc::core
