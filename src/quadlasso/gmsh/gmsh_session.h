#pragma once
//! \file gmsh_session.h
//! The one entry point to the Gmsh API. Gmsh keeps global state, so at most one session lives at
//! a time; Gmsh throws `std::string`, which `gmsh_call` turns into GmshError.

#include <string>
#include <utility>

#include "quadlasso/core/errors.h"

namespace quadlasso {

//! Initialises Gmsh silently (General.Terminal = 0, one thread, messages collected) and finalises
//! it on destruction. Throws GmshError when another session is alive.
class GmshSession {
 public:
  GmshSession();
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;
  ~GmshSession();

  //! Gmsh's last error message, or its last warning, or "".
  static std::string last_message();
  //! Clears the model and resets Gmsh (needed after a .geo with a syntax error).
  void reset();
};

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
