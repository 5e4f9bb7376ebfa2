#pragma once

/// @file
/// The assembled 6-DOF rendezvous truth model of Sec. III (Eqs. 43–80): the truth state of
/// Eqs. 43–46 (object and chaser position, velocity, attitude, rate; the 57 parameter states; 3
/// feature-position knowledge states per tracked feature) as a core::StateLayout, the full
/// continuous rate f(x, u, w) of Eqs. 47–56, the gyro output c(x) (Eq. 74), the star-camera and
/// optical-camera measurements h(x) (Eqs. 76, 78–79), the impulsive correction d(x, Δu) (Eqs. 57,
/// 71), and their hand-written Jacobians in the layout's error coordinates: F_x, F_u, the white-
/// noise input map G_w with its PSD, C_x, H_x, D_x, D_Δu, D_w.
///
/// Error coordinates (core/state_layout.hpp): vectors additive; attitudes q = δq(δθ) ⊗ q̄, δθ in
/// body axes. The continuous rate is returned in the *tangent* form (rate_tangent()): vector
/// blocks their time derivative, each attitude block the body rate ω, meaning
/// q(t + dt) = δq(ω dt) ⊗ q(t) (Eq. 49); rate() gives the value form with q̇ = ½ ω ⊗ q.
/// F_x is the matrix of d(δx)/dt = F_x δx + F_u δu + G_w w (derivation and its autodiff check:
/// docs/models/truth.md, "Assembled model").
///
/// f has no explicit time dependence (Eq. 2's t): the frame is inertial with the J2 axis along
/// inertial z, and the co-rotating atmosphere enters only through v_rel = v − ω_E × r.
///
/// Depends on core only (never on flight/); systems/ wires it to the flight software.

#include <Eigen/Core>
#include <Eigen/LU>
#include <string>
#include <vector>

#include "lincov_mc/core/rotation.hpp"
#include "lincov_mc/core/state_layout.hpp"
#include "lincov_mc/truth/actuators.hpp"
#include "lincov_mc/truth/aero.hpp"
#include "lincov_mc/truth/atmosphere.hpp"
#include "lincov_mc/truth/gravity.hpp"
#include "lincov_mc/truth/markov.hpp"
#include "lincov_mc/truth/rigid_body.hpp"
#include "lincov_mc/truth/sensors.hpp"

namespace lincov_mc::truth {

/// Steady-state 1σ and time constant of a group of first-order Markov parameters (Eq. 56).
struct MarkovStats {
  double sigma = 0.0;              ///< steady-state 1σ per component [unit]
  double tau_s = kRandomConstant;  ///< time constant [s]; kRandomConstant: a random constant
};

/// One vehicle of the truth model.
struct RendezvousVehicle {
  double mass_kg = 1.0;                                         ///< m [kg]
  Eigen::Matrix3d inertia_kg_m2 = Eigen::Matrix3d::Identity();  ///< I, body axes [kg m²]
  AeroModel aero;                                               ///< C̄d, Ā, R̄_cp
  double accel_psd_m2_per_s3 = 0.0;  ///< S_w_grav + S_w_aero per axis (Eqs. 59, 63–64) [m²/s³]
  Eigen::Matrix3d torque_psd_n2_m2_s = Eigen::Matrix3d::Zero();  ///< disturbance torque PSD
  MarkovStats b_cd, b_area, f_cp, eps_cp, b_cp;                  ///< p_aero (Eqs. 61–62)
};

/// One tracked feature (Eq. 79): its nominal position R̄_featr in object axes [m].
struct RendezvousFeature {
  std::string name;
  Eigen::Vector3d position_object_m = Eigen::Vector3d::Zero();
};

/// Every constant of the assembled truth model (SI, 1σ). The system fills it from its scenario
/// (systems::rendezvous_truth_options()); the truth model never sees a scenario.
struct RendezvousTruthOptions {
  GravityModel gravity;
  AtmosphereModel atmosphere;
  RendezvousVehicle object;
  RendezvousVehicle chaser;
  MarkovStats atm_b_hs, atm_b_rho0;                                   ///< p_atm
  MarkovStats gyro_f, gyro_eps, gyro_b;                               ///< p_gyro (Eq. 74)
  MarkovStats starcam_eps;                                            ///< p_starcam (Eq. 76)
  MarkovStats optrk_eps;                                              ///< p_optrk (Eq. 79)
  MarkovStats torque_f, torque_eps, torque_b;                         ///< p_torque (Eq. 70)
  MarkovStats dv_f, dv_eps, dv_b;                                     ///< p_Δv (Eq. 71)
  Eigen::Vector4d q_starcam_c = Eigen::Vector4d(0.0, 0.0, 0.0, 1.0);  ///< q̄_starcam^c
  double starcam_noise_sigma_rad = 0.0;  ///< ν_starcam per axis (Eq. 77)
  OpticalCameraMount camera;             ///< T̄_optrk^c, R_optrk^c
  double camera_noise_sigma_rad = 0.0;   ///< ν_optrk per focal-plane axis (Eq. 80)
  /// Tracked features; empty: the object's centre of mass (R_featr = 0, no knowledge states).
  std::vector<RendezvousFeature> features;
  double feature_knowledge_sigma_m = 0.0;  ///< δR_featr per axis (random constant) [m]
  double gyro_arw_psd_rad2_per_s = 0.0;    ///< S_η_gyro per axis (Eq. 75)
  double wheel_noise_psd_n2_m2_s = 0.0;    ///< S_w_torque per axis (Eq. 72)
  double dv_noise_sigma_m_per_s = 0.0;     ///< Δw_Δv per axis and burn (Eq. 73)
  /// Physics switches (tests): drag force and aerodynamic torque; gravity-gradient torque.
  bool aerodynamics = true;
  bool gravity_gradient_torque = true;
};

/// Error-state offsets of the blocks (value offsets = error offsets + 1 per attitude before).
struct RendezvousOffsets {
  int r_o, v_o, q_o, w_o, r_c, v_c, q_c, w_c;                           ///< vehicle blocks
  int gyro, starcam, optrk, torque, dv, atm, aero_o, aero_c, features;  ///< parameter groups
  int params;                                                           ///< first parameter
};

/// Continuous-time Jacobians along a point (error coordinates).
struct RendezvousContinuousJacobians {
  Eigen::MatrixXd F_x;      ///< ∂f/∂x, n×n (Eq. 22)
  Eigen::MatrixXd F_u;      ///< ∂f/∂T_com, n×3
  Eigen::MatrixXd G_w;      ///< ∂f/∂w, n×n_w (white-noise input map)
  Eigen::MatrixXd S_noise;  ///< PSD of w, n_w×n_w
  Eigen::MatrixXd S_w;      ///< G_w S_noise G_wᵀ, n×n: the process-noise PSD (Eq. 3)
};

/// Jacobians of the impulsive correction x⁺ = x ⊕ d(x, Δv_com, Δw) (d only in chaser.v).
struct RendezvousImpulseJacobians {
  Eigen::MatrixXd D_x;  ///< ∂d/∂x, n×n (Eq. 26; x⁺ ⊖ x̄⁺ = (I + D_x) δx + D_du δΔu + D_w Δw)
  Eigen::MatrixXd D_du;  ///< ∂d/∂Δv_com, n×3
  Eigen::MatrixXd D_w;   ///< ∂d/∂Δw_Δv, n×3
  Eigen::MatrixXd S_dw;  ///< Δw_Δv covariance, 3×3 (Eq. 73)
};

/// The assembled truth model. Cheap to copy; no state of its own.
class RendezvousTruth {
 public:
  explicit RendezvousTruth(RendezvousTruthOptions options);

  const RendezvousTruthOptions& options() const { return options_; }
  /// Truth layout (Eq. 43–46 + features), blocks in this order: object.{r, v, q, w},
  /// chaser.{r, v, q, w}, gyro.{f, eps, b}, starcam.eps, optrk.eps, torque.{f, eps, b},
  /// dv.{f, eps, b}, atm.{b_hs, b_rho0}, aero_o.{b_cd, b_area, f_cp, eps_cp, b_cp}, aero_c.{…},
  /// feature.<name> per tracked feature. 81 error states + 3 per feature.
  const core::StateLayout& layout() const { return layout_; }
  /// Layout of the white-noise input w: object.accel, object.torque, chaser.accel,
  /// chaser.torque, then one entry per parameter ("p", same order as the parameter states).
  const core::StateLayout& noise_layout() const { return noise_layout_; }
  const RendezvousOffsets& error_offsets() const { return err_; }
  const RendezvousOffsets& value_offsets() const { return val_; }
  /// Number of parameter states (57 + 3 per feature).
  int parameter_count() const { return static_cast<int>(param_tau_.size()); }
  /// Steady-state 1σ and τ of each parameter state, in layout order.
  const Eigen::VectorXd& parameter_sigma() const { return param_sigma_; }
  const Eigen::VectorXd& parameter_tau_s() const { return param_tau_; }
  /// Number of camera measurements per camera time (features, or 1 for centre tracking).
  int camera_targets() const;

  /// Tangent rate (file comment): vector blocks ẋ, attitude blocks ω (body). Length n.
  /// @param torque_com_c wheel torque command T̂_com^c [N m]
  /// @param w white-noise input, noise_layout() [m/s², N m, unit/s]
  template <typename T>
  VecX<T> rate_tangent(const VecX<T>& x, const Vec3<T>& torque_com_c, const VecX<T>& w) const;

  /// Value rate ẋ (Eqs. 47–56): q̇ = ½ ω ⊗ q for the attitudes. Length layout().size().
  template <typename T>
  VecX<T> rate(const VecX<T>& x, const Vec3<T>& torque_com_c, const VecX<T>& w) const;

  /// rate_tangent() into `xd`, which is resized only if its size differs (the Monte Carlo's
  /// step loop passes buffers of the right size: no heap allocation).
  template <typename T>
  void rate_tangent_into(const VecX<T>& x, const Vec3<T>& torque_com_c, const VecX<T>& w,
                         VecX<T>& xd) const;
  /// rate() into `xd`, with `tangent` as the buffer of the tangent rate (both resized only if
  /// their sizes differ). The same arithmetic as rate().
  template <typename T>
  void rate_into(const VecX<T>& x, const Vec3<T>& torque_com_c, const VecX<T>& w, VecX<T>& tangent,
                 VecX<T>& xd) const;

  /// Gyro output without noise (Eq. 74) [rad/s].
  template <typename T>
  Vec3<T> gyro(const VecX<T>& x) const;
  /// Star-camera quaternion q̃_starcam^i without noise (Eq. 76).
  template <typename T>
  Quat<T> star_camera(const VecX<T>& x) const;
  /// Focal-plane measurement of camera target k (feature k, or the centre) without noise
  /// (Eqs. 78–79). @pre the target is not in the focal plane (l_z ≠ 0).
  template <typename T>
  Vec2<T> optical_camera(const VecX<T>& x, int k) const;
  /// x⁺ = x with v_c += Δv_act^i(Δv_com^c, q_c, p_Δv, Δw) (Eqs. 57, 71).
  template <typename T>
  VecX<T> apply_impulse(const VecX<T>& x, const Vec3<T>& dv_com_c, const Vec3<T>& dw_c) const;

  /// Hand-written F_x, F_u, G_w, S_w at (x, T_com) (docs/models/truth.md, "Assembled model").
  RendezvousContinuousJacobians continuous_jacobians(const Eigen::VectorXd& x,
                                                     const Eigen::Vector3d& torque_com_c) const;
  /// C_x = ∂c/∂x, 3×n (Eqs. 74, A2); S_η = gyro_noise_psd().
  Eigen::MatrixXd gyro_jacobian(const Eigen::VectorXd& x) const;
  Eigen::Matrix3d gyro_noise_psd() const;
  /// H_x of the star camera, 3×n (Eqs. 76, A10), output error δφ: q̃ = δq(δφ) ⊗ q̃̄.
  Eigen::MatrixXd star_camera_jacobian(const Eigen::VectorXd& x) const;
  Eigen::Matrix3d star_camera_noise_covariance() const;
  /// H_x of camera target k, 2×n (Eqs. 78–79, A12–A13).
  Eigen::MatrixXd optical_camera_jacobian(const Eigen::VectorXd& x, int k) const;
  Eigen::Matrix2d optical_camera_noise_covariance() const;
  /// D_x, D_Δu, D_w at (x, Δv_com) with Δw = 0 (Eqs. 26, 71, A16–A17).
  RendezvousImpulseJacobians impulse_jacobians(const Eigen::VectorXd& x,
                                               const Eigen::Vector3d& dv_com_c) const;

 private:
  template <typename T>
  Vec3<T> featr(const VecX<T>& x, int k) const;

  RendezvousTruthOptions options_;
  core::StateLayout layout_;
  core::StateLayout noise_layout_;
  RendezvousOffsets err_{};
  RendezvousOffsets val_{};
  int noise_params_ = 0;  ///< offset of the parameter noises in w
  Eigen::VectorXd param_sigma_;
  Eigen::VectorXd param_tau_;
  Eigen::Matrix3d inv_inertia_o_;
  Eigen::Matrix3d inv_inertia_c_;
};

// --- implementation ---------------------------------------------------------------------------

template <typename T>
VecX<T> RendezvousTruth::rate_tangent(const VecX<T>& x, const Vec3<T>& torque_com_c,
                                      const VecX<T>& w) const {
  VecX<T> xd(layout_.error_size());
  rate_tangent_into(x, torque_com_c, w, xd);
  return xd;
}

template <typename T>
void RendezvousTruth::rate_tangent_into(const VecX<T>& x, const Vec3<T>& torque_com_c,
                                        const VecX<T>& w, VecX<T>& xd) const {
  const RendezvousOffsets& o = val_;
  const RendezvousOffsets& e = err_;
  const RendezvousTruthOptions& m = options_;
  if (xd.size() != layout_.error_size()) xd.resize(layout_.error_size());
  const AtmosphereParams<T> p_atm = AtmosphereParams<T>::from_vector(x.template segment<2>(o.atm));
  struct Body {
    int r, v, q, w, aero, er, ev, eq, ew, wa, wt;
    const RendezvousVehicle* vehicle;
    const Eigen::Matrix3d* inv_inertia;
  };
  const Body bodies[2] = {{o.r_o, o.v_o, o.q_o, o.w_o, o.aero_o, e.r_o, e.v_o, e.q_o, e.w_o, 0, 3,
                           &m.object, &inv_inertia_o_},
                          {o.r_c, o.v_c, o.q_c, o.w_c, o.aero_c, e.r_c, e.v_c, e.q_c, e.w_c, 6, 9,
                           &m.chaser, &inv_inertia_c_}};
  for (int b = 0; b < 2; ++b) {
    const Body& B = bodies[b];
    const Vec3<T> r = x.template segment<3>(B.r);
    const Vec3<T> v = x.template segment<3>(B.v);
    const Quat<T> q = x.template segment<4>(B.q);
    const Vec3<T> omega = x.template segment<3>(B.w);
    Vec3<T> accel = gravity_accel_i(r, m.gravity) + Vec3<T>(w.template segment<3>(B.wa));  // (48)
    Vec3<T> torque = w.template segment<3>(B.wt);
    // T_b_i and the drag force are formed once and shared by the force and the torques.
    const Mat3<T> T_b_i = core::quat_to_dcm(q);
    if (m.aerodynamics) {
      const AeroParams<T> p_aero = AeroParams<T>::from_vector(x.template segment<11>(B.aero));
      const Vec3<T> force_i = drag_force_i(r, v, p_aero, p_atm, B.vehicle->aero, m.atmosphere);
      accel += force_i / T(B.vehicle->mass_kg);
      torque += aero_torque_b(force_i, T_b_i, p_aero, B.vehicle->aero);  // (66)
    }
    if (m.gravity_gradient_torque) {
      torque += gravity_gradient_torque_b(r, T_b_i, B.vehicle->inertia_kg_m2, m.gravity.mu);
    }
    if (b == 1) {  // (54): wheel torque (70)
      torque += wheel_torque_c(torque_com_c,
                               ScaleMisalignBias<T>::from_vector(x.template segment<9>(o.torque)));
    }
    xd.template segment<3>(B.er) = v;      // (47, 51)
    xd.template segment<3>(B.ev) = accel;  // (48, 52)
    xd.template segment<3>(B.eq) = omega;  // (49, 53)
    xd.template segment<3>(B.ew) =
        euler_rate_b(omega, B.vehicle->inertia_kg_m2, *B.inv_inertia, torque);  // (50)
  }
  const int n_p = parameter_count();
  for (int i = 0; i < n_p; ++i) {  // (56)
    xd(e.params + i) = markov_rate(x(o.params + i), param_tau_(i)) + w(noise_params_ + i);
  }
}

template <typename T>
VecX<T> RendezvousTruth::rate(const VecX<T>& x, const Vec3<T>& torque_com_c,
                              const VecX<T>& w) const {
  VecX<T> tangent(layout_.error_size());
  VecX<T> xd(layout_.size());
  rate_into(x, torque_com_c, w, tangent, xd);
  return xd;
}

template <typename T>
void RendezvousTruth::rate_into(const VecX<T>& x, const Vec3<T>& torque_com_c, const VecX<T>& w,
                                VecX<T>& tangent, VecX<T>& xd) const {
  rate_tangent_into(x, torque_com_c, w, tangent);
  if (xd.size() != layout_.size()) xd.resize(layout_.size());
  for (const core::StateBlock& b : layout_.blocks()) {
    if (b.kind == core::BlockKind::kVector) {
      xd.segment(b.offset, b.size) = tangent.segment(b.error_offset, b.size);
    } else {
      xd.template segment<4>(b.offset) =
          core::quat_derivative(Quat<T>(x.template segment<4>(b.offset)),
                                Vec3<T>(tangent.template segment<3>(b.error_offset)));
    }
  }
}

template <typename T>
Vec3<T> RendezvousTruth::gyro(const VecX<T>& x) const {
  return gyro_rate_c(Vec3<T>(x.template segment<3>(val_.w_c)),
                     ScaleMisalignBias<T>::from_vector(x.template segment<9>(val_.gyro)));
}

template <typename T>
Quat<T> RendezvousTruth::star_camera(const VecX<T>& x) const {
  return star_camera_quat(Quat<T>(x.template segment<4>(val_.q_c)), options_.q_starcam_c,
                          Vec3<T>(x.template segment<3>(val_.starcam)), Vec3<T>(Vec3<T>::Zero()));
}

template <typename T>
Vec3<T> RendezvousTruth::featr(const VecX<T>& x, int k) const {
  if (options_.features.empty()) return Vec3<T>::Zero();
  return options_.features[k].position_object_m.cast<T>() +
         x.template segment<3>(val_.features + 3 * k);
}

template <typename T>
Vec2<T> RendezvousTruth::optical_camera(const VecX<T>& x, int k) const {
  return optical_camera_measurement(
      Vec3<T>(x.template segment<3>(val_.r_o)), Quat<T>(x.template segment<4>(val_.q_o)),
      Vec3<T>(x.template segment<3>(val_.r_c)), Quat<T>(x.template segment<4>(val_.q_c)),
      featr(x, k), Vec3<T>(x.template segment<3>(val_.optrk)), options_.camera);
}

template <typename T>
VecX<T> RendezvousTruth::apply_impulse(const VecX<T>& x, const Vec3<T>& dv_com_c,
                                       const Vec3<T>& dw_c) const {
  VecX<T> xp = x;
  xp.template segment<3>(val_.v_c) +=
      impulsive_dv_i(dv_com_c, Quat<T>(x.template segment<4>(val_.q_c)),
                     ScaleMisalignBias<T>::from_vector(x.template segment<9>(val_.dv)), dw_c);
  return xp;
}

}  // namespace lincov_mc::truth

namespace lincov_mc::truth {

extern template VecX<double> RendezvousTruth::rate_tangent<double>(const VecX<double>&,
                                                                   const Vec3<double>&,
                                                                   const VecX<double>&) const;
extern template VecX<double> RendezvousTruth::rate<double>(const VecX<double>&, const Vec3<double>&,
                                                           const VecX<double>&) const;
extern template void RendezvousTruth::rate_tangent_into<double>(const VecX<double>&,
                                                                const Vec3<double>&,
                                                                const VecX<double>&,
                                                                VecX<double>&) const;
extern template void RendezvousTruth::rate_into<double>(const VecX<double>&, const Vec3<double>&,
                                                        const VecX<double>&, VecX<double>&,
                                                        VecX<double>&) const;
extern template Vec3<double> RendezvousTruth::gyro<double>(const VecX<double>&) const;
extern template Quat<double> RendezvousTruth::star_camera<double>(const VecX<double>&) const;
extern template Vec2<double> RendezvousTruth::optical_camera<double>(const VecX<double>&,
                                                                     int) const;
extern template VecX<double> RendezvousTruth::apply_impulse<double>(const VecX<double>&,
                                                                    const Vec3<double>&,
                                                                    const Vec3<double>&) const;

}  // namespace lincov_mc::truth
