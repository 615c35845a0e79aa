// Fields through coarsen and restore, on the plate with a hole: node data u = x + 2y and element
// data, in the mesh file and appended after a second $MeshFormat as Gmsh appends views. After
// coarsening every node carries u within 1e-9 of x + 2y and every quad its element value
// (unchanged ones bit for bit, the integral kept); a restore gives the original file back byte
// for byte, views included; a region restore gives the original values back where it restores
// and keeps the coarsened ones elsewhere, and its rest log restores the original byte for byte;
// a view that changed since coarsening is carried over by a restore instead.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>

#include <fmt/format.h>

#include "integration/support.h"
#include "quadlasso/io/msh_convert.h"

using namespace quadlasso;
using namespace quadlasso::test;

namespace {

double u_of(const Vec3& p) { return p.x() + 2 * p.y(); }
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The plate's mesh with node data "u" = x + 2y and element data "e" on every quad (the cell's u
// at its centroid plus a pattern by tag), in the file or appended.
std::string plate_with_views(bool appended) {
  MshDocument d = read_document(meshed("plate-hole.geo"));
  MshView u;
  u.kind = MshView::Kind::node_data;
  u.string_tags = {"u"};
  u.real_tags = {0.0};
  u.int_tags = {0, 1, 0};
  MshView e;
  e.kind = MshView::Kind::element_data;
  e.string_tags = {"e"};
  e.real_tags = {0.0};
  e.int_tags = {0, 1, 0};
  std::map<std::size_t, double> nodes, quads;
  for (std::size_t i = 0; i < d.mesh.node_capacity(); ++i) {
    const Node n(static_cast<std::uint32_t>(i));
    nodes[d.mesh.tag(n)] = u_of(d.mesh.position(n));
  }
  for (std::size_t i = 0; i < d.mesh.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    quads[d.mesh.tag(q)] = u_of(d.mesh.centroid(q)) + 0.125 * static_cast<double>(d.mesh.tag(q) % 5);
  }
  for (const auto& [t, x] : nodes) {
    u.tags.push_back(t);
    u.values.push_back(x);
  }
  for (const auto& [t, x] : quads) {
    e.tags.push_back(t);
    e.values.push_back(x);
  }
  u.appended = e.appended = appended;
  u.appended_mesh = e.appended_mesh = appended;
  const std::string text = [&] {
    MshDocument w = d;
    w.views = {u, e};
    w.view_basis.clear();
    return format_document(w);
  }();
  return text;
}

const MshView& view(const MshDocument& d, const std::string& name) {
  for (const MshView& v : d.views)
    if (v.name() == name) return v;
  static const MshView none;
  ADD_FAILURE() << "no view " << name;
  return none;
}
std::map<std::size_t, double> values(const MshView& v) {
  std::map<std::size_t, double> out;
  for (std::size_t i = 0; i < v.tags.size() && i < v.values.size(); ++i) out[v.tags[i]] = v.values[i];
  return out;
}

void ok(const RunResult& r) { ASSERT_EQ(r.exit_code, 0) << r.err; }

void check_plate(bool appended) {
  SCOPED_TRACE(appended ? "views appended after a second $MeshFormat" : "views in the mesh file");
  const std::string dir = scratch_dir(appended ? "fields-appended" : "fields");
  const std::string in = dir + "/plate.msh";
  write_text(in, plate_with_views(appended));
  const MshDocument orig = read_document(in);
  ASSERT_EQ(orig.views.size(), 2u);
  EXPECT_EQ(orig.views[0].appended, appended);
  const RunResult c = run_cli({"coarsen", in, "-o", dir + "/c.msh", "--region", "box:0,0,4,2", "--ratio", "0.4", "--log",
                               dir + "/c.qlog"});
  ok(c);
  EXPECT_EQ(c.err.find("left out"), std::string::npos) << "a view was left out: " << c.err;
  const MshDocument coarse = read_document(dir + "/c.msh");
  ASSERT_EQ(coarse.views.size(), 2u);
  EXPECT_EQ(coarse.views[0].appended, appended);
  const auto u0 = values(view(orig, "u")), e0 = values(view(orig, "e"));
  const auto u1 = values(view(coarse, "u")), e1 = values(view(coarse, "e"));
  // Every node carries u within 1e-9 of x + 2y; unchanged nodes bit for bit.
  ASSERT_EQ(u1.size(), coarse.mesh.n_nodes());
  std::map<std::size_t, Vec3> orig_pos;
  for (std::size_t i = 0; i < orig.mesh.node_capacity(); ++i) orig_pos[orig.mesh.tag(Node(static_cast<std::uint32_t>(i)))] = orig.mesh.position(Node(static_cast<std::uint32_t>(i)));
  std::size_t moved = 0;
  for (std::size_t i = 0; i < coarse.mesh.node_capacity(); ++i) {
    const Node n(static_cast<std::uint32_t>(i));
    const std::size_t t = coarse.mesh.tag(n);
    const Vec3 p = coarse.mesh.position(n);
    EXPECT_NEAR(u1.at(t), u_of(p), 1e-9) << "node " << t;
    auto o = orig_pos.find(t);
    if (o != orig_pos.end() && o->second == p) {
      EXPECT_TRUE(same_bits(u1.at(t), u0.at(t))) << "unchanged node " << t;
    } else {
      ++moved;
    }
  }
  EXPECT_GT(moved, 100u);
  // Every quad carries its element value; the integral is kept (the hole's polyline stays).
  ASSERT_EQ(e1.size(), coarse.mesh.n_quads());
  double before = 0, after = 0;
  for (std::size_t i = 0; i < orig.mesh.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    before += orig.mesh.area(q) * e0.at(orig.mesh.tag(q));
  }
  for (std::size_t i = 0; i < coarse.mesh.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    after += coarse.mesh.area(q) * e1.at(coarse.mesh.tag(q));
  }
  EXPECT_NEAR(after, before, 1e-10 * std::abs(before));

  // The whole restore: the original file, byte for byte, views included.
  ok(run_cli({"restore", dir + "/c.msh", "--log", dir + "/c.qlog", "-o", dir + "/r.msh", "-q"}));
  EXPECT_TRUE(read_text(dir + "/r.msh") == read_text(in)) << "the restored file differs from the original";

  // A region restore round the hole: original values where it restores, coarsened ones kept
  // elsewhere; its rest log gives the original back byte for byte.
  ok(run_cli({"restore", dir + "/c.msh", "--log", dir + "/c.qlog", "--region", "disk:1.3,1.1,0.9", "-o", dir + "/p.msh",
              "--log-out", dir + "/p.qlog", "-q"}));
  const MshDocument partly = read_document(dir + "/p.msh");
  const auto u2 = values(view(partly, "u"));
  ASSERT_EQ(u2.size(), partly.mesh.n_nodes());
  std::map<std::size_t, Vec3> coarse_pos;
  for (std::size_t i = 0; i < coarse.mesh.node_capacity(); ++i)
    coarse_pos[coarse.mesh.tag(Node(static_cast<std::uint32_t>(i)))] = coarse.mesh.position(Node(static_cast<std::uint32_t>(i)));
  std::size_t original = 0, kept = 0;
  for (std::size_t i = 0; i < partly.mesh.node_capacity(); ++i) {
    const Node n(static_cast<std::uint32_t>(i));
    const std::size_t t = partly.mesh.tag(n);
    const Vec3 p = partly.mesh.position(n);
    EXPECT_NEAR(u2.at(t), u_of(p), 1e-9);
    auto o = orig_pos.find(t);
    if (o != orig_pos.end() && o->second == p) {
      EXPECT_TRUE(same_bits(u2.at(t), u0.at(t))) << "node " << t << " is back but its value is not";
      ++original;
    } else if (auto cp = coarse_pos.find(t); cp != coarse_pos.end() && cp->second == p) {
      EXPECT_TRUE(same_bits(u2.at(t), u1.at(t))) << "node " << t << " kept its place but not its value";
      ++kept;
    }
  }
  EXPECT_GT(original, u1.size() / 2);
  EXPECT_GT(kept, 0u);
  ok(run_cli({"restore", dir + "/p.msh", "--log", dir + "/p.qlog", "-o", dir + "/r2.msh", "-q"}));
  EXPECT_TRUE(read_text(dir + "/r2.msh") == read_text(in)) << "the rest log does not restore the original";
}

}  // namespace

TEST(Fields, NodeAndElementDataTravelThroughCoarsenAndRestore) { check_plate(false); }

TEST(Fields, AppendedViewsTravelThroughCoarsenAndRestore) { check_plate(true); }

TEST(Fields, AViewChangedSinceCoarseningIsCarriedOverByTheRestore) {
  // A solver writes a new field on the coarsened mesh (here: u again, as 3u): restoring carries
  // it over to the restored mesh (interpolated, so still 3 (x + 2y)) instead of giving the old
  // values back; the mesh is the original all the same.
  const std::string dir = scratch_dir("fields-changed");
  const std::string in = dir + "/plate.msh";
  write_text(in, plate_with_views(false));
  ok(run_cli({"coarsen", in, "-o", dir + "/c.msh", "--region", "box:0,0,4,2", "--ratio", "0.4", "--log", dir + "/c.qlog", "-q"}));
  MshDocument coarse = read_document(dir + "/c.msh");
  for (MshView& v : coarse.views)
    if (v.name() == "u")
      for (double& x : v.values) x *= 3;
  write_text(dir + "/c3.msh", format_document(coarse));
  ok(run_cli({"restore", dir + "/c3.msh", "--log", dir + "/c.qlog", "-o", dir + "/r.msh", "-q"}));
  const MshDocument r = read_document(dir + "/r.msh");
  const MshDocument orig = read_document(in);
  EXPECT_TRUE(format_document(r, 4, false) == format_document(orig, 4, false)) << "the mesh is not the original";
  const auto u = values(view(r, "u"));
  ASSERT_EQ(u.size(), r.mesh.n_nodes());
  for (std::size_t i = 0; i < r.mesh.node_capacity(); ++i) {
    const Node n(static_cast<std::uint32_t>(i));
    EXPECT_NEAR(u.at(r.mesh.tag(n)), 3 * u_of(r.mesh.position(n)), 1e-9);
  }
}
