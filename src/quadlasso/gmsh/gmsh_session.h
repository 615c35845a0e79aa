#pragma once
//! \file gmsh_session.h
//! The one entry point to the Gmsh API. Gmsh keeps global state, so at most one session lives at
//! a time; Gmsh throws `std::string`, which `gmsh_call` turns into GmshError.

#include <string>
#include <utility>
#include <vector>

#include "quadlasso/core/errors.h"

namespace quadlasso {

//! Initialises Gmsh silently (General.Terminal = 0, one thread, messages collected) and finalises
//! it on destruction. Throws GmshError when another session is alive.
//!
//! Or, attached (`GmshSession(GmshSession::attach)`), works in a Gmsh that the calling program
//! initialised and keeps using afterwards (a Python script's `gmsh.initialize()`: Debian's
//! python3-gmsh loads the same libgmsh.so.4.8 that quadlasso links, so both see one Gmsh state).
//! An attached session neither initialises nor finalises. While it lives, Gmsh's terminal
//! output is off and General.Verbosity at least 2 (errors must reach the logger, which
//! gmsh_logged reads). On destruction it puts Gmsh back as it found it: the models and views it
//! added are removed, the model that was current is current again, General.Terminal and
//! General.Verbosity have their values again, and the logger is stopped if it was not running.
//! Messages the logger held before are cleared (the 4.8 API cannot read them selectively).
//! Throws GmshError when Gmsh is not initialised or another session is alive.
class GmshSession {
 public:
  struct Attach {};
  static constexpr Attach attach{};

  GmshSession();
  explicit GmshSession(Attach);
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;
  ~GmshSession();

  //! Gmsh's last error message, or its last warning, or "".
  static std::string last_message();
  //! Whether Gmsh is initialised (by a session or by the calling program).
  static bool initialized();
  //! Clears the model and resets Gmsh (needed after a .geo with a syntax error). Not for an
  //! attached session (Error, internal).
  void reset();
  bool attached() const { return attached_; }
  //! Attached: the name of the model that was current when the session began.
  const std::string& caller_model() const { return caller_model_; }

 private:
  bool attached_ = false;
  // Attached: what to put back.
  std::string caller_model_;
  std::vector<std::string> caller_models_;
  std::vector<int> caller_views_;
  double caller_terminal_ = 0, caller_verbosity_ = 5;
  bool logger_was_running_ = false;
};

//! The file of the Gmsh shared library the API calls go to (e.g.
//! /usr/lib/x86_64-linux-gnu/libgmsh.so.4.8.4), as the dynamic loader mapped it; "" if unknown.
//! A program that also loads Gmsh another way (Python's gmsh module loads it with ctypes) shares
//! Gmsh's state with quadlasso exactly when both name the same file.
std::string gmsh_library_path();

//! Gmsh's `open` and `merge` of a missing file are silent: the model files this layer reads are
//! checked first. Throws InputError (input_missing) "cannot read PATH: ..." when `path` does not
//! exist, is a folder or cannot be opened for reading.
void require_readable_file(const std::string& path);

//! Runs f(), turning Gmsh's thrown strings into GmshError("<what>: <message>").
template <class F>
auto gmsh_call(const std::string& what, F&& f) -> decltype(f()) {
  try {
    return std::forward<F>(f)();
  } catch (const std::string& s) {
    throw GmshError(what + ": " + s);
  } catch (const char* s) {
    throw GmshError(what + ": " + s);
  }
}

}  // namespace quadlasso
