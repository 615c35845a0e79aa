// Tests of the .msh reader and writer (formats 4.1 and 2.2, ASCII): exact content of small
// hand-written files, exact round trips, Gmsh's 2.2 convention of one line per physical group,
// and the error paths (every bad input is an InputError naming the file and the line).

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "quadlasso/core/errors.h"
#include "quadlasso/io/msh_convert.h"
#include "quadlasso/io/msh_model.h"
#include "quadlasso/io/msh_reader.h"
#include "quadlasso/io/msh_writer.h"

namespace quadlasso {
namespace {

// Written exactly as the writer writes, so formatting it back must give the same bytes.
// A point entity with a physical and one without, a curve with two line elements and a
// physical name, a surface with two quads and a physical name; the curve and the surface carry
// parametric coordinates.
const char* const kSmall41 =
    "$MeshFormat\n"               // 1
    "4.1 0 8\n"                   // 2
    "$EndMeshFormat\n"            // 3
    "$PhysicalNames\n"            // 4
    "2\n"                         // 5
    "1 5 \"bottom edge\"\n"       // 6
    "2 10 \"plate\"\n"            // 7
    "$EndPhysicalNames\n"         // 8
    "$Entities\n"                 // 9
    "2 1 1 0\n"                   // 10
    "1 0 0 0 0\n"                 // 11
    "2 2 0 0 1 7\n"               // 12
    "1 0 0 0 2 0 0 1 5 2 1 -2\n"  // 13
    "1 0 0 0 2 1 0 1 10 1 1\n"    // 14
    "$EndEntities\n"              // 15
    "$Nodes\n"                    // 16
    "4 6 1 6\n"                   // 17
    "0 1 0 1\n"                   // 18
    "1\n"                         // 19
    "0 0 0\n"                     // 20
    "0 2 0 1\n"                   // 21
    "3\n"                         // 22
    "2 0 0\n"                     // 23
    "1 1 1 1\n"                   // 24
    "2\n"                         // 25
    "1 0 0 0.5\n"                 // 26
    "2 1 1 3\n"                   // 27
    "4\n"                         // 28
    "5\n"                         // 29
    "6\n"                         // 30
    "0 1 0 0 1\n"                 // 31
    "1 1 0 0.5 1\n"               // 32
    "2 1 0 1 1\n"                 // 33
    "$EndNodes\n"                 // 34
    "$Elements\n"                 // 35
    "3 5 1 20\n"                  // 36
    "0 2 15 1\n"                  // 37
    "20 3\n"                      // 38
    "1 1 1 2\n"                   // 39
    "1 1 2\n"                     // 40
    "2 2 3\n"                     // 41
    "2 1 3 2\n"                   // 42
    "10 1 2 5 4\n"                // 43
    "11 2 3 6 5\n"                // 44
    "$EndElements\n";             // 45

// The same mesh as Gmsh writes it in 2.2 with the surface in two physical groups (10 and 20):
// every quad on two consecutive lines, numbered 1, 2, 3, ... as written.
const char* const kGmsh22 =
    "$MeshFormat\n"          // 1
    "2.2 0 8\n"              // 2
    "$EndMeshFormat\n"       // 3
    "$PhysicalNames\n"       // 4
    "3\n"                    // 5
    "1 5 \"bottom edge\"\n"  // 6
    "2 10 \"plate\"\n"       // 7
    "2 20 \"steel\"\n"       // 8
    "$EndPhysicalNames\n"    // 9
    "$Nodes\n"               // 10
    "6\n"                    // 11
    "1 0 0 0\n"              // 12
    "2 1 0 0\n"              // 13
    "3 2 0 0\n"              // 14
    "4 0 1 0\n"              // 15
    "5 1 1 0\n"              // 16
    "6 2 1 0\n"              // 17
    "$EndNodes\n"            // 18
    "$Elements\n"            // 19
    "7\n"                    // 20
    "1 15 2 0 2 3\n"         // 21
    "2 1 2 5 1 1 2\n"        // 22
    "3 1 2 5 1 2 3\n"        // 23
    "4 3 2 10 1 1 2 5 4\n"   // 24
    "5 3 2 20 1 1 2 5 4\n"   // 25
    "6 3 2 10 1 2 3 6 5\n"   // 26
    "7 3 2 20 1 2 3 6 5\n"   // 27
    "$EndElements\n";        // 28

std::uint64_t bits(double x) {
  std::uint64_t b = 0;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

void expect_same_doubles(const std::vector<double>& a, const std::vector<double>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(bits(a[i]), bits(b[i])) << what << " [" << i << "]";
}

// Field by field, doubles bit for bit.
void expect_same(const MshFile& a, const MshFile& b) {
  EXPECT_EQ(a.version_major, b.version_major);
  EXPECT_EQ(a.version_minor, b.version_minor);
  ASSERT_EQ(a.physical_names.size(), b.physical_names.size());
  for (std::size_t i = 0; i < a.physical_names.size(); ++i) {
    EXPECT_EQ(a.physical_names[i].dim, b.physical_names[i].dim);
    EXPECT_EQ(a.physical_names[i].tag, b.physical_names[i].tag);
    EXPECT_EQ(a.physical_names[i].name, b.physical_names[i].name);
  }
  ASSERT_EQ(a.entities.size(), b.entities.size());
  for (std::size_t i = 0; i < a.entities.size(); ++i) {
    EXPECT_EQ(a.entities[i].dim, b.entities[i].dim);
    EXPECT_EQ(a.entities[i].tag, b.entities[i].tag);
    for (std::size_t k = 0; k < 6; ++k) EXPECT_EQ(bits(a.entities[i].box[k]), bits(b.entities[i].box[k]));
    EXPECT_EQ(a.entities[i].physicals, b.entities[i].physicals);
    EXPECT_EQ(a.entities[i].bounding, b.entities[i].bounding);
  }
  ASSERT_EQ(a.node_blocks.size(), b.node_blocks.size());
  for (std::size_t i = 0; i < a.node_blocks.size(); ++i) {
    EXPECT_EQ(a.node_blocks[i].dim, b.node_blocks[i].dim);
    EXPECT_EQ(a.node_blocks[i].tag, b.node_blocks[i].tag);
    EXPECT_EQ(a.node_blocks[i].parametric, b.node_blocks[i].parametric);
    EXPECT_EQ(a.node_blocks[i].tags, b.node_blocks[i].tags);
    expect_same_doubles(a.node_blocks[i].xyz, b.node_blocks[i].xyz, "xyz");
    expect_same_doubles(a.node_blocks[i].uvw, b.node_blocks[i].uvw, "uvw");
  }
  ASSERT_EQ(a.element_blocks.size(), b.element_blocks.size());
  for (std::size_t i = 0; i < a.element_blocks.size(); ++i) {
    EXPECT_EQ(a.element_blocks[i].dim, b.element_blocks[i].dim);
    EXPECT_EQ(a.element_blocks[i].tag, b.element_blocks[i].tag);
    EXPECT_EQ(a.element_blocks[i].type, b.element_blocks[i].type);
    EXPECT_EQ(a.element_blocks[i].tags, b.element_blocks[i].tags);
    EXPECT_EQ(a.element_blocks[i].nodes, b.element_blocks[i].nodes);
  }
  ASSERT_EQ(a.raw_sections.size(), b.raw_sections.size());
  for (std::size_t i = 0; i < a.raw_sections.size(); ++i) {
    EXPECT_EQ(a.raw_sections[i].name, b.raw_sections[i].name);
    EXPECT_EQ(a.raw_sections[i].view, b.raw_sections[i].view);
    EXPECT_EQ(a.raw_sections[i].after, b.raw_sections[i].after);
  }
  EXPECT_EQ(a.views.size(), b.views.size());
}

MshWriteOptions as22() {
  MshWriteOptions o;
  o.version_major = 2;
  return o;
}

// `text` with its line `line` (1-based) replaced.
std::string with_line(const std::string& text, int line, const std::string& replacement) {
  std::istringstream in(text);
  std::string out, l;
  for (int i = 1; std::getline(in, l); ++i) out += (i == line ? replacement : l) + "\n";
  return out;
}

// The first `lines` lines of `text`.
std::string first_lines(const std::string& text, int lines) {
  std::size_t at = 0;
  for (int i = 0; i < lines; ++i) at = text.find('\n', at) + 1;
  return text.substr(0, at);
}

struct Failure {
  std::string message;
  ExitCode code = ExitCode::ok;
  bool input_error = false;
};

Failure parse_failure(const std::string& text) {
  Failure f;
  try {
    parse_msh(text, "mesh.msh");
  } catch (const InputError& e) {
    f.message = e.what();
    f.code = e.code();
    f.input_error = true;
  }
  return f;
}

// Checks that parsing fails with an InputError (input_format) whose one-line message names the
// file and `line` and contains `needle`.
void expect_parse_error(const std::string& text, int line, const std::string& needle) {
  const Failure f = parse_failure(text);
  ASSERT_TRUE(f.input_error) << "no InputError; expected line " << line << " \"" << needle << "\"";
  EXPECT_EQ(f.code, ExitCode::input_format) << f.message;
  EXPECT_EQ(f.message.rfind("mesh.msh:" + std::to_string(line) + ": ", 0), 0u) << f.message;
  EXPECT_NE(f.message.find(needle), std::string::npos) << f.message;
  EXPECT_EQ(f.message.find('\n'), std::string::npos) << f.message;
}

// Parsing either succeeds or throws InputError; nothing else may escape.
void expect_parses_or_input_error(const std::string& text) {
  try {
    parse_msh(text, "fuzz.msh");
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("fuzz.msh:", 0), 0u) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_EQ(e.code(), ExitCode::input_format);
  }
}

std::filesystem::path scratch_dir() {
  static int counter = 0;
  const std::filesystem::path p = std::filesystem::temp_directory_path() /
                                  ("quadlasso-msh-io-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::filesystem::create_directories(p);
  return p;
}

// ---------------------------------------------------------------------------------------------

TEST(MshModel, ElementTypeTable) {
  const int types[] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 15, 16};
  const int nodes[] = {2, 3, 4, 4, 8, 6, 5, 3, 6, 9, 10, 1, 8};
  const int dims[] = {1, 2, 2, 3, 3, 3, 3, 1, 2, 2, 3, 0, 2};
  for (std::size_t i = 0; i < std::size(types); ++i) {
    EXPECT_EQ(msh_nodes_per_element(types[i]), nodes[i]) << types[i];
    EXPECT_EQ(msh_element_dim(types[i]), dims[i]) << types[i];
  }
  EXPECT_EQ(msh_nodes_per_element(0), 0);
  EXPECT_EQ(msh_nodes_per_element(34), 0);  // polygons: variable node count
  EXPECT_EQ(msh_nodes_per_element(1000), 0);
  EXPECT_EQ(msh_element_dim(-3), -1);
  EXPECT_EQ(msh_element_name(msh_quad), "4-node quadrangle");
  EXPECT_EQ(msh_element_name(msh_triangle), "3-node triangle");
  EXPECT_EQ(msh_element_name(msh_point), "point");
  EXPECT_NE(msh_element_name(200).find("200"), std::string::npos);
}

TEST(MshModel, CountsAndEntityLookup) {
  const MshFile f = parse_msh(kSmall41, "small.msh");
  EXPECT_EQ(f.node_count(), 6u);
  EXPECT_EQ(f.element_count(), 5u);
  ASSERT_NE(f.find_entity(2, 1), nullptr);
  EXPECT_EQ(f.find_entity(2, 1)->physicals, std::vector<int>{10});
  EXPECT_EQ(f.find_entity(3, 1), nullptr);
  EXPECT_EQ(f.find_entity(0, 3), nullptr);
  EXPECT_FALSE(f.from_msh22());
}

TEST(MshRead41, SmallFileExactContent) {
  const MshFile f = parse_msh(kSmall41, "small.msh");
  EXPECT_EQ(f.version_major, 4);
  EXPECT_EQ(f.version_minor, 1);
  ASSERT_EQ(f.physical_names.size(), 2u);
  EXPECT_EQ(f.physical_names[0].dim, 1);
  EXPECT_EQ(f.physical_names[0].tag, 5);
  EXPECT_EQ(f.physical_names[0].name, "bottom edge");
  EXPECT_EQ(f.physical_names[1].dim, 2);
  EXPECT_EQ(f.physical_names[1].tag, 10);
  EXPECT_EQ(f.physical_names[1].name, "plate");

  ASSERT_EQ(f.entities.size(), 4u);
  const MshEntity& p2 = f.entities[1];
  EXPECT_EQ(p2.dim, 0);
  EXPECT_EQ(p2.tag, 2);
  EXPECT_EQ(p2.box, (std::array<double, 6>{2, 0, 0, 2, 0, 0}));
  EXPECT_EQ(p2.physicals, std::vector<int>{7});
  EXPECT_TRUE(p2.bounding.empty());
  EXPECT_TRUE(f.entities[0].physicals.empty());
  const MshEntity& c1 = f.entities[2];
  EXPECT_EQ(c1.dim, 1);
  EXPECT_EQ(c1.tag, 1);
  EXPECT_EQ(c1.box, (std::array<double, 6>{0, 0, 0, 2, 0, 0}));
  EXPECT_EQ(c1.physicals, std::vector<int>{5});
  EXPECT_EQ(c1.bounding, (std::vector<int>{1, -2}));
  const MshEntity& s1 = f.entities[3];
  EXPECT_EQ(s1.dim, 2);
  EXPECT_EQ(s1.box, (std::array<double, 6>{0, 0, 0, 2, 1, 0}));
  EXPECT_EQ(s1.physicals, std::vector<int>{10});
  EXPECT_EQ(s1.bounding, std::vector<int>{1});

  ASSERT_EQ(f.node_blocks.size(), 4u);
  EXPECT_EQ(f.node_blocks[1].dim, 0);
  EXPECT_EQ(f.node_blocks[1].tag, 2);
  EXPECT_FALSE(f.node_blocks[1].parametric);
  EXPECT_EQ(f.node_blocks[1].tags, std::vector<std::size_t>{3});
  EXPECT_EQ(f.node_blocks[1].xyz, (std::vector<double>{2, 0, 0}));
  EXPECT_TRUE(f.node_blocks[1].uvw.empty());
  const MshNodeBlock& curve = f.node_blocks[2];
  EXPECT_EQ(curve.dim, 1);
  EXPECT_TRUE(curve.parametric);
  EXPECT_EQ(curve.tags, std::vector<std::size_t>{2});
  EXPECT_EQ(curve.xyz, (std::vector<double>{1, 0, 0}));
  EXPECT_EQ(curve.uvw, std::vector<double>{0.5});
  const MshNodeBlock& surf = f.node_blocks[3];
  EXPECT_EQ(surf.dim, 2);
  EXPECT_EQ(surf.tag, 1);
  EXPECT_TRUE(surf.parametric);
  EXPECT_EQ(surf.tags, (std::vector<std::size_t>{4, 5, 6}));
  EXPECT_EQ(surf.xyz, (std::vector<double>{0, 1, 0, 1, 1, 0, 2, 1, 0}));
  EXPECT_EQ(surf.uvw, (std::vector<double>{0, 1, 0.5, 1, 1, 1}));

  ASSERT_EQ(f.element_blocks.size(), 3u);
  EXPECT_EQ(f.element_blocks[0].type, msh_point);
  EXPECT_EQ(f.element_blocks[0].dim, 0);
  EXPECT_EQ(f.element_blocks[0].tag, 2);
  EXPECT_EQ(f.element_blocks[0].tags, std::vector<std::size_t>{20});
  EXPECT_EQ(f.element_blocks[0].nodes, std::vector<std::size_t>{3});
  const MshElementBlock& lines = f.element_blocks[1];
  EXPECT_EQ(lines.dim, 1);
  EXPECT_EQ(lines.tag, 1);
  EXPECT_EQ(lines.type, msh_line);
  EXPECT_EQ(lines.tags, (std::vector<std::size_t>{1, 2}));
  EXPECT_EQ(lines.nodes, (std::vector<std::size_t>{1, 2, 2, 3}));
  const MshElementBlock& quads = f.element_blocks[2];
  EXPECT_EQ(quads.dim, 2);
  EXPECT_EQ(quads.type, msh_quad);
  EXPECT_EQ(quads.tags, (std::vector<std::size_t>{10, 11}));
  EXPECT_EQ(quads.nodes, (std::vector<std::size_t>{1, 2, 5, 4, 2, 3, 6, 5}));
  EXPECT_TRUE(f.raw_sections.empty());
  EXPECT_TRUE(f.views.empty());
}

TEST(MshRead41, WindowsLineEndingsAndExtraSpacesReadTheSame) {
  std::string crlf;
  for (char c : std::string(kSmall41)) {
    if (c == '\n') crlf += "  \r";
    crlf += c;
  }
  expect_same(parse_msh(crlf, "crlf.msh"), parse_msh(kSmall41, "small.msh"));
}

TEST(MshRead41, ViewsAreReadAndOtherSectionsKeptAsText) {
  const std::string text = std::string(kSmall41) +
                           "$NodeData\n1\n\"quality\"\n1\n0\n3\n0\n1\n1\n4 0.5\n$EndNodeData\n"  // 46..56
                           "$Comments\nfree text with $EndComment inside\n$EndComments\n"        // 57..59
                           "$SomethingNew\n1 2 3\n$EndSomethingNew\n";                           // 60..62
  const MshFile f = parse_msh(text, "mesh.msh");
  ASSERT_EQ(f.views.size(), 1u);
  EXPECT_EQ(f.views[0].name(), "quality");
  EXPECT_EQ(f.views[0].tags, std::vector<std::size_t>{4});
  EXPECT_EQ(f.views[0].values, std::vector<double>{0.5});
  ASSERT_EQ(f.raw_sections.size(), 2u);
  EXPECT_EQ(f.raw_sections[0].name, "$Comments");
  EXPECT_EQ(f.raw_sections[0].body, "\nfree text with $EndComment inside\n");
  EXPECT_EQ(f.raw_sections[0].view, 1);
  EXPECT_EQ(f.raw_sections[1].name, "$SomethingNew");
  EXPECT_EQ(f.raw_sections[1].body, "\n1 2 3\n");
  EXPECT_EQ(f.element_count(), 5u);
  // Line numbers stay right after sections kept as text.
  expect_parse_error(text + "oops\n", 63, "expected a section header");
}

TEST(MshRead41, FileWithoutMeshIsEmpty) {
  const MshFile f = parse_msh("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n", "empty.msh");
  EXPECT_EQ(f.node_count(), 0u);
  EXPECT_EQ(f.element_count(), 0u);
  EXPECT_TRUE(f.entities.empty());
}

TEST(MshRead41, NumbersInAnyValidSpelling) {
  // Leading '+', exponents, and a subnormal all read as a C reader would read them.
  const std::string text = with_line(kSmall41, 20, "+0.0e+0 -0 4.9406564584124654e-324");
  const MshFile f = parse_msh(text, "mesh.msh");
  const std::vector<double>& xyz = f.node_blocks[0].xyz;
  EXPECT_EQ(bits(xyz[0]), bits(0.0));
  EXPECT_EQ(bits(xyz[1]), bits(-0.0));
  EXPECT_EQ(xyz[2], std::numeric_limits<double>::denorm_min());
  // Below the smallest subnormal: zero, keeping the sign.
  const MshFile g = parse_msh(with_line(kSmall41, 20, "1e-400 -0.000001e-320 7"), "mesh.msh");
  EXPECT_EQ(bits(g.node_blocks[0].xyz[0]), bits(0.0));
  EXPECT_EQ(bits(g.node_blocks[0].xyz[1]), bits(-0.0));
  EXPECT_EQ(g.node_blocks[0].xyz[2], 7.0);
}

TEST(MshRead41, OverflowingEntityBoxIsClamped) {
  // Gmsh prints an empty bounding box as +-1.797693134862316e+308, just above DBL_MAX.
  const std::string text =
      with_line(kSmall41, 13, "1 1.797693134862316e+308 0 0 -1.797693134862316e+308 0 0 1 5 2 1 -2");
  const MshFile f = parse_msh(text, "mesh.msh");
  EXPECT_EQ(f.entities[2].box[0], std::numeric_limits<double>::max());
  EXPECT_EQ(f.entities[2].box[3], -std::numeric_limits<double>::max());
  EXPECT_EQ(f.entities[2].box[1], 0.0);
}

TEST(MshRead22, GmshFileWithElementsInTwoGroups) {
  const MshFile f = parse_msh(kGmsh22, "two.msh");
  EXPECT_EQ(f.version_major, 2);
  EXPECT_EQ(f.version_minor, 2);
  EXPECT_TRUE(f.from_msh22());
  ASSERT_EQ(f.physical_names.size(), 3u);
  EXPECT_EQ(f.physical_names[2].name, "steel");

  // One unclassified node block, in file order.
  ASSERT_EQ(f.node_blocks.size(), 1u);
  EXPECT_EQ(f.node_blocks[0].dim, -1);
  EXPECT_EQ(f.node_blocks[0].tag, -1);
  EXPECT_FALSE(f.node_blocks[0].parametric);
  EXPECT_EQ(f.node_blocks[0].tags, (std::vector<std::size_t>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(f.node_blocks[0].xyz[3 * 5 + 0], 2.0);
  EXPECT_EQ(f.node_blocks[0].xyz[3 * 5 + 1], 1.0);

  // Each quad was written twice (groups 10 and 20) and is read once, with its first number.
  ASSERT_EQ(f.element_blocks.size(), 3u);
  EXPECT_EQ(f.element_count(), 5u);
  EXPECT_EQ(f.element_blocks[0].type, msh_point);
  EXPECT_EQ(f.element_blocks[0].dim, 0);
  EXPECT_EQ(f.element_blocks[0].tag, 2);
  EXPECT_EQ(f.element_blocks[1].type, msh_line);
  EXPECT_EQ(f.element_blocks[1].tags, (std::vector<std::size_t>{2, 3}));
  const MshElementBlock& quads = f.element_blocks[2];
  EXPECT_EQ(quads.type, msh_quad);
  EXPECT_EQ(quads.dim, 2);
  EXPECT_EQ(quads.tag, 1);
  EXPECT_EQ(quads.tags, (std::vector<std::size_t>{4, 6}));
  EXPECT_EQ(quads.nodes, (std::vector<std::size_t>{1, 2, 5, 4, 2, 3, 6, 5}));

  // Entities derived from elementary tags, sorted by dim then tag; boxes from their nodes.
  ASSERT_EQ(f.entities.size(), 3u);
  EXPECT_EQ(f.entities[0].dim, 0);
  EXPECT_EQ(f.entities[0].tag, 2);
  EXPECT_TRUE(f.entities[0].physicals.empty());  // written with physical 0
  EXPECT_EQ(f.entities[0].box, (std::array<double, 6>{2, 0, 0, 2, 0, 0}));
  EXPECT_EQ(f.entities[1].dim, 1);
  EXPECT_EQ(f.entities[1].physicals, std::vector<int>{5});
  EXPECT_EQ(f.entities[1].box, (std::array<double, 6>{0, 0, 0, 2, 0, 0}));
  EXPECT_EQ(f.entities[2].dim, 2);
  EXPECT_EQ(f.entities[2].physicals, (std::vector<int>{10, 20}));
  EXPECT_EQ(f.entities[2].box, (std::array<double, 6>{0, 0, 0, 2, 1, 0}));
  for (const MshEntity& e : f.entities) EXPECT_TRUE(e.bounding.empty());
}

TEST(MshRead22, BlocksPerElementaryTagAndTypeInOrderOfFirstAppearance) {
  const std::string text =
      "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n"
      "$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n$EndNodes\n"
      "$Elements\n5\n"
      "1 1 2 0 7 1 2\n"
      "2 1 2 0 3 2 3\n"
      "3 1 2 0 7 3 4\n"
      "4 3 2 0 1 1 2 3 4\n"
      "5 1 4 0 3 1 9 4 1\n"  // four tags: physical, elementary, one partition (9) — ignored
      "$EndElements\n";
  const MshFile f = parse_msh(text, "mesh.msh");
  ASSERT_EQ(f.element_blocks.size(), 3u);
  EXPECT_EQ(f.element_blocks[0].tag, 7);
  EXPECT_EQ(f.element_blocks[0].tags, (std::vector<std::size_t>{1, 3}));
  EXPECT_EQ(f.element_blocks[1].tag, 3);
  EXPECT_EQ(f.element_blocks[1].tags, (std::vector<std::size_t>{2, 5}));
  EXPECT_EQ(f.element_blocks[1].nodes, (std::vector<std::size_t>{2, 3, 4, 1}));
  EXPECT_EQ(f.element_blocks[2].type, msh_quad);
  ASSERT_EQ(f.entities.size(), 3u);
  EXPECT_EQ(f.entities[0].dim, 1);
  EXPECT_EQ(f.entities[0].tag, 3);
  EXPECT_EQ(f.entities[0].box, (std::array<double, 6>{0, 0, 0, 1, 1, 0}));
  EXPECT_EQ(f.entities[1].tag, 7);
  EXPECT_EQ(f.entities[2].dim, 2);
}

TEST(MshRead22, RepeatedElementWithTheSameGroupIsARealDuplicate) {
  // Only lines that differ in their physical tag are one element written per group; the same
  // line twice with the same group is two elements (left for the mesh checks to reject).
  const std::string text = with_line(kGmsh22, 25, "5 3 2 10 1 1 2 5 4");
  const MshFile f = parse_msh(text, "mesh.msh");
  EXPECT_EQ(f.element_blocks[2].tags, (std::vector<std::size_t>{4, 5, 6}));
  // And lines with different nodes are different elements.
  const MshFile g = parse_msh(with_line(kGmsh22, 25, "5 3 2 20 1 2 5 4 1"), "mesh.msh");
  EXPECT_EQ(g.element_blocks[2].tags, (std::vector<std::size_t>{4, 5, 6}));
}

TEST(MshWrite41, FormatReproducesWriterShapedText) {
  EXPECT_EQ(format_msh(parse_msh(kSmall41, "small.msh")), kSmall41);
}

TEST(MshWrite41, RoundTripAndIdempotence) {
  const MshFile a = parse_msh(kSmall41, "small.msh");
  const std::string once = format_msh(a);
  const MshFile b = parse_msh(once, "once.msh");
  expect_same(a, b);
  EXPECT_EQ(format_msh(b), once);
}

TEST(MshWrite41, StreamedTextIsTheFormattedTextInPieces) {
  // A file of several MB (one surface block of 60,000 more nodes) so that the writer hands it over
  // in more than one piece: the pieces, joined, are format_msh's text, in both versions.
  MshFile f = parse_msh(kSmall41, "small.msh");
  MshNodeBlock& surf = f.node_blocks[3];
  surf.parametric = false;
  surf.uvw.clear();
  for (std::size_t i = 0; i < 60000; ++i) {
    surf.tags.push_back(1000 + i);
    const double t = static_cast<double>(i);
    surf.xyz.insert(surf.xyz.end(), {std::sqrt(2.0) * t, 1.0 / (t + 3.0), std::sin(t)});
  }
  for (const int version : {4, 2}) {
    SCOPED_TRACE(version);
    const MshWriteOptions opt{version};
    std::string joined;
    std::size_t pieces = 0;
    stream_msh(f, [&](std::string_view s) {
      joined.append(s);
      ++pieces;
    }, opt);
    EXPECT_GT(pieces, 1u);
    EXPECT_EQ(joined, format_msh(f, opt));
  }
}

TEST(MshWrite41, HeaderCountsAndTagRanges) {
  MshFile f = parse_msh(kSmall41, "small.msh");
  f.element_blocks[2].tags = {100, 7};
  const std::string text = format_msh(f);
  EXPECT_NE(text.find("$Nodes\n4 6 1 6\n"), std::string::npos);
  EXPECT_NE(text.find("$Elements\n3 5 1 100\n"), std::string::npos);
  EXPECT_NE(text.find("$Entities\n2 1 1 0\n"), std::string::npos);
}

TEST(MshWrite41, EntitiesAreWrittenByDimensionWhateverTheirOrder) {
  MshFile f = parse_msh(kSmall41, "small.msh");
  std::reverse(f.entities.begin(), f.entities.end());
  const MshFile g = parse_msh(format_msh(f), "mesh.msh");
  ASSERT_EQ(g.entities.size(), 4u);
  EXPECT_EQ(g.entities[0].dim, 0);
  EXPECT_EQ(g.entities[0].tag, 2);  // points in the vector's order
  EXPECT_EQ(g.entities[1].tag, 1);
  EXPECT_EQ(g.entities[3].dim, 2);
}

TEST(MshWrite41, DerivedEntitiesOfA22File) {
  // The nodes of a 2.2 file are not classified: as 4.1 they must be reclassified first.
  const MshFile f = parse_msh(kGmsh22, "two.msh");
  EXPECT_THROW(format_msh(f), OutputError);
  MshFile g = f;
  g.version_major = 4;
  g.version_minor = 1;
  g.node_blocks[0].dim = 2;
  g.node_blocks[0].tag = 1;
  const std::string text = format_msh(g);
  EXPECT_NE(text.find("$Entities\n1 1 1 0\n2 2 0 0 0\n1 0 0 0 2 0 0 1 5 0\n1 0 0 0 2 1 0 2 10 20 0\n$EndEntities\n"),
            std::string::npos)
      << text;
  expect_same(parse_msh(text, "mesh.msh"), g);
}

TEST(MshWrite, CoordinatesSurviveBitForBit) {
  const std::vector<double> values = {0.1,
                                      1.0 / 3.0,
                                      1e-300,
                                      -2.5e17,
                                      0.30000000000000004,
                                      -0.0,
                                      std::numeric_limits<double>::denorm_min(),
                                      std::numeric_limits<double>::min(),
                                      std::numeric_limits<double>::max(),
                                      -std::numeric_limits<double>::max(),
                                      123456789.12345679,
                                      0.4999999999986921,
                                      std::nextafter(1.0, 2.0),
                                      1e21,
                                      1e22,
                                      -1e-7};
  MshFile f;
  MshNodeBlock nb;
  nb.dim = 2;
  nb.tag = 1;
  nb.parametric = true;
  for (std::size_t i = 0; i < values.size(); ++i) {
    nb.tags.push_back(i + 1);
    nb.xyz.insert(nb.xyz.end(), {values[i], values[(i + 1) % values.size()], values[(i + 5) % values.size()]});
    nb.uvw.insert(nb.uvw.end(), {values[(i + 2) % values.size()], values[(i + 3) % values.size()]});
  }
  f.node_blocks.push_back(nb);
  MshEntity e;
  e.dim = 2;
  e.tag = 1;
  e.box = {values[0], values[1], values[2], values[3], values[4], values[5]};
  f.entities.push_back(e);

  // Random bit patterns: every finite double must come back exactly.
  std::mt19937_64 rng(12345);
  MshNodeBlock random;
  random.dim = 2;
  random.tag = 1;
  while (random.tags.size() < 3000) {
    double x[3];
    for (double& v : x) {
      do {
        const std::uint64_t b = rng();
        std::memcpy(&v, &b, sizeof v);
      } while (!std::isfinite(v));
    }
    random.tags.push_back(1000 + random.tags.size());
    random.xyz.insert(random.xyz.end(), {x[0], x[1], x[2]});
  }
  f.node_blocks.push_back(random);

  const MshFile g = parse_msh(format_msh(f), "mesh.msh");
  expect_same(f, g);
  EXPECT_EQ(format_msh(g), format_msh(f));

  // 2.2 keeps the coordinates too (parametric ones are not part of 2.2).
  MshFile flat = f;
  for (MshNodeBlock& b : flat.node_blocks) {
    b.parametric = false;
    b.uvw.clear();
  }
  const MshFile h = parse_msh(format_msh(flat, as22()), "mesh.msh");
  ASSERT_EQ(h.node_blocks.size(), 1u);
  std::vector<double> all;
  for (const MshNodeBlock& b : flat.node_blocks) all.insert(all.end(), b.xyz.begin(), b.xyz.end());
  expect_same_doubles(h.node_blocks[0].xyz, all, "2.2 xyz");
}

TEST(MshWrite22, ElementInTwoGroupsIsWrittenOncePerGroupAsGmshDoes) {
  const MshFile f = parse_msh(kGmsh22, "two.msh");
  // Byte for byte what Gmsh wrote: two consecutive lines per quad, lines numbered 1, 2, 3, ...
  EXPECT_EQ(format_msh(f, as22()), kGmsh22);
  expect_same(parse_msh(format_msh(f, as22()), "again.msh"), f);
}

TEST(MshWrite22, From41KeepsTagsWhenNoElementIsRepeated) {
  const MshFile f = parse_msh(kSmall41, "small.msh");
  const std::string text = format_msh(f, as22());
  EXPECT_NE(text.find("$Elements\n5\n"
                      "20 15 2 7 2 3\n"
                      "1 1 2 5 1 1 2\n"
                      "2 1 2 5 1 2 3\n"
                      "10 3 2 10 1 1 2 5 4\n"
                      "11 3 2 10 1 2 3 6 5\n"
                      "$EndElements\n"),
            std::string::npos)
      << text;
  // Nodes of all blocks, in block order.
  EXPECT_NE(text.find("$Nodes\n6\n1 0 0 0\n3 2 0 0\n2 1 0 0\n4 0 1 0\n"), std::string::npos) << text;
  const MshFile g = parse_msh(text, "mesh.msh");
  EXPECT_EQ(g.node_blocks[0].tags, (std::vector<std::size_t>{1, 3, 2, 4, 5, 6}));
  EXPECT_EQ(g.find_entity(2, 1)->physicals, std::vector<int>{10});
  EXPECT_EQ(format_msh(g, as22()), text);
}

TEST(MshWrite22, From41RenumbersLinesWhenAnElementIsRepeated) {
  MshFile f = parse_msh(kSmall41, "small.msh");
  f.entities[3].physicals = {10, 20, 10};  // a repeated group is written once
  f.entities[0].physicals = {};
  const std::string text = format_msh(f, as22());
  EXPECT_NE(text.find("$Elements\n7\n"
                      "1 15 2 7 2 3\n"
                      "2 1 2 5 1 1 2\n"
                      "3 1 2 5 1 2 3\n"
                      "4 3 2 10 1 1 2 5 4\n"
                      "5 3 2 20 1 1 2 5 4\n"
                      "6 3 2 10 1 2 3 6 5\n"
                      "7 3 2 20 1 2 3 6 5\n"
                      "$EndElements\n"),
            std::string::npos)
      << text;
  const MshFile g = parse_msh(text, "mesh.msh");
  EXPECT_EQ(g.element_count(), 5u);
  EXPECT_EQ(g.find_entity(2, 1)->physicals, (std::vector<int>{10, 20}));
}

TEST(MshWrite22, ElementsWithoutAGroupGetPhysicalZero) {
  MshFile f = parse_msh(kSmall41, "small.msh");
  for (MshEntity& e : f.entities) e.physicals.clear();
  f.physical_names.clear();
  const std::string text = format_msh(f, as22());
  EXPECT_EQ(text.find("$PhysicalNames"), std::string::npos);
  EXPECT_NE(text.find("10 3 2 0 1 1 2 5 4\n"), std::string::npos) << text;
  const MshFile g = parse_msh(text, "mesh.msh");
  EXPECT_EQ(g.element_count(), 5u);
  for (const MshEntity& e : g.entities) EXPECT_TRUE(e.physicals.empty());
}

TEST(MshWrite, RefusesDataItCannotWrite) {
  const MshFile good = parse_msh(kSmall41, "small.msh");
  MshFile bad_name = good;
  bad_name.physical_names[0].name = "say \"hi\"";
  EXPECT_THROW(format_msh(bad_name), OutputError);
  MshFile bad_xyz = good;
  bad_xyz.node_blocks[3].xyz.pop_back();
  EXPECT_THROW(format_msh(bad_xyz), OutputError);
  MshFile bad_uvw = good;
  bad_uvw.node_blocks[3].uvw.pop_back();
  EXPECT_THROW(format_msh(bad_uvw), OutputError);
  // Text that no reader takes back: a coordinate or a bounding box that is not finite.
  MshFile bad_inf = good;
  bad_inf.node_blocks[3].xyz[1] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(format_msh(bad_inf), OutputError);
  MshFile bad_box = good;
  bad_box.entities[0].box[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(format_msh(bad_box, as22()), OutputError);
  MshFile bad_nodes = good;
  bad_nodes.element_blocks[2].nodes.pop_back();
  EXPECT_THROW(format_msh(bad_nodes, as22()), OutputError);
  MshFile bad_type = good;
  bad_type.element_blocks[2].type = 99;
  EXPECT_THROW(format_msh(bad_type), OutputError);
  MshWriteOptions v3;
  v3.version_major = 3;
  EXPECT_THROW(format_msh(good, v3), OutputError);
}

TEST(MshFiles, WriteThenReadFromDisk) {
  const std::filesystem::path dir = scratch_dir();
  const MshFile f = parse_msh(kSmall41, "small.msh");
  const std::string p41 = (dir / "out41.msh").string();
  const std::string p22 = (dir / "out22.msh").string();
  write_msh(p41, f);
  write_msh(p22, f, as22());
  expect_same(read_msh(p41), f);
  EXPECT_EQ(read_msh(p22).element_count(), 5u);
  {
    std::ifstream in(p41, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_EQ(ss.str(), kSmall41);
  }
  // A refused file leaves nothing behind.
  MshFile bad = f;
  bad.node_blocks[0].xyz.clear();
  const std::string pbad = (dir / "bad.msh").string();
  EXPECT_THROW(write_msh(pbad, bad), OutputError);
  EXPECT_FALSE(std::filesystem::exists(pbad));
  EXPECT_THROW(write_msh((dir / "no-such-folder" / "x.msh").string(), f), OutputError);
  std::filesystem::remove_all(dir);
}

TEST(MshFiles, MissingOrUnreadablePathIsInputMissing) {
  const std::filesystem::path dir = scratch_dir();
  const std::string missing = (dir / "missing.msh").string();
  try {
    read_msh(missing);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.code(), ExitCode::input_missing);
    EXPECT_NE(std::string(e.what()).find("cannot read " + missing), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos) << e.what();
  }
  try {
    read_msh(dir.string());
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.code(), ExitCode::input_missing);
  }
  // An existing but empty file is a format error, not a missing one.
  const std::string empty = (dir / "empty.msh").string();
  std::ofstream(empty).close();
  try {
    read_msh(empty);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(e.code(), ExitCode::input_format);
    EXPECT_EQ(std::string(e.what()), empty + ":1: the file is empty");
  }
  std::filesystem::remove_all(dir);
}

// ---- error paths: each names the line --------------------------------------------------------

TEST(MshErrors, HeaderAndVersion) {
  expect_parse_error("", 1, "the file is empty");
  expect_parse_error(" \n\n  \n", 1, "the file is empty");
  expect_parse_error("\n\nhello world\n", 3, "expected $MeshFormat");
  expect_parse_error(with_line(kSmall41, 1, "$MeshFormatX"), 1, "expected $MeshFormat");
  expect_parse_error(first_lines(kSmall41, 1), 1,
                     "expected a format version in $MeshFormat, found the end of the file");
  expect_parse_error(with_line(kSmall41, 2, "4.0 0 8"), 2, "version '4.0' is not supported");
  expect_parse_error(with_line(kSmall41, 2, "3.0 0 8"), 2, "version '3.0' is not supported");
  expect_parse_error(with_line(kGmsh22, 2, "2.1 0 8"), 2, "version '2.1' is not supported");
  expect_parse_error(with_line(kSmall41, 2, "four 0 8"), 2, "expected a format version");
  expect_parse_error(with_line(kSmall41, 2, "4.1 2 8"), 2, "unknown file type 2");
  expect_parse_error(with_line(kSmall41, 2, "4.1 0"), 3, "expected a data size in $MeshFormat, found '$EndMeshFormat'");
  expect_parse_error(with_line(kSmall41, 3, "$EndMeshFormat 7"), 3,
                     "expected a section header such as $Nodes, found '7'");
  expect_parse_error(std::string(kSmall41) + "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n", 46,
                     "the $MeshFormat here starts an appended part with no view after it");
}

TEST(MshErrors, BinaryFileIsRefusedWithAHint) {
  std::string binary = "$MeshFormat\n4.1 1 8\n";
  binary += std::string("\x01\x00\x00\x00", 4);
  binary += "\n$EndMeshFormat\n";
  expect_parse_error(binary, 2, "mesh.msh is a binary .msh; re-save it as ASCII (gmsh FILE -save -format msh41");
  expect_parse_error("$MeshFormat\n2.2 1 8\n\x01\x02", 2, "binary");
}

TEST(MshErrors, Truncated) {
  expect_parse_error(first_lines(kSmall41, 44), 44, "expected $EndElements, found the end of the file");
  expect_parse_error(first_lines(kSmall41, 32) + "2 1 0 1", 33,
                     "expected a parametric coordinate in $Nodes, found the end of the file");
  expect_parse_error(first_lines(kSmall41, 30), 27,
                     "the number of nodes of a block in $Nodes is 3, more than the remaining");
  expect_parse_error(first_lines(kSmall41, 6), 6, "expected the dimension of a physical name");
  expect_parse_error(first_lines(kSmall41, 12), 10, "the entity counts in $Entities are more than the remaining");
  expect_parse_error(first_lines(kSmall41, 14), 14, "expected $EndEntities, found the end of the file");
  expect_parse_error(first_lines(kGmsh22, 25), 25, "expected an element tag in $Elements, found the end of the file");
  expect_parse_error(std::string(kSmall41) + "$Comments\nno end\n", 46,
                     "the '$Comments' section has no '$EndComments'");
  expect_parse_error(std::string(kSmall41) + "$Comments\n1\n$EndComment\n", 46, "has no '$EndComments'");
  expect_parse_error(std::string(kSmall41) + "$NodeData\n1\n$EndNodeDat\n", 48, "expected a quoted string tag in $NodeData");
}

TEST(MshErrors, CountsThatDisagreeWithTheContent) {
  expect_parse_error(with_line(kSmall41, 17, "4 7 1 6"), 17, "announces 7 nodes but its blocks hold 6");
  expect_parse_error(with_line(kSmall41, 17, "4 5 1 6"), 27, "more nodes than the 5 announced");
  expect_parse_error(with_line(kSmall41, 17, "3 6 1 6"), 17, "announces 6 nodes but its blocks hold 3");
  expect_parse_error(with_line(kSmall41, 17, "5 6 1 6"), 34,
                     "expected the dimension of a node block in $Nodes, found '$EndNodes'");
  expect_parse_error(with_line(kSmall41, 36, "3 6 1 20"), 36, "announces 6 elements but its blocks hold 5");
  expect_parse_error(with_line(kSmall41, 42, "2 1 3 3"), 42, "more elements than the 5 announced");
  expect_parse_error(with_line(with_line(kSmall41, 36, "3 6 1 20"), 42, "2 1 3 3"), 45,
                     "expected an element tag in $Elements, found '$EndElements'");
  expect_parse_error(with_line(kSmall41, 42, "2 1 3 1"), 36, "announces 5 elements but its blocks hold 4");
  expect_parse_error(with_line(with_line(kSmall41, 36, "3 4 1 20"), 42, "2 1 3 1"), 44,
                     "expected $EndElements, found '11'");
  expect_parse_error(with_line(kSmall41, 5, "3"), 8, "found '$EndPhysicalNames'");
  expect_parse_error(with_line(kSmall41, 10, "2 1 1 1"), 15,
                     "expected an entity tag in $Entities, found '$EndEntities'");
  expect_parse_error(with_line(kGmsh22, 11, "7"), 18, "expected a node tag in $Nodes, found '$EndNodes'");
  expect_parse_error(with_line(kGmsh22, 11, "5"), 17, "expected $EndNodes, found '6'");
  expect_parse_error(with_line(kGmsh22, 20, "8"), 28, "expected an element tag in $Elements, found '$EndElements'");
  expect_parse_error(with_line(kGmsh22, 20, "6"), 27, "expected $EndElements, found '7'");
}

TEST(MshErrors, AbsurdCountsAreRefusedBeforeAllocating) {
  expect_parse_error(with_line(kSmall41, 17, "4 99999999999999 1 6"), 17, "more than the remaining");
  expect_parse_error(with_line(kSmall41, 17, "18446744073709551615 6 1 6"), 17, "more than the remaining");
  expect_parse_error(with_line(kSmall41, 17, "4 18446744073709551616 1 6"), 17, "expected a node count");
  expect_parse_error(with_line(kSmall41, 27, "2 1 1 4000000000"), 27, "more than the remaining");
  expect_parse_error(with_line(kSmall41, 42, "2 1 3 100000000"), 42, "more than the remaining");
  expect_parse_error(with_line(kSmall41, 10, "2 1 1000000000 0"), 10, "more than the remaining");
  expect_parse_error(with_line(kSmall41, 12, "2 2 0 0 100000000 7"), 12, "more than the remaining");
  expect_parse_error(with_line(kSmall41, 5, "100000000"), 5, "more than the remaining");
  expect_parse_error(with_line(kGmsh22, 11, "100000000"), 11, "more than the remaining");
  expect_parse_error(with_line(kGmsh22, 22, "2 1 200000000 5 1 1 2"), 22, "more than the remaining");
}

TEST(MshErrors, NonNumericAndNonFiniteValues) {
  expect_parse_error(with_line(kSmall41, 20, "0 zero 0"), 20, "expected a node coordinate in $Nodes, found 'zero'");
  expect_parse_error(with_line(kSmall41, 20, "0 0 nan"), 20, "'nan', which is not a finite number");
  expect_parse_error(with_line(kSmall41, 20, "0 0 -inf"), 20, "not a finite number");
  expect_parse_error(with_line(kSmall41, 20, "0 0 1e999"), 20, "found '1e999', which is too large for a double");
  expect_parse_error(with_line(kSmall41, 20, "0 0 -0.01e311"), 20, "too large for a double");
  expect_parse_error(with_line(kSmall41, 20, "0 0 1" + std::string(400, '0')), 20, "too large for a double");
  expect_parse_error(with_line(kSmall41, 20, "0 0 0x10"), 20, "expected a node coordinate");
  expect_parse_error(with_line(kSmall41, 20, "0 0 1.5.2"), 20, "expected a node coordinate");
  expect_parse_error(with_line(kSmall41, 20, "0 0 +-1"), 20, "expected a node coordinate");
  expect_parse_error(with_line(kSmall41, 26, "1 0 0 nan"), 26, "expected a parametric coordinate");
  expect_parse_error(with_line(kSmall41, 13, "1 0 0 0 inf 0 0 1 5 2 1 -2"), 13, "not a finite number");
  expect_parse_error(with_line(kSmall41, 17, "4 6.0 1 6"), 17, "expected a node count in $Nodes, found '6.0'");
  expect_parse_error(with_line(kSmall41, 5, "-2"), 5, "expected the number of physical names");
  expect_parse_error(with_line(kSmall41, 19, "-1"), 19, "expected a node tag");
  expect_parse_error(with_line(kSmall41, 43, "10 1 2 5 x4"), 43,
                     "expected a node tag of an element in $Elements, found 'x4'");
  expect_parse_error(with_line(kSmall41, 39, "1 1 line 2"), 39, "expected an element type");
  expect_parse_error(with_line(kSmall41, 14, "1 0 0 0 2 1 0 1 10 1 99999999999"), 14, "expected a bounding entity tag");
  expect_parse_error(with_line(kSmall41, 18, "7 1 0 1"), 18, "node block dimension 7");
  expect_parse_error(with_line(kSmall41, 18, "0 1 2 1"), 18, "parametric flag 2");
  expect_parse_error(with_line(kGmsh22, 16, "5 1 nan 0"), 16, "not a finite number");
  expect_parse_error(with_line(kGmsh22, 22, "2 1 2 5 1 1 x"), 22, "expected a node tag of an element");
  expect_parse_error(with_line(kSmall41, 20, std::string("0 0 \x01\xff")), 20, "found '\\x01\\xff'");
}

TEST(MshErrors, BadTags) {
  expect_parse_error(with_line(kSmall41, 19, "0"), 19, "node tag 0 is not allowed");
  expect_parse_error(with_line(kSmall41, 22, "1"), 22, "node tag 1 is used twice");
  expect_parse_error(with_line(kSmall41, 22, "7"), 22, "node tag 7 is outside the range 1..6");
  expect_parse_error(with_line(kSmall41, 43, "10 1 2 5 99"), 43,
                     "element 10 refers to node 99, which is not in $Nodes");
  expect_parse_error(with_line(kSmall41, 44, "10 2 3 6 5"), 44, "element tag 10 is used twice");
  expect_parse_error(with_line(kSmall41, 44, "0 2 3 6 5"), 44, "element tag 0 is not allowed");
  expect_parse_error(with_line(kSmall41, 36, "3 5 1 10"), 38, "element tag 20 is outside the range 1..10");
  expect_parse_error(with_line(kSmall41, 12, "1 2 0 0 1 7"), 12, "entity of dimension 0 with tag 1 is listed twice");
  expect_parse_error(with_line(kGmsh22, 12, "0 0 0 0"), 12, "node tag 0 is not allowed");
  expect_parse_error(with_line(kGmsh22, 13, "1 1 0 0"), 13, "node tag 1 is used twice");
  expect_parse_error(with_line(kGmsh22, 24, "4 3 2 10 1 1 2 5 9"), 24,
                     "element 4 refers to node 9, which is not in $Nodes");
  expect_parse_error(with_line(kGmsh22, 23, "2 1 2 5 1 2 3"), 23, "element tag 2 is used twice");
  expect_parse_error(with_line(kGmsh22, 21, "0 15 2 0 2 3"), 21, "element tag 0 is not allowed");
}

TEST(MshErrors, ElementTypes) {
  expect_parse_error(with_line(kSmall41, 39, "1 1 200 2"), 39, "unknown element type 200");
  expect_parse_error(with_line(kSmall41, 39, "1 1 34 2"), 39, "unknown element type 34");
  expect_parse_error(with_line(kSmall41, 39, "1 1 3 2"), 39,
                     "element type 3 (4-node quadrangle) cannot be in a block of dimension 1");
  expect_parse_error(with_line(kGmsh22, 24, "4 200 2 10 1 1 2 5 4"), 24, "unknown element type 200");
  expect_parse_error(with_line(kGmsh22, 24, "4 -3 2 10 1 1 2 5 4"), 24, "unknown element type -3");
}

TEST(MshErrors, PhysicalNames) {
  expect_parse_error(with_line(kSmall41, 6, "1 5 bottom"), 6,
                     "expected a quoted physical name in $PhysicalNames, found 'bottom'");
  expect_parse_error(with_line(kSmall41, 6, "1 5 \"bottom"), 6, "no closing double quote");
  expect_parse_error(with_line(kSmall41, 6, "1 5"), 7, "expected a quoted physical name in $PhysicalNames, found '2'");
  expect_parse_error(with_line(kSmall41, 6, "4 5 \"bottom\""), 6, "physical name dimension 4");
}

TEST(MshErrors, UnsupportedAndMisplacedSections) {
  const std::string s41 = kSmall41;
  expect_parse_error(s41 + "$PartitionedEntities\n1\n$EndPartitionedEntities\n", 46,
                     "partitioned meshes are not supported");
  expect_parse_error(s41 + "$GhostElements\n0\n$EndGhostElements\n", 46, "partitioned meshes are not supported");
  expect_parse_error(s41 + "$Periodic\n1\n1 1 2\n0\n1\n99 1\n$EndPeriodic\n", 51,
                     "the $Periodic correspondence of entity 1 (dimension 1) names node 99, which is not in $Nodes");
  expect_parse_error(s41 + "$Periodic\n1\n1 1 2\n3 1 0 0\n1\n1 2\n$EndPeriodic\n", 49, "3 affine transform values (0 or 16)");
  expect_parse_error(s41 + "$Periodic\n0\n$EndPeriodic\n$Periodic\n0\n$EndPeriodic\n", 49, "a second $Periodic section");
  expect_parse_error(std::string(kGmsh22) + "$Periodic\n1\n1 1 2\nAffine 1 0\n$EndPeriodic\n", 33,
                     "expected an affine transform value in $Periodic, found '$EndPeriodic'");
  expect_parse_error(std::string(kGmsh22) + "$ParametricNodes\n0\n$EndParametricNodes\n", 29, "$ParametricNodes");
  expect_parse_error(s41 + "$Nodes\n0 0 0 0\n$EndNodes\n", 46, "a second $Nodes section");
  expect_parse_error(s41 + "$Entities\n0 0 0 0\n$EndEntities\n", 46, "a second $Entities section");
  expect_parse_error(s41 + "$EndNodes\n", 46, "'$EndNodes' without a matching section start");
  expect_parse_error(s41 + "trailing words\n", 46, "expected a section header such as $Nodes, found 'trailing'");
  expect_parse_error("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Elements\n1 1 1 1\n0 1 15 1\n1 1\n$EndElements\n", 5,
                     "$Elements comes before $Nodes");
  expect_parse_error("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Elements\n1\n1 15 2 0 1 1\n$EndElements\n", 5,
                     "$Elements comes before $Nodes");
  expect_parse_error(with_line(kSmall41, 34, "$EndNode"), 34, "expected $EndNodes, found '$EndNode'");
  expect_parse_error("$" + std::string(300, 'x') + "\n", 1, "expected $MeshFormat");
  expect_parse_error(s41 + "$" + std::string(300, 'x') + "\n", 46, "is too long");
}

// ---- robustness ------------------------------------------------------------------------------

TEST(MshFuzz, EveryTruncationParsesOrThrowsInputError) {
  for (const char* base : {kSmall41, kGmsh22}) {
    const std::string text = base;
    for (std::size_t n = 0; n <= text.size(); ++n) expect_parses_or_input_error(text.substr(0, n));
  }
}

TEST(MshFuzz, RandomByteChangesParseOrThrowInputError) {
  std::mt19937 rng(20240611);
  const char interesting[] = {'0', '1', '9', '-', '+', '.', 'e', '$', ' ', '\n', '"', '\0', '\xff', 'E', 'n'};
  const std::string small = kSmall41;
  const std::string bases[] = {kSmall41, kGmsh22,
                               small + "$NodeData\n1\n\"q\"\n1\n0\n3\n0\n1\n1\n4 0.5\n$EndNodeData\n",
                               // a view appended as Gmsh appends it, with the mesh again
                               small + small + "$ElementNodeData\n1\n\"q\"\n1\n0\n3\n0\n1\n1\n10 4 1 2 3 4\n$EndElementNodeData\n"};
  int parsed = 0;
  for (const std::string& base : bases) {
    for (int iter = 0; iter < 4000; ++iter) {
      std::string t = base;
      const int edits = 1 + static_cast<int>(rng() % 4);
      for (int k = 0; k < edits && !t.empty(); ++k) {
        const std::size_t at = rng() % t.size();
        switch (rng() % 4) {
          case 0:
            t[at] = static_cast<char>(rng() % 256);
            break;
          case 1:
            t[at] = interesting[rng() % sizeof interesting];
            break;
          case 2:
            t.erase(at, 1 + rng() % 3);
            break;
          default:
            t.insert(at, 1, interesting[rng() % sizeof interesting]);
            break;
        }
      }
      try {
        parse_msh(t, "fuzz.msh");
        ++parsed;
      } catch (const InputError& e) {
        const std::string m = e.what();
        ASSERT_EQ(m.rfind("fuzz.msh:", 0), 0u) << m;
        ASSERT_EQ(m.find('\n'), std::string::npos) << m;
      }
    }
  }
  // Some edits are harmless (a digit for a digit in a coordinate): both outcomes occur.
  EXPECT_GT(parsed, 0);
}

TEST(MshFuzz, RandomBytesThrowInputError) {
  std::mt19937 rng(7);
  for (int iter = 0; iter < 2000; ++iter) {
    std::string t(rng() % 300, '\0');
    for (char& c : t) c = static_cast<char>(rng() % 256);
    if (iter % 2) t = "$MeshFormat\n" + std::string(iter % 4 == 1 ? "4.1" : "2.2") + " 0 8\n$EndMeshFormat\n" + t;
    expect_parses_or_input_error(t);
  }
}

TEST(MshFuzz, ParsedFuzzedFilesRoundTrip) {
  // Whatever the reader accepts, the writer writes back to the same content.
  std::mt19937 rng(99);
  const std::string base = kSmall41;
  int checked = 0;
  for (int iter = 0; iter < 3000; ++iter) {
    std::string t = base;
    const std::size_t at = rng() % t.size();
    t[at] = "0123456789-.e "[rng() % 14];
    MshFile f;
    try {
      f = parse_msh(t, "fuzz.msh");
    } catch (const InputError&) {
      continue;
    }
    ++checked;
    const std::string once = format_msh(f);
    expect_same(parse_msh(once, "once.msh"), f);
    EXPECT_EQ(format_msh(parse_msh(once, "once.msh")), once);
  }
  EXPECT_GT(checked, 100);
}

TEST(MshFuzz, HostileButValidFilesStayLinear) {
  // Shapes that make naive readers quadratic: one element written once for each of 100k groups,
  // and 100k node tags that are all multiples of one large number (sparse, hash-colliding).
  constexpr int kCount = 100000;
  std::string t = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n1\n1 0 0 0\n$EndNodes\n$Elements\n";
  t += std::to_string(kCount) + "\n";
  for (int i = 1; i <= kCount; ++i) t += std::to_string(i) + " 15 2 " + std::to_string(i) + " 1 1\n";
  t += "$EndElements\n";
  const auto start = std::chrono::steady_clock::now();
  const MshFile f = parse_msh(t, "many-groups.msh");
  EXPECT_EQ(f.element_count(), 1u);
  ASSERT_EQ(f.entities.size(), 1u);
  EXPECT_EQ(f.entities[0].physicals.size(), static_cast<std::size_t>(kCount));
  const std::string written = format_msh(f, as22());  // one line per group again
  EXPECT_EQ(std::count(written.begin(), written.end(), '\n'), kCount + 10);

  const std::uint64_t stride = 1000003;
  std::string n = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 " + std::to_string(kCount) + " " +
                  std::to_string(stride) + " " + std::to_string(stride * kCount) + "\n2 1 0 " + std::to_string(kCount) +
                  "\n";
  for (int i = 1; i <= kCount; ++i) n += std::to_string(stride * static_cast<std::uint64_t>(i)) + "\n";
  for (int i = 1; i <= kCount; ++i) n += "0 0 0\n";
  n += "$EndNodes\n$Elements\n1 1 1 1\n2 1 3 1\n1 " + std::to_string(stride) + " " + std::to_string(2 * stride) + " " +
       std::to_string(3 * stride) + " " + std::to_string(stride * kCount) + "\n$EndElements\n";
  const MshFile g = parse_msh(n, "sparse.msh");
  EXPECT_EQ(g.node_count(), static_cast<std::size_t>(kCount));
  expect_same(parse_msh(format_msh(g), "again.msh"), g);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 20.0);
}

TEST(MshConvert, ElementsSplitOverBlocksOfOneEntityAreWrittenOnce) {
  // A file may split one entity's elements of one type over several blocks (found by fuzzing:
  // each block was written with all of the entity's elements, so every tag twice). Here the
  // curve's two lines and the point element are each split over two blocks.
  std::string text = kSmall41;
  auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  };
  replace("3 5 1 20\n0 2 15 1\n20 3\n1 1 1 2\n1 1 2\n2 2 3\n",
          "5 6 1 21\n0 2 15 1\n20 3\n1 1 1 1\n1 1 2\n0 2 15 1\n21 3\n1 1 1 1\n2 2 3\n");
  const MshDocument doc = to_document(parse_msh(text, "split.msh"), "split.msh");
  const std::string once = format_document(doc);
  const MshFile back = parse_msh(once, "written.msh");  // threw "element tag 1 is used twice"
  EXPECT_EQ(back.element_count(), 6u);
  ASSERT_EQ(back.element_blocks.size(), 3u);
  EXPECT_EQ(back.element_blocks[0].tags, (std::vector<std::size_t>{20, 21}));
  EXPECT_EQ(back.element_blocks[1].tags, (std::vector<std::size_t>{1, 2}));
  EXPECT_EQ(format_document(to_document(back, "written.msh")), once);
}

}  // namespace
}  // namespace quadlasso
