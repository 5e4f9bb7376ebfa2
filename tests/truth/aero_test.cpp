// Tests of truth/error_models.hpp, atmosphere.hpp and aero.hpp: Jacobians against autodiff, and
// the physics of drag (direction, proportionality to density).

#include <gtest/gtest.h>

#include <cmath>
#include <lincov_mc/truth/aero.hpp>
#include <lincov_mc/truth/atmosphere.hpp>
#include <lincov_mc/truth/error_models.hpp>

#include "truth_test_util.hpp"

namespace lincov_mc::truth {
namespace {

using core::StateLayout;
using core::VecX;
using testing::check;
using testing::kPoints;
using testing::Passed;
using testing::Rng;

using checks::random_aero_model;
using checks::random_p_aero;
using checks::random_p_atm;

TEST(ErrorModels, ScaleMisalignJacobiansMatchAutodiff) {
  Rng rng(201);
  StateLayout in;
  in.add_vector("x", 3).add_vector("f", 3).add_vector("eps", 3).add_vector("b", 3);
  StateLayout out;
  out.add_vector("y", 3);
  core::JacobianCheckResult total;
  for (int k = 0; k < kPoints; ++k) {
    Eigen::VectorXd x(12);
    // ε from 0 (Taylor branch) through 1e-5 (either side of the 1e-4 switch) to 1 rad.
    const double eps_mag = (k % 5 == 0) ? 0.0 : std::pow(10.0, rng.uniform(-6.0, 0.0));
    x << rng.box(10.0), rng.parameter(k, 0.01), eps_mag * rng.unit_vector(), rng.box(0.1);
    auto f = [](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(
          scale_misalign(Vec3<T>(xx.template segment<3>(0)), Vec3<T>(xx.template segment<3>(3)),
                         Vec3<T>(xx.template segment<3>(6)), Vec3<T>(xx.template segment<3>(9))));
    };
    const auto J = scale_misalign_jacobians(
        Eigen::Vector3d(x.segment<3>(0)), Eigen::Vector3d(x.segment<3>(3)),
        Eigen::Vector3d(x.segment<3>(6)), Eigen::Vector3d(x.segment<3>(9)));
    Eigen::MatrixXd J_hand(3, 12);
    J_hand << J.J_y_x, J.J_y_f, J.J_y_eps, J.J_y_b;
    core::accumulate(total,
                     check("J_y", "scale_misalign (Eqs. 67, 70, 71, 74)", f, in, out, x, J_hand));
  }
  EXPECT_TRUE(Passed(total));
}

TEST(Atmosphere, DensityJacobiansMatchAutodiff) {
  Rng rng(202);
  const AtmosphereModel atm;
  StateLayout in;
  in.add_vector("r", 3).add_vector("p_atm", 2);
  StateLayout out;
  out.add_vector("rho", 1);
  core::JacobianCheckResult total;
  for (int k = 0; k < kPoints; ++k) {
    Eigen::VectorXd x(5);
    x << rng.leo_position(), random_p_atm(rng, k);
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      VecX<T> y(1);
      y(0) = atmosphere_density(Vec3<T>(xx.template head<3>()),
                                AtmosphereParams<T>::from_vector(xx.template segment<2>(3)), atm);
      return y;
    };
    const auto J = atmosphere_density_jacobians(
        Eigen::Vector3d(x.head<3>()), AtmosphereParams<double>::from_vector(x.segment<2>(3)), atm);
    Eigen::MatrixXd J_hand(1, 5);
    J_hand << J.J_rho_r, J.J_rho_patm;
    core::accumulate(total, check("J_rho", "atmosphere", f, in, out, x, J_hand));
  }
  EXPECT_TRUE(Passed(total));
}

TEST(Atmosphere, DensityAtReferenceAndScaleHeight) {
  const AtmosphereModel atm;
  const AtmosphereParams<double> p;
  const Eigen::Vector3d r0(atm.earth_radius + atm.h0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(atmosphere_density(r0, p, atm), atm.rho0);
  const Eigen::Vector3d r1(0.0, 0.0, atm.earth_radius + atm.h0 + atm.scale_height);
  EXPECT_NEAR(atmosphere_density(r1, p, atm), atm.rho0 / std::exp(1.0), 1e-15 * atm.rho0);
  AtmosphereParams<double> biased;
  biased.b_rho0 = 0.5;
  EXPECT_NEAR(atmosphere_density(r0, biased, atm), 1.5 * atm.rho0, 1e-15 * atm.rho0);
}

TEST(Drag, ForceJacobiansMatchAutodiff) {
  Rng rng(203);
  const AtmosphereModel atm;
  StateLayout in;
  in.add_vector("r", 3).add_vector("v", 3).add_vector("p_aero", 11).add_vector("p_atm", 2);
  StateLayout out;
  out.add_vector("F", 3);
  core::JacobianCheckResult total;
  for (int k = 0; k < kPoints; ++k) {
    const AeroModel aero = random_aero_model(rng);
    const Eigen::Vector3d r = rng.leo_position();
    Eigen::VectorXd x(19);
    x << r, rng.leo_velocity(r), random_p_aero(rng, k), random_p_atm(rng, k);
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(
          drag_force_i(Vec3<T>(xx.template segment<3>(0)), Vec3<T>(xx.template segment<3>(3)),
                       AeroParams<T>::from_vector(xx.template segment<11>(6)),
                       AtmosphereParams<T>::from_vector(xx.template segment<2>(17)), aero, atm));
    };
    const auto J =
        drag_force_jacobians(Eigen::Vector3d(x.segment<3>(0)), Eigen::Vector3d(x.segment<3>(3)),
                             AeroParams<double>::from_vector(x.segment<11>(6)),
                             AtmosphereParams<double>::from_vector(x.segment<2>(17)), aero, atm);
    Eigen::MatrixXd J_hand(3, 19);
    J_hand << J.J_force_r, J.J_force_v, J.J_force_paero, J.J_force_patm;
    core::accumulate(total, check("J_force", "drag (Eq. 48)", f, in, out, x, J_hand));
  }
  EXPECT_TRUE(Passed(total));
}

TEST(Drag, CenterOfPressureJacobianMatchesAutodiff) {
  Rng rng(204);
  StateLayout in;
  in.add_vector("p_aero", 11);
  StateLayout out;
  out.add_vector("R_cp", 3);
  core::JacobianCheckResult total;
  for (int k = 0; k < kPoints; ++k) {
    const AeroModel aero = random_aero_model(rng);
    const Eigen::VectorXd x = random_p_aero(rng, k);
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(center_of_pressure_b(AeroParams<T>::from_vector(xx), aero));
    };
    const Eigen::MatrixXd J_hand =
        center_of_pressure_jacobian(AeroParams<double>::from_vector(x), aero);
    core::accumulate(total, check("J_rcp", "(Eq. 67)", f, in, out, x, J_hand));
  }
  EXPECT_TRUE(Passed(total));
}

TEST(Drag, TorqueJacobiansMatchAutodiff) {
  Rng rng(205);
  const AtmosphereModel atm;
  StateLayout in;
  in.add_vector("r", 3)
      .add_vector("v", 3)
      .add_attitude("theta")
      .add_vector("p_aero", 11)
      .add_vector("p_atm", 2);
  StateLayout out;
  out.add_vector("torque", 3);
  core::JacobianCheckResult total;
  for (int k = 0; k < kPoints; ++k) {
    const AeroModel aero = random_aero_model(rng);
    const Eigen::Vector3d r = rng.leo_position();
    Eigen::VectorXd x(23);
    x << r, rng.leo_velocity(r), rng.quaternion(), random_p_aero(rng, k), random_p_atm(rng, k);
    auto f = [&](const auto& xx) {
      using T = typename std::decay_t<decltype(xx)>::Scalar;
      return VecX<T>(
          aero_torque_b(Vec3<T>(xx.template segment<3>(0)), Vec3<T>(xx.template segment<3>(3)),
                        Quat<T>(xx.template segment<4>(6)),
                        AeroParams<T>::from_vector(xx.template segment<11>(10)),
                        AtmosphereParams<T>::from_vector(xx.template segment<2>(21)), aero, atm));
    };
    const auto J = aero_torque_jacobians(
        Eigen::Vector3d(x.segment<3>(0)), Eigen::Vector3d(x.segment<3>(3)),
        Eigen::Vector4d(x.segment<4>(6)), AeroParams<double>::from_vector(x.segment<11>(10)),
        AtmosphereParams<double>::from_vector(x.segment<2>(21)), aero, atm);
    Eigen::MatrixXd J_hand(3, 22);
    J_hand << J.J_torque_r, J.J_torque_v, J.J_torque_theta, J.J_torque_paero, J.J_torque_patm;
    core::accumulate(total, check("J_torque_aero", "(Eqs. 66-67)", f, in, out, x, J_hand));
  }
  EXPECT_TRUE(Passed(total));
}

TEST(Drag, OpposesRelativeVelocityAndScalesWithDensity) {
  Rng rng(206);
  const AtmosphereModel atm;
  for (int k = 0; k < kPoints; ++k) {
    const AeroModel aero = random_aero_model(rng);
    const Eigen::Vector3d r = rng.leo_position();
    const Eigen::Vector3d v = rng.leo_velocity(r);
    const AeroParams<double> p_aero;
    AtmosphereParams<double> p_atm;
    const Eigen::Vector3d force = drag_force_i(r, v, p_aero, p_atm, aero, atm);
    const Eigen::Vector3d v_rel = relative_velocity_i(r, v, atm);
    // v_rel = v − ω_E e_z × r.
    EXPECT_LT((v_rel - (v - Eigen::Vector3d(0, 0, atm.earth_rate).cross(r))).norm(),
              1e-12 * v.norm());
    // Opposite to v_rel, with magnitude ½ ρ Cd A |v_rel|².
    EXPECT_NEAR(force.normalized().dot(v_rel.normalized()), -1.0, 1e-14);
    const double rho = atmosphere_density(r, p_atm, atm);
    EXPECT_NEAR(force.norm(), 0.5 * rho * aero.cd * aero.area * v_rel.squaredNorm(),
                1e-13 * force.norm());
    // Proportional to ρ: a density 1.7 × larger (b_ρ0 = 0.7) gives a force 1.7 × larger.
    p_atm.b_rho0 = 0.7;
    const Eigen::Vector3d force2 = drag_force_i(r, v, p_aero, p_atm, aero, atm);
    EXPECT_LT((force2 - 1.7 * force).norm(), 1e-14 * force2.norm());
  }
}

}  // namespace
}  // namespace lincov_mc::truth
