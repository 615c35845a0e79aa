// The lasso method end to end through the command line, on every geo/ model: the paper's example
// reproduced, structured grids meeting their goal, and the invariants of DESIGN.md everywhere.

#include <gtest/gtest.h>

#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "integration/invariants.h"
#include "integration/support.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/io/msh_convert.h"

using namespace quadlasso;
using namespace quadlasso::test;

namespace {

nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(read_text(path)); }

Eigen::AlignedBox3d bounds(const QuadMesh& m) {
  Eigen::AlignedBox3d b;
  for (std::size_t i = 0; i < m.node_capacity(); ++i) b.extend(m.position(Node(static_cast<std::uint32_t>(i))));
  return b;
}

std::string box_spec(double x0, double y0, double x1, double y1) { return fmt::format("box:{},{},{},{}", x0, y0, x1, y1); }

// Coarsens through the command line and checks every invariant against the input.
void coarsen_and_check(const std::string& model_name, const std::string& region, const std::string& method,
                       double area_tolerance, const std::vector<std::string>& extra = {}) {
  SCOPED_TRACE(model_name + " " + region + " " + method);
  const std::string in = meshed(model_name);
  const std::string dir = scratch_dir("sweep");
  const std::string out = dir + "/out.msh";
  std::vector<std::string> args{"coarsen", in, "-o", out, "--region", region, "--method", method, "-q", "--report", dir + "/r.json"};
  args.insert(args.end(), extra.begin(), extra.end());
  const RunResult r = run_cli(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const MshDocument before = read_document(in);
  const MshDocument after = read_document(out);
  InvariantOptions opt;
  opt.area_tolerance = area_tolerance;
  const InvariantReport inv = check_invariants(before, after, region_tags(before, region), opt);
  EXPECT_TRUE(inv.ok()) << inv.text();
  const nlohmann::json rep = read_json(dir + "/r.json");
  EXPECT_EQ(rep["quads_before"].get<std::size_t>() - rep["removed"].get<std::size_t>(), after.mesh.n_quads());
  EXPECT_EQ(summarize_quality(after.mesh).inverted, 0u);
}

class Sweep : public ::testing::TestWithParam<std::string> {};

std::string param_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string s = info.param.substr(0, info.param.size() - 4);
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

}  // namespace

TEST(LassoMethod, PaperExampleOnAPavedDiskBeatsFiftyFourPercentInOnePass) {
  // The paper (section 4.4): a paved circular surface, an interior region of 109 quads, one pass
  // removes 59 of them. Here: the paved disk, the 113 quads whose centres lie within 0.25 of the
  // centre, one pass.
  const std::string in = meshed("disk.geo");
  const std::string dir = scratch_dir("paper");
  const std::string out = dir + "/out.msh";
  const RunResult r = run_cli({"coarsen", in, "-o", out, "--region", "disk:0,0,0.25", "--ratio", "0.65", "--max-passes", "1",
                               "--report", dir + "/r.json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json rep = read_json(dir + "/r.json");
  const double region = rep["region_before"].get<double>();
  const double removed = rep["removed"].get<double>();
  EXPECT_GE(region, 100);
  EXPECT_LE(region, 120);
  EXPECT_GT(removed / region, 0.54) << removed << " of " << region;
  EXPECT_EQ(rep["passes"].size(), 1u);
  const MshDocument before = read_document(in), after = read_document(out);
  EXPECT_GE(summarize_quality(after.mesh).min_scaled_jacobian, 0.3);
  InvariantOptions opt;
  opt.area_tolerance = 1e-9;
  const InvariantReport inv = check_invariants(before, after, region_tags(before, "disk:0,0,0.25"), opt);
  EXPECT_TRUE(inv.ok()) << inv.text();  // includes: no new interior node of valence 6 or more
}

TEST(LassoMethod, StructuredGridMeetsRatioInAnInteriorBox) {
  const std::string in = meshed("channel.geo");
  const std::string dir = scratch_dir("grid");
  const RunResult r = run_cli({"coarsen", in, "-o", dir + "/out.msh", "--region", "box:1,0.2,5,0.8", "--ratio", "0.5",
                               "--report", dir + "/r.json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json rep = read_json(dir + "/r.json");
  const long goal = rep["goal"].get<long>(), removed = rep["removed"].get<long>(), tol = rep["tolerance"].get<long>();
  EXPECT_TRUE(rep["reached"].get<bool>());
  EXPECT_LE(std::abs(removed - goal), tol) << removed << " removed for a goal of " << goal << " +- " << tol;
}

TEST(LassoMethod, StructuredGridMeetsRatioInABoxAcrossTheChannel) {
  // The box touches both walls: its lassos end on the boundary.
  const std::string in = meshed("channel.geo");
  const std::string dir = scratch_dir("grid-walls");
  const RunResult r = run_cli({"coarsen", in, "-o", dir + "/out.msh", "--region", "box:1,-1,5,2", "--ratio", "0.5",
                               "--report", dir + "/r.json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json rep = read_json(dir + "/r.json");
  const long goal = rep["goal"].get<long>(), removed = rep["removed"].get<long>(), tol = rep["tolerance"].get<long>();
  EXPECT_LE(std::abs(removed - goal), tol) << removed << " removed for a goal of " << goal << " +- " << tol;
  const MshDocument before = read_document(in), after = read_document(dir + "/out.msh");
  const InvariantReport inv = check_invariants(before, after, region_tags(before, "box:1,-1,5,2"));
  EXPECT_TRUE(inv.ok()) << inv.text();
}

TEST(LassoMethod, StructuredGridLandsWithinTheToleranceOfTheGoal) {
  // Boxes whose concentric rings share quads with node rings they cross: counted half with every
  // possible partner, the selection took 50 + 34 + 18 = 102 quads for 90 +- 9 asked.
  const std::string in = meshed("channel.geo");
  for (const char* box : {"box:1,0.2,2.5,0.8", "box:3,0.1,4.5,0.7", "box:1,0.25,4,0.75", "box:1,0.05,3.5,0.65"}) {
    SCOPED_TRACE(box);
    const std::string dir = scratch_dir("window");
    const RunResult r = run_cli({"coarsen", in, "-o", dir + "/out.msh", "--region", box, "--ratio", "0.5", "--report", dir + "/r.json", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json rep = read_json(dir + "/r.json");
    const long goal = rep["goal"].get<long>(), removed = rep["removed"].get<long>(), tol = rep["tolerance"].get<long>();
    EXPECT_LE(std::abs(removed - goal), tol) << removed << " removed for a goal of " << goal << " +- " << tol;
    EXPECT_TRUE(rep["reached"].get<bool>());
  }
}

TEST(LassoMethod, StructuredGridInAnInteriorBoxAtAHighFloorFindsThePullsThatKeepIt) {
  // At --min-quality 0.7 every lasso in an interior box projects below its floor (a plain corner
  // leaves 0.707 at best, and the projection's relaxation less): every candidate is uncertain, and
  // most real pulls are refused. The repair rounds try the neighbours of each refused pull until
  // some keep the floor, and the box's bounding lasso is offered straightened (the adaptive chord
  // method, where the part runs dry). Both boxes removed nothing before.
  const std::string in = meshed("channel.geo");
  const MshDocument before = read_document(in);
  for (const char* box : {"box:1,0.1,5,0.9", "box:2,0.2,4,0.8"}) {
    SCOPED_TRACE(box);
    const std::string dir = scratch_dir("high-floor");
    const RunResult r = run_cli({"coarsen", in, "-o", dir + "/out.msh", "--region", box, "--ratio", "0.5", "--min-quality", "0.7",
                                 "--report", dir + "/r.json", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const nlohmann::json rep = read_json(dir + "/r.json");
    const long goal = rep["goal"].get<long>(), removed = rep["removed"].get<long>(), tol = rep["tolerance"].get<long>();
    EXPECT_TRUE(rep["reached"].get<bool>()) << removed << " removed for a goal of " << goal << " +- " << tol;
    EXPECT_LE(std::abs(removed - goal), tol);
    long straightened = 0;
    for (const auto& p : rep["passes"]) straightened += p["straightened_pulled"].get<long>();
    EXPECT_GE(straightened, 1);
    const MshDocument after = read_document(dir + "/out.msh");
    EXPECT_GE(summarize_quality(after.mesh).min_scaled_jacobian, 0.7 - 1e-9);
    const InvariantReport inv = check_invariants(before, after, region_tags(before, box));
    EXPECT_TRUE(inv.ok()) << inv.text();
  }
}

TEST(LassoMethod, RelativeFloorCoarsensAShearedGridWhoseQuadsAreAllBelowTheQualityAsked) {
  // A structured grid on a parallelogram sheared to 11 degrees: every quad at scaled Jacobian
  // sin(11 deg) = 0.191, below the default --min-quality 0.3. The region is a band of rows across
  // the whole width (its lassos are rows, from wall to wall). Each pull must keep the lower of
  // 0.3 and the worst quality of its footprint before it.
  const std::string dir = scratch_dir("sheared");
  write_text(dir + "/sheared.geo", R"(SetFactory("Built-in");
a = 11 * Pi / 180;
dx = 1 / Tan(a);
Point(1) = {0, 0, 0}; Point(2) = {4, 0, 0}; Point(3) = {4 + dx, 1, 0}; Point(4) = {dx, 1, 0};
Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Transfinite Curve {1, 3} = 41;
Transfinite Curve {2, 4} = 21;
Transfinite Surface {1} = {1, 2, 3, 4};
Recombine Surface {1};
Physical Surface("sheared") = {1};
)");
  const std::string in = dir + "/sheared.msh", out = dir + "/out.msh";
  ASSERT_EQ(run_cli({"mesh", dir + "/sheared.geo", "-o", in, "-q"}).exit_code, 0);
  const MshDocument before = read_document(in);
  const QualitySummary q0 = summarize_quality(before.mesh);
  ASSERT_LT(q0.mean_scaled_jacobian, 0.3);
  ASSERT_LT(q0.min_scaled_jacobian, 0.2);
  const std::string region = "box:-1,0.3,10,0.7";
  const RunResult r = run_cli({"coarsen", in, "-o", out, "--region", region, "--ratio", "0.5", "--report", dir + "/r.json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("relative"), std::string::npos) << r.out;
  const nlohmann::json rep = read_json(dir + "/r.json");
  const double share = rep["removed"].get<double>() / rep["region_before"].get<double>();
  EXPECT_GE(share, 0.4) << rep["removed"] << " of " << rep["region_before"];
  EXPECT_DOUBLE_EQ(rep["min_quality"].get<double>(), 0.3);
  const double lowest = rep["lowest_floor"].get<double>();
  EXPECT_LT(lowest, 0.3);
  EXPECT_NEAR(lowest, q0.min_scaled_jacobian, 1e-6);
  const MshDocument after = read_document(out);
  EXPECT_GE(summarize_quality(after.mesh).min_scaled_jacobian, lowest - 1e-9);
  const InvariantReport inv = check_invariants(before, after, region_tags(before, region));
  EXPECT_TRUE(inv.ok()) << inv.text();  // includes: no new interior node of valence 6 or more
}

TEST(LassoMethod, SameInputAndOptionsGiveTheSameBytes) {
  const std::string in = meshed("plate-hole.geo");
  const std::string dir = scratch_dir("determinism");
  for (const char* name : {"/a.msh", "/b.msh"}) {
    const RunResult r = run_cli({"coarsen", in, "-o", dir + name, "--region", "box:-1.5,-0.8,0.2,0.8", "-q"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  EXPECT_EQ(read_text(dir + "/a.msh"), read_text(dir + "/b.msh"));
}

TEST(LassoMethod, OneTwoAndThreeThreadsGiveTheSameBytesAndTheSameLog) {
  // Patches are worked on in parallel and written in a fixed order: the mesh, the log and the
  // report's figures do not depend on the number of threads. Two models: a size field over the
  // plate with two holes (many parts, many patches) and the far field with exact geometry.
  struct Case {
    std::string model;
    std::vector<std::string> args;
  };
  const std::vector<Case> cases = {
      {"plate-holes.geo", {"--size-field", "0.06*(1+Step(x-2))"}},
      {"far-field.geo", {"--size-field", "0.19+0.19*Step(Sqrt((x-6)^2+(y-5)^2)-3)", "--geo", model("far-field.geo")}}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.model);
    const std::string in = meshed(c.model);
    const std::string dir = scratch_dir("threads");
    nlohmann::json first;
    for (int threads : {1, 2, 3}) {
      const std::string t = std::to_string(threads);
      std::vector<std::string> args = {"coarsen", in, "-o", dir + "/" + t + ".msh", "--log", dir + "/" + t + ".qlog",
                                       "--report", dir + "/" + t + ".json", "--threads", t, "-q"};
      args.insert(args.end(), c.args.begin(), c.args.end());
      const RunResult r = run_cli(args);
      ASSERT_EQ(r.exit_code, 0) << r.err;
      nlohmann::json rep = read_json(dir + "/" + t + ".json");
      if (threads == 1) {
        first = rep;
        EXPECT_GT(rep["removed"].get<std::size_t>(), 0u);
        continue;
      }
      EXPECT_EQ(read_text(dir + "/" + t + ".msh"), read_text(dir + "/1.msh")) << threads << " threads";
      EXPECT_EQ(read_text(dir + "/" + t + ".qlog"), read_text(dir + "/1.qlog")) << threads << " threads";
      EXPECT_EQ(rep["removed"], first["removed"]);
      EXPECT_EQ(rep["parts"], first["parts"]);
      ASSERT_EQ(rep["passes"].size(), first["passes"].size());
      for (std::size_t p = 0; p < rep["passes"].size(); ++p)
        for (const char* key : {"candidates", "chosen", "pulled", "refused", "repaired", "removed"})
          EXPECT_EQ(rep["passes"][p][key], first["passes"][p][key]) << key << " of pass " << p + 1;
    }
  }
}

TEST(LassoMethod, RegionAcrossTwoSurfacesOfOppositeOrientation) {
  coarsen_and_check("l-bracket.geo", "box:0,0,1.6,1.6", "lasso", 1e-9);
}

TEST(LassoMethod, WholeSurfaceByPhysicalName) { coarsen_and_check("l-bracket.geo", "physical:bracket", "lasso", 1e-9); }

TEST(LassoMethod, TiltedPlane) {
  const MshDocument d = read_document(meshed("tilted-plate.geo"));
  const auto b = bounds(d.mesh);
  coarsen_and_check("tilted-plate.geo", box_spec(b.min().x(), b.min().y(), b.center().x(), b.max().y()), "lasso", 1e-9);
}

TEST(LassoMethod, ImpossibleGoalGivesTheBestResultAndAWarning) {
  const std::string in = meshed("channel.geo");
  const std::string dir = scratch_dir("impossible");
  const RunResult r = run_cli({"coarsen", in, "-o", dir + "/out.msh", "--region", "box:2,0.2,3,0.8", "--goal", "100000"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("goal was not met"), std::string::npos) << r.err;
  EXPECT_TRUE(exists(dir + "/out.msh"));
}

TEST(LassoMethod, EverythingTooFineKeepsTheQualityFloorOnAPavedDisk) {
  // Every quad too fine, pass after pass: many lassos are pulled together, which can leave worse
  // quads than any of them alone did. The floor holds for the joint result (it once fell to 0.05).
  const std::string in = meshed("disk.geo");
  const std::string dir = scratch_dir("floor");
  const RunResult r = run_cli({"coarsen", in, "-o", dir + "/out.msh", "--size-field", "100", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const MshDocument before = read_document(in), after = read_document(dir + "/out.msh");
  EXPECT_LT(after.mesh.n_quads(), before.mesh.n_quads() / 4);
  EXPECT_GE(summarize_quality(after.mesh).min_scaled_jacobian, 0.3);
  InvariantOptions opt;
  opt.area_tolerance = 1e-9;
  const InvariantReport inv = check_invariants(before, after, all_quad_tags(before), opt);
  EXPECT_TRUE(inv.ok()) << inv.text();
}

TEST(LassoMethod, EmptyRegionIsRefused) {
  const std::string in = meshed("channel.geo");
  const std::string dir = scratch_dir("empty-region");
  const RunResult r = run_cli({"coarsen", in, "-o", dir + "/out.msh", "--region", "box:100,100,101,101"});
  EXPECT_EQ(r.exit_code, static_cast<int>(ExitCode::bad_spec));
  EXPECT_NE(r.err.find("selects no quads"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(dir + "/out.msh"));
}

TEST(AdaptiveChordMethod, PullsClosedChordsInAStructuredBox) {
  const std::string in = meshed("channel.geo");
  const std::string dir = scratch_dir("adaptive");
  const RunResult r = run_cli({"coarsen", in, "-o", dir + "/out.msh", "--region", "box:1,0.2,5,0.8", "--method",
                               "adaptive-chord", "--report", dir + "/r.json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json rep = read_json(dir + "/r.json");
  EXPECT_GT(rep["removed"].get<long>(), 0);
  const MshDocument before = read_document(in), after = read_document(dir + "/out.msh");
  EXPECT_TRUE(check_invariants(before, after, region_tags(before, "box:1,0.2,5,0.8")).ok());
}

TEST_P(Sweep, InvariantsHoldForSeveralRegionsAndBothMethods) {
  const std::string model_name = GetParam();
  const MshDocument d = read_document(meshed(model_name));
  const auto b = bounds(d.mesh);
  const Vec3 lo = b.min(), hi = b.max(), c = b.center(), size = hi - lo;
  const double tol = 1e-9;  // curved boundaries keep their nodes: the area is exact too
  // An interior box, a box on the domain boundary, and every quad of the model; for a 3-D shell
  // the boxes take z too (and the interior one spans it, so that it meets the shell).
  std::vector<std::string> regions{
      box_spec(lo.x() + 0.2 * size.x(), lo.y() + 0.2 * size.y(), c.x(), c.y() + 0.2 * size.y()),
      box_spec(lo.x() - 1, lo.y() - 1, lo.x() + 0.4 * size.x(), hi.y() + 1),
      box_spec(lo.x() - 1, lo.y() - 1, hi.x() + 1, hi.y() + 1)};
  if (size.z() > 1e-6 * size.norm())
    regions = {fmt::format("box:{},{},{},{},{},{}", lo.x() - 1, lo.y() - 1, lo.z() + 0.2 * size.z(), hi.x() + 1, hi.y() + 1,
                           c.z() + 0.2 * size.z()),
               fmt::format("box:{},{},{},{},{},{}", lo.x() - 1, lo.y() - 1, lo.z() - 1, lo.x() + 0.4 * size.x(), hi.y() + 1,
                           hi.z() + 1),
               fmt::format("box:{},{},{},{},{},{}", lo.x() - 1, lo.y() - 1, lo.z() - 1, hi.x() + 1, hi.y() + 1, hi.z() + 1)};
  for (const std::string& region : regions)
    for (const char* method : {"lasso", "adaptive-chord"}) coarsen_and_check(model_name, region, method, tol, {"--ratio", "0.4"});
}

INSTANTIATE_TEST_SUITE_P(Geo, Sweep, ::testing::ValuesIn(all_models()), param_name);
