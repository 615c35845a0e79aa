// Bad input through the command line: a one-line message naming the problem, a documented exit
// code below 128, no output file, the input untouched.

#include <gtest/gtest.h>

#include "integration/support.h"
#include "quadlasso/core/errors.h"

using namespace quadlasso;
using namespace quadlasso::test;

namespace {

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

int code(ExitCode c) { return static_cast<int>(c); }

void expect_one_line(const RunResult& r, const std::string& needle) {
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_LT(r.exit_code, 128);
}

}  // namespace

TEST(CliErrors, MissingMesh) {
  const std::string dir = scratch_dir("missing");
  const RunResult r = run_cli({"quality", dir + "/nothing.msh"});
  EXPECT_EQ(r.exit_code, code(ExitCode::input_missing));
  expect_one_line(r, "nothing.msh");
}

TEST(CliErrors, EmptyMesh) {
  const std::string dir = scratch_dir("empty");
  write_text(dir + "/e.msh", "");
  const RunResult r = run_cli({"quality", dir + "/e.msh"});
  EXPECT_EQ(r.exit_code, code(ExitCode::input_format));
  expect_one_line(r, "e.msh");
}

TEST(CliErrors, TriangleMeshIsRefusedWithAHint) {
  const std::string dir = scratch_dir("tri");
  write_text(dir + "/t.msh", kTriangles);
  const RunResult r = run_cli({"quality", dir + "/t.msh"});
  EXPECT_EQ(r.exit_code, code(ExitCode::invalid_mesh));
  expect_one_line(r, "1 3-node triangle");
  EXPECT_NE(r.err.find("quadlasso mesh"), std::string::npos);
  const RunResult c = run_cli({"check", dir + "/t.msh"});
  EXPECT_EQ(c.exit_code, code(ExitCode::check_failed));
  EXPECT_NE(c.out.find("triangle"), std::string::npos);
  EXPECT_EQ(read_text(dir + "/t.msh"), kTriangles);
}

TEST(CliErrors, GeoSyntaxError) {
  const std::string dir = scratch_dir("syntax");
  write_text(dir + "/bad.geo", "Point(1) = {0,0,0};\nLine(1) = {1,2;\n");
  const RunResult r = run_cli({"mesh", dir + "/bad.geo", "-o", dir + "/out.msh"});
  EXPECT_EQ(r.exit_code, code(ExitCode::gmsh_failed));
  expect_one_line(r, "syntax error");
  EXPECT_FALSE(exists(dir + "/out.msh"));
}

TEST(CliErrors, MissingGeo) {
  const std::string dir = scratch_dir("nogeo");
  const RunResult r = run_cli({"mesh", dir + "/none.geo", "-o", dir + "/out.msh"});
  EXPECT_EQ(r.exit_code, code(ExitCode::input_missing));
  expect_one_line(r, "none.geo");
  EXPECT_FALSE(exists(dir + "/out.msh"));
}

TEST(CliErrors, OutputFolderMissing) {
  const std::string dir = scratch_dir("nofolder");
  const RunResult r = run_cli({"mesh", model("annulus.geo"), "-o", dir + "/no/such/out.msh"});
  EXPECT_EQ(r.exit_code, code(ExitCode::output_failed));
  expect_one_line(r, "does not exist");
}

TEST(CliErrors, UnknownOptionAndBadValues) {
  RunResult r = run_cli({"quality", "--frobnicate", "x.msh"});
  EXPECT_EQ(r.exit_code, code(ExitCode::usage));
  expect_one_line(r, "frobnicate");
  const std::string dir = scratch_dir("badvalue");
  r = run_cli({"mesh", model("annulus.geo"), "-o", dir + "/o.msh", "--algorithm", "delaunay"});
  EXPECT_EQ(r.exit_code, code(ExitCode::usage));
  expect_one_line(r, "delaunay");
  r = run_cli({"mesh", model("annulus.geo"), "-o", dir + "/o.msh", "--size-factor", "-1"});
  EXPECT_EQ(r.exit_code, code(ExitCode::usage));
  expect_one_line(r, "size-factor");
  EXPECT_FALSE(exists(dir + "/o.msh"));
}

TEST(CliErrors, NoCommand) {
  const RunResult r = run_cli({});
  EXPECT_EQ(r.exit_code, code(ExitCode::usage));
}
