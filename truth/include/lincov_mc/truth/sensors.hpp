#pragma once

/// @file
/// Sensor models (Sec. III.C, Eqs. 74–80): strapdown gyro (Eq. 74), star camera (Eq. 76) and
/// optical tracking camera (Eqs. 78–79). Noise is passed in by the caller where it enters inside
/// a rotation (star camera ν); additive noise (gyro ARW η, camera ν_optrk) is added by the caller.
/// Derivations, and the paper's garbled equations: docs/models/truth.md.

#include <cmath>
#include <lincov_mc/truth/error_models.hpp>

namespace lincov_mc::truth {

/// 2-vector of scalar T (focal-plane coordinates).
template <typename T>
using Vec2 = Eigen::Matrix<T, 2, 1>;

// ---------------------------------------------------------------------------------------------
// Gyro (Eq. 74)
// ---------------------------------------------------------------------------------------------

/// Gyro output without noise (Eq. 74) [rad/s]:
///   ω̃_c = δT(ε_gyro) [I + Diag(f_gyro)] ω_c + b_gyro      (+ η_gyro, Eq. 75, by the caller).
/// @param omega_c true angular velocity of the chaser, chaser frame [rad/s]
template <typename T>
Vec3<T> gyro_rate_c(const Vec3<T>& omega_c, const ScaleMisalignBias<T>& p_gyro) {
  return scale_misalign(omega_c, p_gyro.f, p_gyro.eps, Vec3<T>(Vec3<T>::Zero())) + p_gyro.b;
}

/// Jacobians of gyro_rate_c().
template <typename T>
struct GyroJacobians {
  Mat3<T> J_meas_omega;  ///< δT(ε)[I + Diag(f)]
  Mat3N<T, 9> J_meas_p;  ///< (δT(ε) Diag(ω), δT(ε)[u×]J(ε), I), u = [I + Diag f] ω  (Eq. A2)
};

template <typename T>
GyroJacobians<T> gyro_rate_jacobians(const Vec3<T>& omega_c, const ScaleMisalignBias<T>& p_gyro) {
  const ScaleMisalignJacobians<T> J =
      scale_misalign_jacobians(omega_c, p_gyro.f, p_gyro.eps, Vec3<T>(Vec3<T>::Zero()));
  GyroJacobians<T> out;
  out.J_meas_omega = J.J_y_x;
  out.J_meas_p << J.J_y_f, J.J_y_eps, Mat3<T>::Identity();
  return out;
}

// ---------------------------------------------------------------------------------------------
// Star camera (Eq. 76)
// ---------------------------------------------------------------------------------------------

/// Star-camera attitude measurement (Eq. 76):
///   q̃_sc_i = δq(ν) ⊗ δq(ε_sc) ⊗ q̄_sc_c ⊗ q_c_i.
/// @param q_c_i chaser attitude
/// @param q_sc_c_nominal nominal mounting q̄_sc_c of the star camera in the chaser frame
/// @param eps_sc alignment error ε_starcam [rad]
/// @param nu measurement noise ν_starcam (Eq. 77) [rad]
template <typename T>
Quat<T> star_camera_quat(const Quat<T>& q_c_i, const Eigen::Vector4d& q_sc_c_nominal,
                         const Vec3<T>& eps_sc, const Vec3<T>& nu) {
  const Quat<T> q_sc_i = core::quat_multiply(Quat<T>(q_sc_c_nominal.cast<T>()), q_c_i);
  return core::quat_multiply(core::delta_quat(nu),
                             core::quat_multiply(core::delta_quat(eps_sc), q_sc_i));
}

/// Jacobians of star_camera_quat() in error coordinates: input q_c_i = δq(δθ_c) ⊗ q̄_c_i, output
/// q̃ = δq(δφ) ⊗ q̃̄ (δφ in star-camera axes).
template <typename T>
struct StarCameraJacobians {
  Mat3<T> J_meas_theta;  ///< δT(ν) δT(ε) T̄_sc_c  (Eq. A10: T̂_starcam_c at ν = ε = 0)
  Mat3<T> J_meas_eps;    ///< δT(ν) J(−ε)          (Eq. A10: I at ν = ε = 0)
  Mat3<T> J_meas_nu;     ///< J(−ν)
};

/// Uses q_a ⊗ δq(x) ⊗ q_a* = δq(T(q_a) x) and δq(ε + dε) = δq(J(−ε) dε) ⊗ δq(ε).
template <typename T>
StarCameraJacobians<T> star_camera_jacobians(const Quat<T>& /*q_c_i*/,
                                             const Eigen::Vector4d& q_sc_c_nominal,
                                             const Vec3<T>& eps_sc, const Vec3<T>& nu) {
  const Mat3<T> dT_nu = core::delta_dcm(nu);
  const Mat3<T> T_sc_c = core::quat_to_dcm(Quat<T>(q_sc_c_nominal.cast<T>()));
  StarCameraJacobians<T> J;
  J.J_meas_theta = dT_nu * core::delta_dcm(eps_sc) * T_sc_c;
  J.J_meas_eps = dT_nu * core::delta_dcm_right_jacobian(Vec3<T>(-eps_sc));
  J.J_meas_nu = core::delta_dcm_right_jacobian(Vec3<T>(-nu));
  return J;
}

// ---------------------------------------------------------------------------------------------
// Optical tracking camera (Eqs. 78–79)
// ---------------------------------------------------------------------------------------------

/// Nominal mounting of the optical tracking camera on the chaser.
struct OpticalCameraMount {
  Eigen::Matrix3d T_optrk_c = Eigen::Matrix3d::Identity();  ///< T̄_optrk_c, chaser → camera
  Eigen::Vector3d r_optrk_c = Eigen::Vector3d::Zero();      ///< R_optrk_c, from chaser c.m. [m]
};

/// Line of sight from the camera to the feature, camera frame (Eq. 79) [m]:
///   l = δT(ε_optrk) T̄_optrk_c { T(q_c_i) [r_o_i + T(q_o_i)ᵀ R_featr_o] − [T(q_c_i) r_c_i
///       + R_optrk_c] }
/// = δT(ε) T̄_optrk_c (feature position − camera position, in chaser axes): the feature is at
/// r_o_i + T_o_iᵀ R_featr_o and the camera at r_c_i + T_c_iᵀ R_optrk_c (inertial).
/// @param r_featr_o feature position from the object c.m., object frame, including its knowledge
///        error: R_featr_o = R̄_featr_o + δR_featr_o [m]
template <typename T>
Vec3<T> optical_line_of_sight(const Vec3<T>& r_o_i, const Quat<T>& q_o_i, const Vec3<T>& r_c_i,
                              const Quat<T>& q_c_i, const Vec3<T>& r_featr_o,
                              const Vec3<T>& eps_optrk, const OpticalCameraMount& mount) {
  const Mat3<T> T_c_i = core::quat_to_dcm(q_c_i);
  const Mat3<T> T_o_i = core::quat_to_dcm(q_o_i);
  const Vec3<T> d_c =
      T_c_i * (r_o_i + T_o_i.transpose() * r_featr_o - r_c_i) - mount.r_optrk_c.cast<T>();
  return core::delta_dcm(eps_optrk) * (mount.T_optrk_c.cast<T>() * d_c);
}

/// Focal-plane coordinates (Eq. 78, without ν_optrk): z = (l_x/l_z, l_y/l_z) [-]; the boresight
/// is the camera frame's +z axis (unit focal length; z are tangents of the off-boresight angles).
/// @pre l_z ≠ 0 (the feature is in front of, or behind, the focal plane, not in it).
template <typename T>
Vec2<T> focal_plane(const Vec3<T>& los) {
  return Vec2<T>(los(0) / los(2), los(1) / los(2));
}

/// ∂z/∂l = [[1/l_z, 0, −l_x/l_z²], [0, 1/l_z, −l_y/l_z²]] (Eq. A12).
template <typename T>
Eigen::Matrix<T, 2, 3> focal_plane_jacobian(const Vec3<T>& los) {
  Eigen::Matrix<T, 2, 3> J;
  const T inv_z = T(1) / los(2);
  J << inv_z, T(0), -los(0) * inv_z * inv_z,  //
      T(0), inv_z, -los(1) * inv_z * inv_z;
  return J;
}

/// Optical tracking camera measurement without noise (Eqs. 78–79) [-].
template <typename T>
Vec2<T> optical_camera_measurement(const Vec3<T>& r_o_i, const Quat<T>& q_o_i, const Vec3<T>& r_c_i,
                                   const Quat<T>& q_c_i, const Vec3<T>& r_featr_o,
                                   const Vec3<T>& eps_optrk, const OpticalCameraMount& mount) {
  return focal_plane(
      optical_line_of_sight(r_o_i, q_o_i, r_c_i, q_c_i, r_featr_o, eps_optrk, mount));
}

/// Jacobians of a camera output (rows = 3 for l, 2 for z) in error coordinates
/// (q_o_i = δq(δθ_o) ⊗ q̄_o_i, q_c_i = δq(δθ_c) ⊗ q̄_c_i).
template <typename T, int Rows>
struct OpticalCameraJacobians {
  Eigen::Matrix<T, Rows, 3> J_meas_ro;       ///< ∂/∂r_o_i
  Eigen::Matrix<T, Rows, 3> J_meas_theta_o;  ///< ∂/∂δθ_o
  Eigen::Matrix<T, Rows, 3> J_meas_rc;       ///< ∂/∂r_c_i
  Eigen::Matrix<T, Rows, 3> J_meas_theta_c;  ///< ∂/∂δθ_c
  Eigen::Matrix<T, Rows, 3> J_meas_eps;      ///< ∂/∂ε_optrk
  Eigen::Matrix<T, Rows, 3> J_meas_featr;    ///< ∂/∂δR_featr_o
};

/// Line-of-sight Jacobians (Eq. A13, re-derived), with M = δT(ε) T̄_optrk_c,
/// w = T_c_i (r_o_i + T_o_iᵀ R_featr_o − r_c_i) (feature from chaser c.m., chaser axes):
///   J_ro = M T_c_i;  J_rc = −M T_c_i;  J_theta_o = −M T_c_i T_o_iᵀ [R_featr_o×];
///   J_theta_c = M [w×];  J_eps = δT(ε) [s×] J(ε), s = T̄_optrk_c d_c ([l×] at ε = 0);
///   J_featr = M T_c_i T_o_iᵀ.
template <typename T>
OpticalCameraJacobians<T, 3> optical_line_of_sight_jacobians(
    const Vec3<T>& r_o_i, const Quat<T>& q_o_i, const Vec3<T>& r_c_i, const Quat<T>& q_c_i,
    const Vec3<T>& r_featr_o, const Vec3<T>& eps_optrk, const OpticalCameraMount& mount) {
  const Mat3<T> T_c_i = core::quat_to_dcm(q_c_i);
  const Mat3<T> T_o_i = core::quat_to_dcm(q_o_i);
  const Mat3<T> dT = core::delta_dcm(eps_optrk);
  const Mat3<T> M = dT * mount.T_optrk_c.cast<T>();
  const Vec3<T> w = T_c_i * (r_o_i + T_o_i.transpose() * r_featr_o - r_c_i);
  const Vec3<T> s = mount.T_optrk_c.cast<T>() * (w - mount.r_optrk_c.cast<T>());
  const Mat3<T> M_T_c_i = M * T_c_i;
  const Mat3<T> M_T_c_o = M_T_c_i * T_o_i.transpose();
  OpticalCameraJacobians<T, 3> J;
  J.J_meas_ro = M_T_c_i;
  J.J_meas_rc = -M_T_c_i;
  J.J_meas_theta_o = -M_T_c_o * core::cross_matrix(r_featr_o);
  J.J_meas_theta_c = M * core::cross_matrix(w);
  J.J_meas_eps = dT * core::cross_matrix(s) * core::delta_dcm_right_jacobian(eps_optrk);
  J.J_meas_featr = M_T_c_o;
  return J;
}

/// Focal-plane Jacobians (Eq. A12): ∂z/∂l times each line-of-sight Jacobian.
template <typename T>
OpticalCameraJacobians<T, 2> optical_camera_jacobians(const Vec3<T>& r_o_i, const Quat<T>& q_o_i,
                                                      const Vec3<T>& r_c_i, const Quat<T>& q_c_i,
                                                      const Vec3<T>& r_featr_o,
                                                      const Vec3<T>& eps_optrk,
                                                      const OpticalCameraMount& mount) {
  const Vec3<T> los =
      optical_line_of_sight(r_o_i, q_o_i, r_c_i, q_c_i, r_featr_o, eps_optrk, mount);
  const Eigen::Matrix<T, 2, 3> J_z_l = focal_plane_jacobian(los);
  const OpticalCameraJacobians<T, 3> J_l =
      optical_line_of_sight_jacobians(r_o_i, q_o_i, r_c_i, q_c_i, r_featr_o, eps_optrk, mount);
  OpticalCameraJacobians<T, 2> J;
  J.J_meas_ro = J_z_l * J_l.J_meas_ro;
  J.J_meas_theta_o = J_z_l * J_l.J_meas_theta_o;
  J.J_meas_rc = J_z_l * J_l.J_meas_rc;
  J.J_meas_theta_c = J_z_l * J_l.J_meas_theta_c;
  J.J_meas_eps = J_z_l * J_l.J_meas_eps;
  J.J_meas_featr = J_z_l * J_l.J_meas_featr;
  return J;
}

extern template Vec3<double> gyro_rate_c<double>(const Vec3<double>&,
                                                 const ScaleMisalignBias<double>&);
extern template GyroJacobians<double> gyro_rate_jacobians<double>(const Vec3<double>&,
                                                                  const ScaleMisalignBias<double>&);
extern template Quat<double> star_camera_quat<double>(const Quat<double>&, const Eigen::Vector4d&,
                                                      const Vec3<double>&, const Vec3<double>&);
extern template StarCameraJacobians<double> star_camera_jacobians<double>(const Quat<double>&,
                                                                          const Eigen::Vector4d&,
                                                                          const Vec3<double>&,
                                                                          const Vec3<double>&);
extern template Vec3<double> optical_line_of_sight<double>(const Vec3<double>&, const Quat<double>&,
                                                           const Vec3<double>&, const Quat<double>&,
                                                           const Vec3<double>&, const Vec3<double>&,
                                                           const OpticalCameraMount&);
extern template Vec2<double> focal_plane<double>(const Vec3<double>&);
extern template Eigen::Matrix<double, 2, 3> focal_plane_jacobian<double>(const Vec3<double>&);
extern template Vec2<double> optical_camera_measurement<double>(
    const Vec3<double>&, const Quat<double>&, const Vec3<double>&, const Quat<double>&,
    const Vec3<double>&, const Vec3<double>&, const OpticalCameraMount&);
extern template OpticalCameraJacobians<double, 3> optical_line_of_sight_jacobians<double>(
    const Vec3<double>&, const Quat<double>&, const Vec3<double>&, const Quat<double>&,
    const Vec3<double>&, const Vec3<double>&, const OpticalCameraMount&);
extern template OpticalCameraJacobians<double, 2> optical_camera_jacobians<double>(
    const Vec3<double>&, const Quat<double>&, const Vec3<double>&, const Quat<double>&,
    const Vec3<double>&, const Vec3<double>&, const OpticalCameraMount&);

}  // namespace lincov_mc::truth
