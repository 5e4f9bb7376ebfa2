#pragma once

/// @file
/// Navigation filter of the 6-DOF rendezvous flight software (paper Sec. IV.A,
/// docs/models/flight.md): the 45-error-state navigation state (Eqs. 81–84), its propagation with
/// gyro compensation (Eqs. 85–93) and covariance (Eq. 94, A1–A9), the star-camera and optical
/// tracking-camera updates (Eqs. 95–102, A10–A14) with multiplicative attitude updates and a
/// residual gate, and the Δv correction (Eqs. 103–106, A15–A17).
///
/// These are the flight computer's own models (its gravity, its gyro, camera and thruster error
/// models, its noise values); flight/ includes nothing from truth/ and shares only core/ math.
///
/// Navigation state x̂ (value 47, error 45; blocks of rendezvous_nav_layout()):
///
///   block          value  error   meaning
///   object.r       0      0       r̂_o^i, inertial [m]
///   object.v       3      3       v̂_o^i, inertial [m/s]
///   object.q       6      6       q̂_o_i (attitude; error δθ_o in object axes)
///   object.w       10     9       ω̂_o^o, object axes [rad/s]
///   chaser.r       13     12      r̂_c^i [m]
///   chaser.v       16     15      v̂_c^i [m/s]
///   chaser.q       19     18      q̂_c_i (attitude; model replacement, no rate state)
///   gyro.f         23     21      gyro scale factors [-]
///   gyro.eps       26     24      gyro misalignment [rad]
///   gyro.b         29     27      gyro bias [rad/s]
///   starcam.eps    32     30      star-camera misalignment [rad]
///   optrk.eps      35     33      tracking-camera misalignment [rad]
///   dv.f           38     36      Δv scale factors [-]
///   dv.eps         41     39      Δv misalignment [rad]
///   dv.b           44     42      Δv bias [m/s]
///
/// Every model function is a template on its scalar (double in the filter, ceres::Jet in the
/// Jacobian checks); the hand-written Jacobians take double.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>

#include "lincov_mc/core/gravity.hpp"
#include "lincov_mc/core/rotation.hpp"
#include "lincov_mc/core/state_layout.hpp"

namespace lincov_mc::flight {

using core::Mat3;
using core::Quat;
using core::Vec3;
using core::VecX;

/// Value and error offsets of the navigation state's blocks (table in the file comment).
struct NavIndex {
  // value offsets
  static constexpr int kOr = 0, kOv = 3, kOq = 6, kOw = 10, kCr = 13, kCv = 16, kCq = 19;
  static constexpr int kGyroF = 23, kGyroEps = 26, kGyroB = 29, kScEps = 32, kOptEps = 35;
  static constexpr int kDvF = 38, kDvEps = 41, kDvB = 44;
  static constexpr int kParams = 23;  ///< value offset of the first parameter
  static constexpr int kSize = 47;
  // error offsets
  static constexpr int eOr = 0, eOv = 3, eOth = 6, eOw = 9, eCr = 12, eCv = 15, eCth = 18;
  static constexpr int eGyroF = 21, eGyroEps = 24, eGyroB = 27, eScEps = 30, eOptEps = 33;
  static constexpr int eDvF = 36, eDvEps = 39, eDvB = 42;
  static constexpr int eParams = 21;  ///< error offset of the first parameter
  static constexpr int kErrorSize = 45;
  static constexpr int kNumParams = 24;
};

/// The navigation layout: blocks named as in the file comment ("object.r", …, "dv.b").
const core::StateLayout& rendezvous_nav_layout();

/// The two filter linearizations of the paper (Sec. II.A) are a choice of the point every
/// partial below is evaluated at: x̂ (extended Kalman filter, the default) or the reference x̄
/// (linearized Kalman filter); each Jacobian and covariance function takes that point.

/// The flight computer's constants: its gravity and mass properties, its sensor and actuator
/// models, and its noise values (hats in the paper). All 1σ unless named otherwise.
struct RendezvousNavParams {
  double mu = core::kEarthMu;           ///< [m³/s²]
  double r_earth = core::kEarthRadius;  ///< equatorial radius of the J2 model [m]
  double j2 = core::kEarthJ2;           ///< [-]
  Eigen::Matrix3d inertia_o = Eigen::Matrix3d::Identity() * 1000.0;  ///< Î_o, object axes [kg m²]

  /// τ̂ of each of the 24 parameters (Eq. 92), in the layout's order; +∞ = random constant [s].
  std::array<double, 24> tau_s = filled(std::numeric_limits<double>::infinity());
  /// Steady-state σ̂ of each parameter (Eq. 58 read as in docs/models/truth.md: PSD 2σ²/τ).
  std::array<double, 24> sigma = filled(0.0);

  double psd_grav = 0.0;      ///< Ŝ_w_grav per axis (Eqs. A6–A7) [m²/s³]
  double psd_aero_o = 0.0;    ///< Ŝ_w_aero^o per axis [m²/s³]
  double psd_aero_c = 0.0;    ///< Ŝ_w_aero^c per axis [m²/s³]
  double psd_torque_o = 0.0;  ///< white angular acceleration of the object per axis [rad²/s³]
  double psd_gyro_arw = 0.0;  ///< Ŝ_η_gyro per axis (Eqs. 75, A1) [rad²/s]

  Quat<double> q_sc_c = Quat<double>(0, 0, 0, 1);  ///< q̄_starcam_c, star camera w.r.t. chaser
  double sigma_starcam_rad = 0.0;                  ///< σ̂ of the star camera per axis (A11)

  Eigen::Matrix3d T_optrk_c = Eigen::Matrix3d::Identity();  ///< T̄_optrk_c (camera ← chaser)
  Eigen::Vector3d r_optrk_c = Eigen::Vector3d::Zero();      ///< R̂_optrk^c, camera position [m]
  double sigma_optrk = 0.0;  ///< σ̂ of the focal-plane coordinates (A14) [-] (tan of angle)

  Eigen::Vector3d sigma_dv_quant = Eigen::Vector3d::Zero();  ///< σ_quant per chaser axis (Eq. 105)

  /// Residual gate: a measurement is rejected when its normalised innovation squared
  /// rᵀ(ĤP̂Ĥᵀ + R̂)⁻¹r exceeds the χ² quantile of this probability with m = dim(r) degrees of
  /// freedom (docs/models/flight.md, "Residual editing"). 1 disables the gate.
  double gate_probability = 0.9999;

  static std::array<double, 24> filled(double v) {
    std::array<double, 24> a{};
    a.fill(v);
    return a;
  }
};

// --- environment of the flight computer ---------------------------------------------------

/// The flight computer's J2 field as core::GravityModel.
inline core::GravityModel nav_gravity_model(const RendezvousNavParams& p) {
  return {p.mu, p.r_earth, p.j2};
}

/// Point-mass + J2 gravitational acceleration (Eqs. 86, 90), inertial, z along the pole [m/s²]:
/// core::gravity_accel_i() with the flight computer's constants (the paper's flight computer models
/// the same field as the truth).
template <typename T>
Vec3<T> nav_gravity(const Vec3<T>& r, const RendezvousNavParams& p) {
  return core::gravity_accel_i(r, nav_gravity_model(p));
}

/// ∂a/∂r of nav_gravity() (A8, A9): point mass −(μ/r³)(I − 3r̂r̂ᵀ) plus the J2 gradient.
Eigen::Matrix3d nav_gravity_jacobian(const Eigen::Vector3d& r, const RendezvousNavParams& p);

/// Gravity-gradient torque on the object (point mass, Eq. 88), object axes [N m]:
/// T = (3μ/r⁵) r_b × Î r_b, r_b = T(q_o_i) r.
template <typename T>
Vec3<T> nav_gravity_gradient_torque(const Vec3<T>& r_i, const Quat<T>& q_o_i,
                                    const RendezvousNavParams& p) {
  using std::sqrt;
  const Vec3<T> r_b = core::quat_to_dcm(q_o_i) * r_i;
  const T r2 = r_i.squaredNorm();
  const T r5 = r2 * r2 * sqrt(r2);
  const Vec3<T> Ir = p.inertia_o.cast<T>() * r_b;
  return Vec3<T>(T(3.0 * p.mu) * r_b.cross(Ir) / r5);
}

// --- propagation (Eqs. 85–93) -------------------------------------------------------------

/// Gyro compensation (Eq. 93): Δω̂_comp = {[ε̂×] − Diag(f̂)} ω̃ − b̂ [rad/s].
template <typename T, typename DerivedX>
Vec3<T> gyro_compensation(const Eigen::MatrixBase<DerivedX>& xh, const Vec3<T>& omega_meas) {
  using I = NavIndex;
  const Vec3<T> f = xh.template segment<3>(I::kGyroF);
  const Vec3<T> eps = xh.template segment<3>(I::kGyroEps);
  const Vec3<T> b = xh.template segment<3>(I::kGyroB);
  return Vec3<T>(eps.cross(omega_meas) - f.cwiseProduct(omega_meas) - b);
}

/// The compensated chaser rate ω̂_c = ω̃ + Δω̂_comp (Eq. 91's bracket), chaser axes [rad/s].
template <typename T>
Vec3<T> compensated_rate(const VecX<T>& xh, const Vec3<T>& omega_meas) {
  return Vec3<T>(omega_meas + gyro_compensation<T>(xh, omega_meas));
}

/// The navigation rate in tangent form, given the compensated chaser rate ω̂_c: a 45-vector whose
/// vector blocks are the time derivatives (Eqs. 85, 86, 88, 89, 90, 92) and whose attitude blocks
/// are the body rates ω with q̇ = ½ω ⊗ q (Eqs. 87, 91): ω̂_o for the object, ω̂_c for the chaser.
template <typename T>
void nav_tangent_rate_given_rate_into(const VecX<T>& xh, const Vec3<T>& omega_c,
                                      const RendezvousNavParams& p, VecX<T>& d);

template <typename T>
VecX<T> nav_tangent_rate_given_rate(const VecX<T>& xh, const Vec3<T>& omega_c,
                                    const RendezvousNavParams& p) {
  VecX<T> d(NavIndex::kErrorSize);
  nav_tangent_rate_given_rate_into<T>(xh, omega_c, p, d);
  return d;
}

/// nav_tangent_rate_given_rate() into `d` (resized only if its size differs: no heap allocation
/// in the Monte Carlo's step loop).
template <typename T>
void nav_tangent_rate_given_rate_into(const VecX<T>& xh, const Vec3<T>& omega_c,
                                      const RendezvousNavParams& p, VecX<T>& d) {
  using I = NavIndex;
  if (d.size() != I::kErrorSize) d.resize(I::kErrorSize);
  const Vec3<T> r_o = xh.template segment<3>(I::kOr);
  const Quat<T> q_o = xh.template segment<4>(I::kOq);
  const Vec3<T> w_o = xh.template segment<3>(I::kOw);
  const Mat3<T> J = p.inertia_o.cast<T>();
  d.template segment<3>(I::eOr) = xh.template segment<3>(I::kOv);
  d.template segment<3>(I::eOv) = nav_gravity<T>(r_o, p);
  d.template segment<3>(I::eOth) = w_o;
  d.template segment<3>(I::eOw) =
      J.inverse() * (nav_gravity_gradient_torque<T>(r_o, q_o, p) - w_o.cross(J * w_o));
  d.template segment<3>(I::eCr) = xh.template segment<3>(I::kCv);
  d.template segment<3>(I::eCv) = nav_gravity<T>(Vec3<T>(xh.template segment<3>(I::kCr)), p);
  d.template segment<3>(I::eCth) = omega_c;
  for (int i = 0; i < I::kNumParams; ++i) {
    const double tau = p.tau_s[static_cast<std::size_t>(i)];
    d(I::eParams + i) = std::isinf(tau) ? T(0.0) : T(-1.0 / tau) * xh(I::kParams + i);
  }
}

/// nav_tangent_rate_given_rate() with ω̂_c from the gyro measurement ω̃ (Eqs. 91, 93).
template <typename T>
VecX<T> nav_tangent_rate(const VecX<T>& xh, const Vec3<T>& omega_meas,
                         const RendezvousNavParams& p) {
  return nav_tangent_rate_given_rate<T>(xh, compensated_rate<T>(xh, omega_meas), p);
}

/// The time derivative of the error state δx̂ = x̂ ⊖ x̄ at x̂ = x̄ ⊕ δ, to first order in δ, given
/// both tangent rates (docs/models/flight.md, "Error rate"): vector blocks ẋ − ẋ̄; attitude blocks
/// vec(ω ⊗ e − e ⊗ ω̄) with e = q ⊗ q̄*. Its Jacobian in δ at 0 is the error-state F. Used by the
/// autodiff checks of F̂_x̂, F̂_ỹ and by the NEES test.
template <typename T>
VecX<T> nav_error_rate(const VecX<T>& xh, const VecX<T>& rate, const Eigen::VectorXd& x_bar,
                       const Eigen::VectorXd& rate_bar) {
  using I = NavIndex;
  VecX<T> e = rate - rate_bar.cast<T>();
  for (const auto& [qv, er] : {std::pair{I::kOq, I::eOth}, std::pair{I::kCq, I::eCth}}) {
    const Quat<T> q = xh.template segment<4>(qv);
    const Eigen::Vector4d q_bar = x_bar.segment<4>(qv);
    const Quat<T> e_q = core::quat_multiply(q, core::quat_conjugate(Quat<T>(q_bar.cast<T>())));
    const Quat<T> w(rate(er), rate(er + 1), rate(er + 2), T(0.0));
    const Quat<T> w_bar(T(rate_bar(er)), T(rate_bar(er + 1)), T(rate_bar(er + 2)), T(0.0));
    const Quat<T> d = core::quat_multiply(w, e_q) - core::quat_multiply(e_q, w_bar);
    e.template segment<3>(er) = d.template head<3>();
  }
  return e;
}

/// The time derivative of the 47-long value vector: tangent rates, with q̇ = ½ω ⊗ q for the two
/// quaternions (Eqs. 85–92).
template <typename T>
void nav_value_rate_into(const VecX<T>& xh, const Vec3<T>& omega_meas, const RendezvousNavParams& p,
                         VecX<T>& k, VecX<T>& d);

template <typename T>
VecX<T> nav_value_rate(const VecX<T>& xh, const Vec3<T>& omega_meas, const RendezvousNavParams& p) {
  VecX<T> k(NavIndex::kErrorSize);
  VecX<T> d(NavIndex::kSize);
  nav_value_rate_into<T>(xh, omega_meas, p, k, d);
  return d;
}

/// nav_value_rate() into `d`, with `k` the buffer of the tangent rate (both resized only if
/// their sizes differ). The same arithmetic as nav_value_rate().
template <typename T>
void nav_value_rate_into(const VecX<T>& xh, const Vec3<T>& omega_meas, const RendezvousNavParams& p,
                         VecX<T>& k, VecX<T>& d) {
  using I = NavIndex;
  nav_tangent_rate_given_rate_into<T>(xh, compensated_rate<T>(xh, omega_meas), p, k);
  if (d.size() != I::kSize) d.resize(I::kSize);
  d.template segment<6>(I::kOr) = k.template segment<6>(I::eOr);
  d.template segment<3>(I::kOw) = k.template segment<3>(I::eOw);
  d.template segment<6>(I::kCr) = k.template segment<6>(I::eCr);
  d.segment(I::kParams, I::kNumParams) = k.segment(I::eParams, I::kNumParams);
  for (const auto& [qv, er] : {std::pair{I::kOq, I::eOth}, std::pair{I::kCq, I::eCth}}) {
    const Quat<T> w(k(er), k(er + 1), k(er + 2), T(0.0));
    d.template segment<4>(qv) =
        T(0.5) * core::quat_multiply(w, Quat<T>(xh.template segment<4>(qv)));
  }
}

/// One propagation step of the navigation state over dt with the gyro sample ω̃ held: classical
/// RK4 on nav_value_rate(), quaternions renormalised at the end.
template <typename T>
VecX<T> propagate_nav_state(const VecX<T>& xh, const Vec3<T>& omega_meas, double dt,
                            const RendezvousNavParams& p) {
  const VecX<T> k1 = nav_value_rate<T>(xh, omega_meas, p);
  const VecX<T> k2 = nav_value_rate<T>(VecX<T>(xh + T(0.5 * dt) * k1), omega_meas, p);
  const VecX<T> k3 = nav_value_rate<T>(VecX<T>(xh + T(0.5 * dt) * k2), omega_meas, p);
  const VecX<T> k4 = nav_value_rate<T>(VecX<T>(xh + T(dt) * k3), omega_meas, p);
  VecX<T> y = xh + T(dt / 6.0) * (k1 + T(2.0) * k2 + T(2.0) * k3 + k4);
  for (const int qv : {NavIndex::kOq, NavIndex::kCq}) {
    y.template segment<4>(qv) = core::quat_normalized(Quat<T>(y.template segment<4>(qv)));
  }
  return y;
}

/// Buffers of propagate_nav_state_into(): sized at the first step, reused after.
struct NavStepBuffers {
  Eigen::VectorXd k, k1, k2, k3, k4, x;
};

/// propagate_nav_state<double>() into `y` (not aliasing `xh`), with the stage buffers `b`: the
/// same arithmetic, and no heap allocation once the buffers have their sizes.
void propagate_nav_state_into(const Eigen::VectorXd& xh, const Eigen::Vector3d& omega_meas,
                              double dt, const RendezvousNavParams& p, NavStepBuffers& b,
                              Eigen::VectorXd& y);

/// F̂_x̂ (Eqs. A5, A8, A9): ∂(error rate)/∂δx̂ with the compensated rate ω̂_c held, 45×45.
Eigen::MatrixXd nav_rate_jacobian(const Eigen::VectorXd& xh, const Eigen::Vector3d& omega_meas,
                                  const RendezvousNavParams& p);

/// Ĉ_x̂ (Eq. A2): ∂ω̂_c/∂δx̂ of the compensated rate, 3×45 (nonzero in gyro.f, gyro.eps, gyro.b:
/// −Diag(ω̃), −[ω̃×], −I).
Eigen::MatrixXd gyro_rate_jacobian(const Eigen::VectorXd& xh, const Eigen::Vector3d& omega_meas);

/// ∂(error rate)/∂ω̂_c = A3's selection (I in the chaser.q rows), 45×3.
Eigen::MatrixXd nav_rate_rate_jacobian();

/// F̂_ỹ (Eq. A3): ∂(error rate)/∂ω̃, 45×3: chaser.q rows I + [ε̂×] − Diag(f̂) (I at p̂ = 0).
Eigen::MatrixXd nav_rate_measurement_jacobian(const Eigen::VectorXd& xh);

/// The error-state dynamics matrix of Eq. 94, F̂_x̂ + F̂_ω̂ Ĉ_x̂ (docs/models/flight.md: the
/// total ∂f̂/∂x̂ at fixed ω̃), 45×45.
Eigen::MatrixXd nav_dynamics_matrix(const Eigen::VectorXd& xh, const Eigen::Vector3d& omega_meas,
                                    const RendezvousNavParams& p);

/// Continuous process noise of Eq. 94, F̂_ỹ Ŝ_η F̂_ỹᵀ + Ŝ_w (Eqs. A1, A4, A6, A7), 45×45.
Eigen::MatrixXd nav_process_noise_psd(const Eigen::VectorXd& xh, const RendezvousNavParams& p);

/// Discrete covariance step of Eq. 94 over dt, exact for A and the PSD held over the step
/// (Van Loan, docs/numerics.md; by core::discretize_structured()): P̂⁺ = Φ P̂ Φᵀ + Q_d with A and the
/// PSD evaluated at xh_lin (x̂ for the EKF, x̄ for the LKF).
Eigen::MatrixXd propagate_nav_covariance(const Eigen::MatrixXd& P, const Eigen::VectorXd& xh_lin,
                                         const Eigen::Vector3d& omega_meas, double dt,
                                         const RendezvousNavParams& p);

/// propagate_nav_covariance() in place (the Monte Carlo's P̂ step): the same arithmetic, its
/// matrices kept by the thread, so no heap allocation once they have their sizes.
void propagate_nav_covariance_in_place(Eigen::MatrixXd& P, const Eigen::VectorXd& xh_lin,
                                       const Eigen::Vector3d& omega_meas, double dt,
                                       const RendezvousNavParams& p);

// --- measurements (Eqs. 95–102, A10–A14) --------------------------------------------------

/// Predicted star-camera quaternion ĥ_sc(x̂) = δq(ε̂_sc) ⊗ q̄_sc_c ⊗ q̂_c_i (Eq. 99's model).
/// Its residual against a measured q̃ is z = Log(q̃ ⊗ ĥ*), star-camera axes (docs).
template <typename T>
Quat<T> star_camera_prediction(const VecX<T>& xh, const RendezvousNavParams& p) {
  using I = NavIndex;
  const Vec3<T> eps = xh.template segment<3>(I::kScEps);
  const Quat<T> q_c = xh.template segment<4>(I::kCq);
  return core::quat_multiply(core::delta_quat(eps),
                             core::quat_multiply(Quat<T>(p.q_sc_c.cast<T>()), q_c));
}

/// Ĥ_x̂^starcam (A10): δT(ε̂) T̄_sc_c in chaser.q, J(−ε̂) in starcam.eps, 3×45.
Eigen::MatrixXd star_camera_jacobian(const Eigen::VectorXd& xh, const RendezvousNavParams& p);

/// The star-camera residual z = Log(q̃ ⊗ ĥ_sc(x̂)*) [rad].
Eigen::Vector3d star_camera_residual(const Eigen::VectorXd& xh, const Eigen::Vector4d& q_meas,
                                     const RendezvousNavParams& p);

/// Line of sight to the tracked point in camera axes (Eq. 79 with the flight computer's values):
/// l = δT(ε̂) T̄_optrk_c {T(q̂_c)[r̂_o + T(q̂_o)ᵀR_featr] − [T(q̂_c) r̂_c + R_optrk]}.
template <typename T>
Vec3<T> optical_line_of_sight(const VecX<T>& xh, const Eigen::Vector3d& r_featr_o,
                              const RendezvousNavParams& p) {
  using I = NavIndex;
  const Mat3<T> T_c = core::quat_to_dcm(Quat<T>(xh.template segment<4>(I::kCq)));
  const Mat3<T> T_o = core::quat_to_dcm(Quat<T>(xh.template segment<4>(I::kOq)));
  const Vec3<T> r_o = xh.template segment<3>(I::kOr);
  const Vec3<T> r_c = xh.template segment<3>(I::kCr);
  const Vec3<T> w = T_c * (r_o + T_o.transpose() * r_featr_o.cast<T>() - r_c);
  return core::delta_dcm(Vec3<T>(xh.template segment<3>(I::kOptEps))) *
         (p.T_optrk_c.cast<T>() * (w - p.r_optrk_c.cast<T>()));
}

/// Predicted focal-plane measurement (Eq. 78): (l_x/l_z, l_y/l_z). Precondition l_z ≠ 0.
template <typename T>
Eigen::Matrix<T, 2, 1> optical_prediction(const VecX<T>& xh, const Eigen::Vector3d& r_featr_o,
                                          const RendezvousNavParams& p) {
  const Vec3<T> l = optical_line_of_sight<T>(xh, r_featr_o, p);
  return Eigen::Matrix<T, 2, 1>(l(0) / l(2), l(1) / l(2));
}

/// Ĥ_x̂^optrk (A12–A13), 2×45.
Eigen::MatrixXd optical_jacobian(const Eigen::VectorXd& xh, const Eigen::Vector3d& r_featr_o,
                                 const RendezvousNavParams& p);

// --- Δv correction (Eqs. 103–106, A15–A17) ------------------------------------------------

/// The flight computer's Δv actually applied (Eq. 104), inertial [m/s]:
/// T(q̂_c)ᵀ δT(ε̂_Δv){[I + Diag(f̂_Δv)] Δv_com^c + b̂_Δv}. The command's scalar U is double or T
/// (`nav_dv_actual<T, T>` differentiates in the command too, for D̂_Δu).
template <typename T, typename U = double>
Vec3<T> nav_dv_actual(const VecX<T>& xh, const std::type_identity_t<Vec3<U>>& dv_com_c) {
  using I = NavIndex;
  const Mat3<T> T_c = core::quat_to_dcm(Quat<T>(xh.template segment<4>(I::kCq)));
  const Vec3<T> f = xh.template segment<3>(I::kDvF);
  const Vec3<T> u = dv_com_c.template cast<T>() + f.cwiseProduct(dv_com_c.template cast<T>()) +
                    Vec3<T>(xh.template segment<3>(I::kDvB));
  return T_c.transpose() * (core::delta_dcm(Vec3<T>(xh.template segment<3>(I::kDvEps))) * u);
}

/// The corrected navigation state (Eq. 103): x̂ with v̂_c += nav_dv_actual().
template <typename T>
VecX<T> nav_dv_correction(const VecX<T>& xh, const Eigen::Vector3d& dv_com_c) {
  VecX<T> y = xh;
  y.template segment<3>(NavIndex::kCv) += nav_dv_actual<T>(xh, dv_com_c);
  return y;
}

/// D̂_x̂ (A15–A17), 45×45: chaser.v rows ∂Δv_act/∂θ_c = −T_c_iᵀ[Δv_c×] and ∂Δv_act/∂p_Δv.
Eigen::MatrixXd dv_correction_jacobian(const Eigen::VectorXd& xh, const Eigen::Vector3d& dv_com_c);

/// Applies Eq. 103 to x̂ and Eq. 106 to P̂ (the quantisation noise of Eq. 105 rotated from the
/// chaser's axes to inertial). D̂_x̂ is evaluated at xh_lin (x̂ for the EKF, x̄ for the LKF).
void apply_dv_correction(Eigen::VectorXd& xh, Eigen::MatrixXd& P, const Eigen::Vector3d& dv_com_c,
                         const Eigen::VectorXd& xh_lin, const RendezvousNavParams& p);

}  // namespace lincov_mc::flight
