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

#include "quadlasso/core/quad_mesh.h"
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

}  // namespace quadlasso::detail
