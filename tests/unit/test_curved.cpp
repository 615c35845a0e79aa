// Curved surfaces in the core: the shape of a surface (its facets and node normals), corners
// signed against the normal at each corner, validity of a curved mesh and of a fold on it, and the
// 3-D region specifications.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "quadlasso/coarsen/region.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/core/geometry.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/report/svg.h"
#include "unit/mesh_builders.h"

using namespace quadlasso;
using namespace quadlasso::test;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A half cylinder of radius 1 about the z axis (angle 0..pi), n_theta x n_z quads, stored
// counter-clockwise about the outward normal. Node (i, j) has tag j*(n_theta+1)+i+1.
QuadMesh half_cylinder(int n_theta, int n_z, double length = 2.0) {
  QuadMesh m;
  for (int j = 0; j <= n_z; ++j)
    for (int i = 0; i <= n_theta; ++i) {
      const double t = kPi * i / n_theta;
      const bool edge = i == 0 || i == n_theta || j == 0 || j == n_z;
      m.add_node(Vec3(std::cos(t), std::sin(t), length * j / n_z), static_cast<std::size_t>(j * (n_theta + 1) + i + 1),
                 edge ? NodeClass{GeomDim::curve, 1} : NodeClass{});
    }
  std::size_t tag = 1;
  for (int j = 0; j < n_z; ++j)
    for (int i = 0; i < n_theta; ++i) {
      auto id = [&](int a, int b) { return Node(static_cast<std::uint32_t>(b * (n_theta + 1) + a)); };
      // Counter-clockwise about the outward normal: theta, then z.
      m.add_quad({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)}, 1, tag++);
    }
  return m;
}

}  // namespace

TEST(SurfaceShape, AHalfCylinderIsCurvedItsNormalsAreRadialAndItIsValid) {
  QuadMesh m = half_cylinder(24, 8);
  const auto problems = m.finalize();
  EXPECT_TRUE(problems.empty());
  const SurfaceInfo& info = m.surface_info(1);
  EXPECT_FALSE(info.planar);
  ASSERT_NE(info.shape, nullptr);
  EXPECT_EQ(info.shape->triangles(), 2u * 24 * 8);
  // Signed against one plane, half of these quads would be inverted; against the normal at each
  // corner every one is fine.
  const ValidityReport r = check_validity(m, problems);
  EXPECT_TRUE(r.ok()) << r.to_text();
  const QualitySummary q = summarize_quality(m);
  EXPECT_EQ(q.inverted, 0u);
  EXPECT_GT(q.min_scaled_jacobian, 0.99);
  // The orientation the mesh stores decides the sign: here the normals point outwards.
  const Vec3 n = m.normal_at(1, Vec3(0.0, 1.2, 1.0));
  EXPECT_NEAR(n.dot(Vec3::UnitY()), 1.0, 1e-12);
  // The chordal error estimate is the sagitta of a facet edge: (pi/24)^2 / 8 here, to second order
  // (the diagonals span the same angle as the edges round the axis).
  EXPECT_NEAR(info.shape->chordal_error(), (kPi / 24) * (kPi / 24) / 8, 2e-5);
}

TEST(SurfaceShape, ClosestPointLiesOnTheFacetsWithAnInterpolatedNormal) {
  QuadMesh m = half_cylinder(24, 8);
  m.finalize();
  const SurfaceShape& s = *m.surface_info(1).shape;
  // A point off the surface, outside and inside, and one far away.
  for (const Vec3& p : {Vec3(0.3, 1.1, 0.7), Vec3(-0.5, 0.5, 1.3), Vec3(20.0, 30.0, -5.0)}) {
    const SurfacePoint c = s.closest(p);
    ASSERT_TRUE(c.ok);
    // On the smooth fit of the facets: far closer to the cylinder than the facets' chordal error
    // (1/2 Phong follows a circle to fourth order), and no farther from the facets than it.
    const double r = std::hypot(c.p.x(), c.p.y());
    EXPECT_NEAR(r, 1.0, 0.05 * s.chordal_error());
    EXPECT_NEAR(c.n.norm(), 1.0, 1e-12);
    // No point of the facets is nearer: compare with a brute-force search over fine samples.
    double best = 1e300;
    for (int i = 0; i <= 480; ++i)
      for (int j = 0; j <= 160; ++j) {
        const double t = kPi * i / 480;
        // the facets' points on the chord between two nodes are what we sample: take the node ring
        const int cell = std::min(i / 20, 23);
        const double t0 = kPi * cell / 24, t1 = kPi * (cell + 1) / 24, f = (t - t0) / (t1 - t0);
        const Vec3 q = (1 - f) * Vec3(std::cos(t0), std::sin(t0), 0) + f * Vec3(std::cos(t1), std::sin(t1), 0) +
                       Vec3(0, 0, 2.0 * j / 160);
        best = std::min(best, (q - p).norm());
      }
    EXPECT_LE((c.p - p).norm(), best + s.chordal_error() + 1e-9);
  }
}

TEST(SurfaceShape, AFoldedQuadOnACylinderIsInvertedAgainstTheNormalAtItsCorners) {
  QuadMesh m = half_cylinder(12, 4);
  m.finalize();
  // Push one interior node past its neighbour along the circumference: the quads on one side fold.
  const Node v(static_cast<std::uint32_t>(2 * 13 + 6));
  const double t = kPi * 7.6 / 12;
  m.raw_set_position(v, Vec3(std::cos(t), std::sin(t), m.position(v).z()));
  const ValidityReport r = check_validity(m, {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.problems.front().kind, Problem::Kind::inverted_quad) << r.to_text();
  EXPECT_GT(summarize_quality(m).inverted, 0u);
}

TEST(SurfaceShape, PlacingOnACurvedSurfaceUsesTheShapeWithoutGeometryAndLeavesPlanesAlone) {
  QuadMesh m = half_cylinder(24, 8);
  m.finalize();
  const Vec3 inside(0.0, 0.8, 1.0);
  const SurfacePoint on = place_on_surface(m, nullptr, 1, inside);
  EXPECT_TRUE(on.ok);
  // Onto the fit of the facets next to theta = pi/2: nearly on the cylinder.
  const double r = std::hypot(on.p.x(), on.p.y());
  EXPECT_NEAR(r, 1.0, 1e-4);
  EXPECT_LE((on.p - inside).norm(), 0.2 + m.surface_info(1).shape->chordal_error());
  EXPECT_GT(on.n.y(), 0.99);
  Grid g = make_grid(3, 3);
  const SurfacePoint same = place_on_surface(g.mesh, nullptr, 1, Vec3(0.5, 0.5, 0.25));
  EXPECT_EQ(same.p, Vec3(0.5, 0.5, 0.25));  // planar: nothing moves
}

TEST(Region, ThreeDimensionalBoxAndBall) {
  QuadMesh m = half_cylinder(12, 4);
  m.finalize();
  // Centroids at z = 0.25, 0.75, 1.25, 1.75; a 3-D box keeps one row, a 2-D one cannot tell.
  EXPECT_EQ(parse_region("box:-2,-2,0,2,2,0.5", m).count(), 12u);
  EXPECT_EQ(parse_region("box:-2,-2,2,2", m).count(), 48u);
  // A ball about the top of the arch at mid-height holds the quads whose centroids are near it.
  const Region ball = parse_region("ball:0,1,1,0.3", m);
  EXPECT_GT(ball.count(), 0u);
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    EXPECT_EQ(ball.contains(q), (m.centroid(q) - Vec3(0, 1, 1)).norm() <= 0.3);
  }
  EXPECT_THROW(parse_region("box:0,0,0,1,1", m), SpecError);           // five numbers
  EXPECT_THROW(parse_region("box:0,0,1,1,1,0", m), SpecError);         // z0 > z1
  EXPECT_THROW(parse_region("ball:0,1,1,0", m), SpecError);            // no radius
  EXPECT_THROW(parse_region("ball:0,1,1", m), SpecError);              // three numbers
  EXPECT_THROW(parse_region("ball:0,10,1,0.5", m), SpecError);         // selects nothing
  try {
    parse_region("box:0,0,0,1,1", m);
  } catch (const SpecError& e) {
    EXPECT_NE(std::string(e.what()).find("expected 4 or 6 numbers"), std::string::npos) << e.what();
  }
}

TEST(Svg, A3DMeshIsDrawnInTheAxonometricViewBackToFront) {
  QuadMesh m = half_cylinder(12, 4);
  m.finalize();
  const SvgViewFrame3d f = svg_view_frame_3d();
  EXPECT_NEAR(f.right.dot(f.up), 0.0, 1e-12);
  EXPECT_NEAR(f.right.dot(f.toward), 0.0, 1e-12);
  EXPECT_NEAR(f.up.dot(f.toward), 0.0, 1e-12);
  EXPECT_GT(f.up.z(), 0.0);
  const std::string svg = render_svg({SvgPanel{&m, "half cylinder", {}}}, {});
  EXPECT_EQ(svg, render_svg({SvgPanel{&m, "half cylinder", {}}}, {}));
  // The polygons, in the order drawn, with the centres of the quads sorted by depth: the pixel
  // centre of the k-th polygon is the projected centre of the k-th farthest quad, up to the
  // picture's scale and offset (pixel y runs down).
  std::vector<std::pair<double, Quad>> depth;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    depth.emplace_back(m.centroid(q).dot(f.toward), q);
  }
  std::sort(depth.begin(), depth.end());
  std::vector<std::array<double, 2>> drawn;
  const std::string key = "<polygon points=\"";
  for (std::size_t pos = svg.find(key); pos != std::string::npos; pos = svg.find(key, pos + 1)) {
    std::string pts = svg.substr(pos + key.size(), svg.find('"', pos + key.size()) - pos - key.size());
    std::replace(pts.begin(), pts.end(), ',', ' ');
    std::istringstream in(pts);
    double x, y, sx = 0, sy = 0;
    int n = 0;
    while (in >> x >> y) sx += x, sy += y, ++n;
    drawn.push_back({sx / n, sy / n});
  }
  ASSERT_EQ(drawn.size(), m.n_quads());
  const Vec3 c0 = m.centroid(depth[0].second), c1 = m.centroid(depth.back().second);
  const double scale = (drawn.back()[0] - drawn[0][0]) / (c1 - c0).dot(f.right);
  ASSERT_GT(scale, 0.0);
  for (std::size_t k = 0; k < drawn.size(); ++k) {
    const Vec3 c = m.centroid(depth[k].second) - c0;
    EXPECT_NEAR(drawn[k][0] - drawn[0][0], scale * c.dot(f.right), 0.05) << k;
    EXPECT_NEAR(drawn[k][1] - drawn[0][1], -scale * c.dot(f.up), 0.05) << k;
  }
}
