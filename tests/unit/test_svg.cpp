#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "quadlasso/core/quad_mesh.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/report/svg.h"
#include "unit/mesh_builders.h"

using namespace quadlasso;

namespace {

struct P2 {
  double x, y;
};
using Polygon = std::vector<P2>;

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t pos = s.find(what); pos != std::string::npos; pos = s.find(what, pos + what.size())) ++n;
  return n;
}

std::vector<Polygon> polygons(const std::string& svg) {
  std::vector<Polygon> out;
  const std::string key = "<polygon points=\"";
  for (std::size_t pos = svg.find(key); pos != std::string::npos; pos = svg.find(key, pos + 1)) {
    const std::size_t b = pos + key.size(), e = svg.find('"', b);
    std::string pts = svg.substr(b, e - b);
    std::replace(pts.begin(), pts.end(), ',', ' ');
    Polygon poly;
    const char* c = pts.c_str();
    char* end = nullptr;
    for (;;) {
      const double x = std::strtod(c, &end);
      if (end == c) break;
      c = end;
      const double y = std::strtod(c, &end);
      c = end;
      poly.push_back({x, y});
    }
    out.push_back(poly);
  }
  return out;
}

//! Polygons in the fill group `<g fill="COLOR">` (groups of polygons are not nested).
std::size_t polygons_in_group(const std::string& svg, const std::string& color) {
  const std::size_t b = svg.find("<g fill=\"" + color + "\">");
  if (b == std::string::npos) return 0;
  const std::size_t e = svg.find("</g>", b);
  return count(svg.substr(b, e - b), "<polygon");
}

//! The path data of the n-th `<path ... stroke="COLOR" ...>` element.
std::string path_data(const std::string& svg, const std::string& color) {
  const std::size_t b = svg.find("<path fill=\"none\" stroke=\"" + color + "\"");
  if (b == std::string::npos) return {};
  const std::size_t d = svg.find(" d=\"", b) + 4;
  return svg.substr(d, svg.find('"', d) - d);
}

//! Segments in path data made of M, L and Z commands.
std::size_t segments(const std::string& d) { return count(d, "L") + count(d, "Z"); }

double dist(P2 a, P2 b) { return std::hypot(a.x - b.x, a.y - b.y); }

std::string render(const QuadMesh& m, SvgOptions opt = {}, const std::string& title = "t") {
  return render_svg({SvgPanel{&m, title, {}}}, opt);
}

//! A 4 x 2 grid whose left half is surface 3 and right half surface 7 (both normal +z).
QuadMesh two_surfaces() {
  QuadMesh m;
  for (int j = 0; j <= 2; ++j)
    for (int i = 0; i <= 4; ++i) m.add_node(Vec3(i, j, 0), static_cast<std::size_t>(j * 5 + i + 1));
  auto n = [](int i, int j) { return Node(static_cast<std::uint32_t>(j * 5 + i)); };
  std::size_t tag = 1;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 4; ++i) m.add_quad({n(i, j), n(i + 1, j), n(i + 1, j + 1), n(i, j + 1)}, i < 2 ? 3 : 7, tag++);
  m.finalize();
  return m;
}

}  // namespace

TEST(Svg, OnePolygonPerLiveQuad) {
  const test::Grid g = test::make_grid(5, 4);
  const std::string svg = render(g.mesh);
  EXPECT_EQ(count(svg, "<polygon"), 20u);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  // The title has the count and the min scaled Jacobian.
  EXPECT_NE(svg.find("t: 20 quads, min SJ 1.000"), std::string::npos);
  // The boundary of a 5 x 4 grid: 18 edges, one closed loop.
  const std::string d = path_data(svg, "#111111");
  EXPECT_EQ(segments(d), 18u);
  EXPECT_EQ(count(d, "M"), 1u);
}

TEST(Svg, DeletedQuadIsNotDrawn) {
  test::Grid g = test::make_grid(3, 3);
  g.mesh.raw_set_quad_deleted(g.quad(1, 1), true);
  const std::string svg = render(g.mesh);
  const std::vector<Polygon> polys = polygons(svg);
  ASSERT_EQ(polys.size(), 8u);
  // No polygon is centred in the middle of the drawing, where the deleted quad was.
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const Polygon& p : polys)
    for (P2 c : p) {
      xmin = std::min(xmin, c.x), xmax = std::max(xmax, c.x);
      ymin = std::min(ymin, c.y), ymax = std::max(ymax, c.y);
    }
  const P2 mid{(xmin + xmax) / 2, (ymin + ymax) / 2};
  const double cell = (xmax - xmin) / 3;
  for (const Polygon& p : polys) {
    P2 c{0, 0};
    for (P2 q : p) c.x += q.x / 4, c.y += q.y / 4;
    EXPECT_GT(dist(c, mid), cell / 2);
  }
  // The hole's rim is drawn as boundary: 12 outer + 4 inner edges.
  EXPECT_EQ(segments(path_data(svg, "#111111")), 16u);
}

TEST(Svg, InvertedQuadGetsTheInvertedColour) {
  test::Grid g = test::make_grid(3, 3);
  g.mesh.raw_set_position(g.node(1, 1), Vec3(2.5, 2.5, 0));
  std::size_t inverted = 0;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) inverted += scaled_jacobian(g.mesh, g.quad(i, j)) <= 0.0;
  ASSERT_GE(inverted, 1u);
  const std::string svg = render(g.mesh);
  EXPECT_EQ(count(svg, "<polygon"), 9u);
  EXPECT_EQ(polygons_in_group(svg, svg_inverted_color), inverted);
  EXPECT_NE(svg.find(std::to_string(inverted) + " inverted"), std::string::npos);
  EXPECT_EQ(svg_quality_color(0.0), svg_inverted_color);
  EXPECT_EQ(svg_quality_color(-0.5), svg_inverted_color);
  EXPECT_NE(svg_quality_color(0.01), svg_inverted_color);
  EXPECT_NE(svg_quality_color(1.0), svg_quality_color(0.5));
  // Without the inversion there is no inverted group.
  const test::Grid ok = test::make_grid(3, 3);
  EXPECT_EQ(polygons_in_group(render(ok.mesh), svg_inverted_color), 0u);
}

TEST(Svg, TwoPanelsDoubleThePolygons) {
  const test::Grid g = test::make_grid(4, 3);
  const std::string one = render(g.mesh);
  const std::string two = render_svg({SvgPanel{&g.mesh, "before", {}}, SvgPanel{&g.mesh, "after", {}}}, {});
  EXPECT_EQ(count(one, "<polygon"), 12u);
  EXPECT_EQ(count(two, "<polygon"), 24u);
  EXPECT_NE(two.find("before: 12 quads"), std::string::npos);
  EXPECT_NE(two.find("after: 12 quads"), std::string::npos);
  // Same scale: the first quad has the same size in both panels.
  const std::vector<Polygon> p = polygons(two);
  EXPECT_NEAR(dist(p[0][0], p[0][1]), dist(p[12][0], p[12][1]), 0.02);
  // Side by side: the second panel lies right of the first.
  double right_of_first = -1e300, left_of_second = 1e300;
  for (std::size_t i = 0; i < 12; ++i)
    for (P2 c : p[i]) right_of_first = std::max(right_of_first, c.x);
  for (std::size_t i = 12; i < 24; ++i)
    for (P2 c : p[i]) left_of_second = std::min(left_of_second, c.x);
  EXPECT_LT(right_of_first, left_of_second);
}

TEST(Svg, SameScaleAcrossPanelsOfDifferentSize) {
  const test::Grid big = test::make_grid(8, 4), small = test::make_grid(2, 2);
  const std::string svg = render_svg({SvgPanel{&big.mesh, "a", {}}, SvgPanel{&small.mesh, "b", {}}}, {});
  const std::vector<Polygon> p = polygons(svg);
  ASSERT_EQ(p.size(), 36u);
  EXPECT_NEAR(dist(p[0][0], p[0][1]), dist(p[32][0], p[32][1]), 0.02);
}

TEST(Svg, TiltedGridKeepsItsAspectRatio) {
  // A 6 x 3 grid in a plane tilted 60 degrees about x: seen from above it would be 6 x 1.5.
  const double a = 60.0 * 3.14159265358979323846 / 180.0;
  test::Frame f;
  f.origin = Vec3(1, -2, 3);
  f.ex = Vec3::UnitX();
  f.ey = Vec3(0, std::cos(a), std::sin(a));
  const test::Grid g = test::make_grid(6, 3, f);
  const std::vector<Polygon> polys = polygons(render(g.mesh));
  ASSERT_EQ(polys.size(), 18u);
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const Polygon& p : polys)
    for (P2 c : p) {
      xmin = std::min(xmin, c.x), xmax = std::max(xmax, c.x);
      ymin = std::min(ymin, c.y), ymax = std::max(ymax, c.y);
    }
  ASSERT_GT(ymax - ymin, 1.0);
  EXPECT_NEAR((xmax - xmin) / (ymax - ymin), 2.0, 0.01);
}

TEST(Svg, AnyPlaneOrientationDrawsSquaresAsSquares) {
  const Vec3 n = Vec3(0.3, -0.5, 0.8).normalized();
  for (const Vec3& normal :
       {n, Vec3(-n), Vec3(Vec3(0.9, 0.1, -0.3).normalized()), Vec3(Vec3(0, 1, 0.2).normalized())}) {
    const Vec3 seed(1, 2, 0.5);
    test::Frame f;
    f.ex = (seed - seed.dot(normal) * normal).normalized();
    f.ey = normal.cross(f.ex);
    const test::Grid g = test::make_grid(5, 3, f);
    const std::vector<Polygon> polys = polygons(render(g.mesh));
    ASSERT_EQ(polys.size(), 15u);
    for (const Polygon& p : polys) {
      ASSERT_EQ(p.size(), 4u);
      const double side = dist(p[0], p[1]);
      ASSERT_GT(side, 10.0);
      for (int i = 1; i < 4; ++i)
        EXPECT_NEAR(dist(p[static_cast<std::size_t>(i)], p[static_cast<std::size_t>((i + 1) % 4)]), side, 0.01 * side);
      EXPECT_NEAR(dist(p[0], p[2]), dist(p[1], p[3]), 0.01 * side);
    }
  }
}

TEST(Svg, YAxisPointsUpAndXRight) {
  // A 2 x 2 grid without its top-right quad (i = 1, j = 1): the gap must be drawn top right.
  test::Grid g = test::make_grid(2, 2);
  g.mesh.raw_set_quad_deleted(g.quad(1, 1), true);
  const std::vector<Polygon> polys = polygons(render(g.mesh));
  ASSERT_EQ(polys.size(), 3u);
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const Polygon& p : polys)
    for (P2 c : p) {
      xmin = std::min(xmin, c.x), xmax = std::max(xmax, c.x);
      ymin = std::min(ymin, c.y), ymax = std::max(ymax, c.y);
    }
  for (const Polygon& p : polys) {
    P2 c{0, 0};
    for (P2 q : p) c.x += q.x / 4, c.y += q.y / 4;
    EXPECT_FALSE(c.x > (xmin + xmax) / 2 && c.y < (ymin + ymax) / 2) << "a quad is drawn where the gap should be";
  }
}

TEST(Svg, ViewFrameIsStableAndUpright) {
  auto near = [](const Vec3& a, const Vec3& b) { return (a - b).norm() < 1e-12; };
  for (const Vec3& z : {Vec3(Vec3::UnitZ()), Vec3(-Vec3::UnitZ())}) {
    const SvgViewFrame f = svg_view_frame(z);
    EXPECT_TRUE(near(f.right, Vec3::UnitX()));
    EXPECT_TRUE(near(f.up, Vec3::UnitY()));
  }
  for (const Vec3& y : {Vec3(Vec3::UnitY()), Vec3(-Vec3::UnitY())}) {
    const SvgViewFrame f = svg_view_frame(y);
    EXPECT_TRUE(near(f.right, Vec3::UnitX()));
    EXPECT_TRUE(near(f.up, Vec3::UnitZ()));
  }
  const SvgViewFrame fx = svg_view_frame(Vec3::UnitX());
  EXPECT_TRUE(near(fx.right, Vec3::UnitY()));
  EXPECT_TRUE(near(fx.up, Vec3::UnitZ()));
  const Vec3 n = Vec3(0.296, -0.5, 0.814).normalized();
  const SvgViewFrame f = svg_view_frame(n);
  EXPECT_NEAR(f.right.norm(), 1.0, 1e-12);
  EXPECT_NEAR(f.up.norm(), 1.0, 1e-12);
  EXPECT_NEAR(f.right.dot(f.up), 0.0, 1e-12);
  EXPECT_NEAR(f.right.dot(n), 0.0, 1e-12);
  EXPECT_NEAR(f.up.dot(n), 0.0, 1e-12);
  EXPECT_GT(f.up.y(), 0.0);
  EXPECT_GT(f.right.x(), 0.0);
  // A degenerate normal falls back to the z = 0 plane.
  EXPECT_TRUE(near(svg_view_frame(Vec3::Zero()).right, Vec3::UnitX()));
}

TEST(Svg, OutputIsDeterministic) {
  test::Grid g = test::make_grid(6, 5);
  g.mesh.raw_set_position(g.node(2, 2), Vec3(2.3, 1.7, 0));
  const test::Grid h = test::make_grid(3, 3);
  SvgOptions opt;
  opt.histogram = true;
  const std::vector<SvgPanel> panels{SvgPanel{&g.mesh, "a", {}}, SvgPanel{&h.mesh, "b", {}}};
  const std::string first = render_svg(panels, opt);
  EXPECT_EQ(first, render_svg(panels, opt));
  opt.color = SvgColor::surface;
  EXPECT_EQ(render_svg(panels, opt), render_svg(panels, opt));
  // Numbers have two decimals at most.
  for (const Polygon& p : polygons(first))
    for (P2 c : p) {
      EXPECT_NEAR(c.x * 100, std::round(c.x * 100), 1e-6);
      EXPECT_NEAR(c.y * 100, std::round(c.y * 100), 1e-6);
    }
}

TEST(Svg, QualityLegendHasTheColourBarAndTicks) {
  const test::Grid g = test::make_grid(2, 2);
  const std::string svg = render(g.mesh);
  EXPECT_NE(svg.find("id=\"legend\""), std::string::npos);
  EXPECT_NE(svg.find("<linearGradient"), std::string::npos);
  EXPECT_NE(svg.find("scaled Jacobian"), std::string::npos);
  for (const char* tick : {">0<", ">0.2<", ">0.4<", ">0.6<", ">0.8<", ">1<"})
    EXPECT_NE(svg.find(tick), std::string::npos) << tick;
  EXPECT_NE(svg.find(std::string("fill=\"") + svg_inverted_color + "\""), std::string::npos);
  EXPECT_NE(svg.find("inverted"), std::string::npos);
}

TEST(Svg, SurfaceModeColoursAndListsEachSurface) {
  const QuadMesh m = two_surfaces();
  SvgOptions opt;
  opt.color = SvgColor::surface;
  const std::string svg = render(m, opt);
  EXPECT_EQ(count(svg, "<polygon"), 8u);
  EXPECT_NE(svg.find("id=\"legend\""), std::string::npos);
  EXPECT_NE(svg.find(">surface 3<"), std::string::npos);
  EXPECT_NE(svg.find(">surface 7<"), std::string::npos);
  EXPECT_EQ(svg.find(">surface 1<"), std::string::npos);
  EXPECT_EQ(count(svg, "<g fill="), 2u);  // one fill group per surface
  EXPECT_EQ(svg.find("<linearGradient"), std::string::npos);
  // Boundary (12 edges) and the interface between the surfaces (2 edges) in one path.
  EXPECT_EQ(count(svg, "stroke=\"#111111\""), 1u);
  EXPECT_EQ(segments(path_data(svg, "#111111")), 14u);
}

TEST(Svg, RegionModeHighlightsTheRegionAndItsOutline) {
  const test::Grid g = test::make_grid(4, 4);
  SvgPanel p{&g.mesh, "region", std::vector<std::uint8_t>(g.mesh.quad_capacity(), 0)};
  for (const Quad q : {g.quad(1, 1), g.quad(2, 1), g.quad(1, 2), g.quad(2, 2), g.quad(3, 3)}) p.region[q.idx()] = 1;
  SvgOptions opt;
  opt.color = SvgColor::region;
  const std::string svg = render_svg({p}, opt);
  EXPECT_EQ(polygons_in_group(svg, svg_region_in_color), 5u);
  EXPECT_EQ(polygons_in_group(svg, svg_region_out_color), 11u);
  // Outline: 8 edges round the 2 x 2 block, 4 round the corner quad (2 on the boundary).
  const std::string d = path_data(svg, svg_region_outline_color);
  EXPECT_EQ(segments(d), 12u);
  EXPECT_NE(svg.find(">in the region<"), std::string::npos);
  EXPECT_NE(svg.find("region: 16 quads, min SJ 1.000, 5 in the region"), std::string::npos);
  // No region given: everything grey, no outline.
  const std::string none = render_svg({SvgPanel{&g.mesh, "x", {}}}, opt);
  EXPECT_EQ(polygons_in_group(none, svg_region_out_color), 16u);
  EXPECT_TRUE(path_data(none, svg_region_outline_color).empty());
}

TEST(Svg, HistogramUnderEachPanel) {
  test::Grid g = test::make_grid(4, 4);
  g.mesh.raw_set_position(g.node(1, 1), Vec3(2.5, 2.5, 0));
  const test::Grid h = test::make_grid(5, 4);
  SvgOptions opt;
  EXPECT_EQ(count(render(g.mesh, opt), "scaled Jacobian distribution"), 0u);
  opt.histogram = true;
  const std::string svg = render_svg({SvgPanel{&g.mesh, "a", {}}, SvgPanel{&h.mesh, "b", {}}}, opt);
  EXPECT_EQ(count(svg, "scaled Jacobian distribution"), 2u);
  EXPECT_EQ(count(svg, ">inv<"), 2u);
  EXPECT_NE(svg.find(">20<"), std::string::npos);  // all 20 quads of the 5 x 4 grid in the top bin
  // Taller than without histograms.
  opt.histogram = false;
  const std::string plain = render_svg({SvgPanel{&g.mesh, "a", {}}, SvgPanel{&h.mesh, "b", {}}}, opt);
  EXPECT_GT(svg.size(), plain.size());
}

TEST(Svg, TitleIsEscaped) {
  const test::Grid g = test::make_grid(1, 1);
  const std::string svg = render(g.mesh, {}, "a<b & \"c\"");
  EXPECT_NE(svg.find("a&lt;b &amp; &quot;c&quot;: 1 quads"), std::string::npos);
  EXPECT_EQ(svg.find("a<b"), std::string::npos);
}

TEST(Svg, BadArgumentsThrow) {
  const test::Grid g = test::make_grid(2, 2);
  EXPECT_THROW(render_svg({}, {}), std::invalid_argument);
  EXPECT_THROW(render_svg({SvgPanel{nullptr, "x", {}}}, {}), std::invalid_argument);
  EXPECT_THROW(render_svg({SvgPanel{&g.mesh, "x", std::vector<std::uint8_t>(3, 1)}}, {}), std::invalid_argument);
}

TEST(Svg, EmptyMeshGivesAPictureWithoutPolygons) {
  test::Grid g = test::make_grid(2, 1);
  g.mesh.raw_set_quad_deleted(g.quad(0, 0), true);
  g.mesh.raw_set_quad_deleted(g.quad(1, 0), true);
  const std::string svg = render(g.mesh);
  EXPECT_EQ(count(svg, "<polygon"), 0u);
  EXPECT_NE(svg.find("t: 0 quads"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
}

TEST(Svg, LargeMeshStaysCompact) {
  const test::Grid g = test::make_grid(150, 140);  // 21000 quads
  const std::string svg = render(g.mesh);
  EXPECT_EQ(count(svg, "<polygon"), 21000u);
  EXPECT_LT(svg.size(), 3u * 1024 * 1024);
}
