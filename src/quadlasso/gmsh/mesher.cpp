#include "quadlasso/gmsh/mesher.h"
#include "quadlasso/gmsh/gmsh_session.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "quadlasso/core/errors.h"
#include "quadlasso/io/atomic_file.h"
#include "quadlasso/io/msh_reader.h"

namespace quadlasso {

MeshAlgorithm parse_mesh_algorithm(const std::string& name) {
  if (name == "frontal-quad") return MeshAlgorithm::frontal_quad;
  if (name == "frontal") return MeshAlgorithm::frontal;
  if (name == "pack") return MeshAlgorithm::pack;
  throw InputError(fmt::format("unknown meshing algorithm '{}' (use frontal-quad, frontal or pack)", name), ExitCode::usage);
}

const char* to_string(MeshAlgorithm a) {
  switch (a) {
    case MeshAlgorithm::frontal_quad: return "frontal-quad";
    case MeshAlgorithm::frontal: return "frontal";
    case MeshAlgorithm::pack: return "pack";
  }
  return "?";
}

namespace {

int gmsh_algorithm_number(MeshAlgorithm a) {
  switch (a) {
    case MeshAlgorithm::frontal_quad: return 8;
    case MeshAlgorithm::frontal: return 6;
    case MeshAlgorithm::pack: return 9;
  }
  return 8;
}

std::string gmsh_program() {
  const char* env = std::getenv("QUADLASSO_GMSH");
  return env && *env ? env : "gmsh";
}

// The running gmsh program, for stop_gmsh (0: none). Lock-free, so a signal handler may read it.
std::atomic<pid_t> g_gmsh_pid{0};

struct RunOutcome {
  int exit_code = -1;
  int signal = 0;
  std::string output;
};

// Runs the gmsh program in a fresh process. Meshing happens in a new process image on purpose:
// besides isolating crashes, Gmsh's frontal-quad result was seen to depend on the heap state of
// the process it runs in (a forked copy of a busy process gave a different mesh than a fresh one),
// and the same input must always give the same mesh.
RunOutcome run_gmsh(const std::vector<std::string>& args) {
  int fds[2];
  if (::pipe(fds) != 0) throw GmshError(fmt::format("cannot start Gmsh: {}", std::strerror(errno)));
  std::fflush(nullptr);
  // SIGINT and SIGTERM are held from the fork until the child's pid is recorded, so that the
  // handler always knows the child it must stop; the child gets the caller's mask back.
  sigset_t stop_signals, saved;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  ::sigprocmask(SIG_BLOCK, &stop_signals, &saved);
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int err = errno;
    ::sigprocmask(SIG_SETMASK, &saved, nullptr);
    ::close(fds[0]);
    ::close(fds[1]);
    throw GmshError(fmt::format("cannot start Gmsh: {}", std::strerror(err)));
  }
  if (pid == 0) {
    // Gmsh gets the default dispositions (quadlasso's handler must not run in the child, and a
    // file-size limit must stop Gmsh with a signal quadlasso reports rather than a short file).
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    ::signal(SIGXFSZ, SIG_DFL);
    ::sigprocmask(SIG_SETMASK, &saved, nullptr);
    ::close(fds[0]);
    ::dup2(fds[1], 1);
    ::dup2(fds[1], 2);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, 0);
    std::vector<std::string> all = args;
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execvp(argv[0], argv.data());
    const char* msg = "cannot run the gmsh program\n";
    ssize_t w = ::write(1, msg, std::strlen(msg));
    (void)w;
    ::_exit(127);
  }
  g_gmsh_pid.store(pid);
  ::sigprocmask(SIG_SETMASK, &saved, nullptr);
  ::close(fds[1]);
  RunOutcome out;
  char buf[8192];
  for (;;) {
    const ssize_t r = ::read(fds[0], buf, sizeof buf);
    if (r > 0) out.output.append(buf, static_cast<std::size_t>(r));
    else if (r < 0 && errno == EINTR) continue;
    else break;
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  g_gmsh_pid.store(0);
  if (WIFSIGNALED(status)) out.signal = WTERMSIG(status);
  else if (WIFEXITED(status)) out.exit_code = WEXITSTATUS(status);
  return out;
}

// Gmsh's first error line, without its "Error   : " prefix.
std::string first_error(const std::string& output) {
  std::istringstream in(output);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("Error", 0) == 0) {
      const auto colon = line.find(':');
      return colon == std::string::npos ? line : line.substr(colon + 2);
    }
  return {};
}

// Gmsh's error lines, each with the surface it was meshing when it logged it (0: none, i.e. not
// while meshing a surface). Gmsh logs "Meshing surface N (...)" before each surface.
std::vector<std::pair<int, std::string>> errors_by_surface(const std::string& output) {
  std::vector<std::pair<int, std::string>> out;
  std::istringstream in(output);
  std::string line;
  int surface = 0;
  bool summary = false;
  while (std::getline(in, line)) {
    const auto at = line.find("Meshing surface ");
    if (line.rfind("Info", 0) == 0 && at != std::string::npos) {
      const std::string rest = line.substr(at + 16);
      surface = std::atoi(rest.c_str());
      if (rest.find(" order ") != std::string::npos || rest.find('(') == std::string::npos) surface = 0;
      continue;
    }
    if (line.rfind("Info", 0) == 0 && line.find("Done meshing 2D") != std::string::npos) surface = 0;
    if (line.rfind("Error", 0) == 0) {
      const auto colon = line.find(':');
      std::string msg = colon == std::string::npos ? line : line.substr(colon + 2);
      // Gmsh's closing summary (dashes, "Mesh generation error summary", counts) repeats nothing new.
      if (msg.find("error summary") != std::string::npos) summary = true;
      if (summary || msg.find("----") == 0) continue;
      out.emplace_back(surface, msg);
    }
  }
  return out;
}

// Surfaces that have elements other than quads.
std::vector<int> surfaces_with_non_quads(const MshFile& f) {
  std::vector<int> out;
  for (const MshElementBlock& b : f.element_blocks)
    if (msh_element_dim(b.type) == 2 && b.type != msh_quad && !b.tags.empty() &&
        std::find(out.begin(), out.end(), b.tag) == out.end())
      out.push_back(b.tag);
  std::sort(out.begin(), out.end());
  return out;
}

std::string tag_list(const std::vector<int>& tags) {
  std::string s;
  for (std::size_t i = 0; i < tags.size(); ++i) s += (i ? ", " : "") + std::to_string(tags[i]);
  return s;
}

std::size_t non_quads(const MshFile& f) {
  std::size_t n = 0;
  for (const MshElementBlock& b : f.element_blocks)
    if (msh_element_dim(b.type) >= 2 && b.type != msh_quad) n += b.tags.size();
  return n;
}

}  // namespace

void stop_gmsh() noexcept {
  const pid_t pid = g_gmsh_pid.exchange(0);
  if (pid <= 0) return;
  ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
}

MshFile mesh_geo(const std::string& geo_path, const MeshOptions& opt, MeshResult* result) {
  require_readable_file(geo_path);
  if (!(opt.size_factor > 0) || !std::isfinite(opt.size_factor))
    throw InputError(fmt::format("--size-factor must be a positive number, not {}", opt.size_factor), ExitCode::usage);

  TemporaryFolder tmp;
  const std::string out = tmp.file("mesh.msh");
  const auto t0 = std::chrono::steady_clock::now();
  // The frontal-quad algorithm crashes without Mesh.CrossFieldClosestPoint = 0 in this Gmsh build
  // (no ANN library; see GMSH-NOTES). The size factor goes in as -clscale, which Gmsh applies
  // before it reads the model (structured models compute their cell counts from it).
  //
  // Options go in as -setnumber, never as -string: Gmsh parses a -string by writing it to
  // $HOME/.gmsh-tmp, reading that file back and deleting it, so two gmsh programs started at
  // once under one HOME (two quadlasso commands, or the test suite's parallel jobs) can each read
  // the other's options; a run of the per-surface fallback was seen to get another run's
  // full-quad options and fail.
  using Options = std::vector<std::pair<const char*, int>>;
  auto base_with = [](int algorithm) -> Options {
    return {{"General.NumThreads", 1},
            {"Mesh.Algorithm", algorithm},
            {"Mesh.CrossFieldClosestPoint", 0},
            {"Mesh.RecombineAll", 1},
            {"Mesh.Binary", 0}};
  };
  const Options base = base_with(gmsh_algorithm_number(opt.algorithm));
  struct Attempt {
    const char* name;
    Options options;
  };
  const Attempt attempts[] = {
      {"blossom full-quad", {{"Mesh.RecombinationAlgorithm", 3}}},
      {"simple full-quad", {{"Mesh.RecombinationAlgorithm", 2}}},
      {"all-quad subdivision", {{"Mesh.RecombinationAlgorithm", 3}, {"Mesh.SubdivisionAlgorithm", 1}}},
  };
  auto run = [&](const std::string& model, const Options& first, const Options& then) {
    std::vector<std::string> args = {gmsh_program(), model, "-2", "-format", "msh41", "-o", out, "-clscale",
                                     fmt::format("{}", opt.size_factor)};
    for (const Options* o : {&first, &then})
      for (const auto& [name, value] : *o) {
        args.push_back("-setnumber");
        args.push_back(name);
        args.push_back(std::to_string(value));
      }
    const RunOutcome r = run_gmsh(args);
    if (r.signal)
      throw GmshError(fmt::format("Gmsh crashed ({}) while meshing {} with the {} algorithm", strsignal(r.signal),
                                  geo_path, to_string(opt.algorithm)));
    if (r.exit_code == 127 && r.output.find("cannot run the gmsh program") != std::string::npos)
      throw GmshError(fmt::format("cannot run the gmsh program ({}): install Debian's gmsh package", gmsh_program()));
    return r;
  };
  auto finish = [&](MshFile file, const std::string& how) {
    if (result) {
      result->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      result->recombination = how;
      if (how != attempts[0].name) result->warnings.push_back("all quads obtained by " + how);
    }
    return file;
  };
  std::size_t left_before = 0;
  std::vector<int> refused;     // surfaces on which the first attempt failed
  std::string refused_reason;
  for (const Attempt& a : attempts) {
    const RunOutcome r = run(geo_path, base, a.options);
    const std::string err = first_error(r.output);
    if (r.exit_code != 0 || !err.empty()) {
      // Errors Gmsh logged while meshing particular surfaces (full-quad recombination refused on
      // a periodic face, or the frontal-quad algorithm failing there): those surfaces take the
      // per-surface fallback. Any other error is the model's.
      const auto errors = errors_by_surface(r.output);
      bool all_on_surfaces = !errors.empty() && &a == &attempts[0];
      for (const auto& [surface, msg] : errors) {
        if (surface == 0) all_on_surfaces = false;
        else if (std::find(refused.begin(), refused.end(), surface) == refused.end()) refused.push_back(surface);
      }
      if (!all_on_surfaces)
        throw GmshError(err.empty() ? fmt::format("Gmsh failed on {} (exit status {})", geo_path, r.exit_code) : err);
      refused_reason = errors.front().second;
      std::sort(refused.begin(), refused.end());
      break;
    }
    MshFile file = read_msh(out);
    const std::size_t left = non_quads(file);
    if (left == 0) {
      std::string how = a.name;
      if (left_before) how += fmt::format(" (the previous recombination left {} other elements)", left_before);
      return finish(std::move(file), how);
    }
    left_before = left;
  }
  if (refused.empty())
    throw GmshError(fmt::format("Gmsh left {} elements that are not quadrangles in {}, even with its all-quad subdivision "
                                "(does the .geo set its own Mesh.RecombinationAlgorithm or Mesh.SubdivisionAlgorithm?)",
                                left_before, geo_path));

  // The fallback: the frontal algorithm (6; frontal-quad fails on the refused surfaces), blossom
  // recombination (1; full-quad is refused there) and Gmsh's all-quad subdivision. Subdivision is
  // one global option, so every surface gets it (the mesh stays conformal across their curves);
  // and every surface takes the frontal algorithm, because frontal-quad and packing, followed by
  // subdivision, were seen to give different meshes when only the length of the environment
  // changed (a 3-D shell's planar face), and the same input must give the same mesh.
  const RunOutcome r = run(geo_path, base_with(6), {{"Mesh.RecombinationAlgorithm", 1}, {"Mesh.SubdivisionAlgorithm", 1}});
  const std::string err = first_error(r.output);
  if (r.exit_code != 0 || !err.empty()) {
    const auto errors = errors_by_surface(r.output);
    for (const auto& [surface, msg] : errors)
      if (surface != 0)
        throw GmshError(fmt::format("Gmsh cannot give surface {} of {} quadrangles: {} (and before, with {}: {})", surface,
                                    geo_path, msg, attempts[0].name, refused_reason));
    throw GmshError(err.empty() ? fmt::format("Gmsh failed on {} (exit status {})", geo_path, r.exit_code) : err);
  }
  MshFile file = read_msh(out);
  const std::vector<int> left = surfaces_with_non_quads(file);
  if (!left.empty())
    throw GmshError(fmt::format("Gmsh cannot give surface{} {} of {} quadrangles: {} elements are not quadrangles even "
                                "with its all-quad subdivision (before, with {}: {})",
                                left.size() > 1 ? "s" : "", tag_list(left), geo_path, non_quads(file), attempts[0].name,
                                refused_reason));
  if (result) {
    std::vector<int> all;
    for (const MshEntity& e : file.entities)
      if (e.dim == 2) all.push_back(e.tag);
    std::sort(all.begin(), all.end());
    for (int s : all) {
      const bool fell = std::binary_search(refused.begin(), refused.end(), s);
      result->surfaces.push_back({s, "frontal + blossom + all-quad subdivision",
                                  fell ? "refused " + std::string(attempts[0].name) + ": " + refused_reason
                                       : "with the others: subdivision is global"});
    }
  }
  return finish(std::move(file), fmt::format("frontal + blossom + all-quad subdivision, as Gmsh refused {} on surface{} {} "
                                             "({})",
                                             attempts[0].name, refused.size() > 1 ? "s" : "", tag_list(refused),
                                             refused_reason));
}

}  // namespace quadlasso
