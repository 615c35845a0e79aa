#include "quadlasso/history/journal.h"

#include <algorithm>
#include <cassert>
#include <map>

#include "quadlasso/core/quality.h"

namespace quadlasso {

Journal::Journal(QuadMesh& mesh) : mesh_(mesh) {}

// ------------------------------------------------------------------------------ batch

void Journal::capture(Node v) {
  if (!v.is_valid() || v.idx() >= mesh_.node_capacity()) return;
  if (!captured_.insert(v.idx())) return;
  touched_nodes_.push_back(v);
  if (mesh_.is_deleted(v)) return;
  // The fan from the last consistent state, walked without a temporary list.
  const HalfEdge start = mesh_.out_half_edge(v);
  if (!start.is_valid()) return;
  HalfEdge h = start;
  for (int guard = 0; guard < (1 << 16); ++guard) {
    touch_quad(quad_of(h));
    h = mesh_.ccw_rotated(h);
    if (!h.is_valid() || h == start) return;
  }
}

void Journal::capture_quad(Quad q) {
  for (int i = 0; i < 4; ++i) capture(mesh_.corner(q, i));
  touch_quad(q);
}

bool Journal::relink_batch() {
  std::vector<Quad> quads;
  quads.reserve(touched_.size());
  for (Quad q : touched_)
    if (q.idx() < mesh_.quad_capacity()) quads.push_back(q);
  std::vector<Node> nodes;
  nodes.reserve(touched_nodes_.size());
  for (Node v : touched_nodes_)
    if (v.idx() < mesh_.node_capacity()) nodes.push_back(v);
  return mesh_.relink(quads, nodes);
}

void Journal::end_batch() {
  if (touched_.capacity() > kKeepScratchUpTo || touched_nodes_.capacity() > kKeepScratchUpTo) {
    // A huge batch (a lattice stitched across half a 1M-quad square): its memory goes with it.
    captured_ = StampSet{};
    touched_set_ = StampSet{};
    std::vector<Quad>().swap(touched_);
    std::vector<Node>().swap(touched_nodes_);
    *check_scratch_ = CheckScratch{};
    return;
  }
  captured_.clear();
  touched_set_.clear();
  touched_.clear();
  touched_nodes_.clear();
}

bool Journal::check_batch(const CommitCheck& check) const {
  const QuadMesh& m = mesh_;
  CheckScratch& sc = *check_scratch_;
  sc.incident.clear();
  sc.keys.clear();
  for (Quad q : touched_) {
    if (q.idx() >= m.quad_capacity() || m.is_deleted(q)) continue;
    const auto c = m.corners(q);
    for (int a = 0; a < 4; ++a) {
      if (m.is_deleted(c[static_cast<std::size_t>(a)])) return false;  // a deleted node still in use
      for (int b = a + 1; b < 4; ++b)
        if (c[static_cast<std::size_t>(a)] == c[static_cast<std::size_t>(b)]) return false;  // degenerate
      ++sc.incident.get(c[static_cast<std::size_t>(a)].idx(), 0);
    }
    std::array<std::uint32_t, 4> key{c[0].idx(), c[1].idx(), c[2].idx(), c[3].idx()};
    std::sort(key.begin(), key.end());
    sc.keys.push_back(key);
    if (check.require_positive && scaled_jacobian(m, q) <= check.min_scaled_jacobian) return false;
  }
  std::sort(sc.keys.begin(), sc.keys.end());
  if (std::adjacent_find(sc.keys.begin(), sc.keys.end()) != sc.keys.end()) return false;  // duplicated quad
  for (Node v : touched_nodes_) {
    if (v.idx() >= m.node_capacity() || m.is_deleted(v)) continue;
    const int* it = sc.incident.find(v.idx());
    const int n = it == nullptr ? 0 : *it;
    if (n == 0) return false;  // a node that lost every quad must be deleted by the operation
    if (m.valence(v) != n) return false;  // the quads at v do not form one fan
    if (!check.allow_doublets && n <= 2 && !m.is_boundary(v)) return false;
  }
  // Line elements at the touched nodes: on mesh edges, none repeated.
  if (line_index_built_) {
    sc.edge_lines.clear();
    for (Node v : touched_nodes_) {
      auto range = line_index_.equal_range(v.idx());
      for (auto it = range.first; it != range.second; ++it) {
        const Line l(it->second);
        if (m.is_deleted(l)) continue;
        auto [a, b] = m.line_nodes(l);
        if (a == b || m.is_deleted(a) || m.is_deleted(b)) return false;
        if (!m.find_half_edge(a, b).is_valid() && !m.find_half_edge(b, a).is_valid()) return false;
        const std::uint64_t lo = std::min(a.idx(), b.idx()), hi = std::max(a.idx(), b.idx());
        sc.edge_lines.emplace_back((lo << 32) | hi, l.idx());
      }
    }
    // Repeats: two distinct lines on one edge (a line met from both its ends counts once).
    std::sort(sc.edge_lines.begin(), sc.edge_lines.end());
    sc.edge_lines.erase(std::unique(sc.edge_lines.begin(), sc.edge_lines.end()), sc.edge_lines.end());
    for (std::size_t i = 1; i < sc.edge_lines.size(); ++i)
      if (sc.edge_lines[i].first == sc.edge_lines[i - 1].first) return false;
  }
  return true;
}

// ------------------------------------------------------------------------------ lines

void Journal::ensure_line_index() {
  if (line_index_built_) return;
  line_index_.clear();
  for (std::size_t i = 0; i < mesh_.line_capacity(); ++i) {
    const Line l(static_cast<std::uint32_t>(i));
    if (mesh_.is_deleted(l)) continue;
    auto [a, b] = mesh_.line_nodes(l);
    line_index_.emplace(a.idx(), l.idx());
    if (b != a) line_index_.emplace(b.idx(), l.idx());
  }
  line_index_built_ = true;
}

void Journal::index_line(Line l, bool add) {
  if (!line_index_built_) return;
  auto [a, b] = mesh_.line_nodes(l);
  for (Node v : {a, b}) {
    auto range = line_index_.equal_range(v.idx());
    bool present = false;
    for (auto it = range.first; it != range.second; ++it) {
      if (it->second == l.idx()) {
        present = true;
        if (!add) {
          line_index_.erase(it);
          break;
        }
      }
    }
    if (add && !present) line_index_.emplace(v.idx(), l.idx());
    if (a == b) break;
  }
}

std::vector<Line> Journal::lines_at(Node v) {
  ensure_line_index();
  std::vector<Line> out;
  auto range = line_index_.equal_range(v.idx());
  for (auto it = range.first; it != range.second; ++it)
    if (!mesh_.is_deleted(Line(it->second))) out.push_back(Line(it->second));
  std::sort(out.begin(), out.end());
  return out;
}

void Journal::lines_at(Node v, std::vector<Line>& out) const {
  assert(line_index_built_);
  auto range = line_index_.equal_range(v.idx());
  for (auto it = range.first; it != range.second; ++it)
    if (!mesh_.is_deleted(Line(it->second))) out.push_back(Line(it->second));
}

// ------------------------------------------------------------------------------ edits

Node Journal::add_node(const Vec3& p, const NodeClass& c) {
  EditRecord r(EditRecord::Kind::add_node);
  r.record_high_water(mesh_.max_node_tag(), mesh_.max_element_tag());
  const Node v = mesh_.raw_add_node(p, mesh_.max_node_tag() + 1, c);
  r.index = v.idx();
  records_.push_back(r);
  captured_.insert(v.idx());
  touched_nodes_.push_back(v);
  return v;
}

void Journal::delete_node(Node v) {
  capture(v);
  EditRecord r(EditRecord::Kind::delete_node);
  r.index = v.idx();
  records_.push_back(r);
  mesh_.raw_set_node_deleted(v, true);
}

void Journal::move_node(Node v, const Vec3& p) {
  capture(v);
  EditRecord r(EditRecord::Kind::move_node);
  r.index = v.idx();
  r.record_pos(mesh_.position(v));
  records_.push_back(r);
  mesh_.raw_set_position(v, p);
}

void Journal::set_class(Node v, const NodeClass& c) {
  EditRecord r(EditRecord::Kind::set_class);
  r.index = v.idx();
  r.record_cls(mesh_.classification(v));
  records_.push_back(r);
  mesh_.raw_set_class(v, c);
}

Quad Journal::add_quad(const std::array<Node, 4>& corners, int surface) {
  for (Node c : corners) capture(c);
  EditRecord r(EditRecord::Kind::add_quad);
  r.record_high_water(mesh_.max_node_tag(), mesh_.max_element_tag());
  const Quad q = mesh_.raw_add_quad(corners, surface, mesh_.max_element_tag() + 1);
  r.index = q.idx();
  records_.push_back(r);
  touch_quad(q);
  return q;
}

void Journal::delete_quad(Quad q) {
  capture_quad(q);
  EditRecord r(EditRecord::Kind::delete_quad);
  r.index = q.idx();
  records_.push_back(r);
  mesh_.raw_set_quad_deleted(q, true);
}

void Journal::set_corners(Quad q, const std::array<Node, 4>& corners) {
  capture_quad(q);
  for (Node c : corners) capture(c);
  EditRecord r(EditRecord::Kind::set_corners);
  r.index = q.idx();
  r.record_corners(mesh_.corners(q));
  records_.push_back(r);
  mesh_.raw_set_corners(q, corners);
}

Line Journal::add_line(Node a, Node b, int curve) {
  EditRecord r(EditRecord::Kind::add_line);
  r.record_high_water(mesh_.max_node_tag(), mesh_.max_element_tag());
  const Line l = mesh_.raw_add_line(a, b, curve, mesh_.max_element_tag() + 1);
  r.index = l.idx();
  records_.push_back(r);
  index_line(l, true);
  capture(a);
  capture(b);
  return l;
}

void Journal::delete_line(Line l) {
  EditRecord r(EditRecord::Kind::delete_line);
  r.index = l.idx();
  records_.push_back(r);
  index_line(l, false);
  mesh_.raw_set_line_deleted(l, true);
}

void Journal::set_line_nodes(Line l, Node a, Node b) {
  EditRecord r(EditRecord::Kind::set_line_nodes);
  r.index = l.idx();
  r.record_line(mesh_.line_nodes(l));
  records_.push_back(r);
  index_line(l, false);
  mesh_.raw_set_line_nodes(l, a, b);
  index_line(l, true);
  capture(a);
  capture(b);
}

// ------------------------------------------------------------------------------ undo

void Journal::apply_inverse(const EditRecord& r) {
  QuadMesh& m = mesh_;
  switch (r.kind) {
    case EditRecord::Kind::add_node:
      assert(r.index + 1 == m.node_capacity());
      m.raw_pop_node();
      m.raw_set_high_water(r.high_water_node(), r.high_water_element());
      break;
    case EditRecord::Kind::delete_node:
      m.raw_set_node_deleted(Node(r.index), false);
      captured_.insert(r.index);
      touched_nodes_.push_back(Node(r.index));
      break;
    case EditRecord::Kind::move_node:
      capture(Node(r.index));
      m.raw_set_position(Node(r.index), r.pos());
      break;
    case EditRecord::Kind::set_class:
      m.raw_set_class(Node(r.index), r.cls());
      break;
    case EditRecord::Kind::add_quad:
      assert(r.index + 1 == m.quad_capacity());
      capture_quad(Quad(r.index));
      m.raw_pop_quad();
      m.raw_set_high_water(r.high_water_node(), r.high_water_element());
      break;
    case EditRecord::Kind::delete_quad:
      capture_quad(Quad(r.index));
      m.raw_set_quad_deleted(Quad(r.index), false);
      break;
    case EditRecord::Kind::set_corners:
      capture_quad(Quad(r.index));
      for (Node c : r.corners()) capture(c);
      m.raw_set_corners(Quad(r.index), r.corners());
      break;
    case EditRecord::Kind::add_line:
      assert(r.index + 1 == m.line_capacity());
      index_line(Line(r.index), false);
      m.raw_pop_line();
      m.raw_set_high_water(r.high_water_node(), r.high_water_element());
      break;
    case EditRecord::Kind::delete_line:
      m.raw_set_line_deleted(Line(r.index), false);
      index_line(Line(r.index), true);
      break;
    case EditRecord::Kind::set_line_nodes:
      index_line(Line(r.index), false);
      m.raw_set_line_nodes(Line(r.index), r.line()[0], r.line()[1]);
      index_line(Line(r.index), true);
      break;
  }
}

void Journal::undo_to(std::size_t mark) {
  assert(!in_transaction_);
  assert(mark <= records_.size());
  end_batch();
  while (records_.size() > mark) {
    apply_inverse(records_.back());
    records_.pop_back();
  }
  relink_batch();
  end_batch();
}

void Journal::clear() {
  records_.clear();
}

// ------------------------------------------------------------------------------ transactions

Transaction::Transaction(Journal& j) : j_(j), start_(j.mark()) {
  assert(!j.in_transaction_);
  j_.end_batch();
  j_.in_transaction_ = true;
}

Transaction::~Transaction() {
  if (open_) rollback();
}

bool Transaction::commit(const CommitCheck& check) {
  if (!open_) return false;
  const bool ok = j_.relink_batch() && j_.check_batch(check);
  if (!ok) {
    rollback();
    return false;
  }
  j_.end_batch();
  j_.in_transaction_ = false;
  open_ = false;
  return true;
}

void Transaction::rollback() {
  if (!open_) return;
  // The batch already holds every quad whose connectivity the edits changed; undoing them changes
  // the same quads back, so no fans are captured from the (possibly inconsistent) current state.
  QuadMesh& m = j_.mesh_;
  while (j_.records_.size() > start_) {
    const EditRecord r = j_.records_.back();
    j_.records_.pop_back();
    switch (r.kind) {
      case EditRecord::Kind::add_node:
        m.raw_pop_node();
        m.raw_set_high_water(r.high_water_node(), r.high_water_element());
        break;
      case EditRecord::Kind::delete_node:
        m.raw_set_node_deleted(Node(r.index), false);
        break;
      case EditRecord::Kind::move_node:
        m.raw_set_position(Node(r.index), r.pos());
        break;
      case EditRecord::Kind::set_class:
        m.raw_set_class(Node(r.index), r.cls());
        break;
      case EditRecord::Kind::add_quad:
        m.raw_pop_quad();
        m.raw_set_high_water(r.high_water_node(), r.high_water_element());
        break;
      case EditRecord::Kind::delete_quad:
        m.raw_set_quad_deleted(Quad(r.index), false);
        break;
      case EditRecord::Kind::set_corners:
        m.raw_set_corners(Quad(r.index), r.corners());
        break;
      case EditRecord::Kind::add_line:
        j_.index_line(Line(r.index), false);
        m.raw_pop_line();
        m.raw_set_high_water(r.high_water_node(), r.high_water_element());
        break;
      case EditRecord::Kind::delete_line:
        m.raw_set_line_deleted(Line(r.index), false);
        j_.index_line(Line(r.index), true);
        break;
      case EditRecord::Kind::set_line_nodes:
        j_.index_line(Line(r.index), false);
        m.raw_set_line_nodes(Line(r.index), r.line()[0], r.line()[1]);
        j_.index_line(Line(r.index), true);
        break;
    }
  }
  j_.relink_batch();
  j_.end_batch();
  j_.in_transaction_ = false;
  open_ = false;
}

}  // namespace quadlasso
