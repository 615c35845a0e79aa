#include "integration/reliability_support.h"

#include <fcntl.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <linux/capability.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

namespace quadlasso::test {

namespace fs = std::filesystem;

namespace {

// Removes the capabilities that let root read and write regardless of permission bits from the
// bounding set. They are then absent after exec (root's permitted set after exec is its bounding
// set), so the command sees permissions as an ordinary user does. Called in a forked child.
void drop_permission_override() {
  ::prctl(PR_CAPBSET_DROP, CAP_DAC_OVERRIDE, 0, 0, 0);
  ::prctl(PR_CAPBSET_DROP, CAP_DAC_READ_SEARCH, 0, 0, 0);
}

[[noreturn]] void exec_in_child(const std::vector<std::string>& command, const SpawnOptions& opt,
                                const std::string& out, const std::string& err) {
  const int fo = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int fe = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int fi = ::open("/dev/null", O_RDONLY);
  ::dup2(fo, 1);
  ::dup2(fe, 2);
  ::dup2(fi, 0);
  // A process group of its own, so that a signal sent to the test's group does not reach it.
  ::setpgid(0, 0);
  for (const auto& [k, v] : opt.env) {
    if (v.empty()) ::unsetenv(k.c_str());
    else ::setenv(k.c_str(), v.c_str(), 1);
  }
  if (opt.file_size_limit) {
    rlimit rl{};
    rl.rlim_cur = rl.rlim_max = static_cast<rlim_t>(*opt.file_size_limit);
    ::setrlimit(RLIMIT_FSIZE, &rl);
  }
  if (opt.obey_permissions && ::geteuid() == 0) drop_permission_override();
  std::vector<std::string> all = command;
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::execv(argv[0], argv.data());
  ::_exit(127);
}

bool g_private_namespace = false;

}  // namespace

Spawned spawn_cli(const std::vector<std::string>& args, const SpawnOptions& opt) {
  Spawned s;
  const std::string dir = scratch_dir("spawn");
  s.out_path = dir + "/stdout";
  s.err_path = dir + "/stderr";
  std::vector<std::string> command{QUADLASSO_CLI};
  command.insert(command.end(), args.begin(), args.end());
  s.pid = ::fork();
  if (s.pid == 0) exec_in_child(command, opt, s.out_path, s.err_path);
  return s;
}

RunResult wait_cli(const Spawned& s) {
  RunResult r;
  int status = 0;
  while (::waitpid(s.pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_text(s.out_path);
  r.err = read_text(s.err_path);
  return r;
}

RunResult run_cli_with(const std::vector<std::string>& args, const SpawnOptions& opt) {
  return wait_cli(spawn_cli(args, opt));
}

bool file_permissions_can_apply(std::string* why) {
  static int cached = -1;
  static std::string reason;
  if (cached < 0) {
    // Try it: a mode-000 file that a child with the override dropped must fail to open.
    const std::string dir = scratch_dir("perm-probe");
    const std::string file = dir + "/locked";
    write_text(file, "x");
    ::chmod(file.c_str(), 0);
    SpawnOptions opt;
    opt.obey_permissions = true;
    const pid_t pid = ::fork();
    if (pid == 0) {
      if (opt.obey_permissions && ::geteuid() == 0) drop_permission_override();
      const std::string cmd = "exec 3< '" + file + "'";
      ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    const bool refused = WIFEXITED(status) && WEXITSTATUS(status) != 0 && WEXITSTATUS(status) != 127;
    cached = refused ? 1 : 0;
    if (!refused)
      reason = ::geteuid() == 0 ? "running as root without CAP_SETPCAP: permission bits cannot be made to apply"
                                : "a mode-000 file was still readable";
  }
  if (why) *why = reason;
  return cached == 1;
}

bool can_mount_tmpfs(std::string* why) {
  if (::geteuid() != 0) {
    if (why) *why = "not running as root: cannot mount a small tmpfs";
    return false;
  }
  if (!g_private_namespace) {
    // A private mount namespace: mounts vanish with this process even if it dies.
    if (::unshare(CLONE_NEWNS) != 0 || ::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0) {
      if (why) *why = std::string("cannot create a private mount namespace: ") + std::strerror(errno);
      return false;
    }
    g_private_namespace = true;
  }
  return true;
}

bool mount_tmpfs(const std::string& dir, long bytes, std::string* why) {
  if (!can_mount_tmpfs(why)) return false;
  const std::string data = "size=" + std::to_string(bytes) + ",mode=0755";
  if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, data.c_str()) != 0) {
    if (why) *why = std::string("mount tmpfs failed: ") + std::strerror(errno);
    return false;
  }
  return true;
}

void unmount(const std::string& dir) { ::umount2(dir.c_str(), MNT_DETACH); }

std::vector<std::string> list_dir(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<std::string> temporaries_in(const std::string& dir) {
  std::vector<std::string> t;
  for (const std::string& n : list_dir(dir))
    if (!n.empty() && n[0] == '.' && n.find(".tmp-") != std::string::npos) t.push_back(n);
  return t;
}

void write_script(const std::string& path, const std::string& body) {
  write_text(path, "#!/bin/sh\n" + body);
  ::chmod(path.c_str(), 0755);
}

void sleep_ms(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

}  // namespace quadlasso::test
