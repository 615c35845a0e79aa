// Local smoothing and untangling: quality never drops, only the listed nodes move, model points
// stay, curve nodes slide along their curve, surface nodes stay in their (possibly tilted) plane,
// folded nodes are unfolded, a perfect grid is a fixed point, and the journal undoes it exactly.

#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <random>
#include <set>

#include "quadlasso/core/geometry.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/history/journal.h"
#include "quadlasso/smooth/smooth.h"
#include "unit/mesh_builders.h"

using namespace quadlasso;
using test::Frame;
using test::Grid;
using test::make_grid;
using test::snapshot;

namespace {

bool same_bits(const Vec3& a, const Vec3& b) { return std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0; }

// Moves nodes through a journal of their own, so the test's setup is an ordinary edit.
void place(QuadMesh& m, const std::vector<std::pair<Node, Vec3>>& moves) {
  Journal j(m);
  Transaction tx(j);
  for (const auto& [v, p] : moves) j.move_node(v, p);
  CommitCheck loose;
  loose.require_positive = false;
  ASSERT_TRUE(tx.commit(loose));
}

std::vector<Node> interior(const Grid& g) {
  std::vector<Node> v;
  for (int j = 1; j < g.ny; ++j)
    for (int i = 1; i < g.nx; ++i) v.push_back(g.node(i, j));
  return v;
}

std::vector<Node> all_nodes(const QuadMesh& m) {
  std::vector<Node> v;
  for (std::size_t i = 0; i < m.node_capacity(); ++i) v.push_back(Node(static_cast<std::uint32_t>(i)));
  return v;
}

// Interior nodes displaced by up to `amp` cell widths in each frame direction (in the plane).
void jitter(Grid& g, unsigned seed, double amp, const Frame& frame = {}) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-amp, amp);
  std::vector<std::pair<Node, Vec3>> moves;
  for (Node v : interior(g)) {
    const double dx = d(rng), dy = d(rng);
    moves.push_back({v, g.mesh.position(v) + dx * frame.ex + dy * frame.ey});
  }
  place(g.mesh, moves);
}

struct Stats {
  double min = DBL_MAX;
  std::size_t inverted = 0;
};

// Over the quads around `nodes` (recomputed from the mesh, independently of the report).
Stats stats_around(const QuadMesh& m, const std::vector<Node>& nodes) {
  std::set<std::uint32_t> quads;
  std::vector<Quad> fan;
  for (Node v : nodes) {
    m.quads_around(v, fan);
    for (Quad q : fan) quads.insert(q.idx());
  }
  Stats s;
  for (std::uint32_t q : quads) {
    const double sj = scaled_jacobian(m, Quad(q));
    s.min = std::min(s.min, sj);
    s.inverted += sj <= 0.0;
  }
  return s;
}

Stats stats_all(const QuadMesh& m) {
  Stats s;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const double sj = scaled_jacobian(m, Quad(static_cast<std::uint32_t>(i)));
    s.min = std::min(s.min, sj);
    s.inverted += sj <= 0.0;
  }
  return s;
}

// Curve 1 of a grid (the bottom side, y = 0) with its own parameter u = x; other curves unknown.
class BottomLine : public Geometry {
 public:
  explicit BottomLine(double length) : length_(length) {}
  bool straight(int curve) const override { return curve == 1; }
  CurvePoint project_to_curve(int curve, const Vec3& p) const override {
    CurvePoint cp;
    cp.p = p;
    if (curve != 1) return cp;
    const double x = std::clamp(p.x(), 0.0, length_);
    cp.p = Vec3(x, 0, 0);
    cp.u = x;
    return cp;
  }
  bool exact() const override { return true; }

 private:
  double length_;
};

}  // namespace

// ------------------------------------------------------------------------------ quality

TEST(SmoothQuality, JitteredGridImprovesAndNeverDrops) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    Grid g = make_grid(8, 8);
    jitter(g, seed, 0.35);
    const std::vector<Node> free = interior(g);
    const Stats before = stats_around(g.mesh, free);
    Journal j(g.mesh);
    const SmoothReport r = smooth_nodes(j, free, nullptr);
    const Stats after = stats_around(g.mesh, free);
    EXPECT_EQ(r.nodes, free.size());
    EXPECT_TRUE(r.committed);
    EXPECT_GT(r.moves, 0u);
    EXPECT_EQ(r.min_before, before.min);
    EXPECT_EQ(r.min_after, after.min);
    EXPECT_GE(after.min, before.min) << "seed " << seed;
    EXPECT_GT(after.min, before.min + 0.05) << "seed " << seed;
    EXPECT_EQ(after.inverted, 0u);
    EXPECT_TRUE(check_validity(g.mesh).ok()) << check_validity(g.mesh).to_text();
  }
}

TEST(SmoothQuality, HeavyJitterNeverMakesThingsWorse) {
  std::size_t untangled = 0, tangled = 0;
  for (unsigned seed = 1; seed <= 30; ++seed) {
    Grid g = make_grid(6, 6);
    jitter(g, 100 + seed, 0.9);  // often folds quads
    const std::vector<Node> free = interior(g);
    const Stats before = stats_around(g.mesh, free);
    Journal j(g.mesh);
    const SmoothReport r = smooth_nodes(j, free, nullptr);
    const Stats after = stats_around(g.mesh, free);
    EXPECT_EQ(r.min_before, before.min);
    EXPECT_EQ(r.inverted_before, before.inverted);
    EXPECT_EQ(r.min_after, after.min);
    EXPECT_EQ(r.inverted_after, after.inverted);
    EXPECT_GE(after.min, before.min) << "seed " << seed;
    EXPECT_LE(after.inverted, before.inverted) << "seed " << seed;
    tangled += before.inverted > 0;
    untangled += before.inverted > 0 && after.inverted == 0;
  }
  EXPECT_GT(tangled, 5u);           // the test does exercise tangled meshes
  EXPECT_EQ(untangled, tangled);    // and every one of them gets untangled
}

TEST(SmoothQuality, RefusesAMoveThatLowersTheWorstQuad) {
  // A fan (found by a random search) where the Laplacian raises the mean quality of the four quads
  // but lowers the worst one, and no other target does better: the node must stay.
  Grid g = make_grid(2, 2);
  const Node v = g.node(1, 1);
  place(g.mesh, {{g.node(0, 0), Vec3(-0.14468856056285273, 0.0032878642163454153, 0)},
                 {g.node(1, 0), Vec3(0.98684867679321253, -0.42995686992711535, 0)},
                 {g.node(2, 0), Vec3(1.5555474015783424, -0.2230382999021655, 0)},
                 {g.node(0, 1), Vec3(0.36404358857306235, 0.59387323775345724, 0)},
                 {v, Vec3(0.72472578957226064, 0.68370335392501402, 0)},
                 {g.node(2, 1), Vec3(2.0945707060836103, 1.0082584954157943, 0)},
                 {g.node(0, 2), Vec3(-0.13627092261960794, 1.6828717568752583, 0)},
                 {g.node(1, 2), Vec3(1.2598477942262813, 2.4365943028230719, 0)},
                 {g.node(2, 2), Vec3(2.4152334026219497, 1.738168604132708, 0)}});
  auto fan_stats = [&](double& worst, double& mean) {
    std::vector<Quad> fan;
    g.mesh.quads_around(v, fan);
    worst = DBL_MAX;
    mean = 0;
    for (Quad q : fan) {
      worst = std::min(worst, scaled_jacobian(g.mesh, q));
      mean += scaled_jacobian(g.mesh, q) / static_cast<double>(fan.size());
    }
  };
  const Vec3 p = g.mesh.position(v);
  double worst0, mean0, worst1, mean1;
  fan_stats(worst0, mean0);
  {
    // The premise: the Laplacian position is better on average and worse at the worst quad.
    std::vector<Node> nb;
    g.mesh.neighbours(v, nb);
    Vec3 lap = Vec3::Zero();
    for (Node n : nb) lap += g.mesh.position(n) / static_cast<double>(nb.size());
    place(g.mesh, {{v, lap}});
    fan_stats(worst1, mean1);
    place(g.mesh, {{v, p}});
    ASSERT_GT(mean1, mean0);
    ASSERT_LT(worst1, worst0);
  }
  Journal j(g.mesh);
  const SmoothReport r = smooth_nodes(j, {v}, nullptr);
  EXPECT_EQ(r.moves, 0u);
  EXPECT_TRUE(same_bits(g.mesh.position(v), p));
  EXPECT_EQ(r.min_after, worst0);
}

TEST(SmoothQuality, NeverAddsAnInvertedQuad) {
  // A tangled fan (found by a random search): one quad stays inverted whatever the node does (its
  // inverted corner does not depend on the node), pinning the worst value, and a target would
  // raise that worst value while inverting a second quad. Refused: the valid quads stay valid.
  Grid g = make_grid(2, 2);
  const Node v = g.node(1, 1);
  place(g.mesh, {{g.node(0, 0), Vec3(0.018705812006733602, -0.28425501936740094, 0)},
                 {g.node(1, 0), Vec3(1.5006782477012581, 0.51979942322189898, 0)},
                 {g.node(2, 0), Vec3(1.7311543232541518, 0.18153795382947813, 0)},
                 {g.node(0, 1), Vec3(-0.22428042296014677, 1.6658826034543628, 0)},
                 {v, Vec3(0.99374496186253669, 0.91778333193726525, 0)},
                 {g.node(2, 1), Vec3(1.4089913436555941, 0.7762108822584014, 0)},
                 {g.node(0, 2), Vec3(0.25662017883066512, 2.1190616544778402, 0)},
                 {g.node(1, 2), Vec3(0.7243361620492671, 1.3768976286162964, 0)},
                 {g.node(2, 2), Vec3(1.851386641653153, 1.4067690852718138, 0)}});
  std::vector<Quad> fan;
  g.mesh.quads_around(v, fan);
  std::vector<Quad> valid;
  for (Quad q : fan)
    if (scaled_jacobian(g.mesh, q) > 0) valid.push_back(q);
  ASSERT_EQ(valid.size(), 3u);
  Journal j(g.mesh);
  const SmoothReport r = smooth_nodes(j, {v}, nullptr);
  EXPECT_GE(r.min_after, r.min_before);
  EXPECT_EQ(r.inverted_after, 1u);
  for (Quad q : valid) EXPECT_GT(scaled_jacobian(g.mesh, q), 0.0) << q;
}

TEST(SmoothQuality, ClockwiseStoredGridImproves) {
  Grid g = make_grid(6, 6, {}, /*clockwise=*/true);
  jitter(g, 7, 0.35);
  const std::vector<Node> free = interior(g);
  const Stats before = stats_around(g.mesh, free);
  ASSERT_EQ(before.inverted, 0u);
  Journal j(g.mesh);
  smooth_nodes(j, free, nullptr);
  EXPECT_GT(stats_around(g.mesh, free).min, before.min + 0.05);
}

// ------------------------------------------------------------------------------ locality, constraints

TEST(SmoothLocality, UnlistedNodesAreBitForBitUnchanged) {
  Grid g = make_grid(8, 8);
  jitter(g, 3, 0.35);
  std::vector<Node> free;
  for (int j = 3; j <= 5; ++j)
    for (int i = 3; i <= 5; ++i) free.push_back(g.node(i, j));
  const test::Snapshot before = snapshot(g.mesh);
  Journal j(g.mesh);
  const SmoothReport r = smooth_nodes(j, free, nullptr);
  EXPECT_GT(r.moves, 0u);
  std::size_t moved = 0;
  for (std::size_t i = 0; i < g.mesh.node_capacity(); ++i) {
    const Node v(static_cast<std::uint32_t>(i));
    const bool listed = std::find(free.begin(), free.end(), v) != free.end();
    if (!listed) {
      EXPECT_TRUE(same_bits(g.mesh.position(v), before.pos[i])) << v;
    }
    moved += listed && !same_bits(g.mesh.position(v), before.pos[i]);
  }
  EXPECT_GT(moved, 0u);
  // Everything but the positions of listed nodes, including connectivity, is as before.
  test::Snapshot after = snapshot(g.mesh);
  for (Node v : free) after.pos[v.idx()] = before.pos[v.idx()];
  EXPECT_TRUE(after == before);
}

TEST(SmoothConstraints, ModelPointsNeverMoveEvenIfListed) {
  Grid g = make_grid(4, 4);
  jitter(g, 11, 0.3);
  // Pull a corner's neighbours inward so that a corner would gain by moving, were it allowed to.
  place(g.mesh, {{g.node(1, 0), Vec3(1.4, 0, 0)}, {g.node(0, 1), Vec3(0, 1.4, 0)}});
  const PolylineGeometry geo(g.mesh);
  const test::Snapshot before = snapshot(g.mesh);
  Journal j(g.mesh);
  const SmoothReport r = smooth_nodes(j, all_nodes(g.mesh), &geo);
  EXPECT_GT(r.moves, 0u);
  EXPECT_EQ(r.skipped, 4u);
  EXPECT_EQ(r.nodes, g.mesh.node_capacity() - 4);
  for (Node c : {g.node(0, 0), g.node(4, 0), g.node(4, 4), g.node(0, 4)})
    EXPECT_TRUE(same_bits(g.mesh.position(c), before.pos[c.idx()])) << c;
}

TEST(SmoothConstraints, CurveNodeSlidesAlongItsCurve) {
  Grid g = make_grid(6, 4);
  place(g.mesh, {{g.node(2, 0), Vec3(2.45, 0, 0)}, {g.node(2, 1), Vec3(2.2, 1.1, 0)}});
  const PolylineGeometry geo(g.mesh);
  const Node v = g.node(2, 0);
  const Stats before = stats_around(g.mesh, {v});
  Journal j(g.mesh);
  const SmoothReport r = smooth_nodes(j, {v}, &geo);
  EXPECT_EQ(r.nodes, 1u);
  EXPECT_GT(r.moves, 0u);
  const Vec3 p = g.mesh.position(v);
  EXPECT_EQ(p.y(), 0.0);  // on the bottom side, exactly
  EXPECT_EQ(p.z(), 0.0);
  EXPECT_LT(std::abs(p.x() - 2.0), 0.3);  // back towards the middle of its neighbours
  EXPECT_GE(stats_around(g.mesh, {v}).min, before.min);
  EXPECT_EQ(g.mesh.classification(v).dim, GeomDim::curve);
  EXPECT_EQ(g.mesh.classification(v).entity, 1);
  EXPECT_TRUE(std::isnan(g.mesh.classification(v).u));  // a polyline knows no parameter
}

TEST(SmoothConstraints, CurveNodesStayPutWithoutGeometry) {
  Grid g = make_grid(6, 4);
  place(g.mesh, {{g.node(2, 0), Vec3(2.45, 0, 0)}});
  const test::Snapshot before = snapshot(g.mesh);
  Journal j(g.mesh);
  const SmoothReport r = smooth_nodes(j, {g.node(2, 0), g.node(0, 0)}, nullptr);
  EXPECT_EQ(r.nodes, 0u);
  EXPECT_EQ(r.skipped, 2u);
  EXPECT_EQ(r.moves, 0u);
  EXPECT_TRUE(snapshot(g.mesh) == before);
  EXPECT_EQ(j.mark(), 0u);
}

TEST(SmoothConstraints, CurveOfUnknownEntityStaysPut) {
  // The geometry knows only curve 1: a node on curve 2 must not wander off it.
  Grid g = make_grid(4, 4);
  place(g.mesh, {{g.node(4, 2), Vec3(4, 2.4, 0)}});
  const BottomLine geo(4.0);
  const Vec3 p = g.mesh.position(g.node(4, 2));
  Journal j(g.mesh);
  const SmoothReport r = smooth_nodes(j, {g.node(4, 2)}, &geo);
  EXPECT_EQ(r.skipped, 1u);
  EXPECT_TRUE(same_bits(g.mesh.position(g.node(4, 2)), p));
}

TEST(SmoothConstraints, CurveParameterFollowsExactGeometry) {
  Grid g = make_grid(6, 4);
  place(g.mesh, {{g.node(2, 0), Vec3(2.45, 0, 0)}, {g.node(3, 0), Vec3(3.3, 0, 0)}});
  const BottomLine geo(6.0);
  Journal j(g.mesh);
  const SmoothReport r = smooth_nodes(j, {g.node(2, 0), g.node(3, 0), g.node(2, 1)}, &geo);
  EXPECT_GT(r.moves, 0u);
  for (Node v : {g.node(2, 0), g.node(3, 0)}) {
    const Vec3 p = g.mesh.position(v);
    EXPECT_EQ(p.y(), 0.0);
    EXPECT_EQ(g.mesh.classification(v).u, p.x()) << v;
  }
}

TEST(SmoothConstraints, AnnulusBoundaryNodesStayPutOnTheirCurvedCurves) {
  QuadMesh m = test::make_annulus(16, 3);
  const PolylineGeometry geo(m);
  // Jitter the middle rings; the boundary rings are curves 1 (inner) and 2 (outer).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> d(-0.08, 0.08);
  std::vector<std::pair<Node, Vec3>> moves;
  for (Node v : all_nodes(m))
    if (m.classification(v).dim == GeomDim::surface) moves.push_back({v, m.position(v) + Vec3(d(rng), d(rng), 0)});
  place(m, moves);
  const std::vector<Node> free = all_nodes(m);
  const Stats before = stats_around(m, free);
  const test::Snapshot start = snapshot(m);
  Journal j(m);
  const SmoothReport r = smooth_nodes(j, free, &geo);
  // The boundary circles are not straight: their nodes are skipped, so the boundary (and the
  // area) stays exactly as it was.
  std::size_t on_curves = 0;
  for (Node v : free) on_curves += m.classification(v).dim == GeomDim::curve;
  EXPECT_GT(on_curves, 0u);
  EXPECT_EQ(r.nodes + r.skipped, free.size());
  EXPECT_EQ(r.skipped, on_curves);
  EXPECT_GT(r.moves, 0u);
  EXPECT_GE(stats_around(m, free).min, before.min);
  std::size_t boundary_moved = 0;
  for (Node v : free) {
    const NodeClass& c = m.classification(v);
    if (c.dim != GeomDim::curve) continue;
    const Vec3 p = m.position(v);
    EXPECT_LT((geo.project_to_curve(c.entity, p).p - p).norm(), 1e-12) << v;
    const double radius = c.entity == 1 ? 1.0 : 2.0;
    EXPECT_LE(p.norm(), radius + 1e-12);
    EXPECT_GE(p.norm(), radius * std::cos(3.14159265358979323846 / 16) - 1e-12);
    EXPECT_EQ(p.z(), 0.0);
    boundary_moved += !same_bits(p, start.pos[v.idx()]);
  }
  EXPECT_EQ(boundary_moved, 0u);
}

// ------------------------------------------------------------------------------ untangling

TEST(SmoothUntangle, OneFoldedNode) {
  Grid g = make_grid(4, 4);
  const Node v = g.node(2, 2);
  place(g.mesh, {{v, Vec3(3.4, 2.3, 0)}});  // folded over its right-hand neighbour
  const Stats before = stats_around(g.mesh, {v});
  ASSERT_GT(before.inverted, 0u);
  Journal j(g.mesh);
  const SmoothReport r = smooth_nodes(j, {v}, nullptr);
  EXPECT_EQ(r.inverted_before, before.inverted);
  EXPECT_EQ(r.inverted_after, 0u);
  EXPECT_EQ(stats_all(g.mesh).inverted, 0u);
  EXPECT_GE(r.min_after, r.min_before);
  EXPECT_GT(r.min_after, 0.9);  // back to (nearly) a square grid
}

TEST(SmoothUntangle, TwoAdjacentFoldedNodes) {
  Grid g = make_grid(6, 4);
  const Node a = g.node(2, 2), b = g.node(3, 2);
  place(g.mesh, {{a, Vec3(3.6, 2.2, 0)}, {b, Vec3(1.7, 1.8, 0)}});  // swapped past each other
  const Stats before = stats_around(g.mesh, {a, b});
  ASSERT_GT(before.inverted, 0u);
  Journal j(g.mesh);
  const SmoothReport r = smooth_nodes(j, {a, b}, nullptr);
  EXPECT_EQ(r.inverted_after, 0u);
  EXPECT_EQ(stats_all(g.mesh).inverted, 0u);
  EXPECT_GE(r.min_after, r.min_before);
  EXPECT_LE(r.sweeps, SmoothOptions{}.iterations);
}

TEST(SmoothUntangle, FoldedBlockOfNodes) {
  // Four nodes of a block all pushed through the same corner: several free nodes per quad.
  Grid g = make_grid(6, 6);
  std::vector<Node> free;
  std::vector<std::pair<Node, Vec3>> moves;
  for (int jj = 2; jj <= 3; ++jj)
    for (int ii = 2; ii <= 3; ++ii) {
      free.push_back(g.node(ii, jj));
      moves.push_back({g.node(ii, jj), Vec3(6.0 - ii - 0.3 * jj, 6.0 - jj - 0.2 * ii, 0)});
    }
  place(g.mesh, moves);
  ASSERT_GT(stats_around(g.mesh, free).inverted, 0u);
  Journal j(g.mesh);
  const SmoothReport r = smooth_nodes(j, free, nullptr);
  EXPECT_EQ(r.inverted_after, 0u);
  EXPECT_EQ(stats_all(g.mesh).inverted, 0u);
}

TEST(SmoothUntangle, UntanglingFixesWhatCandidatesCannot) {
  // A distorted fan (found by a random search) where a valid position exists but none of the
  // smoothing targets, full or half way, reaches it from the folded start, sweep after sweep: the
  // untangling step (the Chebyshev centre of the valid region) does.
  Grid g = make_grid(2, 2);
  const Node v = g.node(1, 1);
  place(g.mesh, {{g.node(0, 0), Vec3(0.52462839115076043, -0.41599381918276168, 0)},
                 {g.node(1, 0), Vec3(1.338350155234568, 0.49969184781738141, 0)},
                 {g.node(2, 0), Vec3(1.4431993230375431, 0.13959473144981338, 0)},
                 {g.node(0, 1), Vec3(-0.44427646463386083, 1.1851885260715291, 0)},
                 {v, Vec3(1.481911114811352, 0.10003616938834078, 0)},
                 {g.node(2, 1), Vec3(1.8329777060916488, 0.75323136627822396, 0)},
                 {g.node(0, 2), Vec3(-0.51123720243481174, 1.7295741839990302, 0)},
                 {g.node(1, 2), Vec3(0.59394223571116833, 1.5825645887997912, 0)},
                 {g.node(2, 2), Vec3(1.8453606745921147, 2.5264540375756366, 0)}});
  const Stats before = stats_around(g.mesh, {v});
  ASSERT_GT(before.inverted, 0u);
  {
    Grid h = g;
    Journal jh(h.mesh);
    SmoothOptions no_untangle;
    no_untangle.untangle = false;
    const SmoothReport r = smooth_nodes(jh, {v}, nullptr, no_untangle);
    EXPECT_GT(r.inverted_after, 0u) << "the candidates alone fix this fan: the test no longer tests untangling";
  }
  Journal j(g.mesh);
  const SmoothReport r = smooth_nodes(j, {v}, nullptr);
  EXPECT_EQ(r.inverted_after, 0u);
  EXPECT_GT(r.min_after, 0.4);  // a valid position with worst scaled Jacobian 0.48 exists
}

// ------------------------------------------------------------------------------ plane

TEST(SmoothPlane, TiltedPlaneNodesStayInPlane) {
  Frame f;
  f.origin = Vec3(1, 2, 3);
  f.ex = Vec3(0.8, 0.36, 0.48);
  f.ey = Vec3(0, 0.8, -0.6);
  Grid g = make_grid(8, 6, f);
  jitter(g, 21, 0.35, f);
  const PolylineGeometry geo(g.mesh);
  const std::vector<Node> free = all_nodes(g.mesh);
  const Stats before = stats_around(g.mesh, free);
  Journal j(g.mesh);
  const SmoothReport r = smooth_nodes(j, free, &geo);
  EXPECT_GT(r.moves, 0u);
  EXPECT_GT(stats_around(g.mesh, free).min, before.min + 0.05);
  const Vec3 n = f.ex.cross(f.ey).normalized();
  const double size = 10.0;
  for (Node v : free) EXPECT_LT(std::abs(n.dot(g.mesh.position(v) - f.origin)), 1e-12 * size) << v;
}

// ------------------------------------------------------------------------------ fixed point, history

TEST(SmoothFixedPoint, PerfectGridMovesNothing) {
  Frame tilted;
  tilted.origin = Vec3(-3, 0.5, 2);
  tilted.ex = Vec3(0.8, 0.36, 0.48) * 0.7;
  tilted.ey = Vec3(0, 0.8, -0.6) * 0.7;
  for (const Frame& f : {Frame{}, tilted}) {
    Grid g = make_grid(6, 5, f);
    const PolylineGeometry geo(g.mesh);
    const test::Snapshot before = snapshot(g.mesh);
    Journal j(g.mesh);
    const SmoothReport r = smooth_nodes(j, all_nodes(g.mesh), &geo);
    EXPECT_EQ(r.moves, 0u);
    EXPECT_EQ(r.sweeps, 1);
    EXPECT_EQ(j.mark(), 0u);
    EXPECT_TRUE(snapshot(g.mesh) == before);
  }
}

TEST(SmoothHistory, UndoRestoresBitForBit) {
  Grid g = make_grid(7, 5);
  jitter(g, 9, 0.35);
  place(g.mesh, {{g.node(3, 0), Vec3(3.4, 0, 0)}});
  const BottomLine geo(7.0);
  Journal j(g.mesh);
  const test::Snapshot before = snapshot(g.mesh);
  const std::size_t mark = j.mark();
  const SmoothReport r = smooth_nodes(j, all_nodes(g.mesh), &geo);
  ASSERT_GT(r.moves, 0u);
  ASSERT_FALSE(snapshot(g.mesh) == before);
  // One transaction, at most a move and a reclassification per node, however many sweeps.
  EXPECT_LE(j.mark() - mark, 2 * r.nodes);
  j.undo_to(mark);
  EXPECT_TRUE(snapshot(g.mesh) == before);
}

TEST(SmoothHistory, DeterministicBits) {
  auto run = [](std::vector<Vec3>& out, SmoothReport& r) {
    Grid g = make_grid(9, 7);
    jitter(g, 17, 0.6);
    const PolylineGeometry geo(g.mesh);
    Journal j(g.mesh);
    r = smooth_nodes(j, all_nodes(g.mesh), &geo);
    out.clear();
    for (Node v : all_nodes(g.mesh)) out.push_back(g.mesh.position(v));
  };
  std::vector<Vec3> a, b;
  SmoothReport ra, rb;
  run(a, ra);
  run(b, rb);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(same_bits(a[i], b[i])) << i;
  EXPECT_EQ(ra.moves, rb.moves);
  EXPECT_GT(ra.moves, 0u);
}

TEST(SmoothReportTest, DuplicatesCountOnceAndSweepsStopEarly) {
  Grid g = make_grid(5, 5);
  jitter(g, 4, 0.3);
  std::vector<Node> free = interior(g);
  const std::size_t distinct = free.size();
  free.push_back(free.front());
  free.push_back(g.node(0, 0));
  SmoothOptions opt;
  opt.iterations = 200;
  Journal j(g.mesh);
  const SmoothReport r = smooth_nodes(j, free, nullptr, opt);
  EXPECT_EQ(r.nodes, distinct);
  EXPECT_EQ(r.skipped, 1u);
  EXPECT_LT(r.sweeps, 200);  // converged: a sweep moved nothing
  // Smoothing again from the converged state moves nothing.
  const SmoothReport again = smooth_nodes(j, free, nullptr, opt);
  EXPECT_EQ(again.moves, 0u);
  EXPECT_EQ(again.min_before, r.min_after);
}
