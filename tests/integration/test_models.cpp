// Every geo/ model: meshed to all quads, valid, written and read back exactly, and read by
// Gmsh itself with the same content.

#include <gmsh.h>
#include <gtest/gtest.h>

#include <cstring>
#include <map>

#include "integration/support.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/io/msh_convert.h"
#include "quadlasso/io/msh_reader.h"

using namespace quadlasso;
using namespace quadlasso::test;

namespace {

class Models : public ::testing::TestWithParam<std::string> {};

std::string param_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string s = info.param.substr(0, info.param.size() - 4);
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

}  // namespace

TEST_P(Models, MeshesToValidAllQuads) {
  const std::string path = meshed(GetParam());
  const MshDocument doc = read_document(path);
  EXPECT_GT(doc.mesh.n_quads(), 100u);
  const ValidityReport r = check_validity(doc.mesh, doc.build_problems);
  EXPECT_TRUE(r.ok()) << r.to_text();
  const QualitySummary q = summarize_quality(doc.mesh);
  EXPECT_EQ(q.inverted, 0u);
  EXPECT_GT(q.min_scaled_jacobian, 0.2);
  // `check` agrees.
  const RunResult c = run_cli({"check", path});
  EXPECT_EQ(c.exit_code, 0) << c.out << c.err;
}

TEST_P(Models, WriteReadWriteIsByteIdentical) {
  const std::string path = meshed(GetParam());
  const std::string text = read_text(path);
  const MshDocument doc = read_document(path);
  EXPECT_EQ(format_document(doc), text);
}

TEST_P(Models, Msh22KeepsTagsCoordinatesAndGroups) {
  const std::string path = meshed(GetParam());
  const MshDocument doc = read_document(path);
  const std::string p22 = scratch_dir("msh22") + "/m.msh";
  write_document(p22, doc, 2);
  const MshDocument back = read_document(p22);
  const QuadMesh &a = doc.mesh, &b = back.mesh;
  ASSERT_EQ(a.n_nodes(), b.n_nodes());
  ASSERT_EQ(a.n_quads(), b.n_quads());
  EXPECT_EQ(a.n_lines(), b.n_lines());
  std::map<std::size_t, Vec3> pos;
  for (std::size_t i = 0; i < a.node_capacity(); ++i) pos[a.tag(Node(static_cast<std::uint32_t>(i)))] = a.position(Node(static_cast<std::uint32_t>(i)));
  for (std::size_t i = 0; i < b.node_capacity(); ++i) {
    const Node v(static_cast<std::uint32_t>(i));
    ASSERT_TRUE(pos.count(b.tag(v)));
    EXPECT_EQ(std::memcmp(pos[b.tag(v)].data(), b.position(v).data(), 3 * sizeof(double)), 0);
  }
  std::map<std::size_t, std::array<std::size_t, 4>> quads;
  for (std::size_t i = 0; i < a.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    auto c = a.file_corners(q);
    quads[a.tag(q)] = {a.tag(c[0]), a.tag(c[1]), a.tag(c[2]), a.tag(c[3])};
  }
  for (std::size_t i = 0; i < b.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    auto c = b.file_corners(q);
    EXPECT_EQ(quads[b.tag(q)], (std::array<std::size_t, 4>{b.tag(c[0]), b.tag(c[1]), b.tag(c[2]), b.tag(c[3])}));
  }
  ASSERT_EQ(doc.header.physical_names.size(), back.header.physical_names.size());
  for (std::size_t i = 0; i < doc.header.physical_names.size(); ++i) {
    EXPECT_EQ(doc.header.physical_names[i].name, back.header.physical_names[i].name);
    EXPECT_EQ(doc.header.physical_names[i].tag, back.header.physical_names[i].tag);
    EXPECT_EQ(doc.header.physical_names[i].dim, back.header.physical_names[i].dim);
  }
  EXPECT_TRUE(check_validity(b, back.build_problems).ok());
}

TEST_P(Models, GmshReadsOurFileWithTheSameContent) {
  const std::string path = meshed(GetParam());
  const MshDocument doc = read_document(path);
  gmsh::initialize();
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::open(path);
  std::vector<std::size_t> tags;
  std::vector<double> xyz, uvw;
  gmsh::model::mesh::getNodes(tags, xyz, uvw, -1, -1, false, false);
  std::vector<int> types;
  std::vector<std::vector<std::size_t>> etags, enodes;
  gmsh::model::mesh::getElements(types, etags, enodes, 2, -1);
  gmsh::vectorpair groups;
  gmsh::model::getPhysicalGroups(groups);
  std::map<std::string, int> names;
  for (auto [dim, tag] : groups) {
    std::string n;
    gmsh::model::getPhysicalName(dim, tag, n);
    names[n] = tag;
  }
  gmsh::finalize();
  EXPECT_EQ(tags.size(), doc.mesh.n_nodes());
  ASSERT_EQ(types.size(), 1u);
  EXPECT_EQ(types[0], 3);
  EXPECT_EQ(etags[0].size(), doc.mesh.n_quads());
  std::map<std::size_t, Vec3> pos;
  for (std::size_t i = 0; i < doc.mesh.node_capacity(); ++i)
    pos[doc.mesh.tag(Node(static_cast<std::uint32_t>(i)))] = doc.mesh.position(Node(static_cast<std::uint32_t>(i)));
  for (std::size_t i = 0; i < tags.size(); ++i) {
    const Vec3& p = pos[tags[i]];
    EXPECT_EQ(p.x(), xyz[3 * i]);
    EXPECT_EQ(p.y(), xyz[3 * i + 1]);
    EXPECT_EQ(p.z(), xyz[3 * i + 2]);
  }
  EXPECT_EQ(names.size(), doc.header.physical_names.size());
  for (const auto& pn : doc.header.physical_names) EXPECT_EQ(names.at(pn.name), pn.tag) << pn.name;
}

TEST_P(Models, MeshingIsDeterministic) {
  const std::string first = meshed(GetParam());
  const std::string again = scratch_dir("again") + "/m.msh";
  const RunResult r = run_cli({"mesh", model(GetParam()), "-o", again, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_text(first), read_text(again));
}

INSTANTIATE_TEST_SUITE_P(Geo, Models, ::testing::ValuesIn(all_models()), param_name);
