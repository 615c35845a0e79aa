// Curved surfaces and 3-D shells end to end: the quarter cylinder panel and the spherical cap
// closed by a disk (geo/cylinder-panel.geo, geo/capped-sphere.geo), meshed by `quadlasso mesh`
// through the per-surface fallback, coarsened in 3-D regions with and without --geo, measured
// against the exact surfaces, and restored byte for byte.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "integration/invariants.h"
#include "integration/support.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/io/msh_convert.h"

using namespace quadlasso;
using namespace quadlasso::test;

namespace {

// The exact surfaces: the closest point and the unit normal (outward) of the surface a quad lies
// on, by model and surface tag.
struct Exact {
  std::function<Vec3(int surface, const Vec3& p)> closest;
  std::function<Vec3(int surface, const Vec3& p)> normal;
};

Exact cylinder() {
  return {[](int, const Vec3& p) {
            const double r = std::hypot(p.x(), p.y());
            return Vec3(p.x() / r, p.y() / r, p.z());
          },
          [](int, const Vec3& p) { return Vec3(p.x(), p.y(), 0).normalized(); }};
}

Exact capped_sphere() {  // surface 1: the unit sphere; surface 2: the plane z = 1/2
  return {[](int s, const Vec3& p) { return s == 2 ? Vec3(p.x(), p.y(), 0.5) : Vec3(p.normalized()); },
          [](int s, const Vec3& p) { return s == 2 ? Vec3(0, 0, -1) : Vec3(p.normalized()); }};
}

// The surfaces a node lies on: its own, or every surface of the quads around it (curve nodes).
double distance_from_exact(const QuadMesh& m, Node v, const Exact& e) {
  std::vector<Quad> fan;
  m.quads_around(v, fan);
  double d = 0;
  for (Quad q : fan) d = std::max(d, (e.closest(m.surface(q), m.position(v)) - m.position(v)).norm());
  return d;
}

double max_distance_from_exact(const QuadMesh& m, const Exact& e) {
  double d = 0;
  for (std::size_t i = 0; i < m.node_capacity(); ++i) {
    const Node v(static_cast<std::uint32_t>(i));
    if (!m.is_deleted(v) && !m.is_isolated(v)) d = std::max(d, distance_from_exact(m, v, e));
  }
  return d;
}

// The chordal error of a mesh: how far its facets (a quad as two triangles, either diagonal) lie
// from the exact surface, sampled at the triangles' centroids and edge midpoints.
double chordal_error(const QuadMesh& m, const Exact& e) {
  double d = 0;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (m.is_deleted(q)) continue;
    const auto p = m.points(q);
    const int s = m.surface(q);
    auto at = [&](const Vec3& x) { d = std::max(d, (e.closest(s, x) - x).norm()); };
    for (int k = 0; k < 4; ++k) {
      at(0.5 * (p[k] + p[(k + 1) % 4]));
      at(0.5 * (p[k] + p[(k + 2) % 4]));
      at((p[k] + p[(k + 1) % 4] + p[(k + 2) % 4]) / 3.0);
    }
  }
  return d;
}

// The smallest corner scaled Jacobian of the mesh against the exact normal at each corner, with
// each surface's quads oriented as the mesh stores them (counter-clockwise about its normal): the
// exact normal is turned to agree with the first quad of the surface, and every corner of every
// quad is measured against it.
double min_sj_against_exact(const QuadMesh& m, const Exact& e) {
  std::map<int, double> sign;
  double worst = 2;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (m.is_deleted(q)) continue;
    const auto p = m.points(q);
    const int s = m.surface(q);
    if (!sign.count(s)) {
      const Vec3 c = m.centroid(q);
      sign[s] = (p[2] - p[0]).cross(p[3] - p[1]).dot(e.normal(s, c)) >= 0 ? 1.0 : -1.0;
    }
    for (int k = 0; k < 4; ++k) worst = std::min(worst, corner_scaled_jacobian(p, sign[s] * e.normal(s, p[k]), k));
  }
  return worst;
}

struct Case {
  const char* model;
  const char* region;
  Exact exact;
};

void coarsen_and_measure(const Case& c, bool with_geo) {
  SCOPED_TRACE(fmt::format("{} {} {}", c.model, c.region, with_geo ? "--geo" : "no --geo"));
  const std::string in = meshed(c.model);
  const std::string dir = scratch_dir("curved");
  std::vector<std::string> args{"coarsen", in, "-o", dir + "/c.msh", "--region", c.region, "--ratio", "0.5",
                                "--log", dir + "/c.qlog", "--report", dir + "/r.json", "-q"};
  if (with_geo) args.insert(args.end(), {"--geo", model(c.model)});
  const RunResult r = run_cli(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const MshDocument before = read_document(in), after = read_document(dir + "/c.msh");
  const std::set<std::size_t> region = region_tags(before, c.region);
  const nlohmann::json rep = nlohmann::json::parse(read_text(dir + "/r.json"));
  const auto removed = rep["removed"].get<std::size_t>();
  EXPECT_GE(static_cast<double>(removed), 0.4 * static_cast<double>(region.size()))
      << removed << " of " << region.size() << " region quads removed";
  EXPECT_TRUE(check_validity(after.mesh, after.build_problems).ok());
  // With --geo, curve nodes slide along the exact curve: off the input's polyline by up to its
  // chordal error (they are measured on the exact curve below, as on both surfaces they bound).
  InvariantOptions opt;
  if (with_geo) opt.curve_tolerance = chordal_error(before.mesh, c.exact);
  const InvariantReport inv = check_invariants(before, after, region, opt);
  EXPECT_TRUE(inv.ok()) << inv.text();
  // On the surface: the exact one with --geo, the input's facets (within their chordal error)
  // without.
  const double input_error = chordal_error(before.mesh, c.exact);
  const double off = max_distance_from_exact(after.mesh, c.exact);
  if (with_geo)
    EXPECT_LE(off, 1e-7);
  else
    EXPECT_LE(off, input_error) << "input chordal error " << input_error;
  EXPECT_GT(min_sj_against_exact(after.mesh, c.exact), 0.3);
  EXPECT_GE(summarize_quality(after.mesh).min_scaled_jacobian, 0.3);
  // Restore is exact.
  const RunResult back = run_cli({"restore", dir + "/c.msh", "--log", dir + "/c.qlog", "-o", dir + "/back.msh", "-q"});
  ASSERT_EQ(back.exit_code, 0) << back.err;
  EXPECT_TRUE(read_text(dir + "/back.msh") == read_text(in));
}

const Case kCylinderBox{"cylinder-panel.geo", "box:0,0,0.5,1.1,1.1,1.5", cylinder()};
const Case kSphereBall{"capped-sphere.geo", "ball:0,0,1,0.6", capped_sphere()};
const Case kSphereAcrossTheCircle{"capped-sphere.geo", "ball:0.866,0,0.5,0.5", capped_sphere()};

}  // namespace

TEST(Curved, MeshingFallsBackPerSurfaceAndSaysWhich) {
  const std::string dir = scratch_dir("curved-mesh");
  const RunResult r = run_cli({"mesh", model("capped-sphere.geo"), "-o", dir + "/s.msh"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("surface 1: frontal + blossom + all-quad subdivision (refused blossom full-quad: Full-quad "
                       "recombination not ready yet for periodic surfaces)"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("surface 2: frontal + blossom + all-quad subdivision"), std::string::npos) << r.out;
  const MshDocument doc = read_document(dir + "/s.msh");
  EXPECT_TRUE(check_validity(doc.mesh, doc.build_problems).ok());
  // Gmsh puts the nodes on the exact surfaces; a closed shell of quads has V = F + 2.
  EXPECT_LE(max_distance_from_exact(doc.mesh, capped_sphere()), 1e-12);
  EXPECT_EQ(doc.mesh.n_nodes(), doc.mesh.n_quads() + 2);
  EXPECT_FALSE(doc.mesh.surface_info(1).planar);
  EXPECT_TRUE(doc.mesh.surface_info(2).planar);
}

TEST(Curved, CylinderPanelInA3DBoxWithGeo) { coarsen_and_measure(kCylinderBox, true); }
TEST(Curved, CylinderPanelInA3DBoxWithoutGeo) { coarsen_and_measure(kCylinderBox, false); }
TEST(Curved, SphericalCapInABallWithGeo) { coarsen_and_measure(kSphereBall, true); }
TEST(Curved, SphericalCapInABallWithoutGeo) { coarsen_and_measure(kSphereBall, false); }
TEST(Curved, ShellAcrossTheCurveBetweenItsFacesWithGeo) { coarsen_and_measure(kSphereAcrossTheCircle, true); }

TEST(Curved, AMeshOffTheModelsCurvedSurfaceIsRefused) {
  // The panel's mesh with one interior node pushed 1 % off the cylinder.
  const std::string dir = scratch_dir("curved-wrong");
  MshDocument doc = read_document(meshed("cylinder-panel.geo"));
  Node moved;
  for (std::size_t i = 0; i < doc.mesh.node_capacity() && !moved.is_valid(); ++i)
    if (doc.mesh.classification(Node(static_cast<std::uint32_t>(i))).dim == GeomDim::surface) moved = Node(static_cast<std::uint32_t>(i));
  ASSERT_TRUE(moved.is_valid());
  const Vec3 p = doc.mesh.position(moved);
  doc.mesh.raw_set_position(moved, Vec3(1.01 * p.x(), 1.01 * p.y(), p.z()));
  write_document(dir + "/off.msh", doc);
  const RunResult r = run_cli({"coarsen", dir + "/off.msh", "-o", dir + "/c.msh", "--region", kCylinderBox.region, "--geo",
                               model("cylinder-panel.geo"), "-q"});
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find(fmt::format("node {} of {}/off.msh lies 0.01 away from surface 1", doc.mesh.tag(moved), dir)),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(exists(dir + "/c.msh"));
}
