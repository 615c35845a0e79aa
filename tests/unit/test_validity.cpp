#include <gtest/gtest.h>

#include "quadlasso/core/quality.h"
#include "quadlasso/core/validity.h"
#include "unit/mesh_builders.h"

using namespace quadlasso;
using quadlasso::test::make_grid;

namespace {

bool has(const ValidityReport& r, Problem::Kind k, std::size_t element_tag = 0) {
  for (const Problem& p : r.problems)
    if (p.kind == k && (element_tag == 0 || std::find(p.element_tags.begin(), p.element_tags.end(), element_tag) != p.element_tags.end()))
      return true;
  return false;
}

}  // namespace

TEST(Validity, GridIsValid) {
  auto g = make_grid(4, 3);
  const ValidityReport r = check_validity(g.mesh);
  EXPECT_TRUE(r.ok()) << r.to_text();
}

TEST(Validity, InvertedQuadIsNamed) {
  auto g = make_grid(3, 3);
  g.mesh.raw_set_position(g.node(1, 1), Vec3(2.5, 2.5, 0));
  const ValidityReport r = check_validity(g.mesh);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(has(r, Problem::Kind::inverted_quad, g.mesh.tag(g.quad(1, 1))));
  EXPECT_NE(r.first_line().find("inverted quad"), std::string::npos);
}

TEST(Validity, GeometryBeyondTheRangeOfDoublesIsDegenerate) {
  // Found by fuzzing: a node at z = 1e308 makes the quad's area and the surface normal NaN;
  // every comparison with NaN is false, so the quad passed as valid, and the quality summary
  // converted a non-finite value to int (undefined behaviour).
  auto g = make_grid(2, 1, {}, false, /*finalize=*/false);
  g.mesh.raw_set_position(g.node(1, 1), Vec3(1, 1, 1e308));
  const auto build = g.mesh.finalize();
  const ValidityReport r = check_validity(g.mesh, build);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(has(r, Problem::Kind::degenerate_quad)) << r.to_text();
  EXPECT_EQ(summarize_quality(g.mesh).quads, 2u);
}

TEST(Validity, DuplicatedQuad) {
  auto g = make_grid(2, 1, {}, false, /*finalize=*/false);
  g.mesh.add_quad({g.node(0, 0), g.node(1, 0), g.node(1, 1), g.node(0, 1)}, 1, 99);
  const auto build = g.mesh.finalize();
  const ValidityReport r = check_validity(g.mesh, build);
  EXPECT_TRUE(has(r, Problem::Kind::duplicate_quad, 99));
}

TEST(Validity, EachDuplicateIsReportedAgainstTheFirstQuadOnTheSameNodes) {
  // The first quad of the grid, twice more with its corners in other orders, and the second
  // quad once more: three duplicates, in quad order, each naming the first quad on its nodes.
  auto g = make_grid(2, 1, {}, false, /*finalize=*/false);
  const Node a = g.node(0, 0), b = g.node(1, 0), c = g.node(1, 1), d = g.node(0, 1);
  const std::size_t first = g.mesh.tag(g.quad(0, 0)), second = g.mesh.tag(g.quad(1, 0));
  g.mesh.add_quad({c, d, a, b}, 1, 90);
  g.mesh.add_quad({g.node(1, 0), g.node(2, 0), g.node(2, 1), g.node(1, 1)}, 1, 91);
  g.mesh.add_quad({b, c, d, a}, 1, 92);
  const auto build = g.mesh.finalize();
  const ValidityReport r = check_validity(g.mesh, build);
  std::vector<std::vector<std::size_t>> dups;
  for (const Problem& p : r.problems)
    if (p.kind == Problem::Kind::duplicate_quad) dups.push_back(p.element_tags);
  const std::vector<std::vector<std::size_t>> want{{first, 90}, {second, 91}, {first, 92}};
  EXPECT_EQ(dups, want) << r.to_text();
}

TEST(Validity, RepeatedNodeIsDegenerate) {
  auto g = make_grid(2, 1, {}, false, false);
  g.mesh.add_quad({g.node(0, 0), g.node(1, 0), g.node(1, 0), g.node(0, 1)}, 1, 77);
  const auto build = g.mesh.finalize();
  const ValidityReport r = check_validity(g.mesh, build);
  EXPECT_TRUE(has(r, Problem::Kind::degenerate_quad, 77));
}

TEST(Validity, InteriorDoubletIsReported) {
  // A 3x3 grid whose centre quad is split into two quads through a new centre node: the new
  // node is interior with only two quads.
  auto g = make_grid(3, 3, {}, false, false);
  QuadMesh& m = g.mesh;
  const Node e = m.add_node(Vec3(1.6, 1.4, 0), 100);
  // Replace the centre quad (tag 5) by two quads a-b-c-e and a-e-c-d.
  std::vector<Quad> dummy;
  m.raw_set_quad_deleted(g.quad(1, 1), true);
  m.add_quad({g.node(1, 1), g.node(2, 1), g.node(2, 2), e}, 1, 101);
  m.add_quad({g.node(1, 1), e, g.node(2, 2), g.node(1, 2)}, 1, 102);
  const auto build = m.finalize();
  const ValidityReport r = check_validity(m, build);
  EXPECT_TRUE(has(r, Problem::Kind::interior_valence_2, 101)) << r.to_text();
  ValidityOptions allow;
  allow.allow_doublets = true;
  EXPECT_FALSE(has(check_validity(m, build, allow), Problem::Kind::interior_valence_2));
}

TEST(Validity, LinesMustLieOnTheMesh) {
  auto g = make_grid(2, 2, {}, false, false);
  g.mesh.add_line(g.node(0, 0), g.node(1, 1), 1, 500);  // a diagonal: not an edge
  const auto build = g.mesh.finalize();
  const ValidityReport r = check_validity(g.mesh, build);
  EXPECT_TRUE(has(r, Problem::Kind::line_not_edge, 500));
}

TEST(Validity, MissingLineOnAClassifiedCurveIsAGap) {
  // Same grid without the first bottom line element.
  auto g = make_grid(2, 2, {}, false, false);
  g.mesh.raw_set_line_deleted(Line(0), true);
  g.mesh.finalize();
  const ValidityReport r = check_validity(g.mesh);
  EXPECT_TRUE(has(r, Problem::Kind::line_gap)) << r.to_text();
}

TEST(Validity, ReportListsAtMostMaxPerKind) {
  auto g = make_grid(6, 6);
  for (int j = 1; j < 6; ++j)
    for (int i = 1; i < 6; ++i) g.mesh.raw_set_position(g.node(i, j), Vec3(i + 0.5, j + 0.9, 0) * 1.0 + Vec3(0, 0, 0));
  for (int j = 1; j < 6; ++j)
    for (int i = 1; i < 6; ++i) g.mesh.raw_set_position(g.node(i, j), Vec3(6 - i, 6 - j, 0));
  ValidityOptions opt;
  opt.max_listed = 3;
  const ValidityReport r = check_validity(g.mesh, {}, opt);
  EXPECT_GT(r.total, 3u);
  EXPECT_LE(r.problems.size(), 3u);
  EXPECT_NE(r.to_text().find("more problems"), std::string::npos);
}
