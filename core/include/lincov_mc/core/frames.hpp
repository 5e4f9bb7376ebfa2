#pragma once

/// @file
/// The object-centred LVLH frame and relative states (Eqs. 108–110), templated on the scalar.
///
/// LVLH of the target ("object") orbit, as this project defines it (docs/conventions.md):
/// - z (altitude, the r-bar) = r̂_o, radially up;
/// - y (crosstrack) = ĥ = (r_o × v_o)/|r_o × v_o|, the orbit normal;
/// - x (downrange, the v-bar) = y × z, along the target's velocity for a circular orbit.
/// The frame is right-handed. `T_lvlh_i` maps inertial components to LVLH components, its rows are
/// the LVLH axes in inertial components.
///
/// The frame rotates with respect to inertial at `ω_orb = r_o × v_o / |r_o|²` (exactly, for
/// Keplerian motion; this is +n ŷ for a circular orbit). The paper's Eq. 110 prints
/// `v × r / |r|²`, the opposite sign; with this frame r × v is the angular velocity that makes
/// `v_lvlh` the time derivative of `r_lvlh` (tested).
///
/// Vector arguments may be any Eigen expression of 3 entries (e.g. `x.segment<3>(offset)`); all
/// must have the same scalar type T, which is that of the result. None of these functions throws.
/// @pre for all: |r_o| > 0 and r_o, v_o not parallel.

#include <Eigen/Core>
#include <cmath>
#include <type_traits>

#include "lincov_mc/core/rotation.hpp"

namespace lincov_mc::core {

/// Position and velocity of a chaser relative to the object, in LVLH components (Eqs. 108–109).
template <typename T>
struct RelativeStateLvlh {
  Vec3<T> r_lvlh;  ///< chaser position relative to the object, LVLH [m]
  Vec3<T> v_lvlh;  ///< its time derivative as seen in the rotating LVLH frame, LVLH [m/s]
};

/// Inertial position and velocity.
template <typename T>
struct InertialState {
  Vec3<T> r_i;  ///< position, inertial [m]
  Vec3<T> v_i;  ///< velocity, inertial [m/s]
};

/// `T_lvlh_i`: the DCM from inertial to the object's LVLH frame (rows x, y, z below).
/// `z = r/|r|`, `y = (r × v)/|r × v|`, `x = y × z`.
/// @param r_o_i object position, inertial [m]
/// @param v_o_i object velocity, inertial [m/s]
template <typename DerivedR, typename DerivedV>
Mat3<typename DerivedR::Scalar> dcm_lvlh_from_inertial(
    const Eigen::MatrixBase<DerivedR>& r_o_i_in, const Eigen::MatrixBase<DerivedV>& v_o_i_in) {
  using T = typename DerivedR::Scalar;
  using std::sqrt;
  const Vec3<T> r_o_i = r_o_i_in;
  const Vec3<T> v_o_i = v_o_i_in;
  const Vec3<T> z_i = r_o_i / sqrt(r_o_i.squaredNorm());
  const Vec3<T> h_i = r_o_i.cross(v_o_i);
  const Vec3<T> y_i = h_i / sqrt(h_i.squaredNorm());
  const Vec3<T> x_i = y_i.cross(z_i);
  Mat3<T> T_lvlh_i;
  T_lvlh_i.row(0) = x_i.transpose();
  T_lvlh_i.row(1) = y_i.transpose();
  T_lvlh_i.row(2) = z_i.transpose();
  return T_lvlh_i;
}

/// Angular velocity of the LVLH frame with respect to inertial, in inertial components:
/// `ω_orb_i = r_o × v_o / |r_o|²` [rad/s]. (The paper's Eq. 110 prints v × r; see the file
/// comment.)
template <typename DerivedR, typename DerivedV>
Vec3<typename DerivedR::Scalar> orbit_rate_inertial(const Eigen::MatrixBase<DerivedR>& r_o_i_in,
                                                    const Eigen::MatrixBase<DerivedV>& v_o_i_in) {
  using T = typename DerivedR::Scalar;
  const Vec3<T> r_o_i = r_o_i_in;
  const Vec3<T> v_o_i = v_o_i_in;
  return r_o_i.cross(v_o_i) / r_o_i.squaredNorm();
}

/// Chaser state relative to the object in LVLH (Eqs. 108–109):
/// `r_lvlh = T_lvlh_i (r_c − r_o)`, `v_lvlh = T_lvlh_i [v_c − v_o − ω_orb × (r_c − r_o)]`.
/// Inputs inertial [m], [m/s].
template <typename D1, typename D2, typename D3, typename D4>
RelativeStateLvlh<typename D1::Scalar> relative_state_lvlh(const Eigen::MatrixBase<D1>& r_o_i,
                                                           const Eigen::MatrixBase<D2>& v_o_i,
                                                           const Eigen::MatrixBase<D3>& r_c_i,
                                                           const Eigen::MatrixBase<D4>& v_c_i) {
  using T = typename D1::Scalar;
  const Mat3<T> T_lvlh_i = dcm_lvlh_from_inertial(r_o_i, v_o_i);
  const Vec3<T> omega_orb_i = orbit_rate_inertial(r_o_i, v_o_i);
  const Vec3<T> dr_i = r_c_i - r_o_i;
  RelativeStateLvlh<T> rel;
  rel.r_lvlh = T_lvlh_i * dr_i;
  rel.v_lvlh = T_lvlh_i * (v_c_i - v_o_i - omega_orb_i.cross(dr_i));
  return rel;
}

/// Exact inverse of relative_state_lvlh(): `r_c = r_o + T_i_lvlh r_lvlh`,
/// `v_c = v_o + T_i_lvlh v_lvlh + ω_orb × (T_i_lvlh r_lvlh)`.
/// @param r_lvlh chaser position relative to the object, LVLH [m]
/// @param v_lvlh chaser velocity relative to the object in the rotating frame, LVLH [m/s]
template <typename D1, typename D2, typename D3, typename D4>
InertialState<typename D1::Scalar> chaser_from_relative_lvlh(const Eigen::MatrixBase<D1>& r_o_i,
                                                             const Eigen::MatrixBase<D2>& v_o_i,
                                                             const Eigen::MatrixBase<D3>& r_lvlh,
                                                             const Eigen::MatrixBase<D4>& v_lvlh) {
  using T = typename D1::Scalar;
  const Mat3<T> T_i_lvlh = dcm_lvlh_from_inertial(r_o_i, v_o_i).transpose();
  const Vec3<T> omega_orb_i = orbit_rate_inertial(r_o_i, v_o_i);
  const Vec3<T> dr_i = T_i_lvlh * r_lvlh;
  InertialState<T> chaser;
  chaser.r_i = r_o_i + dr_i;
  chaser.v_i = v_o_i + T_i_lvlh * v_lvlh + omega_orb_i.cross(dr_i);
  return chaser;
}

/// Partials of the LVLH axes (rows of T_lvlh_i = dcm_lvlh_from_inertial(r, v)) with respect to
/// the object's r and v: d_axis_dr[k] = ∂(row k)ᵀ/∂r, d_axis_dv[k] = ∂(row k)ᵀ/∂v
/// (docs/models/translational.md, "LVLH partials").
struct LvlhAxesJacobians {
  Eigen::Matrix3d d_axis_dr[3];
  Eigen::Matrix3d d_axis_dv[3];
};
LvlhAxesJacobians lvlh_axes_jacobians(const Eigen::Vector3d& r_o_i, const Eigen::Vector3d& v_o_i);

/// ∂(T_lvlh_i w)/∂(r or v) for a fixed w, from the axes' partials `d_axis` (d_axis_dr or
/// d_axis_dv): row k is wᵀ ∂axis_k.
Eigen::Matrix3d dcm_times_jacobian(const Eigen::Matrix3d (&d_axis)[3], const Eigen::Vector3d& w);

/// ∂(T_lvlh_iᵀ u)/∂(r or v) for a fixed u: Σ_k u_k ∂axis_k.
Eigen::Matrix3d dcm_transpose_times_jacobian(const Eigen::Matrix3d (&d_axis)[3],
                                             const Eigen::Vector3d& u);

/// ∂[r_lvlh; v_lvlh]/∂[r_o; v_o; r_c; v_c] of relative_state_lvlh(), 6×12, hand-written
/// (tests/core/frames_test.cpp checks it against autodiff).
Eigen::Matrix<double, 6, 12> relative_state_lvlh_jacobian(const Eigen::Vector3d& r_o_i,
                                                          const Eigen::Vector3d& v_o_i,
                                                          const Eigen::Vector3d& r_c_i,
                                                          const Eigen::Vector3d& v_c_i);

/// Covariance of (r_o, v_o, ρ, ρ̇), 12×12: independent errors of the object's inertial state with
/// σ per LVLH axis (`sigma_object_*_lvlh`, rotated to inertial axes by the object's LVLH frame)
/// and of the chaser's relative LVLH state ρ, ρ̇ (σ per LVLH axis) [m², m²/s²].
Eigen::Matrix<double, 12, 12> object_and_relative_lvlh_covariance(
    const Eigen::Vector3d& r_o_i, const Eigen::Vector3d& v_o_i,
    const Eigen::Vector3d& sigma_object_r_lvlh_m,
    const Eigen::Vector3d& sigma_object_v_lvlh_m_per_s, const Eigen::Vector3d& sigma_rel_r_lvlh_m,
    const Eigen::Vector3d& sigma_rel_v_lvlh_m_per_s);

/// `cov_object_rel` (of (r_o, v_o, ρ, ρ̇), e.g. object_and_relative_lvlh_covariance()) mapped to
/// (r_o, v_o, r_c, v_c) inertial to first order through chaser_from_relative_lvlh() at the
/// reference (r_o, v_o, ρ, ρ̇). Its Jacobian is the inverse of relative_state_lvlh_jacobian()'s
/// [[I, 0], [A, B]]: [[I, 0], [−B⁻¹A, B⁻¹]] (tests/core/frames_test.cpp checks it against
/// autodiff of chaser_from_relative_lvlh()).
Eigen::Matrix<double, 12, 12> object_chaser_covariance_inertial(
    const Eigen::Vector3d& r_o_i, const Eigen::Vector3d& v_o_i, const Eigen::Vector3d& r_rel_lvlh_m,
    const Eigen::Vector3d& v_rel_lvlh_m_per_s, const Eigen::Matrix<double, 12, 12>& cov_object_rel);

/// Mean motion `n = √(μ / a³)` [rad/s] of an orbit with semi-major axis a [m],
/// gravitational parameter μ [m³/s²].
template <typename T>
T mean_motion(const T& mu, const std::type_identity_t<T>& a) {
  using std::sqrt;
  return sqrt(mu / (a * a * a));
}

namespace internal {

template <typename T>
InertialState<T> circular_orbit_state_impl(const T& mu, const T& radius_m, const T& inclination_rad,
                                           const T& raan_rad, const T& arg_latitude_rad) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T cr = cos(raan_rad);
  const T sr = sin(raan_rad);
  const T ci = cos(inclination_rad);
  const T si = sin(inclination_rad);
  const T cu = cos(arg_latitude_rad);
  const T su = sin(arg_latitude_rad);
  const T speed = sqrt(mu / radius_m);
  InertialState<T> s;
  s.r_i = radius_m * Vec3<T>(cr * cu - sr * su * ci, sr * cu + cr * su * ci, su * si);
  s.v_i = speed * Vec3<T>(-cr * su - sr * cu * ci, -sr * su + cr * cu * ci, cu * si);
  return s;
}

}  // namespace internal

/// Inertial state on a circular orbit of radius R, inclination i, right ascension of the
/// ascending node Ω and argument of latitude u (angle from the node along the orbit), speed
/// V = √(μ/R):
/// `r = R [cΩ cu − sΩ su ci, sΩ cu + cΩ su ci, su si]`,
/// `v = V [−cΩ su − sΩ cu ci, −sΩ su + cΩ cu ci, cu si]`.
/// @param mu gravitational parameter [m³/s²]
/// @param radius_m orbit radius [m]
/// @param inclination_rad inclination [rad]
/// @param raan_rad right ascension of the ascending node [rad]
/// @param arg_latitude_rad argument of latitude [rad]
inline InertialState<double> circular_orbit_state(double mu, double radius_m,
                                                  double inclination_rad, double raan_rad,
                                                  double arg_latitude_rad) {
  return internal::circular_orbit_state_impl(mu, radius_m, inclination_rad, raan_rad,
                                             arg_latitude_rad);
}

/// Scalar-templated circular_orbit_state() for non-arithmetic scalars (Jets), e.g. with
/// u = u₀ + n t and t a Jet to differentiate along the orbit.
template <typename T>
requires(!std::is_arithmetic_v<T>)
    InertialState<T> circular_orbit_state(const T& mu, const T& radius_m, const T& inclination_rad,
                                          const T& raan_rad, const T& arg_latitude_rad) {
  return internal::circular_orbit_state_impl(mu, radius_m, inclination_rad, raan_rad,
                                             arg_latitude_rad);
}

}  // namespace lincov_mc::core
