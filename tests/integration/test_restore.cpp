// Reversible coarsening through the command line (invariant 4): for every geo/ model and both
// methods, `coarsen --log` then `restore` gives back the original file byte for byte; undoing the
// last N passes gives the file a run with N fewer passes writes; cycling does not drift; a log of
// another mesh, a truncated log and a damaged log are refused with exit code 8, one line, and no
// output file.

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "integration/support.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/io/msh_convert.h"

using namespace quadlasso;
using namespace quadlasso::test;

namespace {

int code(ExitCode c) { return static_cast<int>(c); }

std::string param_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string n = info.param.substr(0, info.param.find('.'));
  std::replace(n.begin(), n.end(), '-', '_');
  return n;
}

struct Box {
  double x0, y0, x1, y1, z0, z1;
};
Box bounds(const QuadMesh& m) {
  Box b{1e300, 1e300, -1e300, -1e300, 1e300, -1e300};
  for (std::size_t i = 0; i < m.node_capacity(); ++i) {
    const Vec3& p = m.position(Node(static_cast<std::uint32_t>(i)));
    b.x0 = std::min(b.x0, p.x());
    b.y0 = std::min(b.y0, p.y());
    b.x1 = std::max(b.x1, p.x());
    b.y1 = std::max(b.y1, p.y());
    b.z0 = std::min(b.z0, p.z());
    b.z1 = std::max(b.z1, p.z());
  }
  return b;
}

// Two interior regions of a model, left and right of its centre.
std::pair<std::string, std::string> regions_of(const std::string& mesh) {
  const Box b = bounds(read_document(mesh).mesh);
  const double w = b.x1 - b.x0, h = b.y1 - b.y0, cx = 0.5 * (b.x0 + b.x1);
  const double d = b.z1 - b.z0, cz = 0.5 * (b.z0 + b.z1);
  if (d > 1e-6 * std::hypot(w, h))  // a 3-D shell: below and above its middle in z
    return {fmt::format("box:{},{},{},{},{},{}", b.x0 - 1, b.y0 - 1, b.z0 + 0.15 * d, b.x1 + 1, b.y1 + 1, cz),
            fmt::format("box:{},{},{},{},{},{}", b.x0 - 1, b.y0 - 1, cz, b.x1 + 1, b.y1 + 1, b.z1 - 0.15 * d)};
  return {fmt::format("box:{},{},{},{}", b.x0 + 0.15 * w, b.y0 + 0.2 * h, cx, b.y1 - 0.2 * h),
          fmt::format("box:{},{},{},{}", cx, b.y0 + 0.2 * h, b.x1 - 0.15 * w, b.y1 - 0.2 * h)};
}

// Runs coarsen; returns the number of passes (from the report).
int coarsen(const std::string& in, const std::string& out, const std::string& region, const std::string& method,
            const std::string& log, int max_passes = 0, const std::string& ratio = "0.4") {
  const std::string report = out + ".json";
  std::vector<std::string> args{"coarsen", in, "-o", out, "--region", region, "--ratio", ratio, "--method", method,
                                "--report", report, "-q"};
  if (!log.empty()) args.insert(args.end(), {"--log", log});
  if (max_passes > 0) args.insert(args.end(), {"--max-passes", std::to_string(max_passes)});
  const RunResult r = run_cli(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  if (r.exit_code != 0) return -1;
  return static_cast<int>(nlohmann::json::parse(read_text(report))["passes"].size());
}

RunResult restore(const std::string& in, const std::string& log, const std::string& out, int passes = 0) {
  std::vector<std::string> args{"restore", in, "--log", log, "-o", out, "-q"};
  if (passes > 0) args.insert(args.end(), {"--passes", std::to_string(passes)});
  return run_cli(args);
}

void expect_refused(const RunResult& r, const std::string& out, const std::string& needle, ExitCode expected = ExitCode::log_mismatch) {
  EXPECT_EQ(r.exit_code, code(expected)) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
  EXPECT_FALSE(exists(out)) << "an output file was written";
}

// The whole run undone gives the original file (and document); the last N passes undone give
// what a run with N fewer passes writes, and from that file the same log undoes the rest.
// `passes` gets the number of passes the run made.
void check_restores(const std::string& in, const std::string& region, const std::string& method, const std::string& ratio,
                    int& passes) {
  SCOPED_TRACE(method + " " + region + " ratio " + ratio);
  const std::string original = read_text(in);
  const std::string canonical = format_document(read_document(in));
  {
    const std::string dir = scratch_dir("restore");
    passes = coarsen(in, dir + "/c.msh", region, method, dir + "/c.qlog", 0, ratio);
    ASSERT_GE(passes, 0);
    const std::string coarse = read_text(dir + "/c.msh");
    if (passes > 0) {
      ASSERT_NE(coarse, original);
    }
    // The whole run undone: the original file, and the same document.
    const RunResult r = restore(dir + "/c.msh", dir + "/c.qlog", dir + "/r.msh");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(read_text(dir + "/r.msh") == original) << "restored file differs from the original";
    EXPECT_TRUE(format_document(read_document(dir + "/r.msh")) == canonical);
    EXPECT_EQ(read_text(dir + "/c.msh"), coarse) << "restore changed its input";
    EXPECT_EQ(read_text(in), original);
    // The last N passes undone: what a run with N fewer passes writes.
    std::vector<int> undo;
    if (passes >= 2) undo.push_back(1);
    if (passes >= 3) undo.push_back(passes - 1);
    for (int n : undo) {
      const std::string shorter = fmt::format("{}/short{}.msh", dir, n);
      ASSERT_EQ(coarsen(in, shorter, region, method, "", passes - n, ratio), passes - n);
      const std::string out = fmt::format("{}/undo{}.msh", dir, n);
      const RunResult u = restore(dir + "/c.msh", dir + "/c.qlog", out, n);
      ASSERT_EQ(u.exit_code, 0) << u.err;
      EXPECT_TRUE(read_text(out) == read_text(shorter)) << "undoing " << n << " of " << passes << " passes";
      // And from the shorter run's file, the same log undoes the rest.
      const RunResult rest = restore(shorter, dir + "/c.qlog", out + ".rest.msh");
      ASSERT_EQ(rest.exit_code, 0) << rest.err;
      EXPECT_TRUE(read_text(out + ".rest.msh") == original);
    }
  }
}

}  // namespace

class Restore : public ::testing::TestWithParam<std::string> {};

TEST_P(Restore, IsTheIdentityAndUndoingPassesGivesTheShorterRun) {
  // Ratio 0.6 takes the lasso method through two passes on most models. The adaptive chord method
  // finds a closed chord in few box regions; a run that removes nothing is restored as well.
  const std::string in = meshed(GetParam());
  const std::string region = regions_of(in).first;
  int passes = 0;
  check_restores(in, region, "lasso", "0.6", passes);
  EXPECT_GE(passes, 1) << "the lasso method removed nothing";
  check_restores(in, region, "adaptive-chord", "0.4", passes);
}

INSTANTIATE_TEST_SUITE_P(Geo, Restore, ::testing::ValuesIn(all_models()), param_name);

TEST(RestorePasses, AdaptiveChordRunsOfSeveralPassesUndoPassByPass) {
  // The annulus's rings are circular chords: two passes of the adaptive chord method.
  int passes = 0;
  check_restores(meshed("annulus.geo"), "disk:0,0,1.8", "adaptive-chord", "0.5", passes);
  EXPECT_EQ(passes, 2);
}

TEST(RestoreCycles, TwentyCyclesDoNotDrift) {
  // Odd cycles coarsen a box with the lasso method, even ones a ring with the adaptive chord
  // method (two passes); each is restored before the next.
  const std::string start = meshed("annulus.geo");
  const std::string original = read_text(start);
  const std::string box = regions_of(start).first;
  const std::string dir = scratch_dir("cycles");
  std::string current = start, first_odd, first_even;
  for (int cycle = 1; cycle <= 20; ++cycle) {
    SCOPED_TRACE(fmt::format("cycle {}", cycle));
    const bool even = cycle % 2 == 0;
    const std::string c = fmt::format("{}/c{}.msh", dir, cycle), log = fmt::format("{}/c{}.qlog", dir, cycle),
                      r = fmt::format("{}/r{}.msh", dir, cycle);
    const int passes = even ? coarsen(current, c, "disk:0,0,1.8", "adaptive-chord", log, 0, "0.5")
                            : coarsen(current, c, box, "lasso", log, 0, "0.5");
    ASSERT_EQ(passes, even ? 2 : 1);
    // The same input and options give the same coarse mesh every time.
    std::string& first = even ? first_even : first_odd;
    if (first.empty()) {
      first = read_text(c);
    } else {
      EXPECT_TRUE(read_text(c) == first) << "coarsening is not deterministic";
    }
    const RunResult rr = restore(c, log, r);
    ASSERT_EQ(rr.exit_code, 0) << rr.err;
    ASSERT_TRUE(read_text(r) == original) << "the mesh drifted";
    current = r;
  }
}

TEST(RestoreCycles, NestedRunsUndoInReverseOrder) {
  const std::string start = meshed("plate-hole.geo");
  const auto [a, b] = regions_of(start);
  const std::string dir = scratch_dir("nested");
  ASSERT_GE(coarsen(start, dir + "/a.msh", a, "lasso", dir + "/a.qlog"), 1);
  ASSERT_GE(coarsen(dir + "/a.msh", dir + "/ab.msh", b, "lasso", dir + "/b.qlog"), 1);
  // The first log does not belong to the twice-coarsened mesh.
  expect_refused(restore(dir + "/ab.msh", dir + "/a.qlog", dir + "/x.msh"), dir + "/x.msh", "does not belong");
  ASSERT_EQ(restore(dir + "/ab.msh", dir + "/b.qlog", dir + "/a2.msh").exit_code, 0);
  EXPECT_TRUE(read_text(dir + "/a2.msh") == read_text(dir + "/a.msh"));
  ASSERT_EQ(restore(dir + "/a2.msh", dir + "/a.qlog", dir + "/s.msh").exit_code, 0);
  EXPECT_TRUE(read_text(dir + "/s.msh") == read_text(start));
}

TEST(RestoreRefuses, ForeignTruncatedAndDamagedLogs) {
  const std::string disk = meshed("disk.geo"), plate = meshed("plate-hole.geo");
  const std::string disk_bytes = read_text(disk);
  const std::string dir = scratch_dir("refuse");
  ASSERT_GE(coarsen(disk, dir + "/d.msh", regions_of(disk).first, "lasso", dir + "/d.qlog"), 1);
  ASSERT_GE(coarsen(plate, dir + "/p.msh", regions_of(plate).first, "lasso", dir + "/p.qlog"), 1);
  const std::string coarse = read_text(dir + "/d.msh"), log = read_text(dir + "/d.qlog");
  const std::string out = dir + "/out.msh";

  expect_refused(restore(dir + "/d.msh", dir + "/p.qlog", out), out, "does not belong to");
  expect_refused(restore(disk, dir + "/d.qlog", out), out, "already the mesh");

  const std::vector<std::size_t> cuts{0, 10, log.size() / 3, log.size() / 2, log.size() - 72, log.size() - 1};
  for (std::size_t n : cuts) {
    write_text(dir + "/t.qlog", log.substr(0, n));
    expect_refused(restore(dir + "/d.msh", dir + "/t.qlog", out), out, n == 0 ? "empty" : "truncated");
  }
  std::mt19937 rng(2024);
  std::uniform_int_distribution<std::size_t> at(0, log.size() - 1);
  std::uniform_int_distribution<int> bit(0, 7);
  for (int trial = 0; trial < 25; ++trial) {
    std::string t = log;
    const std::size_t i = at(rng);
    t[i] = static_cast<char>(t[i] ^ (1 << bit(rng)));
    write_text(dir + "/f.qlog", t);
    const RunResult r = restore(dir + "/d.msh", dir + "/f.qlog", out);
    SCOPED_TRACE(fmt::format("flip at byte {} of {}", i, log.size()));
    EXPECT_EQ(r.exit_code, code(ExitCode::log_mismatch)) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.err.find("corrupt") != std::string::npos || r.err.find("truncated") != std::string::npos ||
                r.err.find("not a quadlasso coarsening log") != std::string::npos)
        << r.err;
    EXPECT_FALSE(exists(out));
  }
  // Not a log at all, a missing log, bad --passes.
  expect_refused(restore(dir + "/d.msh", disk, out), out, "not a quadlasso coarsening log");
  expect_refused(restore(dir + "/d.msh", dir + "/none.qlog", out), out, "none.qlog", ExitCode::input_missing);
  expect_refused(restore(dir + "/d.msh", dir + "/d.qlog", out, 99), out, "out of range", ExitCode::usage);
  expect_refused(run_cli({"restore", dir + "/d.msh", "--log", dir + "/d.qlog", "-o", out, "--passes", "0"}), out, "--passes",
                 ExitCode::usage);
  expect_refused(run_cli({"restore", dir + "/d.msh", "--log", dir + "/d.qlog", "-o", dir + "/d.msh"}), out, "overwrite",
                 ExitCode::usage);
  // Nothing was touched.
  EXPECT_EQ(read_text(dir + "/d.msh"), coarse);
  EXPECT_EQ(read_text(dir + "/d.qlog"), log);
  EXPECT_EQ(read_text(disk), disk_bytes);
}

TEST(RestoreRefuses, CoarsenWithALogThatCannotBeWrittenWritesNoMesh) {
  const std::string disk = meshed("disk.geo");
  const std::string dir = scratch_dir("nolog");
  const RunResult r = run_cli({"coarsen", disk, "-o", dir + "/c.msh", "--region", regions_of(disk).first, "--ratio", "0.4",
                               "--log", dir + "/missing/c.qlog", "-q"});
  EXPECT_EQ(r.exit_code, code(ExitCode::output_failed)) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(exists(dir + "/c.msh"));
  const RunResult same = run_cli({"coarsen", disk, "-o", dir + "/c.msh", "--region", regions_of(disk).first, "--log",
                                  dir + "/c.msh", "-q"});
  EXPECT_EQ(same.exit_code, code(ExitCode::usage)) << same.err;
  EXPECT_FALSE(exists(dir + "/c.msh"));
}
