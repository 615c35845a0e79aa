// Faults: runs killed or interrupted at any moment, Gmsh crashing while it meshes. An output path
// must hold either nothing, the previous file, or the complete new file; never a partial one.
//
// The moments at which signals land vary from run to run; no assertion depends on which moment
// was hit. Where a test needs the command caught in the middle of a write, it stops the command
// (SIGSTOP) once the temporary file exists and checks that it really is there before going on.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include <fmt/format.h>

#include "integration/reliability_support.h"
#include "integration/support.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/io/msh_convert.h"

using namespace quadlasso;
using namespace quadlasso::test;

namespace {

namespace fs = std::filesystem;

int code(ExitCode c) { return static_cast<int>(c); }

// A coarsening run long enough (a second or two) to be hit while it works, writing a 1.5 MB
// file, and its complete output, made once.
struct LongRun {
  std::string in;
  std::vector<std::string> args(const std::string& out) const {
    return {"coarsen", in, "-o", out, "--region", "box:1,1,3,3", "--ratio", "0.5", "-q"};
  }
  std::string expected;  //!< the bytes a complete run writes (runs are deterministic)
  std::string previous;  //!< another complete output, standing for "the previous file"
};

const LongRun& long_run() {
  static const LongRun r = [] {
    LongRun l;
    l.in = meshed("far-field.geo", 0.5);
    const std::string dir = scratch_dir("long-run");
    RunResult a = run_cli(l.args(dir + "/a.msh"));
    if (a.exit_code != 0) throw std::runtime_error("the reference coarsening failed: " + a.err);
    l.expected = read_text(dir + "/a.msh");
    RunResult b = run_cli({"coarsen", l.in, "-o", dir + "/b.msh", "--region", "box:1,1,3,3", "--ratio", "0.3", "-q"});
    if (b.exit_code != 0) throw std::runtime_error("the second reference coarsening failed: " + b.err);
    l.previous = read_text(dir + "/b.msh");
    return l;
  }();
  return r;
}

// Whether a child has not ended yet (without reaping it).
bool running(pid_t pid) {
  siginfo_t info{};
  return ::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == 0;
}

// Polls until a temporary appears in `dir` or the process ends. On a temporary, stops the
// process and returns true if the temporary is still there once it is stopped (it may have been
// renamed in between); the process is then left stopped.
bool stop_during_write(pid_t pid, const std::string& dir) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while (std::chrono::steady_clock::now() < deadline && running(pid)) {
    if (!temporaries_in(dir).empty()) {
      ::kill(pid, SIGSTOP);
      // Wait until it is really stopped (or has ended), so that the listing below cannot race
      // with it; nothing is reaped here.
      siginfo_t info{};
      ::waitid(P_PID, static_cast<id_t>(pid), &info, WSTOPPED | WEXITED | WNOWAIT);
      if (info.si_code != CLD_STOPPED) return false;
      if (!temporaries_in(dir).empty()) return true;
      ::kill(pid, SIGCONT);
      return false;
    }
    ::usleep(100);
  }
  return false;
}

// The output path after a fault: nothing, the previous file, or the complete new one.
void expect_no_partial_output(const std::string& out, const std::string* previous) {
  if (!exists(out)) {
    EXPECT_EQ(previous, nullptr) << "the previous file was removed";
    return;
  }
  const std::string now = read_text(out);
  const bool is_previous = previous && now == *previous;
  const bool is_complete = now == long_run().expected;
  EXPECT_TRUE(is_previous || is_complete) << out << " holds " << now.size() << " bytes that are neither the previous "
                                          << "file nor the complete output";
}

bool process_gone(pid_t pid, int seconds) {
  for (int i = 0; i < seconds * 100; ++i) {
    if (::kill(pid, 0) != 0) return true;
    // A zombie still answers kill(pid, 0): look at its state.
    const std::string stat = read_text(fmt::format("/proc/{}/stat", pid));
    if (stat.empty()) return true;
    const auto paren = stat.rfind(')');
    if (paren != std::string::npos && paren + 2 < stat.size() && stat[paren + 2] == 'Z') return true;
    sleep_ms(10);
  }
  return false;
}

}  // namespace

// ---------------------------------------------------------------- Gmsh crashing

TEST(Faults, GmshCrashWhileMeshingIsReported) {
  // A stand-in for the gmsh program that dies of a segmentation fault, as Gmsh does with some
  // options.
  const std::string dir = scratch_dir("gmsh-segv");
  const std::string fake = dir + "/gmsh";
  write_script(fake, "kill -SEGV $$\n");
  fs::create_directory(dir + "/tmp");
  SpawnOptions opt;
  opt.env = {{"QUADLASSO_GMSH", fake}, {"TMPDIR", dir + "/tmp"}};
  const RunResult r = run_cli_with({"mesh", model("disk.geo"), "-o", dir + "/out.msh"}, opt);
  EXPECT_EQ(r.exit_code, code(ExitCode::gmsh_failed)) << r.err;
  EXPECT_NE(r.err.find("Gmsh crashed (Segmentation fault)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("disk.geo"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(dir + "/out.msh"));
  EXPECT_TRUE(list_dir(dir + "/tmp").empty()) << "a temporary folder was left behind";
}

TEST(Faults, RealGmshCrashFromAModelOptionIsReported) {
  // Gmsh 4.8.4's frontal-quad algorithm segfaults with Mesh.CrossFieldClosestPoint = 1 (see
  // GMSH-NOTES.md). quadlasso sets it to 0, but a .geo that sets it itself wins.
  const std::string dir = scratch_dir("gmsh-real-crash");
  const std::string geo = dir + "/crash.geo";
  write_text(geo, "Mesh.CrossFieldClosestPoint = 1;\n" + read_text(model("disk.geo")));
  const std::string before = read_text(geo);
  const RunResult r = run_cli({"mesh", geo, "-o", dir + "/out.msh"});
  EXPECT_EQ(r.exit_code, code(ExitCode::gmsh_failed)) << r.err;
  EXPECT_NE(r.err.find("Gmsh crashed"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(exists(dir + "/out.msh"));
  EXPECT_EQ(read_text(geo), before);
}

TEST(Faults, GmshProgramMissingIsReported) {
  const std::string dir = scratch_dir("gmsh-missing");
  SpawnOptions opt;
  opt.env = {{"QUADLASSO_GMSH", dir + "/no-such-gmsh"}};
  const RunResult r = run_cli_with({"mesh", model("disk.geo"), "-o", dir + "/out.msh"}, opt);
  EXPECT_EQ(r.exit_code, code(ExitCode::gmsh_failed)) << r.err;
  EXPECT_NE(r.err.find("cannot run the gmsh program"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(dir + "/out.msh"));
}

TEST(Faults, GmshWritingGarbageIsReported) {
  // A gmsh that "succeeds" but leaves a corrupt file: read back, refused, nothing written.
  const std::string dir = scratch_dir("gmsh-garbage");
  const std::string fake = dir + "/gmsh";
  // The output path follows -o in the arguments.
  write_script(fake,
               "while [ $# -gt 0 ]; do if [ \"$1\" = -o ]; then printf '$MeshFormat\\n4.1 0 8\\n$EndMesh' > \"$2\"; fi; "
               "shift; done\nexit 0\n");
  SpawnOptions opt;
  opt.env = {{"QUADLASSO_GMSH", fake}};
  const RunResult r = run_cli_with({"mesh", model("disk.geo"), "-o", dir + "/out.msh"}, opt);
  EXPECT_GE(r.exit_code, 1);
  EXPECT_LE(r.exit_code, 127);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(exists(dir + "/out.msh"));
}

TEST(Faults, MeshingsStartedAtOnceEachMeshWithTheirOwnOptions) {
  // Gmsh parses a -string option through a file in $HOME that every gmsh program under that
  // HOME writes, reads and deletes: meshings started at once could read each other's options.
  // The capped sphere takes two gmsh runs with different options (full-quad, refused on its
  // periodic face, then the fallback); with -string, 2 of 40 such runs at once failed or gave
  // another mesh. Every run here must give the mesh one run alone gives.
  const std::string reference = read_text(meshed("capped-sphere.geo"));
  const std::string dir = scratch_dir("meshings-at-once");
  fs::create_directory(dir + "/home");
  SpawnOptions opt;
  opt.env = {{"HOME", dir + "/home"}};
  constexpr int rounds = 4, at_once = 8;
  for (int round = 0; round < rounds; ++round) {
    std::vector<Spawned> runs;
    for (int i = 0; i < at_once; ++i)
      runs.push_back(spawn_cli({"mesh", model("capped-sphere.geo"), "-o", fmt::format("{}/{}.msh", dir, i), "-q"}, opt));
    for (int i = 0; i < at_once; ++i) {
      const RunResult r = wait_cli(runs[i]);
      ASSERT_EQ(r.exit_code, 0) << "round " << round << ", run " << i << ": " << r.err;
      EXPECT_TRUE(read_text(fmt::format("{}/{}.msh", dir, i)) == reference) << "round " << round << ", run " << i;
    }
  }
}

// ---------------------------------------------------------------- SIGINT and SIGTERM

class Interrupt : public ::testing::TestWithParam<int> {};

TEST_P(Interrupt, WhileGmshMeshesStopsGmshAndRemovesTemporaries) {
  const int sig = GetParam();
  const std::string dir = scratch_dir("sig-mesh");
  const std::string fake = dir + "/gmsh";
  // A gmsh that has begun writing its output, says so, and then takes forever.
  write_script(fake, "while [ $# -gt 0 ]; do if [ \"$1\" = -o ]; then printf '$MeshFormat\\n' > \"$2\"; fi; shift; done\n"
                     "echo $$ > '" + dir + "/gmsh.pid.tmp'; mv '" + dir + "/gmsh.pid.tmp' '" + dir + "/gmsh.pid'\n"
                     "exec sleep 600\n");
  fs::create_directory(dir + "/tmp");
  SpawnOptions opt;
  opt.env = {{"QUADLASSO_GMSH", fake}, {"TMPDIR", dir + "/tmp"}};
  const Spawned p = spawn_cli({"mesh", model("disk.geo"), "-o", dir + "/out.msh"}, opt);
  for (int i = 0; i < 6000 && !exists(dir + "/gmsh.pid"); ++i) sleep_ms(10);
  ASSERT_TRUE(exists(dir + "/gmsh.pid")) << "the stand-in gmsh never started";
  const pid_t gmsh = std::stoi(read_text(dir + "/gmsh.pid"));
  ASSERT_EQ(list_dir(dir + "/tmp").size(), 1u) << "the meshing temporary folder should exist now";
  ::kill(p.pid, sig);
  const RunResult r = wait_cli(p);
  EXPECT_EQ(r.exit_code, code(ExitCode::interrupted)) << r.err;
  EXPECT_NE(r.err.find(sig == SIGINT ? "interrupted (SIGINT)" : "terminated (SIGTERM)"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(dir + "/out.msh"));
  EXPECT_TRUE(list_dir(dir + "/tmp").empty()) << "the temporary folder was left behind";
  const bool gone = process_gone(gmsh, 10);
  if (!gone) ::kill(gmsh, SIGKILL);
  EXPECT_TRUE(gone) << "gmsh kept running after quadlasso stopped";
}

TEST_P(Interrupt, DuringTheWriteRemovesTheTemporaryAndKeepsThePreviousFile) {
  const int sig = GetParam();
  const LongRun& run = long_run();
  int caught = 0;
  for (int attempt = 0; attempt < 20 && caught == 0; ++attempt) {
    const std::string dir = scratch_dir("sig-write");
    const std::string out = dir + "/out.msh";
    write_text(out, run.previous);
    const Spawned p = spawn_cli(run.args(out));
    const bool stopped = stop_during_write(p.pid, dir);
    if (stopped) {
      ++caught;
      ::kill(p.pid, sig);
      ::kill(p.pid, SIGCONT);
    }
    const RunResult r = wait_cli(p);
    if (stopped) {
      EXPECT_EQ(r.exit_code, code(ExitCode::interrupted)) << r.err;
      EXPECT_NE(r.err.find("no output written"), std::string::npos) << r.err;
      EXPECT_TRUE(read_text(out) == run.previous) << "the previous file was changed";
    } else {
      EXPECT_EQ(r.exit_code, 0) << r.err;
      EXPECT_TRUE(read_text(out) == run.expected) << "not the complete output";
    }
    EXPECT_TRUE(temporaries_in(dir).empty()) << "a temporary was left behind: " << temporaries_in(dir).front();
  }
  if (caught == 0) GTEST_SKIP() << "every write finished before the command could be stopped in it";
}

TEST_P(Interrupt, AtAnyMomentOfACoarseningStopsCleanly) {
  const int sig = GetParam();
  const LongRun& run = long_run();
  int interrupted = 0;
  for (int delay : {0, 10, 50, 200, 500, 1000}) {
    SCOPED_TRACE(fmt::format("signal after {} ms", delay));
    const std::string dir = scratch_dir("sig-any");
    const std::string out = dir + "/out.msh";
    const Spawned p = spawn_cli(run.args(out));
    sleep_ms(delay);
    ::kill(p.pid, sig);
    const RunResult r = wait_cli(p);
    // Either it stopped with the message and wrote nothing, or it had finished. A signal that
    // lands before main() has installed the handler (while the program is still being loaded)
    // ends it with the default action: nothing can have been written then either.
    if (r.exit_code == code(ExitCode::interrupted)) {
      ++interrupted;
      EXPECT_NE(r.err.find(sig == SIGINT ? "SIGINT" : "SIGTERM"), std::string::npos) << r.err;
      EXPECT_FALSE(exists(out));
    } else if (r.exit_code == 128 + sig) {
      EXPECT_TRUE(r.err.empty()) << r.err;
      EXPECT_FALSE(exists(out));
    } else {
      EXPECT_EQ(r.exit_code, 0) << r.err;
      EXPECT_TRUE(read_text(out) == run.expected) << "not the complete output";
    }
    EXPECT_TRUE(temporaries_in(dir).empty());
  }
  RecordProperty("interrupted_runs", interrupted);
}

INSTANTIATE_TEST_SUITE_P(Signals, Interrupt, ::testing::Values(SIGINT, SIGTERM),
                         [](const ::testing::TestParamInfo<int>& i) { return std::string(i.param == SIGINT ? "SIGINT" : "SIGTERM"); });

// ---------------------------------------------------------------- SIGKILL

TEST(Faults, SigkillAtAnyMomentLeavesNothingOrThePreviousFile) {
  const LongRun& run = long_run();
  for (bool with_previous : {false, true}) {
    for (int delay : {0, 5, 20, 100, 300, 700, 1500}) {
      SCOPED_TRACE(fmt::format("previous file: {}, SIGKILL after {} ms", with_previous, delay));
      const std::string dir = scratch_dir("kill-any");
      const std::string out = dir + "/out.msh";
      if (with_previous) write_text(out, run.previous);
      const Spawned p = spawn_cli(run.args(out));
      sleep_ms(delay);
      ::kill(p.pid, SIGKILL);
      const RunResult r = wait_cli(p);
      EXPECT_TRUE(r.exit_code == 128 + SIGKILL || r.exit_code == 0) << r.exit_code << " " << r.err;
      expect_no_partial_output(out, with_previous ? &run.previous : nullptr);
      // A temporary may be left by SIGKILL (nothing can remove it); it is hidden and named after
      // the output, so that it is recognisable.
      for (const std::string& t : temporaries_in(dir)) EXPECT_EQ(t.rfind(".out.msh.tmp-", 0), 0u) << t;
    }
  }
}

TEST(Faults, SigkillInTheMiddleOfTheWriteKeepsThePreviousFile) {
  const LongRun& run = long_run();
  int caught = 0;
  for (int attempt = 0; attempt < 20 && caught < 3; ++attempt) {
    const std::string dir = scratch_dir("kill-write");
    const std::string out = dir + "/out.msh";
    write_text(out, run.previous);
    const Spawned p = spawn_cli(run.args(out));
    const bool stopped = stop_during_write(p.pid, dir);
    if (stopped) {
      ++caught;
      // Let it write a little more before the kill, at a different point each time.
      if (caught > 1) {
        ::kill(p.pid, SIGCONT);
        ::usleep(static_cast<useconds_t>(500 * caught));
      }
      ::kill(p.pid, SIGKILL);
    }
    const RunResult r = wait_cli(p);
    if (stopped) {
      EXPECT_EQ(r.exit_code, 128 + SIGKILL);
      expect_no_partial_output(out, &run.previous);
      EXPECT_FALSE(temporaries_in(dir).empty() && read_text(out) == run.previous)
          << "killed in the middle of the write, yet no temporary was left: where did the bytes go?";
      if (caught == 1) {
        // The next run, beside the temporary the killed one left, writes the complete file.
        const RunResult again = run_cli(run.args(out));
        EXPECT_EQ(again.exit_code, 0) << again.err;
        EXPECT_TRUE(read_text(out) == run.expected) << "not the complete output";
      }
    } else {
      EXPECT_EQ(r.exit_code, 0) << r.err;
      EXPECT_TRUE(read_text(out) == run.expected) << "not the complete output";
    }
  }
  if (caught == 0) GTEST_SKIP() << "every write finished before the command could be stopped in it";
}
