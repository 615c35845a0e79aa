//! `quadlasso check IN.msh`: exit 0 when the mesh is a valid all-quad mesh, 1 with the reasons.

#include <fmt/format.h>

#include "common.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/core/validity.h"

namespace quadlasso::cli {

namespace {
struct CheckArgs {
  std::string in;
};
}  // namespace

Command register_check(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<CheckArgs>();
  CLI::App* cmd = app.add_subcommand("check", "check that a mesh is a valid all-quad mesh (exit 0) or say why not (exit 1)");
  cmd->add_option("mesh", args->in, "the .msh to check")->required();
  cmd->footer("Example: quadlasso check disk.msh");
  return {cmd, [args, &global]() {
    MshDocument doc;
    try {
      doc = load_mesh(args->in);
    } catch (const TopologyError& e) {
      fmt::print("{}: not valid\n{}\n", args->in, e.what());
      return static_cast<int>(ExitCode::check_failed);
    }
    for (const std::string& w : doc.warnings) warn(global, w);
    const ValidityReport r = check_validity(doc.mesh, doc.build_problems);
    if (r.ok()) {
      fmt::print("{}: valid, {} quads, {} nodes, {} line elements\n", args->in, doc.mesh.n_quads(), doc.mesh.n_nodes(),
                 doc.mesh.n_lines());
      return 0;
    }
    fmt::print("{}: not valid, {} problem{}\n{}", args->in, r.total, r.total == 1 ? "" : "s", r.to_text());
    return static_cast<int>(ExitCode::check_failed);
  }};
}

}  // namespace quadlasso::cli
