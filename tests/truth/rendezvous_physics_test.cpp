// Physics of the assembled 6-DOF truth model (truth/rendezvous_truth.hpp), integrated with
// Boost.Odeint's fixed-step RK4 (quaternions renormalised after each step): conservation of energy
// and angular momentum with perturbations and noise off, J2 nodal regression against the
// analytic rate, torque-free axisymmetric coning against the analytic solution, and orbit decay
// by drag against the analytic decay rate. (The gravity-gradient torque's zero at the principal-
// axis equilibrium is tested at function level in dynamics_test.cpp.)
//
// No randomness: every input is fixed; each bound is stated with its reason at the test.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <boost/numeric/odeint.hpp>
#include <boost/numeric/odeint/external/eigen/eigen.hpp>
#include <cmath>
#include <functional>
#include <lincov_mc/core/rotation.hpp>
#include <lincov_mc/truth/rendezvous_truth.hpp>

namespace lincov_mc::truth {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::Vector4d;
using Eigen::VectorXd;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

/// A plain model: point-mass + J2 gravity, aero and gravity-gradient torques switchable, no noise.
RendezvousTruthOptions plain_options() {
  RendezvousTruthOptions o;
  o.object.mass_kg = 2000.0;
  o.object.inertia_kg_m2 = Vector3d(2500.0, 3000.0, 1500.0).asDiagonal();
  o.object.aero.cd = 2.2;
  o.object.aero.area = 10.0;
  o.object.aero.r_cp_b = Vector3d(0.1, 0.0, 0.05);
  o.chaser.mass_kg = 500.0;
  o.chaser.inertia_kg_m2 = Vector3d(150.0, 200.0, 180.0).asDiagonal();
  o.chaser.aero.cd = 2.2;
  o.chaser.aero.area = 4.0;
  o.chaser.aero.r_cp_b = Vector3d(0.05, 0.0, 0.02);
  return o;
}

/// Circular orbit of radius a, inclination i, ascending node on inertial x, at the node.
void circular_orbit(double mu, double a, double inc, Vector3d& r, Vector3d& v) {
  r = Vector3d(a, 0.0, 0.0);
  v = std::sqrt(mu / a) * Vector3d(0.0, std::cos(inc), std::sin(inc));
}

/// A state: object on a circular orbit at altitude h, chaser 1 km below in the same plane,
/// given attitudes and body rates.
VectorXd initial_state(const RendezvousTruth& m, double altitude_m, double inc, const Vector3d& w_o,
                       const Vector3d& w_c) {
  const RendezvousOffsets& o = m.value_offsets();
  VectorXd x = m.layout().zero_value();
  Vector3d r, v;
  circular_orbit(m.options().gravity.mu, m.options().gravity.radius + altitude_m, inc, r, v);
  x.segment<3>(o.r_o) = r;
  x.segment<3>(o.v_o) = v;
  circular_orbit(m.options().gravity.mu, m.options().gravity.radius + altitude_m - 1000.0, inc, r,
                 v);
  x.segment<3>(o.r_c) = r;
  x.segment<3>(o.v_c) = v;
  x.segment<4>(o.q_o) = core::rotvec_to_quat(Vector3d(0.3, -0.2, 0.1));
  x.segment<4>(o.q_c) = core::rotvec_to_quat(Vector3d(-0.5, 0.4, 1.0));
  x.segment<3>(o.w_o) = w_o;
  x.segment<3>(o.w_c) = w_c;
  return x;
}

/// Integrates ẋ = f(x, 0, 0) with RK4 at step h from 0 to t_end (a whole number of steps),
/// calling observe(t, x) at every step (and at 0).
VectorXd integrate(const RendezvousTruth& m, VectorXd x, double t_end, double h,
                   const std::function<void(double, const VectorXd&)>& observe = {}) {
  namespace odeint = boost::numeric::odeint;
  odeint::runge_kutta4<VectorXd, double, VectorXd, double, odeint::vector_space_algebra> stepper;
  const Vector3d u = Vector3d::Zero();
  const VectorXd w = VectorXd::Zero(m.noise_layout().error_size());
  auto rhs = [&](const VectorXd& xx, VectorXd& dx, double) { dx = m.rate(xx, u, w); };
  const int steps = static_cast<int>(std::lround(t_end / h));
  if (observe) observe(0.0, x);
  for (int k = 0; k < steps; ++k) {
    stepper.do_step(rhs, x, k * h, h);
    for (const int q : {m.value_offsets().q_o, m.value_offsets().q_c}) {
      x.segment<4>(q).normalize();
    }
    if (observe) observe((k + 1) * h, x);
  }
  return x;
}

struct Invariants {
  double orbital_energy;        // v²/2 − U(r) [m²/s²]
  Vector3d orbital_h;           // r × v [m²/s]
  double rotational_energy;     // ½ ωᵀ I ω [J]
  Vector3d angular_momentum_i;  // T_b_iᵀ I ω [N m s]
};

Invariants invariants(const RendezvousTruth& m, const VectorXd& x, bool chaser) {
  const RendezvousOffsets& o = m.value_offsets();
  const int r = chaser ? o.r_c : o.r_o;
  const int v = chaser ? o.v_c : o.v_o;
  const int q = chaser ? o.q_c : o.q_o;
  const int w = chaser ? o.w_c : o.w_o;
  const Matrix3d& I = (chaser ? m.options().chaser : m.options().object).inertia_kg_m2;
  const Vector3d rr = x.segment<3>(r);
  const Vector3d vv = x.segment<3>(v);
  const Vector3d ww = x.segment<3>(w);
  Invariants out;
  out.orbital_energy = 0.5 * vv.squaredNorm() - gravity_potential(rr, m.options().gravity);
  out.orbital_h = rr.cross(vv);
  out.rotational_energy = 0.5 * ww.dot(I * ww);
  out.angular_momentum_i = core::quat_to_dcm(Vector4d(x.segment<4>(q))).transpose() * (I * ww);
  return out;
}

TEST(RendezvousPhysics, EnergyAndAngularMomentumAreConservedWithoutPerturbations) {
  // Aero and gravity-gradient torques off, noise zero. Point mass: orbital energy and the whole
  // r × v conserved. J2 on: energy (with the J2 potential) and the polar component h_z conserved.
  // Torque-free rotation: ½ωᵀIω and the inertial angular momentum conserved.
  // One orbit at h = 0.5 s: RK4's error per step is ~(n h)⁵ ≈ 1e-15 (orbit) and (|ω| h)⁵/120 ≈
  // 1e-12 for |ω| = 2 deg/s; over 11 000 steps that stays below ~1e-9 relative.
  // Bound: 1e-9 relative for every invariant; a missing ω × Iω term or a wrong J2 potential
  // breaks them at 1e-3 or more.
  for (const double j2 : {0.0, kEarthJ2}) {
    RendezvousTruthOptions o = plain_options();
    o.gravity.j2 = j2;
    o.aerodynamics = false;
    o.gravity_gradient_torque = false;
    const RendezvousTruth m(o);
    const VectorXd x0 = initial_state(m, 400e3, 51.6 * kDeg, Vector3d(0.5, -1.0, 1.5) * kDeg,
                                      Vector3d(-1.2, 0.7, 0.9) * kDeg);
    const double period = 2.0 * kPi * std::sqrt(std::pow(kEarthRadius + 400e3, 3) / kEarthMu);
    const VectorXd x1 = integrate(m, x0, std::round(period / 0.5) * 0.5, 0.5);
    for (const bool chaser : {false, true}) {
      const Invariants a = invariants(m, x0, chaser);
      const Invariants b = invariants(m, x1, chaser);
      SCOPED_TRACE(::testing::Message() << "J2 = " << j2 << (chaser ? " chaser" : " object"));
      EXPECT_LT(std::abs(b.orbital_energy - a.orbital_energy), 1e-9 * std::abs(a.orbital_energy));
      if (j2 == 0.0) {
        EXPECT_LT((b.orbital_h - a.orbital_h).norm(), 1e-9 * a.orbital_h.norm());
      } else {
        EXPECT_LT(std::abs(b.orbital_h.z() - a.orbital_h.z()), 1e-9 * a.orbital_h.norm());
        // J2 does turn the orbit plane: h_x, h_y change by far more than the bound.
        EXPECT_GT((b.orbital_h - a.orbital_h).head<2>().norm(), 1e-4 * a.orbital_h.norm());
      }
      EXPECT_LT(std::abs(b.rotational_energy - a.rotational_energy), 1e-9 * a.rotational_energy);
      EXPECT_LT((b.angular_momentum_i - a.angular_momentum_i).norm(),
                1e-9 * a.angular_momentum_i.norm());
    }
  }
}

TEST(RendezvousPhysics, J2NodalRegressionMatchesTheAnalyticRate) {
  // Ω̇ = −(3/2) n J2 (R_e/p)² cos i (Vallado, secular rate). Measured node to node (ascending
  // crossings, Ω interpolated linearly between steps) over 5 orbits, so the short-period terms
  // repeat and cancel. The run starts from osculating elements, whose mean semi-major axis and
  // inclination differ from the osculating ones by O(J2 (R_e/a)²) ≈ 1e-3 relative, and the
  // analytic rate is first order in J2 (second-order terms ~J2 ≈ 1e-3 relative): bound 1 %
  // relative. A wrong J2 sign reverses the rate; J2 off makes it zero.
  RendezvousTruthOptions o = plain_options();
  o.aerodynamics = false;
  o.gravity_gradient_torque = false;
  const RendezvousTruth m(o);
  const double inc = 51.6 * kDeg;
  const double a = kEarthRadius + 400e3;
  const VectorXd x0 = initial_state(m, 400e3, inc, Vector3d::Zero(), Vector3d::Zero());
  const double n = std::sqrt(kEarthMu / (a * a * a));
  const double period = 2.0 * kPi / n;
  const int r = m.value_offsets().r_o;
  const int v = m.value_offsets().v_o;
  auto raan = [&](const VectorXd& x) {
    const Vector3d h = Vector3d(x.segment<3>(r)).cross(Vector3d(x.segment<3>(v)));
    return std::atan2(h.x(), -h.y());
  };
  std::vector<std::pair<double, double>> nodes;  // (t, Ω) at ascending node crossings
  double t_prev = 0.0;
  VectorXd x_prev = x0;
  integrate(m, x0, 5.2 * period, 5.0, [&](double t, const VectorXd& x) {
    if (t > 0.0 && x_prev(r + 2) < 0.0 && x(r + 2) >= 0.0) {
      const double s = -x_prev(r + 2) / (x(r + 2) - x_prev(r + 2));
      nodes.emplace_back(t_prev + s * (t - t_prev), raan(x_prev) + s * (raan(x) - raan(x_prev)));
    }
    t_prev = t;
    x_prev = x;
  });
  ASSERT_GE(nodes.size(), 4u);
  // Start at the node at t = 0 (Ω = 0 by construction).
  const double rate = (nodes.back().second - raan(x0)) / nodes.back().first;
  const double expected = -1.5 * n * kEarthJ2 * std::pow(kEarthRadius / a, 2) * std::cos(inc);
  std::printf("nodal regression: measured %.6e rad/s, analytic %.6e rad/s (%.3f deg/day)\n", rate,
              expected, expected * 86400.0 / kDeg);
  EXPECT_NEAR(rate, expected, 0.01 * std::abs(expected));
}

TEST(RendezvousPhysics, TorqueFreeAxisymmetricBodyConesAsTheAnalyticSolution) {
  // Chaser with I = diag(I_t, I_t, I_a), no torques. Euler's equations give ω_z constant and the
  // transverse rate turning in body axes at λ = (I_a − I_t) ω_z / I_t:
  //   ω_x = ω_t cos λt,  ω_y = ω_t sin λt;
  // the inertial angular momentum H is fixed, the symmetry axis keeps its angle to H and
  // precesses about Ĥ at |H|/I_t. RK4 at h = 0.01 s with |ω| ≈ 0.11 rad/s: local error
  // (|ω| h)⁵/120 ≈ 1e-17, 3000 steps: bound 1e-10 on rates [rad/s] and angles [rad].
  RendezvousTruthOptions o = plain_options();
  o.aerodynamics = false;
  o.gravity_gradient_torque = false;
  const double It = 200.0;
  const double Ia = 120.0;
  o.chaser.inertia_kg_m2 = Vector3d(It, It, Ia).asDiagonal();
  const RendezvousTruth m(o);
  const double wt = 0.05;
  const double wz = 0.1;
  const VectorXd x0 = initial_state(m, 400e3, 0.3, Vector3d::Zero(), Vector3d(wt, 0.0, wz));
  const RendezvousOffsets& off = m.value_offsets();
  const double T = 30.0;
  const VectorXd x1 = integrate(m, x0, T, 0.01);
  const double lambda = (Ia - It) * wz / It;
  const Vector3d w_expected(wt * std::cos(lambda * T), wt * std::sin(lambda * T), wz);
  EXPECT_LT((x1.segment<3>(off.w_c) - w_expected).norm(), 1e-10);

  auto axis_i = [&](const VectorXd& x) {
    return Vector3d(core::quat_to_dcm(Vector4d(x.segment<4>(off.q_c))).transpose() *
                    Vector3d::UnitZ());
  };
  const Vector3d H = core::quat_to_dcm(Vector4d(x0.segment<4>(off.q_c))).transpose() *
                     (o.chaser.inertia_kg_m2 * Vector3d(x0.segment<3>(off.w_c)));
  const Vector3d h = H.normalized();
  const Vector3d z0 = axis_i(x0);
  const Vector3d z1 = axis_i(x1);
  // Nutation angle constant.
  EXPECT_NEAR(std::acos(h.dot(z1)), std::acos(h.dot(z0)), 1e-10);
  // Precession about Ĥ by |H|/I_t · T (< π here, so no wrap).
  const Vector3d p0 = (z0 - h.dot(z0) * h).normalized();
  const Vector3d p1 = (z1 - h.dot(z1) * h).normalized();
  const double turned = std::atan2(h.dot(p0.cross(p1)), p0.dot(p1));
  EXPECT_NEAR(turned, H.norm() / It * T, 1e-10);
}

TEST(RendezvousPhysics, DragDecaysTheOrbitAtTheAnalyticRate) {
  // Circular orbit at 300 km, drag only (J2 and torques off; a non-rotating atmosphere so the
  // textbook rate holds): da/dt = −ρ(a) (C_d A/m) √(μ a). Over one orbit Δa ≈ −50 m, with a
  // from the energy, a = −μ/(2E). The density changes by Δa/H ≈ 0.1 % over the orbit and the
  // orbit stays circular to O(Δa/a): bound 1 % relative on Δa. Without drag Δa = 0 (checked:
  // |Δa| < 1e-4 m, RK4 energy error ~1e-12 relative).
  for (const bool drag : {true, false}) {
    RendezvousTruthOptions o = plain_options();
    o.gravity.j2 = 0.0;
    o.gravity_gradient_torque = false;
    o.aerodynamics = drag;
    o.atmosphere.earth_rate = 0.0;
    const RendezvousTruth m(o);
    const double alt = 300e3;
    const double a0 = kEarthRadius + alt;
    const VectorXd x0 = initial_state(m, alt, 51.6 * kDeg, Vector3d::Zero(), Vector3d::Zero());
    const double period = 2.0 * kPi * std::sqrt(a0 * a0 * a0 / kEarthMu);
    const double t_end = std::round(period / 5.0) * 5.0;
    const VectorXd x1 = integrate(m, x0, t_end, 5.0);
    auto sma = [&](const VectorXd& x) {
      const Vector3d r = x.segment<3>(m.value_offsets().r_o);
      const Vector3d v = x.segment<3>(m.value_offsets().v_o);
      return -kEarthMu / (2.0 * (0.5 * v.squaredNorm() - kEarthMu / r.norm()));
    };
    const double da = sma(x1) - sma(x0);
    if (!drag) {
      EXPECT_LT(std::abs(da), 1e-4);
      continue;
    }
    const double rho =
        atmosphere_density(Vector3d(a0, 0.0, 0.0), AtmosphereParams<double>{}, o.atmosphere);
    const double ballistic = o.object.aero.cd * o.object.aero.area / o.object.mass_kg;
    const double expected = -rho * ballistic * std::sqrt(kEarthMu * a0) * t_end;
    std::printf("drag decay over one orbit: %.4f m (analytic %.4f m)\n", da, expected);
    EXPECT_LT(da, 0.0);
    EXPECT_NEAR(da, expected, 0.01 * std::abs(expected));
  }
}

}  // namespace
}  // namespace lincov_mc::truth
