//! `quadlasso restore IN.msh --log IN.qlog -o OUT.msh [--passes N]`: undoes a coarsening run, or
//! its last N passes, exactly (history/qlog.h).

#include <filesystem>

#include <fmt/format.h>

#include "common.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/history/qlog.h"
#include "quadlasso/io/atomic_file.h"

namespace quadlasso::cli {

namespace {

struct RestoreArgs {
  std::string in, log, out, format;
  int passes = -1;
};

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  namespace fs = std::filesystem;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

}  // namespace

Command register_restore(CLI::App& app, const GlobalOptions& global) {
  auto a = std::make_shared<RestoreArgs>();
  CLI::App* cmd = app.add_subcommand("restore", "undo a coarsening run (or its last passes) exactly, from its .qlog");
  cmd->add_option("mesh", a->in, "the coarsened .msh (as `coarsen --log` wrote it)")->required();
  cmd->add_option("--log", a->log, "the .qlog `coarsen --log` wrote with it")->required();
  cmd->add_option("-o,--output", a->out, "the restored .msh to write")->required();
  cmd->add_option("--passes", a->passes,
                  "undo only the last N passes: the result is what a run with N fewer passes wrote (default: all, "
                  "giving back the original mesh)");
  cmd->add_option("--format", a->format,
                  "msh41 or msh22 (default: the original's format for a full restore, the coarsened file's otherwise)");
  cmd->footer("Example: quadlasso coarsen m.msh -o c.msh --region disk:0,0,0.3 --log c.qlog && "
              "quadlasso restore c.msh --log c.qlog -o m2.msh   (m2.msh is m.msh, byte for byte)");
  return {cmd, [a, &global]() {
    if (a->passes != -1 && a->passes < 1) throw InputError(fmt::format("--passes must be at least 1, not {}", a->passes), ExitCode::usage);
    const int version = a->format.empty() ? 0 : parse_format(a->format);
    if (same_file(a->out, a->in) || same_file(a->out, a->log))
      throw InputError(fmt::format("the output {} would overwrite an input; write it elsewhere", a->out), ExitCode::usage);
    // The log first: it is small, and a wrong one is refused before the mesh is read.
    const QLog log = read_log(a->log);
    MshDocument doc = load_mesh(a->in);
    for (const std::string& w : doc.warnings) warn(global, w);
    std::optional<int> passes;
    if (a->passes != -1) passes = a->passes;
    const RestoreResult r = restore_text(doc, log, passes, version, a->in, a->log);
    for (const std::string& w : r.warnings) warn(global, fmt::format("{}: {}", a->in, w));
    write_file_atomically(a->out, r.text);
    if (!global.quiet)
      fmt::print("{}: undid {} of {} pass{} ({} -> {} quads): {}\n", a->out, r.from_state - r.to_state, r.from_state,
                 r.from_state == 1 ? "" : "es", doc.mesh.n_quads(), r.quads,
                 r.to_state == 0 ? std::string("the original mesh") : fmt::format("the mesh after pass {}", r.to_state));
    return 0;
  }};
}

}  // namespace quadlasso::cli
