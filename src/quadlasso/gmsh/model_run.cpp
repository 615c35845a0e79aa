#include "quadlasso/gmsh/model_run.h"

#include <memory>

#include <fmt/format.h>

#include "quadlasso/core/errors.h"
#include "quadlasso/gmsh/gmsh_geometry.h"
#include "quadlasso/gmsh/gmsh_model.h"
#include "quadlasso/gmsh/gmsh_session.h"
#include "quadlasso/gmsh/size_field.h"
#include "quadlasso/history/qlog.h"
#include "quadlasso/io/atomic_file.h"
#include "quadlasso/io/msh_reader.h"
#include "quadlasso/run/report_json.h"

namespace quadlasso {

namespace {

// The model's mesh is refused when coarsening it through the model would lose what the model
// holds beyond the document.
void refuse_unsupported(const GmshModelMesh& m) {
  if (!m.periodic_curves.empty())
    throw InputError(fmt::format("{} has a periodic mesh (curve {} mirrors another): coarsening it in the model would "
                                 "lose the node correspondence",
                                 m.name, m.periodic_curves.front()));
}

// A mesh whose boundary nodes lie on no curve of the model gets curves derived from the mesh
// (io/msh_convert.h); the model has no such entities to take them back.
void refuse_derived_entities(const MshDocument& doc, const GmshModelMesh& m) {
  if (doc.warnings.empty()) return;
  throw TopologyError(fmt::format("{} has boundary nodes that are not classified on any of its curves: quadlasso needs "
                                  "the mesh of the model's curves (line elements, nodes on the curve entities)",
                                  m.name));
}

// Writes `file` into the model `before` was read from and checks that the model now reads back
// as `expected` (msh 4.1 text of the document); puts `before` back and throws otherwise.
void replace_mesh(const MshFile& file, const GmshModelMesh& before, const std::string& expected) {
  write_gmsh_model(file, before);
  std::string got;
  try {
    got = format_document(gmsh_model_document(read_gmsh_model()), 4);
  } catch (const Error&) {
  }
  if (got != expected) {
    write_gmsh_model(before.file, before);
    throw Error(ExitCode::internal, fmt::format("{} does not read back as the mesh written into it; its mesh is as it was", before.name));
  }
}

}  // namespace

DocumentRunResult coarsen_document(GmshSession* session, MshDocument& doc, const std::string& name,
                                   const ModelCoarsenRequest& q, const CheckedRequest& checked, bool model_geometry) {
  CoarsenOptions opt = checked.options;
  opt.progress = q.progress;
  const bool size_spec = checked.by_size && !q.size_function;
  if (!session && (!q.geo.empty() || size_spec || model_geometry))
    throw Error(ExitCode::internal, "a .geo, a size-field spec or the model's geometry needs a Gmsh session");
  if (!q.chain.empty() && q.log.empty())
    throw InputError(fmt::format("{} goes with {}: the continued log is written there", option_name(q.style, "chain"),
                                 option_name(q.style, "log")),
                     ExitCode::usage);
  std::optional<QLog> chain;
  if (!q.chain.empty()) chain = read_log(q.chain);
  std::optional<CoarsenRun> owned;
  if (chain) owned.emplace(doc, *chain, name, q.chain);
  else owned.emplace(doc, !q.log.empty(), name);
  CoarsenRun& run = *owned;
  Region region;
  if (!checked.by_size) region = parse_region(q.region, doc.mesh, region_context(doc));

  // Exact curves: the .geo given, or the model's own geometry.
  std::unique_ptr<GmshGeometry> geometry;
  std::string geometry_name;
  if (!q.geo.empty()) {
    geometry = std::make_unique<GmshGeometry>(*session, q.geo);
    geometry_name = q.geo;
  } else if (model_geometry) {
    geometry = GmshGeometry::of_current_model(*session, name);
    geometry_name = name;
  }
  if (geometry) {
    geometry->check_mesh(doc.mesh, name);
    use_geometry_normals(doc.mesh, *geometry);  // corners on curved faces signed against the CAD normal
    opt.geometry = geometry.get();
  }
  // A size field by spec is evaluated in a model of its own (or the .geo model given): never in
  // the caller's model, which it would change (fields, a background field).
  std::unique_ptr<SizeField> field;
  SizeFunction size = q.size_function;
  if (size_spec) {
    field = std::make_unique<SizeField>(*session, q.size_field, q.geo.empty() ? nullptr : geometry.get());
    size = field->function();
  }

  const CoarsenReport& rep = checked.by_size ? run.run(SizeFieldOptions{size, checked.trigger}, opt) : run.run(region, opt);

  DocumentRunResult out;
  if (!q.log.empty()) out.log_text = format_log(run.log(format_document(doc, 4), 4));
  nlohmann::json& j = out.report;
  j = coarsen_report_json(rep);
  j["input"] = name;
  j["output"] = name;
  if (checked.by_size)
    j["size_field"] = {{"spec", q.size_field}, {"kind", field ? to_string(field->kind()) : "function"}, {"trigger", checked.trigger}};
  if (geometry) j["geo"] = geometry_name;
  return out;
}

nlohmann::json coarsen_current_model(const ModelCoarsenRequest& q) {
  GmshSession session(GmshSession::attach);
  const CheckedRequest checked = check_coarsen_request(q.options, q.style);
  // The log's file is created first: a folder that cannot take it fails the call before any work.
  std::optional<AtomicFile> log_file;
  if (!q.log.empty()) log_file.emplace(q.log);

  const GmshModelMesh before = read_gmsh_model();
  refuse_unsupported(before);
  MshDocument doc = gmsh_model_document(before);
  refuse_derived_entities(doc, before);
  const DocumentRunResult result = coarsen_document(&session, doc, before.name, q, checked, true);

  // Everything is checked before the model changes: the result is valid and its log restores
  // the input. The model must read back as the document the log was made for.
  replace_mesh(to_msh(doc), before, format_document(doc, 4));
  if (log_file) {
    try {
      log_file->write(result.log_text);
      log_file->commit();
    } catch (...) {
      write_gmsh_model(before.file, before);
      throw;
    }
  }
  return result.report;
}

void check_restore_passes(std::optional<int> passes, const QLog* log, const MshDocument& doc, const std::string& mesh_name,
                          const std::string& log_name, OptionStyle style) {
  if (!passes) return;
  const std::string name = option_name(style, "passes");
  if (*passes < 1) throw InputError(fmt::format("{} must be at least 1, not {}", name, *passes), ExitCode::usage);
  if (!log) return;
  // Out of range: as restore_text says it, naming the option as the caller spells it.
  const std::optional<int> state = log_state(*log, fingerprint(doc));
  if (state && *state > 0 && *passes > *state)
    throw InputError(fmt::format("{} {} is out of range: {} has had {} pass{} of {}", name, *passes, mesh_name, *state,
                                 *state == 1 ? "" : "es", log_name),
                     ExitCode::usage);
}

nlohmann::json restore_current_model(const std::string& log_path, std::optional<int> passes, OptionStyle style) {
  GmshSession session(GmshSession::attach);
  const MshDocument none;
  check_restore_passes(passes, nullptr, none, "", log_path, style);
  // The log first: it is small, and a wrong one is refused before the mesh is read.
  const QLog log = read_log(log_path);
  const GmshModelMesh before = read_gmsh_model();
  refuse_unsupported(before);
  const MshDocument doc = gmsh_model_document(before);
  refuse_derived_entities(doc, before);
  check_restore_passes(passes, &log, doc, before.name, log_path, style);
  const RestoreResult r = restore_text(doc, log, passes, 4, before.name, log_path);
  const MshFile restored = parse_msh(r.text, "the restored mesh");
  replace_mesh(restored, before, r.text);
  return {{"passes_before", r.from_state}, {"passes_after", r.to_state}, {"quads_before", doc.mesh.n_quads()},
          {"quads_after", r.quads}, {"fingerprint", r.fingerprint}};
}

RegionRestoreResult restore_document_region(const MshDocument& doc, const QLog& log, const std::string& region,
                                            const std::string& mesh_name, const std::string& log_name, double min_quality) {
  RegionRestoreOptions ro;
  ro.version = 4;
  ro.mesh_name = mesh_name;
  ro.log_name = log_name;
  ro.min_quality = min_quality;
  const RegionContext ctx = region_context(doc);
  const QuadSelector select = [&region, ctx](const Footprints& f) { return parse_region(region, f.mesh, ctx).in; };
  return restore_region(doc, log, select, ro);
}

nlohmann::json restore_current_model_region(const std::string& log_path, const std::string& region, const std::string& log_out,
                                            OptionStyle style, double min_quality) {
  GmshSession session(GmshSession::attach);
  if (log_out.empty())
    throw InputError(fmt::format("a region restore needs {}: the log of what is left to restore", option_name(style, "log-out")),
                     ExitCode::usage);
  // The rest log's file first: a folder that cannot take it fails the call before any work.
  AtomicFile rest_file(log_out);
  const QLog log = read_log(log_path);
  const GmshModelMesh before = read_gmsh_model();
  refuse_unsupported(before);
  const MshDocument doc = gmsh_model_document(before);
  refuse_derived_entities(doc, before);
  const RegionRestoreResult r = restore_document_region(doc, log, region, before.name, log_path, min_quality);
  const std::string rest_text = format_log(r.rest);
  replace_mesh(parse_msh(r.text, "the restored mesh"), before, format_document(r.document, 4));
  try {
    rest_file.write(rest_text);
    rest_file.commit();
  } catch (...) {
    write_gmsh_model(before.file, before);
    throw;
  }
  return {{"groups", r.groups}, {"in_region", r.in_region}, {"undone", r.undone}, {"for_quality", r.for_quality},
          {"quads_before", r.quads_before}, {"quads_after", r.quads_after}, {"log_out", log_out}};
}

}  // namespace quadlasso
