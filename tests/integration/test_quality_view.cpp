// `coarsen --quality-view`: the scaled Jacobian of every quad appended to the output as an
// $ElementData view, which Gmsh reads and lists as a post-processing view. The writer's
// $ElementData in both formats, its refusals, and the reader reading it again.

#include <gmsh.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>

#include "integration/support.h"
#include "integration/workflow_support.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/io/msh_convert.h"
#include "quadlasso/io/msh_reader.h"
#include "quadlasso/io/msh_writer.h"

using namespace quadlasso;
using namespace quadlasso::test;

namespace {

// One quad and one boundary line on a curve that is in two physical groups: in msh 2.2 the line
// is written twice and every element is renumbered.
MshFile one_quad_file() {
  MshFile f;
  f.physical_names = {{1, 1, "edge"}, {1, 2, "wall"}, {2, 3, "plate"}};
  MshEntity curve;
  curve.dim = 1;
  curve.tag = 1;
  curve.physicals = {1, 2};
  MshEntity surface;
  surface.dim = 2;
  surface.tag = 1;
  surface.physicals = {3};
  surface.box = {0, 0, 0, 1, 1, 0};
  curve.box = {0, 0, 0, 1, 0, 0};
  f.entities = {curve, surface};
  MshNodeBlock nodes;
  nodes.dim = 2;
  nodes.tag = 1;
  nodes.tags = {1, 2, 3, 4};
  nodes.xyz = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  f.node_blocks = {nodes};
  MshElementBlock line;
  line.dim = 1;
  line.tag = 1;
  line.type = msh_line;
  line.tags = {10};
  line.nodes = {1, 2};
  MshElementBlock quad;
  quad.dim = 2;
  quad.tag = 1;
  quad.type = msh_quad;
  quad.tags = {20};
  quad.nodes = {1, 2, 3, 4};
  f.element_blocks = {line, quad};
  MshView view;
  view.kind = MshView::Kind::element_data;
  view.string_tags = {"scaled Jacobian"};
  view.real_tags = {0};
  view.int_tags = {0, 1, 2};
  view.tags = {10, 20};
  view.values = {0.25, 0.75};
  f.views = {view};
  return f;
}

std::string format(const MshFile& f, int version) {
  MshWriteOptions o;
  o.version_major = version;
  return format_msh(f, o);
}

std::string tail_from(const std::string& text, const std::string& marker) {
  const std::size_t at = text.find(marker);
  return at == std::string::npos ? std::string() : text.substr(at);
}

}  // namespace

TEST(QualityView, WriterAppendsElementDataAfterTheElements) {
  MshFile f = one_quad_file();
  f.element_blocks[0].tags = {10};
  f.entities[0].physicals = {1};  // no repeats: the elements keep their tags in both formats
  for (int version : {4, 2}) {
    SCOPED_TRACE(version);
    const std::string text = format(f, version);
    EXPECT_EQ(tail_from(text, "$EndElements\n"),
              "$EndElements\n$ElementData\n1\n\"scaled Jacobian\"\n1\n0\n3\n0\n1\n2\n10 0.25\n20 0.75\n$EndElementData\n");
    // Read back, the view is read and written again the same.
    const MshFile back = parse_msh(text, "view.msh");
    ASSERT_EQ(back.views.size(), 1u);
    EXPECT_EQ(back.views[0].tags, f.views[0].tags);
    EXPECT_EQ(back.views[0].values, f.views[0].values);
    EXPECT_EQ(format(back, version), text);
  }
}

TEST(QualityView, RepeatedElementsOfMsh22GetTheirValueOnEveryLine) {
  const std::string text = format(one_quad_file(), 2);
  // The line is in two groups: lines 1 and 2; the quad is line 3.
  EXPECT_NE(text.find("$Elements\n3\n1 1 2 1 1 1 2\n2 1 2 2 1 1 2\n3 3 2 3 1 1 2 3 4\n$EndElements\n"), std::string::npos) << text;
  EXPECT_EQ(tail_from(text, "$ElementData"),
            "$ElementData\n1\n\"scaled Jacobian\"\n1\n0\n3\n0\n1\n3\n1 0.25\n2 0.25\n3 0.75\n$EndElementData\n");
  // msh 4.1 has no repeats.
  EXPECT_EQ(tail_from(format(one_quad_file(), 4), "$ElementData"),
            "$ElementData\n1\n\"scaled Jacobian\"\n1\n0\n3\n0\n1\n2\n10 0.25\n20 0.75\n$EndElementData\n");
}

TEST(QualityView, WriterRefusesAViewItCannotWriteFaithfully) {
  const auto expect_refused = [](MshFile f, const std::string& needle) {
    for (int version : {4, 2}) {
      try {
        format(f, version);
        ADD_FAILURE() << "accepted a view with " << needle;
      } catch (const OutputError& e) {
        EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      }
    }
  };
  MshFile f = one_quad_file();
  f.views[0].tags[1] = 99;
  expect_refused(f, "element 99, which the mesh does not have");
  f = one_quad_file();
  f.views[0].values.pop_back();
  expect_refused(f, "2 entries needing 2 values but has 1");
  f = one_quad_file();
  f.views[0].values[0] = std::numeric_limits<double>::quiet_NaN();
  expect_refused(f, "not a finite number");
  f = one_quad_file();
  f.views[0].tags[1] = 10;
  expect_refused(f, "two values for element 10");
  f = one_quad_file();
  f.views[0].string_tags[0] = "say \"hi\"";
  expect_refused(f, "double quote");
  f = one_quad_file();
  f.views[0].int_tags = {0, 1};
  expect_refused(f, "2 integer tags");
}

// The real thing: a coarsened mesh with the view, opened by Gmsh (the library, as the GUI
// would, and the gmsh program's own check), in both formats.
TEST(QualityView, GmshReadsTheScaledJacobianOfEveryQuad) {
  const std::string dir = scratch_dir("quality-view");
  for (const char* format_name : {"msh41", "msh22"}) {
    SCOPED_TRACE(format_name);
    const std::string out = dir + "/" + format_name + ".msh";
    const RunResult r = run_cli({"coarsen", meshed("plate-hole.geo"), "-o", out, "--region", "box:2.2,0,4,2", "--format",
                                 format_name, "--quality-view", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const MshDocument doc = read_document(out);
    std::map<std::size_t, double> sj;  // quad tag -> scaled Jacobian
    for (std::size_t i = 0; i < doc.mesh.quad_capacity(); ++i) {
      const Quad q(static_cast<std::uint32_t>(i));
      if (!doc.mesh.is_deleted(q)) sj[doc.mesh.tag(q)] = scaled_jacobian(doc.mesh, q);
    }

    gmsh::initialize();
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::open(out);
    std::vector<int> views;
    gmsh::view::getTags(views);
    ASSERT_EQ(views.size(), 1u);
    std::string name;
    gmsh::option::getString("View[0].Name", name);
    std::string type;
    std::vector<std::size_t> tags;
    std::vector<std::vector<double>> data;
    double time = -1;
    int components = 0;
    gmsh::view::getModelData(views[0], 0, type, tags, data, time, components);
    gmsh::finalize();

    EXPECT_EQ(name, "scaled Jacobian");
    EXPECT_EQ(type, "ElementData");
    EXPECT_EQ(components, 1);
    EXPECT_EQ(time, 0.0);
    ASSERT_EQ(tags.size(), sj.size());
    for (std::size_t i = 0; i < tags.size(); ++i) {
      ASSERT_TRUE(sj.count(tags[i])) << "Gmsh has a value for element " << tags[i] << ", which is no quad";
      ASSERT_EQ(data[i].size(), 1u);
      EXPECT_DOUBLE_EQ(data[i][0], sj[tags[i]]) << "quad " << tags[i];
    }

    const RunResult check = run_program({"gmsh", "-check", out});
    EXPECT_EQ(check.exit_code, 0) << check.out << check.err;
    EXPECT_EQ(check.out.find("Error"), std::string::npos) << check.out;
    EXPECT_EQ(check.err.find("Error"), std::string::npos) << check.err;
  }
}

TEST(QualityView, IsNotPartOfTheLogAndLeftOutOfTheRestoredMesh) {
  const std::string dir = scratch_dir("quality-view-log");
  const std::string input = meshed("disk.geo");
  const std::string out = dir + "/c.msh", log = dir + "/c.qlog", plain = dir + "/plain.msh";
  RunResult r = run_cli({"coarsen", input, "-o", out, "--region", "disk:0,0,0.3", "--quality-view", "--log", log, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_cli({"coarsen", input, "-o", plain, "--region", "disk:0,0,0.3", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string text = read_text(out), without = read_text(plain);
  EXPECT_EQ(without.find("$ElementData"), std::string::npos);
  // The same mesh, then the view.
  ASSERT_EQ(text.substr(0, without.size()), without);
  EXPECT_EQ(text.compare(without.size(), 13, "$ElementData\n"), 0);
  EXPECT_EQ(read_msh(out).views.size(), 1u);
  EXPECT_EQ(format_document(read_document(out)), text);
  EXPECT_EQ(format_document(read_document(out), 4, false), without);

  // The view was made for the coarsened mesh: the restored one leaves it out, and says so.
  const std::string back = dir + "/back.msh";
  r = run_cli({"restore", out, "--log", log, "-o", back});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_text(back), read_text(input));
  EXPECT_NE(r.err.find("view \"scaled Jacobian\" ($ElementData) is left out: its element"), std::string::npos) << r.err;
}
