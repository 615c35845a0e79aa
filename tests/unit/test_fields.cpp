// Views carried from a mesh to the mesh it became (fields/transfer.h), on grids coarsened in
// code: unchanged entities keep their values bit for bit; a linear node field is reproduced to
// rounding at every moved or new node; element values are area-weighted means (a constant stays,
// the integral is kept); element-node values follow the field; given values win; the order of
// the entries follows the old view.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>

#include "quadlasso/coarsen/coarsen.h"
#include "quadlasso/coarsen/region.h"
#include "quadlasso/fields/transfer.h"
#include "quadlasso/io/msh_convert.h"
#include "quadlasso/io/msh_reader.h"
#include "unit/mesh_builders.h"

using namespace quadlasso;

namespace {

double u_of(const Vec3& p) { return p.x() + 2 * p.y(); }
double w_of(const Vec3& p) { return 3 * p.x() - p.y() + 0.5; }

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

MshView node_view(const QuadMesh& m) {
  MshView v;
  v.kind = MshView::Kind::node_data;
  v.string_tags = {"u"};
  v.real_tags = {0.0};
  v.int_tags = {0, 2, 0};
  v.components = 2;
  for (std::size_t i = 0; i < m.node_capacity(); ++i) {
    const Node n(static_cast<std::uint32_t>(i));
    if (m.is_deleted(n)) continue;
    v.tags.push_back(m.tag(n));
    v.values.push_back(u_of(m.position(n)));
    v.values.push_back(w_of(m.position(n)));
  }
  return v;
}

MshView element_view(const QuadMesh& m, bool per_node) {
  MshView v;
  v.kind = per_node ? MshView::Kind::element_node_data : MshView::Kind::element_data;
  v.string_tags = {per_node ? "un" : "e"};
  v.real_tags = {0.0};
  v.int_tags = {0, 1, 0};
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (m.is_deleted(q)) continue;
    v.tags.push_back(m.tag(q));
    if (per_node) {
      v.nodes_per_element.push_back(4);
      for (Node c : m.file_corners(q)) v.values.push_back(u_of(m.position(c)));
    } else {
      v.values.push_back(u_of(m.centroid(q)) + static_cast<double>(m.tag(q) % 7));
    }
  }
  return v;
}

// A 16 x 10 grid and the same grid coarsened in a box.
struct Pair {
  QuadMesh fine, coarse;
};
Pair coarsened() {
  Pair p;
  p.fine = test::make_grid(16, 10).mesh;
  p.coarse = p.fine;
  CoarsenOptions opt;
  opt.ratio = 0.5;
  coarsen(p.coarse, parse_region("box:2,2,14,8", p.coarse), opt);
  EXPECT_LT(p.coarse.n_quads(), p.fine.n_quads());
  return p;
}

std::map<std::size_t, std::vector<double>> entries(const MshView& v) {
  std::map<std::size_t, std::vector<double>> out;
  std::size_t at = 0;
  for (std::size_t i = 0; i < v.tags.size(); ++i) {
    std::size_t n = static_cast<std::size_t>(v.components);
    if (v.kind == MshView::Kind::element_node_data) n *= static_cast<std::size_t>(v.nodes_per_element[i]);
    out[v.tags[i]] = std::vector<double>(v.values.begin() + static_cast<std::ptrdiff_t>(at),
                                         v.values.begin() + static_cast<std::ptrdiff_t>(at + n));
    at += n;
  }
  return out;
}

}  // namespace

TEST(Fields, ALinearNodeFieldIsReproducedAndUnchangedNodesKeepTheirBits) {
  const Pair p = coarsened();
  const MshView v = node_view(p.fine);
  TransferReport rep;
  const std::vector<MshView> out = transfer_views(p.fine, {v}, p.coarse, nullptr, &rep);
  ASSERT_EQ(out.size(), 1u);
  const auto got = entries(out[0]), before = entries(v);
  EXPECT_EQ(got.size(), p.coarse.n_nodes()) << "every node carries the field";
  EXPECT_GT(rep.transferred, 0u);
  EXPECT_GT(rep.kept, 0u);
  EXPECT_EQ(rep.extrapolated, 0u);
  for (std::size_t i = 0; i < p.coarse.node_capacity(); ++i) {
    const Node n(static_cast<std::uint32_t>(i));
    if (p.coarse.is_deleted(n)) continue;
    const auto& x = got.at(p.coarse.tag(n));
    const Vec3 pos = p.coarse.position(n);
    EXPECT_NEAR(x[0], u_of(pos), 1e-12);
    EXPECT_NEAR(x[1], w_of(pos), 1e-12);
    const Node old(static_cast<std::uint32_t>(i));
    if (i < p.fine.node_capacity() && p.fine.position(old) == pos) {
      EXPECT_TRUE(same_bits(x[0], before.at(p.coarse.tag(n))[0]) && same_bits(x[1], before.at(p.coarse.tag(n))[1]));
    }
  }
  // Entries stay in increasing tag order, as the old view had them; the count tag follows.
  EXPECT_TRUE(std::is_sorted(out[0].tags.begin(), out[0].tags.end()));
  EXPECT_EQ(out[0].int_tags[2], static_cast<long long>(out[0].tags.size()));
}

TEST(Fields, ElementValuesAreAreaWeightedMeansThatKeepTheIntegral) {
  const Pair p = coarsened();
  const MshView v = element_view(p.fine, false);
  const auto before = entries(v);
  const auto got = entries(transfer_views(p.fine, {v}, p.coarse)[0]);
  EXPECT_EQ(got.size(), p.coarse.n_quads()) << "every quad carries its element value";
  double integral_before = 0, integral_after = 0;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < p.fine.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    integral_before += p.fine.area(q) * before.at(p.fine.tag(q))[0];
  }
  const test::Snapshot fine = test::snapshot(p.fine);
  for (std::size_t i = 0; i < p.coarse.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (p.coarse.is_deleted(q)) continue;
    const double x = got.at(p.coarse.tag(q))[0];
    integral_after += p.coarse.area(q) * x;
    bool same = i < p.fine.quad_capacity() && p.fine.corners(q) == p.coarse.corners(q);
    for (int k = 0; same && k < 4; ++k) same = p.fine.position(p.fine.corner(q, k)) == p.coarse.position(p.coarse.corner(q, k));
    if (same) {
      EXPECT_TRUE(same_bits(x, before.at(p.coarse.tag(q))[0]));
      ++kept;
    }
  }
  EXPECT_GT(kept, 30u);
  EXPECT_NEAR(integral_after, integral_before, 1e-12 * std::abs(integral_before));
  // A constant field stays that constant.
  MshView c = v;
  for (double& x : c.values) x = 0.7;
  for (const auto& [tag, x] : entries(transfer_views(p.fine, {c}, p.coarse)[0])) EXPECT_NEAR(x[0], 0.7, 1e-15);
}

TEST(Fields, ElementNodeValuesFollowTheField) {
  const Pair p = coarsened();
  const MshView v = element_view(p.fine, true);
  const MshView out = transfer_views(p.fine, {v}, p.coarse)[0];
  const auto got = entries(out);
  EXPECT_EQ(got.size(), p.coarse.n_quads());
  for (std::size_t i = 0; i < p.coarse.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (p.coarse.is_deleted(q)) continue;
    const auto& x = got.at(p.coarse.tag(q));
    ASSERT_EQ(x.size(), 4u);
    const auto c = p.coarse.file_corners(q);
    for (std::size_t k = 0; k < 4; ++k) EXPECT_NEAR(x[k], u_of(p.coarse.position(c[k])), 1e-12);
  }
  for (int npe : out.nodes_per_element) EXPECT_EQ(npe, 4);
}

TEST(Fields, GivenValuesWinAndOrderFollowsTheOldView) {
  const Pair p = coarsened();
  MshView v = node_view(p.fine);
  // An unsorted old view: reversed.
  MshView r = v;
  r.tags.assign(v.tags.rbegin(), v.tags.rend());
  r.values.clear();
  const auto by_tag = entries(v);
  for (std::size_t t : r.tags) r.values.insert(r.values.end(), by_tag.at(t).begin(), by_tag.at(t).end());
  std::vector<ViewValues> given(2);
  const std::size_t some = p.coarse.tag(Node(0));
  given[1][some] = {42.0, 43.0};
  const std::vector<MshView> out = transfer_views(p.fine, {v, r}, p.coarse, &given);
  EXPECT_EQ(entries(out[1]).at(some), (std::vector<double>{42.0, 43.0}));
  EXPECT_NE(entries(out[0]).at(some), (std::vector<double>{42.0, 43.0}));
  // The reversed view: the old tags still there in the old order, then the new ones by tag.
  std::vector<std::size_t> old_still;
  for (std::size_t t : r.tags)
    if (entries(out[1]).count(t)) old_still.push_back(t);
  ASSERT_GE(out[1].tags.size(), old_still.size());
  EXPECT_TRUE(std::equal(old_still.begin(), old_still.end(), out[1].tags.begin()));
  EXPECT_TRUE(std::is_sorted(out[1].tags.begin() + static_cast<std::ptrdiff_t>(old_still.size()), out[1].tags.end()));
}

TEST(Fields, CarriedViewsAreWrittenWithTheMesh) {
  // A document with views, coarsened: to_msh leaves out views whose mesh changed unless they are
  // carried; carried, every view is written, and reads back with the same values.
  MshDocument d;
  d.header.version_major = 4;
  d.header.version_minor = 1;
  d.mesh = test::make_grid(12, 8).mesh;
  d = to_document(parse_msh(format_document(d), "grid"), "grid");
  d.views = {node_view(d.mesh), element_view(d.mesh, false)};
  d.view_basis.clear();
  for (const MshView& v : d.views) d.view_basis.push_back(view_basis_of(d, v));
  const QuadMesh before = d.mesh;
  const FileOrder order = file_order(d);
  CoarsenOptions opt;
  opt.ratio = 0.5;
  coarsen(d.mesh, parse_region("box:2,2,10,6", d.mesh), opt);
  EXPECT_FALSE(views_left_out(d).empty()) << "the old views no longer fit";
  carry_views(before, order, d);
  EXPECT_TRUE(views_left_out(d).empty());
  const MshDocument back = to_document(parse_msh(format_document(d), "coarse"), "coarse");
  ASSERT_EQ(back.views.size(), 2u);
  EXPECT_EQ(back.views[0].values, d.views[0].values);
  EXPECT_EQ(back.views[1].values, d.views[1].values);
}

TEST(Fields, QuadsAndPointsFarOutsideTheOldMeshCostNoMoreThanItsGrid) {
  // A node of the old mesh moved 1e12 away gives its quads boxes over about 1e12 cells of the
  // old mesh's grid, and a node of the new mesh at 1e300 lies beyond any cell index: the grid
  // walked such boxes cell by cell (or converted the quotient to an integer out of range, which
  // the fuzzed .qlog restores hit). Both are transferred now, like any other.
  Pair p = coarsened();
  p.fine.raw_set_position(Node(0), Vec3(1e12, 0, 0));
  Node far_new;
  for (std::size_t i = 0; i < p.coarse.node_capacity() && !far_new.is_valid(); ++i) {
    const Node n(static_cast<std::uint32_t>(i));
    if (!p.coarse.is_deleted(n) && p.coarse.position(n).x() > 7 && p.coarse.position(n).x() < 9) far_new = n;
  }
  ASSERT_TRUE(far_new.is_valid());
  p.coarse.raw_set_position(far_new, Vec3(1e300, 5, 0));
  const MshView v = node_view(p.fine);
  TransferReport rep;
  const std::vector<MshView> out = transfer_views(p.fine, {v}, p.coarse, nullptr, &rep);
  ASSERT_EQ(out.size(), 1u);
  // Every node but the one at 1e300 carries the field (no old quad lies near it).
  const auto got = entries(out[0]);
  EXPECT_EQ(got.size() + 1, p.coarse.n_nodes());
  EXPECT_EQ(got.count(p.coarse.tag(far_new)), 0u);
  EXPECT_GT(rep.transferred, 0u);
}
