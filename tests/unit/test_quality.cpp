#include <gtest/gtest.h>

#include <cmath>

#include "quadlasso/core/quality.h"
#include "quadlasso/core/quad_mesh.h"
#include "unit/mesh_builders.h"

using namespace quadlasso;

namespace {
const Vec3 kZ = Vec3::UnitZ();
const double kSin60 = std::sqrt(3.0) / 2.0;
}  // namespace

TEST(Quality, UnitSquareIsPerfect) {
  const std::array<Vec3, 4> p{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  const QuadQuality q = quad_quality(p, kZ);
  EXPECT_DOUBLE_EQ(q.scaled_jacobian, 1.0);
  EXPECT_DOUBLE_EQ(q.shape, 1.0);
  EXPECT_DOUBLE_EQ(q.condition, 1.0);
  EXPECT_NEAR(q.min_angle_deg, 90.0, 1e-12);
  EXPECT_NEAR(q.max_angle_deg, 90.0, 1e-12);
  EXPECT_DOUBLE_EQ(q.aspect_ratio, 1.0);
  EXPECT_DOUBLE_EQ(q.area, 1.0);
}

TEST(Quality, Rhombus60) {
  const std::array<Vec3, 4> p{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1.5, kSin60, 0), Vec3(0.5, kSin60, 0)};
  const QuadQuality q = quad_quality(p, kZ);
  EXPECT_NEAR(q.scaled_jacobian, kSin60, 1e-12);
  EXPECT_NEAR(q.shape, kSin60, 1e-12);
  EXPECT_NEAR(q.condition, 1.0 / kSin60, 1e-12);
  EXPECT_NEAR(q.min_angle_deg, 60.0, 1e-9);
  EXPECT_NEAR(q.max_angle_deg, 120.0, 1e-9);
  EXPECT_NEAR(q.aspect_ratio, 4.0 / (4.0 * kSin60), 1e-12);
}

TEST(Quality, ClockwiseSquareIsInvertedAgainstTheSurfaceNormal) {
  const std::array<Vec3, 4> p{Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0), Vec3(1, 0, 0)};
  const QuadQuality q = quad_quality(p, kZ);
  EXPECT_DOUBLE_EQ(q.scaled_jacobian, -1.0);
  EXPECT_DOUBLE_EQ(q.shape, 0.0);
  EXPECT_GT(q.condition, 1e300);
  EXPECT_NEAR(q.max_angle_deg, 270.0, 1e-9);  // Verdict: 360 - max when a corner is negative
  EXPECT_LT(q.area, 0.0);
  // Against the opposite normal the same quad is perfect: the sign comes from the surface.
  EXPECT_DOUBLE_EQ(scaled_jacobian(p, -kZ), 1.0);
}

TEST(Quality, ConcaveDartHasANegativeCorner) {
  // Arrow head: the corner at (0.5, 0.3) is reflex (about 225 degrees inside).
  const std::array<Vec3, 4> p{Vec3(0, 0, 0), Vec3(0.5, 0.3, 0), Vec3(1, 0, 0), Vec3(0.5, 1, 0)};
  const QuadQuality q = quad_quality(p, kZ);
  EXPECT_LT(q.scaled_jacobian, 0.0);
  EXPECT_LT(corner_scaled_jacobian(p, kZ, 1), 0.0);
  EXPECT_GT(corner_scaled_jacobian(p, kZ, 0), 0.0);
  EXPECT_GT(q.max_angle_deg, 180.0);
  EXPECT_DOUBLE_EQ(q.shape, 0.0);
}

TEST(Quality, CollapsedEdgeScoresZero) {
  const std::array<Vec3, 4> p{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  EXPECT_DOUBLE_EQ(scaled_jacobian(p, kZ), 0.0);
}

TEST(Quality, TiltedPlaneUsesItsNormal) {
  test::Frame f;
  f.origin = Vec3(1, 2, 3);
  f.ex = Vec3(1, 0, 1).normalized();
  f.ey = Vec3(0, 1, 0);
  auto g = test::make_grid(2, 2, f);
  const QualitySummary s = summarize_quality(g.mesh);
  EXPECT_EQ(s.quads, 4u);
  EXPECT_NEAR(s.min_scaled_jacobian, 1.0, 1e-12);
  EXPECT_EQ(s.inverted, 0u);
  EXPECT_NEAR(s.area, 4.0, 1e-12);
  EXPECT_EQ(s.valence.at(4), 1u);
}

TEST(Quality, SummaryCountsValenceAndInverted) {
  auto g = test::make_grid(3, 3);
  // Push interior node (1,1) past (2,2): the quad (1,1) folds over.
  g.mesh.raw_set_position(g.node(1, 1), Vec3(2.5, 2.5, 0));
  const QualitySummary s = summarize_quality(g.mesh);
  EXPECT_EQ(s.quads, 9u);
  EXPECT_GE(s.inverted, 1u);
  EXPECT_LT(s.min_scaled_jacobian, 0.0);
  EXPECT_EQ(s.valence.at(4), 4u);
}
