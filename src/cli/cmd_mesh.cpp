//! `quadlasso mesh MODEL.geo -o OUT.msh`: Gmsh meshes the model to all quads.

#include <fmt/format.h>

#include "common.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/gmsh/mesher.h"

namespace quadlasso::cli {

namespace {
struct MeshArgs {
  std::string geo, out, algorithm = "frontal-quad", format = "msh41";
  double size_factor = 1.0;
};
}  // namespace

Command register_mesh(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<MeshArgs>();
  CLI::App* cmd = app.add_subcommand("mesh", "mesh a .geo model to all quadrilaterals with Gmsh");
  cmd->add_option("model", args->geo, "the Gmsh .geo model")->required();
  cmd->add_option("-o,--output", args->out, "the .msh to write")->required();
  cmd->add_option("--algorithm", args->algorithm, "frontal-quad (Gmsh 8, paving-like; default), frontal (6) or pack (9)");
  cmd->add_option("--size-factor", args->size_factor, "multiplies every mesh size (Gmsh Mesh.MeshSizeFactor)");
  cmd->add_option("--format", args->format, "msh41 (default) or msh22");
  cmd->footer("Example: quadlasso mesh geo/disk.geo -o disk.msh --size-factor 0.5");
  return {cmd, [args, &global]() {
    MeshOptions opt;
    opt.algorithm = parse_mesh_algorithm(args->algorithm);
    opt.size_factor = args->size_factor;
    const int version = parse_format(args->format);
    MeshResult info;
    MshDocument doc = to_document(mesh_geo(args->geo, opt, &info), args->geo);
    for (const std::string& w : info.warnings) warn(global, w);
    const ValidityReport validity = check_validity(doc.mesh, doc.build_problems);
    if (!validity.ok()) warn(global, fmt::format("the mesh Gmsh made is not valid: {}", validity.first_line()));
    write_document(args->out, doc, version);
    const QualitySummary q = summarize_quality(doc.mesh);
    if (!global.quiet)
      fmt::print("{}: {} quads, {} nodes, scaled Jacobian min {} mean {}, {} s ({}, {})\n", args->out, q.quads, q.nodes,
                 num(q.min_scaled_jacobian), num(q.mean_scaled_jacobian), num(info.seconds, 2), to_string(opt.algorithm),
                 info.recombination);
    return 0;
  }};
}

}  // namespace quadlasso::cli
