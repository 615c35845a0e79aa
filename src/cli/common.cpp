#include "common.h"

#include <fmt/format.h>

#include "quadlasso/core/errors.h"

namespace quadlasso::cli {

MshDocument load_mesh(const std::string& path) {
  MshDocument doc = read_document(path);
  return doc;
}

int parse_format(const std::string& name) {
  if (name == "msh41" || name == "msh4" || name == "4.1") return 4;
  if (name == "msh22" || name == "msh2" || name == "2.2") return 2;
  throw InputError(fmt::format("unknown --format '{}' (use msh41 or msh22)", name), ExitCode::usage);
}

void warn(const GlobalOptions& global, const std::string& message) {
  if (!global.quiet) fmt::print(stderr, "quadlasso: warning: {}\n", message);
}

std::string num(double v, int digits) { return fmt::format("{:.{}f}", v, digits); }

}  // namespace quadlasso::cli
