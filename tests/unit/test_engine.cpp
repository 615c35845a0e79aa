// The pass engine's building blocks: stamped sets and maps (core/scratch.h), parallel_for
// (core/parallel.h), copies of part of a mesh (QuadMesh::extract), and pulls worked on in such a
// copy and written back (coarsen/patch.h), against the same pull made on the whole mesh.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <map>
#include <random>
#include <set>
#include <stdexcept>

#include "quadlasso/coarsen/corner_ops.h"
#include "quadlasso/coarsen/lasso.h"
#include "quadlasso/coarsen/patch.h"
#include "quadlasso/coarsen/pull.h"
#include "quadlasso/core/parallel.h"
#include "quadlasso/core/scratch.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/history/journal.h"
#include "unit/mesh_builders.h"

using namespace quadlasso;

namespace {

TEST(StampSet, InsertsFindsErasesAndForgetsEverythingOnClear) {
  StampSet s;
  EXPECT_FALSE(s.contains(5));
  EXPECT_TRUE(s.insert(5));
  EXPECT_FALSE(s.insert(5));
  EXPECT_TRUE(s.insert(1000));  // grows
  EXPECT_TRUE(s.contains(5));
  EXPECT_TRUE(s.contains(1000));
  EXPECT_FALSE(s.contains(6));
  s.erase(5);
  EXPECT_FALSE(s.contains(5));
  EXPECT_TRUE(s.insert(5));
  s.clear();
  EXPECT_FALSE(s.contains(5));
  EXPECT_FALSE(s.contains(1000));
  EXPECT_TRUE(s.insert(1000));
}

namespace {

// One random edit of both: an index below `range` erased one time in `erase_one_in`, else added;
// the set's answer to the addition must be the std::set's.
void random_step(StampSet& s, std::set<std::uint32_t>& ref, std::mt19937& rng, std::uint32_t range, unsigned erase_one_in) {
  const std::uint32_t i = rng() % range;
  if (rng() % erase_one_in == 0) {
    ref.erase(i);
    s.erase(i);
  } else {
    EXPECT_EQ(s.insert(i), ref.insert(i).second) << i;
  }
}

}  // namespace

TEST(StampSet, AgreesWithAStdSetOverManyRandomRounds) {
  StampSet s;
  std::mt19937 rng(3);
  for (int round = 0; round < 200; ++round) {
    std::set<std::uint32_t> ref;
    s.clear();
    for (int k = 0; k < 300; ++k) random_step(s, ref, rng, 2000, 4);
    for (std::uint32_t i = 0; i < 2000; ++i) ASSERT_EQ(s.contains(i), ref.count(i) == 1) << i;
  }
}

// Erased and added again many times without a clear, an index is listed once per addition until
// the list is remade from the membership bits: the set must keep agreeing with a std::set through
// those remakes, and a clear after them must forget every member.
TEST(StampSet, AgreesWithAStdSetThroughManyErasesWithoutAClear) {
  StampSet s;
  std::set<std::uint32_t> ref;
  std::mt19937 rng(11);
  for (int k = 0; k < 20000; ++k) {
    random_step(s, ref, rng, 100, 2);
    if (k % 997 == 0) {
      for (std::uint32_t j = 0; j < 100; ++j) ASSERT_EQ(s.contains(j), ref.count(j) == 1) << k << " " << j;
    }
  }
  s.clear();
  for (std::uint32_t j = 0; j < 200; ++j) EXPECT_FALSE(s.contains(j)) << j;
  EXPECT_TRUE(s.insert(42));
  EXPECT_TRUE(s.contains(42));
}

TEST(StampMap, GetMakesTheInitialValueOnceAndClearForgetsIt) {
  StampMap<int> m;
  bool fresh = false;
  EXPECT_EQ(m.find(3), nullptr);
  m.get(3, 7, &fresh) += 1;
  EXPECT_TRUE(fresh);
  EXPECT_EQ(m.get(3, 100, &fresh), 8);
  EXPECT_FALSE(fresh);
  m.set(40, -2);
  ASSERT_NE(m.find(40), nullptr);
  EXPECT_EQ(*m.find(40), -2);
  m.clear();
  EXPECT_EQ(m.find(3), nullptr);
  EXPECT_EQ(m.find(40), nullptr);
  EXPECT_EQ(m.get(3, 9, &fresh), 9);
  EXPECT_TRUE(fresh);
}

TEST(EdgeTable, AgreesWithAStdMapForBatchesOfEverySize) {
  EdgeTable t;
  std::mt19937_64 rng(11);
  for (std::size_t n : {1u, 5u, 40u, 1000u, 3u, 200u, 7u}) {
    t.reset(n);
    std::map<std::uint64_t, std::uint32_t> ref;
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint64_t key = (rng() % 64) << 32 | (rng() % 64);  // collisions on purpose
      const std::uint32_t v = static_cast<std::uint32_t>(k);
      EXPECT_EQ(t.insert(key, v), ref.emplace(key, v).second);
    }
    for (std::uint64_t a = 0; a < 64; ++a)
      for (std::uint64_t b = 0; b < 64; ++b) {
        const std::uint64_t key = a << 32 | b;
        const std::uint32_t* got = t.find(key);
        auto it = ref.find(key);
        ASSERT_EQ(got != nullptr, it != ref.end());
        if (got) {
          EXPECT_EQ(*got, it->second);
        }
      }
  }
}

TEST(ParallelFor, CallsEveryIndexOnceForAnyNumberOfThreads) {
  for (int threads : {1, 2, 3, 8}) {
    for (std::size_t n : {0u, 1u, 2u, 17u, 1000u}) {
      std::vector<std::atomic<int>> calls(n);
      parallel_for(n, threads, [&](std::size_t i) { calls[i].fetch_add(1); });
      for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(calls[i].load(), 1) << "threads " << threads << " n " << n << " i " << i;
    }
  }
}

TEST(ParallelFor, RethrowsTheExceptionOfTheLowestIndexThatThrew) {
  std::atomic<int> done{0};
  try {
    parallel_for(100, 2, [&](std::size_t i) {
      if (i == 70 || i == 30) throw std::runtime_error("at " + std::to_string(i));
      done.fetch_add(1);
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "at 30");
  }
  EXPECT_LE(done.load(), 98);  // the indices not started when it threw are skipped
}

std::vector<Quad> block(const test::Grid& g, int i0, int j0, int i1, int j1) {
  std::vector<Quad> q;
  for (int j = j0; j < j1; ++j)
    for (int i = i0; i < i1; ++i) q.push_back(Quad(static_cast<std::uint32_t>(j * g.nx + i)));
  std::sort(q.begin(), q.end());
  return q;
}

TEST(SubMesh, IsACopyOfThePartWithItsRimFrozenAndItsFixedNodesFixed) {
  test::Grid g = test::make_grid(6, 6);
  g.mesh.set_fixed(g.node(3, 3));
  g.mesh.set_fixed(g.node(0, 0));  // outside the copy
  SubMesh sub;
  g.mesh.extract(block(g, 2, 2, 4, 4), {}, sub);
  const QuadMesh& c = sub.mesh;
  ASSERT_EQ(sub.quad.size(), 4u);
  ASSERT_EQ(sub.node.size(), 9u);
  EXPECT_TRUE(std::is_sorted(sub.node.begin(), sub.node.end()));
  for (std::uint32_t i = 0; i < sub.node.size(); ++i) {
    const Node v(i), s = sub.node[i];
    EXPECT_EQ(c.position(v), g.mesh.position(s));
    EXPECT_EQ(c.tag(v), g.mesh.tag(s));
    EXPECT_EQ(c.is_fixed(v), s == g.node(3, 3));
    EXPECT_EQ(sub.frozen[i] != 0, s != g.node(3, 3)) << "only the centre has all its quads in the copy";
  }
  for (std::uint32_t i = 0; i < sub.quad.size(); ++i)
    for (int k = 0; k < 4; ++k) EXPECT_EQ(sub.node[c.corner(Quad(i), k).idx()], g.mesh.corner(sub.quad[i], k));
  // Inside edges are linked, edges to quads outside are boundary edges of the copy.
  std::size_t linked = 0, open = 0;
  for (std::uint32_t i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) (c.twin(HalfEdge(i * 4 + static_cast<std::uint32_t>(k))).is_valid() ? linked : open) += 1;
  EXPECT_EQ(linked, 8u);
  EXPECT_EQ(open, 8u);
  EXPECT_TRUE(check_validity(c).ok());
}

// Each live quad as its corner positions, starting at the smallest: compares two meshes whatever
// their numbering.
std::multiset<std::array<double, 8>> shape(const QuadMesh& m) {
  std::multiset<std::array<double, 8>> out;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (m.is_deleted(q)) continue;
    int first = 0;
    for (int k = 1; k < 4; ++k) {
      const Vec3 a = m.position(m.corner(q, k)), b = m.position(m.corner(q, first));
      if (std::make_pair(a.x(), a.y()) < std::make_pair(b.x(), b.y())) first = k;
    }
    std::array<double, 8> s{};
    for (int k = 0; k < 4; ++k) {
      const Vec3 p = m.position(m.corner(q, (first + k) % 4));
      s[static_cast<std::size_t>(2 * k)] = p.x();
      s[static_cast<std::size_t>(2 * k + 1)] = p.y();
    }
    out.insert(s);
  }
  return out;
}

// The outer ring of a 20 x 20 grid's middle 6 x 6 block (a concentric lasso of 20 quads).
Lasso block_ring(const test::Grid& g) {
  std::vector<std::uint8_t> region(g.mesh.quad_capacity(), 0);
  for (Quad q : block(g, 7, 7, 13, 13)) region[q.idx()] = 1;
  CandidateOptions co;
  co.small_rings = false;
  Lasso lasso;
  for (Lasso& l : candidate_lassos(g.mesh, region, co))
    if (l.closed && l.size() == 20) lasso = l;
  return lasso;
}

// A concentric lasso of a 20 x 20 grid's middle block, with the grid jittered so that smoothing
// has work to do.
struct PatchCase {
  test::Grid g = test::make_grid(20, 20);
  Lasso lasso;
  PatchCase() {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> d(-0.15, 0.15);
    for (int j = 1; j < 20; ++j)
      for (int i = 1; i < 20; ++i) {
        const Node v = g.node(i, j);
        g.mesh.raw_set_position(v, g.mesh.position(v) + Vec3(d(rng), d(rng), 0));
      }
    lasso = block_ring(g);
  }
};

TEST(Patch, APullWorkedOnInACopyAndWrittenBackIsThePullMadeOnTheWholeMesh) {
  PatchCase direct, patched;
  ASSERT_EQ(direct.lasso.size(), 20u);
  PullOptions po;
  po.smooth_rings = 2;

  Journal jd(direct.g.mesh);
  LassoPlan plan;
  plan.lasso = to_rungs(direct.g.mesh, direct.lasso);
  const PullOutcome out = pull_lassos(jd, {&plan}, nullptr, po);
  ASSERT_TRUE(out.ok) << out.why;

  Journal jp(patched.g.mesh);
  jp.build_line_index();
  const QuadMesh before = patched.g.mesh;
  PatchOptions opt;
  opt.pull = po;
  PatchPull pull;
  pull.lassos = {&patched.lasso};
  pull.plan_ops = {0};
  pull.floor = 0;
  const std::vector<Quad> quads = patch_quads(patched.g.mesh, patched.lasso.quads, opt.radius);
  EXPECT_LT(quads.size(), patched.g.mesh.n_quads());
  const PatchResult res = work_patch(jp, quads, {pull}, opt);
  EXPECT_EQ(shape(patched.g.mesh), shape(before)) << "working on a patch reads the mesh only";
  ASSERT_EQ(res.deltas.size(), 1u);
  EXPECT_EQ(res.deltas[0].removed, out.removed);
  PatchMap map;
  ASSERT_TRUE(apply_patch_delta(jp, res, res.deltas[0], map));

  EXPECT_EQ(patched.g.mesh.n_quads(), direct.g.mesh.n_quads());
  EXPECT_EQ(shape(patched.g.mesh), shape(direct.g.mesh));
  EXPECT_TRUE(check_validity(patched.g.mesh).ok());
  // Written through the journal: undone, the mesh is the original again.
  jp.undo_to(0);
  EXPECT_EQ(shape(patched.g.mesh), shape(before));
}

TEST(Patch, APullMadeInPlaceIsThePullMadeInACopyAndWrittenBack) {
  // work_in_place (a big cluster, worked on alone) against work_patch and apply_patch_delta: the
  // same quads where they are, the same delta figures, the accept callback asked once at the
  // journal's mark before the pull, and an edit through the journal that undoes exactly.
  PatchCase copied, in_place;
  PatchOptions opt;
  opt.pull.smooth_rings = 2;
  PatchPull pull;
  pull.plan_ops = {0};
  pull.floor = 0;

  Journal jc(copied.g.mesh);
  jc.build_line_index();
  pull.lassos = {&copied.lasso};
  const PatchResult res = work_patch(jc, patch_quads(copied.g.mesh, copied.lasso.quads, opt.radius), {pull}, opt);
  ASSERT_EQ(res.deltas.size(), 1u);
  PatchMap map;
  ASSERT_TRUE(apply_patch_delta(jc, res, res.deltas[0], map));

  Journal ji(in_place.g.mesh);
  ji.build_line_index();
  const QuadMesh before = in_place.g.mesh;
  pull.lassos = {&in_place.lasso};
  std::vector<std::pair<std::size_t, std::size_t>> asked;  // (removed, mark)
  const InPlaceResult ir = work_in_place(ji, patch_quads(in_place.g.mesh, in_place.lasso.quads, opt.radius), {pull}, opt,
                                         [&](const PatchDelta& d, std::size_t mark) {
                                           asked.emplace_back(d.removed, mark);
                                           EXPECT_EQ(d.lassos, 1u);
                                           EXPECT_GE(d.min_quality, d.floor - kFloorSlack);
                                           return true;
                                         });
  ASSERT_EQ(asked.size(), 1u);
  EXPECT_EQ(asked[0].first, res.deltas[0].removed);
  EXPECT_EQ(asked[0].second, 0u);
  EXPECT_EQ(ir.refused_lassos, 0u);
  EXPECT_EQ(ir.held_back, 0u);
  EXPECT_EQ(ir.accepted, std::vector<std::uint8_t>{1});
  EXPECT_EQ(in_place.g.mesh.n_quads(), copied.g.mesh.n_quads());
  EXPECT_EQ(shape(in_place.g.mesh), shape(copied.g.mesh));
  EXPECT_TRUE(check_validity(in_place.g.mesh).ok());
  ji.undo_to(0);
  EXPECT_EQ(shape(in_place.g.mesh), shape(before));
}

TEST(Patch, InPlaceARefusedOrHeldBackPullLeavesTheMeshAsItWas) {
  // Below its floor the pull is refused and undone; kept but not accepted (its part would go past
  // goal + tolerance) it is undone too, and it and every pull after it are held back. Nodes the
  // run may not move are fixed only while the patch is worked on.
  PatchOptions opt;
  opt.pull.smooth_rings = 2;
  {
    test::Grid g = test::make_grid(20, 20);
    const Lasso lasso = block_ring(g);
    ASSERT_EQ(lasso.size(), 20u);
    Journal j(g.mesh);
    j.build_line_index();
    const QuadMesh before = g.mesh;
    PatchPull pull;
    pull.lassos = {&lasso};
    pull.plan_ops = {0};
    pull.floor = 1.01;  // the grid's squares: its corners leave less than 1
    bool asked = false;
    const InPlaceResult r = work_in_place(j, patch_quads(g.mesh, lasso.quads, opt.radius), {pull}, opt,
                                          [&](const PatchDelta&, std::size_t) { return asked = true; });
    EXPECT_FALSE(asked);
    EXPECT_EQ(r.refused_lassos, 1u);
    EXPECT_EQ(r.accepted, std::vector<std::uint8_t>{0});
    EXPECT_EQ(shape(g.mesh), shape(before));
    EXPECT_EQ(j.mark(), 0u);
  }
  PatchCase c;
  Journal j(c.g.mesh);
  j.build_line_index();
  const QuadMesh before = c.g.mesh;
  // The nodes of the grid's left half may not move: fixed while the patch is worked on, not after.
  std::vector<std::uint8_t> movable(c.g.mesh.node_capacity(), 1);
  for (std::size_t i = 0; i < movable.size(); ++i)
    movable[i] = c.g.mesh.position(Node(static_cast<std::uint32_t>(i))).x() > 6.5 ? 1 : 0;
  opt.movable = &movable;
  PatchPull pull;
  pull.lassos = {&c.lasso};
  pull.plan_ops = {0};
  pull.floor = 0;
  std::size_t fixed_seen = 0;
  const InPlaceResult r = work_in_place(j, patch_quads(c.g.mesh, c.lasso.quads, opt.radius), {pull, pull}, opt,
                                        [&](const PatchDelta& d, std::size_t) {
                                          for (std::size_t i = 0; i < movable.size(); ++i)
                                            fixed_seen += c.g.mesh.is_fixed(Node(static_cast<std::uint32_t>(i))) ? 1 : 0;
                                          EXPECT_GT(d.removed, 0u);
                                          return false;
                                        });
  EXPECT_GT(fixed_seen, 0u);
  EXPECT_EQ(r.held_back, 2u);
  EXPECT_EQ(r.refused_lassos, 0u);
  EXPECT_EQ(r.accepted, (std::vector<std::uint8_t>{0, 0}));
  EXPECT_EQ(shape(c.g.mesh), shape(before));
  EXPECT_EQ(j.mark(), 0u);
  for (std::size_t i = 0; i < c.g.mesh.node_capacity(); ++i) EXPECT_FALSE(c.g.mesh.is_fixed(Node(static_cast<std::uint32_t>(i)))) << i;
}

// One lasso pulled alone in a patch of the quads around it, against `floor`, smoothing two rings.
PatchResult pull_alone(const Journal& j, const Lasso& lasso, double floor) {
  PatchOptions opt;
  opt.pull.smooth_rings = 2;
  PatchPull pull;
  pull.lassos = {&lasso};
  pull.plan_ops = {0};
  pull.floor = floor;
  return work_patch(j, patch_quads(j.mesh(), lasso.quads, opt.radius), {pull}, opt);
}

TEST(Patch, APullLeavingLessThanItsFloorIsRefusedAndNothingIsWritten) {
  // On a grid of squares the ring's corners leave less than 1, the worst its footprint had: with
  // --min-quality above 1, the relative floor is 1, and the pull is refused.
  test::Grid g = test::make_grid(20, 20);
  const Lasso lasso = block_ring(g);
  ASSERT_EQ(lasso.size(), 20u);
  Journal j(g.mesh);
  j.build_line_index();
  const PatchResult res = pull_alone(j, lasso, 1.01);
  EXPECT_TRUE(res.deltas.empty());
  EXPECT_EQ(res.refused_lassos, 1u);
  EXPECT_EQ(res.accepted[0], 0);
}

TEST(Patch, APullKeepsTheLowerOfTheQualityAskedAndItsFootprintsWorst) {
  // The jittered grid's footprint is worse than 1: asked for more than 1, the pull keeps the
  // footprint's worst instead, and its delta says which floor it kept.
  PatchCase c;
  Journal j(c.g.mesh);
  j.build_line_index();
  const PatchResult res = pull_alone(j, c.lasso, 1.01);
  ASSERT_EQ(res.deltas.size(), 1u);
  EXPECT_LT(res.deltas[0].floor, 1.0);
  EXPECT_GE(res.deltas[0].min_quality, res.deltas[0].floor - kFloorSlack);
  EXPECT_LE(footprint_floor(c.g.mesh, c.lasso.quads, 1.01), 1.0);
}

// Rotates the corners of quad q by two slots through the journal: the same quad, its half-edges
// renumbered (as a doublet removal at the end of a chain renumbers the quad it keeps).
void renumber_corners(Journal& j, Quad q) {
  const auto c = j.mesh().corners(q);
  Transaction tx(j);
  j.set_corners(q, {c[2], c[3], c[0], c[1]});
  ASSERT_TRUE(tx.commit());
}

TEST(Patch, ALassoWhoseQuadsChangedSinceItWasFoundIsRefusedAndNothingIsWritten) {
  // Pulls written before a lasso's turn can change its quads; its half-edges then name other
  // edges, and pulling it anyway stitched the wrong nodes (a loop that turned back on itself
  // opened a hole in a mesh). The patch refuses it.
  PatchCase c;
  ASSERT_EQ(c.lasso.size(), 20u);
  EXPECT_EQ(lasso_defect(c.g.mesh, c.lasso), "");
  Journal j(c.g.mesh);
  j.build_line_index();
  renumber_corners(j, c.lasso.quads[2]);
  EXPECT_NE(lasso_defect(c.g.mesh, c.lasso), "");
  const QuadMesh before = c.g.mesh;
  const PatchResult res = pull_alone(j, c.lasso, 0);
  EXPECT_TRUE(res.deltas.empty());
  EXPECT_EQ(res.refused_lassos, 1u);
  EXPECT_EQ(shape(c.g.mesh), shape(before));

  // Pulled directly (here its third quad's entry and exit now name the same edge, so the loop
  // turns back on itself), the stitch is refused, and the mesh is left as it was.
  LassoPlan plan;
  plan.lasso = to_rungs(c.g.mesh, c.lasso);
  PullOptions po;
  po.smooth_rings = 2;
  const PullOutcome out = pull_lassos(j, {&plan}, nullptr, po);
  EXPECT_FALSE(out.ok);
  EXPECT_EQ(out.why, "the stitch would open a hole in the mesh");
  EXPECT_EQ(shape(c.g.mesh), shape(before));
  EXPECT_TRUE(check_validity(c.g.mesh).ok());
}

TEST(Patch, AChainOfCrossingRingsRefusedForOneOfThemIsPulledInPartsWithoutIt) {
  // A lattice of small rings on a grid (each shares a corner quad with its neighbours: one group
  // that only stitches together), pulled lasso by lasso as a big cluster is. One ring's quad had
  // its corners renumbered since the ring was found, so the ring is no longer a loop: the group's
  // stitch is refused, then its halves, and so on, until that ring stands alone. Without that the
  // whole chain was refused for one ring.
  test::Grid g = test::make_grid(24, 24);
  std::vector<std::uint8_t> region(g.mesh.quad_capacity(), 0);
  for (Quad q : block(g, 1, 1, 23, 23)) region[q.idx()] = 1;
  CandidateOptions co;
  co.concentric = false;
  std::vector<Lasso> rings;
  std::vector<Lasso> found = candidate_lassos(g.mesh, region, co);
  ASSERT_FALSE(found.empty());
  const int family = found.front().family;  // the lattice grown from the region's first quad
  for (Lasso& l : found)
    if (l.origin.kind == LassoOrigin::Kind::ring_at_quad && l.family == family) rings.push_back(std::move(l));
  ASSERT_GE(rings.size(), 16u) << found.size() << " lassos, the first of family " << family;
  Journal j(g.mesh);
  j.build_line_index();
  // A quad of the fifth ring that no other ring holds (the middle of a side).
  const Lasso& bad = rings[4];
  Quad lone;
  for (Quad q : bad.quads) {
    std::size_t holders = 0;
    for (const Lasso& l : rings) holders += std::count(l.quads.begin(), l.quads.end(), q);
    if (holders == 1) lone = q;
  }
  ASSERT_TRUE(lone.is_valid());
  renumber_corners(j, lone);
  ASSERT_NE(lasso_defect(g.mesh, bad), "");
  const std::size_t mark = j.mark();
  PatchOptions opt;
  PatchPull pull;
  for (const Lasso& l : rings) {
    pull.lassos.push_back(&l);
    pull.plan_ops.push_back(0);
  }
  pull.floor = 0;
  pull.one_by_one = true;
  std::size_t pulled = 0, groups = 0;
  std::vector<Quad> seeds;
  for (const Lasso& l : rings) seeds.insert(seeds.end(), l.quads.begin(), l.quads.end());
  const InPlaceResult r = work_in_place(j, patch_quads(g.mesh, seeds, opt.radius), {pull}, opt,
                                        [&](const PatchDelta& d, std::size_t) {
                                          pulled += d.lassos;
                                          ++groups;
                                          return true;
                                        });
  EXPECT_GE(groups, 2u);
  EXPECT_GE(pulled, rings.size() / 2) << rings.size() << " rings, " << r.refused_lassos << " refused";
  EXPECT_EQ(pulled + r.refused_lassos, rings.size());
  EXPECT_GE(r.refused_lassos, 1u);
  EXPECT_GT(j.mark(), mark);
  EXPECT_TRUE(check_validity(g.mesh).ok());
}

}  // namespace
