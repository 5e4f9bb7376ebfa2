// Tests of truth/rendezvous_truth.hpp (the assembled 6-DOF truth model) and of its Jacobian
// checks (truth/rendezvous_checks.hpp): the layout from the scenarios (81 error states for
// Example A, 81 + 3·3 for Example B), every hand-written Jacobian against autodiff of the
// assembled functions, the error-rate mechanism against a finite difference of the flow, and a
// deliberately broken Jacobian that the check must catch.
//
// Not statistical: every check is deterministic at fixed seeds; the Jacobian verdict is
// core::compare_jacobians' relative norm ≤ 1e-8 (columns grouped by input block).

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <lincov_mc/core/jacobian_check.hpp>
#include <lincov_mc/core/scenario.hpp>
#include <lincov_mc/systems/rendezvous_scenario.hpp>
#include <lincov_mc/truth/check_points.hpp>
#include <lincov_mc/truth/rendezvous_checks.hpp>
#include <lincov_mc/truth/rendezvous_truth.hpp>
#include <string>
#include <vector>

#include "lincov_mc/systems/registry.hpp"
#include "lincov_mc/systems/rendezvous_sections.hpp"

namespace lincov_mc::truth {
namespace {

using core::JacobianCheckResult;

constexpr std::uint64_t kSeed = 20270104;
/// Points per check: the issue asks for at least 20.
constexpr int kCheckPoints = 24;

std::filesystem::path shipped(const char* name) {
  return std::filesystem::path(LINCOV_MC_SOURCE_DIR) / "scenarios" / name;
}

const JacobianCheckResult* find(const std::vector<JacobianCheckResult>& rs,
                                const std::string& name) {
  for (const auto& r : rs) {
    if (r.function == name) return &r;
  }
  return nullptr;
}

void expect_all_pass(const std::vector<JacobianCheckResult>& results, int points) {
  std::printf("\n%s", core::format_jacobian_check_table(results).c_str());
  for (const auto& r : results) {
    EXPECT_TRUE(r.pass) << core::format_jacobian_check_line(r) << " worst block "
                        << r.worst_input_block;
    EXPECT_EQ(r.points, points) << r.function;
  }
}

TEST(RendezvousTruthLayout, ExampleAHas81ErrorStatesInThePapersOrder) {
  const core::Scenario s = systems::load_scenario(shipped("example_a.toml"));
  const RendezvousTruth m(systems::rendezvous_truth_options(s));
  // Eqs. 43–46: 13 + 13 + 57 values; the two quaternions have 3 error states each.
  EXPECT_EQ(m.layout().size(), 13 + 13 + 57);
  EXPECT_EQ(m.layout().error_size(), 81);
  EXPECT_EQ(m.parameter_count(), 57);
  EXPECT_EQ(m.camera_targets(), 1);  // centre tracking
  const std::vector<std::pair<const char*, int>> expected = {
      {"object.r", 0},       {"object.v", 3},       {"object.q", 6},       {"object.w", 9},
      {"chaser.r", 12},      {"chaser.v", 15},      {"chaser.q", 18},      {"chaser.w", 21},
      {"gyro.f", 24},        {"gyro.eps", 27},      {"gyro.b", 30},        {"starcam.eps", 33},
      {"optrk.eps", 36},     {"torque.f", 39},      {"torque.eps", 42},    {"torque.b", 45},
      {"dv.f", 48},          {"dv.eps", 51},        {"dv.b", 54},          {"atm.b_hs", 57},
      {"atm.b_rho0", 58},    {"aero_o.b_cd", 59},   {"aero_o.b_area", 60}, {"aero_o.f_cp", 61},
      {"aero_o.eps_cp", 64}, {"aero_o.b_cp", 67},   {"aero_c.b_cd", 70},   {"aero_c.b_area", 71},
      {"aero_c.f_cp", 72},   {"aero_c.eps_cp", 75}, {"aero_c.b_cp", 78}};
  ASSERT_EQ(m.layout().blocks().size(), expected.size());
  for (const auto& [name, offset] : expected) {
    EXPECT_EQ(m.layout().block(name).error_offset, offset) << name;
  }
  // Parameter statistics come from the file: gyro bias 3 deg/hr 3σ, τ = 3600 s; star camera
  // misalignment 1 mrad 3σ, a random constant.
  const int gyro_b = m.error_offsets().gyro + 6 - m.error_offsets().params;
  EXPECT_NEAR(m.parameter_sigma()(gyro_b), 3.0 / 3.0 * 3.14159265358979 / 180.0 / 3600.0, 1e-15);
  EXPECT_EQ(m.parameter_tau_s()(gyro_b), 3600.0);
  const int sc = m.error_offsets().starcam - m.error_offsets().params;
  EXPECT_NEAR(m.parameter_sigma()(sc), 1e-3 / 3.0, 1e-15);
  EXPECT_TRUE(std::isinf(m.parameter_tau_s()(sc)));
}

TEST(RendezvousTruthLayout, ExampleBAddsThreeKnowledgeStatesPerFeature) {
  const core::Scenario s = systems::load_scenario(shipped("example_b.toml"));
  const RendezvousTruth m(systems::rendezvous_truth_options(s));
  const systems::OpticalCamera& camera = systems::rendezvous_section(s).sensors.optical_camera;
  const int n_features = static_cast<int>(camera.features.size());
  ASSERT_EQ(n_features, 3);
  EXPECT_EQ(m.layout().error_size(), 81 + 3 * n_features);
  EXPECT_EQ(m.camera_targets(), n_features);
  for (const systems::Feature& f : camera.features) {
    EXPECT_EQ(m.layout().block("feature." + f.name).error_size, 3) << f.name;
  }
}

TEST(RendezvousTruthLayout, RejectsTheTranslationalScenario) {
  const core::Scenario s = systems::load_scenario(shipped("translational.toml"));
  EXPECT_THROW(systems::rendezvous_truth_options(s), std::invalid_argument);
}

TEST(RendezvousTruthJacobians, EveryJacobianPassesOnRandomModels) {
  const auto results = check_rendezvous_truth_jacobians(kCheckPoints, kSeed);
  // F_x, F_u, G_w, C_x, H_star_camera, H_camera_f1, H_camera_f2, D_x, D_du, D_w.
  EXPECT_EQ(results.size(), 10u);
  expect_all_pass(results, kCheckPoints);
}

TEST(RendezvousTruthJacobians, EveryJacobianPassesOnExampleAAndB) {
  for (const char* file : {"example_a.toml", "example_b.toml"}) {
    const RendezvousTruth m(
        systems::rendezvous_truth_options(systems::load_scenario(shipped(file))));
    const auto results = check_rendezvous_truth_jacobians(m, kCheckPoints, kSeed + 1);
    EXPECT_EQ(results.size(), 8u + static_cast<std::size_t>(m.camera_targets())) << file;
    expect_all_pass(results, kCheckPoints);
  }
}

TEST(RendezvousTruthJacobians, CheckCatchesAWrongGravityGradientAttitudeCoupling) {
  // Break one block on purpose: the sign of I_c⁻¹ ∂T_gg/∂δθ_c in F_x (the classic error of
  // forgetting that r_b = δT(δθ) r̄_b turns the opposite way). F_x must fail at the chaser's
  // attitude columns by orders of magnitude; the other functions still pass.
  checks::Rng rng(77);
  std::vector<JacobianCheckResult> results;
  for (int k = 0; k < kCheckPoints; ++k) {
    RendezvousTruthOptions o = random_rendezvous_options(rng);
    o.aerodynamics = false;  // so the attitude columns of ω̇_c hold the gravity gradient only
    const RendezvousTruth m(o);
    const RendezvousCheckPoint p = random_rendezvous_point(m, rng, k);
    RendezvousHandJacobians hand = rendezvous_hand_jacobians(m, p);
    const int w = m.error_offsets().w_c;
    const int q = m.error_offsets().q_c;
    const GravityGradientTorqueJacobians<double> Jg =
        gravity_gradient_torque_jacobians(Eigen::Vector3d(p.x.segment<3>(m.value_offsets().r_c)),
                                          Eigen::Vector4d(p.x.segment<4>(m.value_offsets().q_c)),
                                          o.chaser.inertia_kg_m2, o.gravity.mu);
    hand.continuous.F_x.block<3, 3>(w, q) -=
        2.0 * o.chaser.inertia_kg_m2.inverse() * Jg.J_torque_theta;  // wrong sign
    check_rendezvous_point(results, m, p, hand);
  }
  const JacobianCheckResult* fx = find(results, "rendezvous.F_x");
  ASSERT_NE(fx, nullptr);
  EXPECT_FALSE(fx->pass) << core::format_jacobian_check_line(*fx);
  EXPECT_GT(fx->max_rel_error, 1.0);
  EXPECT_EQ(fx->worst_input_block, "chaser.q");
  for (const auto& r : results) {
    if (r.function != "rendezvous.F_x") {
      EXPECT_TRUE(r.pass) << core::format_jacobian_check_line(r);
    }
  }
}

/// The Lie–Euler step x ↦ x ⊞ h·f_tan(x): vectors x + h ẋ, attitudes δq(hω) ⊗ q.
template <typename T>
core::VecX<T> euler_step(const RendezvousTruth& m, const core::VecX<T>& x, const Eigen::Vector3d& u,
                         double h) {
  const int n_w = m.noise_layout().error_size();
  const core::VecX<T> tan =
      m.rate_tangent(x, Vec3<T>(u.cast<T>()), core::VecX<T>(core::VecX<T>::Zero(n_w)));
  core::VecX<T> y = x;
  for (const core::StateBlock& b : m.layout().blocks()) {
    if (b.kind == core::BlockKind::kVector) {
      y.segment(b.offset, b.size) += T(h) * tan.segment(b.error_offset, b.size);
    } else {
      y.template segment<4>(b.offset) = core::quat_multiply(
          core::delta_quat(Vec3<T>(T(h) * tan.template segment<3>(b.error_offset))),
          Quat<T>(x.template segment<4>(b.offset)));
    }
  }
  return y;
}

TEST(RendezvousTruthJacobians, ErrorRateMatchesFiniteDifferenceOfTheFlowMap) {
  // Third witness of the error-rate mechanism (rendezvous_checks.hpp): with A(h) the autodiff
  // error-coordinate Jacobian of the step x ↦ x ⊞ h f(x), (A(h) − A(−h))/(2h) = F_x + O(h²).
  // h = 1e-4 s: truncation ~ h²|ω|³/6 ≈ 1e-11 absolute (the h³ term of δT(hω), measured 1.3e-9
  // at h = 1e-3), rounding ~1e-16/(2h) ≈ 5e-13 absolute. Bound: 1e-6 relative + 1e-10 absolute
  // per entry, so the kinematic blocks (−[ω×], I, up to 0.17 s⁻¹), the Euler and gravity-
  // gradient couplings (down to ~1e-7) are witnessed; smaller entries (drag partials) are left
  // to the autodiff check.
  checks::Rng rng(91);
  const double h = 1e-4;
  for (int k = 0; k < 6; ++k) {
    const RendezvousTruth m(random_rendezvous_options(rng));
    const RendezvousCheckPoint p = random_rendezvous_point(m, rng, k);
    auto step = [&](double hh) {
      return core::autodiff_jacobian(
          [&](const auto& x) {
            using T = typename std::decay_t<decltype(x)>::Scalar;
            return euler_step(m, core::VecX<T>(x), p.torque_com_c, hh);
          },
          m.layout(), m.layout(), p.x);
    };
    const Eigen::MatrixXd F_fd = (step(h) - step(-h)) / (2.0 * h);
    const Eigen::MatrixXd F = m.continuous_jacobians(p.x, p.torque_com_c).F_x;
    const Eigen::MatrixXd err = (F_fd - F).cwiseAbs();
    const Eigen::MatrixXd bound = (1e-6 * F.cwiseAbs()).array() + 1e-10;
    EXPECT_TRUE((err.array() <= bound.array()).all())
        << "point " << k << ": worst excess " << (err - bound).maxCoeff();
  }
}

TEST(RendezvousTruthJacobians, ErrorRateIsTheTimeDerivativeOfTheErrorAtLargeErrors) {
  // e(x) = d/dt [φ_t(x) ⊖ φ_t(x̄)] holds for any x, not only near x̄ (J(∓φ)⁻¹ are exact): at
  // attitude errors of 0.5 rad, e against the central difference in t of the Lie–Euler steps,
  // t = 1e-4 s. Truncation ~t²|ω|³ ≈ 1e-11, rounding ~1e-16/t = 1e-12 [rad/s]: bound 1e-9.
  checks::Rng rng(93);
  const RendezvousTruth m(random_rendezvous_options(rng));
  const RendezvousCheckPoint p = random_rendezvous_point(m, rng, 1);
  Eigen::VectorXd delta = Eigen::VectorXd::Zero(m.layout().error_size());
  delta.segment<3>(m.error_offsets().q_o) = 0.5 * rng.unit_vector();
  delta.segment<3>(m.error_offsets().q_c) = 0.5 * rng.unit_vector();
  delta.segment<3>(m.error_offsets().w_c) = rng.body_rate();
  const Eigen::VectorXd x = m.layout().plus(p.x, delta);
  const Eigen::VectorXd w = Eigen::VectorXd::Zero(m.noise_layout().error_size());
  const Eigen::VectorXd e = error_rate(m.layout(), x, m.rate_tangent(x, p.torque_com_c, w), p.x,
                                       m.rate_tangent(p.x, p.torque_com_c, w));
  const double t = 1e-4;
  auto err = [&](double tt) {
    return m.layout().minus(euler_step(m, x, p.torque_com_c, tt),
                            euler_step(m, p.x, p.torque_com_c, tt));
  };
  const Eigen::VectorXd fd = (err(t) - err(-t)) / (2.0 * t);
  for (const char* q : {"object.q", "chaser.q"}) {
    const int o = m.layout().block(q).error_offset;
    EXPECT_LT((e.segment<3>(o) - fd.segment<3>(o)).norm(), 1e-9) << q;
    EXPECT_GT(e.segment<3>(o).norm(), 1e-3) << q;  // not trivially zero
  }
}

TEST(RendezvousTruthModel, ValueRateIsQuaternionKinematicsOfTheTangentRate) {
  checks::Rng rng(5);
  const RendezvousTruth m(random_rendezvous_options(rng));
  const RendezvousCheckPoint p = random_rendezvous_point(m, rng, 1);
  const Eigen::VectorXd w = Eigen::VectorXd::Zero(m.noise_layout().error_size());
  const Eigen::VectorXd tan = m.rate_tangent(p.x, p.torque_com_c, w);
  const Eigen::VectorXd xd = m.rate(p.x, p.torque_com_c, w);
  for (const char* q : {"object.q", "chaser.q"}) {
    const core::StateBlock& b = m.layout().block(q);
    const Eigen::Vector4d expected = core::quat_derivative(
        Eigen::Vector4d(p.x.segment<4>(b.offset)), Eigen::Vector3d(tan.segment<3>(b.error_offset)));
    EXPECT_LT((xd.segment<4>(b.offset) - expected).norm(), 1e-15) << q;
  }
  // ṙ = v exactly, and the angular rate blocks are the body rates.
  EXPECT_EQ(xd.segment<3>(m.value_offsets().r_c), p.x.segment<3>(m.value_offsets().v_c));
  EXPECT_EQ(tan.segment<3>(m.error_offsets().q_o), p.x.segment<3>(m.value_offsets().w_o));
}

TEST(RendezvousTruthModel, ProcessNoisePsdIsTheMappedWhiteNoise) {
  const core::Scenario s = systems::load_scenario(shipped("example_a.toml"));
  const RendezvousTruth m(systems::rendezvous_truth_options(s));
  const systems::RendezvousSection& r = systems::rendezvous_section(s);
  checks::Rng rng(6);
  const RendezvousCheckPoint p = random_rendezvous_point(m, rng, 0);
  const RendezvousContinuousJacobians J = m.continuous_jacobians(p.x, p.torque_com_c);
  EXPECT_LT((J.S_w - J.S_w.transpose()).cwiseAbs().maxCoeff(), 1e-30);
  const RendezvousOffsets& e = m.error_offsets();
  // Velocity rows: S_w_grav (+ S_w_aero, 0 here) per axis (Eq. 59).
  EXPECT_DOUBLE_EQ(J.S_w(e.v_c, e.v_c), r.errors.disturbances.vehicle_accel_psd_m2_per_s3);
  EXPECT_EQ(J.S_w(e.v_c, e.v_o), 0.0);  // independent vehicles (Eq. 60)
  // Chaser rate rows: I⁻¹ (S_dist + S_w_torque) I⁻ᵀ (Eq. 72).
  const Eigen::Matrix3d Ii = r.chaser.inertia_kg_m2.inverse();
  const Eigen::Matrix3d expected =
      Ii *
      (r.errors.disturbances.chaser_torque_psd_n2_m2_s +
       r.actuators.wheels.noise_psd_n2_m2_s * Eigen::Matrix3d::Identity()) *
      Ii.transpose();
  EXPECT_LT((J.S_w.block<3, 3>(e.w_c, e.w_c) - expected).norm(), 1e-12 * expected.norm());
  // Markov parameters: 2σ²/τ (gyro, τ = 3600 s), 0 for random constants (star camera).
  const double sb = r.sensors.gyro.bias_sigma_rad_per_s;
  EXPECT_DOUBLE_EQ(J.S_w(e.gyro + 6, e.gyro + 6), 2.0 * sb * sb / 3600.0);
  EXPECT_EQ(J.S_w(e.starcam, e.starcam), 0.0);
  EXPECT_EQ(J.F_x(e.gyro + 6, e.gyro + 6), -1.0 / 3600.0);
}

}  // namespace
}  // namespace lincov_mc::truth
