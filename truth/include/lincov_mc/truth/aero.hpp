#pragma once

/// @file
/// Drag force and aerodynamic torque (Sec. III.A, Eqs. 48, 52, 61–67):
///
///   v_rel = v_i − ω_E × r_i                          (atmosphere co-rotating with the Earth)
///   F_i   = −½ ρ C̄d (1 + b_cd) Ā (1 + b_A) |v_rel| v_rel                 [N]
///   R_cp_b = δT(ε_cp) {[I + Diag(f_cp)] R̄_cp_b + b_cp}                   (Eq. 67) [m]
///   T_aero_b = R_cp_b × T(q_b_i) F_i                                       (Eq. 66) [N m]
///
/// b_cd and b_A are relative errors; p_aero = (b_cd, b_A, f_cp, ε_cp, b_cp) (Eqs. 61–62, 11
/// parameters); p_atm = (b_hs, b_ρ0) (atmosphere.hpp). Unmodelled accelerations w_aero (Eqs. 63–65)
/// are added by the caller. Derivations: docs/models/truth.md.

#include <cmath>
#include <lincov_mc/truth/atmosphere.hpp>

namespace lincov_mc::truth {

/// Nominal aerodynamic properties of one vehicle.
struct AeroModel {
  double cd = 2.2;                                          ///< drag coefficient C̄d [-]
  double area = 10.0;                                       ///< reference area Ā [m²]
  Eigen::Vector3d r_cp_b = Eigen::Vector3d(0.1, 0.0, 0.0);  ///< R̄_cp, from the c.m., body [m]
};

/// p_aero = (b_cd, b_A, f_cp, ε_cp, b_cp) (Eqs. 61–62).
template <typename T>
struct AeroParams {
  static constexpr int kSize = 11;
  static constexpr int kBcd = 0;
  static constexpr int kBarea = 1;
  static constexpr int kFcp = 2;
  static constexpr int kEpsCp = 5;
  static constexpr int kBcp = 8;
  T b_cd = T(0);                     ///< relative drag-coefficient error [-]
  T b_area = T(0);                   ///< relative reference-area error [-]
  Vec3<T> f_cp = Vec3<T>::Zero();    ///< centre-of-pressure scale-factor errors [-]
  Vec3<T> eps_cp = Vec3<T>::Zero();  ///< centre-of-pressure direction error [rad]
  Vec3<T> b_cp = Vec3<T>::Zero();    ///< centre-of-pressure offset error, body [m]

  template <typename Derived>
  static AeroParams from_vector(const Eigen::MatrixBase<Derived>& p) {
    AeroParams a;
    a.b_cd = p(kBcd);
    a.b_area = p(kBarea);
    a.f_cp = p.template segment<3>(kFcp);
    a.eps_cp = p.template segment<3>(kEpsCp);
    a.b_cp = p.template segment<3>(kBcp);
    return a;
  }
};

/// Velocity relative to the co-rotating atmosphere, v_rel = v_i − ω_E e_z × r_i [m/s].
template <typename T>
Vec3<T> relative_velocity_i(const Vec3<T>& r_i, const Vec3<T>& v_i, const AtmosphereModel& atm) {
  Vec3<T> v_rel = v_i;
  v_rel(0) += atm.earth_rate * r_i(1);
  v_rel(1) -= atm.earth_rate * r_i(0);
  return v_rel;
}

/// Drag force, inertial frame [N].
/// @pre v_rel ≠ 0.
template <typename T>
Vec3<T> drag_force_i(const Vec3<T>& r_i, const Vec3<T>& v_i, const AeroParams<T>& p_aero,
                     const AtmosphereParams<T>& p_atm, const AeroModel& aero,
                     const AtmosphereModel& atm) {
  using std::sqrt;
  const T rho = atmosphere_density(r_i, p_atm, atm);
  const Vec3<T> v_rel = relative_velocity_i(r_i, v_i, atm);
  const T k = T(0.5 * aero.cd * aero.area) * (T(1) + p_aero.b_cd) * (T(1) + p_aero.b_area);
  return (-k * rho * sqrt(v_rel.squaredNorm())) * v_rel;
}

/// Jacobians of drag_force_i().
template <typename T>
struct DragForceJacobians {
  Mat3<T> J_force_r;                                  ///< ∂F_i/∂r_i [N/m]
  Mat3<T> J_force_v;                                  ///< ∂F_i/∂v_i [N s/m]
  Mat3N<T, AeroParams<T>::kSize> J_force_paero;       ///< ∂F_i/∂p_aero (cp columns zero) [N]
  Mat3N<T, AtmosphereParams<T>::kSize> J_force_patm;  ///< ∂F_i/∂p_atm [N]
};

/// With k = ½ C̄d (1 + b_cd) Ā (1 + b_A), G = |v_rel| I + v_rel v_relᵀ/|v_rel| = ∂(|v|v)/∂v:
///   J_force_v = −k ρ G;   J_force_r = F ∂ρ/∂r / ρ + k ρ G [ω_E×]  (∂v_rel/∂r = −[ω_E×]);
///   ∂F/∂b_cd = F/(1 + b_cd);  ∂F/∂b_A = F/(1 + b_A);  ∂F/∂p_atm = F ∂ρ/∂p_atm / ρ
/// (each quotient evaluated as the product it stands for, never by division).
template <typename T>
DragForceJacobians<T> drag_force_jacobians(const Vec3<T>& r_i, const Vec3<T>& v_i,
                                           const AeroParams<T>& p_aero,
                                           const AtmosphereParams<T>& p_atm, const AeroModel& aero,
                                           const AtmosphereModel& atm) {
  using std::sqrt;
  const T rho = atmosphere_density(r_i, p_atm, atm);
  const AtmosphereJacobians<T> J_rho = atmosphere_density_jacobians(r_i, p_atm, atm);
  const Vec3<T> v_rel = relative_velocity_i(r_i, v_i, atm);
  const T speed = sqrt(v_rel.squaredNorm());
  const T k = T(0.5 * aero.cd * aero.area) * (T(1) + p_aero.b_cd) * (T(1) + p_aero.b_area);
  // F/ρ, F/(1 + b_cd) and F/(1 + b_A) formed without dividing (ρ underflows far above h0).
  const Vec3<T> force_per_rho = (-k * speed) * v_rel;
  // F / ((1 + b_cd)(1 + b_A))
  const Vec3<T> force_per_bias = (-T(0.5 * aero.cd * aero.area) * rho * speed) * v_rel;
  const Mat3<T> G = speed * Mat3<T>::Identity() + (v_rel * v_rel.transpose()) / speed;
  Vec3<T> omega_e = Vec3<T>::Zero();
  omega_e(2) = T(atm.earth_rate);
  DragForceJacobians<T> J;
  J.J_force_v = (-k * rho) * G;
  J.J_force_r = force_per_rho * J_rho.J_rho_r + (k * rho) * G * core::cross_matrix(omega_e);
  J.J_force_paero.setZero();
  J.J_force_paero.col(AeroParams<T>::kBcd) = (T(1) + p_aero.b_area) * force_per_bias;
  J.J_force_paero.col(AeroParams<T>::kBarea) = (T(1) + p_aero.b_cd) * force_per_bias;
  J.J_force_patm = force_per_rho * J_rho.J_rho_patm;
  return J;
}

/// Centre of pressure from the centre of mass, body frame (Eq. 67) [m].
template <typename T>
Vec3<T> center_of_pressure_b(const AeroParams<T>& p_aero, const AeroModel& aero) {
  return scale_misalign(Vec3<T>(aero.r_cp_b.cast<T>()), p_aero.f_cp, p_aero.eps_cp, p_aero.b_cp);
}

/// ∂R_cp_b/∂p_aero (Eq. 67): columns (b_cd, b_A) zero, then δT(ε) Diag(R̄_cp), δT(ε)[u×]J(ε),
/// δT(ε), with u = [I + Diag(f_cp)] R̄_cp + b_cp [m].
template <typename T>
Mat3N<T, AeroParams<T>::kSize> center_of_pressure_jacobian(const AeroParams<T>& p_aero,
                                                           const AeroModel& aero) {
  const ScaleMisalignJacobians<T> J = scale_misalign_jacobians(
      Vec3<T>(aero.r_cp_b.cast<T>()), p_aero.f_cp, p_aero.eps_cp, p_aero.b_cp);
  Mat3N<T, AeroParams<T>::kSize> J_rcp_paero = Mat3N<T, AeroParams<T>::kSize>::Zero();
  J_rcp_paero.template block<3, 3>(0, AeroParams<T>::kFcp) = J.J_y_f;
  J_rcp_paero.template block<3, 3>(0, AeroParams<T>::kEpsCp) = J.J_y_eps;
  J_rcp_paero.template block<3, 3>(0, AeroParams<T>::kBcp) = J.J_y_b;
  return J_rcp_paero;
}

/// Aerodynamic torque (Eq. 66) from the drag force F_i = drag_force_i() and T_b_i = T(q_b_i),
/// both already formed (the truth rate needs F_i for the acceleration too) [N m].
template <typename T>
Vec3<T> aero_torque_b(const Vec3<T>& force_i, const Mat3<T>& T_b_i, const AeroParams<T>& p_aero,
                      const AeroModel& aero) {
  const Vec3<T> force_b = T_b_i * force_i;
  return center_of_pressure_b(p_aero, aero).cross(force_b);
}

/// Aerodynamic torque about the centre of mass, body frame (Eq. 66) [N m].
template <typename T>
Vec3<T> aero_torque_b(const Vec3<T>& r_i, const Vec3<T>& v_i, const Quat<T>& q_b_i,
                      const AeroParams<T>& p_aero, const AtmosphereParams<T>& p_atm,
                      const AeroModel& aero, const AtmosphereModel& atm) {
  return aero_torque_b(drag_force_i(r_i, v_i, p_aero, p_atm, aero, atm),
                       Mat3<T>(core::quat_to_dcm(q_b_i)), p_aero, aero);
}

/// Jacobians of aero_torque_b() in error coordinates (q_b_i = δq(δθ) ⊗ q̄_b_i).
template <typename T>
struct AeroTorqueJacobians {
  Mat3<T> J_torque_r;                                  ///< [N]
  Mat3<T> J_torque_v;                                  ///< [N s]
  Mat3<T> J_torque_theta;                              ///< [N m/rad]
  Mat3N<T, AeroParams<T>::kSize> J_torque_paero;       ///< [N m] per parameter unit
  Mat3N<T, AtmosphereParams<T>::kSize> J_torque_patm;  ///< [N m]
};

/// With F_b = T_b_i F_i and R = R_cp_b:
///   J_torque_{r,v,patm} = [R×] T_b_i J_force_{r,v,patm};
///   J_torque_theta = [R×][F_b×]       (F_b = δT(δθ) F̄_b ≈ F̄_b + [F̄_b×] δθ);
///   J_torque_paero = [R×] T_b_i J_force_paero − [F_b×] J_rcp_paero.
template <typename T>
AeroTorqueJacobians<T> aero_torque_jacobians(const Vec3<T>& r_i, const Vec3<T>& v_i,
                                             const Quat<T>& q_b_i, const AeroParams<T>& p_aero,
                                             const AtmosphereParams<T>& p_atm,
                                             const AeroModel& aero, const AtmosphereModel& atm) {
  const Mat3<T> T_b_i = core::quat_to_dcm(q_b_i);
  const Vec3<T> force_b = T_b_i * drag_force_i(r_i, v_i, p_aero, p_atm, aero, atm);
  const DragForceJacobians<T> J_f = drag_force_jacobians(r_i, v_i, p_aero, p_atm, aero, atm);
  const Mat3<T> R_x = core::cross_matrix(center_of_pressure_b(p_aero, aero));
  const Mat3<T> F_x = core::cross_matrix(force_b);
  const Mat3<T> R_x_T = R_x * T_b_i;
  AeroTorqueJacobians<T> J;
  J.J_torque_r = R_x_T * J_f.J_force_r;
  J.J_torque_v = R_x_T * J_f.J_force_v;
  J.J_torque_theta = R_x * F_x;
  J.J_torque_paero = R_x_T * J_f.J_force_paero - F_x * center_of_pressure_jacobian(p_aero, aero);
  J.J_torque_patm = R_x_T * J_f.J_force_patm;
  return J;
}

extern template Vec3<double> relative_velocity_i<double>(const Vec3<double>&, const Vec3<double>&,
                                                         const AtmosphereModel&);
extern template Vec3<double> drag_force_i<double>(const Vec3<double>&, const Vec3<double>&,
                                                  const AeroParams<double>&,
                                                  const AtmosphereParams<double>&, const AeroModel&,
                                                  const AtmosphereModel&);
extern template DragForceJacobians<double> drag_force_jacobians<double>(
    const Vec3<double>&, const Vec3<double>&, const AeroParams<double>&,
    const AtmosphereParams<double>&, const AeroModel&, const AtmosphereModel&);
extern template Vec3<double> center_of_pressure_b<double>(const AeroParams<double>&,
                                                          const AeroModel&);
extern template Mat3N<double, 11> center_of_pressure_jacobian<double>(const AeroParams<double>&,
                                                                      const AeroModel&);
extern template Vec3<double> aero_torque_b<double>(const Vec3<double>&, const Vec3<double>&,
                                                   const Quat<double>&, const AeroParams<double>&,
                                                   const AtmosphereParams<double>&,
                                                   const AeroModel&, const AtmosphereModel&);
extern template AeroTorqueJacobians<double> aero_torque_jacobians<double>(
    const Vec3<double>&, const Vec3<double>&, const Quat<double>&, const AeroParams<double>&,
    const AtmosphereParams<double>&, const AeroModel&, const AtmosphereModel&);

}  // namespace lincov_mc::truth
