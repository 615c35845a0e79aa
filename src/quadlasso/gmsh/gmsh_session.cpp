#include "quadlasso/gmsh/gmsh_session.h"

#include <dlfcn.h>
#include <gmsh.h>

#include <algorithm>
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
    gmsh::initialize(0, nullptr, false);  // no ~/.gmshrc: results depend on the input alone
    configure();
    gmsh::logger::start();
  });
}

GmshSession::GmshSession(Attach) : attached_(true) {
  bool expected = false;
  if (!g_alive.compare_exchange_strong(expected, true)) throw GmshError("internal: a Gmsh session is already open");
  if (!initialized()) {
    g_alive = false;
    throw GmshError("Gmsh is not initialized: call gmsh.initialize() (gmsh::initialize() in C++) first");
  }
  try {
    gmsh_call("cannot use Gmsh", [this] {
      // Gmsh 4.8 ignores calls before initialize() silently; an initialised Gmsh always has a
      // model (an unnamed one at least).
      gmsh::model::list(caller_models_);
      if (caller_models_.empty()) return;
      gmsh::option::getNumber("General.Terminal", caller_terminal_);
      gmsh::option::setNumber("General.Terminal", 0);
      // Errors and warnings must reach the logger (gmsh_logged reads them there).
      gmsh::option::getNumber("General.Verbosity", caller_verbosity_);
      if (caller_verbosity_ < 2) gmsh::option::setNumber("General.Verbosity", 2);
      gmsh::model::getCurrent(caller_model_);
      gmsh::view::getTags(caller_views_);
      // Starting a running logger logs a warning into it: that tells whether it was running.
      gmsh::logger::start();
      std::vector<std::string> log;
      gmsh::logger::get(log);
      logger_was_running_ = !log.empty() && log.back().find("Logger already started") != std::string::npos;
    });
  } catch (...) {
    g_alive = false;
    throw;
  }
  if (caller_models_.empty()) {
    g_alive = false;
    throw GmshError("Gmsh is not initialized: call gmsh.initialize() (gmsh::initialize() in C++) first");
  }
}

GmshSession::~GmshSession() {
  if (attached_) {
    try {
      std::vector<int> views;
      gmsh::view::getTags(views);
      for (int v : views)
        if (std::find(caller_views_.begin(), caller_views_.end(), v) == caller_views_.end()) gmsh::view::remove(v);
      std::vector<std::string> models;
      gmsh::model::list(models);
      for (const std::string& m : models)
        if (std::find(caller_models_.begin(), caller_models_.end(), m) == caller_models_.end()) {
          gmsh::model::setCurrent(m);
          gmsh::model::remove();
        }
      // Models are found by name: switch back only if the current one is not the caller's (it
      // may share its name with another model).
      std::string current;
      gmsh::model::getCurrent(current);
      if (current != caller_model_) gmsh::model::setCurrent(caller_model_);
      if (!logger_was_running_) gmsh::logger::stop();
      gmsh::option::setNumber("General.Verbosity", caller_verbosity_);
      gmsh::option::setNumber("General.Terminal", caller_terminal_);
    } catch (...) {
    }
    g_alive = false;
    return;
  }
  try {
    gmsh::logger::stop();
    gmsh::finalize();
  } catch (...) {
  }
  g_alive = false;
}

void GmshSession::reset() {
  if (attached_) throw Error(ExitCode::internal, "an attached Gmsh session cannot reset Gmsh");
  gmsh_call("cannot reset Gmsh", [] {
    gmsh::logger::stop();
    gmsh::finalize();
    gmsh::initialize(0, nullptr, false);  // no ~/.gmshrc: results depend on the input alone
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

bool GmshSession::initialized() {
  try {
    std::vector<std::string> models;
    gmsh::model::list(models);
    return !models.empty();
  } catch (...) {
    return false;
  }
}

std::string gmsh_library_path() {
  Dl_info info{};
  // Any function of the API: its address lies in the library that serves the calls.
  void (*f)(const std::string&) = &gmsh::model::setCurrent;
  if (dladdr(reinterpret_cast<void*>(f), &info) == 0 || !info.dli_fname) return {};
  std::error_code ec;
  const auto real = std::filesystem::canonical(info.dli_fname, ec);
  return ec ? std::string(info.dli_fname) : real.string();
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
