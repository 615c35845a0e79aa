// Each chord operation on meshes built in code: exact counts, validity, and exactly the chord
// changes its header states.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "quadlasso/core/geometry.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/dual/chords.h"
#include "quadlasso/ops/collapse.h"
#include "quadlasso/ops/corner_template.h"
#include "quadlasso/ops/doublet.h"
#include "quadlasso/ops/edge_swap.h"
#include "quadlasso/ops/face_close.h"
#include "quadlasso/ops/face_open.h"
#include "quadlasso/ops/pull_chord.h"
#include "unit/mesh_builders.h"

using namespace quadlasso;

namespace {

// Where a chord enters and leaves a structured grid, as "left 1" (boundary side and cell index).
std::string end_name(const QuadMesh& m, HalfEdge boundary, int nx, int ny) {
  const Vec3 a = m.position(m.from(boundary)), b = m.position(m.to(boundary));
  const Vec3 mid = 0.5 * (a + b);
  const double eps = 1e-9;
  if (std::abs(mid.x()) < eps) return "left " + std::to_string(static_cast<int>(mid.y()));
  if (std::abs(mid.x() - nx) < eps) return "right " + std::to_string(static_cast<int>(mid.y()));
  if (std::abs(mid.y()) < eps) return "bottom " + std::to_string(static_cast<int>(mid.x()));
  if (std::abs(mid.y() - ny) < eps) return "top " + std::to_string(static_cast<int>(mid.x()));
  return "inside";
}

// The chord's two ends, sorted, joined by " <-> ".
std::string ends(const QuadMesh& m, const Chord& c, int nx, int ny) {
  std::string a = end_name(m, c.crossings.front(), nx, ny);
  std::string b = end_name(m, opposite_in_quad(c.crossings.back()), nx, ny);
  if (b < a) std::swap(a, b);
  return a + " <-> " + b;
}

std::vector<std::string> all_ends(const QuadMesh& m, int nx, int ny) {
  std::vector<std::string> e;
  for (const Chord& c : extract_chords(m).chords) e.push_back(ends(m, c, nx, ny));
  std::sort(e.begin(), e.end());
  return e;
}

bool has(const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) != v.end(); }

CommitCheck topological() {
  CommitCheck c;
  c.require_positive = false;
  return c;
}

}  // namespace

TEST(DoubletInsertion, TurnsBothChordsAndCanBeRemoved) {
  auto g = test::make_grid(3, 3);
  QuadMesh& m = g.mesh;
  Journal j(m);
  const Quad q = g.quad(1, 1);
  const auto original = m.corners(q);
  const Node e = insert_doublet(j, q, 0);
  ASSERT_TRUE(e.is_valid());
  EXPECT_EQ(m.n_nodes(), 17u);
  EXPECT_EQ(m.n_quads(), 10u);
  EXPECT_EQ(m.valence(e), 2);
  // E0 (bottom) now turns into E3 (left); E1 (right) into E2 (top).
  const auto e2 = all_ends(m, 3, 3);
  EXPECT_TRUE(has(e2, "bottom 1 <-> left 1"));
  EXPECT_TRUE(has(e2, "right 1 <-> top 1"));
  EXPECT_EQ(e2.size(), 6u);
  // Temporary by design: the mesh is not valid with the doublet in it.
  const ValidityReport r = check_validity(m);
  EXPECT_FALSE(r.ok());
  bool doublet_reported = false;
  for (const Problem& p : r.problems) doublet_reported |= p.kind == Problem::Kind::interior_valence_2;
  EXPECT_TRUE(doublet_reported);
  // Removal gives back the original quad, tag and corner order included.
  ASSERT_TRUE(is_doublet_removal_ok(m, e));
  ASSERT_TRUE(remove_doublet(j, e));
  EXPECT_EQ(m.n_quads(), 9u);
  EXPECT_EQ(m.n_nodes(), 16u);
  EXPECT_EQ(m.corners(q), original);
  EXPECT_TRUE(check_validity(m).ok());
  EXPECT_EQ(all_ends(m, 3, 3).size(), 6u);
}

TEST(DoubletRemoval, RemovesTheChainOneRemovalLeaves) {
  // A doublet e in the middle quad, then a doublet f in one of e's quads along the diagonal from
  // a corner to e: e has three quads, f two. Removing f gives e back its valence 2, so f alone
  // cannot be removed; the chain removal takes f, then e.
  auto g = test::make_grid(3, 3);
  QuadMesh& m = g.mesh;
  Journal j(m);
  const Quad q = g.quad(1, 1);
  const auto original = m.corners(q);
  const Node e = insert_doublet(j, q, 0);
  ASSERT_TRUE(e.is_valid());
  const Node f = insert_doublet(j, q, 1);  // q = (c1, c2, e, f): the diagonal from c1 to e
  ASSERT_TRUE(f.is_valid());
  EXPECT_EQ(m.valence(e), 3);
  EXPECT_EQ(m.valence(f), 2);
  EXPECT_EQ(m.n_quads(), 11u);
  CommitCheck topo;  // topology only: the quads at a doublet meet at 180 degrees
  topo.require_positive = false;
  EXPECT_FALSE(remove_doublet(j, f, topo));  // it would leave e a doublet
  EXPECT_EQ(m.n_quads(), 11u);
  std::vector<Node> seen;
  ASSERT_TRUE(remove_doublets(j, {f}, topo, &seen));
  EXPECT_TRUE(std::find(seen.begin(), seen.end(), e) != seen.end());
  EXPECT_EQ(m.n_quads(), 9u);
  EXPECT_EQ(m.n_nodes(), 16u);
  EXPECT_TRUE(m.is_deleted(e));
  EXPECT_TRUE(m.is_deleted(f));
  EXPECT_TRUE(check_validity(m).ok());
  // The quad left is the middle cell again (its corners, up to where the loop starts).
  auto now = m.corners(q);
  std::rotate(now.begin(), std::find(now.begin(), now.end(), original[0]), now.end());
  EXPECT_EQ(now, original);
}

TEST(FaceClose, RemovesTheQuadAndTurnsItsChords) {
  auto g = test::make_grid(3, 3);
  QuadMesh& m = g.mesh;
  Journal j(m);
  ASSERT_TRUE(is_face_close_ok(m, g.quad(1, 1), 0, nullptr));
  ASSERT_TRUE(close_face(j, g.quad(1, 1), 0, nullptr));
  EXPECT_EQ(m.n_quads(), 8u);
  EXPECT_EQ(m.n_nodes(), 15u);
  // The merged node sits at the midpoint of the closed diagonal.
  EXPECT_TRUE(m.position(g.node(1, 1)).isApprox(Vec3(1.5, 1.5, 0)));
  EXPECT_EQ(m.valence(g.node(1, 1)), 6);
  const auto e = all_ends(m, 3, 3);
  EXPECT_TRUE(has(e, "left 1 <-> top 1"));      // E3 -> E2
  EXPECT_TRUE(has(e, "bottom 1 <-> right 1"));  // E0 -> E1
  std::vector<std::size_t> len;
  for (const Chord& c : extract_chords(m).chords) len.push_back(c.length());
  std::sort(len.begin(), len.end());
  EXPECT_EQ(len, (std::vector<std::size_t>{2, 2, 3, 3, 3, 3}));
  EXPECT_TRUE(check_validity(m).ok());
}

TEST(FaceClose, NeverMergesTwoModelPoints) {
  auto g = test::make_grid(1, 1);
  std::string why;
  EXPECT_FALSE(is_face_close_ok(g.mesh, g.quad(0, 0), 0, nullptr, &why));
  EXPECT_NE(why.find("model points"), std::string::npos) << why;
}

TEST(EdgeSwap, CounterClockwiseRewiresThreeChords) {
  auto g = test::make_grid(3, 3);
  QuadMesh& m = g.mesh;
  Journal j(m);
  // The edge between quads (1,1) and (2,1): u = (2,1), v = (2,2).
  const HalfEdge h = m.find_half_edge(g.quad(1, 1), g.node(2, 1), g.node(2, 2));
  ASSERT_TRUE(is_edge_swap_ok(m, h, Spin::counter_clockwise));
  ASSERT_TRUE(swap_edge(j, h, Spin::counter_clockwise, topological()));
  EXPECT_EQ(m.n_quads(), 9u);
  EXPECT_EQ(m.n_nodes(), 16u);
  EXPECT_EQ(m.tag(g.quad(1, 1)), 5u);
  // The new edge joins r = (3,1) and p = (1,2).
  EXPECT_TRUE(m.find_half_edge(g.node(3, 1), g.node(1, 2)).is_valid() || m.find_half_edge(g.node(1, 2), g.node(3, 1)).is_valid());
  const auto e = all_ends(m, 3, 3);
  EXPECT_TRUE(has(e, "right 1 <-> top 1"));     // X at r-s joins Y1 at v-p
  EXPECT_TRUE(has(e, "bottom 2 <-> left 1"));   // X at p-q joins Y2 at u-r
  EXPECT_TRUE(has(e, "bottom 1 <-> top 2"));    // Y2 at s-v joins Y1 at q-u
}

TEST(EdgeSwap, ClockwiseIsTheMirrorImage) {
  auto g = test::make_grid(3, 3);
  QuadMesh& m = g.mesh;
  Journal j(m);
  const HalfEdge h = m.find_half_edge(g.quad(1, 1), g.node(2, 1), g.node(2, 2));
  ASSERT_TRUE(swap_edge(j, h, Spin::clockwise, topological()));
  const auto e = all_ends(m, 3, 3);
  EXPECT_TRUE(has(e, "left 1 <-> top 2"));      // X at p-q joins Y2 at s-v
  EXPECT_TRUE(has(e, "bottom 1 <-> right 1"));  // X at r-s joins Y1 at q-u
  EXPECT_TRUE(has(e, "bottom 2 <-> top 1"));    // Y1 at v-p joins Y2 at u-r
}

TEST(EdgeSwap, RefusesBoundaryAndLowValence) {
  auto g = test::make_grid(2, 1);
  const HalfEdge boundary = half_edge(g.quad(0, 0), 0);
  EXPECT_FALSE(is_edge_swap_ok(g.mesh, boundary, Spin::clockwise));
  auto g3 = test::make_grid(3, 3);
  Journal j(g3.mesh);
  const HalfEdge h = g3.mesh.find_half_edge(g3.quad(1, 1), g3.node(2, 1), g3.node(2, 2));
  ASSERT_TRUE(swap_edge(j, h, Spin::counter_clockwise, topological()));
  // u = (2,1) now has three quads; the edge (1,1)-(2,1) cannot be swapped again to leave it two.
  std::string why;
  const HalfEdge again = g3.mesh.find_half_edge(g3.node(2, 1), g3.node(3, 1));
  ASSERT_TRUE(again.is_valid());
  EXPECT_FALSE(is_edge_swap_ok(g3.mesh, again, Spin::counter_clockwise, &why));
  EXPECT_FALSE(why.empty());
}

TEST(FaceOpen, MakesTheTwoParallelChordsCross) {
  auto g = test::make_grid(4, 4);
  QuadMesh& m = g.mesh;
  Journal j(m);
  const Node v = g.node(2, 2);
  const HalfEdge up = m.find_half_edge(v, g.node(2, 3)), down = m.find_half_edge(v, g.node(2, 1));
  ASSERT_TRUE(is_face_open_ok(m, up, down));
  const Quad fresh = open_face(j, up, down);
  ASSERT_TRUE(fresh.is_valid());
  EXPECT_EQ(m.n_nodes(), 26u);
  EXPECT_EQ(m.n_quads(), 17u);
  EXPECT_TRUE(check_validity(m).ok()) << check_validity(m).to_text();
  const ChordSet s = extract_chords(m);
  // Rows 1 and 2 now both cross the new quad and swap sides there.
  const auto e = all_ends(m, 4, 4);
  EXPECT_TRUE(has(e, "left 1 <-> right 2"));
  EXPECT_TRUE(has(e, "left 2 <-> right 1"));
  const std::int32_t c0 = s.chord_of[2 * fresh.idx()], c1 = s.chord_of[2 * fresh.idx() + 1];
  EXPECT_EQ(s.chords[static_cast<std::size_t>(c0)].length(), 5u);
  EXPECT_EQ(s.chords[static_cast<std::size_t>(c1)].length(), 5u);
}

TEST(FaceOpen, RefusesTwoEdgesOfOneQuad) {
  auto g = test::make_grid(4, 4);
  const Node v = g.node(2, 2);
  const HalfEdge up = g.mesh.find_half_edge(v, g.node(2, 3)), right = g.mesh.find_half_edge(v, g.node(3, 2));
  std::string why;
  EXPECT_FALSE(is_face_open_ok(g.mesh, up, right, &why));
  EXPECT_NE(why.find("one quad"), std::string::npos);
}

TEST(CornerTemplate, CarriesTheChordRoundTheCornerWithValidQuads) {
  auto g = test::make_grid(4, 4);
  QuadMesh& m = g.mesh;
  Journal j(m);
  // Corner quad C = (1,1), i = its corner (2,2): A = (1,2) above, B = (2,1) to the right.
  const Quad c = g.quad(1, 1);
  int k = -1;
  for (int i = 0; i < 4; ++i)
    if (m.corner(c, i) == g.node(2, 2)) k = i;
  CornerTemplate t;
  ASSERT_TRUE(corner_template_site(m, c, k, t));
  EXPECT_EQ(t.a, g.quad(1, 2));
  EXPECT_EQ(t.b, g.quad(2, 1));
  ASSERT_TRUE(is_corner_template_ok(m, c, k));
  ASSERT_TRUE(insert_corner_template(j, c, k, t));
  EXPECT_EQ(m.n_nodes(), 26u);
  EXPECT_EQ(m.n_quads(), 17u);
  const ValidityReport r = check_validity(m);
  EXPECT_TRUE(r.ok()) << r.to_text();
  // The chord coming down column 1 from the top turns at i and leaves along row 1 to the right,
  // through P1 and P2.
  const ChordSet s = extract_chords(m);
  const std::int32_t id = s.chord_of[2 * t.p1.idx()] == s.chord_of[2 * t.p2.idx()] ? s.chord_of[2 * t.p1.idx()]
                                                                                     : s.chord_of[2 * t.p1.idx() + 1];
  const Chord& turned = s.chords[static_cast<std::size_t>(id)];
  EXPECT_EQ(ends(m, turned, 4, 4), "right 1 <-> top 1");
  const auto on = [&](Quad q) {
    return std::any_of(turned.crossings.begin(), turned.crossings.end(), [&](HalfEdge h) { return quad_of(h) == q; });
  };
  EXPECT_TRUE(on(t.p1));
  EXPECT_TRUE(on(t.p2));
  EXPECT_FALSE(on(t.o1));
  EXPECT_FALSE(on(t.o2));
}

TEST(PullChord, ColumnOfAGridCoarsensItAndKeepsTheBoundary) {
  auto g = test::make_grid(4, 3);
  QuadMesh& m = g.mesh;
  const PolylineGeometry geo(m);
  Journal j(m);
  const Chord col = walk_chord(m, g.quad(1, 0), 0);  // crosses the horizontal edges of column 1
  ASSERT_EQ(col.length(), 3u);
  ASSERT_TRUE(is_chord_pull_ok(m, col, &geo));
  const double area = summarize_quality(m).area;
  ASSERT_TRUE(pull_chord(j, col, &geo));
  EXPECT_EQ(m.n_quads(), 9u);
  EXPECT_EQ(m.n_nodes(), 16u);
  EXPECT_EQ(m.n_lines(), 12u);
  EXPECT_NEAR(summarize_quality(m).area, area, 1e-12);
  // The merged bottom nodes stay on the bottom curve, at the midpoint.
  EXPECT_TRUE(m.position(g.node(1, 0)).isApprox(Vec3(1.5, 0, 0)));
  EXPECT_EQ(m.classification(g.node(1, 0)).dim, GeomDim::curve);
  EXPECT_TRUE(check_validity(m).ok()) << check_validity(m).to_text();
  const ChordSet s = extract_chords(m);
  EXPECT_EQ(s.chords.size(), 6u);
}

TEST(PullChord, RefusesToMergeTwoModelPoints) {
  auto g = test::make_grid(3, 1);
  const Chord row = walk_chord(g.mesh, g.quad(0, 0), 1);
  ASSERT_EQ(row.length(), 3u);
  std::string why;
  EXPECT_FALSE(is_chord_pull_ok(g.mesh, row, nullptr, &why));
  EXPECT_NE(why.find("model points"), std::string::npos) << why;
}

TEST(PullChord, CircularChordOfAnAnnulus) {
  QuadMesh m = test::make_annulus(12, 3);
  const PolylineGeometry geo(m);
  Journal j(m);
  const ChordSet s = extract_chords(m);
  const Chord* middle = nullptr;
  for (const Chord& c : s.chords)
    if (c.circular) {
      const double r = (0.5 * (m.position(m.from(c.crossings[0])) + m.position(m.to(c.crossings[0])))).norm();
      if (r > 1.4 && r < 1.6) middle = &c;  // the middle ring
    }
  ASSERT_NE(middle, nullptr);
  ASSERT_TRUE(pull_chord(j, *middle, &geo));
  EXPECT_EQ(m.n_quads(), 24u);
  EXPECT_EQ(m.n_nodes(), 36u);
  EXPECT_EQ(extract_chords(m).circular(), 2u);
  EXPECT_TRUE(check_validity(m).ok());
}
