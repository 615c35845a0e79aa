#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "quadlasso/core/quad_mesh.h"
#include "unit/mesh_builders.h"

using namespace quadlasso;
using quadlasso::test::make_grid;
using quadlasso::test::snapshot;

namespace {

int count_boundary_half_edges(const QuadMesh& m) {
  int n = 0;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i)
    for (int k = 0; k < 4; ++k) n += m.is_boundary(half_edge(Quad(static_cast<std::uint32_t>(i)), k));
  return n;
}

}  // namespace

TEST(QuadMesh, GridCountsAndTwins) {
  auto g = make_grid(3, 2);
  const QuadMesh& m = g.mesh;
  EXPECT_EQ(m.n_nodes(), 12u);
  EXPECT_EQ(m.n_quads(), 6u);
  EXPECT_EQ(m.n_lines(), 10u);
  // 3x2 cells: 2*(3+2) boundary edges, the other 24-10 half-edges pair up.
  EXPECT_EQ(count_boundary_half_edges(m), 10);
  for (std::size_t i = 0; i < m.quad_capacity(); ++i)
    for (int k = 0; k < 4; ++k) {
      const HalfEdge h = half_edge(Quad(static_cast<std::uint32_t>(i)), k);
      const HalfEdge t = m.twin(h);
      if (!t.is_valid()) continue;
      EXPECT_EQ(m.twin(t), h);
      EXPECT_EQ(m.from(t), m.to(h));
      EXPECT_EQ(m.to(t), m.from(h));
    }
}

TEST(QuadMesh, ValenceAndBoundary) {
  auto g = make_grid(3, 2);
  const QuadMesh& m = g.mesh;
  EXPECT_EQ(m.valence(g.node(1, 1)), 4);
  EXPECT_FALSE(m.is_boundary(g.node(1, 1)));
  EXPECT_EQ(m.valence(g.node(1, 0)), 2);
  EXPECT_TRUE(m.is_boundary(g.node(1, 0)));
  EXPECT_EQ(m.valence(g.node(0, 0)), 1);
  EXPECT_TRUE(m.is_boundary(g.node(3, 2)));
}

TEST(QuadMesh, CirculationIsCounterClockwise) {
  auto g = make_grid(2, 2);
  const QuadMesh& m = g.mesh;
  std::vector<Quad> fan;
  m.quads_around(g.node(1, 1), fan);
  ASSERT_EQ(fan.size(), 4u);
  // Counter-clockwise: each next quad's centroid turns left of the previous one.
  for (std::size_t i = 0; i < 4; ++i) {
    const Vec3 a = m.centroid(fan[i]) - m.position(g.node(1, 1));
    const Vec3 b = m.centroid(fan[(i + 1) % 4]) - m.position(g.node(1, 1));
    EXPECT_GT(a.cross(b).z(), 0.0);
  }
  std::vector<Node> nb;
  m.neighbours(g.node(1, 0), nb);  // boundary node: right, up, left
  ASSERT_EQ(nb.size(), 3u);
  EXPECT_EQ(nb[0], g.node(2, 0));
  EXPECT_EQ(nb[1], g.node(1, 1));
  EXPECT_EQ(nb[2], g.node(0, 0));
  // The canonical outgoing half-edge of a boundary node is its boundary one.
  EXPECT_TRUE(m.is_boundary(m.out_half_edge(g.node(1, 0))));
}

TEST(QuadMesh, ChordWalkCrossesTheGrid) {
  auto g = make_grid(4, 3);
  const QuadMesh& m = g.mesh;
  // Enter quad (0,1) through its left edge and walk opposite edges: 4 quads to the right side.
  HalfEdge h = m.find_half_edge(g.quad(0, 1), g.node(0, 2), g.node(0, 1));
  ASSERT_TRUE(h.is_valid());
  int steps = 0;
  while (true) {
    ++steps;
    const HalfEdge out = opposite_in_quad(h);
    if (m.is_boundary(out)) break;
    h = m.twin(out);
  }
  EXPECT_EQ(steps, 4);
}

TEST(QuadMesh, ClockwiseSurfaceKeepsItsOrderAndNormal) {
  // A lone surface stored clockwise (normal -z, as Gmsh writes a clockwise curve loop) is
  // consistent on its own: nothing is flipped and its normal points down.
  auto g = make_grid(2, 2, {}, /*clockwise=*/true);
  const QuadMesh& m = g.mesh;
  EXPECT_FALSE(m.surface_info(1).flipped);
  EXPECT_NEAR(m.surface_info(1).normal.z(), -1.0, 1e-15);
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) EXPECT_GT(m.area(g.quad(i, j)), 0.0);
  const auto fc = m.file_corners(g.quad(0, 0));
  EXPECT_EQ(fc[0], g.node(0, 0));
  EXPECT_EQ(fc[1], g.node(0, 1));
  EXPECT_EQ(fc[2], g.node(1, 1));
  EXPECT_EQ(fc[3], g.node(1, 0));
}

TEST(QuadMesh, SurfacesOfOppositeOrientationAreLinked) {
  // Two unit squares side by side, surface 1 counter-clockwise, surface 2 clockwise: surface 2
  // is stored flipped so both run the same way, and written back in its file order.
  QuadMesh m;
  std::array<Node, 6> n;
  const double xy[6][2] = {{0, 0}, {1, 0}, {2, 0}, {0, 1}, {1, 1}, {2, 1}};
  for (int i = 0; i < 6; ++i) n[static_cast<std::size_t>(i)] = m.add_node(Vec3(xy[i][0], xy[i][1], 0), static_cast<std::size_t>(i + 1));
  m.add_quad({n[0], n[1], n[4], n[3]}, 1, 1);
  m.add_quad({n[1], n[4], n[5], n[2]}, 2, 2);  // clockwise
  auto problems = m.finalize();
  EXPECT_TRUE(problems.empty());
  EXPECT_FALSE(m.surface_info(1).flipped);
  EXPECT_TRUE(m.surface_info(2).flipped);
  const HalfEdge h = m.find_half_edge(Quad(0), n[1], n[4]);
  ASSERT_TRUE(h.is_valid());
  EXPECT_TRUE(m.twin(h).is_valid());
  EXPECT_EQ(quad_of(m.twin(h)), Quad(1));
  EXPECT_GT(m.area(Quad(1)), 0.0);
  EXPECT_NEAR(m.surface_info(2).normal.z(), 1.0, 1e-15);
  const auto fc = m.file_corners(Quad(1));
  EXPECT_EQ(fc[0], n[1]);
  EXPECT_EQ(fc[1], n[4]);
  EXPECT_EQ(fc[2], n[5]);
  EXPECT_EQ(fc[3], n[2]);
}

TEST(QuadMesh, ThreeQuadsOnOneEdgeAreReported) {
  QuadMesh m;
  std::vector<Node> n;
  const double xy[8][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {2, 0}, {2, 1}, {1, 2}, {0, 2}};
  for (int i = 0; i < 8; ++i) n.push_back(m.add_node(Vec3(xy[i][0], xy[i][1], 0), static_cast<std::size_t>(i + 1)));
  m.add_quad({n[0], n[1], n[2], n[3]}, 1, 1);
  m.add_quad({n[1], n[4], n[5], n[2]}, 1, 2);
  m.add_quad({n[2], n[1], n[6], n[7]}, 1, 3);  // reuses edge 1-2 a third time
  auto problems = m.finalize();
  bool found = false;
  for (auto& p : problems) found |= p.kind == BuildProblem::Kind::nonmanifold_edge && p.quad_tags.size() == 3;
  EXPECT_TRUE(found);
}

TEST(QuadMesh, RelinkAfterRemovingAndRestoringAQuadIsExact) {
  auto g = make_grid(3, 3);
  QuadMesh& m = g.mesh;
  const auto before = snapshot(m);
  const Quad q = g.quad(1, 1);
  // The quads around the removed quad's nodes: the whole 3x3 block.
  std::vector<Quad> ring;
  for (int k = 0; k < 4; ++k) {
    std::vector<Quad> fan;
    m.quads_around(m.corner(q, k), fan);
    ring.insert(ring.end(), fan.begin(), fan.end());
  }
  m.raw_set_quad_deleted(q, true);
  EXPECT_TRUE(m.relink(ring));
  EXPECT_EQ(m.n_quads(), 8u);
  EXPECT_TRUE(m.is_boundary(g.node(1, 1)));  // now on the hole
  EXPECT_EQ(m.valence(g.node(1, 1)), 3);
  m.raw_set_quad_deleted(q, false);
  EXPECT_TRUE(m.relink(ring));
  EXPECT_TRUE(snapshot(m) == before);
}

TEST(QuadMesh, CompactKeepsOrderAndConnectivity) {
  auto g = make_grid(3, 1);
  QuadMesh& m = g.mesh;
  // Delete the last quad and the two nodes only it used.
  const Quad q = g.quad(2, 0);
  std::vector<Quad> touched{g.quad(1, 0), q};
  m.raw_set_quad_deleted(q, true);
  m.raw_set_node_deleted(g.node(3, 0), true);
  m.raw_set_node_deleted(g.node(3, 1), true);
  m.relink(touched);
  m.compact();
  EXPECT_EQ(m.node_capacity(), 6u);
  EXPECT_EQ(m.quad_capacity(), 2u);
  EXPECT_EQ(m.tag(Quad(1)), 2u);
  EXPECT_EQ(m.tag(Node(3)), 5u);  // node (0,1) had tag 5
  const HalfEdge h = m.find_half_edge(Quad(0), Node(1), Node(4));  // (1,0) -> (1,1)
  ASSERT_TRUE(h.is_valid());
  EXPECT_EQ(quad_of(m.twin(h)), Quad(1));
}

TEST(QuadMesh, HandlesPrint) {
  std::ostringstream os;
  os << Node(3) << ' ' << Quad(12) << ' ' << HalfEdge() << ' ' << Line(0);
  EXPECT_EQ(os.str(), "n3 q12 h- l0");
}
