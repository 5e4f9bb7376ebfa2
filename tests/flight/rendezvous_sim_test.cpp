// Closed-loop checks of the 6-DOF flight software that need a simulation (issue 5, "Checks"):
// the filter's NEES over a 50-run Monte Carlo, CW targeting of a nonlinear two-body + J2
// transfer, attitude-controller tracking of a pointing command, and the proximity translation
// control (Eqs. 113-116) flying a v-bar approach. The "truth" here is a small
// self-contained simulator built from the flight computer's own models (the truth reduced to what
// the filter models); the truth/ integrator is another engineer's work in progress.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <cstdio>
#include <random>
#include <unsupported/Eigen/MatrixFunctions>

#include "lincov_mc/core/cw.hpp"
#include "lincov_mc/core/frames.hpp"
#include "lincov_mc/flight/measurement_update.hpp"
#include "lincov_mc/flight/rendezvous_control.hpp"
#include "lincov_mc/flight/rendezvous_guidance.hpp"
#include "lincov_mc/flight/rendezvous_nav.hpp"
#include "lincov_mc/flight/rendezvous_proximity.hpp"

namespace lincov_mc::flight {
namespace {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
using I = NavIndex;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kMu = 3.986004418e14;
constexpr double kRadius = 6378137.0 + 400e3;

/// Seeded normals with our own mapping (uniform from the top 53 bits, Box–Muller).
class Normal {
 public:
  explicit Normal(std::uint64_t seed) : engine_(seed) {}
  double operator()() {
    const double u1 = 1.0 - static_cast<double>(engine_() >> 11) * 0x1.0p-53;
    const double u2 = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }
  VectorXd vec(int n) {
    VectorXd v(n);
    for (int i = 0; i < n; ++i) v(i) = (*this)();
    return v;
  }

 private:
  std::mt19937_64 engine_;
};

// --- NEES ------------------------------------------------------------------------------------

struct NeesSetup {
  RendezvousNavParams p;
  VectorXd x_ref;  // nominal state (47)
  Vector3d w_ref;  // nominal gyro reading [rad/s]
  MatrixXd P0;     // prior (45×45)
  MatrixXd L0;     // its factor
};

/// Object on a 400 km circular orbit; chaser 200 m behind on the v-bar, its camera (= its z axis)
/// on the object, fixed in LVLH; Table-1-like sensor accuracies (1σ).
NeesSetup nees_setup() {
  NeesSetup s;
  RendezvousNavParams& p = s.p;
  p.psd_grav = 1e-10;
  p.psd_gyro_arw = 1e-11;
  p.sigma_starcam_rad = 1e-4;
  p.sigma_optrk = 1e-4;
  const double sig[8] = {1e-4, 1e-4, 1e-6, 1e-4, 1e-4, 1e-3, 1e-3, 1e-3};  // f ε b sc opt dv…
  for (int g = 0; g < 8; ++g) {
    for (int j = 0; j < 3; ++j) {
      const std::size_t i = static_cast<std::size_t>(3 * g + j);
      p.sigma[i] = sig[g];
      p.tau_s[i] = (g == 2) ? 600.0 : std::numeric_limits<double>::infinity();  // bias Markov
    }
  }
  const core::InertialState<double> o = core::circular_orbit_state(kMu, kRadius, 0.9, 0.3, 0.2);
  const core::InertialState<double> c =
      core::chaser_from_relative_lvlh(o.r_i, o.v_i, Vector3d(-200.0, 0.0, 0.0), Vector3d::Zero());
  const Matrix3d T_lvlh_i = core::dcm_lvlh_from_inertial(o.r_i, o.v_i);
  Matrix3d T_c_lvlh;  // chaser z = +x_lvlh (to the object), chaser x = −z_lvlh, y = y_lvlh
  T_c_lvlh << 0, 0, -1, 0, 1, 0, 1, 0, 0;
  const Matrix3d T_c_i = T_c_lvlh * T_lvlh_i;
  s.x_ref = VectorXd::Zero(I::kSize);
  s.x_ref << o.r_i, o.v_i, core::rotvec_to_quat(Vector3d(0.3, -0.2, 0.5)),
      Vector3d(0.05, -0.02, 0.03) * kDeg, c.r_i, c.v_i, core::dcm_to_quat(T_c_i),
      VectorXd::Zero(24);
  s.w_ref = T_c_i * core::orbit_rate_inertial(o.r_i, o.v_i);
  // Prior: object absolute 100 m / 0.1 m/s; chaser = object + 1 m / 1 mm/s relative.
  MatrixXd L = MatrixXd::Zero(I::kErrorSize, I::kErrorSize);
  L.block<3, 3>(I::eOr, I::eOr) = 100.0 * Matrix3d::Identity();
  L.block<3, 3>(I::eOv, I::eOv) = 0.1 * Matrix3d::Identity();
  L.block<3, 3>(I::eCr, I::eOr) = 100.0 * Matrix3d::Identity();
  L.block<3, 3>(I::eCv, I::eOv) = 0.1 * Matrix3d::Identity();
  L.block<3, 3>(I::eCr, I::eCr) = 1.0 * Matrix3d::Identity();
  L.block<3, 3>(I::eCv, I::eCv) = 1e-3 * Matrix3d::Identity();
  L.block<3, 3>(I::eOth, I::eOth) = 1.0 * kDeg * Matrix3d::Identity();
  L.block<3, 3>(I::eOw, I::eOw) = 0.01 * kDeg * Matrix3d::Identity();
  L.block<3, 3>(I::eCth, I::eCth) = 1e-3 * Matrix3d::Identity();
  for (int i = 0; i < I::kNumParams; ++i) L(I::eParams + i, I::eParams + i) = p.sigma[i];
  s.L0 = L;
  s.P0 = L * L.transpose();
  return s;
}

/// Average NEES over `runs` runs at the check times, for a truth with the filter's models and
/// noise (scale = 1, bias = 0) or with unmodeled errors: acceleration noise × accel_scale and a
/// constant unmodeled chaser acceleration.
std::vector<double> average_nees(int runs, const std::vector<double>& check_times,
                                 double accel_scale, const Vector3d& unmodeled_accel) {
  const NeesSetup s = nees_setup();
  const RendezvousNavParams& p = s.p;
  const core::StateLayout& nav = rendezvous_nav_layout();
  const double dt = 2.0;
  const int meas_every = 5;  // 10 s
  const double t_end = check_times.back();
  std::vector<double> sum(check_times.size(), 0.0);
  for (int run = 0; run < runs; ++run) {
    Normal rnd(1000 + static_cast<std::uint64_t>(run));
    VectorXd x_true = nav.plus(s.x_ref, VectorXd(s.L0 * rnd.vec(I::kErrorSize)));
    VectorXd xh = s.x_ref;
    MatrixXd P = s.P0;
    std::size_t next = 0;
    for (int k = 1; k * dt <= t_end + 1e-9; ++k) {
      // gyro: the truth rate is what the filter's compensation makes of the noise-free reading
      const Vector3d eta = std::sqrt(p.psd_gyro_arw / dt) * Vector3d(rnd(), rnd(), rnd());
      const Vector3d w_meas = s.w_ref + eta;
      const VectorXd x_prev = xh;
      xh = propagate_nav_state<double>(xh, w_meas, dt, p);
      P = propagate_nav_covariance(P, x_prev, w_meas, dt, p);
      x_true = propagate_nav_state<double>(x_true, s.w_ref, dt, p);
      // truth process noise: exact discrete white acceleration on both vehicles, Markov biases
      const double q = accel_scale * p.psd_grav;
      for (const int v : {I::kOv, I::kCv}) {
        for (int a = 0; a < 3; ++a) {
          const double z1 = rnd();
          const double z2 = rnd();
          // [[q dt³/3, q dt²/2], [q dt²/2, q dt]] by its Cholesky factor
          const double l11 = std::sqrt(q * dt * dt * dt / 3.0);
          const double l21 = q * dt * dt / 2.0 / l11;
          const double l22 = std::sqrt(q * dt - l21 * l21);
          x_true(v - 3 + a) += l11 * z1;
          x_true(v + a) += l21 * z1 + l22 * z2;
        }
      }
      x_true.segment<3>(I::kCr) += 0.5 * unmodeled_accel * dt * dt;
      x_true.segment<3>(I::kCv) += unmodeled_accel * dt;
      for (int i = 0; i < I::kNumParams; ++i) {
        const double tau = p.tau_s[static_cast<std::size_t>(i)];
        if (!std::isinf(tau)) {
          x_true(I::kParams + i) += p.sigma[static_cast<std::size_t>(i)] *
                                    std::sqrt(-std::expm1(-2.0 * dt / tau)) * rnd();
        }
      }
      if (k % meas_every == 0) {
        const Eigen::Vector4d q_meas =
            core::quat_multiply(core::delta_quat(Vector3d(p.sigma_starcam_rad * rnd.vec(3))),
                                star_camera_prediction<double>(x_true, p));
        const VectorXd r_sc = star_camera_residual(xh, q_meas, p);
        const MatrixXd R_sc = p.sigma_starcam_rad * p.sigma_starcam_rad * MatrixXd::Identity(3, 3);
        gated_update(rendezvous_nav_layout(), xh, P, r_sc, star_camera_jacobian(xh, p), R_sc,
                     p.gate_probability);
        const Eigen::Vector2d z = optical_prediction<double>(x_true, Vector3d::Zero(), p) +
                                  p.sigma_optrk * Eigen::Vector2d(rnd(), rnd());
        const VectorXd r_op = z - optical_prediction<double>(xh, Vector3d::Zero(), p);
        const MatrixXd R_op = p.sigma_optrk * p.sigma_optrk * MatrixXd::Identity(2, 2);
        gated_update(rendezvous_nav_layout(), xh, P, r_op,
                     optical_jacobian(xh, Vector3d::Zero(), p), R_op, p.gate_probability);
      }
      if (next < check_times.size() && std::abs(k * dt - check_times[next]) < 1e-9) {
        const VectorXd e = nav.minus(xh, x_true);
        sum[next] += e.dot(P.ldlt().solve(e));
        ++next;
      }
    }
  }
  for (double& v : sum) v /= runs;
  return sum;
}

/// Two-sided bounds on the average NEES of `runs` runs of an n-state filter at `times` check
/// times: runs·ANEES ~ χ²(runs·n) if the filter is consistent; probability 1 − alpha overall,
/// Bonferroni-split over the check times.
std::pair<double, double> anees_bounds(int runs, int n, int times, double alpha) {
  const boost::math::chi_squared chi(static_cast<double>(runs * n));
  const double a = alpha / times;
  return {boost::math::quantile(chi, a / 2) / runs, boost::math::quantile(chi, 1 - a / 2) / runs};
}

// propagate_nav_covariance() takes the structured step (core/discretization.hpp: sparse Taylor
// series over the groups of coupled states, closed forms for the rest, Φ P̂ Φᵀ by Φ's nonzeros):
// with star-camera, camera and Δv errors random constants (zero rows and columns of A and Q) and
// with every τ finite, it must equal the full 90×90 Van Loan exponential (docs/numerics.md) to
// rounding, 1e-13 of the largest entry.
TEST(FlightRendezvousFilter, CovarianceStepEqualsTheFullVanLoanExponential) {
  NeesSetup s = nees_setup();
  for (const bool all_markov : {false, true}) {
    if (all_markov) s.p.tau_s.fill(900.0);
    const double dt = 1.0;
    const MatrixXd A = nav_dynamics_matrix(s.x_ref, s.w_ref, s.p);
    const MatrixXd Q = nav_process_noise_psd(s.x_ref, s.p);
    const int n = I::kErrorSize;
    MatrixXd M = MatrixXd::Zero(2 * n, 2 * n);
    M.topLeftCorner(n, n) = -A * dt;
    M.topRightCorner(n, n) = Q * dt;
    M.bottomRightCorner(n, n) = A.transpose() * dt;
    const MatrixXd E = M.exp();
    const MatrixXd Phi = E.bottomRightCorner(n, n).transpose();
    const MatrixXd full = Phi * s.P0 * Phi.transpose() + Phi * E.topRightCorner(n, n);
    const MatrixXd fast = propagate_nav_covariance(s.P0, s.x_ref, s.w_ref, dt, s.p);
    const double rel = (fast - full).cwiseAbs().maxCoeff() / full.cwiseAbs().maxCoeff();
    std::printf("[ flight ] covariance step vs full Van Loan (all Markov %d): rel %.2e\n",
                all_markov ? 1 : 0, rel);
    EXPECT_LT(rel, 1e-13);
  }
}

TEST(FlightRendezvousFilter, AverageNeesInsideChiSquareBoundsFor50Runs) {
  const int runs = 50;
  const std::vector<double> times = {40.0, 100.0, 160.0, 200.0};
  const auto [lo, hi] = anees_bounds(runs, I::kErrorSize, static_cast<int>(times.size()), 0.01);
  const std::vector<double> anees = average_nees(runs, times, 1.0, Vector3d::Zero());
  std::printf("ANEES bounds (99%% overall, 50 runs x 45 states): [%.3f, %.3f]\n", lo, hi);
  for (std::size_t i = 0; i < times.size(); ++i) {
    std::printf("  t = %5.0f s  ANEES = %.3f\n", times[i], anees[i]);
    EXPECT_GE(anees[i], lo) << "t = " << times[i];
    EXPECT_LE(anees[i], hi) << "t = " << times[i];
  }
}

TEST(FlightRendezvousFilter, UnmodeledErrorsLeaveTheBounds) {
  // Truth acceleration noise 100× the filter's PSD and a 1e-5 m/s² unmodeled chaser acceleration
  // (differential drag of that order): the filter is overconfident and the test must see it.
  const int runs = 50;
  const std::vector<double> times = {40.0, 100.0};  // shorter than the consistent run (CI time)
  const auto [lo, hi] = anees_bounds(runs, I::kErrorSize, static_cast<int>(times.size()), 0.01);
  const std::vector<double> anees = average_nees(runs, times, 100.0, Vector3d(1e-5, 0, 0));
  for (std::size_t i = 0; i < times.size(); ++i) {
    std::printf("  unmodeled errors on: t = %5.0f s  ANEES = %.3f (upper bound %.3f)\n", times[i],
                anees[i], hi);
  }
  EXPECT_GT(anees.back(), hi);
}

// --- CW targeting of a nonlinear transfer -------------------------------------------------------

/// Relative LVLH state of the chaser from a navigation-layout state.
core::RelativeStateLvlh<double> relative(const VectorXd& x) {
  return core::relative_state_lvlh(Vector3d(x.segment<3>(I::kOr)), Vector3d(x.segment<3>(I::kOv)),
                                   Vector3d(x.segment<3>(I::kCr)), Vector3d(x.segment<3>(I::kCv)));
}

TEST(FlightRendezvousGuidance, CwTargetingOfTwoBodyJ2TransferMissesByWhatCwPredicts) {
  // Example A's transfer: from (−1300, 0, −1000) m on the 1-km coelliptic (drifting at 1.5 n Δh)
  // to 10 m behind the object on the v-bar, 20 min later. Truth = two-body + J2 (nav_gravity),
  // both vehicles, no errors. The miss is compared with the CW model error it should equal to
  // first order: by variation of constants, R(t_f) − R_CW(t_f) = ∫ Φrv(t_f − s) Δa(s) ds with
  // Δa = R̈ − A_CW [R; V] the acceleration CW leaves out, evaluated along the true trajectory.
  RendezvousNavParams p;
  const core::InertialState<double> o = core::circular_orbit_state(kMu, kRadius, 0.9, 0.3, 0.2);
  const double n = core::mean_motion(kMu, kRadius);
  const core::InertialState<double> c = core::chaser_from_relative_lvlh(
      o.r_i, o.v_i, Vector3d(-1300.0, 0.0, -1000.0), Vector3d(1.5 * n * 1000.0, 0.0, 0.0));
  VectorXd x = VectorXd::Zero(I::kSize);
  x << o.r_i, o.v_i, 0, 0, 0, 1, Vector3d::Zero(), c.r_i, c.v_i, 0, 0, 0, 1, VectorXd::Zero(24);
  CwTargeting g;
  g.mean_motion = n;
  g.t_arrival_s = 1200.0;
  g.aim_lvlh_m = Vector3d(-10.0, 0.0, 0.0);
  const Vector3d dv_com = cw_dv_command<double>(x, 0.0, g);
  x = nav_dv_correction<double>(x, dv_com);
  const core::RelativeStateLvlh<double> rel0 = relative(x);
  const core::CwBlocks<double> b_f = core::cw_blocks(n, g.t_arrival_s);
  const Vector3d r_cw = b_f.rr * rel0.r_lvlh + b_f.rv * rel0.v_lvlh;
  EXPECT_LT((r_cw - g.aim_lvlh_m).norm(), 1e-6);  // CW itself lands on the aim point
  const double h = 1.0;
  const int steps = static_cast<int>(g.t_arrival_s / h);
  std::vector<core::RelativeStateLvlh<double>> traj{rel0};
  for (int k = 0; k < steps; ++k) {
    x = propagate_nav_state<double>(x, Vector3d::Zero().eval(), h, p);
    traj.push_back(relative(x));
  }
  const Vector3d miss = traj.back().r_lvlh - g.aim_lvlh_m;
  // With Ṙ the true rate of change of R (central differences; not V of Eq. 109, because the LVLH
  // frame of a J2-perturbed orbit also turns about the orbit's radius-velocity plane, which
  // Eq. 110's ω_orb = r × v/r² leaves out), R̈ = A_CW[R; Ṙ] + Δa exactly, so
  //   R(t_f) − R_des = Φrv(t_f)(Ṙ₀ − V₀) + ∫ Φrv(t_f − s) Δa(s) ds      (trapezoid, interior
  //   points)
  const Eigen::Matrix<double, 6, 6> A = core::cw_dynamics_matrix(n);
  const Vector3d rdot0 =
      (-3.0 * traj[0].r_lvlh + 4.0 * traj[1].r_lvlh - traj[2].r_lvlh) / (2.0 * h);
  Vector3d predicted = b_f.rv * (rdot0 - rel0.v_lvlh);
  for (int k = 1; k < steps; ++k) {
    Eigen::Matrix<double, 6, 1> s;
    s << traj[k].r_lvlh, (traj[k + 1].r_lvlh - traj[k - 1].r_lvlh) / (2.0 * h);
    const Vector3d acc = (traj[k + 1].r_lvlh - 2.0 * traj[k].r_lvlh + traj[k - 1].r_lvlh) / (h * h);
    const Vector3d da = acc - (A * s).tail<3>();
    predicted += core::cw_blocks(n, g.t_arrival_s - k * h).rv * da * h;
  }
  std::printf(
      "CW-targeted two-body+J2 transfer: |dv| = %.4f m/s, miss = (%.3f, %.3f, %.3f) m, "
      "|miss| = %.3f m; CW model error predicts (%.3f, %.3f, %.3f) m\n",
      dv_com.norm(), miss(0), miss(1), miss(2), miss.norm(), predicted(0), predicted(1),
      predicted(2));
  // The end points (k = 0, steps) are left out of the trapezoid; their weight is h/2 of an
  // acceleration of ~1e-5 m/s² times Φrv ≤ t_f: < 0.01 m. Bound: 2 % of the miss + 0.05 m.
  EXPECT_LT((miss - predicted).norm(), 0.02 * miss.norm() + 0.05);
  EXPECT_GT(miss.norm(), 0.1);  // the nonlinear + J2 truth does differ from CW
}

// --- attitude control ----------------------------------------------------------------------------

TEST(FlightRendezvousControl, PointingCommandSettlesAndTracks) {
  // A chaser (inertia Î_c) with perfect navigation points its camera (+z) at an object 1 km away
  // that moves across the field at 1 m/s (line-of-sight rate 1 mrad/s); it starts 20° off.
  // PD gains for ω_n = 0.1 rad/s, ζ = 0.8: K_θ = ω_n² Î, K_ω = −2ζω_n Î. Second-order settling to
  // 2 %: 4/(ζω_n) = 50 s; bound 1.5× that (the pointing error enters as sin, not the angle).
  // Steady error: the PD feeds the commanded rate forward but not its derivative, so the lag is
  // e_ss ≈ |Î ω̇_com + ω × Îω|/k_θ; bound 2× that estimate taken along the run.
  const Matrix3d inertia = Vector3d(400.0, 500.0, 300.0).asDiagonal();
  const double wn = 0.1;
  const double zeta = 0.8;
  AttitudeControlParams ctl;
  ctl.k_theta = wn * wn * inertia;
  ctl.k_omega = -2.0 * zeta * wn * inertia;
  ctl.boresight_c = Vector3d::UnitZ();
  VectorXd x = VectorXd::Zero(I::kSize);
  x.segment<3>(I::kOr) = Vector3d(0.0, 0.0, 1000.0);
  x.segment<3>(I::kOv) = Vector3d(1.0, 0.0, 0.0);
  x.segment<4>(I::kOq) << 0, 0, 0, 1;
  x.segment<4>(I::kCq) = core::rotvec_to_quat(Vector3d(20.0 * kDeg, 0.0, 0.0));
  Vector3d w = Vector3d::Zero();
  const double dt = 0.01;
  const double t_end = 300.0;
  auto pointing_error = [&](const VectorXd& xx) {
    const Matrix3d T_c = core::quat_to_dcm(Eigen::Vector4d(xx.segment<4>(I::kCq)));
    const Vector3d los = (xx.segment<3>(I::kOr) - xx.segment<3>(I::kCr)).normalized();
    return std::acos(std::min(1.0, (T_c.transpose() * Vector3d::UnitZ()).dot(los)));
  };
  const double e0 = pointing_error(x);
  double t_settle = 0.0;
  double e_ss = 0.0;
  double lag_estimate = 0.0;
  Vector3d w_com_prev = attitude_command<double>(x, ctl).omega;
  for (int k = 1; k * dt <= t_end + 1e-9; ++k) {
    const Vector3d torque = attitude_torque_command<double>(x, w, ctl);  // zero-order hold
    // rigid body: ω̇ = Î⁻¹(T − ω × Îω), q(t + dt) = δq(ω dt) ⊗ q (RK2 midpoint rate)
    const Vector3d w_dot = inertia.inverse() * (torque - w.cross(inertia * w));
    const Vector3d w_mid = w + 0.5 * dt * w_dot;
    const Vector3d w_new = w + dt * inertia.inverse() * (torque - w_mid.cross(inertia * w_mid));
    x.segment<4>(I::kCq) = core::quat_multiply(core::delta_quat(Vector3d(w_mid * dt)),
                                               Eigen::Vector4d(x.segment<4>(I::kCq)));
    w = w_new;
    x.segment<3>(I::kOr) += dt * x.segment<3>(I::kOv);
    const double e = pointing_error(x);
    if (e > 0.02 * e0) t_settle = k * dt;
    const Vector3d w_com = attitude_command<double>(x, ctl).omega;
    if (k * dt > t_end - 100.0) {
      e_ss = std::max(e_ss, e);
      const Vector3d w_com_dot = (w_com - w_com_prev) / dt;
      lag_estimate = std::max(
          lag_estimate, (inertia * w_com_dot + w.cross(inertia * w)).norm() / ctl.k_theta(0, 0));
    }
    w_com_prev = w_com;
  }
  std::printf(
      "attitude pointing: initial error %.2f deg, 2%% settling time %.1f s (bound %.1f s), "
      "steady error (last 100 s) %.3e rad (lag estimate %.3e rad)\n",
      e0 / kDeg, t_settle, 1.5 * 4.0 / (zeta * wn), e_ss, lag_estimate);
  EXPECT_GT(t_settle, 0.0);
  EXPECT_LT(t_settle, 1.5 * 4.0 / (zeta * wn));
  EXPECT_LT(e_ss, 2.0 * lag_estimate + 1e-6);
}

// --- proximity translation control --------------------------------------------------------------

/// A v-bar approach flown by the proximity PD law (Eqs. 113-116) with impulses every kProxDt on
/// two-body + J2 motion of both vehicles (propagate_nav_state, 1 s RK4 steps), perfect navigation
/// and a chaser attitude equal to the commanded one (Eq. 120). The object (spherical inertia, so
/// no gravity-gradient torque) is LVLH-aligned and turns at the orbit rate, its docking port at
/// R_dock = (−2, 0, 0) m on the v-bar side, the docking frame turned 180° about z_o (x_d = −x_o).
/// The chaser's attach point is 1.5 m out along its +z, which Eq. 120 turns toward the object.
/// Desired trajectory (docking axes): R_des = (s, 0, 0), s from 78 m down to 8 m at 0.1 m/s
/// (t ≤ 700 s), then held at 8 m.
struct ProximityRun {
  std::vector<double> t;         ///< impulse times [s]
  std::vector<Vector3d> e_lvlh;  ///< r̂_c − r̂_des just before each impulse, LVLH axes [m]
  std::vector<double> range;     ///< chaser–object range [m]
  double dv_total = 0.0;         ///< Σ|Δv| [m/s]
  ProximityControlParams ctl;
  double n = 0.0;  ///< mean motion [rad/s]
};

constexpr double kProxDt = 10.0;          // impulse period [s]
constexpr double kProxSpeed = 0.1;        // approach speed [m/s]
constexpr double kProxApproachEnd = 700;  // end of the constant-speed leg [s]

ProximityTrajectoryPoint proximity_trajectory(double t) {
  ProximityTrajectoryPoint d;
  const double tt = std::min(t, kProxApproachEnd);
  d.r_des_d = Vector3d(78.0 - kProxSpeed * tt, 0.0, 0.0);
  d.v_des_d = Vector3d(t < kProxApproachEnd ? -kProxSpeed : 0.0, 0.0, 0.0);
  return d;
}

ProximityRun fly_proximity(double omega_n, double zeta, double gain_sign, double t_end) {
  ProximityRun run;
  RendezvousNavParams p;  // spherical object inertia (1000 I)
  const core::InertialState<double> o = core::circular_orbit_state(kMu, kRadius, 0.9, 0.3, 0.2);
  run.n = core::mean_motion(kMu, kRadius);
  const Matrix3d T_lvlh_i = core::dcm_lvlh_from_inertial(o.r_i, o.v_i);
  ProximityControlParams& ctl = run.ctl;
  const ProximityGains g = proximity_pd_gains(omega_n, zeta, kProxDt);
  ctl.k_r = gain_sign * g.k_r * Matrix3d::Identity();
  ctl.k_v = gain_sign * g.k_v * Matrix3d::Identity();
  ctl.r_dock_o = Vector3d(-2.0, 0.0, 0.0);
  ctl.T_o_d = Vector3d(-1.0, -1.0, 1.0).asDiagonal();
  ctl.r_attach_c = Vector3d(0.0, 0.0, 1.5);
  Matrix3d T_c_o;  // chaser z = +x_o (toward the object), x = −z_o, y = y_o
  T_c_o << 0, 0, -1, 0, 1, 0, 1, 0, 0;
  ctl.q_des_o = core::dcm_to_quat(T_c_o);
  // start: desired CM position (object = LVLH axes) + (3, −2, 4) m, rotating-frame velocity
  // desired + (0.02, 0.01, −0.03) m/s
  const ProximityTrajectoryPoint d0 = proximity_trajectory(0.0);
  const Vector3d R0 = ctl.r_dock_o + ctl.T_o_d * d0.r_des_d - T_c_o.transpose() * ctl.r_attach_c;
  const core::InertialState<double> c = core::chaser_from_relative_lvlh(
      o.r_i, o.v_i, Vector3d(R0 + Vector3d(3.0, -2.0, 4.0)),
      Vector3d(ctl.T_o_d * d0.v_des_d + Vector3d(0.02, 0.01, -0.03)));
  VectorXd x = VectorXd::Zero(I::kSize);
  x << o.r_i, o.v_i, core::dcm_to_quat(T_lvlh_i), Vector3d(0.0, run.n, 0.0), c.r_i, c.v_i, 0, 0, 0,
      1, VectorXd::Zero(24);
  const double h = 1.0;
  const int sub = static_cast<int>(kProxDt / h);
  for (int k = 0; k * kProxDt <= t_end + 1e-9; ++k) {
    const double t = k * kProxDt;
    const auto [q_com, w_com] = proximity_commanded_attitude<double>(x, ctl);
    x.segment<4>(I::kCq) = q_com;  // perfect attitude control
    const ProximityTrajectoryPoint d = proximity_trajectory(t);
    const auto [r_des, v_des] = proximity_desired_state<double>(x, d, ctl);
    const Matrix3d T_l = core::dcm_lvlh_from_inertial(Vector3d(x.segment<3>(I::kOr)),
                                                      Vector3d(x.segment<3>(I::kOv)));
    run.t.push_back(t);
    run.e_lvlh.push_back(T_l * (x.segment<3>(I::kCr) - r_des));
    run.range.push_back((x.segment<3>(I::kCr) - x.segment<3>(I::kOr)).norm());
    const Vector3d dv = proximity_dv_command<double>(x, d, ctl);
    run.dv_total += dv.norm();
    x = nav_dv_correction<double>(x, dv);
    for (int j = 0; j < sub; ++j) x = propagate_nav_state<double>(x, w_com, h, p);
  }
  return run;
}

TEST(FlightRendezvousProximity, PdLawFliesAVbarApproachAndHold) {
  // Gains: proximity_pd_gains(ω_n = 0.04 rad/s, ζ = 0.8, Δt = 10 s) put the poles of the sampled
  // error loop (double integrator between impulses) at exp(s Δt). Bounds, from that loop:
  // - settling: the transient |e − e_ss| decays as e^{−ζω_n t}; 2 % of |e₀| after
  //   ln(50)/(ζω_n) ≈ 122 s (second-order overshoot adds a little); bound 1.5 × 4/(ζω_n) = 188 s.
  // - steady error on the constant-speed leg: a constant disturbance acceleration a (here the
  //   relative acceleration CW says the desired motion lacks, A_CW[R_des; V_des]: the Coriolis
  //   2nẋ along z) gives, just before each impulse, e_ss = −a Δt (1 + K_v/2)/K_r (fixed point of
  //   impulse + coast, docs/models/flight.md). Bound on the mean over 400–700 s: 5 % + 2 mm
  //   (the error is regulated in inertial axes while a turns with LVLH at n, ≈ n/(ζω_n) ≈ 3.5 %;
  //   gravity gradient on the error, 3n²/(|K_r|/Δt) ≈ 0.3 %).
  // - hold on the v-bar (a CW equilibrium, a = 0): the step in V_des at 700 s decays with the
  //   same e^{−ζω_n t}; 400 s later e^{−12.8} ≈ 3e-6 of the 0.15 m step; J2's differential
  //   acceleration over 12 m is ≲ 1e-8 m/s², i.e. e_ss ≲ 1e-5 m. Bound on |e| over 1100–1400 s:
  //   1 mm.
  const double wn = 0.04, zeta = 0.8;
  const ProximityRun run = fly_proximity(wn, zeta, 1.0, 1400.0);
  const double k_r = run.ctl.k_r(0, 0), k_v = run.ctl.k_v(0, 0);
  EXPECT_LT(k_r, 0.0);
  EXPECT_LT(k_v, 0.0);
  // predicted steady error on the approach leg
  const ProximityTrajectoryPoint d = proximity_trajectory(500.0);
  Matrix3d T_c_o = core::quat_to_dcm(run.ctl.q_des_o);
  Eigen::Matrix<double, 6, 1> s;
  s << run.ctl.r_dock_o + run.ctl.T_o_d * d.r_des_d - T_c_o.transpose() * run.ctl.r_attach_c,
      run.ctl.T_o_d * d.v_des_d;
  const Vector3d a = (core::cw_dynamics_matrix(run.n) * s).tail<3>();
  const Vector3d e_ss = -a * kProxDt * (1.0 + 0.5 * k_v) / k_r;
  const double e0 = run.e_lvlh.front().norm();
  double t_settle = 0.0, range_max = 0.0, hold_max = 0.0;
  Vector3d e_mean = Vector3d::Zero();
  int n_mean = 0;
  for (std::size_t i = 0; i < run.t.size(); ++i) {
    const double t = run.t[i];
    range_max = std::max(range_max, run.range[i]);
    if (t < kProxApproachEnd && (run.e_lvlh[i] - e_ss).norm() > 0.02 * e0) t_settle = t;
    if (t >= 400.0 && t < kProxApproachEnd) {
      e_mean += run.e_lvlh[i];
      ++n_mean;
    }
    if (t >= 1100.0) hold_max = std::max(hold_max, run.e_lvlh[i].norm());
  }
  e_mean /= n_mean;
  std::printf(
      "proximity PD (w_n %.3f rad/s, zeta %.2f, dt %.0f s): K_r = %.5f 1/s, K_v = %.4f; "
      "|e0| = %.2f m, 2%% settling %.0f s (bound %.0f s); approach-leg mean error (%.4f, %.4f, "
      "%.4f) m vs predicted (%.4f, %.4f, %.4f) m; hold |e| max %.2e m; max range %.1f m; "
      "sum |dv| %.3f m/s\n",
      wn, zeta, kProxDt, k_r, k_v, e0, t_settle, 1.5 * 4.0 / (zeta * wn), e_mean(0), e_mean(1),
      e_mean(2), e_ss(0), e_ss(1), e_ss(2), hold_max, range_max, run.dv_total);
  EXPECT_LT(range_max, 100.0);
  EXPECT_LT(t_settle, 1.5 * 4.0 / (zeta * wn));
  EXPECT_GT(e_ss.norm(), 0.05);  // the leg's steady error is measurable, not rounding
  EXPECT_LT((e_mean - e_ss).norm(), 0.05 * e_ss.norm() + 2e-3);
  EXPECT_LT(hold_max, 1e-3);
}

TEST(FlightRendezvousProximity, PositiveGainsAsAMisreadEq113Diverge) {
  // Eq. 113 as printed adds K_r(r̂_c − r̂_des) + K_v(v̂_c − v̂_des) to the velocity: with the
  // gains' signs flipped to positive the sampled loop has det = 1 + |K_v| > 1, so a pole outside
  // the unit circle; within 300 s the error must have grown past 10× its start.
  const ProximityRun run = fly_proximity(0.04, 0.8, -1.0, 300.0);
  std::printf("proximity PD with positive gains: |e| %.2f m -> %.2f m in %.0f s\n",
              run.e_lvlh.front().norm(), run.e_lvlh.back().norm(), run.t.back());
  EXPECT_GT(run.e_lvlh.back().norm(), 10.0 * run.e_lvlh.front().norm());
}

}  // namespace
}  // namespace lincov_mc::flight
