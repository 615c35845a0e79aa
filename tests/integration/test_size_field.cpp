// `quadlasso coarsen --size-field`: a wanted element size from a Gmsh expression, a .geo field
// (Distance + Threshold from the body) or a view picks the too-fine quads, and only those coarsen.
// Also the evaluation and the exact geometry through the library, `render --size-field`, and the
// workflows/compare-remesh script.
//
// The region each check allows to change is computed here from the field's own formula, not
// from quadlasso's evaluation, so the tests also check the evaluation.

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "integration/invariants.h"
#include "integration/support.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/gmsh/gmsh_geometry.h"
#include "quadlasso/gmsh/gmsh_session.h"
#include "quadlasso/gmsh/size_field.h"
#include "quadlasso/io/msh_convert.h"
#include "quadlasso/report/svg.h"

using namespace quadlasso;
using namespace quadlasso::test;

namespace {

int code(ExitCode c) { return static_cast<int>(c); }

nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(read_text(path)); }

// far-field.geo: a cylinder of radius 0.5 at (6, 5) in a 20 x 10 box, meshed at 0.19 everywhere.
constexpr double kLc = 0.19, kXc = 6, kYc = 5, kR = 0.5;
double centre_distance(const Vec3& p) { return std::hypot(p.x() - kXc, p.y() - kYc); }

// Wanted size 0.19 within 3 of the body's centre, twice that beyond: the far field asks for 2x.
const char* kStepExpression = "0.19+0.19*Step(Sqrt((x-6)^2+(y-5)^2)-3)";
double step_field(const Vec3& p) { return centre_distance(p) >= 3 ? 2 * kLc : kLc; }

// Distance from the body's curves, then 0.19 up to 2 from the body and 0.38 from 3 on.
std::string threshold_fields() {
  return "Field[1] = Distance;\n"
         "Field[1].CurvesList = {5, 6, 7, 8};\n"
         "Field[1].NumPointsPerCurve = 200;\n"
         "Field[2] = Threshold;\n"
         "Field[2].IField = 1;\n"
         "Field[2].LcMin = 0.19;\n"
         "Field[2].LcMax = 0.38;\n"
         "Field[2].DistMin = 2;\n"
         "Field[2].DistMax = 3;\n"
         "Background Field = 2;\n";
}
double threshold_field(const Vec3& p) {
  const double d = centre_distance(p) - kR;
  if (d <= 2) return kLc;
  if (d >= 3) return 2 * kLc;
  return kLc + (d - 2) * kLc;
}

double own_size(const QuadMesh& m, Quad q) { return std::sqrt(std::abs(m.area(q))); }

// Tags of the input quads a field finds too fine, with a margin: a quad counts when it is too
// fine for the field as given or for the field shifted by `margin` (the Distance field measures
// to sampled points, so its values differ slightly from the exact distance).
std::set<std::size_t> too_fine_tags(const MshDocument& doc, const std::function<double(const Vec3&)>& wanted, double trigger,
                                    double margin = 0) {
  std::set<std::size_t> tags;
  const QuadMesh& m = doc.mesh;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (m.is_deleted(q)) continue;
    const Vec3 c = m.centroid(q);
    bool fine = wanted(c) >= trigger * own_size(m, q);
    for (double dx : {-margin, margin})
      fine = fine || wanted(c + Vec3(dx, 0, 0)) >= trigger * own_size(m, q) || wanted(c + Vec3(0, dx, 0)) >= trigger * own_size(m, q);
    if (fine) tags.insert(m.tag(q));
  }
  return tags;
}

// Quads whose centroid lies at least `r` from the body's centre.
std::size_t far_quads(const QuadMesh& m, double r) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (!m.is_deleted(q) && centre_distance(m.centroid(q)) >= r) ++n;
  }
  return n;
}

struct SizeRun {
  RunResult run;
  std::string dir, out, report;
};

SizeRun coarsen_to(const std::string& in, const std::string& spec, const std::vector<std::string>& extra = {}) {
  SizeRun s;
  s.dir = scratch_dir("size-field");
  s.out = s.dir + "/out.msh";
  s.report = s.dir + "/report.json";
  std::vector<std::string> args{"coarsen", in, "-o", s.out, "--size-field", spec, "--report", s.report, "-q"};
  args.insert(args.end(), extra.begin(), extra.end());
  s.run = run_cli(args);
  return s;
}

// The checks every far-field run shares: the invariants of DESIGN.md with the too-fine region as
// the region, the far field at least halved, the report's parts.
void check_far_field_run(const SizeRun& s, const std::string& in, const std::set<std::size_t>& region, double far_from) {
  ASSERT_EQ(s.run.exit_code, 0) << s.run.err;
  const MshDocument before = read_document(in), after = read_document(s.out);
  const InvariantReport inv = check_invariants(before, after, region);
  EXPECT_TRUE(inv.ok()) << inv.text();
  const std::size_t far0 = far_quads(before.mesh, far_from), far1 = far_quads(after.mesh, far_from);
  EXPECT_GT(far0, 1000u);
  EXPECT_LE(2 * far1, far0) << "far-field quads " << far0 << " -> " << far1;
  const nlohmann::json rep = read_json(s.report);
  ASSERT_FALSE(rep["parts"].empty());
  // No part gains quads, and every part of 30 quads or more is no finer than before; the largest
  // (the far field) is coarser, by at least half of its quads. (A median over a part of a dozen
  // quads says which of them are left: a 12-quad part of the far-field model that lost 7 of them
  // to pulls and kept its smaller ones measured 0.568 against 0.621 before.)
  std::size_t before_sum = 0;
  nlohmann::json largest;
  for (const auto& p : rep["parts"]) {
    before_sum += p["quads_before"].get<std::size_t>();
    if (largest.is_null() || p["quads_before"].get<std::size_t>() > largest["quads_before"].get<std::size_t>()) largest = p;
    EXPECT_LE(p["quads_after"].get<std::size_t>(), p["quads_before"].get<std::size_t>());
    if (p["quads_after"].get<std::size_t>() == 0) {
      EXPECT_TRUE(p["median_own_over_wanted_after"].is_null());
      continue;
    }
    if (p["quads_before"].get<std::size_t>() >= 30) {
      EXPECT_GE(p["median_own_over_wanted_after"].get<double>(), p["median_own_over_wanted_before"].get<double>());
    }
    EXPECT_GT(p["goal"].get<std::size_t>(), 0u);
  }
  EXPECT_EQ(before_sum, rep["region_before"].get<std::size_t>());
  EXPECT_GT(largest["median_own_over_wanted_after"].get<double>(), largest["median_own_over_wanted_before"].get<double>());
  EXPECT_LE(2 * largest["quads_after"].get<std::size_t>(), largest["quads_before"].get<std::size_t>());
  EXPECT_GT(rep["seconds_size_field"].get<double>(), 0.0);
  EXPECT_EQ(rep["quads_after"].get<std::size_t>(), after.mesh.n_quads());
}

void expect_one_line(const RunResult& r, const std::string& needle) {
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_LT(r.exit_code, 128);
}

// A .pos view of quadrangles (SQ) over the far-field box on a 1 x 1 grid, node values from f.
std::string grid_view(const std::function<double(double, double)>& f, double x1 = 20, double y1 = 10) {
  std::string s = "View \"wanted size\" {\n";
  for (int i = 0; i < static_cast<int>(x1); ++i)
    for (int j = 0; j < static_cast<int>(y1); ++j) {
      const double x0 = i, y0 = j, xa = i + 1, ya = j + 1;
      s += fmt::format("SQ({},{},0,{},{},0,{},{},0,{},{},0){{{},{},{},{}}};\n", x0, y0, xa, y0, xa, ya, x0, ya, f(x0, y0),
                       f(xa, y0), f(xa, ya), f(x0, ya));
    }
  return s + "};\n";
}

// Runs a shell script with QUADLASSO pointing at the command under test.
RunResult run_script(const std::string& script, const std::vector<std::string>& args) {
  RunResult r;
  const std::string dir = scratch_dir("script");
  const std::string out = dir + "/stdout", err = dir + "/stderr";
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fo = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fe = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fo, 1);
    ::dup2(fe, 2);
    ::setenv("QUADLASSO", QUADLASSO_CLI, 1);
    std::vector<std::string> all{"/bin/bash", script};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv("/bin/bash", argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

}  // namespace

// ------------------------------------------------------------------ the library

TEST(SizeFieldEvaluation, KindsFromTheSpecsForm) {
  EXPECT_EQ(size_field_kind("0.1+x"), SizeFieldKind::expression);
  EXPECT_EQ(size_field_kind("fields.geo"), SizeFieldKind::geo);
  EXPECT_EQ(size_field_kind("dir/wanted.POS"), SizeFieldKind::view);
  EXPECT_EQ(size_field_kind("estimate.msh"), SizeFieldKind::view);
}

TEST(SizeFieldEvaluation, ExpressionGivesItsFormulaAtEveryPoint) {
  GmshSession session;
  const SizeField f(session, "0.12+0.24*Abs(x-8)+0*y*z");
  std::vector<Vec3> pts;
  for (int i = 0; i < 1000; ++i) pts.emplace_back(0.02 * i, 0.5, 0);
  std::vector<double> w;
  f.evaluate(pts, w);
  ASSERT_EQ(w.size(), pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_NEAR(w[i], 0.12 + 0.24 * std::abs(pts[i].x() - 8), 1e-15);
  EXPECT_EQ(f.points_evaluated(), 1000u);
  std::vector<double> again;
  f.evaluate(pts, again);
  EXPECT_EQ(w, again);
}

TEST(SizeFieldEvaluation, BadValuesAreSpecErrorsNamingTheSpecAndThePoint) {
  GmshSession session;
  auto message = [&](const std::string& spec, const Vec3& p) -> std::string {
    try {
      const SizeField f(session, spec);
      std::vector<double> w;
      f.evaluate({p}, w);
    } catch (const SpecError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(message("-1", Vec3(1, 2, 0)).find("'-1' is -1 at (1, 2, 0)"), std::string::npos);
  EXPECT_NE(message("0*x", Vec3(1, 2, 0)).find("is 0 at"), std::string::npos);
  EXPECT_NE(message("Sqrt(x-100)", Vec3(1, 2, 0)).find("nan"), std::string::npos);
  const std::string div = message("1/(x-1)", Vec3(1, 2, 0));
  EXPECT_NE(div.find("'1/(x-1)' has no value at (1, 2, 0)"), std::string::npos) << div;
  const std::string syntax = message("0.1+*x", Vec3(0, 0, 0));
  EXPECT_NE(syntax.find("'0.1+*x'"), std::string::npos) << syntax;
  EXPECT_NE(syntax.find("stopped at character 6"), std::string::npos) << syntax;
  EXPECT_NE(message("Hypot(x,y)", Vec3(0, 0, 0)).find("MathEval"), std::string::npos);
}

TEST(SizeFieldEvaluation, ViewPerNodeInterpolatesAndRefusesPointsOutside) {
  const std::string dir = scratch_dir("view");
  write_text(dir + "/v.pos", "View \"s\" {\nSQ(0,0,0,2,0,0,2,1,0,0,1,0){1,2,2,1};\n};\n");
  write_text(dir + "/vector.pos", "View \"v\" {\nVQ(0,0,0,2,0,0,2,1,0,0,1,0){1,0,0,1,0,0,1,0,0,1,0,0};\n};\n");
  GmshSession session;
  const SizeField f(session, dir + "/v.pos");
  EXPECT_EQ(f.kind(), SizeFieldKind::view);
  std::vector<double> w;
  f.evaluate({Vec3(0.5, 0.5, 0), Vec3(1.5, 0.25, 0), Vec3(2.0, 1.0, 0)}, w);
  EXPECT_NEAR(w[0], 1.25, 1e-12);
  EXPECT_NEAR(w[1], 1.75, 1e-12);
  EXPECT_NEAR(w[2], 2.0, 1e-12);
  // Just outside (within the 5% probe tolerance): extrapolated; well outside: an error.
  f.evaluate({Vec3(2.02, 0.5, 0)}, w);
  EXPECT_NEAR(w[0], 2.01, 1e-9);
  try {
    f.evaluate({Vec3(3, 0.5, 0)}, w);
    ADD_FAILURE() << "a point outside the view was evaluated";
  } catch (const SpecError& e) {
    EXPECT_NE(std::string(e.what()).find("outside the view"), std::string::npos) << e.what();
  }
  const SizeField v(session, dir + "/vector.pos");
  EXPECT_THROW(v.evaluate({Vec3(1, 0.5, 0)}, w), SpecError);
}

TEST(SizeFieldEvaluation, GeoFieldNeedsNoMeshingByTheUser) {
  const std::string dir = scratch_dir("geo-field");
  write_text(dir + "/f.geo", fmt::format("Merge \"{}\";\n{}", model("far-field.geo"), threshold_fields()));
  GmshSession session;
  const SizeField f(session, dir + "/f.geo");
  EXPECT_FALSE(f.in_geometry_model());
  std::vector<Vec3> pts{Vec3(7, 5, 0), Vec3(8.75, 5, 0), Vec3(15, 5, 0), Vec3(6, 9.5, 0)};
  std::vector<double> w;
  f.evaluate(pts, w);
  for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_NEAR(w[i], threshold_field(pts[i]), 1e-3) << i;
}

TEST(GmshGeometryTest, ProjectsOntoTheExactCurves) {
  GmshSession session;
  const GmshGeometry g(session, model("far-field.geo"));
  EXPECT_TRUE(g.exact());
  EXPECT_EQ(g.curves(), (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_TRUE(g.straight(1));
  EXPECT_FALSE(g.straight(5));
  // Circle 5 runs from (6.5, 5) to (6, 5.5): the closest point of p is on the ray from the centre.
  for (double a : {0.1, 0.7, 1.3}) {
    const Vec3 p(kXc + 0.8 * std::cos(a), kYc + 0.8 * std::sin(a), 0);
    const CurvePoint cp = g.project_to_curve(5, p);
    // Gmsh finds the closest point iteratively: along the arc it stops a few 1e-12 short.
    EXPECT_NEAR(cp.p.x(), kXc + kR * std::cos(a), 1e-10);
    EXPECT_NEAR(cp.p.y(), kYc + kR * std::sin(a), 1e-10);
    EXPECT_NEAR((cp.p - Vec3(kXc, kYc, 0)).norm(), kR, 1e-15);  // on the arc to rounding
    EXPECT_NEAR(cp.u, a / (M_PI / 2), 1e-10);  // the built-in kernel's arc parameter runs 0..1
  }
  // Beyond the arc's end: its end point.
  const CurvePoint end = g.project_to_curve(5, Vec3(5, 6, 0));
  EXPECT_NEAR(end.p.x(), 6, 1e-14);
  EXPECT_NEAR(end.p.y(), 5.5, 1e-14);
  // A line, and a curve the model does not have.
  const CurvePoint on_line = g.project_to_curve(1, Vec3(3.25, -0.5, 0));
  EXPECT_NEAR(on_line.p.x(), 3.25, 1e-14);
  EXPECT_EQ(on_line.p.y(), 0.0);
  const CurvePoint unknown = g.project_to_curve(99, Vec3(1, 2, 3));
  EXPECT_EQ(unknown.p, Vec3(1, 2, 3));
  EXPECT_TRUE(std::isnan(unknown.u));
}

TEST(GmshGeometryTest, SharesItsSessionAndModelWithAFieldsOnlyGeo) {
  // A .geo with only fields refers to the --geo model's curves: it is evaluated in that model, and
  // projections still work after every evaluation.
  const std::string dir = scratch_dir("shared");
  write_text(dir + "/fields.geo", threshold_fields());
  GmshSession session;
  const GmshGeometry g(session, model("far-field.geo"));
  const SizeField f(session, dir + "/fields.geo", &g);
  EXPECT_TRUE(f.in_geometry_model());
  const SizeField e(session, "0.5+0*x", &g);
  EXPECT_TRUE(e.in_geometry_model());
  const std::vector<Vec3> pts{Vec3(7, 5, 0), Vec3(8.75, 5, 0), Vec3(15, 5, 0)};
  std::vector<double> w;
  for (int round = 0; round < 2; ++round) {
    f.evaluate(pts, w);
    for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_NEAR(w[i], threshold_field(pts[i]), 1e-3);
    const CurvePoint cp = g.project_to_curve(6, Vec3(5, 6, 0));
    EXPECT_NEAR((cp.p - Vec3(kXc, kYc, 0)).norm(), kR, 1e-14);
    e.evaluate(pts, w);
    EXPECT_EQ(w, std::vector<double>(3, 0.5));
  }
  // A .geo field that Merges the model gets a model of its own, in the same session.
  write_text(dir + "/with-model.geo", fmt::format("Merge \"{}\";\n{}", model("far-field.geo"), threshold_fields()));
  const SizeField own(session, dir + "/with-model.geo", &g);
  EXPECT_FALSE(own.in_geometry_model());
  own.evaluate(pts, w);
  for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_NEAR(w[i], threshold_field(pts[i]), 1e-3);
  EXPECT_NEAR((g.project_to_curve(7, Vec3(5, 4, 0)).p - Vec3(kXc, kYc, 0)).norm(), kR, 1e-14);
}

// ------------------------------------------------------------------ coarsen --size-field

TEST(CoarsenSizeField, ExpressionHalvesTheFarFieldAndKeepsTheRest) {
  const std::string in = meshed("far-field.geo");
  const SizeRun s = coarsen_to(in, kStepExpression, {"--geo", model("far-field.geo")});
  const MshDocument before = read_document(in);
  check_far_field_run(s, in, too_fine_tags(before, step_field, 1.5, 0.01), 3.5);
  const nlohmann::json rep = read_json(s.report);
  EXPECT_EQ(rep["size_field"]["kind"], "expression");
  EXPECT_EQ(rep["geo"], model("far-field.geo"));
}

// The reach asked for size fields, on five frontal models: a field asking twice the mean quad size on
// the right half of the model (half of it on the left, where nothing is too fine); every part of
// the too-fine region loses at least 90% of its goal (quads before less quads after), within the
// invariants and above the quality floor.
TEST(CoarsenSizeField, EveryPartReachesNinetyPercentOfItsGoalOnFrontalModels) {
  // (plate-many-holes.geo: its pass 1 has many refused pulls, and it reaches 90% only because the
  // repair round takes their neighbours best ranked first: 84.8% when they were taken in order)
  for (const char* name : {"plate-holes.geo", "embedded.geo", "l-bracket.geo", "plate-slot.geo", "plate-many-holes.geo"}) {
    SCOPED_TRACE(name);
    const std::string in = meshed(name);
    const MshDocument before = read_document(in);
    const QuadMesh& m = before.mesh;
    double area = 0, lo = 1e300, hi = -1e300;
    std::size_t quads = 0;
    for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
      const Quad q(static_cast<std::uint32_t>(i));
      if (m.is_deleted(q)) continue;
      area += std::abs(m.area(q));
      ++quads;
      for (Node v : m.corners(q)) {
        lo = std::min(lo, m.position(v).x());
        hi = std::max(hi, m.position(v).x());
      }
    }
    // (the values as the expression writes them, so the test's region is the run's)
    const double size = std::sqrt(area / static_cast<double>(quads));
    const double fine = std::stod(fmt::format("{:.6g}", size / 2)), jump = std::stod(fmt::format("{:.6g}", 1.5 * size));
    const double mid = std::stod(fmt::format("{:.9g}", 0.5 * (lo + hi)));
    const std::string field = fmt::format("{:.6g}+{:.6g}*Step(x-({:.9g}))", fine, jump, mid);
    const SizeRun s = coarsen_to(in, field, {"--geo", model(name)});
    ASSERT_EQ(s.run.exit_code, 0) << s.run.err;
    const nlohmann::json rep = read_json(s.report);
    ASSERT_FALSE(rep["parts"].empty());
    for (const auto& part : rep["parts"]) {
      const double lost = part["quads_before"].get<double>() - part["quads_after"].get<double>();
      EXPECT_GE(lost, 0.9 * part["goal"].get<double>()) << part.dump();
    }
    const MshDocument after = read_document(s.out);
    const auto wanted = [&](const Vec3& p) { return p.x() >= mid ? fine + jump : fine; };
    // With --geo, curve nodes slide on the exact curves: off the input's polylines by up to their
    // chordal error (a few 1e-4 of the model's size on these curves).
    InvariantOptions opt;
    opt.curve_tolerance = 1e-3 * (hi - lo);
    const InvariantReport inv = check_invariants(before, after, too_fine_tags(before, wanted, 1.5, 0.0), opt);
    EXPECT_TRUE(inv.ok()) << inv.text();
    EXPECT_GE(summarize_quality(after.mesh).min_scaled_jacobian, 0.3);
  }
}

TEST(CoarsenSizeField, GeoDistanceThresholdFromTheBody) {
  const std::string in = meshed("far-field.geo");
  const std::string dir = scratch_dir("threshold");
  const std::string spec = dir + "/threshold.geo";
  write_text(spec, fmt::format("Merge \"{}\";\n{}", model("far-field.geo"), threshold_fields()));
  const SizeRun s = coarsen_to(in, spec);
  const MshDocument before = read_document(in);
  check_far_field_run(s, in, too_fine_tags(before, threshold_field, 1.5, 0.02), 4.0);
  EXPECT_EQ(read_json(s.report)["size_field"]["kind"], "geo");
}

TEST(CoarsenSizeField, FieldsOnlyGeoInTheGeoModelGivesTheSameMeshAsAGeoThatMergesIt) {
  const std::string in = meshed("far-field.geo");
  const std::string dir = scratch_dir("fields-only");
  write_text(dir + "/fields.geo", threshold_fields());
  write_text(dir + "/merged.geo", fmt::format("Merge \"{}\";\n{}", model("far-field.geo"), threshold_fields()));
  const SizeRun a = coarsen_to(in, dir + "/fields.geo", {"--geo", model("far-field.geo")});
  const SizeRun b = coarsen_to(in, dir + "/merged.geo", {"--geo", model("far-field.geo")});
  ASSERT_EQ(a.run.exit_code, 0) << a.run.err;
  ASSERT_EQ(b.run.exit_code, 0) << b.run.err;
  EXPECT_EQ(read_text(a.out), read_text(b.out));
  const MshDocument before = read_document(in), after = read_document(a.out);
  EXPECT_TRUE(check_invariants(before, after, too_fine_tags(before, threshold_field, 1.5, 0.02)).ok());
  // Without the model, the fields find no curve (Gmsh would silently give LcMax everywhere).
  const SizeRun c = coarsen_to(in, dir + "/fields.geo");
  EXPECT_EQ(c.run.exit_code, code(ExitCode::bad_spec));
  expect_one_line(c.run, "field 1 refers to curve 5, which it does not define");
  EXPECT_FALSE(exists(c.out));
}

TEST(CoarsenSizeField, PosViewWrittenByTheTest) {
  const std::string in = meshed("far-field.geo");
  const std::string dir = scratch_dir("pos");
  // 0.19 at nodes within 3.5 of the centre, 0.38 beyond: 2x in the far field.
  write_text(dir + "/wanted.pos",
             grid_view([](double x, double y) { return std::hypot(x - kXc, y - kYc) >= 3.5 ? 2 * kLc : kLc; }));
  const SizeRun s = coarsen_to(in, dir + "/wanted.pos");
  const MshDocument before = read_document(in);
  // Between nodes the view interpolates: a quad may be too fine from 3.5 - sqrt(2) on.
  auto wanted = [](const Vec3& p) { return centre_distance(p) >= 3.5 - std::sqrt(2.0) ? 2 * kLc : kLc; };
  check_far_field_run(s, in, too_fine_tags(before, wanted, 1.5), 5.0);
  EXPECT_EQ(read_json(s.report)["size_field"]["kind"], "view");
}

TEST(CoarsenSizeField, MshViewPerNodeOnTheMeshItself) {
  // What a solver's error estimator writes: $NodeData on the mesh it was given.
  const std::string in = meshed("far-field.geo");
  const MshDocument doc = read_document(in);
  std::string data = "$NodeData\n1\n\"wanted size\"\n1\n0.0\n3\n0\n1\n";
  data += fmt::format("{}\n", doc.mesh.n_nodes());
  for (std::size_t i = 0; i < doc.mesh.node_capacity(); ++i) {
    const Node v(static_cast<std::uint32_t>(i));
    data += fmt::format("{} {}\n", doc.mesh.tag(v), centre_distance(doc.mesh.position(v)) >= 3.5 ? 2 * kLc : kLc);
  }
  data += "$EndNodeData\n";
  const std::string dir = scratch_dir("msh-view");
  write_text(dir + "/estimate.msh", read_text(in) + data);
  const SizeRun s = coarsen_to(in, dir + "/estimate.msh");
  const MshDocument before = read_document(in);
  auto wanted = [](const Vec3& p) { return centre_distance(p) >= 3.5 - 2 * kLc ? 2 * kLc : kLc; };
  check_far_field_run(s, in, too_fine_tags(before, wanted, 1.5), 4.5);
}

TEST(CoarsenSizeField, SameInputGivesTheSameBytes) {
  const std::string in = meshed("plate-hole.geo");
  const char* spec = "0.06+0.12*Step(Sqrt((x-1.3)^2+(y-1.1)^2)-1.2)";
  const SizeRun a = coarsen_to(in, spec, {"--geo", model("plate-hole.geo")});
  const SizeRun b = coarsen_to(in, spec, {"--geo", model("plate-hole.geo")});
  ASSERT_EQ(a.run.exit_code, 0) << a.run.err;
  ASSERT_EQ(b.run.exit_code, 0) << b.run.err;
  EXPECT_EQ(read_text(a.out), read_text(b.out));
  nlohmann::json ra = read_json(a.report), rb = read_json(b.report);
  EXPECT_EQ(ra["parts"], rb["parts"]);
  EXPECT_EQ(ra["removed"], rb["removed"]);
  EXPECT_LT(ra["quads_after"].get<std::size_t>(), ra["quads_before"].get<std::size_t>());
}

TEST(CoarsenSizeField, ExactGeometryKeepsCurveNodesOnTheirCurves) {
  // The whole disk is too fine (the field asks for 4x its size): rim nodes that move stay on the
  // unit circle exactly with --geo.
  const std::string in = meshed("disk.geo");
  const SizeRun s = coarsen_to(in, "0.2", {"--geo", model("disk.geo")});
  ASSERT_EQ(s.run.exit_code, 0) << s.run.err;
  const MshDocument before = read_document(in), after = read_document(s.out);
  EXPECT_LT(after.mesh.n_quads(), before.mesh.n_quads() / 2);
  std::size_t on_rim = 0;
  for (std::size_t i = 0; i < after.mesh.node_capacity(); ++i) {
    const Node v(static_cast<std::uint32_t>(i));
    if (after.mesh.is_deleted(v) || after.mesh.classification(v).dim != GeomDim::curve) continue;
    ++on_rim;
    EXPECT_NEAR(after.mesh.position(v).norm(), 1.0, 1e-14) << "node " << after.mesh.tag(v);
  }
  EXPECT_GT(on_rim, 20u);
  InvariantOptions opt;
  opt.area_tolerance = 1e-3;
  const InvariantReport inv = check_invariants(before, after, all_quad_tags(before), opt);
  EXPECT_TRUE(inv.ok()) << inv.text();
}

TEST(CoarsenSizeField, NothingTooFineWritesTheInputWithAWarning) {
  const std::string in = meshed("far-field.geo");
  const std::string dir = scratch_dir("nothing");
  const RunResult r = run_cli({"coarsen", in, "-o", dir + "/out.msh", "--size-field", "0.1"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("nothing to coarsen"), std::string::npos) << r.err;
  EXPECT_EQ(read_text(dir + "/out.msh"), read_text(in));
}

TEST(CoarsenSizeField, BadSpecsAreOneLineErrorsWithNoOutput) {
  const std::string in = meshed("far-field.geo");
  const std::string input_text = read_text(in);
  const std::string dir = scratch_dir("bad-specs");
  write_text(dir + "/no-background.geo", "Field[1] = MathEval;\nField[1].F = \"0.3\";\n");
  write_text(dir + "/syntax.geo", "Field[1] = MathEval\nField[1].F = \"0.3\";\n");
  write_text(dir + "/negative.pos", grid_view([](double x, double) { return x < 10 ? 0.4 : -0.4; }));
  write_text(dir + "/half.pos", grid_view([](double, double) { return 0.4; }, 10, 10));
  write_text(dir + "/empty.msh", input_text);  // a mesh without $NodeData
  const std::vector<std::pair<std::string, std::string>> cases{
      {"0.1+*x", "is not a .geo, .pos or .msh file, nor a Gmsh MathEval expression"},
      {"-1", "a wanted size must be finite and positive"},
      {"0", "is 0 at"},
      {"Sqrt(x-100)", "is nan at"},
      {dir + "/nothing.pos", "nothing.pos: no such file"},
      {dir + "/nothing.geo", "nothing.geo: no such file"},
      {dir + "/no-background.geo", "sets no Background Field"},
      {dir + "/syntax.geo", "syntax error"},
      {dir + "/negative.pos", "is -0.4 at"},
      {dir + "/half.pos", "outside the view"},
      {dir + "/empty.msh", "holds no post-processing view"},
  };
  for (const auto& [spec, needle] : cases) {
    SCOPED_TRACE(spec);
    const std::string out = dir + "/out.msh";
    const RunResult r = run_cli({"coarsen", in, "-o", out, "--size-field", spec});
    EXPECT_EQ(r.exit_code, code(ExitCode::bad_spec));
    expect_one_line(r, needle);
    EXPECT_NE(r.err.find(spec), std::string::npos) << r.err;
    EXPECT_FALSE(exists(out));
  }
  EXPECT_EQ(read_text(in), input_text);
}

TEST(CoarsenSizeField, UsageErrors) {
  const std::string in = meshed("annulus.geo");
  const std::string dir = scratch_dir("usage");
  const std::string out = dir + "/out.msh";
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{}, "give --region SPEC or --size-field SPEC"},
      {{"--region", "box:0,0,1,1", "--size-field", "0.3"}, "not both"},
      {{"--size-field", "0.3", "--ratio", "0.5"}, "go with --region"},
      {{"--size-field", "0.3", "--trigger", "0.5"}, "--trigger must be a number of at least 1"},
      {{"--region", "box:0,0,1,1", "--trigger", "2"}, "--trigger goes with --size-field"},
  };
  for (const auto& [extra, needle] : cases) {
    std::vector<std::string> args{"coarsen", in, "-o", out};
    args.insert(args.end(), extra.begin(), extra.end());
    const RunResult r = run_cli(args);
    EXPECT_EQ(r.exit_code, code(ExitCode::usage)) << needle;
    expect_one_line(r, needle);
    EXPECT_FALSE(exists(out));
  }
}

TEST(CoarsenSizeField, GeoOfAnotherModelIsRefused) {
  const std::string dir = scratch_dir("wrong-model");
  // disk.geo has curves 1 to 4, far-field.geo 1 to 8.
  RunResult r = run_cli({"coarsen", meshed("far-field.geo"), "-o", dir + "/out.msh", "--size-field", "0.4", "--geo", model("disk.geo")});
  EXPECT_EQ(r.exit_code, code(ExitCode::input_format));
  expect_one_line(r, "which the model");
  // plate-hole.geo has the same curve tags as far-field.geo, elsewhere.
  r = run_cli({"coarsen", meshed("far-field.geo"), "-o", dir + "/out.msh", "--size-field", "0.4", "--geo", model("plate-hole.geo")});
  EXPECT_EQ(r.exit_code, code(ExitCode::input_format));
  expect_one_line(r, "the mesh was not made from this model");
  r = run_cli({"coarsen", meshed("far-field.geo"), "-o", dir + "/out.msh", "--size-field", "0.4", "--geo", dir + "/none.geo"});
  EXPECT_EQ(r.exit_code, code(ExitCode::input_missing));
  expect_one_line(r, "none.geo: no such file");
  EXPECT_FALSE(exists(dir + "/out.msh"));
}

TEST(CoarsenSizeField, SvgShowsTheTooFineRegion) {
  const std::string in = meshed("annulus.geo");
  const std::string dir = scratch_dir("svg");
  const RunResult r = run_cli({"coarsen", in, "-o", dir + "/out.msh", "--size-field", "0.5+0*x", "--svg", dir + "/p.svg", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(read_text(dir + "/p.svg").find(svg_region_in_color), std::string::npos);
}

// ------------------------------------------------------------------ render --size-field

TEST(RenderSizeField, ColoursTheTooFineRegion) {
  const std::string in = meshed("far-field.geo");
  const std::string dir = scratch_dir("render");
  RunResult r = run_cli({"render", in, "-o", dir + "/a.svg", "--size-field", kStepExpression, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string svg = read_text(dir + "/a.svg");
  EXPECT_NE(svg.find(svg_region_in_color), std::string::npos);
  EXPECT_NE(svg.find(svg_region_out_color), std::string::npos);
  // Compared side by side with a coarsened mesh: both panels coloured by the same field.
  const SizeRun s = coarsen_to(in, kStepExpression);
  ASSERT_EQ(s.run.exit_code, 0) << s.run.err;
  r = run_cli({"render", in, "--compare", s.out, "-o", dir + "/b.svg", "--size-field", kStepExpression, "--color", "region", "-q"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  r = run_cli({"render", in, "-o", dir + "/c.svg", "--color", "region"});
  EXPECT_EQ(r.exit_code, code(ExitCode::usage));
  expect_one_line(r, "--size-field");
  r = run_cli({"render", in, "-o", dir + "/c.svg", "--size-field", "0.3", "--color", "quality"});
  EXPECT_EQ(r.exit_code, code(ExitCode::usage));
  r = run_cli({"render", in, "-o", dir + "/c.svg", "--size-field", "0.1+*x"});
  EXPECT_EQ(r.exit_code, code(ExitCode::bad_spec));
  EXPECT_FALSE(exists(dir + "/c.svg"));
}

// ------------------------------------------------------------------ workflows/compare-remesh

TEST(CompareRemesh, PrintsBothSideBySide) {
  const std::string script = std::string(QUADLASSO_SOURCE_DIR) + "/workflows/compare-remesh";
  RunResult r = run_script(script, {"--help"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("compare-remesh MODEL.geo FIELD"), std::string::npos) << r.out;
  const std::string dir = scratch_dir("compare");
  r = run_script(script, {model("plate-hole.geo"), "0.06+0.06*Step(Sqrt((x-1.3)^2+(y-1.1)^2)-1.2)", "--out", dir});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  for (const char* row : {"fine mesh (quadlasso mesh)", "quadlasso coarsen --size-field", "Gmsh re-mesh, field as background"})
    EXPECT_NE(r.out.find(row), std::string::npos) << r.out;
  // The fine mesh is its own original: every quad survives; the counts in the table are the files'.
  const MshDocument fine = read_document(dir + "/fine.msh"), coarse = read_document(dir + "/coarsened.msh"),
                    remeshed = read_document(dir + "/remeshed.msh");
  const std::string fine_row = fmt::format("{} (100.0%)", fine.mesh.n_quads());
  EXPECT_NE(r.out.find(fine_row), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(fmt::format(" {} ", coarse.mesh.n_quads())), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(fmt::format(" {} ", remeshed.mesh.n_quads())), std::string::npos) << r.out;
  EXPECT_LT(coarse.mesh.n_quads(), fine.mesh.n_quads());
  EXPECT_LT(remeshed.mesh.n_quads(), fine.mesh.n_quads());
}
