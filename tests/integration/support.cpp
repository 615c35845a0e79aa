#include "integration/support.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace quadlasso::test {

namespace fs = std::filesystem;

namespace {

// The root is never destroyed: a static's destructor is registered when its initialiser returns,
// after the exit handler registered inside it, so it would run first and the handler read freed memory.
const std::string& scratch_root() {
  static const std::string& root = *new std::string([] {
    std::string pattern = (fs::temp_directory_path() / "quadlasso-tests-XXXXXX").string();
    std::vector<char> buf(pattern.begin(), pattern.end());
    buf.push_back('\0');
    if (!::mkdtemp(buf.data())) throw std::runtime_error("cannot create a scratch folder");
    std::string r = buf.data();
    std::atexit([] {
      std::error_code ec;
      if (!std::getenv("QUADLASSO_KEEP_TEST_FILES")) fs::remove_all(scratch_root(), ec);
    });
    return r;
  }());
  return root;
}

}  // namespace

RunResult run_cli(const std::vector<std::string>& args) {
  RunResult r;
  const std::string dir = scratch_dir("run");
  const std::string out = dir + "/stdout", err = dir + "/stderr";
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fo = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int fe = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fo, 1);
    ::dup2(fe, 2);
    std::vector<std::string> all{QUADLASSO_CLI};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(QUADLASSO_CLI, argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = read_text(out);
  r.err = read_text(err);
  return r;
}

std::string model(const std::string& name) { return std::string(QUADLASSO_SOURCE_DIR) + "/geo/" + name; }

std::vector<std::string> all_models() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(std::string(QUADLASSO_SOURCE_DIR) + "/geo"))
    if (e.path().extension() == ".geo") names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string scratch_dir(const std::string& test_name) {
  static int counter = 0;
  const std::string d = scratch_root() + "/" + test_name + "-" + std::to_string(++counter);
  fs::create_directories(d);
  return d;
}

std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

bool exists(const std::string& path) { return fs::exists(path); }

std::string meshed(const std::string& model_name, double size_factor) {
  static std::map<std::pair<std::string, double>, std::string> cache;
  auto key = std::make_pair(model_name, size_factor);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const std::string out = scratch_dir("mesh") + "/" + fs::path(model_name).stem().string() + ".msh";
  RunResult r = run_cli({"mesh", model(model_name), "-o", out, "--size-factor", std::to_string(size_factor), "-q"});
  if (r.exit_code != 0) throw std::runtime_error("meshing " + model_name + " failed: " + r.err);
  cache[key] = out;
  return out;
}

}  // namespace quadlasso::test
