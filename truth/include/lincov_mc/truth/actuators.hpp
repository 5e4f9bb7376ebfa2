#pragma once

/// @file
/// Actuator models (Sec. III.B, Eqs. 68–73): momentum-wheel torque (Eq. 70) and impulsive Δv
/// (Eq. 71), each with scale-factor f, misalignment ε and bias b (ScaleMisalignBias, 9 parameters
/// ordered (f, ε, b)). Derivations: docs/models/truth.md.

#include <cmath>
#include <lincov_mc/truth/error_models.hpp>

namespace lincov_mc::truth {

/// Wheel torque, chaser body frame (Eq. 70) [N m]:
///   T_wheel_c = δT(ε_torque) [I + Diag(f_torque)] T_com_c + b_torque.
/// The white noise w_torque (Eq. 72) is additive and is added by the caller (Jacobian I).
/// @param torque_com_c commanded torque T̂_com, chaser frame [N m]
template <typename T>
Vec3<T> wheel_torque_c(const Vec3<T>& torque_com_c, const ScaleMisalignBias<T>& p_torque) {
  return scale_misalign(torque_com_c, p_torque.f, p_torque.eps, Vec3<T>(Vec3<T>::Zero())) +
         p_torque.b;
}

/// Jacobians of wheel_torque_c().
template <typename T>
struct WheelTorqueJacobians {
  Mat3<T> J_torque_com;    ///< δT(ε)[I + Diag(f)]
  Mat3N<T, 9> J_torque_p;  ///< (δT(ε) Diag(T_com), δT(ε)[u×]J(ε), I), u = [I + Diag f] T_com
};

template <typename T>
WheelTorqueJacobians<T> wheel_torque_jacobians(const Vec3<T>& torque_com_c,
                                               const ScaleMisalignBias<T>& p_torque) {
  const ScaleMisalignJacobians<T> J =
      scale_misalign_jacobians(torque_com_c, p_torque.f, p_torque.eps, Vec3<T>(Vec3<T>::Zero()));
  WheelTorqueJacobians<T> out;
  out.J_torque_com = J.J_y_x;
  out.J_torque_p << J.J_y_f, J.J_y_eps, Mat3<T>::Identity();
  return out;
}

/// Applied impulsive Δv, inertial frame (Eq. 71) [m/s]:
///   Δv_i = T(q_c_i)ᵀ δT(ε_Δv) {[I + Diag(f_Δv)] Δv_com_c + b_Δv + Δw_Δv}.
/// The paper writes T(q_i^c) = T(q_c^i)ᵀ (chaser frame → inertial). The execution noise Δw_Δv
/// (Eq. 73) sits inside the rotation, so it is an argument; its Jacobian equals J_dv_p's b block.
/// @param dv_com_c commanded Δv, chaser frame [m/s]
/// @param q_c_i chaser attitude
/// @param noise_c execution noise Δw_Δv, chaser (thruster) frame [m/s]
template <typename T>
Vec3<T> impulsive_dv_i(const Vec3<T>& dv_com_c, const Quat<T>& q_c_i,
                       const ScaleMisalignBias<T>& p_dv, const Vec3<T>& noise_c) {
  const Vec3<T> dv_c = scale_misalign(dv_com_c, p_dv.f, p_dv.eps, Vec3<T>(p_dv.b + noise_c));
  return core::quat_to_dcm(q_c_i).transpose() * dv_c;
}

/// Jacobians of impulsive_dv_i() in error coordinates (q_c_i = δq(δθ_c) ⊗ q̄_c_i).
template <typename T>
struct ImpulsiveDvJacobians {
  Mat3<T> J_dv_com;    ///< T_c_iᵀ δT(ε)[I + Diag(f)]
  Mat3<T> J_dv_theta;  ///< −T_c_iᵀ [Δv_c×]   (Eq. A16's ∂Δv_act/∂θ_c)
  Mat3N<T, 9> J_dv_p;  ///< T_c_iᵀ (δT(ε) Diag(Δv_com), δT(ε)[u×]J(ε), δT(ε))  (Eq. A17)
  Mat3<T> J_dv_noise;  ///< T_c_iᵀ δT(ε)
};

/// Tᵀ = T̄ᵀ δT(δθ)ᵀ ≈ T̄ᵀ (I + [δθ×]), so ∂Δv_i/∂δθ = −T̄ᵀ [Δv_c×] with Δv_c = δT(ε) u,
/// u = [I + Diag(f)] Δv_com + b + Δw.
template <typename T>
ImpulsiveDvJacobians<T> impulsive_dv_jacobians(const Vec3<T>& dv_com_c, const Quat<T>& q_c_i,
                                               const ScaleMisalignBias<T>& p_dv,
                                               const Vec3<T>& noise_c) {
  const Vec3<T> b_in = p_dv.b + noise_c;
  const Vec3<T> dv_c = scale_misalign(dv_com_c, p_dv.f, p_dv.eps, b_in);
  const ScaleMisalignJacobians<T> J = scale_misalign_jacobians(dv_com_c, p_dv.f, p_dv.eps, b_in);
  const Mat3<T> T_i_c = core::quat_to_dcm(q_c_i).transpose();
  ImpulsiveDvJacobians<T> out;
  out.J_dv_com = T_i_c * J.J_y_x;
  out.J_dv_theta = -T_i_c * core::cross_matrix(dv_c);
  out.J_dv_p << T_i_c * J.J_y_f, T_i_c * J.J_y_eps, T_i_c * J.J_y_b;
  out.J_dv_noise = T_i_c * J.J_y_b;
  return out;
}

extern template Vec3<double> wheel_torque_c<double>(const Vec3<double>&,
                                                    const ScaleMisalignBias<double>&);
extern template WheelTorqueJacobians<double> wheel_torque_jacobians<double>(
    const Vec3<double>&, const ScaleMisalignBias<double>&);
extern template Vec3<double> impulsive_dv_i<double>(const Vec3<double>&, const Quat<double>&,
                                                    const ScaleMisalignBias<double>&,
                                                    const Vec3<double>&);
extern template ImpulsiveDvJacobians<double> impulsive_dv_jacobians<double>(
    const Vec3<double>&, const Quat<double>&, const ScaleMisalignBias<double>&,
    const Vec3<double>&);

}  // namespace lincov_mc::truth
