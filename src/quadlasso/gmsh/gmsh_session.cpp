#include "quadlasso/gmsh/gmsh_session.h"

#include <gmsh.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include <fmt/format.h>

namespace quadlasso {

namespace {
std::atomic<bool> g_alive{false};

void configure() {
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::option::setNumber("General.NumThreads", 1);  // deterministic results
  gmsh::option::setNumber("General.Verbosity", 2);
}
}  // namespace

GmshSession::GmshSession() {
  bool expected = false;
  if (!g_alive.compare_exchange_strong(expected, true)) throw GmshError("internal: a Gmsh session is already open");
  gmsh_call("cannot start Gmsh", [] {
    gmsh::initialize();
    configure();
    gmsh::logger::start();
  });
}

GmshSession::~GmshSession() {
  try {
    gmsh::logger::stop();
    gmsh::finalize();
  } catch (...) {
  }
  g_alive = false;
}

void GmshSession::reset() {
  gmsh_call("cannot reset Gmsh", [] {
    gmsh::logger::stop();
    gmsh::finalize();
    gmsh::initialize();
    configure();
    gmsh::logger::start();
  });
}

std::string GmshSession::last_message() {
  try {
    std::string err;
    gmsh::logger::getLastError(err);
    if (!err.empty()) return err;
    std::vector<std::string> log;
    gmsh::logger::get(log);
    for (auto it = log.rbegin(); it != log.rend(); ++it)
      if (it->rfind("Warning", 0) == 0 || it->rfind("Error", 0) == 0) return *it;
  } catch (...) {
  }
  return {};
}

void require_readable_file(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(fmt::format("cannot read {}: no such file", path), ExitCode::input_missing);
  if (fs::is_directory(path, ec)) throw InputError(fmt::format("cannot read {}: it is a folder", path), ExitCode::input_missing);
  std::ifstream probe(path);
  if (!probe) throw InputError(fmt::format("cannot read {}: {}", path, std::strerror(errno)), ExitCode::input_missing);
}

}  // namespace quadlasso
