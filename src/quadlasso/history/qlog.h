#pragma once
//! \file qlog.h
//! The coarsening log (`.qlog`): what `quadlasso restore` needs to undo a coarsening run, or its
//! last passes, or the part of it in a region, exactly — bit for bit, tags included (invariant 4
//! of the design). The format is described in docs/qlog.md.
//!
//! A log is relative to files, not to memory: everything in it is identified by Gmsh tags, so it
//! applies to the coarsened `.msh` as read back from disk (whose nodes and quads sit at other
//! indices than they did in memory). It is computed from the edit journal and the mesh as it is
//! at the end of the run.
//!
//! Passes and groups: each pass is a sequence of *groups*, the edit groups of the pass driver
//! (one pull of a lasso or of a cluster of lassos, or a smoothing), each split further into its
//! independent parts (changes that share no node, quad or line element, nor a quad whose corners
//! they move). For each group the log holds the *net* difference between the mesh before and
//! after it: every node, quad and line element the group changed, with its state before (or
//! "did not exist") and after (or "gone"), and its *footprint*: the quads it did not change but
//! whose corners it moved. Undoing a pass undoes its groups, last first; a region restore
//! (history/region_restore.h) undoes the groups that meet a region and every later group that
//! depends on them.
//!
//! Besides the passes a log holds the rest of the document (entities, physical groups, point
//! elements, element-block order, curve end points), as it was when coarsening began: a
//! coarsened file may list entities the original did not (derived ones) or lose a block, and the
//! restored file must be the original one all the same.
//!
//! Chains: a coarsening run on a mesh that a log already describes (a partly restored mesh and
//! the rest log of its region restore, or any coarsened mesh and its log) may continue that log:
//! the new log holds the earlier passes, then the new run's, so one log leads back from the last
//! mesh to the first (LogRecorder's chained constructor).
//!
//! Views (solver fields in the file, msh_convert.h) travel with the mesh (fields/transfer.h) but
//! are not part of its states: fingerprints leave them and raw sections out. For each view the
//! log keeps the values the original mesh had at every entity its groups change, and the digest
//! of the view as the file it undoes has it: a restore of a file whose view is still that one
//! gives every entity back in its original state its original values, bit for bit; a view that
//! changed since (a solver wrote it again) is carried over to the restored mesh like a coarsening
//! carries it. Raw sections are written through.
//!
//! Fingerprints: the SHA-256 of the msh 4.1 text `format_document` gives for a document's mesh
//! (views and raw sections left out). Reading a file written by quadlasso and writing it again reproduces it, so a file's
//! fingerprint and the fingerprint of the in-memory document that was written are the same. A
//! log records the fingerprint of the mesh it undoes (the coarsened file as read back), of the
//! mesh it restores (the input), and of the mesh before and after each pass; `restore` refuses a
//! mesh whose fingerprint is none of them, and checks its own result against the recorded one.
//!
//! Integrity: the last line is the SHA-256 of every byte before it, so a truncated or damaged log
//! is refused before anything in it is used; the parser then still checks every field, and
//! restoring checks that every entry finds the mesh as the log says it left it.
//!
//! Layering: the log lives with the journal it is written from, and uses the document model of
//! `io/msh_convert.h` because it is relative to files.

#include <array>
#include <cstddef>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "quadlasso/core/quad_mesh.h"
#include "quadlasso/history/journal.h"
#include "quadlasso/io/msh_convert.h"
#include "quadlasso/io/msh_model.h"

namespace quadlasso {

//! SHA-256 (FIPS 180-4) of `bytes`, as 64 lowercase hexadecimal digits.
std::string sha256_hex(std::string_view bytes);

//! The fingerprint of a document: `sha256_hex(format_document(doc, 4))`.
std::string fingerprint(const MshDocument& doc);

//! A node as a file stores it. `cls.u` is NaN unless the file would write the parameter (the
//! node's curve is parametric in the document and every node on it has a parameter).
struct LoggedNode {
  Vec3 pos = Vec3::Zero();
  NodeClass cls;
};
//! A quad: its surface entity and its corner node tags in file order.
struct LoggedQuad {
  int surface = 0;
  std::array<std::size_t, 4> nodes{};
};
//! A line element: its curve entity and its two node tags.
struct LoggedLine {
  int curve = 0;
  std::array<std::size_t, 2> nodes{};
};

//! One entity's net change over a pass: absent `before` means the pass created it, absent
//! `after` that the pass removed it.
template <class T>
struct LogChange {
  std::size_t tag = 0;
  std::optional<T> before, after;
};

//! What the journal says about a pass, taken from the coarsening report by the caller (the
//! history layer does not depend on the coarsening layer).
struct PassMark {
  std::size_t journal_mark = 0;  //!< journal position at the start of the pass
  std::size_t removed = 0, lassos = 0, edge_swaps = 0, face_opens = 0, templates = 0;
  //! Journal positions where the pass's edit groups start (PassReport::group_marks). Records
  //! of the pass before the first one form a group of their own; no marks: the pass is one group.
  std::vector<std::size_t> group_marks;
};

//! One group's net change (see the file comment). Its parts touch nothing in common with any
//! other group of the same pass.
struct LogGroup {
  std::size_t number = 0;                    //!< 1-based, in journal order over the whole log
  std::vector<LogChange<LoggedNode>> nodes;  //!< sorted by tag
  std::vector<LogChange<LoggedQuad>> quads;  //!< sorted by tag
  std::vector<LogChange<LoggedLine>> lines;  //!< sorted by tag
  //! Tags of the quads the group did not change but whose corners it moved, sorted.
  std::vector<std::size_t> footprint;
};

struct LogPass {
  int number = 0;             //!< 1-based, in the order the passes ran
  std::string before, after;  //!< fingerprints of the mesh before and after the pass
  //! Tag high-water marks (new tags are allocated above them) before and after the pass.
  std::size_t node_tags_before = 0, element_tags_before = 0, node_tags_after = 0, element_tags_after = 0;
  //! What the pass did (for people; restoring does not need it). After a region restore,
  //! `removed` counts what the pass's remaining groups remove.
  std::size_t removed = 0, lassos = 0, edge_swaps = 0, face_opens = 0, templates = 0;
  std::vector<LogGroup> groups;  //!< in journal order
};

//! The document apart from its mesh, as it was when coarsening began.
struct LogFrame {
  MshFile header;  //!< format version, physical names, entities (no node or element blocks)
  std::vector<MshElementBlock> verbatim_blocks;
  std::vector<std::array<int, 3>> block_order;
  std::set<std::pair<int, int>> parametric_entities;
  std::map<int, std::vector<int>> curve_points;
};

//! What a log keeps of a view: which view it is (kind, name, time step, components: the k-th
//! view of a file with these is matched to the k-th record with them), its digest in the file
//! the log undoes, and the values the original mesh had at the entities the log's groups change
//! (nodes for node data, quads and line elements otherwise; an entry is the view's values for
//! one entity).
struct LogView {
  MshView::Kind kind = MshView::Kind::node_data;
  std::string name;
  long long time_step = 0;
  int components = 1;
  std::string digest;
  std::map<std::size_t, std::vector<double>> values;
  //! A view the run made for the coarsened mesh (`coarsen --quality-view`): not carried over by a
  //! restore while the file still has it as the run wrote it.
  bool made = false;
};

//! SHA-256 of what a view holds (kind, components, and each entry's tag and values, bit for
//! bit), as 64 hexadecimal digits.
std::string view_digest(const MshView& view);

struct QLog {
  static constexpr int format_version = 3;
  //! The version the log was read in. Version 1 logs (one net change per pass, no groups or
  //! footprints) are read as passes of one group each; they restore in full or by passes, but
  //! cannot be restored by region or continued by a chained run. Version 2 logs have groups and
  //! no views.
  int version = format_version;
  std::string undoes;    //!< fingerprint of the coarsened file, as read back
  std::string restores;  //!< fingerprint of the mesh before the first pass
  int output_format = 4;  //!< msh major version the coarsened file was written in (4 or 2)
  LogFrame frame;
  std::vector<LogView> views;
  std::vector<LogPass> passes;
};

//! Records a coarsening run. Construct it before the run (it remembers the journal position and
//! the document's fingerprint), then call `finish` with the run's passes.
class LogRecorder {
 public:
  LogRecorder(const MshDocument& doc, const Journal& journal);
  //! A run that continues `chain`, the log of the mesh `doc` is: the log `finish` gives holds the
  //! chain's passes up to the state `doc` is in, then the new run's, and restores the chain's
  //! original. New node and element tags are allocated above every tag the chain has used (the
  //! marks of `doc.mesh` are raised), so the run's changes never touch what the chain refers to
  //! by the same tag. Construct it before the journal records anything. Throws LogError when
  //! `doc` is none of the chain's states, or the chain is a version 1 log; `mesh_name` and
  //! `log_name` are used in messages.
  LogRecorder(MshDocument& doc, const Journal& journal, const QLog& chain, const std::string& mesh_name,
              const std::string& log_name);

  //! The log of the passes since construction. `written` is the coarsened file's content exactly
  //! as it is written (`format_document(doc, written_format)`). Before returning, the log is
  //! checked end to end: applied to `written` as read back, every pass must give back the mesh
  //! before it, and the last the original. Throws Error (internal) if it does not, or if the
  //! journal does not lead back to the document as it was at construction.
  QLog finish(const MshDocument& doc, const Journal& journal, const std::vector<PassMark>& passes,
              std::string_view written, int written_format) const;

 private:
  std::size_t start_ = 0;
  std::string original_;  //!< fingerprint of the mesh before the run, in the frame's terms
  LogFrame frame_;
  QLog chain_;  //!< the earlier passes (none unless chained)
  std::vector<MshView> views_;  //!< the input's views
};

//! The log as text (docs/qlog.md), ending with its checksum line.
std::string format_log(const QLog& log);

//! Parses and checks a log; `name` is used in messages. Throws LogError saying why a log is
//! refused: not a log, truncated, corrupt (checksum), unsupported version, malformed.
QLog parse_log(std::string_view text, const std::string& name);

//! Reads a log file: InputError (input_missing) when it cannot be read, else as parse_log.
QLog read_log(const std::string& path);

//! Which state of the log a document is in: the number of passes it has had (0 is the mesh the log
//! restores), or nullopt when it is none of them.
std::optional<int> log_state(const QLog& log, const std::string& doc_fingerprint);

//! The number of groups in the log.
std::size_t group_count(const QLog& log);

struct RestoreResult {
  std::string text;      //!< the restored file's content
  int version = 4;       //!< msh major version of `text`
  int from_state = 0;    //!< passes the input had
  int to_state = 0;      //!< passes the result has
  std::string fingerprint;  //!< of the result (the one the log recorded)
  std::size_t quads = 0;    //!< quads in the result
  //! Views of the input left out of the result because they do not fit the restored mesh.
  std::vector<std::string> warnings;
  std::size_t values_given = 0;  //!< view entries given back from the log (the rest were kept or carried over)
};

//! Undoes the last `passes` passes of the input document `doc` (all of them when nullopt).
//! `doc` may be the coarsened file or the mesh after any pass. The result is written in
//! `version` (4 or 2); 0 means: the input's format for a full restore, the coarsened file's
//! format otherwise, so the text is exactly what a run with that many fewer passes wrote.
//! `mesh_name` and `log_name` are used in messages. Throws LogError when the log does not belong
//! to the document, or its content does not apply (each message says which); InputError
//! (usage) when `passes` is out of range.
RestoreResult restore_text(const MshDocument& doc, const QLog& log, std::optional<int> passes, int version,
                           const std::string& mesh_name, const std::string& log_name);

//! As restore_text, returning the restored document as `read_document` would read the file.
MshDocument restore(const MshDocument& doc, const QLog& log, std::optional<int> passes = std::nullopt);

}  // namespace quadlasso
