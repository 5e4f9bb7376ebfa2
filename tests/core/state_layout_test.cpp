// Tests of named state layouts (state_layout.hpp): offsets, lookup, errors, concatenation into the
// paper's truth/navigation/augmented layouts, the ⊕/⊖ maps, and named views.
#include "lincov_mc/core/state_layout.hpp"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <numbers>
#include <stdexcept>
#include <string>

#include "test_support.hpp"

namespace lincov_mc::core {
namespace {

using ::lincov_mc::testing::CompareMatrices;
using ::lincov_mc::testing::kTightTol;
using ::lincov_mc::testing::TestRng;

/// Object or chaser rigid body: r, v, q, ω (Eqs. 44–45): 13 values, 12 errors.
StateLayout rigid_body() {
  StateLayout l;
  l.add_vector("r", 3).add_vector("v", 3).add_attitude("q").add_vector("w", 3);
  return l;
}

/// A random value vector with unit quaternions.
Eigen::VectorXd random_value(const StateLayout& layout, TestRng& rng) {
  Eigen::VectorXd x(layout.size());
  for (const StateBlock& b : layout.blocks()) {
    if (b.kind == BlockKind::kAttitude) {
      x.segment<4>(b.offset) = rng.unit_quaternion();
    } else {
      x.segment(b.offset, b.size) = rng.vector(b.size, -100.0, 100.0);
    }
  }
  return x;
}

/// A random error vector, attitude components |δθ| < 3 rad.
Eigen::VectorXd random_error(const StateLayout& layout, TestRng& rng) {
  Eigen::VectorXd d(layout.error_size());
  for (const StateBlock& b : layout.blocks()) {
    if (b.kind == BlockKind::kAttitude) {
      d.segment<3>(b.error_offset) = rng.uniform(0.0, 3.0) * rng.unit_vector();
    } else {
      d.segment(b.error_offset, b.size) = rng.vector(b.size, -10.0, 10.0);
    }
  }
  return d;
}

TEST(StateLayoutTest, OffsetsAndSizes) {
  const StateLayout l = rigid_body();
  EXPECT_EQ(l.size(), 13);
  EXPECT_EQ(l.error_size(), 12);
  ASSERT_EQ(l.blocks().size(), 4u);
  const int offsets[] = {0, 3, 6, 10};
  const int error_offsets[] = {0, 3, 6, 9};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(l.blocks()[i].offset, offsets[i]);
    EXPECT_EQ(l.blocks()[i].error_offset, error_offsets[i]);
  }
  const StateBlock& q = l.block("q");
  EXPECT_EQ(q.kind, BlockKind::kAttitude);
  EXPECT_EQ(q.size, 4);
  EXPECT_EQ(q.error_size, 3);
  EXPECT_EQ(l.block("w").offset, 10);
  EXPECT_EQ(l.block("w").error_offset, 9);
  EXPECT_TRUE(l.contains("v"));
  EXPECT_FALSE(l.contains("x"));
  EXPECT_EQ(l.describe(), "r, v, q, w");
}

TEST(StateLayoutTest, UnknownNameThrowsNamingTheBlocks) {
  const StateLayout l = rigid_body();
  try {
    (void)l.block("omega");
    FAIL() << "expected std::out_of_range";
  } catch (const std::out_of_range& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'omega'"), std::string::npos) << what;
    EXPECT_NE(what.find("r, v, q, w"), std::string::npos) << what;
  }
  EXPECT_THROW((void)StateLayout().block("r"), std::out_of_range);
}

TEST(StateLayoutTest, RejectsBadBlocks) {
  StateLayout l = rigid_body();
  EXPECT_THROW(l.add_vector("r", 3), std::invalid_argument);
  EXPECT_THROW(l.add_attitude("v"), std::invalid_argument);
  EXPECT_THROW(l.add_vector("", 3), std::invalid_argument);
  EXPECT_THROW(l.add_vector("p", 0), std::invalid_argument);
  EXPECT_EQ(l.size(), 13);  // unchanged
  // A failed append leaves the layout unchanged.
  StateLayout other;
  other.add_vector("a", 2).add_vector("r", 3);
  EXPECT_THROW(l.append(other), std::invalid_argument);
  EXPECT_EQ(l.blocks().size(), 4u);
  EXPECT_FALSE(l.contains("a"));
}

TEST(StateLayoutTest, ConcatBuildsThePapersLayouts) {
  // Truth (Eqs. 43–46): x_o[13], x_c[13], p[57] → 81 error states. Navigation: x̂_o[13],
  // x̂_c[10] (r, v, q: model replacement), p̂[24] → 45. Augmented: 126.
  const StateLayout body = rigid_body();
  StateLayout params;
  params.add_vector("p", 57);
  const StateLayout truth =
      StateLayout::concat({{"object.", body}, {"chaser.", body}, {"", params}});
  EXPECT_EQ(truth.size(), 83);
  EXPECT_EQ(truth.error_size(), 81);
  EXPECT_EQ(truth.block("chaser.r").offset, 13);
  EXPECT_EQ(truth.block("chaser.r").error_offset, 12);
  EXPECT_EQ(truth.block("chaser.q").offset, 19);
  EXPECT_EQ(truth.block("p").error_offset, 24);

  StateLayout nav_chaser;
  nav_chaser.add_vector("r", 3).add_vector("v", 3).add_attitude("q");
  StateLayout nav_params;
  nav_params.add_vector("p", 24);
  const StateLayout nav =
      StateLayout::concat({{"object.", body}, {"chaser.", nav_chaser}, {"", nav_params}});
  EXPECT_EQ(nav.error_size(), 45);

  const StateLayout augmented = StateLayout::concat({{"truth.", truth}, {"nav.", nav}});
  EXPECT_EQ(augmented.error_size(), 126);
  EXPECT_EQ(augmented.block("nav.chaser.q").error_offset, 81 + 12 + 6);
  EXPECT_EQ(augmented.block("truth.object.q").kind, BlockKind::kAttitude);

  StateLayout appended = truth;
  appended.append(nav, "nav.");
  EXPECT_TRUE(appended == StateLayout::concat({{"", truth}, {"nav.", nav}}));
  EXPECT_FALSE(appended == truth);
  StateLayout doubled = body;
  doubled.append(doubled, "copy.");
  EXPECT_EQ(doubled.error_size(), 24);
  EXPECT_TRUE(doubled.contains("copy.q"));
}

TEST(StateLayoutTest, PlusAndMinusAreInverses) {
  const StateLayout l = StateLayout::concat({{"object.", rigid_body()}, {"chaser.", rigid_body()}});
  TestRng rng(300);
  for (int i = 0; i < 100; ++i) {
    const Eigen::VectorXd x = random_value(l, rng);
    const Eigen::VectorXd d = random_error(l, rng);
    const Eigen::VectorXd y = l.plus(x, d);
    EXPECT_TRUE(CompareMatrices(l.minus(y, x), d, 1e-12));
    // x ⊕ (y ⊖ x) = y, the quaternions up to sign (⊖ takes the shortest rotation).
    const Eigen::VectorXd y2 = random_value(l, rng);
    Eigen::VectorXd back = l.plus(x, l.minus(y2, x));
    for (const StateBlock& b : l.blocks()) {
      if (b.kind == BlockKind::kAttitude &&
          back.segment<4>(b.offset).dot(y2.segment<4>(b.offset)) < 0.0) {
        back.segment<4>(b.offset) *= -1.0;
      }
    }
    EXPECT_TRUE(CompareMatrices(back, y2, 1e-12));
    // Normalisation preserved under ⊕.
    for (const StateBlock& b : l.blocks()) {
      if (b.kind == BlockKind::kAttitude) {
        EXPECT_NEAR(y.segment<4>(b.offset).norm(), 1.0, kTightTol);
      }
    }
    EXPECT_TRUE(CompareMatrices(l.minus(x, x), Eigen::VectorXd::Zero(l.error_size()), 0.0));
  }
}

TEST(StateLayoutTest, PlusFollowsTheAttitudeConvention) {
  // q = δq(δθ) ⊗ q̄ (Eqs. 97–98), i.e. T(q) = δT(δθ) T(q̄).
  StateLayout l;
  l.add_attitude("q");
  TestRng rng(301);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector4d q_bar = rng.unit_quaternion();
    const Eigen::Vector3d d_theta = rng.vector3(-0.5, 0.5);
    const Eigen::VectorXd q = l.plus(Eigen::VectorXd(q_bar), Eigen::VectorXd(d_theta));
    EXPECT_TRUE(CompareMatrices(quat_to_dcm(Eigen::Vector4d(q)),
                                delta_dcm(d_theta) * quat_to_dcm(q_bar), kTightTol));
  }
}

TEST(StateLayoutTest, MinusTakesTheShortestRotation) {
  StateLayout l;
  l.add_attitude("q");
  TestRng rng(302);
  const Eigen::Vector4d q = rng.unit_quaternion();
  // −q is the same attitude: zero error.
  EXPECT_TRUE(CompareMatrices(l.minus(Eigen::VectorXd(-q), Eigen::VectorXd(q)),
                              Eigen::VectorXd::Zero(3), kTightTol));
}

TEST(StateLayoutTest, PlusMinusWithJets) {
  // ∂[(x̄ ⊕ δ) ⊖ x̄]/∂δ = I at δ = 0, attitude included, with x̄ double and δ a Jet.
  using Jet = ceres::Jet<double, 12>;
  const StateLayout l = rigid_body();
  TestRng rng(303);
  const Eigen::VectorXd x = random_value(l, rng);
  VecX<Jet> d(12);
  for (int k = 0; k < 12; ++k) d(k) = Jet(0.0, k);
  const VecX<Jet> y = l.plus(x, d);
  const VecX<Jet> e = l.minus(y, x);
  Eigen::MatrixXd j(12, 12);
  for (int k = 0; k < 12; ++k) j.row(k) = e(k).v.transpose();
  EXPECT_TRUE(CompareMatrices(j, Eigen::MatrixXd::Identity(12, 12), kTightTol));
}

TEST(StateLayoutTest, ZeroValueHasIdentityAttitudes) {
  const StateLayout l = rigid_body();
  const Eigen::VectorXd x = l.zero_value();
  EXPECT_TRUE(CompareMatrices(l.value_segment(x, "q"), quat_identity<double>(), 0.0));
  EXPECT_TRUE(CompareMatrices(l.value_segment(x, "r"), Eigen::Vector3d::Zero(), 0.0));
}

TEST(StateLayoutTest, NamedViewsReadAndWrite) {
  const StateLayout body = rigid_body();
  const StateLayout l = StateLayout::concat({{"object.", body}, {"chaser.", body}});
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(24, 24);
  l.error_block(p, "chaser.r") = 4.0 * Eigen::Matrix3d::Identity();
  EXPECT_EQ(p(12, 12), 4.0);
  EXPECT_EQ(p(14, 14), 4.0);
  l.error_block(p, "chaser.q", "object.v").setConstant(-1.0);
  EXPECT_EQ(p(18, 3), -1.0);
  EXPECT_EQ(p(20, 5), -1.0);
  EXPECT_EQ(p(21, 5), 0.0);
  const Eigen::MatrixXd& cp = p;
  EXPECT_EQ(l.error_block(cp, "chaser.q", "object.v").rows(), 3);
  EXPECT_EQ(l.error_block(cp, "chaser.r")(1, 1), 4.0);

  Eigen::VectorXd dx = Eigen::VectorXd::Zero(24);
  l.error_segment(dx, "chaser.v") << 1.0, 2.0, 3.0;
  EXPECT_EQ(dx(15), 1.0);
  EXPECT_EQ(dx(17), 3.0);

  Eigen::VectorXd x = l.zero_value();
  EXPECT_EQ(l.value_segment(x, "chaser.q").size(), 4);
  l.value_segment(x, "chaser.w") << 0.1, 0.2, 0.3;
  EXPECT_EQ(x(23), 0.1);

  // Rectangular: a 2 × 24 measurement Jacobian, and a 24 × 5 gain-like matrix.
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(2, 24);
  l.error_cols(h, "object.q").setOnes();
  EXPECT_EQ(h.sum(), 6.0);
  EXPECT_EQ(h(1, 8), 1.0);
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(24, 5);
  l.error_rows(k, "chaser.w").setOnes();
  EXPECT_EQ(k(21, 4), 1.0);
  EXPECT_EQ(k.sum(), 15.0);

  // Cross-layout block (navigation rows × truth columns), e.g. M_x.
  StateLayout nav;
  nav.add_vector("r", 3).add_attitude("q");
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(6, 24);
  error_block(m, nav, "q", l, "chaser.q") = Eigen::Matrix3d::Identity();
  EXPECT_EQ(m(3, 18), 1.0);
  EXPECT_EQ(m(5, 20), 1.0);
  EXPECT_EQ(m.sum(), 3.0);
}

TEST(StateLayoutTest, NamedViewsCheckSizes) {
  const StateLayout l = rigid_body();
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(13, 13);  // value size, not error size
  EXPECT_THROW(l.error_block(p, "r"), std::invalid_argument);
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(13);
  EXPECT_THROW(l.error_segment(dx, "r"), std::invalid_argument);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(12);
  EXPECT_THROW(l.value_segment(x, "r"), std::invalid_argument);
  Eigen::MatrixXd ok = Eigen::MatrixXd::Zero(12, 12);
  EXPECT_THROW(l.error_block(ok, "nope"), std::out_of_range);
  StateLayout other;
  other.add_vector("a", 2);
  EXPECT_THROW(error_block(ok, other, "a", l, "r"), std::invalid_argument);
}

}  // namespace
}  // namespace lincov_mc::core
