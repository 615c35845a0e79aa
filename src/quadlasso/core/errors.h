#pragma once
//! \file errors.h
//! The project's one error policy: every failure a user can cause is one of these exceptions,
//! each carrying the process exit code the command-line tool returns for it (documented in
//! README.md). Internal invariants use `assert`.

#include <stdexcept>
#include <string>

namespace quadlasso {

//! Exit codes of the `quadlasso` command (all below 128, so they never look like signals).
enum class ExitCode : int {
  ok = 0,
  check_failed = 1,    //!< `check` found problems (the mesh was read fine)
  usage = 2,           //!< bad or missing command-line options
  input_missing = 3,   //!< an input file is missing or unreadable
  input_format = 4,    //!< an input file is malformed, truncated or of an unsupported kind
  invalid_mesh = 5,    //!< the mesh is read but is not a valid all-quad mesh we can work on
  gmsh_failed = 6,     //!< Gmsh reported an error or crashed (meshing, .geo, size field)
  output_failed = 7,   //!< an output could not be written
  log_mismatch = 8,    //!< a .qlog is corrupt or does not belong to the mesh
  coarsen_failed = 9,  //!< coarsening could not produce a valid mesh
  bad_spec = 10,       //!< a region or size-field specification is malformed or empty
  interrupted = 11,    //!< stopped by SIGINT or SIGTERM
  internal = 70,       //!< a bug: an unexpected exception
};

class Error : public std::runtime_error {
 public:
  Error(ExitCode code, const std::string& what) : std::runtime_error(what), code_(code) {}
  ExitCode code() const { return code_; }

 private:
  ExitCode code_;
};

//! A file or option given by the user cannot be used.
class InputError : public Error {
 public:
  explicit InputError(const std::string& what, ExitCode code = ExitCode::input_format) : Error(code, what) {}
};

//! The mesh topology or geometry is not what an operation needs.
class TopologyError : public Error {
 public:
  explicit TopologyError(const std::string& what, ExitCode code = ExitCode::invalid_mesh) : Error(code, what) {}
};

//! Gmsh threw (it throws std::string) or crashed; the message is Gmsh's last error.
class GmshError : public Error {
 public:
  explicit GmshError(const std::string& what) : Error(ExitCode::gmsh_failed, what) {}
};

//! An output could not be written (the temporary file is removed).
class OutputError : public Error {
 public:
  explicit OutputError(const std::string& what) : Error(ExitCode::output_failed, what) {}
};

//! A coarsening log is corrupt, truncated, or belongs to another mesh.
class LogError : public Error {
 public:
  explicit LogError(const std::string& what) : Error(ExitCode::log_mismatch, what) {}
};

//! A region or size-field specification is malformed, selects nothing, or has bad values.
class SpecError : public Error {
 public:
  explicit SpecError(const std::string& what) : Error(ExitCode::bad_spec, what) {}
};

}  // namespace quadlasso
