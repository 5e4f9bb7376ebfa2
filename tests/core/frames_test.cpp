// Tests of the LVLH frame and relative states (frames.hpp, Eqs. 108–110): axes, round trips, the
// sign of the frame rate (v_lvlh is the derivative of r_lvlh only with ω = r × v/|r|²), and the
// coelliptic drift of a lower circular orbit.
#include "lincov_mc/core/frames.hpp"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <Eigen/LU>  // determinant()
#include <cmath>
#include <numbers>

#include "lincov_mc/core/jacobian_check.hpp"
#include "test_support.hpp"

namespace lincov_mc::core {
namespace {

using ::lincov_mc::testing::CompareMatrices;
using ::lincov_mc::testing::kTightTol;
using ::lincov_mc::testing::MatrixCompareType;
using ::lincov_mc::testing::TestRng;

constexpr double kMuEarth = 3.986004418e14;  // [m³/s²]
constexpr double kRadius = 6778137.0;        // 400 km altitude [m]
constexpr double kPi = std::numbers::pi;

/// A random, mildly eccentric object orbit state.
InertialState<double> random_object_state(TestRng& rng) {
  InertialState<double> s =
      circular_orbit_state(kMuEarth, rng.uniform(6.6e6, 7.5e6), rng.uniform(0.0, kPi),
                           rng.uniform(0.0, 2 * kPi), rng.uniform(0.0, 2 * kPi));
  s.v_i += rng.vector3(-50.0, 50.0);
  return s;
}

TEST(FramesTest, CircularOrbitState) {
  const double incl = 0.9;
  const InertialState<double> s = circular_orbit_state(kMuEarth, kRadius, incl, 0.3, 1.1);
  EXPECT_NEAR(s.r_i.norm(), kRadius, 1e-8);
  EXPECT_NEAR(s.v_i.norm(), std::sqrt(kMuEarth / kRadius), 1e-11);
  EXPECT_NEAR(s.r_i.dot(s.v_i) / (s.r_i.norm() * s.v_i.norm()), 0.0, kTightTol);
  const Eigen::Vector3d h = s.r_i.cross(s.v_i);
  EXPECT_NEAR(h.z() / h.norm(), std::cos(incl), kTightTol);
  EXPECT_NEAR(mean_motion(kMuEarth, kRadius), std::sqrt(kMuEarth / std::pow(kRadius, 3)), 1e-18);
}

TEST(FramesTest, LvlhAxesOrthonormalRightHanded) {
  TestRng rng(100);
  for (int i = 0; i < 100; ++i) {
    const InertialState<double> o = random_object_state(rng);
    const Eigen::Matrix3d t_lvlh_i = dcm_lvlh_from_inertial(o.r_i, o.v_i);
    EXPECT_TRUE(
        CompareMatrices(t_lvlh_i * t_lvlh_i.transpose(), Eigen::Matrix3d::Identity(), kTightTol));
    EXPECT_NEAR(t_lvlh_i.determinant(), 1.0, kTightTol);
    // z = r̂ (altitude), y = ĥ (crosstrack), x = y × z (downrange).
    EXPECT_TRUE(CompareMatrices(t_lvlh_i.row(2).transpose(), o.r_i.normalized(), kTightTol));
    EXPECT_TRUE(
        CompareMatrices(t_lvlh_i.row(1).transpose(), o.r_i.cross(o.v_i).normalized(), kTightTol));
    EXPECT_GT(t_lvlh_i.row(0).dot(o.v_i), 0.0);  // x points forward
    // The object itself sits at the origin, r̂ maps to +z.
    EXPECT_TRUE(CompareMatrices(t_lvlh_i * o.r_i, Eigen::Vector3d(0, 0, o.r_i.norm()), 1e-8));
  }
}

TEST(FramesTest, CircularOrbitDownrangeIsVelocityAndRateIsPlusNy) {
  TestRng rng(101);
  for (int i = 0; i < 20; ++i) {
    const double radius = rng.uniform(6.6e6, 4.3e7);
    const InertialState<double> o =
        circular_orbit_state(kMuEarth, radius, rng.uniform(0.0, kPi), rng.uniform(0.0, 2 * kPi),
                             rng.uniform(0, 2 * kPi));
    const Eigen::Matrix3d t_lvlh_i = dcm_lvlh_from_inertial(o.r_i, o.v_i);
    EXPECT_TRUE(CompareMatrices(t_lvlh_i.row(0).transpose(), o.v_i.normalized(), kTightTol));
    const double n = mean_motion(kMuEarth, radius);
    EXPECT_TRUE(CompareMatrices(t_lvlh_i * orbit_rate_inertial(o.r_i, o.v_i),
                                Eigen::Vector3d(0, n, 0), kTightTol,
                                MatrixCompareType::kNormRelative));
  }
}

// The hand-written ∂[r_lvlh; v_lvlh]/∂[r_o; v_o; r_c; v_c] against Ceres autodiff at 24 random
// object orbits (6600–7500 km, any plane, ±50 m/s off circular) and chasers 0.5 m–20 km away;
// core/jacobian_check.hpp's norm (relative per entry, floored per row block), tolerance 1e-8.
TEST(FramesTest, RelativeStateJacobianMatchesAutodiff) {
  TestRng rng(103);
  JacobianCheckResult total;
  for (int i = 0; i < 24; ++i) {
    const InertialState<double> o = random_object_state(rng);
    const double range = std::pow(10.0, rng.uniform(std::log10(0.5), std::log10(2e4)));
    const Eigen::Vector3d r_lvlh = range * rng.vector3(-1.0, 1.0).normalized();
    const Eigen::Vector3d v_lvlh = rng.vector3(-2.0, 2.0);
    const InertialState<double> c = chaser_from_relative_lvlh(o.r_i, o.v_i, r_lvlh, v_lvlh);
    Eigen::VectorXd x(12);
    x << o.r_i, o.v_i, c.r_i, c.v_i;
    auto f = [](const auto& q) {
      using T = typename std::decay_t<decltype(q)>::Scalar;
      const RelativeStateLvlh<T> rel =
          relative_state_lvlh(q.template segment<3>(0), q.template segment<3>(3),
                              q.template segment<3>(6), q.template segment<3>(9));
      VecX<T> out(6);
      out << rel.r_lvlh, rel.v_lvlh;
      return out;
    };
    accumulate(total, check_jacobian("relative_state_lvlh", f, 12, 6, x,
                                     relative_state_lvlh_jacobian(o.r_i, o.v_i, c.r_i, c.v_i)));
  }
  EXPECT_EQ(total.points, 24);
  EXPECT_TRUE(total.pass) << format_jacobian_check_line(total);
}

// The (object, relative LVLH) → (object, chaser inertial) covariance map against the same map
// through Ceres autodiff of chaser_from_relative_lvlh() (what the systems used before), at 24
// random geometries with random σ (0.1 m–1 km, 1e-4–1 m/s). Bound: every entry within 1e-9 of
// √(P_ii P_jj): both are first-order maps of the same function, the hand path's only error is the
// 6×6 inverse's rounding (condition ~1e3·ε of the LVLH rotation rates).
TEST(FramesTest, ObjectChaserCovarianceMatchesAutodiffMap) {
  TestRng rng(104);
  for (int i = 0; i < 24; ++i) {
    const InertialState<double> o = random_object_state(rng);
    const double range = std::pow(10.0, rng.uniform(std::log10(0.5), std::log10(2e4)));
    const Eigen::Vector3d r_lvlh = range * rng.vector3(-1.0, 1.0).normalized();
    const Eigen::Vector3d v_lvlh = rng.vector3(-2.0, 2.0);
    auto sigma = [&](double lo, double hi) {
      Eigen::Vector3d s;
      for (int k = 0; k < 3; ++k)
        s(k) = std::pow(10.0, rng.uniform(std::log10(lo), std::log10(hi)));
      return s;
    };
    const Eigen::Matrix<double, 12, 12> D = object_and_relative_lvlh_covariance(
        o.r_i, o.v_i, sigma(0.1, 1e3), sigma(1e-4, 1.0), sigma(0.1, 1e3), sigma(1e-4, 1.0));
    const Eigen::Matrix<double, 12, 12> P =
        object_chaser_covariance_inertial(o.r_i, o.v_i, r_lvlh, v_lvlh, D);
    Eigen::VectorXd xbar(12);
    xbar << o.r_i, o.v_i, r_lvlh, v_lvlh;
    auto g = [](const auto& q) {
      using T = typename std::decay_t<decltype(q)>::Scalar;
      const InertialState<T> c =
          chaser_from_relative_lvlh(q.template segment<3>(0), q.template segment<3>(3),
                                    q.template segment<3>(6), q.template segment<3>(9));
      VecX<T> out(12);
      out << q.template head<6>(), c.r_i, c.v_i;
      return out;
    };
    const Eigen::MatrixXd J = autodiff_jacobian(g, 12, 12, xbar);
    const Eigen::MatrixXd P_ad = (J * D) * J.transpose();
    double worst = 0.0;
    for (int r = 0; r < 12; ++r) {
      for (int c = 0; c < 12; ++c) {
        worst =
            std::max(worst, std::abs(P(r, c) - P_ad(r, c)) / std::sqrt(P_ad(r, r) * P_ad(c, c)));
      }
    }
    EXPECT_LT(worst, 1e-9) << "geometry " << i;
  }
}

TEST(FramesTest, RelativeStateRoundTrip) {
  TestRng rng(102);
  for (int i = 0; i < 100; ++i) {
    const InertialState<double> o = random_object_state(rng);
    const Eigen::Vector3d r_lvlh = rng.vector3(-5000.0, 5000.0);
    const Eigen::Vector3d v_lvlh = rng.vector3(-5.0, 5.0);
    const InertialState<double> c = chaser_from_relative_lvlh(o.r_i, o.v_i, r_lvlh, v_lvlh);
    const RelativeStateLvlh<double> rel = relative_state_lvlh(o.r_i, o.v_i, c.r_i, c.v_i);
    // Absolute errors: rounding of the 7e6 m inertial positions and 7.5e3 m/s velocities.
    EXPECT_TRUE(CompareMatrices(rel.r_lvlh, r_lvlh, 1e-8));
    EXPECT_TRUE(CompareMatrices(rel.v_lvlh, v_lvlh, 1e-11));
    // And the other way round.
    const InertialState<double> c2 =
        chaser_from_relative_lvlh(o.r_i, o.v_i, rel.r_lvlh, rel.v_lvlh);
    EXPECT_TRUE(CompareMatrices(c2.r_i, c.r_i, 1e-8));
    EXPECT_TRUE(CompareMatrices(c2.v_i, c.v_i, 1e-11));
  }
}

TEST(FramesTest, LvlhVelocityIsDerivativeOfLvlhPosition) {
  // Object and chaser on Keplerian circular orbits; t is a Jet, so d r_lvlh/dt is exact. Eq. 109
  // with ω = r × v/|r|² matches it; the sign printed in Eq. 110 (v × r) does not.
  using Jet1 = ceres::Jet<double, 1>;
  TestRng rng(103);
  for (int i = 0; i < 20; ++i) {
    const double r_o = rng.uniform(6.6e6, 7.5e6);
    const double r_c = r_o + rng.uniform(-3000.0, 3000.0);
    const double incl = rng.uniform(0.1, 1.5);
    const double raan = rng.uniform(0.0, 2 * kPi);
    const double u_o = rng.uniform(0.0, 2 * kPi);
    const double u_c = u_o + rng.uniform(-1e-3, 1e-3);
    const double d_incl = rng.uniform(-1e-4, 1e-4);
    const Jet1 t(rng.uniform(0.0, 3000.0), 0);
    const Jet1 mu(kMuEarth);
    const Jet1 n_o = mean_motion(mu, Jet1(r_o));
    const Jet1 n_c = mean_motion(mu, Jet1(r_c));
    const InertialState<Jet1> o =
        circular_orbit_state(mu, Jet1(r_o), Jet1(incl), Jet1(raan), Jet1(u_o) + n_o * t);
    const InertialState<Jet1> c =
        circular_orbit_state(mu, Jet1(r_c), Jet1(incl + d_incl), Jet1(raan), Jet1(u_c) + n_c * t);
    // The Jets carry d/dt of the inertial states: check v = dr/dt first.
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(o.r_i(k).v(0), o.v_i(k).a, 1e-8);
    }
    const RelativeStateLvlh<Jet1> rel = relative_state_lvlh(o.r_i, o.v_i, c.r_i, c.v_i);
    Eigen::Vector3d dr_dt;
    Eigen::Vector3d v_lvlh;
    for (int k = 0; k < 3; ++k) {
      dr_dt(k) = rel.r_lvlh(k).v(0);
      v_lvlh(k) = rel.v_lvlh(k).a;
    }
    EXPECT_TRUE(CompareMatrices(v_lvlh, dr_dt, 1e-8));
    // With the literal Eq. 110 (v × r) the "velocity" is off by 2 ω × r.
    Eigen::Vector3d r_o_i, v_o_i, r_c_i, v_c_i;
    for (int k = 0; k < 3; ++k) {
      r_o_i(k) = o.r_i(k).a;
      v_o_i(k) = o.v_i(k).a;
      r_c_i(k) = c.r_i(k).a;
      v_c_i(k) = c.v_i(k).a;
    }
    const Eigen::Vector3d omega_literal = v_o_i.cross(r_o_i) / r_o_i.squaredNorm();
    const Eigen::Vector3d v_literal =
        dcm_lvlh_from_inertial(r_o_i, v_o_i) * (v_c_i - v_o_i - omega_literal.cross(r_c_i - r_o_i));
    EXPECT_GT((v_literal - dr_dt).norm(), 1e-4 * (r_c_i - r_o_i).norm() * n_o.a);
  }
}

TEST(FramesTest, CoellipticOrbitBelowDriftsForward) {
  // Chaser on a circular orbit Δh = 1000 m below the object, same argument of latitude: the
  // relative state is (0, 0, −Δh) drifting forward at (n_c − n)(R − Δh) ≈ 1.5 n Δh.
  const double dh = 1000.0;
  const InertialState<double> o = circular_orbit_state(kMuEarth, kRadius, 0.9, 0.3, 1.1);
  const InertialState<double> c = circular_orbit_state(kMuEarth, kRadius - dh, 0.9, 0.3, 1.1);
  const RelativeStateLvlh<double> rel = relative_state_lvlh(o.r_i, o.v_i, c.r_i, c.v_i);
  EXPECT_TRUE(CompareMatrices(rel.r_lvlh, Eigen::Vector3d(0, 0, -dh), 1e-8));
  const double n = mean_motion(kMuEarth, kRadius);
  const double n_c = mean_motion(kMuEarth, kRadius - dh);
  EXPECT_NEAR(rel.v_lvlh.x(), (n_c - n) * (kRadius - dh), 1e-9);
  EXPECT_NEAR(rel.v_lvlh.x(), 1.5 * n * dh, 1.5 * n * dh * 1e-3);  // linearization, Δh/R ≈ 1.5e-4
  EXPECT_GT(rel.v_lvlh.x(), 0.0);
  EXPECT_NEAR(rel.v_lvlh.y(), 0.0, 1e-11);
  EXPECT_NEAR(rel.v_lvlh.z(), 0.0, 1e-11);
}

}  // namespace
}  // namespace lincov_mc::core
