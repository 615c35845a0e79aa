//! `quadlasso coarsen IN.msh -o OUT.msh --region SPEC [--ratio R | --goal N]`: the lasso method.

#include <unistd.h>

#include <cmath>

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "common.h"
#include "quadlasso/coarsen/coarsen.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/io/atomic_file.h"
#include "quadlasso/report/svg.h"

namespace quadlasso::cli {

namespace {

struct CoarsenArgs {
  std::string in, out, region, method = "lasso", quality_ops = "auto", report, svg, format = "msh41";
  double ratio = -1, min_quality = 0.3;
  long long goal = -1, tolerance = -1;
  int max_passes = 0, max_valence = 5;
};

RegionContext region_context(const MshDocument& doc) {
  RegionContext ctx;
  for (const MshPhysicalName& p : doc.header.physical_names)
    if (p.dim == 2) ctx.physical_by_name[p.name] = p.tag;
  for (const MshEntity& e : doc.header.entities)
    if (e.dim == 2)
      for (int p : e.physicals) ctx.physical_surfaces[std::abs(p)].push_back(e.tag);
  return ctx;
}

nlohmann::json to_json(const CoarsenReport& r, const std::string& in, const std::string& out) {
  nlohmann::json j;
  j["input"] = in;
  j["output"] = out;
  j["quads_before"] = r.quads_before;
  j["quads_after"] = r.quads_after;
  j["region_before"] = r.region_before;
  j["region_after"] = r.region_after;
  j["goal"] = r.goal;
  j["tolerance"] = r.tolerance;
  j["removed"] = r.removed;
  j["reached"] = r.reached;
  j["stop_reason"] = r.stop_reason;
  j["seconds"] = r.seconds;
  j["warnings"] = r.warnings;
  nlohmann::json passes = nlohmann::json::array();
  for (const PassReport& p : r.passes) {
    nlohmann::json pj;
    pj["pass"] = p.pass;
    pj["candidates"] = p.candidates;
    pj["feasible"] = p.feasible;
    pj["chosen"] = p.chosen;
    pj["pulled"] = p.pulled;
    pj["refused"] = p.refused;
    pj["removed"] = p.removed;
    pj["operations"] = {{"edge_swap", p.edge_swaps}, {"face_open", p.face_opens}, {"template", p.templates}};
    pj["branch_and_bound"] = {{"nodes", p.bb_nodes}, {"optimal", p.bb_optimal}, {"components", p.bb_components}};
    pj["projected_min_quality"] = p.projected_min_quality;
    pj["quality_before"] = {{"min", p.min_quality_before}, {"mean", p.mean_quality_before}};
    pj["quality_after"] = {{"min", p.min_quality_after}, {"mean", p.mean_quality_after}};
    pj["seconds"] = {{"candidates", p.seconds_candidates}, {"projection", p.seconds_projection},
                     {"selection", p.seconds_selection}, {"pull", p.seconds_pull}, {"smooth", p.seconds_smooth}};
    passes.push_back(pj);
  }
  j["passes"] = passes;
  return j;
}

}  // namespace

Command register_coarsen(CLI::App& app, const GlobalOptions& global) {
  auto a = std::make_shared<CoarsenArgs>();
  CLI::App* cmd = app.add_subcommand("coarsen", "coarsen a region of an all-quad mesh by pulling lassos");
  cmd->add_option("mesh", a->in, "the .msh to coarsen")->required();
  cmd->add_option("-o,--output", a->out, "the coarsened .msh to write")->required();
  cmd->add_option("--region", a->region,
                  "quads that may change: box:x0,y0,x1,y1 | disk:cx,cy,r | physical:NAME_OR_TAG | surface:TAG | "
                  "elements:FILE (join several with +)")
      ->required();
  cmd->add_option("--ratio", a->ratio, "share of the region's quads to remove (default 0.5)");
  cmd->add_option("--goal", a->goal, "number of quads to remove (instead of --ratio)");
  cmd->add_option("--tolerance", a->tolerance, "accepted distance from the goal, in quads (default 10% of the goal)");
  cmd->add_option("--min-quality", a->min_quality, "least projected scaled Jacobian a pulled lasso may leave (default 0.3)");
  cmd->add_option("--method", a->method, "lasso (section 4, default) or adaptive-chord (section 3)");
  cmd->add_option("--max-passes", a->max_passes, "stop after this many passes (default: until the goal is met)");
  cmd->add_option("--max-valence", a->max_valence, "no stitched interior node may get more quads (default 5)");
  cmd->add_option("--quality-ops", a->quality_ops, "auto (default), none, or a list of edge-swap,face-open,template");
  cmd->add_option("--report", a->report, "write a JSON report of every pass");
  cmd->add_option("--svg", a->svg, "write a before/after picture with the region highlighted");
  cmd->add_option("--format", a->format, "msh41 (default) or msh22");
  cmd->footer("Example: quadlasso coarsen disk.msh -o coarse.msh --region disk:0,0,0.3 --ratio 0.5 --report r.json");
  return {cmd, [a, &global]() {
    if (a->ratio != -1 && a->goal != -1) throw InputError("give --ratio or --goal, not both", ExitCode::usage);
    if (a->ratio != -1 && !(a->ratio > 0 && a->ratio < 1))
      throw InputError(fmt::format("--ratio must be between 0 and 1 (exclusive), not {}", a->ratio), ExitCode::usage);
    if (a->goal != -1 && a->goal <= 0) throw InputError(fmt::format("--goal must be a positive number of quads, not {}", a->goal), ExitCode::usage);
    if (a->tolerance < -1) throw InputError("--tolerance must not be negative", ExitCode::usage);
    if (!(a->min_quality >= 0 && a->min_quality < 1))
      throw InputError(fmt::format("--min-quality must be in [0, 1), not {}", a->min_quality), ExitCode::usage);
    if (a->max_passes < 0) throw InputError("--max-passes must not be negative", ExitCode::usage);
    if (a->max_valence < 4) throw InputError("--max-valence must be at least 4", ExitCode::usage);
    CoarsenOptions opt;
    if (a->method == "lasso") opt.method = CoarsenMethod::lasso;
    else if (a->method == "adaptive-chord") opt.method = CoarsenMethod::adaptive_chord;
    else throw InputError(fmt::format("unknown --method '{}' (use lasso or adaptive-chord)", a->method), ExitCode::usage);
    opt.quality_ops = parse_quality_ops(a->quality_ops);
    const int version = parse_format(a->format);
    if (a->ratio != -1) opt.ratio = a->ratio;
    if (a->goal != -1) opt.goal = static_cast<std::size_t>(a->goal);
    if (a->tolerance != -1) opt.tolerance = static_cast<std::size_t>(a->tolerance);
    opt.min_quality = a->min_quality;
    opt.max_passes = a->max_passes;
    opt.max_valence = a->max_valence;

    MshDocument doc = load_mesh(a->in);
    for (const std::string& w : doc.warnings) warn(global, w);
    const ValidityReport before = check_validity(doc.mesh, doc.build_problems);
    if (!before.ok()) throw TopologyError(fmt::format("{} is not a valid mesh: {}", a->in, before.first_line()));
    const Region region = parse_region(a->region, doc.mesh, region_context(doc));
    QuadMesh original;
    if (!a->svg.empty()) original = doc.mesh;

    Journal journal(doc.mesh);
    if (!global.quiet && isatty(2))
      opt.progress = [](int pass, std::size_t removed, std::size_t left) {
        fmt::print(stderr, "\rpass {}: {} quads removed, {} left in the region   ", pass, removed, left);
      };
    const CoarsenReport rep = coarsen(journal, region, opt);
    if (opt.progress) fmt::print(stderr, "\n");
    for (const std::string& w : rep.warnings) warn(global, w);

    // The result must be valid, always: otherwise nothing is written.
    const ValidityReport after = check_validity(doc.mesh);
    if (!after.ok()) throw Error(ExitCode::coarsen_failed, fmt::format("coarsening produced an invalid mesh: {}", after.first_line()));

    write_document(a->out, doc, version);
    if (!a->report.empty()) write_file_atomically(a->report, to_json(rep, a->in, a->out).dump(2) + "\n");
    if (!a->svg.empty()) {
      SvgPanel p0{&original, "before", region.in};
      std::vector<std::uint8_t> after_region(doc.mesh.quad_capacity(), 0);
      for (std::size_t i = 0; i < after_region.size(); ++i) after_region[i] = i >= region.in.size() || region.in[i];
      SvgPanel p1{&doc.mesh, "after", after_region};
      SvgOptions so;
      so.color = SvgColor::region;
      write_file_atomically(a->svg, render_svg({p0, p1}, so));
    }
    const QualitySummary q = summarize_quality(doc.mesh);
    if (!global.quiet)
      fmt::print("{}: {} -> {} quads ({} removed of {} asked, region {} -> {}), {} passes, scaled Jacobian min {} mean {}, {} s\n",
                 a->out, rep.quads_before, rep.quads_after, rep.removed, rep.goal, rep.region_before, rep.region_after,
                 rep.passes.size(), num(q.min_scaled_jacobian), num(q.mean_scaled_jacobian), num(rep.seconds, 2));
    return 0;
  }};
}

}  // namespace quadlasso::cli
