#pragma once
// Running the `quadlasso` command and finding the geo/ models, for integration tests.

#include <string>
#include <vector>

namespace quadlasso::test {

struct RunResult {
  int exit_code = -1;  //!< the exit status, or 128+signal when killed by a signal
  std::string out, err;
};

//! Runs the quadlasso command with the given arguments (no shell).
RunResult run_cli(const std::vector<std::string>& args);

//! geo/NAME inside the source tree.
std::string model(const std::string& name);
//! Every geo/*.geo, sorted.
std::vector<std::string> all_models();

//! A fresh folder for one test, removed at exit of the process.
std::string scratch_dir(const std::string& test_name);

std::string read_text(const std::string& path);
void write_text(const std::string& path, const std::string& text);
bool exists(const std::string& path);

//! Meshes a model once per process (cached by name and size factor) and returns the .msh path.
std::string meshed(const std::string& model_name, double size_factor = 1.0);

}  // namespace quadlasso::test
