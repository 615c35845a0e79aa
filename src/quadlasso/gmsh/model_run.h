#pragma once
//! \file model_run.h
//! Coarsening and restoring the mesh of Gmsh's current model in place: what a script that meshes
//! with the Gmsh API calls between `generate` and `write` (the Python module's
//! `quadlasso.coarsen()` and `quadlasso.restore()`; C++ programs call these directly).
//!
//! A run reads the model's mesh (gmsh_model.h), coarsens the document as `quadlasso coarsen`
//! does (run/coarsen_run.h: the same checks, messages and report), and replaces the model's mesh
//! with the result, so that `gmsh::write` afterwards writes the coarsened mesh with its physical
//! groups. Before the model is touched everything is done and checked: the result is valid, the
//! log restores the input exactly. After writing, the model is read back and must give the very
//! document the log was made for; the log file is written last. Any failure leaves the model's
//! mesh as it was (and no log file), and the Gmsh state as the caller had it (models, views and
//! options the run used are removed or reset: see GmshSession's attached mode).

#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "quadlasso/coarsen/coarsen.h"
#include "quadlasso/history/qlog.h"
#include "quadlasso/history/region_restore.h"
#include "quadlasso/io/msh_convert.h"
#include "quadlasso/run/coarsen_run.h"

namespace quadlasso {

class GmshSession;

struct ModelCoarsenRequest {
  //! The options, in the terms of `quadlasso coarsen` (region and size_field say which is given).
  CoarsenRequest options;
  //! How messages name options (`ratio` for Python keywords, `--ratio` for the command line).
  OptionStyle style = OptionStyle::keyword;
  std::string region;  //!< region specification (coarsen/region.h), with options.region
  //! With options.size_field: a size-field specification (gmsh/size_field.h), or, when
  //! `size_function` is set, its name in the report.
  std::string size_field;
  SizeFunction size_function;  //!< a size field given as a function (e.g. a Python callable)
  //! A .geo model whose exact curves the boundary nodes slide on. Empty: the model's own
  //! geometry, when it has exact curves (a model opened from a .msh has only discrete ones: the
  //! mesh's polylines serve then).
  std::string geo;
  std::string log;  //!< the .qlog to write, or empty
  //! With `log`: the log the mesh already has (`quadlasso coarsen --chain`): the new log
  //! continues it, so one restore leads back to its original.
  std::string chain;
  //! Called after each pass (pass, quads removed so far, quads left in the region); may throw
  //! to stop the run (the model is then untouched).
  std::function<void(int, std::size_t, std::size_t)> progress;
};

//! The part of a run that works on the document: the region, the geometry (the .geo given, or
//! with `model_geometry` the current model's own), the size field, the passes, the report
//! (`input` and `output` are `name`) and, with `request.log`, the log's text for the document as
//! `format_document(doc, 4)` gives it. `checked` is check_coarsen_request of the request's
//! options. `session` may be null when neither a .geo nor a size-field spec is given. The
//! document is left as the run left it, also when it throws.
struct DocumentRunResult {
  nlohmann::json report;
  std::string log_text;
};
DocumentRunResult coarsen_document(GmshSession* session, MshDocument& doc, const std::string& name,
                                   const ModelCoarsenRequest& request, const CheckedRequest& checked, bool model_geometry);

//! Coarsens the current model's mesh in place and returns the report: the keys of
//! `quadlasso coarsen --report` (run/report_json.h), with `input` and `output` naming the model,
//! `size_field` (spec, kind, trigger) with a size field and `geo` with exact geometry. Gmsh must
//! be initialised by the caller. Throws the project's errors with the command's messages.
nlohmann::json coarsen_current_model(const ModelCoarsenRequest& request);

//! The checks of a restore's `passes` that name the option in `style`: at least 1 (with `log`
//! null), and, with the log, at most the passes the document has had. Throws InputError (usage).
void check_restore_passes(std::optional<int> passes, const QLog* log, const MshDocument& doc, const std::string& mesh_name,
                          const std::string& log_name, OptionStyle style);

//! Undoes, on the current model's mesh in place, the edits of the run `log_path` records whose
//! footprint meets `region` (a region specification, evaluated on the footprints as `quadlasso
//! restore --region` does) and every later edit that depends on them (history/region_restore.h),
//! and writes the log of what is left to `log_out`, which restores the model the rest of the way.
//! Returns {"groups", "in_region", "undone", "for_quality", "quads_before", "quads_after",
//! "log_out"}. Throws LogError when the log does not belong to the model's mesh or is a version 1
//! log, SpecError for a bad region, InputError (usage) without `log_out`.
nlohmann::json restore_current_model_region(const std::string& log_path, const std::string& region, const std::string& log_out,
                                            OptionStyle style = OptionStyle::keyword, double min_quality = 0.3);

//! The part of a region restore that works on a document: as restore_current_model_region,
//! without reading or writing a model (the rest log comes back in the result).
RegionRestoreResult restore_document_region(const MshDocument& doc, const QLog& log, const std::string& region,
                                            const std::string& mesh_name, const std::string& log_name, double min_quality = 0.3);

//! Undoes the last `passes` passes (all when unset) of the run `log_path` records, on the
//! current model's mesh, in place. Returns {"passes_before", "passes_after", "quads_before",
//! "quads_after", "fingerprint"}. Throws LogError when the log does not belong to the model's
//! mesh, InputError (usage, naming the option in `style`) when `passes` is out of range.
nlohmann::json restore_current_model(const std::string& log_path, std::optional<int> passes,
                                     OptionStyle style = OptionStyle::keyword);

}  // namespace quadlasso
