// Bad input, end to end through the command line (invariant 5 of DESIGN.md): for every case, a
// one-line message on stderr that names the problem, the documented exit code (1..127), no output
// file (and no temporary left beside it), and every input byte for byte as it was.

#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <random>

#include <fmt/format.h>

#include "integration/reliability_support.h"
#include "integration/support.h"
#include "quadlasso/core/errors.h"

using namespace quadlasso;
using namespace quadlasso::test;

namespace {

namespace fs = std::filesystem;

int code(ExitCode c) { return static_cast<int>(c); }

// A folder for one case. Inputs put in it are recorded; expect_refused() checks that the run left
// them untouched and added nothing to the folder (no output, no temporary).
class Scene {
 public:
  explicit Scene(const std::string& name) : dir_(scratch_dir(name)) {}

  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  const std::string& dir() const { return dir_; }

  //! Writes an input file and records its bytes.
  std::string input(const std::string& name, const std::string& bytes) {
    const std::string p = path(name);
    write_text(p, bytes);
    inputs_[p] = bytes;
    return p;
  }
  //! A copy of a meshed model as an input.
  std::string mesh_input(const std::string& model_name, const std::string& name = "in.msh") {
    return input(name, read_text(meshed(model_name)));
  }
  //! Records the folder's listing: after the run it must be the same.
  void freeze() { listing_ = list_dir(dir_); frozen_ = true; }

  void expect_untouched() const {
    for (const auto& [p, bytes] : inputs_) EXPECT_EQ(read_text(p), bytes) << p << " was changed";
    if (frozen_) {
      EXPECT_EQ(list_dir(dir_), listing_) << "the run added or removed files in " << dir_;
    }
  }

 private:
  std::string dir_;
  std::map<std::string, std::string> inputs_;
  std::vector<std::string> listing_;
  bool frozen_ = false;
};

// The checks every refused run must pass. `needles`: words the message must contain (the file,
// option or value at fault).
void expect_refused(const RunResult& r, ExitCode expected, const std::vector<std::string>& needles,
                    const Scene& scene) {
  EXPECT_EQ(r.exit_code, code(expected)) << r.err;
  EXPECT_GE(r.exit_code, 1);
  EXPECT_LE(r.exit_code, 127);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "not one line:\n" << r.err;
  EXPECT_EQ(r.err.rfind("quadlasso: error: ", 0), 0u) << r.err;
  EXPECT_LT(r.err.size(), 600u) << "not a short message:\n" << r.err;
  for (const std::string& n : needles) EXPECT_NE(r.err.find(n), std::string::npos) << "'" << n << "' not in: " << r.err;
  scene.expect_untouched();
}

// ---------------------------------------------------------------- small hand-made meshes

// A grid of n x n unit quads in z = 0 (node tag j*(n+1)+i+1 at (i, j); quad tags from 1), written
// as msh 4.1 with every node on surface 1. Edits plant one defect each.
struct Grid {
  int n = 3;
  std::vector<std::array<double, 3>> nodes;
  std::vector<std::array<std::size_t, 4>> quads;
  std::vector<std::array<std::size_t, 3>> triangles;

  explicit Grid(int cells = 3) : n(cells) {
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) nodes.push_back({double(i), double(j), 0.0});
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const std::size_t a = static_cast<std::size_t>(j * (n + 1) + i + 1);
        quads.push_back({a, a + 1, a + 1 + static_cast<std::size_t>(n + 1), a + static_cast<std::size_t>(n + 1)});
      }
  }
  std::size_t node(int i, int j) const { return static_cast<std::size_t>(j * (n + 1) + i + 1); }
  std::size_t add_node(double x, double y) {
    nodes.push_back({x, y, 0.0});
    return nodes.size();
  }

  std::string msh() const {
    std::string s = "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Entities\n0 0 1 0\n";
    s += fmt::format("1 0 0 0 {} {} 0 0 0\n$EndEntities\n", n, n);
    s += fmt::format("$Nodes\n1 {} 1 {}\n2 1 0 {}\n", nodes.size(), nodes.size(), nodes.size());
    for (std::size_t i = 0; i < nodes.size(); ++i) s += fmt::format("{}\n", i + 1);
    for (const auto& p : nodes) s += fmt::format("{} {} {}\n", p[0], p[1], p[2]);
    s += "$EndNodes\n";
    const std::size_t ne = quads.size() + triangles.size();
    s += fmt::format("$Elements\n{} {} 1 {}\n", triangles.empty() ? 1 : 2, ne, ne);
    s += fmt::format("2 1 3 {}\n", quads.size());
    std::size_t tag = 0;
    for (const auto& q : quads) s += fmt::format("{} {} {} {} {}\n", ++tag, q[0], q[1], q[2], q[3]);
    if (!triangles.empty()) {
      s += fmt::format("2 1 2 {}\n", triangles.size());
      for (const auto& t : triangles) s += fmt::format("{} {} {} {}\n", ++tag, t[0], t[1], t[2]);
    }
    s += "$EndElements\n";
    return s;
  }
};

const char* kTriangles = R"($MeshFormat
4.1 0 8
$EndMeshFormat
$Entities
0 0 1 0
1 0 0 0 1 1 0 0 0
$EndEntities
$Nodes
1 3 1 3
2 1 0 3
1
2
3
0 0 0
1 0 0
0 1 0
$EndNodes
$Elements
1 1 1 1
2 1 2 1
1 1 2 3
$EndElements
)";

// Bytes from a fixed seed: the same "random" file on every run.
std::string random_bytes(std::size_t n, std::uint32_t seed) {
  std::mt19937 gen(seed);
  std::string s(n, '\0');
  for (char& c : s) c = static_cast<char>(gen() & 0xff);
  return s;
}

// coarsen IN -o DIR/out.msh --region box:... (the region covers the small grids) plus `extra`.
std::vector<std::string> coarsen_args(const std::string& in, const Scene& s, std::vector<std::string> extra = {},
                                      const std::string& region = "box:-100,-100,100,100") {
  std::vector<std::string> a{"coarsen", in, "-o", s.path("out.msh"), "-q"};
  if (!region.empty()) {
    a.push_back("--region");
    a.push_back(region);
  }
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

}  // namespace

// ---------------------------------------------------------------- the .msh file itself

TEST(BadInput, MeshFileMissing) {
  Scene s("missing-msh");
  s.freeze();
  const RunResult r = run_cli(coarsen_args(s.path("nothing.msh"), s));
  expect_refused(r, ExitCode::input_missing, {"nothing.msh", "No such file"}, s);
}

TEST(BadInput, MeshFileEmpty) {
  Scene s("empty-msh");
  const std::string in = s.input("empty.msh", "");
  s.freeze();
  expect_refused(run_cli(coarsen_args(in, s)), ExitCode::input_format, {"empty.msh", "empty"}, s);
}

TEST(BadInput, MeshFileUnreadable) {
  std::string why;
  if (!file_permissions_can_apply(&why)) GTEST_SKIP() << why;
  Scene s("unreadable-msh");
  const std::string in = s.mesh_input("disk.geo");
  ::chmod(in.c_str(), 0);
  s.freeze();
  SpawnOptions opt;
  opt.obey_permissions = true;
  const RunResult r = run_cli_with(coarsen_args(in, s, {}, "disk:0,0,0.3"), opt);
  ::chmod(in.c_str(), 0644);
  expect_refused(r, ExitCode::input_missing, {"in.msh", "Permission denied"}, s);
}

TEST(BadInput, MeshFileIsAFolder) {
  Scene s("folder-msh");
  fs::create_directory(s.path("in.msh"));
  s.freeze();
  expect_refused(run_cli(coarsen_args(s.path("in.msh"), s)), ExitCode::input_missing, {"in.msh", "folder"}, s);
}

TEST(BadInput, MeshFileTruncated) {
  Scene s("truncated-msh");
  const std::string full = read_text(meshed("disk.geo"));
  // Cut in the node coordinates, in the element list, and just before the last section end.
  const std::size_t cuts[] = {full.find("$Nodes") + 200, full.find("$Elements") + 300, full.size() - 5};
  for (std::size_t cut : cuts) {
    SCOPED_TRACE(cut);
    const std::string in = s.input(fmt::format("cut{}.msh", cut), full.substr(0, cut));
    s.freeze();
    expect_refused(run_cli(coarsen_args(in, s, {}, "disk:0,0,0.3")), ExitCode::input_format,
                   {fmt::format("cut{}.msh", cut)}, s);
  }
}

TEST(BadInput, MeshFileRandomBytes) {
  Scene s("random-msh");
  const std::string in = s.input("noise.msh", random_bytes(4096, 9));
  const std::string tail = s.input("noise-after-header.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n" +
                                                                  random_bytes(4096, 10));
  s.freeze();
  expect_refused(run_cli(coarsen_args(in, s)), ExitCode::input_format, {"noise.msh", "not a Gmsh .msh file"}, s);
  expect_refused(run_cli(coarsen_args(tail, s)), ExitCode::input_format, {"noise-after-header.msh", "$Nodes"}, s);
}

TEST(BadInput, MeshFileBinaryOrUnsupportedVersion) {
  Scene s("version-msh");
  const std::string bin = s.input("bin.msh", "$MeshFormat\n4.1 1 8\n\x01\x00\x00\x00\n$EndMeshFormat\n");
  const std::string v3 = s.input("v3.msh", "$MeshFormat\n3.0 0 8\n$EndMeshFormat\n");
  s.freeze();
  expect_refused(run_cli(coarsen_args(bin, s)), ExitCode::input_format, {"bin.msh", "binary"}, s);
  expect_refused(run_cli(coarsen_args(v3, s)), ExitCode::input_format, {"v3.msh", "3.0"}, s);
}

// ---------------------------------------------------------------- meshes that are not all-quad or not valid

TEST(BadInput, SmallGridFixtureIsValid) {
  // The defects below are planted in this grid: it must be valid itself.
  Scene s("grid-ok");
  const std::string in = s.input("grid.msh", Grid().msh());
  const RunResult r = run_cli({"check", in, "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
}

TEST(BadInput, TriangleMesh) {
  Scene s("tri-msh");
  const std::string in = s.input("t.msh", kTriangles);
  s.freeze();
  expect_refused(run_cli(coarsen_args(in, s)), ExitCode::invalid_mesh, {"t.msh", "1 3-node triangle", "all-quad"}, s);
}

TEST(BadInput, MixedMesh) {
  Scene s("mixed-msh");
  Grid g;
  const std::size_t a = g.add_node(4, 0), b = g.add_node(4, 1);
  g.triangles.push_back({g.node(3, 0), a, b});
  const std::string in = s.input("mixed.msh", g.msh());
  s.freeze();
  expect_refused(run_cli(coarsen_args(in, s)), ExitCode::invalid_mesh,
                 {"mixed.msh", "1 3-node triangle", "9 4-node quadrangles"}, s);
}

TEST(BadInput, InvertedQuad) {
  Scene s("inverted-msh");
  Grid g;
  // The centre-left interior node pushed past its right neighbour: the quads on its right fold.
  g.nodes[g.node(1, 1) - 1] = {2.5, 1.0, 0.0};
  const std::string in = s.input("inverted.msh", g.msh());
  s.freeze();
  expect_refused(run_cli(coarsen_args(in, s)), ExitCode::invalid_mesh, {"inverted.msh", "invert"}, s);
}

TEST(BadInput, DegenerateQuad) {
  Scene s("degenerate-msh");
  Grid g;
  g.quads[0][2] = g.quads[0][1];  // a corner repeated
  const std::string in = s.input("degenerate.msh", g.msh());
  s.freeze();
  expect_refused(run_cli(coarsen_args(in, s)), ExitCode::invalid_mesh, {"degenerate.msh", "degenerate"}, s);
}

TEST(BadInput, DuplicatedQuad) {
  Scene s("duplicate-msh");
  Grid g;
  g.quads.push_back(g.quads[4]);
  const std::string in = s.input("duplicate.msh", g.msh());
  s.freeze();
  expect_refused(run_cli(coarsen_args(in, s)), ExitCode::invalid_mesh, {"duplicate.msh"}, s);
}

TEST(BadInput, ThreeQuadsOnOneEdge) {
  Scene s("nonmanifold-msh");
  Grid g;
  // A third quad on the interior edge (1,1)-(2,1), lying over the quad below it.
  const std::size_t a = g.add_node(2, 0.5), b = g.add_node(1, 0.5);
  g.quads.push_back({g.node(1, 1), b, a, g.node(2, 1)});
  const std::string in = s.input("three.msh", g.msh());
  s.freeze();
  expect_refused(run_cli(coarsen_args(in, s)), ExitCode::invalid_mesh, {"three.msh"}, s);
}

TEST(BadInput, NodeTagThatDoesNotExist) {
  Scene s("badnode-msh");
  Grid g;
  g.quads[4][2] = 99;
  const std::string in = s.input("badnode.msh", g.msh());
  s.freeze();
  expect_refused(run_cli(coarsen_args(in, s)), ExitCode::input_format, {"badnode.msh", "node 99"}, s);
}

TEST(BadInput, OtherCommandsRefuseTheSameMeshes) {
  // quality, chords and render share the reader: the same codes, and render writes nothing.
  Scene s("other-cmds");
  Grid g;
  g.quads[0][2] = g.quads[0][1];
  const std::string bad = s.input("degenerate.msh", g.msh());
  const std::string tri = s.input("t.msh", kTriangles);
  const std::string empty = s.input("e.msh", "");
  s.freeze();
  expect_refused(run_cli({"quality", tri, "-q"}), ExitCode::invalid_mesh, {"t.msh"}, s);
  expect_refused(run_cli({"chords", empty, "-q"}), ExitCode::input_format, {"e.msh"}, s);
  expect_refused(run_cli({"render", tri, "-o", s.path("t.svg"), "-q"}), ExitCode::invalid_mesh, {"t.msh"}, s);
  const RunResult c = run_cli({"check", bad, "-q"});
  EXPECT_EQ(c.exit_code, code(ExitCode::check_failed)) << c.out << c.err;
  EXPECT_NE(c.out.find("degenerate"), std::string::npos) << c.out;
  s.expect_untouched();
}

// ---------------------------------------------------------------- .geo models

TEST(BadInput, GeoSyntaxError) {
  Scene s("geo-syntax");
  const std::string geo = s.input("bad.geo", "Point(1) = {0,0,0};\nLine(1) = {1,2;\n");
  s.freeze();
  expect_refused(run_cli({"mesh", geo, "-o", s.path("out.msh")}), ExitCode::gmsh_failed, {"syntax error"}, s);
}

TEST(BadInput, GeoMissing) {
  Scene s("geo-missing");
  s.freeze();
  expect_refused(run_cli({"mesh", s.path("none.geo"), "-o", s.path("out.msh")}), ExitCode::input_missing,
                 {"none.geo", "no such file"}, s);
}

TEST(BadInput, GeoUnreadable) {
  std::string why;
  if (!file_permissions_can_apply(&why)) GTEST_SKIP() << why;
  Scene s("geo-unreadable");
  const std::string geo = s.input("m.geo", read_text(model("annulus.geo")));
  ::chmod(geo.c_str(), 0);
  s.freeze();
  SpawnOptions opt;
  opt.obey_permissions = true;
  const RunResult r = run_cli_with({"mesh", geo, "-o", s.path("out.msh")}, opt);
  ::chmod(geo.c_str(), 0644);
  expect_refused(r, ExitCode::input_missing, {"m.geo", "Permission denied"}, s);
}

TEST(BadInput, GeoWithoutSurfaces) {
  Scene s("geo-nosurface");
  const std::string geo = s.input("line.geo", "Point(1) = {0,0,0,0.1};\nPoint(2) = {1,0,0,0.1};\nLine(1) = {1,2};\n");
  s.freeze();
  const RunResult r = run_cli({"mesh", geo, "-o", s.path("out.msh")});
  EXPECT_NE(r.exit_code, 0);
  expect_refused(r, static_cast<ExitCode>(r.exit_code), {}, s);
  EXPECT_TRUE(r.exit_code == code(ExitCode::invalid_mesh) || r.exit_code == code(ExitCode::gmsh_failed)) << r.err;
}

// ---------------------------------------------------------------- regions

TEST(BadInput, RegionMalformed) {
  Scene s("region-malformed");
  const std::string in = s.mesh_input("disk.geo");
  s.freeze();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"box:0,0,1", "expected 4 or 6 numbers"},      {"box:a,0,1,1", "'a' is not a number"},
      {"box:0,0,1,1,2", "got 5"},               {"box:1,0,0,1", "x0 <= x1"},
      {"box:0,0,nan,1", "not a number"},        {"box:0,0,inf,1", "not a number"},
      {"disk:0,0,-1", "radius must be positive"}, {"disk:0,0,0", "radius must be positive"},
      {"disk", "KIND:VALUES"},                  {"surface:one", "not a surface tag"},
      {"physical:nosuch", "no physical surface named 'nosuch'"}, {"physical:77", "no physical surface group 77"},
  };
  for (const auto& [spec, needle] : cases) {
    SCOPED_TRACE(spec);
    expect_refused(run_cli(coarsen_args(in, s, {}, spec)), ExitCode::bad_spec, {spec, needle}, s);
  }
}

TEST(BadInput, RegionOfUnknownKind) {
  Scene s("region-kind");
  const std::string in = s.mesh_input("disk.geo");
  s.freeze();
  expect_refused(run_cli(coarsen_args(in, s, {}, "circle:0,0,1")), ExitCode::bad_spec, {"unknown kind 'circle'"}, s);
}

TEST(BadInput, RegionEmpty) {
  Scene s("region-empty");
  const std::string in = s.mesh_input("disk.geo");
  s.freeze();
  expect_refused(run_cli(coarsen_args(in, s, {}, "+")), ExitCode::bad_spec, {"empty"}, s);
  expect_refused(run_cli(coarsen_args(in, s, {}, " ")), ExitCode::bad_spec, {"empty"}, s);
  // An elements file with no tags selects nothing.
  const std::string none = s.input("none.txt", "# nothing\n");
  s.freeze();
  expect_refused(run_cli(coarsen_args(in, s, {}, "elements:" + none)), ExitCode::bad_spec, {"selects no quads"}, s);
}

TEST(BadInput, RegionOutsideTheMesh) {
  Scene s("region-outside");
  const std::string in = s.mesh_input("disk.geo");
  s.freeze();
  expect_refused(run_cli(coarsen_args(in, s, {}, "box:10,10,11,11")), ExitCode::bad_spec, {"selects no quads"}, s);
  expect_refused(run_cli(coarsen_args(in, s, {}, "disk:5,5,0.5")), ExitCode::bad_spec, {"selects no quads"}, s);
  expect_refused(run_cli(coarsen_args(in, s, {}, "surface:42")), ExitCode::bad_spec, {"no surface 42"}, s);
}

TEST(BadInput, RegionElementsFileMissingOrMalformed) {
  Scene s("region-elements");
  const std::string in = s.mesh_input("disk.geo");
  const std::string bad = s.input("bad.txt", "12\nseven\n");
  s.freeze();
  expect_refused(run_cli(coarsen_args(in, s, {}, "elements:" + s.path("nofile.txt"))), ExitCode::bad_spec,
                 {"nofile.txt"}, s);
  expect_refused(run_cli(coarsen_args(in, s, {}, "elements:" + bad)), ExitCode::bad_spec, {"bad.txt:2", "'seven'"}, s);
}

TEST(BadInput, NoRegion) {
  Scene s("no-region");
  const std::string in = s.mesh_input("disk.geo");
  s.freeze();
  expect_refused(run_cli(coarsen_args(in, s, {}, "")), ExitCode::usage, {"--region"}, s);
}

// ---------------------------------------------------------------- option values

TEST(BadInput, RatioOutOfRange) {
  Scene s("ratio");
  const std::string in = s.mesh_input("disk.geo");
  s.freeze();
  for (const char* v : {"0", "1", "1.5", "-0.2", "nan", "inf"}) {
    SCOPED_TRACE(v);
    expect_refused(run_cli(coarsen_args(in, s, {"--ratio", v}, "disk:0,0,0.3")), ExitCode::usage, {"--ratio"}, s);
  }
  expect_refused(run_cli(coarsen_args(in, s, {"--ratio", "half"}, "disk:0,0,0.3")), ExitCode::usage,
                 {"--ratio", "half"}, s);
}

TEST(BadInput, MinQualityOutOfRange) {
  Scene s("minq");
  const std::string in = s.mesh_input("disk.geo");
  s.freeze();
  for (const char* v : {"-0.1", "1", "2", "nan"}) {
    SCOPED_TRACE(v);
    expect_refused(run_cli(coarsen_args(in, s, {"--min-quality", v}, "disk:0,0,0.3")), ExitCode::usage,
                   {"--min-quality"}, s);
  }
}

TEST(BadInput, OtherCoarsenOptionsOutOfRange) {
  Scene s("coarsen-options");
  const std::string in = s.mesh_input("disk.geo");
  s.freeze();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--ratio", "0.5", "--goal", "10"}, "not both"}, {{"--goal", "0"}, "--goal"},
      {{"--goal", "-3"}, "--goal"},                     {{"--tolerance", "-5"}, "--tolerance"},
      {{"--max-passes", "-1"}, "--max-passes"},         {{"--max-valence", "3"}, "--max-valence"},
      {{"--method", "magic"}, "magic"},                 {{"--format", "msh3"}, "msh3"},
      {{"--quality-ops", "teleport"}, "teleport"},
  };
  for (const auto& [extra, needle] : cases) {
    SCOPED_TRACE(needle);
    expect_refused(run_cli(coarsen_args(in, s, extra, "disk:0,0,0.3")), ExitCode::usage, {needle}, s);
  }
}

TEST(BadInput, UnknownOptionsAndCommands) {
  Scene s("unknown");
  const std::string in = s.mesh_input("disk.geo");
  s.freeze();
  expect_refused(run_cli(coarsen_args(in, s, {"--frobnicate"}, "disk:0,0,0.3")), ExitCode::usage, {"frobnicate"}, s);
  expect_refused(run_cli({"frobnicate", in}), ExitCode::usage, {"frobnicate"}, s);
  expect_refused(run_cli({"coarsen", in, "--region", "disk:0,0,0.3"}), ExitCode::usage, {"--output"}, s);
  expect_refused(run_cli({"mesh", model("annulus.geo"), "-o", s.path("o.msh"), "--size-factor", "0"}),
                 ExitCode::usage, {"size-factor"}, s);
  expect_refused(run_cli({"mesh", model("annulus.geo"), "-o", s.path("o.msh"), "--algorithm", "delaunay"}),
                 ExitCode::usage, {"delaunay"}, s);
  expect_refused(run_cli({"render", in, "-o", s.path("o.svg"), "--width", "5"}), ExitCode::usage, {"--width"}, s);
}

// ---------------------------------------------------------------- outputs

TEST(BadInput, OutputFolderDoesNotExist) {
  Scene s("out-nofolder");
  const std::string in = s.mesh_input("disk.geo");
  s.freeze();
  RunResult r = run_cli({"coarsen", in, "-o", s.path("no/such/out.msh"), "--region", "disk:0,0,0.3", "-q"});
  expect_refused(r, ExitCode::output_failed, {"no/such", "does not exist"}, s);
  r = run_cli({"mesh", model("annulus.geo"), "-o", s.path("no/such/out.msh"), "-q"});
  expect_refused(r, ExitCode::output_failed, {"does not exist"}, s);
  r = run_cli({"render", in, "-o", s.path("no/such/out.svg"), "-q"});
  expect_refused(r, ExitCode::output_failed, {"does not exist"}, s);
}

TEST(BadInput, OutputPathIsAFolder) {
  Scene s("out-isfolder");
  const std::string in = s.mesh_input("disk.geo");
  fs::create_directory(s.path("out.msh"));
  s.freeze();
  expect_refused(run_cli(coarsen_args(in, s, {}, "disk:0,0,0.3")), ExitCode::output_failed, {"out.msh", "folder"}, s);
  EXPECT_TRUE(fs::is_directory(s.path("out.msh")));
}

TEST(BadInput, OutputFolderReadOnly) {
  std::string why;
  if (!file_permissions_can_apply(&why)) GTEST_SKIP() << why;
  Scene s("out-readonly");
  const std::string in = s.mesh_input("disk.geo");
  const std::string ro = s.path("ro");
  fs::create_directory(ro);
  ::chmod(ro.c_str(), 0555);
  s.freeze();
  SpawnOptions opt;
  opt.obey_permissions = true;
  const RunResult r = run_cli_with({"coarsen", in, "-o", ro + "/out.msh", "--region", "disk:0,0,0.3", "-q"}, opt);
  const RunResult m = run_cli_with({"mesh", model("annulus.geo"), "-o", ro + "/m.msh", "-q"}, opt);
  ::chmod(ro.c_str(), 0755);
  expect_refused(r, ExitCode::output_failed, {"out.msh", "Permission denied"}, s);
  expect_refused(m, ExitCode::output_failed, {"m.msh", "Permission denied"}, s);
  EXPECT_TRUE(list_dir(ro).empty());
}

TEST(BadInput, ReportOrPictureFolderMissingWritesNoMesh) {
  // Every output of a run is written or none is: a bad --report path must not leave the mesh.
  Scene s("out-report");
  const std::string in = s.mesh_input("disk.geo");
  s.freeze();
  RunResult r = run_cli(coarsen_args(in, s, {"--report", s.path("no/r.json")}, "disk:0,0,0.3"));
  expect_refused(r, ExitCode::output_failed, {"r.json", "does not exist"}, s);
  r = run_cli(coarsen_args(in, s, {"--svg", s.path("no/p.svg")}, "disk:0,0,0.3"));
  expect_refused(r, ExitCode::output_failed, {"p.svg", "does not exist"}, s);
}

TEST(BadInput, WriteFailsPartWayFileSizeLimit) {
  // A file-size limit (ulimit -f) makes the write fail part-way, as a full disk does, without
  // needing privileges. The limit applies to the command only.
  Scene s("out-fsize");
  const std::string in = s.mesh_input("disk.geo");
  ASSERT_GT(read_text(in).size(), 20000u);
  s.freeze();
  SpawnOptions opt;
  opt.file_size_limit = 16384;
  const RunResult r = run_cli_with(coarsen_args(in, s, {}, "disk:0,0,0.3"), opt);
  expect_refused(r, ExitCode::output_failed, {"out.msh", "File too large"}, s);
  // Meshing: Gmsh writes its file first and is the one stopped by the limit; that is reported.
  const RunResult m = run_cli_with({"mesh", model("disk.geo"), "-o", s.path("m.msh"), "-q"}, opt);
  expect_refused(m, ExitCode::gmsh_failed, {"Gmsh crashed (File size limit exceeded)", "disk.geo"}, s);
}

TEST(BadInput, WriteFailsPartWayDiskFull) {
  // A real full disk: a 16 KiB tmpfs, mounted in this test's own mount namespace.
  Scene s("out-full");
  const std::string in = s.mesh_input("disk.geo");
  const std::string full = s.path("full");
  fs::create_directory(full);
  std::string why;
  if (!mount_tmpfs(full, 16384, &why)) GTEST_SKIP() << why << " (the file-size-limit test covers the same path)";
  s.freeze();
  const RunResult r = run_cli({"coarsen", in, "-o", full + "/out.msh", "--region", "disk:0,0,0.3", "-q"});
  const std::vector<std::string> left = list_dir(full);
  unmount(full);
  expect_refused(r, ExitCode::output_failed, {"out.msh", "No space left on device"}, s);
  EXPECT_TRUE(left.empty()) << left.front();
}
