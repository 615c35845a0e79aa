#pragma once
//! \file journal.h
//! The edit journal: every change to a QuadMesh — topology or coordinates — goes through it, and
//! it records what is needed to undo the change exactly. Operations, pulls and smoothing all use
//! it; so does the rollback of a refused edit, and the coarsening log (.qlog) is written from it.
//!
//! Edits are grouped in transactions. Inside one the mesh may be briefly inconsistent (twins are
//! not maintained edit by edit); `Transaction::commit()` re-links the connectivity around
//! everything touched and checks it locally; if the check fails the transaction rolls back, and
//! the mesh is exactly as before, bit for bit.
//!
//! How the re-link stays local: before an edit first changes a quad around a node, the journal
//! captures that node's fan of quads (from the last consistent state). The captured quads plus
//! the quads edited are then every quad whose connectivity may have changed (the contract of
//! `QuadMesh::relink`).

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "quadlasso/core/quad_mesh.h"
#include "quadlasso/core/scratch.h"

namespace quadlasso {

//! One undoable change. Only the fields its kind needs are meaningful.
struct EditRecord {
  enum class Kind : std::uint8_t {
    add_node,        //!< appended node `index`
    delete_node,     //!< node `index` marked deleted
    move_node,       //!< node `index` moved from `pos`
    set_class,       //!< node `index` reclassified from `cls`
    add_quad,        //!< appended quad `index`
    delete_quad,     //!< quad `index` marked deleted
    set_corners,     //!< quad `index` had corners `corners`
    add_line,        //!< appended line `index`
    delete_line,     //!< line `index` marked deleted
    set_line_nodes,  //!< line `index` had nodes `line`
  };
  explicit EditRecord(Kind k) : kind(k) {}
  Kind kind;
  std::uint32_t index = 0;

  //! What the edit changed, as it was before: one of these by kind (move_node: pos, set_class:
  //! cls, set_corners: corners, set_line_nodes: line, add_*: the tag high-water marks). They
  //! share one payload of 24 bytes, so a record takes 32 (the journal holds millions).
  Vec3 pos() const { return {d_[0], d_[1], d_[2]}; }
  NodeClass cls() const { return from_payload<NodeClass>(); }
  std::array<Node, 4> corners() const {
    const auto i = from_payload<std::array<std::uint32_t, 4>>();
    return {Node(i[0]), Node(i[1]), Node(i[2]), Node(i[3])};
  }
  std::array<Node, 2> line() const {
    const auto i = from_payload<std::array<std::uint32_t, 2>>();
    return {Node(i[0]), Node(i[1])};
  }
  std::size_t high_water_node() const { return from_payload<std::array<std::uint64_t, 2>>()[0]; }
  std::size_t high_water_element() const { return from_payload<std::array<std::uint64_t, 2>>()[1]; }

  void record_pos(const Vec3& p) {
    d_[0] = p.x();
    d_[1] = p.y();
    d_[2] = p.z();
  }
  void record_cls(const NodeClass& c) { to_payload(c); }
  void record_corners(const std::array<Node, 4>& c) {
    to_payload(std::array<std::uint32_t, 4>{c[0].idx(), c[1].idx(), c[2].idx(), c[3].idx()});
  }
  void record_line(const std::array<Node, 2>& l) { to_payload(std::array<std::uint32_t, 2>{l[0].idx(), l[1].idx()}); }
  void record_high_water(std::size_t node, std::size_t element) {
    to_payload(std::array<std::uint64_t, 2>{node, element});
  }

 private:
  template <class T>
  T from_payload() const {
    static_assert(std::is_trivially_copyable_v<T> && sizeof(T) <= sizeof(d_));
    T t;
    std::memcpy(&t, d_, sizeof(T));
    return t;
  }
  template <class T>
  void to_payload(const T& t) {
    static_assert(std::is_trivially_copyable_v<T> && sizeof(T) <= sizeof(d_));
    std::memcpy(d_, &t, sizeof(T));
  }
  double d_[3] = {0, 0, 0};
};
static_assert(sizeof(EditRecord) == 32);

//! The journal's records, in chunks of at most 4096 that never move: the journal grows without
//! copying what it holds (a doubling vector held both copies at once: 138 MB of the 1M bench
//! square's 1 GB peak). Indexed like a vector; a chunk grows as a vector until it is full.
class EditRecords {
 public:
  static constexpr std::size_t kChunk = 4096;
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const EditRecord& operator[](std::size_t i) const { return chunks_[i / kChunk][i % kChunk]; }
  const EditRecord& back() const { return (*this)[size_ - 1]; }
  void push_back(const EditRecord& r) {
    const std::size_t c = size_ / kChunk;
    if (c == chunks_.size()) chunks_.emplace_back();
    chunks_[c].push_back(r);
    ++size_;
  }
  void pop_back() {
    --size_;
    chunks_[size_ / kChunk].pop_back();
  }
  //! Forgets every record and frees the chunks.
  void clear() {
    chunks_.clear();
    chunks_.shrink_to_fit();
    size_ = 0;
  }

 private:
  std::vector<std::vector<EditRecord>> chunks_;
  std::size_t size_ = 0;
};

//! Local checks made when a transaction commits.
struct CommitCheck {
  bool allow_doublets = false;       //!< accept interior nodes of valence 2 (doublet insertion)
  bool require_positive = true;      //!< every touched quad's corners must have positive Jacobian
  double min_scaled_jacobian = 0.0;  //!< with require_positive: the least accepted value
};

class Journal {
 public:
  explicit Journal(QuadMesh& mesh);

  QuadMesh& mesh() { return mesh_; }
  const QuadMesh& mesh() const { return mesh_; }

  // ------------------------------------------------------------- journaled edits
  //! New node with a fresh tag (above every tag in use).
  Node add_node(const Vec3& p, const NodeClass& c);
  //! The node must have no live quads left when the transaction commits.
  void delete_node(Node v);
  void move_node(Node v, const Vec3& p);
  void set_class(Node v, const NodeClass& c);
  //! New quad with a fresh element tag; corners counter-clockwise about the surface normal.
  Quad add_quad(const std::array<Node, 4>& corners, int surface);
  void delete_quad(Quad q);
  void set_corners(Quad q, const std::array<Node, 4>& corners);
  Line add_line(Node a, Node b, int curve);
  void delete_line(Line l);
  void set_line_nodes(Line l, Node a, Node b);

  //! Live line elements with `v` as an end (an index kept up to date by the journal).
  std::vector<Line> lines_at(Node v);
  //! Builds the node -> line index now, so that the const lookup below may be used (by several
  //! threads at once, while nothing edits the mesh).
  void build_line_index() { ensure_line_index(); }
  //! Appends the live lines at `v` to `out` (unsorted). Needs build_line_index() first.
  void lines_at(Node v, std::vector<Line>& out) const;

  // ------------------------------------------------------------- history
  //! Records so far; a mark to undo back to.
  std::size_t mark() const { return records_.size(); }
  const EditRecords& records() const { return records_; }
  //! Undoes every record after `mark`, newest first, and re-links: the mesh is exactly as it was
  //! when the mark was taken. Must not be called inside an open transaction.
  void undo_to(std::size_t mark);
  //! Forgets the records (the mesh stays as it is): what is done can no longer be undone.
  void clear();

  //! The quads whose connectivity the open batch touched (for checks and reports).
  const std::vector<Quad>& touched_quads() const { return touched_; }

 private:
  friend class Transaction;
  void capture(Node v);
  void capture_quad(Quad q);
  void apply_inverse(const EditRecord& r);
  bool relink_batch();
  void end_batch();
  bool check_batch(const CommitCheck& check) const;
  void index_line(Line l, bool add);
  void ensure_line_index();
  void touch_quad(Quad q) {
    if (touched_set_.insert(q.idx())) touched_.push_back(q);
  }

  QuadMesh& mesh_;
  EditRecords records_;
  // The open batch: captured nodes and the quads to re-link.
  StampSet captured_;     // nodes (by index)
  StampSet touched_set_;  // quads (by index)
  std::vector<Quad> touched_;
  std::vector<Node> touched_nodes_;
  bool in_transaction_ = false;
  // Node -> line elements.
  // Working memory of check_batch.
  struct CheckScratch {
    StampMap<int> incident;
    std::vector<std::array<std::uint32_t, 4>> keys;
    std::vector<std::pair<std::uint64_t, std::uint32_t>> edge_lines;
    std::vector<Quad> fan;
  };
  mutable Scratch<CheckScratch> check_scratch_;
  bool line_index_built_ = false;
  std::unordered_multimap<std::uint32_t, std::uint32_t> line_index_;
};

//! An edit that applies completely or not at all.
class Transaction {
 public:
  explicit Transaction(Journal& j);
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  //! Rolls back unless committed.
  ~Transaction();

  //! Re-links and checks; on failure rolls back and returns false.
  bool commit(const CommitCheck& check = {});
  void rollback();
  Journal& journal() { return j_; }

 private:
  Journal& j_;
  std::size_t start_;
  bool open_ = true;
};

}  // namespace quadlasso
