// Tests of the Clohessy–Wiltshire solution in this project's LVLH frame (cw.hpp): the STM against
// numerical integration of the CW equations, its group property and Jet derivative, the coelliptic
// drift, the process-noise integral against Van Loan's matrix exponential, and CW targeting.
#include "lincov_mc/core/cw.hpp"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>
#include <utility>

#include "test_support.hpp"

namespace lincov_mc::core {
namespace {

using ::lincov_mc::testing::CompareMatrices;
using ::lincov_mc::testing::kLooseTol;
using ::lincov_mc::testing::kMediumTol;
using ::lincov_mc::testing::kTightTol;
using ::lincov_mc::testing::MatrixCompareType;
using ::lincov_mc::testing::TestRng;

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

constexpr double kN = 0.0011313;  // LEO mean motion, ~400 km [rad/s]

/// Φ(t) by classical RK4 on dΦ/dt = A Φ with a fixed step (n h ≈ 5e-4: truncation ~1e-16).
Mat6 integrate_stm_rk4(double n, double t, int steps) {
  const Mat6 a = cw_dynamics_matrix(n);
  const double h = t / steps;
  Mat6 phi = Mat6::Identity();
  for (int i = 0; i < steps; ++i) {
    const Mat6 k1 = a * phi;
    const Mat6 k2 = a * (phi + 0.5 * h * k1);
    const Mat6 k3 = a * (phi + 0.5 * h * k2);
    const Mat6 k4 = a * (phi + h * k3);
    phi += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return phi;
}

/// Φ in nondimensional units (time 1/n, velocity n · length): S⁻¹ Φ S with S = diag(I, n I).
/// Its entries are O(1 + n t), so a norm-relative comparison is meaningful for every block.
Mat6 nondimensional(const Mat6& phi, double n) {
  Vec6 s;
  s << 1.0, 1.0, 1.0, n, n, n;
  return s.cwiseInverse().asDiagonal() * phi * s.asDiagonal();
}

/// Van Loan (1978): exp([[−A, Q], [0, Aᵀ]] t) = [[·, Φ⁻¹Qd], [0, Φᵀ]].
std::pair<Mat6, Mat6> van_loan(double n, double t, const Eigen::Vector3d& psd) {
  Eigen::Matrix<double, 12, 12> m = Eigen::Matrix<double, 12, 12>::Zero();
  const Mat6 a = cw_dynamics_matrix(n);
  Mat6 q = Mat6::Zero();
  q.bottomRightCorner<3, 3>() = psd.asDiagonal();
  m.topLeftCorner<6, 6>() = -a * t;
  m.topRightCorner<6, 6>() = q * t;
  m.bottomRightCorner<6, 6>() = a.transpose() * t;
  const Eigen::Matrix<double, 12, 12> e = m.exp();
  const Mat6 phi = e.bottomRightCorner<6, 6>().transpose();
  const Mat6 qd = phi * e.topRightCorner<6, 6>();
  return {phi, 0.5 * (qd + qd.transpose())};
}

/// A covariance scaled to correlation form by the reference's diagonal: C_ij / √(R_ii R_jj).
Mat6 normalized_by(const Mat6& c, const Mat6& ref) {
  const Vec6 s = ref.diagonal().cwiseSqrt().cwiseInverse();
  return s.asDiagonal() * c * s.asDiagonal();
}

TEST(CwTest, StmIsIdentityAtZero) {
  EXPECT_TRUE(CompareMatrices(cw_stm(kN, 0.0), Mat6::Identity(), 0.0));
}

TEST(CwTest, TimeArgumentConvertsToTheScalarOfN) {
  EXPECT_TRUE(CompareMatrices(cw_stm(kN, 600), cw_stm(kN, 600.0), 0.0));
}

TEST(CwTest, BlocksAssembleTheStm) {
  const CwBlocks<double> b = cw_blocks(kN, 700.0);
  const Mat6 phi = cw_stm(kN, 700.0);
  EXPECT_TRUE(CompareMatrices(phi.topLeftCorner<3, 3>(), b.rr, 0.0));
  EXPECT_TRUE(CompareMatrices(phi.topRightCorner<3, 3>(), b.rv, 0.0));
  EXPECT_TRUE(CompareMatrices(phi.bottomLeftCorner<3, 3>(), b.vr, 0.0));
  EXPECT_TRUE(CompareMatrices(phi.bottomRightCorner<3, 3>(), b.vv, 0.0));
}

TEST(CwTest, DynamicsMatrixIsTheCwEquations) {
  // ẍ = −2n ż, ÿ = −n² y, z̈ = 2n ẋ + 3n² z.
  const Vec6 s = (Vec6() << 1.0, 2.0, 3.0, 4.0, 5.0, 6.0).finished();
  const Vec6 d = cw_dynamics_matrix(kN) * s;
  EXPECT_TRUE(CompareMatrices(d.head<3>(), s.tail<3>(), 0.0));
  EXPECT_DOUBLE_EQ(d(3), -2 * kN * 6.0);
  EXPECT_DOUBLE_EQ(d(4), -kN * kN * 2.0);
  EXPECT_DOUBLE_EQ(d(5), 2 * kN * 4.0 + 3 * kN * kN * 3.0);
}

TEST(CwTest, StmMatchesNumericalIntegration) {
  struct Case {
    double n;
    double t;
  };
  // LEO short, Example A's 20-min transfer, 3 LEO orbits, GEO half a day, backwards.
  for (const Case c : {Case{kN, 10.0}, Case{kN, 1200.0}, Case{kN, 3 * 5554.0},
                       Case{7.2921e-5, 43200.0}, Case{kN, -900.0}}) {
    const int steps = static_cast<int>(std::ceil(std::abs(c.n * c.t) / 5e-4)) + 10;
    const Mat6 phi_rk4 = integrate_stm_rk4(c.n, c.t, steps);
    EXPECT_TRUE(CompareMatrices(nondimensional(cw_stm(c.n, c.t), c.n), nondimensional(phi_rk4, c.n),
                                1e-10, MatrixCompareType::kNormRelative))
        << "n = " << c.n << ", t = " << c.t;
    // Entry by entry where the entry is not small against its block (RK4's absolute error is
    // ~1e-14 of the block's scale).
    const Mat6 phi = cw_stm(c.n, c.t);
    for (int r = 0; r < 6; ++r) {
      for (int col = 0; col < 6; ++col) {
        const double scale =
            nondimensional(phi_rk4, c.n).block(r / 3 * 3, col / 3 * 3, 3, 3).cwiseAbs().maxCoeff();
        const double entry = std::abs(nondimensional(phi_rk4, c.n)(r, col));
        if (entry > 1e-3 * scale) {
          EXPECT_NEAR(phi(r, col), phi_rk4(r, col), 1e-9 * std::abs(phi_rk4(r, col)))
              << "entry (" << r << ", " << col << "), n = " << c.n << ", t = " << c.t;
        }
      }
    }
  }
}

TEST(CwTest, StmGroupProperty) {
  TestRng rng(200);
  for (int i = 0; i < 50; ++i) {
    const double t1 = rng.uniform(-6000.0, 6000.0);
    const double t2 = rng.uniform(-6000.0, 6000.0);
    // Nondimensional: entries O(n t) ≤ ~40, products rounded at ~eps · 40².
    EXPECT_TRUE(CompareMatrices(nondimensional(cw_stm(kN, t1 + t2), kN),
                                nondimensional(Mat6(cw_stm(kN, t2) * cw_stm(kN, t1)), kN), 1e-13,
                                MatrixCompareType::kNormRelative));
    EXPECT_TRUE(CompareMatrices(nondimensional(Mat6(cw_stm(kN, t1) * cw_stm(kN, -t1)), kN),
                                Mat6::Identity(), 1e-13, MatrixCompareType::kNormRelative));
  }
}

TEST(CwTest, StmTimeDerivativeByJetsIsAPhi) {
  using Jet2 = ceres::Jet<double, 2>;
  const Mat6 a = cw_dynamics_matrix(kN);
  for (double t : {0.0, 1e-3, 1.0, 300.0, 1200.0, 8000.0}) {
    // Seed t (component 0) and n (component 1).
    const Eigen::Matrix<Jet2, 6, 6> phi = cw_stm(Jet2(kN, 1), Jet2(t, 0));
    Mat6 dphi_dt;
    Mat6 dphi_dn;
    Mat6 value;
    for (int r = 0; r < 6; ++r) {
      for (int c = 0; c < 6; ++c) {
        value(r, c) = phi(r, c).a;
        dphi_dt(r, c) = phi(r, c).v(0);
        dphi_dn(r, c) = phi(r, c).v(1);
      }
    }
    EXPECT_TRUE(CompareMatrices(value, cw_stm(kN, t), 0.0));
    EXPECT_TRUE(CompareMatrices(dphi_dt, a * value, kMediumTol, MatrixCompareType::kNormRelative))
        << "t = " << t;
    EXPECT_TRUE(dphi_dn.allFinite());
  }
}

TEST(CwTest, SmallTimeEntriesHaveNoCancellation) {
  // θ − sin θ and 1 − cos θ are evaluated without cancellation: compare with their series.
  for (double theta : {1e-8, 1e-5, 1e-3, 0.1, 0.4999, 0.5001, 1.0}) {
    const long double th = theta;
    long double tms = 0.0L;
    long double term = th * th * th / 6.0L;
    for (int k = 1; k < 20; ++k) {
      tms += term;
      term *= -th * th / ((2.0L * k + 2.0L) * (2.0L * k + 3.0L));
    }
    EXPECT_NEAR(internal::theta_minus_sin(theta), static_cast<double>(tms),
                4 * kTightTol * static_cast<double>(tms))
        << "theta = " << theta;
    const double omc = 2.0 * std::pow(std::sin(theta / 2), 2);
    EXPECT_NEAR(internal::one_minus_cos(theta), omc, kTightTol * omc);
  }
  // Φrv(t) = t I + O(n t²) entry by entry for t = 1 ms.
  const double t = 1e-3;
  const CwBlocks<double> b = cw_blocks(kN, t);
  EXPECT_NEAR(b.rv(0, 0), t - 2.0 / 3.0 * kN * kN * t * t * t, 1e-24);
  const double th = kN * t;
  EXPECT_NEAR(b.rv(2, 0), kN * t * t * (1.0 - th * th / 12.0), 1e-24);
  EXPECT_NEAR(b.rr(0, 2), -kN * kN * kN * t * t * t, 1e-30);
}

TEST(CwTest, CoellipticOrbitDriftsForward) {
  // z = −1000 m, ẋ = 1.5 n 1000: altitude constant, downrange grows at 1.5 n 1000 m/s.
  const double dh = 1000.0;
  const Vec6 s0 = (Vec6() << -5000.0, 0.0, -dh, 1.5 * kN * dh, 0.0, 0.0).finished();
  for (double t : {60.0, 1200.0, 5554.0, 20000.0}) {
    const Vec6 s = cw_stm(kN, t) * s0;
    EXPECT_NEAR(s(2), -dh, 1e-9);
    EXPECT_NEAR(s(0), -5000.0 + 1.5 * kN * dh * t, 1e-8);
    EXPECT_NEAR(s(3), 1.5 * kN * dh, 1e-12);
    EXPECT_NEAR(s(5), 0.0, 1e-12);
  }
  // The dynamics agree: z̈ = 2n ẋ + 3n² z = 0.
  EXPECT_NEAR((cw_dynamics_matrix(kN) * s0)(5), 0.0, 1e-18);
}

TEST(CwTest, ProcessNoiseMatchesVanLoan) {
  struct Case {
    double n;
    double t;
  };
  const Eigen::Vector3d psd(2.0e-9, 1.0e-9, 3.0e-9);  // [m²/s³]
  for (const Case c : {Case{kN, 1.0}, Case{kN, 10.0}, Case{kN, 600.0}, Case{kN, 1200.0},
                       Case{kN, 5554.0}, Case{1.0, 2.5}}) {
    const Mat6 qd = cw_process_noise(c.n, c.t, psd);
    const auto [phi_vl, qd_vl] = van_loan(c.n, c.t, psd);
    EXPECT_TRUE(CompareMatrices(phi_vl, cw_stm(c.n, c.t), 1e-10, MatrixCompareType::kNormRelative));
    // In correlation form (scaled by Van Loan's own σs): absolute 1e-10.
    EXPECT_TRUE(CompareMatrices(normalized_by(qd, qd_vl), normalized_by(qd_vl, qd_vl), 1e-10))
        << "n = " << c.n << ", t = " << c.t;
    EXPECT_TRUE(CompareMatrices(qd, qd.transpose(), 0.0));
  }
}

TEST(CwTest, ProcessNoiseSemigroupIdentity) {
  // Qd(t1 + t2) = Φ(t2) Qd(t1) Φ(t2)ᵀ + Qd(t2): checks the quadrature at the 1e-13 level, where
  // Van Loan itself is not accurate enough.
  const Eigen::Vector3d psd(2.0e-9, 1.0e-9, 3.0e-9);
  TestRng rng(201);
  for (int i = 0; i < 20; ++i) {
    const double t1 = rng.uniform(0.0, 6000.0);
    const double t2 = rng.uniform(0.0, 6000.0);
    const Mat6 phi2 = cw_stm(kN, t2);
    const Mat6 lhs = cw_process_noise(kN, t1 + t2, psd);
    const Mat6 rhs =
        phi2 * cw_process_noise(kN, t1, psd) * phi2.transpose() + cw_process_noise(kN, t2, psd);
    EXPECT_TRUE(CompareMatrices(normalized_by(lhs, lhs), normalized_by(rhs, lhs), 1e-13))
        << "t1 = " << t1 << ", t2 = " << t2;
  }
}

TEST(CwTest, ProcessNoiseShortTimeIsDoubleIntegrator) {
  // For n t ≪ 1 each axis is a double integrator: [[q t³/3, q t²/2], [q t²/2, q t]].
  const Eigen::Vector3d psd(2.0e-9, 1.0e-9, 3.0e-9);
  const double t = 1e-2;
  const Mat6 qd = cw_process_noise(kN, t, psd);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(qd(k, k), psd(k) * t * t * t / 3, 1e-8 * psd(k) * t * t * t);
    EXPECT_NEAR(qd(k, k + 3), psd(k) * t * t / 2, 1e-8 * psd(k) * t * t);
    EXPECT_NEAR(qd(k + 3, k + 3), psd(k) * t, 1e-8 * psd(k) * t);
  }
  EXPECT_TRUE(CompareMatrices(cw_process_noise(kN, 0.0, psd), Mat6::Zero(), 0.0));
}

TEST(CwTest, ProcessNoiseAxesDecouple) {
  // Crosstrack noise only excites the y block; in-plane noise never reaches y.
  const Mat6 qy = cw_process_noise(kN, 1500.0, Eigen::Vector3d(0.0, 1e-9, 0.0));
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) {
      const bool y_block = (r == 1 || r == 4) && (c == 1 || c == 4);
      if (!y_block) {
        EXPECT_EQ(qy(r, c), 0.0) << r << "," << c;
      }
    }
  }
  const Mat6 qxz = cw_process_noise(kN, 1500.0, Eigen::Vector3d(1e-9, 0.0, 1e-9));
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(qxz(1, k), 0.0);
    EXPECT_EQ(qxz(4, k), 0.0);
  }
}

TEST(CwTest, ProcessNoiseRejectsBadInput) {
  const Eigen::Vector3d psd(1e-9, 1e-9, 1e-9);
  EXPECT_THROW(cw_process_noise(0.0, 10.0, psd), std::invalid_argument);
  EXPECT_THROW(cw_process_noise(-kN, 10.0, psd), std::invalid_argument);
  EXPECT_THROW(cw_process_noise(kN, -1.0, psd), std::invalid_argument);
  EXPECT_THROW(cw_process_noise(kN, 10.0, Eigen::Vector3d(1e-9, -1e-9, 0.0)),
               std::invalid_argument);
  EXPECT_THROW(cw_process_noise(kN, 10.0, Eigen::Vector3d(1e-9, std::nan(""), 0.0)),
               std::invalid_argument);
}

TEST(CwTest, TargetingLandsAtAimPoint) {
  // Example A's transfer (docs/architecture.md): from 1300 m behind and 1000 m below, drifting on
  // the coelliptic, to the aim point x = −10 m on the v-bar, arriving 20 min later.
  const Eigen::Vector3d r0(-1300.0, 0.0, -1000.0);
  const Eigen::Vector3d v0(1.5 * kN * 1000.0, 0.0, 0.0);
  const Eigen::Vector3d r_des(-10.0, 0.0, 0.0);
  const double t_f = 1200.0;
  const Eigen::Vector3d dv = cw_targeting_dv(kN, t_f, r0, v0, r_des);
  Vec6 s0;
  s0 << r0, v0 + dv;
  const Vec6 s_f = cw_stm(kN, t_f) * s0;
  EXPECT_TRUE(CompareMatrices(s_f.head<3>(), r_des, 1e-9));
  EXPECT_LT(dv.norm(), 2.0);  // a ~1 m/s burn
  EXPECT_NEAR(dv.y(), 0.0, 1e-15);

  TestRng rng(202);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d r0r = rng.vector3(-3000.0, 3000.0);
    const Eigen::Vector3d v0r = rng.vector3(-2.0, 2.0);
    const Eigen::Vector3d rdr = rng.vector3(-100.0, 100.0);
    const double tf = rng.uniform(100.0, 2500.0);  // n t_f < π: Φrv regular
    const Eigen::Vector3d dvr = cw_targeting_dv(kN, tf, r0r, v0r, rdr);
    Vec6 s;
    s << r0r, v0r + dvr;
    EXPECT_TRUE(CompareMatrices((cw_stm(kN, tf) * s).head<3>(), rdr, 1e-8));
  }
}

TEST(CwTest, TargetingWorksWithJets) {
  // ∂Δv/∂r0 = −Φrv⁻¹ Φrr and ∂Δv/∂v0 = −I, through the LU solve with Jets.
  using Jet6 = ceres::Jet<double, 6>;
  const Eigen::Vector3d r0(-1300.0, 20.0, -1000.0);
  const Eigen::Vector3d v0(1.7, 0.01, -0.2);
  const Eigen::Vector3d r_des(-10.0, 0.0, 0.0);
  Vec3<Jet6> r0_j;
  Vec3<Jet6> v0_j;
  for (int k = 0; k < 3; ++k) {
    r0_j(k) = Jet6(r0(k), k);
    v0_j(k) = Jet6(v0(k), k + 3);
  }
  const Vec3<Jet6> dv =
      cw_targeting_dv(Jet6(kN), Jet6(1200.0), r0_j, v0_j, Vec3<Jet6>(r_des.cast<Jet6>()));
  Eigen::Matrix<double, 3, 6> j;
  for (int k = 0; k < 3; ++k) j.row(k) = dv(k).v.transpose();
  const CwBlocks<double> b = cw_blocks(kN, 1200.0);
  const Eigen::Matrix3d expected_r = -b.rv.partialPivLu().solve(b.rr);
  EXPECT_TRUE(
      CompareMatrices(j.leftCols<3>(), expected_r, kTightTol, MatrixCompareType::kNormRelative));
  EXPECT_TRUE(CompareMatrices(j.rightCols<3>(), -Eigen::Matrix3d::Identity(), kTightTol));
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(dv(k).a, cw_targeting_dv(kN, 1200.0, r0, v0, r_des)(k), kTightTol);
  }
}

}  // namespace
}  // namespace lincov_mc::core
