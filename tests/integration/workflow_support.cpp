#include "integration/workflow_support.h"

#include <fcntl.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace quadlasso::test {

namespace fs = std::filesystem;

RunResult run_program(const std::vector<std::string>& argv, const ProgramOptions& opt) {
  RunResult r;
  const std::string dir = scratch_dir("program");
  const std::string out = dir + "/stdout", err = dir + "/stderr";
  int master = -1, slave = -1;
  if (opt.stderr_on_terminal && ::openpty(&master, &slave, nullptr, nullptr, nullptr) != 0)
    throw std::runtime_error("cannot open a pseudo-terminal");
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("cannot fork");
  if (pid == 0) {
    const int in = ::open("/dev/null", O_RDONLY);
    const int fo = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fe = opt.stderr_on_terminal ? slave : ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || fo < 0 || fe < 0) ::_exit(126);
    ::dup2(in, 0);
    ::dup2(fo, 1);
    ::dup2(fe, 2);
    if (master >= 0) ::close(master);
    for (const auto& [k, v] : opt.env) ::setenv(k.c_str(), v.c_str(), 1);
    if (!opt.cwd.empty() && ::chdir(opt.cwd.c_str()) != 0) ::_exit(126);
    std::vector<std::string> args = argv;
    std::vector<char*> cargv;
    for (auto& a : args) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    ::execvp(cargv[0], cargv.data());
    ::_exit(127);
  }
  if (opt.stderr_on_terminal) {
    // Read the terminal while the child runs (it would block on a full buffer otherwise); the
    // read fails with EIO once the child, the last holder of the other end, has exited.
    ::close(slave);
    char buf[4096];
    for (;;) {
      const ssize_t n = ::read(master, buf, sizeof buf);
      if (n > 0) {
        r.err.append(buf, static_cast<std::size_t>(n));
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      break;
    }
    ::close(master);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_text(out);
  if (!opt.stderr_on_terminal) r.err = read_text(err);
  return r;
}

std::string workflow(const std::string& name) { return std::string(QUADLASSO_SOURCE_DIR) + "/workflows/" + name; }

std::map<std::string, std::string> workflow_env() { return {{"QUADLASSO", QUADLASSO_CLI}}; }

std::vector<std::string> files_in(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace quadlasso::test
