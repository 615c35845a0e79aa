#pragma once
// Running the workflow scripts and other programs for the integration tests: any program, with
// extra environment variables, optionally with its stderr on a pseudo-terminal (where the
// command shows progress).

#include <map>
#include <string>
#include <vector>

#include "integration/support.h"

namespace quadlasso::test {

struct ProgramOptions {
  std::map<std::string, std::string> env;  //!< set in the child, on top of the test's environment
  std::string cwd;                         //!< empty: the test's own
  bool stderr_on_terminal = false;         //!< stderr is a pseudo-terminal; its output goes to `err`
};

//! Runs `argv` (argv[0] looked up on PATH) with standard input from /dev/null.
RunResult run_program(const std::vector<std::string>& argv, const ProgramOptions& opt = {});

//! workflows/NAME inside the source tree.
std::string workflow(const std::string& name);

//! The environment that makes the workflows use the quadlasso command under test instead of
//! building the release preset.
std::map<std::string, std::string> workflow_env();

//! The files in a folder (names only, sorted), hidden ones included.
std::vector<std::string> files_in(const std::string& dir);

}  // namespace quadlasso::test
