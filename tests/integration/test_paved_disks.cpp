// One pass of the lasso method on paved disks of three sizes, one with an off-centre hole: the
// paper's share (section 4.4: 59 of 109 quads, 54 %) on each, the quality floor kept and no new
// interior node of valence 6 or more.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "integration/invariants.h"
#include "integration/support.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/io/msh_convert.h"

using namespace quadlasso;
using namespace quadlasso::test;

namespace {

// A disk of radius `r` meshed at size `lc`, with a hole of radius `hr` at (hx, hy) when hr > 0.
std::string disk_geo(double r, double lc, double hx = 0, double hy = 0, double hr = 0) {
  std::string s = "SetFactory(\"Built-in\");\n";
  s += "R = " + std::to_string(r) + "; lc = " + std::to_string(lc) + ";\n";
  s += R"(Point(1) = {0, 0, 0, lc}; Point(2) = {R, 0, 0, lc}; Point(3) = {0, R, 0, lc};
Point(4) = {-R, 0, 0, lc}; Point(5) = {0, -R, 0, lc};
Circle(1) = {2, 1, 3}; Circle(2) = {3, 1, 4}; Circle(3) = {4, 1, 5}; Circle(4) = {5, 1, 2};
Curve Loop(1) = {1, 2, 3, 4};
)";
  if (hr > 0) {
    s += "cx = " + std::to_string(hx) + "; cy = " + std::to_string(hy) + "; r = " + std::to_string(hr) + ";\n";
    s += R"(Point(6) = {cx, cy, 0, lc}; Point(7) = {cx + r, cy, 0, lc}; Point(8) = {cx, cy + r, 0, lc};
Point(9) = {cx - r, cy, 0, lc}; Point(10) = {cx, cy - r, 0, lc};
Circle(5) = {7, 6, 8}; Circle(6) = {8, 6, 9}; Circle(7) = {9, 6, 10}; Circle(8) = {10, 6, 7};
Curve Loop(2) = {5, 6, 7, 8};
Plane Surface(1) = {1, 2};
)";
  } else {
    s += "Plane Surface(1) = {1};\n";
  }
  s += "Physical Surface(\"disk\") = {1};\n";
  return s;
}

// Each asks for more than one pass can give (`ratio`), so that the pass is limited by what is
// feasible; the selection's search is bounded, so the share it finds moves by a few quads with
// the goal (the wide disk: 92 of 165 at 0.65, 86 at 0.8; the holed one 97 of 176 at 0.8).
struct DiskCase {
  std::string name, geo, region, ratio;
};

// Meshes the case, coarsens its region in one pass and checks the floor and the invariants;
// returns the report.
nlohmann::json one_pass(const DiskCase& c) {
  const std::string dir = scratch_dir("paved-" + c.name);
  std::string in;
  if (c.geo.empty()) {
    in = meshed("disk.geo");
  } else {
    write_text(dir + "/" + c.name + ".geo", c.geo);
    in = dir + "/" + c.name + ".msh";
    const RunResult m = run_cli({"mesh", dir + "/" + c.name + ".geo", "-o", in, "-q"});
    EXPECT_EQ(m.exit_code, 0) << m.err;
  }
  const std::string out = dir + "/out.msh";
  const RunResult r = run_cli({"coarsen", in, "-o", out, "--region", c.region, "--ratio", c.ratio, "--max-passes", "1",
                               "--report", dir + "/r.json", "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  if (r.exit_code != 0) return {};
  const nlohmann::json rep = nlohmann::json::parse(read_text(dir + "/r.json"));
  EXPECT_EQ(rep["passes"].size(), 1u);
  const MshDocument before = read_document(in), after = read_document(out);
  EXPECT_GE(summarize_quality(after.mesh).min_scaled_jacobian, rep["lowest_floor"].get<double>() - 1e-9);
  EXPECT_GE(summarize_quality(after.mesh).min_scaled_jacobian, 0.3);
  InvariantOptions opt;
  opt.area_tolerance = 1e-9;
  const InvariantReport inv = check_invariants(before, after, region_tags(before, c.region), opt);
  EXPECT_TRUE(inv.ok()) << inv.text();  // includes: no new interior node of valence 6 or more
  return rep;
}

DiskCase holed(const std::string& ratio) {
  // Radius 1 at lc 0.045 with a hole of radius 0.2 at (0.45, 0.15); the region lies on the far
  // side of the centre, where the paving fronts from the rim and the hole meet.
  return {"holed-" + ratio, disk_geo(1.0, 0.045, 0.45, 0.15, 0.2), "disk:-0.35,-0.1,0.3", ratio};
}

}  // namespace

TEST(PavedDisks, OnePassRemovesMoreThanFiftyFourPercentOfTheRegionOnEachWithoutNewNodesOfValenceSix) {
  const std::vector<DiskCase> cases = {
      // geo/disk.geo: radius 1, lc 0.048 (the figure of the README).
      {"disk", "", "disk:0,0,0.25", "0.65"},
      // Radius 1.5 at lc 0.06: a coarser paving, wider rings.
      {"wide", disk_geo(1.5, 0.06), "disk:0,0,0.4", "0.65"},
      holed("0.8"),
  };
  for (const DiskCase& c : cases) {
    SCOPED_TRACE(c.name);
    const nlohmann::json rep = one_pass(c);
    ASSERT_FALSE(rep.is_null());
    const double region = rep["region_before"].get<double>();
    const double removed = rep["removed"].get<double>();
    EXPECT_GE(region, 100);
    EXPECT_GT(removed / region, 0.54) << removed << " of " << region;
    EXPECT_EQ(rep["passes"][0]["refused"].get<int>(), 0);
    // The goal is out of reach: the pass is limited by what is feasible, not by the goal.
    EXPECT_LT(removed, rep["goal"].get<double>() - rep["tolerance"].get<double>());
  }
}

TEST(PavedDisks, LassosSharingCornerQuadsArePulledTogetherAndEveryDoubletTheyLeaveIsRemoved) {
  // At --ratio 0.65 the holed disk's selection is a cluster of 13 rings that share corner quads;
  // their joint stitch leaves doublets side by side. The pull used to refuse them: the whole
  // cluster was refused, then the 12 that share quads (8 of 176 quads removed). Each doublet is
  // removed now, with the chains their removals leave.
  const nlohmann::json rep = one_pass(holed("0.65"));
  ASSERT_FALSE(rep.is_null());
  EXPECT_EQ(rep["passes"][0]["refused"].get<int>(), 0);
  EXPECT_GT(rep["removed"].get<double>() / rep["region_before"].get<double>(), 0.54) << rep["removed"];
}
