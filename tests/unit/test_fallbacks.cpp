// Where lassos run dry (issue: reach): single chords as candidates of the same selection
// (coarsen/lasso.h region_chords), the projection of a chord's collapse (coarsen/projection.h),
// and two-ring-wide lassos (two concentric layers pulled as one stitch), on grids and an annulus
// built in code.

#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "quadlasso/coarsen/coarsen.h"
#include "quadlasso/coarsen/lasso.h"
#include "quadlasso/coarsen/projection.h"
#include "quadlasso/coarsen/pull.h"
#include "quadlasso/core/geometry.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/core/validity.h"
#include "unit/mesh_builders.h"

using namespace quadlasso;

namespace {

struct Members {
  std::vector<Quad> quads;
  std::vector<std::int32_t> label;
  QuadSet set() const { return QuadSet{&quads, &label, 1}; }
};

// A per-pass count of a run, over all its passes.
std::size_t over_passes(const CoarsenReport& rep, std::size_t PassReport::*count) {
  std::size_t n = 0;
  for (const PassReport& p : rep.passes) n += p.*count;
  return n;
}

template <class Pred>
Members members_of(const QuadMesh& m, Pred in) {
  Members s;
  s.label.assign(m.quad_capacity(), 0);
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (!m.is_deleted(q) && in(q)) {
      s.quads.push_back(q);
      s.label[i] = 1;
    }
  }
  return s;
}

}  // namespace

TEST(RegionChords, ColumnsOfAGridGiveOpenChordsFromWallToWallAndNothingThatLeavesTheSet) {
  test::Grid g = test::make_grid(8, 6);
  const Members s = members_of(g.mesh, [&](Quad q) {
    const int i = static_cast<int>(q.idx()) % 8;
    return i >= 2 && i <= 4;
  });
  const std::vector<Lasso> chords = region_chords(g.mesh, s.set());
  ASSERT_EQ(chords.size(), 3u);  // the three columns; every row runs out of the set
  for (std::size_t k = 0; k < chords.size(); ++k) {
    const Lasso& l = chords[k];
    SCOPED_TRACE(l.origin.text());
    EXPECT_FALSE(l.closed);
    ASSERT_EQ(l.size(), 6u);
    EXPECT_EQ(l.exits.size(), 5u);
    EXPECT_FALSE(g.mesh.twin(l.first_end).is_valid());
    EXPECT_FALSE(g.mesh.twin(l.last_end).is_valid());
    for (std::size_t q = 0; q < l.size(); ++q) EXPECT_FALSE(l.is_corner(g.mesh, q));
    EXPECT_EQ(lasso_defect(g.mesh, l), "");
    std::vector<Quad> column;
    for (int j = 0; j < 6; ++j) column.push_back(g.quad(2 + static_cast<int>(k), j));
    std::vector<Quad> got = l.quads;
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, column);
  }
  // A set away from the boundary holds no whole chord.
  const Members inner = members_of(g.mesh, [&](Quad q) {
    const int i = static_cast<int>(q.idx()) % 8, j = static_cast<int>(q.idx()) / 8;
    return i >= 1 && i <= 6 && j >= 1 && j <= 4;
  });
  EXPECT_TRUE(region_chords(g.mesh, inner.set()).empty());
}

TEST(RegionChords, AnAnnulusGivesItsClosedRingsAndItsRadialChords) {
  const QuadMesh m = test::make_annulus(16, 4);
  const Members all = members_of(m, [](Quad) { return true; });
  const std::vector<Lasso> chords = region_chords(m, all.set());
  std::size_t rings = 0, radial = 0;
  for (const Lasso& l : chords) {
    EXPECT_EQ(lasso_defect(m, l), "") << l.origin.text();
    if (l.closed) {
      ++rings;
      EXPECT_EQ(l.size(), 16u);
      EXPECT_EQ(l.exits.size(), 16u);
    } else {
      ++radial;
      EXPECT_EQ(l.size(), 4u);
    }
  }
  EXPECT_EQ(rings, 4u);
  EXPECT_EQ(radial, 16u);
  // Half of it: the rings run out of the set, the radial chords stay.
  const Members half = members_of(m, [&](Quad q) { return m.centroid(q).x() > 0; });
  const std::vector<Lasso> in_half = region_chords(m, half.set());
  EXPECT_EQ(in_half.size(), 8u);
  for (const Lasso& l : in_half) EXPECT_FALSE(l.closed);
}

TEST(Projection, AChordCollapseMeasuredAsStitchedKeepsTheRectanglesTheRelaxationShears) {
  // A grid whose fifth column of nodes stands 2 to the right: column 3 is twice as wide as the
  // rest. Pulling column 4 merges its sides at their midpoints (on the walls too: the walls are
  // straight), and every quad around stays a rectangle. The relaxation alone pulls the merged
  // interior nodes towards the mean of their uneven neighbours, while the merged nodes on the walls
  // stay on the walls, and projects sheared quads; but the smoothing after a pull never lets the
  // worst quality around a node drop, so the stitch as it stands is what the pull keeps at least.
  test::Grid g = test::make_grid(7, 6);
  for (int j = 0; j <= 6; ++j)
    for (int i = 4; i <= 7; ++i) g.mesh.raw_set_position(g.node(i, j), Vec3(i + 1.0, j, 0));
  const PolylineGeometry geo(g.mesh);
  const Members s = members_of(g.mesh, [&](Quad q) { return static_cast<int>(q.idx()) % 7 == 4; });
  const std::vector<Lasso> chords = region_chords(g.mesh, s.set());
  ASSERT_EQ(chords.size(), 1u);
  ProjectionOptions po;
  po.check_stitch_below = 0.99;
  const Projection p = project_pull(g.mesh, chords[0].quads, chords[0].joins(g.mesh), &geo, po);
  ASSERT_TRUE(p.legal) << p.refusal;
  EXPECT_EQ(p.removed, 6u);
  EXPECT_LT(p.min_quality, 0.99);  // the relaxed estimate
  EXPECT_NEAR(p.min_quality_as_stitched, 1.0, 1e-9);
  // Not asked for: not measured.
  const Projection q = project_pull(g.mesh, chords[0].quads, chords[0].joins(g.mesh), &geo);
  EXPECT_EQ(q.min_quality, p.min_quality);
  EXPECT_EQ(q.min_quality_as_stitched, -1.0);
}

TEST(Coarsen, SingleChordsCoarsenWhereNoLassoKeepsTheFloor) {
  // A band across a 30 x 12 grid, wall to wall, narrowing upwards in steps: every lasso in it
  // turns (its border steps, its small rings have four corners) and a plain corner leaves a quad at
  // 0.707, below the 0.9 asked; the columns in its middle are whole chords, whose collapse keeps
  // every quad a rectangle. With 0.3 asked the lassos suffice and no chord is offered.
  auto band = [](const test::Grid& g) {
    Region r;
    r.in.assign(g.mesh.quad_capacity(), 0);
    for (int j = 0; j < 12; ++j)
      for (int i = 0; i < 30; ++i)
        if (i >= 8 + j / 2 && i <= 21 - j / 2) r.in[g.quad(i, j).idx()] = 1;
    return r;
  };
  {
    test::Grid g = test::make_grid(30, 12);
    CoarsenOptions opt;
    opt.min_quality = 0.9;
    const CoarsenReport rep = coarsen(g.mesh, band(g), opt);
    const std::size_t chords = over_passes(rep, &PassReport::chords), pulled = over_passes(rep, &PassReport::chords_pulled);
    EXPECT_GT(chords, 0u);
    EXPECT_GE(pulled, 3u);  // the columns removed were chords
    EXPECT_GE(rep.removed, 36u);  // three of the middle columns at least
    EXPECT_EQ(rep.removed % 12, 0u) << "only whole columns can go";
    EXPECT_TRUE(check_validity(g.mesh).ok());
    EXPECT_GE(summarize_quality(g.mesh).min_scaled_jacobian, 0.9);
  }
  {
    test::Grid g = test::make_grid(30, 12);
    CoarsenOptions opt;
    const CoarsenReport rep = coarsen(g.mesh, band(g), opt);
    EXPECT_TRUE(rep.reached);
    for (const PassReport& p : rep.passes) {
      EXPECT_EQ(p.chords, 0u) << "pass " << p.pass;
      EXPECT_EQ(p.chords_pulled, 0u) << "pass " << p.pass;
    }
  }
}

TEST(Coarsen, WherePlainLassosFallShortTheAdaptiveChordStraightensTheBoundingLassoInTheSamePass) {
  // The structured channel's grid (cells 0.1 x 0.05) with an interior box of 40 x 16 cells: every
  // lasso in it has four corners, and a plain corner leaves a quad at 0.707 or worse, projected
  // below the 0.7 asked, so the part runs dry and its bounding lasso is offered straightened into
  // one chord (the adaptive chord method) beside the uncertain lassos. The first pulls chosen are
  // refused; the straightened lasso is taken in the repair round and keeps the floor.
  test::Frame f;
  f.ex = Vec3(0.1, 0, 0);
  f.ey = Vec3(0, 0.05, 0);
  test::Grid g = test::make_grid(60, 20, f);
  Region r;
  r.in.assign(g.mesh.quad_capacity(), 0);
  for (int j = 2; j < 18; ++j)
    for (int i = 10; i < 50; ++i) r.in[g.quad(i, j).idx()] = 1;
  CoarsenOptions opt;
  opt.min_quality = 0.7;
  const CoarsenReport rep = coarsen(g.mesh, r, opt);
  const std::size_t straightened = over_passes(rep, &PassReport::straightened_pulled);
  // The bounding lasso straightened removes 107 of the 320 asked; what the later passes try is
  // refused on this grid (on the channel meshed by Gmsh, whose quads come in another order, the
  // run reaches its goal: LassoMethod.StructuredGridInAnInteriorBoxAtAHighFloor... in the
  // integration tests).
  EXPECT_GE(straightened, 1u);
  EXPECT_GE(rep.removed, 100u);
  EXPECT_TRUE(check_validity(g.mesh).ok());
  EXPECT_GE(summarize_quality(g.mesh).min_scaled_jacobian, 0.7);
}

// How each lasso was found, spelt out: the texts the lassos of a pass carried before they were
// kept as a kind and a number.
TEST(LassoOrigin, SpellsOutHowEachLassoWasFound) {
  test::Grid g = test::make_grid(10, 10);
  const Members all = members_of(g.mesh, [](Quad) { return true; });
  bool border = false, inner = false, ring = false;
  for (const Lasso& l : candidate_lassos(g.mesh, all.set())) {
    const std::string t = l.origin.text();
    switch (l.origin.kind) {
      case LassoOrigin::Kind::concentric:
        EXPECT_EQ(t, "concentric " + std::to_string(l.origin.at));
        EXPECT_EQ(l.origin.is_border(), l.origin.at == 0);
        border = border || l.origin.at == 0;
        inner = inner || l.origin.at > 0;
        break;
      case LassoOrigin::Kind::ring_at_quad: {
        EXPECT_EQ(t, "ring at quad " + std::to_string(l.origin.at));
        // the quad it surrounds is not on it, and its tag is a quad's of the mesh
        bool tagged = false;
        for (std::size_t i = 0; i < g.mesh.quad_capacity(); ++i) tagged = tagged || g.mesh.tag(Quad(static_cast<std::uint32_t>(i))) == l.origin.at;
        EXPECT_TRUE(tagged) << t;
        for (Quad q : l.quads) EXPECT_NE(g.mesh.tag(q), l.origin.at) << t;
        ring = true;
        break;
      }
      case LassoOrigin::Kind::ring_at_node:
        EXPECT_EQ(t, "ring at node " + std::to_string(l.origin.at));
        break;
      default:
        ADD_FAILURE() << "a lasso of unexpected origin: " << t;
    }
  }
  EXPECT_TRUE(border);
  EXPECT_TRUE(inner);
  EXPECT_TRUE(ring);
  for (const Lasso& c : region_chords(g.mesh, all.set())) {
    EXPECT_EQ(c.origin.kind, LassoOrigin::Kind::chord_at_quad);
    EXPECT_EQ(c.origin.text(), "chord at quad " + std::to_string(c.origin.at));
  }
  EXPECT_EQ(LassoOrigin{}.text(), "");
  EXPECT_FALSE(LassoOrigin{}.is_border());
}

namespace {

// The valences of a mesh's live nodes, counted.
std::map<int, int> valences(const QuadMesh& m) {
  std::map<int, int> h;
  for (std::size_t i = 0; i < m.node_capacity(); ++i)
    if (!m.is_deleted(Node(static_cast<std::uint32_t>(i)))) ++h[m.valence(Node(static_cast<std::uint32_t>(i)))];
  return h;
}

// The concentric lassos of depth 0 and 1 of the 8 x 8 box of quads (2..9)^2 in a 12 x 12 grid.
std::pair<Lasso, Lasso> box_layers(const test::Grid& g) {
  const Members s = members_of(g.mesh, [&](Quad q) {
    const int i = static_cast<int>(q.idx()) % 12, j = static_cast<int>(q.idx()) / 12;
    return i >= 2 && i <= 9 && j >= 2 && j <= 9;
  });
  CandidateOptions co;
  co.small_rings = false;
  Lasso outer, inner;
  for (Lasso& l : candidate_lassos(g.mesh, s.set(), co)) {
    if (l.origin.kind != LassoOrigin::Kind::concentric) continue;
    if (l.origin.at == 0) outer = std::move(l);
    else if (l.origin.at == 1) inner = std::move(l);
  }
  return {std::move(outer), std::move(inner)};
}

}  // namespace

TEST(TwoRingWideLasso, PulledAsOneStitchItIsItsOuterRingPulledAndThenItsInner) {
  // The box's border ring (28 quads) and the ring inside it (20 quads): pulled as one stitch they
  // remove 48 quads and leave the box's inner 4 x 4 block, with each corner a block of two by two
  // quads gone; the outer ring pulled and then the inner (traced again on the mesh the first pull
  // left) gives the same quads and the same valences. No smoothing, so that nothing but the stitch
  // is compared.
  PullOptions po;
  po.smooth_iterations = 0;
  test::Grid together = test::make_grid(12, 12);
  const auto [outer, inner] = box_layers(together);
  ASSERT_EQ(outer.size(), 28u);
  ASSERT_EQ(inner.size(), 20u);
  Journal jt(together.mesh);
  LassoPlan a, b;
  a.lasso = to_rungs(together.mesh, outer);
  b.lasso = to_rungs(together.mesh, inner);
  const PullOutcome both = pull_lassos(jt, {&a, &b}, nullptr, po);
  ASSERT_TRUE(both.ok) << both.why;
  EXPECT_EQ(both.removed, 48u);
  EXPECT_EQ(together.mesh.n_quads(), 144u - 48u);
  EXPECT_TRUE(check_validity(together.mesh).ok());

  test::Grid apart = test::make_grid(12, 12);
  const auto [outer2, inner2] = box_layers(apart);
  Journal ja(apart.mesh);
  LassoPlan first;
  first.lasso = to_rungs(apart.mesh, outer2);
  const PullOutcome one = pull_lassos(ja, {&first}, nullptr, po);
  ASSERT_TRUE(one.ok) << one.why;
  EXPECT_EQ(one.removed, 28u);
  LassoPlan second;
  second.lasso = to_rungs(apart.mesh, inner2);  // the same quads, on the mesh the first pull left
  const PullOutcome two = pull_lassos(ja, {&second}, nullptr, po);
  ASSERT_TRUE(two.ok) << two.why;
  EXPECT_EQ(one.removed + two.removed, both.removed);
  EXPECT_EQ(valences(apart.mesh), valences(together.mesh));
  std::vector<std::uint32_t> qa, qt;
  for (std::size_t i = 0; i < 144; ++i) {
    if (!apart.mesh.is_deleted(Quad(static_cast<std::uint32_t>(i)))) qa.push_back(static_cast<std::uint32_t>(i));
    if (!together.mesh.is_deleted(Quad(static_cast<std::uint32_t>(i)))) qt.push_back(static_cast<std::uint32_t>(i));
  }
  EXPECT_EQ(qa, qt);
}

TEST(Coarsen, ATwoRingWideLassoCoarsensWhereNeitherOfItsRingsKeepsTheFloorAlone) {
  // A 12 x 12 box of a 20 x 20 grid at --min-quality 0.84: a single ring's corner leaves quads at
  // 0.80-0.82 once smoothed (projected), so every concentric lasso and every small ring alone falls
  // short, and the uncertain pulls tried are refused; the box's third and fourth layers (20 and 12
  // quads) as one two-ring-wide lasso keep 0.85 at their corners, are offered as certain, and
  // pulled, and the run reaches its goal. With --min-quality 0.3 every ring keeps its floor alone
  // and no band is offered.
  auto box = [](const test::Grid& g) {
    Region r;
    r.in.assign(g.mesh.quad_capacity(), 0);
    for (int j = 4; j < 16; ++j)
      for (int i = 4; i < 16; ++i) r.in[g.quad(i, j).idx()] = 1;
    return r;
  };
  {
    test::Grid g = test::make_grid(20, 20);
    CoarsenOptions opt;
    opt.min_quality = 0.84;
    const CoarsenReport rep = coarsen(g.mesh, box(g), opt);
    const std::size_t bands = over_passes(rep, &PassReport::bands), pulled = over_passes(rep, &PassReport::bands_pulled);
    EXPECT_GT(bands, 0u);
    EXPECT_GE(pulled, 1u);
    // 68 of 72 +- 7; without the bands the run stops at 31, "no feasible lasso is left".
    EXPECT_TRUE(rep.reached) << rep.removed << " removed";
    EXPECT_TRUE(check_validity(g.mesh).ok());
    EXPECT_GE(summarize_quality(g.mesh).min_scaled_jacobian, 0.84);
  }
  {
    test::Grid g = test::make_grid(20, 20);
    CoarsenOptions opt;
    const CoarsenReport rep = coarsen(g.mesh, box(g), opt);
    EXPECT_TRUE(rep.reached);
    for (const PassReport& p : rep.passes) EXPECT_EQ(p.bands, 0u) << "pass " << p.pass;
  }
}
