// Tests of truth/atmosphere.hpp and aero.hpp: the physics of drag (direction, proportionality to
// density). Their Jacobians (and error_models.hpp's) are checked against autodiff by the library
// (truth::check_truth_jacobians, jacobian_checks_test.cpp).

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
using testing::kPoints;
using testing::Rng;

using checks::random_aero_model;
using checks::random_p_aero;
using checks::random_p_atm;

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
