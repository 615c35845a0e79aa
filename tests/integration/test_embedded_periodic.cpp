// Meshes Gmsh makes that need more than a plain boundary: curves and points embedded in a
// surface (geo/embedded.geo: a spline and three points inside a square), and periodic
// boundaries (geo/periodic-channel.geo: the outlet is the inlet translated by 3). Meshed by
// `quadlasso mesh`, coarsened across the curve and against the periodic boundary, restored.

#include <gmsh.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "integration/support.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/io/msh_convert.h"
#include "quadlasso/io/msh_reader.h"

using namespace quadlasso;
using namespace quadlasso::test;

namespace {

constexpr int kSpline = 5;

nlohmann::json report_of(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

struct CurveChain {
  std::size_t lines = 0;
  bool all_quad_edges = true;
  bool one_chain = false;  // connected, two ends, no node on more than two lines
  std::set<std::size_t> node_tags;
  std::vector<Vec3> nodes;
};

// The line elements of `curve`: are they quad edges, do they make one open chain?
CurveChain chain_of(const MshDocument& doc, int curve) {
  const QuadMesh& m = doc.mesh;
  CurveChain c;
  std::map<std::uint32_t, int> degree;
  std::map<std::uint32_t, std::vector<std::uint32_t>> next;
  for (std::size_t i = 0; i < m.line_capacity(); ++i) {
    const Line l(static_cast<std::uint32_t>(i));
    if (m.is_deleted(l) || m.curve(l) != curve) continue;
    ++c.lines;
    const auto [a, b] = m.line_nodes(l);
    c.all_quad_edges = c.all_quad_edges && (m.find_half_edge(a, b).is_valid() || m.find_half_edge(b, a).is_valid());
    ++degree[a.idx()];
    ++degree[b.idx()];
    next[a.idx()].push_back(b.idx());
    next[b.idx()].push_back(a.idx());
  }
  std::vector<std::uint32_t> ends;
  bool branching = false;
  for (auto& [v, d] : degree) {
    if (d == 1) ends.push_back(v);
    branching = branching || d > 2;
    c.node_tags.insert(m.tag(Node(v)));
    c.nodes.push_back(m.position(Node(v)));
  }
  if (ends.size() == 2 && !branching) {
    // Walk from one end: every node must be reached.
    std::set<std::uint32_t> seen{ends[0]};
    std::uint32_t at = ends[0];
    for (bool moved = true; moved;) {
      moved = false;
      for (std::uint32_t w : next[at])
        if (!seen.count(w)) {
          seen.insert(w);
          at = w;
          moved = true;
          break;
        }
    }
    c.one_chain = seen.size() == degree.size() && at == ends[1];
  }
  return c;
}

// Largest distance of `points` from curve `curve` of the .geo model, by Gmsh's closest point.
double distance_from_curve(const std::string& geo, int curve, const std::vector<Vec3>& points) {
  gmsh::initialize();
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::open(geo);
  double worst = 0;
  for (const Vec3& p : points) {
    std::vector<double> closest, u;
    gmsh::model::getClosestPoint(1, curve, {p.x(), p.y(), p.z()}, closest, u);
    worst = std::max(worst, (Vec3(closest[0], closest[1], closest[2]) - p).norm());
  }
  gmsh::finalize();
  return worst;
}

// The nodes classified on model point `point`.
std::vector<Vec3> nodes_on_point(const MshDocument& doc, int point) {
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < doc.mesh.node_capacity(); ++i) {
    const Node v(static_cast<std::uint32_t>(i));
    const NodeClass& c = doc.mesh.classification(v);
    if (!doc.mesh.is_deleted(v) && c.dim == GeomDim::point && c.entity == point) out.push_back(doc.mesh.position(v));
  }
  return out;
}

}  // namespace

TEST(Embedded, MeshedByQuadlassoTheCurveIsAChainOfQuadEdgesOnTheSpline) {
  const std::string geo = model("embedded.geo");
  const RunResult r = run_cli({"mesh", geo, "-o", scratch_dir("embedded-mesh") + "/m.msh"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Gmsh's subdivision left the spline's lines whole; reading split them, with a note.
  EXPECT_NE(r.err.find("line elements of curve 5 were not quad edges"), std::string::npos) << r.err;
  const MshDocument doc = read_document(meshed("embedded.geo"));
  EXPECT_TRUE(check_validity(doc.mesh, doc.build_problems).ok());
  EXPECT_TRUE(doc.warnings.empty()) << doc.warnings.front();  // quadlasso's own file needs no repair
  const CurveChain c = chain_of(doc, kSpline);
  EXPECT_GT(c.lines, 40u);
  EXPECT_TRUE(c.all_quad_edges);
  EXPECT_TRUE(c.one_chain);
  EXPECT_LT(distance_from_curve(geo, kSpline, c.nodes), 1e-7);
}

TEST(Embedded, ARegionAcrossTheCurveCoarsensAndKeepsCurvePointsAndTheRestore) {
  const std::string geo = model("embedded.geo");
  const std::string in = meshed("embedded.geo");
  const std::string dir = scratch_dir("embedded-coarsen");
  const std::string out = dir + "/c.msh", log = dir + "/c.qlog", rep = dir + "/r.json", back = dir + "/back.msh";
  const MshDocument before = read_document(in);
  const CurveChain c0 = chain_of(before, kSpline);
  // The box holds most of the spline and one of the embedded points, (1, 1.5).
  RunResult r = run_cli({"coarsen", in, "-o", out, "--region", "box:0.4,0.4,1.6,1.6", "--ratio", "0.5", "--geo", geo,
                         "--log", log, "--report", rep, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = report_of(rep);
  const double before_q = j["region_before"], after_q = j["region_after"];
  EXPECT_LE(after_q, 0.7 * before_q) << "region " << before_q << " -> " << after_q;

  const MshDocument doc = read_document(out);
  EXPECT_TRUE(check_validity(doc.mesh, doc.build_problems).ok());
  const CurveChain c = chain_of(doc, kSpline);
  EXPECT_TRUE(c.all_quad_edges);
  EXPECT_TRUE(c.one_chain);
  EXPECT_LT(c.lines, c0.lines) << "no lasso crossed the curve";
  EXPECT_LT(distance_from_curve(geo, kSpline, c.nodes), 1e-7);
  // The embedded points: each one node, at its exact coordinates.
  const std::map<int, Vec3> points = {{9, Vec3(0.5, 1.6, 0)}, {10, Vec3(1.5, 0.4, 0)}, {11, Vec3(1.0, 1.5, 0)}};
  for (const auto& [p, at] : points) {
    const std::vector<Vec3> on = nodes_on_point(doc, p);
    ASSERT_EQ(on.size(), 1u) << "point " << p;
    EXPECT_EQ(std::memcmp(on[0].data(), at.data(), 3 * sizeof(double)), 0) << "point " << p;
  }
  // The spline's end points too.
  EXPECT_EQ(nodes_on_point(doc, 5), nodes_on_point(before, 5));
  EXPECT_EQ(nodes_on_point(doc, 8), nodes_on_point(before, 8));

  r = run_cli({"restore", out, "--log", log, "-o", back, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_text(back), read_text(in));
}

TEST(Embedded, AFileGmshWroteIsRepairedOnReadingAndCoarsensWithItsModel) {
  // Gmsh's own file: the lines of the spline span two quad edges each.
  const std::string geo = model("embedded.geo");
  const std::string dir = scratch_dir("embedded-gmsh");
  const std::string raw = dir + "/gmsh.msh", out = dir + "/c.msh";
  gmsh::initialize();
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::option::setNumber("General.NumThreads", 1);
  gmsh::option::setNumber("Mesh.Algorithm", 8);
  gmsh::option::setNumber("Mesh.CrossFieldClosestPoint", 0);
  gmsh::option::setNumber("Mesh.RecombineAll", 1);
  gmsh::option::setNumber("Mesh.RecombinationAlgorithm", 3);
  gmsh::open(geo);
  gmsh::model::mesh::generate(2);
  gmsh::write(raw);
  gmsh::finalize();
  RunResult r = run_cli({"check", raw});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("were not quad edges (Gmsh's full-quad subdivision leaves the lines of embedded curves whole)"),
            std::string::npos)
      << r.err;
  const MshDocument doc = read_document(raw);
  EXPECT_TRUE(chain_of(doc, kSpline).all_quad_edges);
  EXPECT_FALSE(doc.nodes_put_on_curves.empty());
  // With the model, the nodes put on the curve go onto it exactly before coarsening.
  r = run_cli({"coarsen", raw, "-o", out, "--region", "box:0.4,0.4,1.6,1.6", "--ratio", "0.4", "--geo", geo, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const CurveChain c = chain_of(read_document(out), kSpline);
  EXPECT_TRUE(c.one_chain);
  EXPECT_LT(distance_from_curve(geo, kSpline, c.nodes), 1e-7);
}

TEST(Periodic, RegionsInTheMiddleAndAtThePeriodicBoundaryCoarsenAndThePairsStillMap) {
  const std::string geo = model("periodic-channel.geo");
  const std::string in = meshed("periodic-channel.geo");
  const MshDocument original = read_document(in);
  ASSERT_EQ(original.header.periodic.size(), 3u);  // the curve and its two end points
  const MshPeriodic* curve = nullptr;
  for (const MshPeriodic& p : original.header.periodic)
    if (p.dim == 1) curve = &p;
  ASSERT_NE(curve, nullptr);
  EXPECT_EQ(curve->tag, 2);
  EXPECT_EQ(curve->master, 4);
  const std::size_t pairs = curve->nodes.size() / 2;
  EXPECT_GT(pairs, 10u);

  const std::string dir = scratch_dir("periodic");
  int run = 0;
  for (const char* region : {"box:0.9,0,2.1,1", "box:0,0,0.6,1+box:2.4,0,3,1"}) {
    SCOPED_TRACE(region);
    const std::string tag = std::to_string(++run);
    const std::string out = dir + "/c" + tag + ".msh", log = dir + "/c" + tag + ".qlog", rep = dir + "/r" + tag + ".json",
                      back = dir + "/back" + tag + ".msh";
    RunResult r = run_cli({"coarsen", in, "-o", out, "--region", region, "--ratio", "0.5", "--geo", geo, "--log", log,
                           "--report", rep, "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json j = report_of(rep);
    const double before_q = j["region_before"], after_q = j["region_after"];
    EXPECT_LE(after_q, 0.7 * before_q) << "region " << before_q << " -> " << after_q;

    // Every pair still maps by the translation, and every periodic node is where it was.
    const MshDocument doc = read_document(out);
    EXPECT_TRUE(check_validity(doc.mesh, doc.build_problems).ok());
    std::map<std::size_t, Vec3> at;
    for (std::size_t i = 0; i < doc.mesh.node_capacity(); ++i) {
      const Node v(static_cast<std::uint32_t>(i));
      if (!doc.mesh.is_deleted(v)) at[doc.mesh.tag(v)] = doc.mesh.position(v);
    }
    ASSERT_EQ(doc.header.periodic.size(), 3u);
    for (const MshPeriodic& p : doc.header.periodic)
      for (std::size_t k = 0; k + 1 < p.nodes.size(); k += 2) {
        ASSERT_TRUE(at.count(p.nodes[k]) && at.count(p.nodes[k + 1]));
        EXPECT_LT((at[p.nodes[k]] - at[p.nodes[k + 1]] - Vec3(3, 0, 0)).norm(), 1e-9 * 3) << "pair " << p.nodes[k];
      }
    const std::set<std::size_t> periodic_nodes(curve->nodes.begin(), curve->nodes.end());
    for (std::size_t i = 0; i < original.mesh.node_capacity(); ++i) {
      const Node v(static_cast<std::uint32_t>(i));
      const std::size_t t = original.mesh.tag(v);
      if (periodic_nodes.count(t)) {
        EXPECT_EQ(at[t], original.mesh.position(v)) << "node " << t;
      }
    }

    // Gmsh reads the section back.
    gmsh::initialize();
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::open(out);
    int master = 0;
    std::vector<std::size_t> nodes, master_nodes;
    std::vector<double> affine;
    gmsh::model::mesh::getPeriodicNodes(1, 2, master, nodes, master_nodes, affine);
    gmsh::finalize();
    EXPECT_EQ(master, 4);
    EXPECT_EQ(nodes.size(), pairs);
    ASSERT_EQ(affine.size(), 16u);
    EXPECT_EQ(affine[3], 3.0);

    r = run_cli({"restore", out, "--log", log, "-o", back, "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(read_text(back), read_text(in));
  }
}
