//! `quadlasso mesh MODEL.geo -o OUT.msh`: Gmsh meshes the model to all quads.

#include <fmt/format.h>

#include "common.h"
#include "quadlasso/core/errors.h"
#include "quadlasso/core/quality.h"
#include "quadlasso/core/validity.h"
#include "quadlasso/core/classify.h"
#include "quadlasso/gmsh/gmsh_geometry.h"
#include "quadlasso/gmsh/gmsh_session.h"
#include "quadlasso/gmsh/mesher.h"
#include "quadlasso/history/journal.h"
#include "quadlasso/smooth/smooth.h"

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
    for (const std::string& w : doc.warnings) warn(global, w);
    if (!doc.nodes_put_on_curves.empty()) {
      // Reading split the lines Gmsh left whole on embedded curves; the nodes between their ends
      // were surface nodes, which Gmsh's smoothing moved: put them back on the exact curve.
      GmshSession session;
      const GmshGeometry geometry(session, args->geo);
      const std::size_t stayed = place_on_curves(doc.mesh, doc.nodes_put_on_curves, geometry);
      // The quads around them were shaped for where Gmsh had put them: smooth the nodes of those
      // quads (a move is kept only where the worst quad around the node does not get worse; the
      // curve nodes slide on the exact curve).
      std::vector<Node> around;
      std::vector<Quad> fan;
      for (Node v : doc.nodes_put_on_curves) {
        doc.mesh.quads_around(v, fan);
        for (Quad q : fan)
          for (Node w : doc.mesh.corners(q))
            if (doc.mesh.classification(w).dim != GeomDim::point) around.push_back(w);
      }
      Journal journal(doc.mesh);
      smooth_nodes(journal, around, &geometry);
      if (stayed)
        warn(global, fmt::format("{} of the {} nodes put on embedded curves could not be moved onto the exact curve (a quad "
                                 "would fold); they stay where Gmsh put them",
                                 stayed, doc.nodes_put_on_curves.size()));
    }
    const ValidityReport validity = check_validity(doc.mesh, doc.build_problems);
    if (!validity.ok()) warn(global, fmt::format("the mesh Gmsh made is not valid: {}", validity.first_line()));
    write_document(args->out, doc, version);
    const QualitySummary q = summarize_quality(doc.mesh);
    if (!global.quiet)
      fmt::print("{}: {} quads, {} nodes, scaled Jacobian min {} mean {}, {} s ({}, {})\n", args->out, q.quads, q.nodes,
                 num(q.min_scaled_jacobian), num(q.mean_scaled_jacobian), num(info.seconds, 2), to_string(opt.algorithm),
                 info.recombination);
    if (!global.quiet)
      for (const SurfacePath& sp : info.surfaces)
        fmt::print("  surface {}: {}{}\n", sp.surface, sp.path, sp.reason.empty() ? "" : " (" + sp.reason + ")");
    return 0;
  }};
}

}  // namespace quadlasso::cli
