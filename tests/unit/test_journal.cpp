// The journal undoes every edit exactly: random sequences of operations, undone, give back the
// original mesh bit for bit; a refused edit leaves no trace.

#include <gtest/gtest.h>

#include <random>

#include "quadlasso/core/geometry.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/dual/chords.h"
#include "quadlasso/history/journal.h"
#include "quadlasso/ops/collapse.h"
#include "quadlasso/ops/corner_template.h"
#include "quadlasso/ops/doublet.h"
#include "quadlasso/ops/edge_swap.h"
#include "quadlasso/ops/face_close.h"
#include "quadlasso/ops/face_open.h"
#include "quadlasso/ops/pull_chord.h"
#include "unit/mesh_builders.h"

using namespace quadlasso;
using test::snapshot;

namespace {

std::vector<Quad> live_quads(const QuadMesh& m) {
  std::vector<Quad> q;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i)
    if (!m.is_deleted(Quad(static_cast<std::uint32_t>(i)))) q.push_back(Quad(static_cast<std::uint32_t>(i)));
  return q;
}

std::vector<Node> live_nodes(const QuadMesh& m) {
  std::vector<Node> n;
  for (std::size_t i = 0; i < m.node_capacity(); ++i) {
    const Node v(static_cast<std::uint32_t>(i));
    if (!m.is_deleted(v) && !m.is_isolated(v)) n.push_back(v);
  }
  return n;
}

// One random operation; returns whether something was applied.
bool random_op(Journal& j, const Geometry& geo, std::mt19937& rng) {
  QuadMesh& m = j.mesh();
  auto quads = live_quads(m);
  auto nodes = live_nodes(m);
  if (quads.empty()) return false;
  std::uniform_int_distribution<std::size_t> pick_q(0, quads.size() - 1), pick_n(0, nodes.size() - 1);
  std::uniform_int_distribution<int> corner(0, 3), kind(0, 7);
  CommitCheck loose;
  loose.require_positive = false;
  const Quad q = quads[pick_q(rng)];
  const int k = corner(rng);
  switch (kind(rng)) {
    case 0: return insert_doublet(j, q, k).is_valid();
    case 1: {
      for (Node v : nodes)
        if (is_doublet(m, v)) return remove_doublet(j, v);
      return false;
    }
    case 2: return close_face(j, q, k, &geo, loose);
    case 3: return swap_edge(j, half_edge(q, k), k % 2 ? Spin::clockwise : Spin::counter_clockwise, loose);
    case 4: {
      const Node v = nodes[pick_n(rng)];
      std::vector<HalfEdge> out;
      m.outgoing(v, out);
      if (out.size() < 4) return false;
      return open_face(j, out[0], out[2], loose).is_valid();
    }
    case 5: {
      CornerTemplate t;
      return insert_corner_template(j, q, k, t, loose);
    }
    case 6: return pull_chord(j, walk_chord(m, q, k % 2), &geo, loose);
    default: {
      const Node v = nodes[pick_n(rng)];
      std::uniform_real_distribution<double> d(-0.05, 0.05);
      Transaction tx(j);
      j.move_node(v, m.position(v) + Vec3(d(rng), d(rng), 0));
      return tx.commit(loose);
    }
  }
}

}  // namespace

TEST(Journal, RandomOperationsUndoneGiveTheOriginalBitForBit) {
  for (unsigned seed = 1; seed <= 20; ++seed) {
    auto g = test::make_grid(6, 5);
    QuadMesh& m = g.mesh;
    const auto original = snapshot(m);
    const PolylineGeometry geo(m);
    Journal j(m);
    std::mt19937 rng(seed);
    int applied = 0;
    std::vector<std::pair<std::size_t, test::Snapshot>> marks;
    for (int step = 0; step < 40; ++step) {
      const std::size_t mark = j.mark();
      auto before = snapshot(m);
      if (random_op(j, geo, rng)) {
        ++applied;
        marks.emplace_back(mark, std::move(before));
      } else {
        ASSERT_TRUE(snapshot(m) == before) << "a refused operation changed the mesh (seed " << seed << ", step " << step << ")";
      }
    }
    EXPECT_GT(applied, 5) << "seed " << seed;
    // Undo halfway: exactly the state at that mark.
    const auto& [mid_mark, mid_state] = marks[marks.size() / 2];
    j.undo_to(mid_mark);
    EXPECT_TRUE(snapshot(m) == mid_state) << "seed " << seed;
    j.undo_to(0);
    EXPECT_TRUE(snapshot(m) == original) << "seed " << seed;
  }
}

TEST(Journal, RollbackOfAnInvalidEditLeavesNoTrace) {
  auto g = test::make_grid(3, 3);
  QuadMesh& m = g.mesh;
  const auto before = snapshot(m);
  Journal j(m);
  {
    Transaction tx(j);
    // Fold node (1,1) over (2,2): every quad around it inverts.
    j.move_node(g.node(1, 1), Vec3(2.5, 2.5, 0));
    EXPECT_FALSE(tx.commit());
  }
  EXPECT_TRUE(snapshot(m) == before);
  {
    Transaction tx(j);
    // A topological mess: delete a quad without fixing anything else, and add a duplicate.
    j.delete_quad(g.quad(0, 0));
    j.add_quad(m.corners(g.quad(1, 1)), 1);
    EXPECT_FALSE(tx.commit());
  }
  EXPECT_TRUE(snapshot(m) == before);
  {
    Transaction tx(j);  // abandoned without commit: rolled back by the destructor
    j.add_node(Vec3(9, 9, 0), NodeClass{});
    j.set_corners(g.quad(2, 2), {g.node(2, 2), g.node(3, 2), g.node(3, 3), g.node(2, 3)});
  }
  EXPECT_TRUE(snapshot(m) == before);
  EXPECT_EQ(j.mark(), 0u);
}

TEST(Journal, NewTagsAreAboveEveryTagAndComeBackOnUndo) {
  auto g = test::make_grid(2, 2);
  QuadMesh& m = g.mesh;
  Journal j(m);
  const std::size_t nt = m.max_node_tag(), et = m.max_element_tag();
  const Node e = insert_doublet(j, g.quad(0, 0), 0);
  ASSERT_TRUE(e.is_valid());
  EXPECT_EQ(m.tag(e), nt + 1);
  EXPECT_EQ(m.tag(Quad(static_cast<std::uint32_t>(m.quad_capacity() - 1))), et + 1);
  j.undo_to(0);
  EXPECT_EQ(m.max_node_tag(), nt);
  EXPECT_EQ(m.max_element_tag(), et);
}
