// Restore by region and chained logs through the command line: around the hole of the plate
// every original quad comes back (tags and coordinates), the far end stays exactly as coarsened,
// and the rest log restores the original byte for byte; a size field chooses what to restore; a
// coarsening of the partly restored mesh continues the log; version 1 logs still restore in full;
// bad options and logs are refused with one line and no output.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "integration/support.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/io/msh_convert.h"

using namespace quadlasso;
using namespace quadlasso::test;

namespace {

int code(ExitCode c) { return static_cast<int>(c); }

struct FileQuad {
  std::array<std::size_t, 4> nodes;
  std::array<Vec3, 4> pos;
  Vec3 centroid;
  bool operator==(const FileQuad& o) const { return nodes == o.nodes && pos == o.pos; }
};
std::map<std::size_t, FileQuad> quads_of(const std::string& path) {
  const MshDocument d = read_document(path);
  const QuadMesh& m = d.mesh;
  std::map<std::size_t, FileQuad> out;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (m.is_deleted(q)) continue;
    FileQuad f;
    const auto c = m.file_corners(q);
    for (std::size_t k = 0; k < 4; ++k) {
      f.nodes[k] = m.tag(c[k]);
      f.pos[k] = m.position(c[k]);
    }
    f.centroid = m.centroid(q);
    out[m.tag(q)] = f;
  }
  return out;
}

void ok(const RunResult& r) { ASSERT_EQ(r.exit_code, 0) << r.err; }

void expect_refused(const RunResult& r, ExitCode expected, const std::string& needle, const std::string& out) {
  EXPECT_EQ(r.exit_code, code(expected)) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_FALSE(exists(out)) << "an output was written";
}

}  // namespace

TEST(RestoreRegion, AroundTheHoleBringsBackEveryOriginalQuadAndKeepsTheFarEnd) {
  // The plate's hole has radius 0.4 round (1.3, 1.1); the region is everything within 0.9 of its
  // centre, 0.5 from the hole. The plate is coarsened round the hole and at its far end, x > 2.8
  // (coarsened as one region, the whole plate gets lassos pulled together from the hole to the
  // far end: one group, which a restore near the hole undoes whole).
  const std::string in = meshed("plate-hole.geo");
  const std::string dir = scratch_dir("region-hole");
  ok(run_cli({"coarsen", in, "-o", dir + "/c.msh", "--region", "box:0,0,2.3,2+box:2.8,0,4,2", "--ratio", "0.4", "--log",
              dir + "/c.qlog", "-q"}));
  ok(run_cli({"restore", dir + "/c.msh", "--log", dir + "/c.qlog", "--region", "disk:1.3,1.1,0.9", "-o", dir + "/p.msh",
              "--log-out", dir + "/p.qlog", "-q"}));
  const auto original = quads_of(in), coarse = quads_of(dir + "/c.msh"), partly = quads_of(dir + "/p.msh");
  std::size_t near = 0;
  for (const auto& [tag, q] : original) {
    if (std::hypot(q.centroid.x() - 1.3, q.centroid.y() - 1.1) > 0.9) continue;
    ++near;
    auto it = partly.find(tag);
    ASSERT_TRUE(it != partly.end()) << "original quad " << tag << " near the hole did not come back";
    EXPECT_TRUE(it->second == q) << "original quad " << tag << " came back changed";
  }
  EXPECT_GT(near, 300u);
  // The far end, x > 3: exactly as coarsened (and coarsened: not the original there).
  std::size_t far = 0, far_coarsened = 0;
  for (const auto& [tag, q] : coarse) {
    if (std::any_of(q.pos.begin(), q.pos.end(), [](const Vec3& p) { return p.x() <= 3; })) continue;
    ++far;
    auto it = partly.find(tag);
    ASSERT_TRUE(it != partly.end()) << "coarsened quad " << tag << " at the far end is gone";
    EXPECT_TRUE(it->second == q) << "coarsened quad " << tag << " at the far end changed";
    far_coarsened += !(original.count(tag) && original.at(tag) == q);
  }
  EXPECT_GT(far, 50u);
  EXPECT_GT(far_coarsened, 20u);
  EXPECT_LT(partly.size(), original.size());
  // The rest log restores the original byte for byte.
  ok(run_cli({"restore", dir + "/p.msh", "--log", dir + "/p.qlog", "-o", dir + "/r.msh", "-q"}));
  EXPECT_TRUE(read_text(dir + "/r.msh") == read_text(in));
}

TEST(RestoreRegion, ASizeFieldRestoresWhereItNowWantsTheFineSize) {
  // Coarsened where a field wanted twice the size (left of x = 4 and right of x = 12); then a
  // field that wants the fine size left of x = 12 again restores the left part and nothing else.
  // The fine size is the quads' own (0.25 to 0.38 for lc = 0.38): a field of 0.38 would still
  // call the smallest of them too fine (0.38 >= 1.5 x 0.25), and a smoothing move among them
  // would rightly stay.
  const std::string in = meshed("far-field.geo", 2.0);
  const std::string dir = scratch_dir("region-size");
  const double h = 0.38;
  ok(run_cli({"coarsen", in, "-o", dir + "/c.msh", "--size-field", fmt::format("{0}+{0}*(Step(4-x)+Step(x-12))", h), "--log",
              dir + "/c.qlog", "-q"}));
  ok(run_cli({"restore", dir + "/c.msh", "--log", dir + "/c.qlog", "--size-field", fmt::format("0.3+{}*Step(x-12)", 2 * h - 0.3), "-o",
              dir + "/p.msh", "--log-out", dir + "/p.qlog", "-q"}));
  const auto original = quads_of(in), coarse = quads_of(dir + "/c.msh"), partly = quads_of(dir + "/p.msh");
  std::size_t left = 0;
  for (const auto& [tag, q] : original) {
    if (q.centroid.x() > 4) continue;
    ++left;
    auto it = partly.find(tag);
    ASSERT_TRUE(it != partly.end()) << "original quad " << tag << " left of x = 4 did not come back";
    EXPECT_TRUE(it->second == q);
  }
  EXPECT_GT(left, 50u);
  std::size_t right = 0, right_coarsened = 0;
  for (const auto& [tag, q] : coarse) {
    if (std::any_of(q.pos.begin(), q.pos.end(), [](const Vec3& p) { return p.x() <= 11; })) continue;
    ++right;
    auto it = partly.find(tag);
    ASSERT_TRUE(it != partly.end());
    EXPECT_TRUE(it->second == q) << "quad " << tag << " right of x = 11 changed";
    right_coarsened += !(original.count(tag) && original.at(tag) == q);
  }
  EXPECT_GT(right, 20u);
  EXPECT_GT(right_coarsened, 10u);
  ok(run_cli({"restore", dir + "/p.msh", "--log", dir + "/p.qlog", "-o", dir + "/r.msh", "-q"}));
  EXPECT_TRUE(read_text(dir + "/r.msh") == read_text(in));
}

TEST(RestoreRegion, CoarseningAPartlyRestoredMeshContinuesTheLog) {
  // A front moving along the plate: restore ahead, coarsen behind, with chained logs; then one
  // restore gives the original; msh 2.2 throughout, as a solver would read it.
  const std::string dir = scratch_dir("region-chain");
  const std::string in = dir + "/plate22.msh";
  ok(run_cli({"mesh", model("plate-hole.geo"), "-o", in, "--format", "msh22", "--size-factor", "1.8", "-q"}));
  ok(run_cli({"coarsen", in, "-o", dir + "/c0.msh", "--region", "box:1.5,0,4,2", "--ratio", "0.4", "--format", "msh22", "--log",
              dir + "/c0.qlog", "-q"}));
  std::string mesh = dir + "/c0.msh", log = dir + "/c0.qlog";
  for (int step = 1; step <= 3; ++step) {
    SCOPED_TRACE(step);
    const double x = 0.9 * step + 0.6;
    const std::string p = fmt::format("{}/p{}.msh", dir, step), pl = fmt::format("{}/p{}.qlog", dir, step);
    const std::string c = fmt::format("{}/c{}.msh", dir, step), cl = fmt::format("{}/c{}.qlog", dir, step);
    ok(run_cli({"restore", mesh, "--log", log, "--region", fmt::format("disk:{},1,0.6", x), "-o", p, "--log-out", pl, "-q"}));
    ok(run_cli({"coarsen", p, "-o", c, "--region", fmt::format("box:0,0,{},2", x - 0.7), "--ratio", "0.3", "--format", "msh22",
                "--chain", pl, "--log", cl, "-q"}));
    // The earlier log does not describe the new mesh; the chained one leads back to the original.
    const RunResult wrong = run_cli({"restore", c, "--log", pl, "-o", dir + "/wrong.msh", "-q"});
    expect_refused(wrong, ExitCode::log_mismatch, "does not belong", dir + "/wrong.msh");
    ok(run_cli({"restore", c, "--log", cl, "-o", fmt::format("{}/r{}.msh", dir, step), "-q"}));
    EXPECT_TRUE(read_text(fmt::format("{}/r{}.msh", dir, step)) == read_text(in)) << "the chain does not lead back";
    mesh = c;
    log = cl;
  }
  // A 4.1 input cannot be logged into a 2.2 output.
  expect_refused(run_cli({"coarsen", meshed("plate-hole.geo"), "-o", dir + "/x.msh", "--region", "box:0,0,4,2", "--format",
                          "msh22", "--log", dir + "/x.qlog"}),
                 ExitCode::usage, "msh 2.2 input", dir + "/x.msh");
  // The chain may also be continued in place (--chain and --log the same file).
  ok(run_cli({"coarsen", mesh, "-o", dir + "/c4.msh", "--region", "box:3,0,4,2", "--ratio", "0.3", "--chain", log, "--log", log,
              "-q"}));
  ok(run_cli({"restore", dir + "/c4.msh", "--log", log, "-o", dir + "/r4.msh", "-q"}));
  EXPECT_TRUE(read_text(dir + "/r4.msh") == read_text(in));
}

TEST(RestoreRegion, VersionOneLogsRestoreInFullButNotByRegion) {
  // A log and meshes written before logs had groups (format version 1), kept as they were.
  const std::string data = std::string(QUADLASSO_SOURCE_DIR) + "/tests/data/qlog-v1";
  const std::string dir = scratch_dir("region-v1");
  ok(run_cli({"restore", data + "/grid-lasso.msh", "--log", data + "/grid-lasso.qlog", "-o", dir + "/r.msh", "-q"}));
  EXPECT_TRUE(read_text(dir + "/r.msh") == read_text(data + "/grid.msh"));
  ok(run_cli({"restore", data + "/grid-lasso.msh", "--log", data + "/grid-lasso.qlog", "--passes", "1", "-o", dir + "/r1.msh", "-q"}));
  expect_refused(run_cli({"restore", data + "/grid-lasso.msh", "--log", data + "/grid-lasso.qlog", "--region", "box:0,0,1,1", "-o",
                          dir + "/p.msh", "--log-out", dir + "/p.qlog"}),
                 ExitCode::log_mismatch, "version 1", dir + "/p.msh");
  EXPECT_FALSE(exists(dir + "/p.qlog"));
  expect_refused(run_cli({"coarsen", data + "/grid-lasso.msh", "-o", dir + "/c.msh", "--region", "box:0,0,1,1", "--chain",
                          data + "/grid-lasso.qlog", "--log", dir + "/c.qlog"}),
                 ExitCode::log_mismatch, "version 1", dir + "/c.msh");
}

TEST(RestoreRegion, BadOptionsAndLogsAreRefusedWithOneLineAndNoOutput) {
  const std::string in = meshed("disk.geo");
  const std::string other = meshed("annulus.geo");
  const std::string dir = scratch_dir("region-bad");
  ok(run_cli({"coarsen", in, "-o", dir + "/c.msh", "--region", "disk:0,0,0.5", "--log", dir + "/c.qlog", "-q"}));
  ok(run_cli({"coarsen", other, "-o", dir + "/o.msh", "--region", "disk:0,0,1.8", "--log", dir + "/o.qlog", "-q"}));
  const std::string c = dir + "/c.msh", l = dir + "/c.qlog", out = dir + "/p.msh", rest = dir + "/p.qlog";
  auto restore = [&](std::vector<std::string> extra) {
    std::vector<std::string> args{"restore", c, "--log", l, "-o", out};
    args.insert(args.end(), extra.begin(), extra.end());
    return run_cli(args);
  };
  expect_refused(restore({"--region", "disk:0,0,0.2"}), ExitCode::usage, "--log-out", out);
  expect_refused(restore({"--region", "disk:0,0,0.2", "--passes", "1", "--log-out", rest}), ExitCode::usage, "--passes", out);
  expect_refused(restore({"--region", "disk:0,0,0.2", "--size-field", "0.1", "--log-out", rest}), ExitCode::usage, "not both", out);
  expect_refused(restore({"--log-out", rest}), ExitCode::usage, "--log-out", out);
  expect_refused(restore({"--region", "disk:0,0,0.2", "--trigger", "2", "--log-out", rest}), ExitCode::usage, "--trigger", out);
  expect_refused(restore({"--region", "disk:0,0,0.2", "--log-out", c}), ExitCode::usage, "--log-out", out);
  expect_refused(restore({"--region", "wedge:1", "--log-out", rest}), ExitCode::bad_spec, "wedge", out);
  expect_refused(restore({"--region", "disk:50,50,0.1", "--log-out", rest}), ExitCode::bad_spec, "selects no quads", out);
  expect_refused(run_cli({"restore", c, "--log", dir + "/o.qlog", "-o", out, "--region", "disk:0,0,0.2", "--log-out", rest}),
                 ExitCode::log_mismatch, "does not belong", out);
  EXPECT_FALSE(exists(rest));
  // A log that cannot be written: no mesh either.
  expect_refused(restore({"--region", "disk:0,0,0.2", "--log-out", dir + "/missing/p.qlog"}), ExitCode::output_failed, "p.qlog", out);
  // --chain needs --log, and a log of the input.
  expect_refused(run_cli({"coarsen", c, "-o", dir + "/c2.msh", "--region", "disk:0,0,0.5", "--chain", l}), ExitCode::usage, "--chain",
                 dir + "/c2.msh");
  expect_refused(run_cli({"coarsen", c, "-o", dir + "/c2.msh", "--region", "disk:0,0,0.5", "--chain", dir + "/o.qlog", "--log",
                          dir + "/c2.qlog"}),
                 ExitCode::log_mismatch, "does not belong", dir + "/c2.msh");
  EXPECT_FALSE(exists(dir + "/c2.qlog"));
  // A region that meets no group undoes nothing: the input, and a rest log that is the log.
  ok(restore({"--region", "disk:0.9,0,0.08", "--log-out", rest, "-q"}));
  EXPECT_TRUE(read_text(out) == read_text(c));
  ok(run_cli({"restore", out, "--log", rest, "-o", dir + "/r.msh", "-q"}));
  EXPECT_TRUE(read_text(dir + "/r.msh") == read_text(in));
}
