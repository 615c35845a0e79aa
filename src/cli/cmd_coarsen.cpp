//! `quadlasso coarsen IN.msh -o OUT.msh (--region SPEC [--ratio R | --goal N] | --size-field SPEC [--trigger T])
//! [--geo MODEL.geo]`: the lasso method.

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "common.h"
#include "quadlasso/coarsen/coarsen.h"
#include "quadlasso/core/classify.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/gmsh/gmsh_geometry.h"
#include "quadlasso/gmsh/gmsh_session.h"
#include "quadlasso/gmsh/size_field.h"
#include "quadlasso/history/qlog.h"
#include "quadlasso/io/atomic_file.h"
#include "quadlasso/io/msh_writer.h"
#include "quadlasso/report/svg.h"
#include "quadlasso/run/coarsen_run.h"
#include "quadlasso/run/report_json.h"

namespace quadlasso::cli {

namespace {

// The quality floor of the summary: the one asked, and the lowest relative floor a pull kept
// where the region was already worse.
std::string floor_text(const CoarsenReport& rep) {
  if (rep.lowest_floor < rep.min_quality)
    return fmt::format("quality floor {} (relative: {} where the region was worse)", num(rep.min_quality), num(rep.lowest_floor));
  return fmt::format("quality floor {}", num(rep.min_quality));
}

struct CoarsenArgs {
  std::string in, out, region, method = "lasso", quality_ops = "auto", report, svg, format = "msh41", log;
  double ratio = -1, min_quality = 0.3;
  long long goal = -1, tolerance = -1;
  int max_passes = 0, max_valence = 5;
  long long threads = -1;  // --threads (not given: every core)
  std::string size_field, geo;  // --size-field SPEC, --geo MODEL.geo
  std::string chain;            // --chain PREV.qlog
  double trigger = -1;          // --trigger (default 1.5 with --size-field)
  bool quality_view = false;    // --quality-view
};

// The scaled Jacobian of every quad as an element-data view, in element-tag order: Gmsh lists it
// under Post-processing and colours the mesh with it, so the result can be inspected in the GUI.
MshView quality_view(const QuadMesh& m) {
  std::vector<std::pair<std::size_t, double>> values;
  values.reserve(m.n_quads());
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (!m.is_deleted(q)) values.emplace_back(m.tag(q), scaled_jacobian(m, q));
  }
  std::sort(values.begin(), values.end());
  MshView view;
  view.kind = MshView::Kind::element_data;
  view.string_tags = {"scaled Jacobian"};
  view.real_tags = {0.0};
  view.int_tags = {0, 1, static_cast<long long>(values.size())};
  for (const auto& [tag, sj] : values) {
    view.tags.push_back(tag);
    view.values.push_back(sj);
  }
  return view;
}

// The output file: the document, with the quality view appended when asked for. Views are not
// part of the mesh the log's fingerprints see. The input's views that coarsening has made stale
// are left out, each with a warning.
MshFile output_file(const MshDocument& doc, bool with_quality_view, const GlobalOptions& global) {
  std::vector<std::string> left_out;
  MshFile f = to_msh(doc, &left_out);
  for (const std::string& w : left_out) warn(global, fmt::format("{}: {}", doc.source, w));
  if (with_quality_view) f.views.push_back(quality_view(doc.mesh));
  return f;
}

// The mesh and its log: both are built and the log checked in memory, both written to temporaries,
// then the mesh is renamed into place and the log after it; if the log cannot be committed the
// mesh is removed again, so a failed run never leaves a mesh without its log.
void write_with_log(const CoarsenArgs& a, const MshDocument& doc, const CoarsenRun& run, int version,
                    const GlobalOptions& global) {
  const std::string text = format_msh(output_file(doc, a.quality_view, global), MshWriteOptions{version});
  const std::string log_text = format_log(run.log(text, version));
  AtomicFile mesh_file(a.out);
  AtomicFile log_file(a.log);
  mesh_file.write(text);
  log_file.write(log_text);
  mesh_file.commit();
  try {
    log_file.commit();
  } catch (...) {
    std::remove(a.out.c_str());
    throw;
  }
}

}  // namespace

Command register_coarsen(CLI::App& app, const GlobalOptions& global) {
  auto a = std::make_shared<CoarsenArgs>();
  CLI::App* cmd = app.add_subcommand("coarsen", "coarsen a region of an all-quad mesh by pulling lassos");
  cmd->add_option("mesh", a->in, "the .msh to coarsen")->required();
  cmd->add_option("-o,--output", a->out, "the coarsened .msh to write")->required();
  cmd->add_option("--region", a->region,
                  "quads that may change: box:x0,y0,x1,y1 | box:x0,y0,z0,x1,y1,z1 | disk:cx,cy,r | ball:cx,cy,cz,r | physical:NAME_OR_TAG | surface:TAG | "
                  "elements:FILE (join several with +); give --region or --size-field");
  cmd->add_option("--size-field", a->size_field,
                  "the wanted element size instead of a region: a Gmsh MathEval expression in x, y, z, a .geo file whose "
                  "Background Field it is, or a .pos/.msh view");
  cmd->add_option("--trigger", a->trigger,
                  "with --size-field: a quad is too fine where the wanted size is at least this times its own (default 1.5)");
  cmd->add_option("--geo", a->geo, "the .geo model the mesh was made from: boundary nodes slide on its exact curves, nodes of curved "
                  "surfaces go back onto its exact surfaces");
  cmd->add_option("--ratio", a->ratio, "share of the region's quads to remove (default 0.5)");
  cmd->add_option("--goal", a->goal, "number of quads to remove (instead of --ratio)");
  cmd->add_option("--tolerance", a->tolerance, "accepted distance from the goal, in quads (default 10% of the goal)");
  cmd->add_option("--min-quality", a->min_quality, "least scaled Jacobian a pull may leave, or its footprint's own worst where that is lower (default 0.3)");
  cmd->add_option("--method", a->method, "lasso (section 4, default) or adaptive-chord (section 3)");
  cmd->add_option("--max-passes", a->max_passes, "stop after this many passes (default: until the goal is met)");
  cmd->add_option("--max-valence", a->max_valence, "no stitched interior node may get more quads (default 5)");
  cmd->add_option("--threads", a->threads,
                  "threads for the projection, the selection and the pulls (default: every core); the output is the same "
                  "for any number");
  cmd->add_option("--quality-ops", a->quality_ops, "auto (default), none, or a list of edge-swap,face-open,template");
  cmd->add_option("--report", a->report, "write a JSON report of every pass");
  cmd->add_option("--svg", a->svg, "write a before/after picture with the region highlighted");
  cmd->add_option("--format", a->format, "msh41 (default) or msh22");
  cmd->add_option("--log", a->log, "write the coarsening log that `quadlasso restore` undoes the run with (.qlog)");
  cmd->add_option("--chain", a->chain,
                  "with --log: the log the input mesh already has (the rest log of a region restore, or the log of the "
                  "coarsening that made it); the new log continues it, so one restore leads back to its original");
  cmd->add_flag("--quality-view", a->quality_view,
                "append the scaled Jacobian of every quad to the output as a view ($ElementData) that Gmsh shows");
  cmd->footer(
      "Example: quadlasso coarsen disk.msh -o coarse.msh --region disk:0,0,0.3 --ratio 0.5 --report r.json\n"
      "         quadlasso coarsen far-field.msh -o coarse.msh --size-field \"0.19+0.19*Step(Sqrt((x-6)^2+(y-5)^2)-3)\" --geo far-field.geo");
  return {cmd, [a, &global]() {
    CoarsenRequest request;
    request.region = !a->region.empty();
    request.size_field = !a->size_field.empty();
    if (a->ratio != -1) request.ratio = a->ratio;
    if (a->goal != -1) request.goal = a->goal;
    if (a->tolerance != -1) request.tolerance = a->tolerance;
    if (a->trigger != -1) request.trigger = a->trigger;
    request.min_quality = a->min_quality;
    request.max_passes = a->max_passes;
    request.max_valence = a->max_valence;
    if (a->threads != -1) request.threads = a->threads;
    request.method = a->method;
    request.quality_ops = a->quality_ops;
    const CheckedRequest checked = check_coarsen_request(request);
    const bool by_size = checked.by_size;
    const double trigger = checked.trigger;
    CoarsenOptions opt = checked.options;
    if (!a->chain.empty() && a->log.empty())
      throw InputError("--chain goes with --log: the continued log is written there", ExitCode::usage);
    if (!a->log.empty()) {
      std::error_code ec;
      const auto log_path = std::filesystem::weakly_canonical(a->log, ec);
      if (log_path == std::filesystem::weakly_canonical(a->out, ec) || log_path == std::filesystem::weakly_canonical(a->in, ec))
        throw InputError(fmt::format("--log {} names the input or the output mesh; give the log its own file", a->log), ExitCode::usage);
    }
    const int version = parse_format(a->format);

    // The earlier log first: it is small, and a wrong one is refused before the mesh is read.
    std::optional<QLog> chain;
    if (!a->chain.empty()) chain = read_log(a->chain);
    MshDocument doc = load_mesh(a->in);
    for (const std::string& w : doc.warnings) warn(global, w);
    if (!a->log.empty() && version == 2 && !doc.header.from_msh22())
      throw InputError(fmt::format("--log with --format msh22 needs a msh 2.2 input: a 2.2 file does not record the surface a "
                                   "node lies on, so the log could not restore {} from it (coarsen a msh 2.2 mesh, or write msh41)",
                                   a->in),
                       ExitCode::usage);
    std::optional<CoarsenRun> owned;
    if (chain) owned.emplace(doc, *chain, a->in, a->chain);
    else owned.emplace(doc, !a->log.empty(), a->in);
    CoarsenRun& run = *owned;
    Region region;
    if (!by_size) region = parse_region(a->region, doc.mesh, region_context(doc));
    // One Gmsh session for the exact geometry and the size field: the field is evaluated in the
    // model's own session (and model, when it needs the model's curves).
    std::optional<GmshSession> gmsh;
    std::unique_ptr<GmshGeometry> geometry;
    std::unique_ptr<SizeField> field;
    if (!a->geo.empty() || by_size) gmsh.emplace();
    if (!a->geo.empty()) {
      geometry = std::make_unique<GmshGeometry>(*gmsh, a->geo);
      // The nodes reading put on embedded curves (repairing lines Gmsh left whole) go onto the
      // exact curve first, as `quadlasso mesh` puts them.
      if (place_on_curves(doc.mesh, doc.nodes_put_on_curves, *geometry))
        warn(global, fmt::format("{}: some nodes put on embedded curves could not be moved onto the exact curve", a->in));
      geometry->check_mesh(doc.mesh, a->in);
      use_geometry_normals(doc.mesh, *geometry);  // corners on curved faces signed against the CAD normal
      opt.geometry = geometry.get();
    }
    if (by_size) {
      field = std::make_unique<SizeField>(*gmsh, a->size_field, geometry.get());
      if (!a->svg.empty()) region.in = too_fine_quads(doc.mesh, *field, trigger);
    }
    QuadMesh original;
    if (!a->svg.empty()) original = doc.mesh;

    // Progress only for a person watching: never into a pipe or a log file, never on stdout.
    if (!global.quiet && isatty(2)) {
      const auto started = std::chrono::steady_clock::now();
      const std::size_t quads_before = doc.mesh.n_quads();
      const int max_passes = opt.max_passes;
      opt.progress = [started, quads_before, max_passes](int pass, std::size_t removed, std::size_t left) {
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        fmt::print(stderr, "\rpass {}{}: {} quads removed, {} in the mesh, {} left in the region, {:.1f} s   ", pass,
                   max_passes > 0 ? fmt::format(" of at most {}", max_passes) : std::string(), removed,
                   quads_before >= removed ? quads_before - removed : 0, left, seconds);
      };
      fmt::print(stderr, "coarsening {}: {} quads{}\n", a->in, quads_before,
                 by_size ? std::string() : fmt::format(", {} in the region", region.count()));
    }
    const CoarsenReport& rep = by_size ? run.run(SizeFieldOptions{field->function(), trigger}, opt) : run.run(region, opt);
    if (opt.progress) fmt::print(stderr, "\n");
    for (const std::string& w : rep.warnings) warn(global, w);

    // The report and the picture are written to their temporaries and synced before the mesh is
    // put in place, and renamed after it: a bad --report or --svg path, or a full disk, fails
    // the run with no mesh written.
    std::optional<AtomicFile> report_file, svg_file;
    if (!a->report.empty()) {
      nlohmann::json jr = coarsen_report_json(rep);
      jr["input"] = a->in;
      jr["output"] = a->out;
      if (by_size) jr["size_field"] = {{"spec", a->size_field}, {"kind", to_string(field->kind())}, {"trigger", trigger}};
      if (geometry) jr["geo"] = a->geo;
      report_file.emplace(a->report);
      report_file->write(jr.dump(2) + "\n");
      report_file->sync();
    }
    if (!a->svg.empty()) {
      SvgPanel p0{&original, "before", region.in};
      std::vector<std::uint8_t> after_region(doc.mesh.quad_capacity(), 0);
      for (std::size_t i = 0; i < after_region.size(); ++i) after_region[i] = i >= region.in.size() || region.in[i];
      SvgPanel p1{&doc.mesh, "after", after_region};
      SvgOptions so;
      so.color = SvgColor::region;
      svg_file.emplace(a->svg);
      svg_file->write(render_svg({p0, p1}, so));
      svg_file->sync();
    }
    if (!a->log.empty()) write_with_log(*a, doc, run, version, global);
    else write_msh(a->out, output_file(doc, a->quality_view, global), MshWriteOptions{version});
    if (report_file) report_file->commit();
    if (svg_file) svg_file->commit();
    const QualitySummary q = summarize_quality(doc.mesh);
    if (!global.quiet && by_size)
      fmt::print("{}: {} -> {} quads ({} removed of about {} the size field asks, {} too-fine part{}, too-fine region {} -> {}), {} "
                 "passes, scaled Jacobian min {} mean {}, {}, {} s ({} s evaluating the field)\n",
                 a->out, rep.quads_before, rep.quads_after, rep.removed, rep.goal, rep.parts.size(), rep.parts.size() == 1 ? "" : "s",
                 rep.region_before, rep.region_after, rep.passes.size(), num(q.min_scaled_jacobian), num(q.mean_scaled_jacobian),
                 floor_text(rep), num(rep.seconds, 2), num(rep.seconds_size_field, 3));
    else if (!global.quiet)
      fmt::print("{}: {} -> {} quads ({} removed of {} asked, region {} -> {}), {} passes, scaled Jacobian min {} mean {}, {}, {} s\n",
                 a->out, rep.quads_before, rep.quads_after, rep.removed, rep.goal, rep.region_before, rep.region_after,
                 rep.passes.size(), num(q.min_scaled_jacobian), num(q.mean_scaled_jacobian), floor_text(rep), num(rep.seconds, 2));
    return 0;
  }};
}

}  // namespace quadlasso::cli
