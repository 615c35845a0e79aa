//! `quadlasso restore IN.msh --log IN.qlog -o OUT.msh [--passes N | (--region SPEC | --size-field SPEC)
//! --log-out REST.qlog]`: undoes a coarsening run, or its last N passes, or the part of it in a
//! region, exactly (history/qlog.h, history/region_restore.h).

#include <cmath>
#include <map>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "common.h"
#include "quadlasso/coarsen/coarsen.h"
#include "quadlasso/coarsen/region.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/gmsh/gmsh_geometry.h"
#include "quadlasso/gmsh/gmsh_session.h"
#include "quadlasso/gmsh/size_field.h"
#include "quadlasso/history/qlog.h"
#include "quadlasso/history/region_restore.h"
#include "quadlasso/io/atomic_file.h"
#include "quadlasso/run/coarsen_run.h"

namespace quadlasso::cli {

namespace {

struct RestoreArgs {
  std::string in, log, out, format, region, size_field, geo, log_out;
  int passes = -1;
  double trigger = -1;
};

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  namespace fs = std::filesystem;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

// The mesh and the rest log: both written to temporaries, the mesh renamed into place and the
// log after it; if the log cannot be committed the mesh is removed again.
void write_both(const std::string& mesh_path, const std::string& mesh_text, const std::string& log_path,
                const std::string& log_text) {
  AtomicFile mesh_file(mesh_path);
  AtomicFile log_file(log_path);
  mesh_file.write(mesh_text);
  log_file.write(log_text);
  mesh_file.commit();
  try {
    log_file.commit();
  } catch (...) {
    std::remove(mesh_path.c_str());
    throw;
  }
}

}  // namespace

Command register_restore(CLI::App& app, const GlobalOptions& global) {
  auto a = std::make_shared<RestoreArgs>();
  CLI::App* cmd = app.add_subcommand("restore", "undo a coarsening run (or its last passes, or the part in a region) exactly, from its .qlog");
  cmd->add_option("mesh", a->in, "the coarsened .msh (as `coarsen --log` wrote it)")->required();
  cmd->add_option("--log", a->log, "the .qlog `coarsen --log` wrote with it")->required();
  cmd->add_option("-o,--output", a->out, "the restored .msh to write")->required();
  cmd->add_option("--passes", a->passes,
                  "undo only the last N passes: the result is what a run with N fewer passes wrote (default: all, "
                  "giving back the original mesh)");
  cmd->add_option("--region", a->region,
                  "undo only the edits whose footprint meets this region, and every later edit that depends on them: "
                  "box:x0,y0,x1,y1 | box:x0,y0,z0,x1,y1,z1 | disk:cx,cy,r | ball:cx,cy,cz,r | physical:NAME_OR_TAG | surface:TAG | elements:FILE (join with +); "
                  "needs --log-out");
  cmd->add_option("--size-field", a->size_field,
                  "instead of --region: undo the edits where the field now wants the fine size (an original quad they "
                  "removed would not be too fine now); a Gmsh expression, a .geo with a Background Field, or a .pos/.msh "
                  "view");
  cmd->add_option("--trigger", a->trigger,
                  "with --size-field: a quad is too fine where the wanted size is at least this times its own (default 1.5)");
  cmd->add_option("--geo", a->geo, "with --size-field: the .geo model the field's spec refers to");
  cmd->add_option("--log-out", a->log_out,
                  "with --region or --size-field: the log of what is left, which restores the output the rest of the way");
  cmd->add_option("--format", a->format,
                  "msh41 or msh22 (default: the original's format for a full restore, the coarsened file's otherwise)");
  cmd->footer("Example: quadlasso coarsen m.msh -o c.msh --region disk:0,0,0.3 --log c.qlog && "
              "quadlasso restore c.msh --log c.qlog -o m2.msh   (m2.msh is m.msh, byte for byte)\n"
              "         quadlasso restore c.msh --log c.qlog --region disk:0.2,0,0.1 -o p.msh --log-out p.qlog && "
              "quadlasso restore p.msh --log p.qlog -o m3.msh   (m3.msh is m.msh)");
  return {cmd, [a, &global]() {
    if (a->passes != -1 && a->passes < 1) throw InputError(fmt::format("--passes must be at least 1, not {}", a->passes), ExitCode::usage);
    const bool by_region = !a->region.empty(), by_size = !a->size_field.empty();
    if (by_region && by_size) throw InputError("give --region or --size-field, not both", ExitCode::usage);
    const bool partial = by_region || by_size;
    if (partial && a->passes != -1) throw InputError("--passes undoes whole passes: give it or a region, not both", ExitCode::usage);
    if (partial && a->log_out.empty())
      throw InputError("a region restore needs --log-out REST.qlog: the log of what is left to restore", ExitCode::usage);
    if (!partial && !a->log_out.empty()) throw InputError("--log-out goes with --region or --size-field", ExitCode::usage);
    if (!by_size && (a->trigger != -1 || !a->geo.empty())) throw InputError("--trigger and --geo go with --size-field", ExitCode::usage);
    const double trigger = a->trigger == -1 ? 1.5 : a->trigger;
    if (!(trigger >= 1) || !std::isfinite(trigger))
      throw InputError(fmt::format("--trigger must be a number of at least 1, not {}", trigger), ExitCode::usage);
    const int version = a->format.empty() ? 0 : parse_format(a->format);
    if (same_file(a->out, a->in) || same_file(a->out, a->log))
      throw InputError(fmt::format("the output {} would overwrite an input; write it elsewhere", a->out), ExitCode::usage);
    if (partial && (same_file(a->log_out, a->in) || same_file(a->log_out, a->out)))
      throw InputError(fmt::format("--log-out {} names the input or the output mesh; give the log its own file", a->log_out),
                       ExitCode::usage);
    // The log first: it is small, and a wrong one is refused before the mesh is read.
    const QLog log = read_log(a->log);
    MshDocument doc = load_mesh(a->in);
    for (const std::string& w : doc.warnings) warn(global, w);

    if (!partial) {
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
    }

    RegionRestoreOptions ro;
    ro.version = version;
    ro.mesh_name = a->in;
    ro.log_name = a->log;
    std::optional<GmshSession> gmsh;
    std::unique_ptr<GmshGeometry> geometry;
    std::unique_ptr<SizeField> field;
    QuadSelector select;
    if (by_region) {
      const RegionContext ctx = region_context(doc);
      select = [a, ctx](const Footprints& f) { return parse_region(a->region, f.mesh, ctx).in; };
    } else {
      gmsh.emplace();
      if (!a->geo.empty()) geometry = std::make_unique<GmshGeometry>(*gmsh, a->geo);
      field = std::make_unique<SizeField>(*gmsh, a->size_field, geometry.get());
      // Where the field now wants the fine size, as `coarsen --size-field` would see the original
      // quads: a group that removed an original quad which is not too fine now, or that removed
      // nothing (a smoothing move) and whose original quads (the quads it moved corners of, as the
      // original mesh had them) are none of them too fine now. The quads a coarsening changed
      // that were not too fine then (the smoothing halo round a coarsened part) choose nothing.
      select = [&field, trigger](const Footprints& f) {
        const std::vector<std::uint8_t> fine = too_fine_quads(f.mesh, SizeFieldOptions{field->function(), trigger});
        struct Votes {
          bool removed = false, removed_wants_fine = false, originals = false, originals_want_fine = true;
        };
        std::map<std::uint32_t, Votes> of;
        for (std::size_t k = 0; k < f.group.size(); ++k) {
          Votes& v = of[f.group[k]];
          const bool wants_fine = !fine[f.first + k];
          if (f.removed[k]) {
            v.removed = true;
            v.removed_wants_fine = v.removed_wants_fine || (f.original[k] && wants_fine);
          }
          if (f.original[k]) {
            v.originals = true;
            v.originals_want_fine = v.originals_want_fine && wants_fine;
          }
        }
        std::vector<std::uint8_t> in(f.mesh.quad_capacity(), 0);
        for (std::size_t k = 0; k < f.group.size(); ++k) {
          const Votes& v = of.at(f.group[k]);
          in[f.first + k] = v.removed ? v.removed_wants_fine : v.originals && v.originals_want_fine;
        }
        return in;
      };
    }
    const RegionRestoreResult r = restore_region(doc, log, select, ro);
    write_both(a->out, r.text, a->log_out, format_log(r.rest));
    if (!global.quiet)
      fmt::print("{}: undid {} of {} groups ({} meeting the region, {} depending on them), {} -> {} quads; {} restores the "
                 "rest ({} groups in {} pass{})\n",
                 a->out, r.undone, r.groups, r.in_region, r.undone - r.in_region, r.quads_before, r.quads_after, a->log_out,
                 group_count(r.rest), r.rest.passes.size(), r.rest.passes.size() == 1 ? "" : "es");
    return 0;
  }};
}

}  // namespace quadlasso::cli
