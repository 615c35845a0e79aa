// Periodic meshes: the $Periodic section read and written in both formats, its nodes fixed in the
// document, and the engine's rules for fixed nodes (a merge keeps a fixed node where it is and
// never merges two; smoothing never moves one).

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "quadlasso/core/errors.h"
#include "quadlasso/history/journal.h"
#include "quadlasso/io/msh_convert.h"
#include "quadlasso/io/msh_reader.h"
#include "quadlasso/io/msh_writer.h"
#include "quadlasso/ops/collapse.h"
#include "quadlasso/smooth/smooth.h"
#include "unit/mesh_builders.h"

namespace quadlasso {
namespace {

// A 2 x 1 strip of quads whose right side (curve 2) is its left side (curve 4) moved by 2 in x:
// the msh 4.1 text quadlasso writes for it.
std::string periodic_strip41() {
  auto g = test::make_grid(2, 1);
  MshDocument d;
  d.mesh = std::move(g.mesh);
  for (int p = 1; p <= 4; ++p) {
    MshEntity e;
    e.dim = 0;
    e.tag = p;
    d.header.entities.push_back(e);
  }
  const int bounds[4][2] = {{1, 2}, {2, 3}, {3, 4}, {4, 1}};
  for (int c = 1; c <= 4; ++c) {
    MshEntity e;
    e.dim = 1;
    e.tag = c;
    e.bounding = {bounds[c - 1][0], -bounds[c - 1][1]};
    d.header.entities.push_back(e);
  }
  MshEntity s;
  s.dim = 2;
  s.tag = 1;
  s.bounding = {1, 2, 3, 4};
  d.header.entities.push_back(s);
  const std::vector<double> shift = {1, 0, 0, 2, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  // Node tags of the grid: (i, j) has tag j*3+i+1. Right side 3 (2,0), 6 (2,1); left 1, 4.
  d.header.periodic = {{0, 2, 1, shift, {3, 1}}, {0, 3, 4, shift, {6, 4}}, {1, 2, 4, shift, {3, 1, 6, 4}}};
  return format_document(d, 4);
}

TEST(MshPeriodic, SectionIsReadAndWrittenBackInBothFormats) {
  const std::string text = periodic_strip41();
  EXPECT_NE(text.find("$Elements"), std::string::npos);
  EXPECT_NE(text.find("$EndElements\n$Periodic\n3\n0 2 1\n16 1 0 0 2 0 1 0 0 0 0 1 0 0 0 0 1\n1\n3 1\n"), std::string::npos)
      << text;
  const MshFile f = parse_msh(text, "strip.msh");
  ASSERT_EQ(f.periodic.size(), 3u);
  EXPECT_EQ(f.periodic[2].dim, 1);
  EXPECT_EQ(f.periodic[2].tag, 2);
  EXPECT_EQ(f.periodic[2].master, 4);
  EXPECT_EQ(f.periodic[2].affine.size(), 16u);
  EXPECT_EQ(f.periodic[2].nodes, (std::vector<std::size_t>{3, 1, 6, 4}));
  MshWriteOptions o;
  EXPECT_EQ(format_msh(f, o), text);

  // msh 2.2 has the curves only, with an "Affine" line; it reads back the same.
  o.version_major = 2;
  const std::string t22 = format_msh(f, o);
  EXPECT_NE(t22.find("$Periodic\n1\n1 2 4\nAffine 1 0 0 2 0 1 0 0 0 0 1 0 0 0 0 1\n2\n3 1\n6 4\n$EndPeriodic\n"), std::string::npos)
      << t22;
  const MshFile f22 = parse_msh(t22, "strip22.msh");
  ASSERT_EQ(f22.periodic.size(), 1u);
  EXPECT_EQ(f22.periodic[0].affine, f.periodic[2].affine);
  EXPECT_EQ(format_msh(f22, o), t22);
  // Without a map.
  const MshFile bare = parse_msh(t22.substr(0, t22.find("$Periodic")) + "$Periodic\n1\n1 2 4\n1\n3 1\n$EndPeriodic\n", "bare.msh");
  ASSERT_EQ(bare.periodic.size(), 1u);
  EXPECT_TRUE(bare.periodic[0].affine.empty());

  // In a document, the periodic nodes are fixed and the section is carried through.
  const MshDocument doc = to_document(f, "strip.msh");
  std::size_t fixed = 0;
  for (std::size_t i = 0; i < doc.mesh.node_capacity(); ++i) {
    const Node v(static_cast<std::uint32_t>(i));
    const std::size_t t = doc.mesh.tag(v);
    EXPECT_EQ(doc.mesh.is_fixed(v), t == 1 || t == 3 || t == 4 || t == 6) << "node " << t;
    fixed += doc.mesh.is_fixed(v);
  }
  EXPECT_EQ(fixed, 4u);
  EXPECT_EQ(format_document(doc, 4), text);
}

TEST(MshPeriodic, AViewAppendedWithTheMeshAgainRepeatsTheSection) {
  const std::string text = periodic_strip41();
  const std::string again = text.substr(text.find("$EndMeshFormat\n") + 15);
  const std::string appended =
      text + "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n" + again + "$NodeData\n1\n\"T\"\n1\n0\n3\n0\n1\n1\n2 1.5\n$EndNodeData\n";
  const MshFile f = parse_msh(appended, "appended.msh");
  ASSERT_EQ(f.views.size(), 1u);
  EXPECT_TRUE(f.views[0].appended_mesh);
  EXPECT_EQ(format_msh(f), appended);
  // A repeated section that pairs other nodes is another mesh.
  std::string other = again;
  other.replace(other.find("\n3 1\n6 4\n"), 9, "\n3 4\n6 1\n");
  try {
    parse_msh(text + "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n" + other + "$NodeData\n1\n\"T\"\n1\n0\n3\n0\n1\n1\n2 1.5\n$EndNodeData\n",
              "other.msh");
    ADD_FAILURE() << "accepted another periodic section";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the $Periodic section after the $MeshFormat"), std::string::npos) << e.what();
  }
}

TEST(MshPeriodic, WritingRefusesACorrespondenceToANodeTheMeshHasNot) {
  MshFile f = parse_msh(periodic_strip41(), "strip.msh");
  f.periodic[2].nodes[0] = 77;
  try {
    format_msh(f);
    ADD_FAILURE() << "wrote a periodic pair with a node the mesh does not have";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("the periodic correspondence of entity 2 (dimension 1) names node 77"), std::string::npos)
        << e.what();
  }
}

TEST(FixedNodes, AMergeKeepsAFixedNodeAndNeverMergesTwo) {
  auto g = test::make_grid(3, 2);
  QuadMesh& m = g.mesh;
  // Fix the left side (curve 4), as periodic nodes are.
  for (int j = 0; j <= 2; ++j) m.set_fixed(g.node(0, j));
  EXPECT_TRUE(m.is_fixed(g.node(0, 1)));
  EXPECT_FALSE(m.is_fixed(g.node(1, 1)));
  // Pulling the first column would merge its left side into its right: the fixed node stays.
  CollapsePlan p = plan_collapse(m, {g.quad(0, 0), g.quad(0, 1)},
                                 {{g.node(0, 0), g.node(1, 0)}, {g.node(0, 1), g.node(1, 1)}, {g.node(0, 2), g.node(1, 2)}},
                                 nullptr);
  ASSERT_TRUE(p.ok()) << p.refusal;
  for (const MergeGroup& grp : p.groups) {
    EXPECT_TRUE(m.is_fixed(grp.keep));
    EXPECT_EQ(grp.target, m.position(grp.keep));
  }
  // Two fixed nodes never merge (they would lose their counterparts).
  p = plan_collapse(m, {g.quad(0, 0)}, {{g.node(0, 0), g.node(0, 1)}}, nullptr);
  EXPECT_FALSE(p.ok());
  EXPECT_NE(p.refusal.find("which must stay"), std::string::npos) << p.refusal;
}

TEST(FixedNodes, SmoothingNeverMovesOne) {
  auto g = test::make_grid(3, 3);
  QuadMesh& m = g.mesh;
  const Node v = g.node(1, 1);
  m.raw_set_position(v, Vec3(1.3, 1.2, 0));
  m.set_fixed(v);
  Journal j(m);
  const SmoothReport r = smooth_nodes(j, {v, g.node(2, 1)}, nullptr);
  EXPECT_EQ(r.skipped, 1u);
  EXPECT_EQ(m.position(v), Vec3(1.3, 1.2, 0));
}

}  // namespace
}  // namespace quadlasso
