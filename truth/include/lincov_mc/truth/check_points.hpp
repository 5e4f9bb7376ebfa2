#pragma once

/// @file
/// Random check points of the truth-model Jacobian checks (the ONE copy, used by
/// check_truth_jacobians() and by tests/truth): a seeded random source with its own mapping to
/// uniform numbers (never rand(), std::normal_distribution or Eigen::Random), and points along
/// rendezvous conditions — attitudes anywhere on S³, body rates up to 10 deg/s, relative ranges
/// 0.5 m – 20 km log-uniform, altitudes 300–800 km, parameter errors zero at every 4th point
/// (the reference) and nonzero (small, or large 0.3 per component) at the others.

#include <Eigen/Core>
#include <cmath>

#include "lincov_mc/core/check_points.hpp"
#include "lincov_mc/core/rotation.hpp"
#include "lincov_mc/core/state_layout.hpp"
#include "lincov_mc/truth/aero.hpp"
#include "lincov_mc/truth/sensors.hpp"

namespace lincov_mc::truth::checks {

using core::check_points::kDeg;
using core::check_points::kPi;
/// Number of random points per Jacobian in the tests (the brief asks for at least 20).
inline constexpr int kPoints = 40;
/// Relative tolerance of every truth Jacobian check (core::compare_jacobians' norm).
inline constexpr double kJacobianRelTol = 1e-8;

/// The seeded source of every Jacobian check (core/check_points.hpp).
using Rng = core::CheckPointRng;

/// (f, ε, b) of a ScaleMisalignBias with the reference (zero) at every 4th point; b scaled by
/// b_scale.
inline Eigen::VectorXd random_smb(Rng& rng, int k, double f_small, double eps_small,
                                  double b_scale) {
  Eigen::VectorXd p(9);
  p << rng.parameter(k, f_small), rng.parameter(k, eps_small), b_scale * rng.parameter(k, 1.0);
  return p;
}

/// Random aero parameters p_aero (Eqs. 61–62): zero at every 4th point (the reference),
/// otherwise typical 3σ-sized errors, and large ones at every 4th + 3.
inline Eigen::VectorXd random_p_aero(Rng& rng, int k) {
  Eigen::VectorXd p(AeroParams<double>::kSize);
  const double s = (k % 4 == 0) ? 0.0 : 1.0;
  p << s * rng.uniform(-0.2, 0.2), s * rng.uniform(-0.2, 0.2), rng.parameter(k, 0.05),
      rng.parameter(k, 0.02), rng.parameter(k, 0.05);
  return p;
}

/// Random atmosphere parameters p_atm (zero at every 4th point).
inline Eigen::Vector2d random_p_atm(Rng& rng, int k) {
  const double s = (k % 4 == 0) ? 0.0 : 1.0;
  return Eigen::Vector2d(s * rng.uniform(-0.3, 0.3), s * rng.uniform(-0.5, 0.5));
}

/// A random aero model: C̄d 2.0–2.4, Ā 2–30 m², R̄_cp within ±1 m per axis.
inline AeroModel random_aero_model(Rng& rng) {
  AeroModel m;
  m.cd = rng.uniform(2.0, 2.4);
  m.area = rng.uniform(2.0, 30.0);
  m.r_cp_b = rng.box(1.0);
  return m;
}

/// A random positive-definite inertia with products of inertia [kg m²].
inline Eigen::Matrix3d random_inertia(Rng& rng) {
  const Eigen::Matrix3d R = core::quat_to_dcm(Eigen::Vector4d(rng.quaternion()));
  const Eigen::Vector3d moments(rng.uniform(500.0, 3000.0), rng.uniform(500.0, 3000.0),
                                rng.uniform(500.0, 3000.0));
  return R * moments.asDiagonal() * R.transpose();
}

/// Input layout of the impulsive Δv model: (dv_com, θ_c, p_dv, w).
inline core::StateLayout dv_input_layout() {
  core::StateLayout in;
  in.add_vector("dv_com", 3).add_attitude("theta_c").add_vector("p_dv", 9).add_vector("w", 3);
  return in;
}

/// A random impulsive-Δv point (Δv_com 1 mm/s – 5 m/s log-uniform, any attitude, p_dv, w).
inline Eigen::VectorXd random_dv_point(Rng& rng, int k) {
  Eigen::VectorXd x(19);
  const Eigen::Vector3d w = (k % 4 == 0) ? Eigen::Vector3d::Zero() : rng.box(1e-3);
  x << rng.log_uniform(1e-3, 5.0) * rng.unit_vector(), rng.quaternion(),
      random_smb(rng, k, 0.01, 1e-3, 1e-2), w;
  return x;
}

/// A tracking geometry: random attitudes, mount and feature; the chaser placed so that the
/// feature is seen at |l| (log-uniform 0.5 m – 20 km) within ±11° of the boresight.
struct CameraPoint {
  Eigen::VectorXd x;  ///< (r_o, q_o, r_c, q_c, R_featr_o, ε_optrk): 3+4+3+4+3+3 = 20
  OpticalCameraMount mount;
};

/// The chaser position from which the feature R_featr (object axes) is seen by the camera at a
/// line of sight l of length log-uniform in 0.5 m – 20 km within ±11° of the boresight:
/// l = δT(ε) T̄_optrk_c d_c, d_c = T_c_i (r_o + T_o_iᵀ R_f − r_c) − R_optrk_c, solved for r_c.
inline Eigen::Vector3d chaser_position_seeing(
    Rng& rng, const Eigen::Vector3d& r_o, const Eigen::Vector4d& q_o, const Eigen::Vector4d& q_c,
    const Eigen::Vector3d& featr, const Eigen::Vector3d& eps, const OpticalCameraMount& mount) {
  const Eigen::Vector3d l =
      rng.log_uniform(0.5, 20e3) *
      Eigen::Vector3d(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), 1.0).normalized();
  const Eigen::Vector3d d_c = (core::delta_dcm(eps) * mount.T_optrk_c).transpose() * l;
  return r_o + core::quat_to_dcm(q_o).transpose() * featr -
         core::quat_to_dcm(q_c).transpose() * (d_c + mount.r_optrk_c);
}

/// A random optical-camera point (see CameraPoint).
inline CameraPoint random_camera_point(Rng& rng, int k) {
  CameraPoint p;
  p.mount.T_optrk_c = core::quat_to_dcm(Eigen::Vector4d(rng.quaternion()));
  p.mount.r_optrk_c = rng.uniform(0.5, 1.5) * rng.unit_vector();
  const Eigen::Vector3d r_o = rng.leo_position();
  const Eigen::Vector4d q_o = rng.quaternion();
  const Eigen::Vector4d q_c = rng.quaternion();
  const Eigen::Vector3d featr = (k % 4 == 0) ? Eigen::Vector3d::Zero() : rng.box(2.0);
  const Eigen::Vector3d eps = rng.parameter(k, 1e-3);
  const Eigen::Vector3d r_c = chaser_position_seeing(rng, r_o, q_o, q_c, featr, eps, p.mount);
  p.x.resize(20);
  p.x << r_o, q_o, r_c, q_c, featr, eps;
  return p;
}

/// Input layout of the optical-camera models: (r_o, θ_o, r_c, θ_c, R_featr, ε_optrk).
inline core::StateLayout camera_input_layout() {
  core::StateLayout in;
  in.add_vector("r_o", 3)
      .add_attitude("theta_o")
      .add_vector("r_c", 3)
      .add_attitude("theta_c")
      .add_vector("R_featr", 3)
      .add_vector("eps_optrk", 3);
  return in;
}

}  // namespace lincov_mc::truth::checks
