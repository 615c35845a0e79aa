// Views end to end with Gmsh itself: a mesh made by `quadlasso mesh`, views appended to it by
// Gmsh's API the way a solver script does (`gmsh::view::write(tag, file, true)`: a second
// $MeshFormat and the whole mesh again before each view), read by quadlasso, written back,
// read by Gmsh again; coarsening keeps the views over the part of the mesh it did not change,
// leaves out the others with a warning, and restore gives back the original file.

#include <gmsh.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "integration/support.h"
#include "integration/workflow_support.h"
#include "quadlasso/io/msh_convert.h"
#include "quadlasso/io/msh_reader.h"

using namespace quadlasso;
using namespace quadlasso::test;

namespace {

struct GmshView {
  std::string name, type;
  std::vector<std::size_t> tags;
  std::vector<std::vector<double>> data;
};

// Appends to `path`, through Gmsh: a node view over every node (two time steps), a node view over
// the nodes with x < 1 only, and an element view over every quad.
void append_views_with_gmsh(const std::string& path, int version) {
  gmsh::initialize();
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::open(path);
  const std::string model = [] {
    std::string m;
    gmsh::model::getCurrent(m);
    return m;
  }();
  std::vector<std::size_t> nodes;
  std::vector<double> xyz, uvw;
  gmsh::model::mesh::getNodes(nodes, xyz, uvw);
  std::vector<std::vector<double>> all, left;
  std::vector<std::size_t> left_tags;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    all.push_back({xyz[3 * i] * xyz[3 * i + 1] + 1.0 / 3});
    if (xyz[3 * i] < 1) {
      left_tags.push_back(nodes[i]);
      left.push_back({xyz[3 * i + 1] / 7});
    }
  }
  std::vector<std::size_t> quads, quad_nodes;
  gmsh::model::mesh::getElementsByType(3, quads, quad_nodes);
  std::vector<std::vector<double>> per_quad;
  for (std::size_t q : quads) per_quad.push_back({static_cast<double>(q) / 3, 1.0, -2.5});
  gmsh::option::setNumber("Mesh.MshFileVersion", version == 2 ? 2.2 : 4.1);
  const int a = gmsh::view::add("pressure");
  gmsh::view::addModelData(a, 0, model, "NodeData", nodes, all, 0.5);
  gmsh::view::addModelData(a, 1, model, "NodeData", nodes, all, 1.5);
  const int b = gmsh::view::add("left part");
  gmsh::view::addModelData(b, 0, model, "NodeData", left_tags, left);
  const int c = gmsh::view::add("stress");
  gmsh::view::addModelData(c, 0, model, "ElementData", quads, per_quad, 0, 3);
  for (int v : {a, b, c}) gmsh::view::write(v, path, true);
  gmsh::finalize();
}

std::vector<GmshView> views_as_gmsh_reads_them(const std::string& path) {
  gmsh::initialize();
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::open(path);
  std::vector<int> tags;
  gmsh::view::getTags(tags);
  std::vector<GmshView> out;
  for (int t : tags) {
    int steps = 0;
    double n = 0;
    gmsh::option::getNumber("View[" + std::to_string(gmsh::view::getIndex(t)) + "].NbTimeStep", n);
    steps = static_cast<int>(n);
    for (int s = 0; s < steps; ++s) {
      GmshView v;
      gmsh::option::getString("View[" + std::to_string(gmsh::view::getIndex(t)) + "].Name", v.name);
      double time = 0;
      int components = 0;
      gmsh::view::getModelData(t, s, v.type, v.tags, v.data, time, components);
      out.push_back(std::move(v));
    }
  }
  gmsh::finalize();
  return out;
}

void expect_same_views(const std::vector<GmshView>& a, const std::vector<GmshView>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].name, b[i].name);
    EXPECT_EQ(a[i].type, b[i].type);
    EXPECT_EQ(a[i].tags, b[i].tags);
    EXPECT_EQ(a[i].data, b[i].data) << a[i].name;
  }
}

}  // namespace

TEST(Views, AppendedByGmshAreReadWrittenBackAndReadByGmshAgain) {
  const std::string dir = scratch_dir("views-gmsh");
  const std::string in = dir + "/with-views.msh";
  RunResult r = run_cli({"mesh", model("plate-hole.geo"), "-o", in, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  append_views_with_gmsh(in, 4);
  const std::string text = read_text(in);
  ASSERT_NE(text.find("$MeshFormat", 20), std::string::npos) << "Gmsh did not append the mesh again";
  r = run_cli({"check", in});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  const MshDocument doc = read_document(in);
  ASSERT_EQ(doc.views.size(), 4u);
  EXPECT_TRUE(doc.views[0].appended);
  EXPECT_TRUE(doc.views[0].appended_mesh);
  EXPECT_FALSE(doc.views[1].appended);  // the second time step
  EXPECT_EQ(doc.views[2].name(), "left part");
  EXPECT_EQ(doc.views[3].components, 3);
  EXPECT_FALSE(doc.raw_sections.empty());  // Gmsh's $InterpolationScheme sections
  const std::vector<GmshView> gmsh_sees = views_as_gmsh_reads_them(in);
  ASSERT_EQ(gmsh_sees.size(), 4u);

  // quadlasso's text of it, in both formats, reads back to the same bytes, and Gmsh sees the same
  // views in it.
  for (int version : {4, 2}) {
    SCOPED_TRACE(version);
    const std::string ours = dir + "/ours" + std::to_string(version) + ".msh";
    write_document(ours, doc, version);
    EXPECT_EQ(format_document(read_document(ours), version), read_text(ours));
    expect_same_views(gmsh_sees, views_as_gmsh_reads_them(ours));
  }
}

// Gmsh numbers the nodes of a msh 2.2 file its own way when it writes one, also when it appends
// the mesh again before a view (whose tags then follow that numbering): reading the file, Gmsh
// takes the later mesh, while the elements before it used the first numbering. quadlasso reads
// one mesh a file and refuses the file, naming the difference.
TEST(Views, AMsh22MeshThatGmshNumbersOtherwiseWhenItAppendsIsRefused) {
  const std::string dir = scratch_dir("views-renumbered");
  const std::string in = dir + "/ours22.msh";
  RunResult r = run_cli({"mesh", model("plate-hole.geo"), "-o", in, "--format", "msh22", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  append_views_with_gmsh(in, 2);
  r = run_cli({"check", in});
  EXPECT_EQ(r.exit_code, 4);
  EXPECT_NE(r.err.find("section after the $MeshFormat at line"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("differs from the first one"), std::string::npos) << r.err;
}

TEST(Views, CoarseningCarriesTheViewsAndRestoreGivesThemBack) {
  const std::string dir = scratch_dir("views-coarsen");
  const std::string in = dir + "/with-views.msh", out = dir + "/c.msh", log = dir + "/c.qlog", back = dir + "/back.msh";
  RunResult r = run_cli({"mesh", model("plate-hole.geo"), "-o", in, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  append_views_with_gmsh(in, 4);
  r = run_cli({"coarsen", in, "-o", out, "--region", "box:2.2,0,4,2", "--log", log});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Every view travels with the mesh (fields/transfer.h), in its layout; none is left out.
  EXPECT_EQ(r.err.find("is left out"), std::string::npos) << r.err;
  const MshDocument c = read_document(out);
  const MshDocument original = read_document(in);
  ASSERT_EQ(c.views.size(), original.views.size());
  for (std::size_t i = 0; i < c.views.size(); ++i) {
    EXPECT_EQ(c.views[i].name(), original.views[i].name());
    EXPECT_EQ(c.views[i].appended_mesh, original.views[i].appended_mesh);
  }
  EXPECT_EQ(c.views[2].name(), "left part");
  EXPECT_EQ(c.views[2].values, original.views[2].values) << "the view over x < 1, where nothing changed, is kept as it was";

  r = run_cli({"restore", out, "--log", log, "-o", back});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The original, views and raw sections included (as quadlasso writes it).
  EXPECT_EQ(read_text(back), format_document(original));
}
