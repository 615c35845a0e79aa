#include <gtest/gtest.h>

#include "quadlasso/core/classify.h"

#include <set>
#include "unit/mesh_builders.h"

using namespace quadlasso;

TEST(Classify, GridWithoutClassificationGetsCornersAndSides) {
  auto g = test::make_grid(3, 2, {}, false, false);
  QuadMesh& m = g.mesh;
  // Forget the classification and the line elements, as a bare API mesh would have none.
  for (std::size_t i = 0; i < m.node_capacity(); ++i) m.raw_set_class(Node(static_cast<std::uint32_t>(i)), NodeClass{});
  for (std::size_t i = 0; i < m.line_capacity(); ++i) m.raw_set_line_deleted(Line(static_cast<std::uint32_t>(i)), true);
  QuadMesh bare;
  for (std::size_t i = 0; i < m.node_capacity(); ++i)
    bare.add_node(m.position(Node(static_cast<std::uint32_t>(i))), i + 1);
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) bare.add_quad(m.corners(Quad(static_cast<std::uint32_t>(i))), 7, i + 1);
  bare.finalize();
  const ClassifyResult r = derive_classification(bare);
  EXPECT_EQ(r.points_added, 4);
  EXPECT_EQ(r.curves_added, 4);
  EXPECT_EQ(bare.classification(g.node(0, 0)).dim, GeomDim::point);
  EXPECT_EQ(bare.classification(g.node(3, 2)).dim, GeomDim::point);
  EXPECT_EQ(bare.classification(g.node(1, 0)).dim, GeomDim::curve);
  EXPECT_EQ(bare.classification(g.node(1, 0)).entity, bare.classification(g.node(2, 0)).entity);
  EXPECT_NE(bare.classification(g.node(1, 0)).entity, bare.classification(g.node(3, 1)).entity);
  EXPECT_EQ(bare.classification(g.node(1, 1)).dim, GeomDim::surface);
  // Each new curve is bounded by two of the new points.
  const int c = bare.classification(g.node(1, 0)).entity;
  EXPECT_TRUE(bare.curve_has_point(c, bare.classification(g.node(0, 0)).entity));
  EXPECT_TRUE(bare.curve_has_point(c, bare.classification(g.node(3, 0)).entity));
}

TEST(Classify, InterfaceBetweenSurfacesBecomesACurve) {
  QuadMesh m;
  for (int j = 0; j <= 1; ++j)
    for (int i = 0; i <= 2; ++i) m.add_node(Vec3(i, j, 0), static_cast<std::size_t>(j * 3 + i + 1));
  m.add_quad({Node(0), Node(1), Node(4), Node(3)}, 1, 1);
  m.add_quad({Node(1), Node(2), Node(5), Node(4)}, 2, 2);
  m.finalize();
  derive_classification(m);
  // Nodes 1 and 4 lie on the shared edge; where it meets the outer boundary they are points.
  EXPECT_EQ(m.classification(Node(1)).dim, GeomDim::point);
  EXPECT_EQ(m.classification(Node(4)).dim, GeomDim::point);
}

TEST(Classify, ClosedCurveWithoutCornersHasNoPoints) {
  QuadMesh a = test::make_annulus(16, 2);
  QuadMesh bare;
  for (std::size_t i = 0; i < a.node_capacity(); ++i) bare.add_node(a.position(Node(static_cast<std::uint32_t>(i))), i + 1);
  for (std::size_t i = 0; i < a.quad_capacity(); ++i) bare.add_quad(a.corners(Quad(static_cast<std::uint32_t>(i))), 1, i + 1);
  bare.finalize();
  const ClassifyResult r = derive_classification(bare);
  EXPECT_EQ(r.curves_added, 2);
  EXPECT_EQ(r.points_added, 0);
}

// A line element over two quad edges, as Gmsh's full-quad subdivision leaves the lines of an
// embedded curve: split at the node between, which goes on the line's curve.
TEST(Classify, LineOverTwoQuadEdgesIsSplitAtTheNodeBetween) {
  auto g = test::make_grid(4, 2, {}, false, false);
  QuadMesh& m = g.mesh;
  // An embedded curve 9 along y = 1 from x = 0 to x = 4 (its middle nodes are surface nodes), as
  // two line elements of two edges each.
  m.add_line(g.node(0, 1), g.node(2, 1), 9, 100);
  m.add_line(g.node(2, 1), g.node(4, 1), 9, 101);
  NodeClass c9;
  c9.dim = GeomDim::curve;
  c9.entity = 9;
  m.raw_set_class(g.node(2, 1), c9);
  std::size_t next = 200;
  const LineRepair r = split_lines_along_quad_edges(m, next);
  EXPECT_EQ(r.lines_split, 2u);
  EXPECT_EQ(r.lines_added, 2u);
  EXPECT_EQ(next, 202u);
  EXPECT_EQ(r.curves, std::set<int>{9});
  ASSERT_EQ(r.nodes_on_curves.size(), 2u);
  EXPECT_EQ(r.nodes_on_curves[0], g.node(1, 1));
  EXPECT_EQ(r.nodes_on_curves[1], g.node(3, 1));
  EXPECT_EQ(m.classification(g.node(1, 1)).dim, GeomDim::curve);
  EXPECT_EQ(m.classification(g.node(1, 1)).entity, 9);
  // The first piece keeps the tag.
  const Line first(static_cast<std::uint32_t>(m.line_capacity() - 4));
  EXPECT_EQ(m.tag(first), 100u);
  EXPECT_EQ(m.line_nodes(first)[1], g.node(1, 1));
  m.finalize();
  std::size_t on_edges = 0;
  for (std::size_t i = 0; i < m.line_capacity(); ++i) {
    const auto [a, b] = m.line_nodes(Line(static_cast<std::uint32_t>(i)));
    on_edges += m.find_half_edge(a, b).is_valid() || m.find_half_edge(b, a).is_valid();
  }
  EXPECT_EQ(on_edges, m.line_capacity());
}

// No chain along the line: a diagonal of a quad is not split through the quad's other corners.
TEST(Classify, DiagonalLineIsLeftAsItIs) {
  auto g = test::make_grid(2, 2, {}, false, false);
  g.mesh.add_line(g.node(0, 0), g.node(1, 1), 9, 100);
  std::size_t next = 200;
  const LineRepair r = split_lines_along_quad_edges(g.mesh, next);
  EXPECT_EQ(r.lines_split, 0u);
  EXPECT_EQ(next, 200u);
}
