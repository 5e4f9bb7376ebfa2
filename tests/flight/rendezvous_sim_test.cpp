// Closed-loop checks of the 6-DOF flight software that need a simulation (issue 5, "Checks"):
// the filter's NEES over a 50-run Monte Carlo, CW targeting of a nonlinear two-body + J2
// transfer, and attitude-controller tracking of a pointing command. The "truth" here is a small
// self-contained simulator built from the flight computer's own models (the truth reduced to what
// the filter models); the truth/ integrator is another engineer's work in progress.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <boost/math/distributions/chi_squared.hpp>
#include <cmath>
#include <cstdio>
#include <random>

#include "lincov_mc/core/cw.hpp"
#include "lincov_mc/core/frames.hpp"
#include "lincov_mc/flight/rendezvous_control.hpp"
#include "lincov_mc/flight/rendezvous_guidance.hpp"
#include "lincov_mc/flight/rendezvous_nav.hpp"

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
        apply_update(xh, P, r_sc, star_camera_jacobian(xh, p), R_sc, p.gate_probability);
        const Eigen::Vector2d z = optical_prediction<double>(x_true, Vector3d::Zero(), p) +
                                  p.sigma_optrk * Eigen::Vector2d(rnd(), rnd());
        const VectorXd r_op = z - optical_prediction<double>(xh, Vector3d::Zero(), p);
        const MatrixXd R_op = p.sigma_optrk * p.sigma_optrk * MatrixXd::Identity(2, 2);
        apply_update(xh, P, r_op, optical_jacobian(xh, Vector3d::Zero(), p), R_op,
                     p.gate_probability);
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
  const std::vector<double> times = {40.0, 100.0, 160.0, 200.0};
  const auto [lo, hi] = anees_bounds(runs, I::kErrorSize, static_cast<int>(times.size()), 0.01);
  const std::vector<double> anees = average_nees(runs, times, 100.0, Vector3d(1e-5, 0, 0));
  for (std::size_t i = 0; i < times.size(); ++i) {
    std::printf("  unmodeled errors on: t = %5.0f s  ANEES = %.3f (upper bound %.3f)\n", times[i],
                anees[i], hi);
  }
  EXPECT_GT(anees.back(), hi);
}

}  // namespace
}  // namespace lincov_mc::flight
