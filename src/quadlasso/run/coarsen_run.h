#pragma once
//! \file coarsen_run.h
//! A coarsening run on a document, as `quadlasso coarsen` and the Python module make it: the
//! options checked and turned into CoarsenOptions, the input checked valid, the passes run
//! through a journal, the result checked valid, and the log that undoes the run.
//!
//! Files, Gmsh and printing stay with the callers: a size field comes in as a SizeFunction,
//! exact curves as a Geometry in the options, the region as a parsed Region, and the log goes
//! out as a QLog for the caller to write next to the mesh it belongs to.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "quadlasso/coarsen/coarsen.h"
#include "quadlasso/coarsen/region.h"
#include "quadlasso/fields/transfer.h"
#include "quadlasso/history/journal.h"
#include "quadlasso/history/qlog.h"
#include "quadlasso/io/msh_convert.h"

namespace quadlasso {

//! How messages name an option: `--size-field` (the command line) or `size_field` (a Python
//! keyword argument).
enum class OptionStyle { command_line, keyword };

//! The name of an option in messages; `name` is spelled as on the command line without its
//! dashes ("size-field").
std::string option_name(OptionStyle style, const std::string& name);

//! What the caller asks for, in the terms of `quadlasso coarsen`'s options (unset: not given).
struct CoarsenRequest {
  bool region = false;      //!< a region is given (--region)
  bool size_field = false;  //!< a size field is given (--size-field)
  std::optional<double> ratio;
  std::optional<long long> goal, tolerance;
  std::optional<double> trigger;
  double min_quality = 0.3;
  long long max_passes = 0, max_valence = 5;
  std::string method = "lasso", quality_ops = "auto";
  std::optional<long long> threads;
};

//! A checked request: the driver's options (no geometry, no progress callback yet) and what
//! says which driver runs.
struct CheckedRequest {
  CoarsenOptions options;
  bool by_size = false;   //!< coarsen_to_size rather than coarsen
  double trigger = 1.5;   //!< with by_size
  int threads = 0;        //!< threads asked for; 0 (not given): every core (CoarsenOptions::threads)
};

//! Checks a request the way `quadlasso coarsen` does and makes its options. Throws InputError
//! (usage) with a one-line message naming the option in `style`: one of region and size field,
//! ratio or goal (not both) and only with a region, ratio in (0, 1), positive goal, tolerance not
//! negative, min quality in [0, 1), max passes not negative, max valence at least 4, trigger at
//! least 1 and only with a size field, threads at least 1, a known method and quality ops.
CheckedRequest check_coarsen_request(const CoarsenRequest& request, OptionStyle style = OptionStyle::command_line);

//! What region specifications may refer to in a document: its surface physical groups by name
//! and tag.
RegionContext region_context(const MshDocument& doc);

//! What the log records of each pass of a run (journal position and counts).
std::vector<PassMark> pass_marks(const CoarsenReport& report);

//! One coarsening run on a document. The document's views travel with its mesh: after the run
//! they are carried onto the coarsened mesh (fields/transfer.h), so writing it writes them.
class CoarsenRun {
 public:
  //! Refuses a document that is not a valid mesh (TopologyError "NAME is not a valid mesh: WHY",
  //! `name` naming it as messages should). `with_log` records the run for a log. `doc` must
  //! outlive the run and change only through it.
  CoarsenRun(MshDocument& doc, bool with_log, const std::string& name);
  //! A recorded run whose log continues `chain`, the log `doc` already has (LogRecorder's chained
  //! constructor: throws LogError when `doc` is none of its states); `chain_name` names it in
  //! messages.
  CoarsenRun(MshDocument& doc, const QLog& chain, const std::string& name, const std::string& chain_name);
  CoarsenRun(const CoarsenRun&) = delete;
  CoarsenRun& operator=(const CoarsenRun&) = delete;

  //! Coarsens `region` (coarsen.h), once. Throws as `coarsen` does, and Error (coarsen_failed)
  //! when the result is not a valid mesh; the document is then left as the failed run left it.
  const CoarsenReport& run(const Region& region, const CoarsenOptions& options);
  //! Coarsens where the size field says (coarsen_to_size), once; as the other run.
  const CoarsenReport& run(const SizeFieldOptions& field, const CoarsenOptions& options);

  //! The log of the run, for the coarsened mesh as it is written: `written` is the file's
  //! content exactly (format_document of the document, in msh major version `version`). Throws
  //! Error (internal) when the run was not recorded or the log would not restore exactly.
  QLog log(std::string_view written, int version) const;

  const CoarsenReport& report() const { return report_; }
  //! How the input's views were carried to the coarsened mesh (fields/transfer.h).
  const TransferReport& views() const { return views_; }
  const Journal& journal() const { return journal_; }

 private:
  const CoarsenReport& finish(CoarsenReport report);

  MshDocument& doc_;
  Journal journal_;
  std::optional<LogRecorder> recorder_;
  std::optional<QuadMesh> before_;  //!< the input mesh, when it has views to carry
  FileOrder before_order_;
  TransferReport views_;
  CoarsenReport report_;
  bool ran_ = false;
};

}  // namespace quadlasso
