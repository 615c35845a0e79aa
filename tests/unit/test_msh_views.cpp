// Post-processing views ($NodeData, $ElementData, $ElementNodeData) and the sections quadlasso
// keeps as text: read from both formats, in the layout Gmsh writes when it appends a view to a
// mesh file (a second $MeshFormat, the mesh again, an $InterpolationScheme), written back the
// same, refused with a message naming the problem, and left out of a document's file once the
// mesh under them has changed.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "quadlasso/core/errors.h"
#include "quadlasso/io/msh_convert.h"
#include "quadlasso/io/msh_model.h"
#include "quadlasso/io/msh_reader.h"
#include "quadlasso/io/msh_writer.h"

namespace quadlasso {
namespace {

// Two quads on surface 1, a boundary line on curve 1 that is in two physical groups (so that msh
// 2.2 writes it twice), nodes 1..6.
MshFile two_quads() {
  MshFile f;
  f.physical_names = {{1, 1, "edge"}, {1, 2, "wall"}, {2, 3, "plate"}};
  MshEntity curve;
  curve.dim = 1;
  curve.tag = 1;
  curve.physicals = {1, 2};
  curve.box = {0, 0, 0, 2, 0, 0};
  MshEntity surface;
  surface.dim = 2;
  surface.tag = 1;
  surface.physicals = {3};
  surface.box = {0, 0, 0, 2, 1, 0};
  f.entities = {curve, surface};
  MshNodeBlock nodes;
  nodes.dim = 2;
  nodes.tag = 1;
  nodes.tags = {1, 2, 3, 4, 5, 6};
  nodes.xyz = {0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0};
  f.node_blocks = {nodes};
  MshElementBlock line;
  line.dim = 1;
  line.tag = 1;
  line.type = msh_line;
  line.tags = {1};
  line.nodes = {1, 2};
  MshElementBlock quads;
  quads.dim = 2;
  quads.tag = 1;
  quads.type = msh_quad;
  quads.tags = {2, 3};
  quads.nodes = {1, 2, 5, 4, 2, 3, 6, 5};
  f.element_blocks = {line, quads};
  return f;
}

std::string format(const MshFile& f, int version) {
  MshWriteOptions o;
  o.version_major = version;
  return format_msh(f, o);
}

const char* format_line(int version) { return version == 2 ? "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n" : "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n"; }

// The file's mesh sections (everything after its $MeshFormat).
std::string mesh_sections(const std::string& text) { return text.substr(text.find("$EndMeshFormat\n") + 15); }

const char* const kScheme = "$InterpolationScheme\n\"IS\"\n1\n3\n1\n1 1\n1\n$EndInterpolationScheme\n";

// The mesh as a document writes it (its boundary classified on curves and points), in a form
// that reads and writes back the same.
std::string document_mesh(int version) {
  const std::string once = format_document(to_document(two_quads(), "m.msh"), version);
  return format_document(to_document(parse_msh(once, "m.msh"), "m.msh"), version);
}

// What Gmsh appends for a two-step node view, an element view and an element-node view, each
// with the mesh again (PostProcessing.SaveMesh = 1), as quadlasso writes it.
std::string appended_file(int version) {
  const std::string mesh = document_mesh(version);
  std::string t = mesh;
  t += format_line(version) + mesh_sections(mesh) + kScheme;
  t += "$NodeData\n1\n\"temperature\"\n1\n0.5\n3\n0\n1\n6\n1 0.25\n2 0.5\n3 1\n4 2\n5 3.125\n6 -4\n$EndNodeData\n";
  t += "$NodeData\n1\n\"temperature\"\n1\n1\n3\n1\n1\n6\n1 1\n2 2\n3 3\n4 4\n5 5\n6 6\n$EndNodeData\n";
  t += format_line(version) + mesh_sections(mesh) + kScheme;
  // In msh 2.2 the line is written twice (lines 1 and 2) and the quads become lines 3 and 4.
  if (version == 2)
    t += "$ElementData\n2\n\"stress\"\n\"IS\"\n1\n0\n3\n0\n3\n4\n1 1 2 3\n2 1 2 3\n3 4 5 6\n4 7 8 9.5\n$EndElementData\n";
  else
    t += "$ElementData\n2\n\"stress\"\n\"IS\"\n1\n0\n3\n0\n3\n3\n1 1 2 3\n2 4 5 6\n3 7 8 9.5\n$EndElementData\n";
  t += format_line(version);
  if (version == 2)
    t += "$ElementNodeData\n1\n\"u\"\n1\n0\n4\n0\n1\n2\n0\n3 4 1 2 3 4\n4 4 5 6 7 8\n$EndElementNodeData\n";
  else
    t += "$ElementNodeData\n1\n\"u\"\n1\n0\n4\n0\n1\n2\n0\n2 4 1 2 3 4\n3 4 5 6 7 8\n$EndElementNodeData\n";
  t += "$Comments\nwritten by hand\n$EndComments\n";
  return t;
}

void expect_refused(const std::string& text, const std::string& needle) {
  try {
    parse_msh(text, "bad.msh");
    ADD_FAILURE() << "accepted a file with " << needle;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << "wanted: " << needle << "\ngot: " << e.what();
  }
}

TEST(MshViews, GmshsAppendedLayoutIsReadAndWrittenBackByteForByte) {
  for (int version : {4, 2}) {
    SCOPED_TRACE(version);
    const std::string text = appended_file(version);
    const MshFile f = parse_msh(text, "views.msh");
    ASSERT_EQ(f.views.size(), 4u);
    EXPECT_EQ(f.node_count(), 6u);
    EXPECT_EQ(f.element_count(), 3u);
    const MshView& t0 = f.views[0];
    EXPECT_EQ(t0.kind, MshView::Kind::node_data);
    EXPECT_EQ(t0.name(), "temperature");
    EXPECT_EQ(t0.real_tags, std::vector<double>{0.5});
    EXPECT_EQ(t0.int_tags, (std::vector<long long>{0, 1, 6}));
    EXPECT_EQ(t0.tags, (std::vector<std::size_t>{1, 2, 3, 4, 5, 6}));
    EXPECT_EQ(t0.values, (std::vector<double>{0.25, 0.5, 1, 2, 3.125, -4}));
    EXPECT_TRUE(t0.appended);
    EXPECT_TRUE(t0.appended_mesh);
    EXPECT_FALSE(f.views[1].appended);  // the second time step follows the first
    const MshView& stress = f.views[2];
    EXPECT_EQ(stress.kind, MshView::Kind::element_data);
    EXPECT_EQ(stress.string_tags, (std::vector<std::string>{"stress", "IS"}));
    EXPECT_EQ(stress.components, 3);
    // One entry for the repeated line of msh 2.2, where the quads are lines 3 and 4.
    const std::vector<std::size_t> quads = version == 2 ? std::vector<std::size_t>{3, 4} : std::vector<std::size_t>{2, 3};
    EXPECT_EQ(stress.tags, (std::vector<std::size_t>{1, quads[0], quads[1]}));
    EXPECT_EQ(stress.values, (std::vector<double>{1, 2, 3, 4, 5, 6, 7, 8, 9.5}));
    const MshView& u = f.views[3];
    EXPECT_EQ(u.kind, MshView::Kind::element_node_data);
    EXPECT_EQ(u.tags, quads);
    EXPECT_EQ(u.nodes_per_element, (std::vector<int>{4, 4}));
    EXPECT_TRUE(u.appended);
    EXPECT_FALSE(u.appended_mesh);
    ASSERT_EQ(f.raw_sections.size(), 3u);
    EXPECT_EQ(f.raw_sections[0].name, "$InterpolationScheme");
    EXPECT_EQ(f.raw_sections[0].view, 0);
    EXPECT_EQ(f.raw_sections[1].view, 2);
    EXPECT_EQ(f.raw_sections[2].name, "$Comments");
    EXPECT_EQ(f.raw_sections[2].view, 4);
    EXPECT_EQ(format(f, version), text);

    // Through a document: the same bytes while the mesh is unchanged.
    const MshDocument doc = to_document(f, "views.msh");
    EXPECT_EQ(doc.views.size(), 4u);
    EXPECT_TRUE(views_left_out(doc).empty());
    EXPECT_EQ(format_document(doc, version), text);
    // The mesh alone, as the coarsening log's fingerprints see it.
    EXPECT_EQ(format_document(doc, version, false), document_mesh(version));
  }
}

TEST(MshViews, MeshRepeatedByGmshWithItsOwnFormattingIsTheSameMesh) {
  const std::string mesh = format(two_quads(), 4);
  // Gmsh ends its lines with a space and prints 16 significant digits.
  std::string again = mesh_sections(mesh);
  std::string gmsh_style;
  for (char c : again) {
    if (c == '\n' && !gmsh_style.empty() && gmsh_style.back() != '\n' && gmsh_style.find('$', gmsh_style.rfind('\n') + 1) == std::string::npos)
      gmsh_style += ' ';
    gmsh_style += c;
  }
  const std::string text = mesh + format_line(4) + gmsh_style +
                           "$NodeData\n1\n\"T\"\n1\n0\n3\n0\n1\n1\n5 1\n$EndNodeData\n";
  const MshFile f = parse_msh(text, "gmsh.msh");
  ASSERT_EQ(f.views.size(), 1u);
  EXPECT_TRUE(f.views[0].appended_mesh);
  // Written back, the repeated mesh is quadlasso's own text.
  EXPECT_EQ(format(f, 4), mesh + format_line(4) + mesh_sections(mesh) + "$NodeData\n1\n\"T\"\n1\n0\n3\n0\n1\n1\n5 1\n$EndNodeData\n");

  // 16 digits of a coordinate whose exact form has 17 are the same coordinate.
  MshFile g = two_quads();
  g.node_blocks[0].xyz[0] = 0.1 + 0.2;  // 0.30000000000000004
  const std::string exact = format(g, 4);
  std::string sixteen = mesh_sections(exact);
  const std::size_t p = sixteen.find("0.30000000000000004");
  ASSERT_NE(p, std::string::npos);
  sixteen.replace(p, 19, "0.3000000000000000");
  EXPECT_NO_THROW(parse_msh(exact + format_line(4) + sixteen + "$NodeData\n1\n\"T\"\n1\n0\n3\n0\n1\n1\n5 1\n$EndNodeData\n", "g.msh"));
  // A coordinate that is really elsewhere is another mesh.
  sixteen.replace(p, 18, "0.3000000000001000");
  expect_refused(exact + format_line(4) + sixteen + "$NodeData\n1\n\"T\"\n1\n0\n3\n0\n1\n1\n5 1\n$EndNodeData\n",
                 "the $Nodes section after the $MeshFormat at line");
}

TEST(MshViews, BadViewsAndAppendedPartsAreRefusedNamingTheProblem) {
  const std::string mesh = format(two_quads(), 4);
  const auto view = [](const std::string& body) { return "$NodeData\n" + body + "$EndNodeData\n"; };
  expect_refused(mesh + view("1\n\"T\"\n1\n0\n3\n0\n1\n1\n9 1\n"), "view \"T\" ($NodeData number 1) has a value for node 9, which is not in $Nodes");
  expect_refused(mesh + view("1\n\"T\"\n1\n0\n3\n0\n1\n2\n1 1\n1 2\n"), "has two values for node 1");
  expect_refused(mesh + view("1\n\"T\"\n1\n0\n2\n0\n1\n"), "has 2 integer tags; a view needs 3");
  expect_refused(mesh + view("1\n\"T\"\n1\n0\n3\n0\n0\n1\n1 1\n"), "has 0 components per value");
  expect_refused(mesh + view("1\n\"T\"\n1\n0\n3\n0\n1\n99999999999\n1 1\n"), "more than the remaining");
  expect_refused(mesh + view("1\n\"T\"\n1\n0\n3\n0\n1\n2\n1 1\n"), "expected a node tag in $NodeData, found '$EndNodeData'");
  expect_refused(mesh + view("1\nT\n1\n0\n3\n0\n1\n1\n1 1\n"), "expected a quoted string tag");
  expect_refused(mesh + view("1\n\"T\"\n1\n0\n3\n0\n1\n1\n1 nan\n"), "not a finite number");
  expect_refused(mesh + "$ElementData\n1\n\"S\"\n1\n0\n3\n0\n1\n1\n7 1\n$EndElementData\n",
                 "has a value for element 7, which is not in $Elements");
  expect_refused(mesh + "$ElementNodeData\n1\n\"S\"\n1\n0\n3\n0\n1\n1\n2 3 1 2 3\n$EndElementNodeData\n",
                 "gives element 2 values at 3 nodes, but it has 4");
  expect_refused(mesh + "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n" + view("1\n\"T\"\n1\n0\n3\n0\n1\n1\n1 1\n"),
                 "a second $MeshFormat says version 2.2, the first 4.1");
  expect_refused(mesh + format_line(4), "starts an appended part with no view after it");
  expect_refused(mesh + format_line(4) + format_line(4) + view("1\n\"T\"\n1\n0\n3\n0\n1\n1\n1 1\n"), "with no view after it");
  MshFile other = two_quads();
  other.node_blocks[0].xyz[1] = 0.5;
  expect_refused(mesh + format_line(4) + mesh_sections(format(other, 4)) + view("1\n\"T\"\n1\n0\n3\n0\n1\n1\n1 1\n"),
                 "the $Nodes section after the $MeshFormat at line 39 differs from the first one (node 1)");
  other = two_quads();
  other.element_blocks[1].nodes[0] = 3;
  expect_refused(mesh + format_line(4) + mesh_sections(format(other, 4)) + view("1\n\"T\"\n1\n0\n3\n0\n1\n1\n1 1\n"),
                 "differs from the first one (element 2)");
  expect_refused(mesh + format_line(4) + mesh_sections(mesh) + mesh_sections(mesh), "a second $PhysicalNames section after the $MeshFormat");
  expect_refused(mesh + "$Comments\nno end\n", "the '$Comments' section has no '$EndComments'");

  // msh 2.2: the repeated line of an element must carry the element's values.
  const std::string mesh22 = format(two_quads(), 2);
  expect_refused(mesh22 + "$ElementData\n1\n\"S\"\n1\n0\n3\n0\n1\n2\n1 1\n2 5\n$EndElementData\n",
                 "gives element 1 and its repeated line 2 (msh 2.2, one line per physical group) different values");
  const MshFile ok = parse_msh(mesh22 + "$ElementData\n1\n\"S\"\n1\n0\n3\n0\n1\n2\n1 1\n2 1\n$EndElementData\n", "ok.msh");
  ASSERT_EQ(ok.views.size(), 1u);
  EXPECT_EQ(ok.views[0].tags, std::vector<std::size_t>{1});
}

TEST(MshViews, ADocumentLeavesOutTheViewsWhoseMeshHasChanged) {
  const MshFile f = parse_msh(appended_file(4), "views.msh");
  MshDocument doc = to_document(f, "views.msh");
  // Move node 5: the node views are over it, the element views over quads that use it.
  for (std::size_t i = 0; i < doc.mesh.node_capacity(); ++i) {
    const Node v(static_cast<std::uint32_t>(i));
    if (doc.mesh.tag(v) == 5) doc.mesh.raw_set_position(v, Vec3(1.5, 1, 0));
  }
  const std::vector<std::string> why = views_left_out(doc);
  ASSERT_EQ(why.size(), 2u);
  EXPECT_EQ(why[0], "view \"temperature\" ($NodeData) is left out: its node 5 has moved");
  EXPECT_EQ(why[1], "view \"temperature\" ($NodeData) is left out: its node 5 has moved");
  std::vector<std::string> left_out;
  const MshFile out = to_msh(doc, &left_out);
  EXPECT_EQ(left_out, why);
  ASSERT_EQ(out.views.size(), 2u);
  EXPECT_EQ(out.views[0].name(), "stress");
  // The interpolation scheme before the first view now comes before the first view written.
  ASSERT_EQ(out.raw_sections.size(), 3u);
  EXPECT_EQ(out.raw_sections[0].view, 0);
  EXPECT_EQ(out.raw_sections[1].view, 0);
  EXPECT_EQ(out.raw_sections[2].view, 2);
  EXPECT_NO_THROW(parse_msh(format(out, 4), "out.msh"));

  // A quad that loses a node: the element views over it are left out.
  MshDocument doc2 = to_document(f, "views.msh");
  std::size_t quad_tag_3 = 0;
  for (std::size_t i = 0; i < doc2.mesh.quad_capacity(); ++i)
    if (doc2.mesh.tag(Quad(static_cast<std::uint32_t>(i))) == 3) quad_tag_3 = i;
  doc2.mesh.raw_set_quad_deleted(Quad(static_cast<std::uint32_t>(quad_tag_3)), true);
  const std::vector<std::string> why2 = views_left_out(doc2);
  ASSERT_EQ(why2.size(), 2u);
  EXPECT_EQ(why2[0], "view \"stress\" ($ElementData) is left out: its element 3 is no longer in the mesh");
  EXPECT_EQ(why2[1], "view \"u\" ($ElementNodeData) is left out: its element 3 is no longer in the mesh");
}

}  // namespace
}  // namespace quadlasso
