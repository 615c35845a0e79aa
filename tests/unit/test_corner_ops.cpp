// Corner operations on lassos (coarsen/corner_ops.h), on grids built in code: the face open at a
// jagged pair of corners (paper, sections 3.4 and 4.4).

#include <gtest/gtest.h>

#include <cstdlib>

#include "quadlasso/coarsen/corner_ops.h"
#include "quadlasso/coarsen/lasso.h"
#include "quadlasso/coarsen/pull.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/history/journal.h"
#include "unit/mesh_builders.h"

using namespace quadlasso;

namespace {

// The outer concentric lasso of a set of quads of a grid.
Lasso outer_lasso(const test::Grid& g, const std::vector<std::uint8_t>& region) {
  CandidateOptions co;
  co.small_rings = false;
  Lasso best;
  for (Lasso& l : candidate_lassos(g.mesh, region, co))
    if (l.origin.is_border() && l.size() > best.size()) best = l;
  return best;
}

// A 10 x 10 block of a 16 x 16 grid whose top row holds only its six left quads: its border steps
// down by one quad at x = 9, so the outer lasso turns twice in a row there (a jagged pair).
std::vector<std::uint8_t> stepped_block(const test::Grid& g) {
  std::vector<std::uint8_t> region(g.mesh.quad_capacity(), 0);
  for (int j = 3; j < 13; ++j)
    for (int i = 3; i < 13; ++i)
      if (!(i >= 9 && j == 12)) region[g.quad(i, j).idx()] = 1;
  return region;
}

TEST(CornerOps, AFaceOpenMendsAJaggedPairSoTheStitchMakesNoNodeOfValenceSix) {
  test::Grid g = test::make_grid(16, 16);
  const Lasso l = outer_lasso(g, stepped_block(g));
  ASSERT_EQ(l.size(), 36u);

  // Plain: the four nodes round the step merge into one, of valence 6, which the pull repairs.
  {
    test::Grid plain = g;
    Journal j(plain.mesh);
    PlanOptions po;
    po.ops = parse_quality_ops("none");
    const LassoPlan p = plan_lasso(j, l, nullptr, po);
    EXPECT_TRUE(p.ops.empty());
    EXPECT_EQ(p.projection.max_group, 4u);
    EXPECT_EQ(p.projection.max_valence, 6);
    const PullOutcome out = pull_lasso(j, p, nullptr);
    ASSERT_TRUE(out.ok) << out.why;
    EXPECT_EQ(out.valence_repairs, 1u);
  }

  // Planned: one face open at the pair; no group of more than three nodes, no node of valence 6,
  // as many quads removed (the face open's quad replaces the repair's), nothing left to repair.
  Journal j(g.mesh);
  const LassoPlan p = plan_lasso(j, l, nullptr, PlanOptions{});
  ASSERT_EQ(p.ops.size(), 1u);
  EXPECT_EQ(p.ops[0].kind, CornerOp::Kind::face_open);
  EXPECT_EQ(p.projection.max_group, 3u);
  EXPECT_LT(p.projection.max_valence, 6);
  EXPECT_GE(p.projection.min_quality, 0.3);
  EXPECT_EQ(p.removed, 35u);
  const std::size_t before = g.mesh.n_quads();
  const PullOutcome out = pull_lasso(j, p, nullptr);
  ASSERT_TRUE(out.ok) << out.why;
  EXPECT_EQ(out.valence_repairs, 0u);
  EXPECT_EQ(out.removed, 35u);
  EXPECT_EQ(before - g.mesh.n_quads(), 35u);
  EXPECT_GE(out.min_quality, 0.3);
  EXPECT_TRUE(check_validity(g.mesh).ok());
  for (std::size_t i = 0; i < g.mesh.node_capacity(); ++i) {
    const Node v(static_cast<std::uint32_t>(i));
    if (!g.mesh.is_deleted(v) && !g.mesh.is_boundary(v)) {
      EXPECT_LT(g.mesh.valence(v), 6) << "node " << i;
    }
  }
}

}  // namespace
