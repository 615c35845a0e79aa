#pragma once
//! \file tag_state.h
//! A mesh by tag, as a file holds it (nodes, quads, line elements), and the log's changes applied
//! to it: what restoring edits. Shared by the full restore (qlog.cpp) and the region restore
//! (region_restore.cpp); not part of the public interface.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "quadlasso/core/quad_mesh.h"
#include "quadlasso/fields/transfer.h"
#include "quadlasso/history/qlog.h"
#include "quadlasso/io/msh_convert.h"

namespace quadlasso::detail {

inline std::uint64_t bits_of(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}
inline double from_bits(std::uint64_t b) {
  double v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

// Equality as a file sees it: coordinates bit for bit, parameters both absent or equal bits.
bool same(const LoggedNode& a, const LoggedNode& b);
inline bool same(const LoggedQuad& a, const LoggedQuad& b) { return a.surface == b.surface && a.nodes == b.nodes; }
inline bool same(const LoggedLine& a, const LoggedLine& b) { return a.curve == b.curve && a.nodes == b.nodes; }
template <class T>
bool same(const std::optional<T>& a, const std::optional<T>& b) {
  return a.has_value() == b.has_value() && (!a || same(*a, *b));
}

//! The document apart from its mesh.
LogFrame frame_of(const MshDocument& d);
//! The document a frame and a mesh make. The mesh need not be finalized: writing needs tags,
//! positions, classification, file corner order and curve end points only.
MshDocument document_of(const LogFrame& f, QuadMesh mesh);

//! Where a log's change applies, for messages: "pass 3" or "group 17 (pass 3)".
struct ChangeSite {
  int pass = 0;
  std::size_t group = 0;
};

//! A mesh by tag, as a file holds it.
struct TagState {
  std::unordered_map<std::size_t, LoggedNode> nodes;
  std::unordered_map<std::size_t, LoggedQuad> quads;
  std::unordered_map<std::size_t, LoggedLine> lines;

  TagState() = default;
  explicit TagState(const QuadMesh& m);

  //! Undoes one group: every entry must find what the group left, then gets what it found.
  //! Throws LogError naming the first entry that does not apply.
  void undo(const LogGroup& g, const ChangeSite& site, const std::string& log_name, const std::string& mesh_name);
  //! Undoes a pass: its groups, last first.
  void undo(const LogPass& p, const std::string& log_name, const std::string& mesh_name);

  //! The state as a mesh (for writing); refuses references to nodes that are not there.
  QuadMesh build(const std::string& log_name) const;
};

//! Tags the groups of a log touch: nodes they change; quads and line elements they change or
//! move corners of (the entities whose view values a change alters).
struct TouchedTags {
  std::unordered_set<std::size_t> nodes, elements;
  void add(const LogGroup& g);
  void add(const LogPass& p) {
    for (const LogGroup& g : p.groups) add(g);
  }
  bool has(MshView::Kind kind, std::size_t tag) const {
    return kind == MshView::Kind::node_data ? nodes.count(tag) > 0 : elements.count(tag) > 0;
  }
};

//! Which view a record is: same kind, name, time step and components.
bool same_view(const LogView& r, const MshView& v);
//! The record of the k-th view of `views`: the k-th record matching it, counting only views and
//! records that match it; null when there is none.
const LogView* record_of(const std::vector<LogView>& records, const std::vector<MshView>& views, std::size_t k);
LogView record_for(const MshView& v);

//! The values a restore gives back, per view of `views` (the restored file's input): the log's
//! original values of the entities no group still in the log touches, for each view the log has
//! recorded as it still is (same digest); nothing for the others. `given` counts the entries.
std::vector<ViewValues> original_values(const QLog& log, const std::vector<MshView>& views, const TouchedTags& still,
                                        std::size_t* given = nullptr);

//! Views of `input` the log's run made for the coarsened mesh (made records, same digest): put
//! back in `out` as they were, over the coarsened mesh, so that writing leaves them out (with
//! the writer's reason).
void leave_made_views(const QLog& log, const MshDocument& input, MshDocument& out);
//! Whether the k-th view of `views` is one the log's run made, unchanged since.
bool made_view(const QLog& log, const std::vector<MshView>& views, std::size_t k);

//! The records a log that goes on from a restored document keeps: for each view of `out` (the
//! views carried onto the restored mesh from `input`'s), its digest and, when the log's record of
//! the input's view still held, its original values for the entities groups still touch.
std::vector<LogView> records_after(const QLog& log, const std::vector<MshView>& input, const std::vector<MshView>& out,
                                   const TouchedTags& still);

}  // namespace quadlasso::detail
