#include "quadlasso/history/qlog.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include <fmt/format.h>

#include "quadlasso/core/errors.h"
#include "quadlasso/fields/transfer.h"
#include "quadlasso/history/tag_state.h"
#include "quadlasso/io/msh_reader.h"
#include "quadlasso/io/msh_writer.h"

namespace quadlasso {

// ================================================================================== SHA-256

namespace {

class Sha256 {
 public:
  void update(std::string_view data) {
    for (unsigned char c : data) {
      block_[fill_++] = c;
      if (fill_ == 64) {
        compress();
        fill_ = 0;
      }
    }
    length_ += data.size();
  }

  std::string hex() {
    const std::uint64_t bits = length_ * 8;
    block_[fill_++] = 0x80;
    if (fill_ > 56) {
      while (fill_ < 64) block_[fill_++] = 0;
      compress();
      fill_ = 0;
    }
    while (fill_ < 56) block_[fill_++] = 0;
    for (int i = 7; i >= 0; --i) block_[fill_++] = static_cast<unsigned char>(bits >> (8 * i));
    compress();
    std::string out;
    out.reserve(64);
    for (std::uint32_t w : h_) out += fmt::format("{:08x}", w);
    return out;
  }

 private:
  static std::uint32_t rotr(std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }

  void compress() {
    static constexpr std::uint32_t k[64] = {
        0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5,
        0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174,
        0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa, 0x5cb0a9dc, 0x76f988da,
        0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967,
        0x27b70a85, 0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85,
        0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070,
        0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
        0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};
    std::uint32_t w[64];
    for (int i = 0; i < 16; ++i)
      w[i] = static_cast<std::uint32_t>(block_[4 * i]) << 24 | static_cast<std::uint32_t>(block_[4 * i + 1]) << 16 |
             static_cast<std::uint32_t>(block_[4 * i + 2]) << 8 | static_cast<std::uint32_t>(block_[4 * i + 3]);
    for (int i = 16; i < 64; ++i) {
      const std::uint32_t s0 = rotr(w[i - 15], 7) ^ rotr(w[i - 15], 18) ^ (w[i - 15] >> 3);
      const std::uint32_t s1 = rotr(w[i - 2], 17) ^ rotr(w[i - 2], 19) ^ (w[i - 2] >> 10);
      w[i] = w[i - 16] + s0 + w[i - 7] + s1;
    }
    std::uint32_t a = h_[0], b = h_[1], c = h_[2], d = h_[3], e = h_[4], f = h_[5], g = h_[6], h = h_[7];
    for (int i = 0; i < 64; ++i) {
      const std::uint32_t t1 = h + (rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25)) + ((e & f) ^ (~e & g)) + k[i] + w[i];
      const std::uint32_t t2 = (rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22)) + ((a & b) ^ (a & c) ^ (b & c));
      h = g;
      g = f;
      f = e;
      e = d + t1;
      d = c;
      c = b;
      b = a;
      a = t1 + t2;
    }
    h_[0] += a;
    h_[1] += b;
    h_[2] += c;
    h_[3] += d;
    h_[4] += e;
    h_[5] += f;
    h_[6] += g;
    h_[7] += h;
  }

  std::uint32_t h_[8] = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  unsigned char block_[64] = {};
  std::size_t fill_ = 0;
  std::uint64_t length_ = 0;
};

}  // namespace

std::string sha256_hex(std::string_view bytes) {
  Sha256 s;
  s.update(bytes);
  return s.hex();
}

// The digest of the text format_document(doc, 4, false) writes, hashed as it is made: a large
// mesh's text is never held (on the 1M bench square it was a string of 200 MB, made for every
// fingerprint a log takes).
std::string fingerprint(const MshDocument& doc) {
  Sha256 s;
  stream_document(doc, [&s](std::string_view text) { s.update(text); }, 4, false);
  return s.hex();
}

std::string view_digest(const MshView& v) {
  Sha256 s;
  std::string line = fmt::format("{} {}\n", static_cast<int>(v.kind), v.components);
  s.update(line);
  const std::size_t comp = v.components > 0 ? static_cast<std::size_t>(v.components) : 1;
  std::size_t at = 0;
  for (std::size_t i = 0; i < v.tags.size(); ++i) {
    std::size_t n = comp;
    if (v.kind == MshView::Kind::element_node_data) n *= i < v.nodes_per_element.size() ? static_cast<std::size_t>(std::max(0, v.nodes_per_element[i])) : 0;
    line = fmt::format("{} {}", v.tags[i], n);
    for (std::size_t k = 0; k < n && at + k < v.values.size(); ++k) {
      double x = v.values[at + k];
      std::uint64_t b;
      std::memcpy(&b, &x, sizeof b);
      fmt::format_to(std::back_inserter(line), " {:016x}", b);
    }
    line += '\n';
    s.update(line);
    at += n;
  }
  return s.hex();
}

// ================================================================================== states

namespace {

using detail::bits_of;
using detail::document_of;
using detail::frame_of;
using detail::from_bits;
using detail::same;
using detail::TagState;

constexpr double nan_value = std::numeric_limits<double>::quiet_NaN();

NodeClass canonical(NodeClass c, const std::set<int>& parametric) {
  if (c.dim != GeomDim::curve || !parametric.count(c.entity)) c.u = nan_value;
  return c;
}

// The mesh in memory, by index, replayed backwards through the journal's records without
// touching the mesh itself (a copy of what `Journal::undo_to` does to the arrays). Tags, surfaces
// and curves never change for an index, so they are read from the mesh. Besides the arrays it
// keeps, per node, the quads that have it as a corner (for footprints), and per curve the frame
// declares parametric, how many live nodes on it have no parameter (a file writes a curve's
// parameters only when none is missing, as `to_msh` decides).
class IndexState {
 public:
  IndexState(const QuadMesh& m, const LogFrame& frame) : m_(m) {
    n_nodes_ = m.node_capacity();
    pos_.resize(n_nodes_);
    cls_.resize(n_nodes_);
    node_deleted_.resize(n_nodes_);
    for (std::size_t i = 0; i < n_nodes_; ++i) {
      const Node v(static_cast<std::uint32_t>(i));
      pos_[i] = m.position(v);
      cls_[i] = m.classification(v);
      node_deleted_[i] = m.is_deleted(v);
    }
    n_quads_ = m.quad_capacity();
    corners_.resize(n_quads_);
    quad_deleted_.resize(n_quads_);
    quads_at_.resize(n_nodes_);
    for (std::size_t i = 0; i < n_quads_; ++i) {
      const Quad q(static_cast<std::uint32_t>(i));
      corners_[i] = m.corners(q);
      quad_deleted_[i] = m.is_deleted(q);
      link(i);
    }
    n_lines_ = m.line_capacity();
    line_nodes_.resize(n_lines_);
    line_deleted_.resize(n_lines_);
    for (std::size_t i = 0; i < n_lines_; ++i) {
      const Line l(static_cast<std::uint32_t>(i));
      line_nodes_[i] = m.line_nodes(l);
      line_deleted_[i] = m.is_deleted(l);
    }
    node_tags_ = m.max_node_tag();
    element_tags_ = m.max_element_tag();
    for (const auto& [dim, tag] : frame.parametric_entities)
      if (dim == 1) missing_[tag] = 0;
    for (std::size_t i = 0; i < n_nodes_; ++i) track(i, +1);
  }

  void undo(const EditRecord& r) {
    const std::size_t i = r.index;
    auto bad = [&](std::size_t n) {
      if (i >= n) throw Error(ExitCode::internal, fmt::format("journal record for index {} beyond the mesh ({})", i, n));
    };
    switch (r.kind) {
      case EditRecord::Kind::add_node:
        if (i + 1 != n_nodes_) throw Error(ExitCode::internal, "journal: an added node is not the last one");
        track(i, -1);
        n_nodes_ = i;
        set_tags(r);
        break;
      case EditRecord::Kind::delete_node:
        bad(n_nodes_);
        node_deleted_[i] = 0;
        track(i, +1);
        break;
      case EditRecord::Kind::move_node: bad(n_nodes_); pos_[i] = r.pos(); break;
      case EditRecord::Kind::set_class:
        bad(n_nodes_);
        track(i, -1);
        cls_[i] = r.cls();
        track(i, +1);
        break;
      case EditRecord::Kind::add_quad:
        if (i + 1 != n_quads_) throw Error(ExitCode::internal, "journal: an added quad is not the last one");
        unlink(i);
        n_quads_ = i;
        set_tags(r);
        break;
      case EditRecord::Kind::delete_quad: bad(n_quads_); quad_deleted_[i] = 0; break;
      case EditRecord::Kind::set_corners:
        bad(n_quads_);
        unlink(i);
        corners_[i] = r.corners();
        link(i);
        break;
      case EditRecord::Kind::add_line:
        if (i + 1 != n_lines_) throw Error(ExitCode::internal, "journal: an added line is not the last one");
        n_lines_ = i;
        set_tags(r);
        break;
      case EditRecord::Kind::delete_line: bad(n_lines_); line_deleted_[i] = 0; break;
      case EditRecord::Kind::set_line_nodes: bad(n_lines_); line_nodes_[i] = r.line(); break;
    }
  }

  bool node_live(std::size_t i) const { return i < n_nodes_ && !node_deleted_[i]; }
  bool quad_live(std::size_t i) const { return i < n_quads_ && !quad_deleted_[i]; }
  bool line_live(std::size_t i) const { return i < n_lines_ && !line_deleted_[i]; }

  std::size_t node_tag(std::size_t i) const { return m_.tag(Node(static_cast<std::uint32_t>(i))); }
  std::size_t quad_tag(std::size_t i) const { return m_.tag(Quad(static_cast<std::uint32_t>(i))); }
  std::size_t line_tag(std::size_t i) const { return m_.tag(Line(static_cast<std::uint32_t>(i))); }
  const NodeClass& raw_class(std::size_t i) const { return cls_[i]; }

  //! Curves a file of this state writes with parameters.
  std::set<int> parametric() const {
    std::set<int> ok;
    for (const auto& [curve, missing] : missing_)
      if (missing == 0) ok.insert(curve);
    return ok;
  }

  std::optional<LoggedNode> node(std::size_t i, const std::set<int>& parametric) const {
    if (!node_live(i)) return std::nullopt;
    return LoggedNode{pos_[i], canonical(cls_[i], parametric)};
  }
  std::optional<LoggedQuad> quad(std::size_t i) const {
    if (!quad_live(i)) return std::nullopt;
    LoggedQuad q;
    q.surface = m_.surface(Quad(static_cast<std::uint32_t>(i)));
    const std::array<Node, 4> c = file_corners(i);
    for (int k = 0; k < 4; ++k) q.nodes[static_cast<std::size_t>(k)] = node_tag(c[static_cast<std::size_t>(k)].idx());
    return q;
  }
  std::optional<LoggedLine> line(std::size_t i) const {
    if (!line_live(i)) return std::nullopt;
    LoggedLine l;
    l.curve = m_.curve(Line(static_cast<std::uint32_t>(i)));
    l.nodes = {node_tag(line_nodes_[i][0].idx()), node_tag(line_nodes_[i][1].idx())};
    return l;
  }
  //! Corner and end node indices, in the current state (for footprints).
  const std::array<Node, 4>& corner_indices(std::size_t i) const { return corners_[i]; }
  const std::array<Node, 2>& line_indices(std::size_t i) const { return line_nodes_[i]; }
  //! Live quads with node `i` as a corner.
  template <class F>
  void for_each_live_quad_at(std::size_t i, F f) const {
    if (i >= quads_at_.size()) return;
    for (std::uint32_t q : quads_at_[i])
      if (quad_live(q)) f(static_cast<std::size_t>(q));
  }

  std::size_t node_count() const { return n_nodes_; }
  std::size_t node_tags() const { return node_tags_; }
  std::size_t element_tags() const { return element_tags_; }

  //! The state as a mesh with nodes, quads and lines only (for writing).
  QuadMesh build() const {
    QuadMesh out;
    std::vector<Node> to(n_nodes_);
    for (std::size_t i = 0; i < n_nodes_; ++i)
      if (!node_deleted_[i]) to[i] = out.add_node(pos_[i], node_tag(i), cls_[i]);
    for (std::size_t i = 0; i < n_quads_; ++i) {
      if (quad_deleted_[i]) continue;
      std::array<Node, 4> c = file_corners(i);
      for (Node& v : c) v = to[v.idx()];
      out.add_quad(c, m_.surface(Quad(static_cast<std::uint32_t>(i))), quad_tag(i));
    }
    for (std::size_t i = 0; i < n_lines_; ++i)
      if (!line_deleted_[i])
        out.add_line(to[line_nodes_[i][0].idx()], to[line_nodes_[i][1].idx()], m_.curve(Line(static_cast<std::uint32_t>(i))),
                     line_tag(i));
    out.raw_set_high_water(node_tags_, element_tags_);
    return out;
  }

 private:
  void set_tags(const EditRecord& r) {
    node_tags_ = r.high_water_node();
    element_tags_ = r.high_water_element();
  }
  std::array<Node, 4> file_corners(std::size_t i) const {
    const std::array<Node, 4>& c = corners_[i];
    if (m_.surface_info(m_.surface(Quad(static_cast<std::uint32_t>(i)))).flipped) return {c[0], c[3], c[2], c[1]};
    return c;
  }
  void link(std::size_t q) {
    for (Node v : corners_[q])
      if (v.idx() < quads_at_.size()) quads_at_[v.idx()].push_back(static_cast<std::uint32_t>(q));
  }
  void unlink(std::size_t q) {
    for (Node v : corners_[q]) {
      if (v.idx() >= quads_at_.size()) continue;
      auto& at = quads_at_[v.idx()];
      auto it = std::find(at.begin(), at.end(), static_cast<std::uint32_t>(q));
      if (it != at.end()) {
        *it = at.back();
        at.pop_back();
      }
    }
  }
  // Counts node i (if live and on a declared curve without a parameter) in or out.
  void track(std::size_t i, int sign) {
    if (missing_.empty() || !node_live(i)) return;
    const NodeClass& c = cls_[i];
    if (c.dim != GeomDim::curve || !std::isnan(c.u)) return;
    auto it = missing_.find(c.entity);
    if (it != missing_.end()) it->second += sign;
  }

  const QuadMesh& m_;
  std::size_t n_nodes_ = 0, n_quads_ = 0, n_lines_ = 0;
  std::vector<Vec3> pos_;
  std::vector<NodeClass> cls_;
  std::vector<std::uint8_t> node_deleted_;
  std::vector<std::array<Node, 4>> corners_;
  std::vector<std::uint8_t> quad_deleted_;
  std::vector<std::vector<std::uint32_t>> quads_at_;
  std::vector<std::array<Node, 2>> line_nodes_;
  std::vector<std::uint8_t> line_deleted_;
  std::size_t node_tags_ = 0, element_tags_ = 0;
  std::map<int, long> missing_;
};

template <class T>
void sort_changes(std::vector<LogChange<T>>& v) {
  std::sort(v.begin(), v.end(), [](const LogChange<T>& a, const LogChange<T>& b) { return a.tag < b.tag; });
}

// Checks the log against the coarsened file as read back: undone pass by pass, every state must
// have the fingerprint the run recorded. Throws with `what` naming the failing pass.
void verify_chain(const MshDocument& back, const QLog& log) {
  TagState st(back.mesh);
  for (std::size_t p = log.passes.size(); p-- > 0;) {
    st.undo(log.passes[p], "the new log", "the coarsened mesh");
    const std::string fp = fingerprint(document_of(log.frame, st.build("the new log")));
    if (fp != log.passes[p].before)
      throw Error(ExitCode::internal,
                  fmt::format("the coarsening log would not restore the mesh before pass {} exactly; no log written", p + 1));
  }
}

// Union-find over the entities of one group (keys: kind and index).
class Parts {
 public:
  int id(int kind, std::size_t index) {
    const std::uint64_t key = (static_cast<std::uint64_t>(kind) << 40) | index;
    auto [it, fresh] = ids_.emplace(key, static_cast<int>(parent_.size()));
    if (fresh) parent_.push_back(it->second);
    return it->second;
  }
  int root(int x) {
    while (parent_[static_cast<std::size_t>(x)] != x) {
      parent_[static_cast<std::size_t>(x)] = parent_[static_cast<std::size_t>(parent_[static_cast<std::size_t>(x)])];
      x = parent_[static_cast<std::size_t>(x)];
    }
    return x;
  }
  void join(int a, int b) {
    a = root(a);
    b = root(b);
    if (a != b) parent_[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
  }

 private:
  std::unordered_map<std::uint64_t, int> ids_;
  std::vector<int> parent_;
};

enum EntityKind : int { node_kind = 0, quad_kind = 1, line_kind = 2 };

// The net change of the journal records [s, e), the state `st` being the state after them; on
// return `st` is the state before them. The change is split into its independent parts (changes
// that share no node, quad or line element, nor a node among the corners of a quad or the ends
// of a line element either changes), appended to `out` in a fixed order (by their first entity:
// nodes, quads, lines, by tag).
void record_group(IndexState& st, const EditRecords& records, std::size_t s, std::size_t e,
                  std::vector<LogGroup>& out) {
  std::set<std::size_t> tn, tq, tl;  // touched indices
  for (std::size_t r = s; r < e; ++r) {
    const EditRecord& rec = records[r];
    switch (rec.kind) {
      case EditRecord::Kind::add_node:
      case EditRecord::Kind::delete_node:
      case EditRecord::Kind::move_node:
      case EditRecord::Kind::set_class: tn.insert(rec.index); break;
      case EditRecord::Kind::add_quad:
      case EditRecord::Kind::delete_quad:
      case EditRecord::Kind::set_corners: tq.insert(rec.index); break;
      case EditRecord::Kind::add_line:
      case EditRecord::Kind::delete_line:
      case EditRecord::Kind::set_line_nodes: tl.insert(rec.index); break;
    }
  }
  if (tn.empty() && tq.empty() && tl.empty()) return;

  const std::set<int> par_after = st.parametric();
  std::map<std::size_t, std::optional<LoggedNode>> node_after;
  std::map<std::size_t, std::optional<LoggedQuad>> quad_after;
  std::map<std::size_t, std::optional<LoggedLine>> line_after;
  std::map<std::size_t, std::array<Node, 4>> corners_after;
  std::map<std::size_t, std::array<Node, 2>> ends_after;
  std::map<std::size_t, std::vector<std::size_t>> quads_at;  // live quads at each touched node
  for (std::size_t i : tn) {
    node_after[i] = st.node(i, par_after);
    std::vector<std::size_t>& at = quads_at[i];
    st.for_each_live_quad_at(i, [&](std::size_t q) { at.push_back(q); });
  }
  for (std::size_t i : tq) {
    quad_after[i] = st.quad(i);
    corners_after[i] = st.corner_indices(i);
  }
  for (std::size_t i : tl) {
    line_after[i] = st.line(i);
    ends_after[i] = st.line_indices(i);
  }
  for (std::size_t r = e; r-- > s;) st.undo(records[r]);
  const std::set<int> par_before = st.parametric();

  // A curve that stops (or starts) being written with parameters changes every node on it, and
  // the change is one: the file writes the curve's parameters only when every node has one.
  const bool flip = par_before != par_after;
  if (flip) {
    std::set<int> flipped;
    std::set_symmetric_difference(par_before.begin(), par_before.end(), par_after.begin(), par_after.end(),
                                  std::inserter(flipped, flipped.end()));
    for (std::size_t i = 0; i < st.node_count(); ++i) {
      const NodeClass& c = st.raw_class(i);
      if (tn.count(i) || c.dim != GeomDim::curve || !flipped.count(c.entity)) continue;
      if (!st.node_live(i)) continue;
      tn.insert(i);
      node_after[i] = st.node(i, par_after);  // untouched: only its parameter's fate changes
    }
  }

  // Every list at most as long as the entities touched, reserved so (a pass's big cluster makes
  // groups of hundreds of thousands of changes: grown by doubling, they held up to twice that).
  std::vector<LogChange<LoggedNode>> nodes;
  std::vector<std::size_t> node_index;
  std::vector<LogChange<LoggedQuad>> quads;
  std::vector<std::size_t> quad_index;
  std::vector<LogChange<LoggedLine>> lines;
  std::vector<std::size_t> line_index;
  nodes.reserve(tn.size());
  node_index.reserve(tn.size());
  quads.reserve(tq.size());
  quad_index.reserve(tq.size());
  lines.reserve(tl.size());
  line_index.reserve(tl.size());
  for (std::size_t i : tn) {
    LogChange<LoggedNode> c;
    c.tag = st.node_tag(i);
    c.before = st.node(i, par_before);
    c.after = node_after[i];
    if (same(c.before, c.after)) continue;
    nodes.push_back(c);
    node_index.push_back(i);
  }
  std::set<std::size_t> changed_quads;
  for (std::size_t i : tq) {
    LogChange<LoggedQuad> c;
    c.tag = st.quad_tag(i);
    c.before = st.quad(i);
    c.after = quad_after[i];
    if (same(c.before, c.after)) continue;
    quads.push_back(c);
    quad_index.push_back(i);
    changed_quads.insert(i);
  }
  for (std::size_t i : tl) {
    LogChange<LoggedLine> c;
    c.tag = st.line_tag(i);
    c.before = st.line(i);
    c.after = line_after[i];
    if (same(c.before, c.after)) continue;
    lines.push_back(c);
    line_index.push_back(i);
  }
  if (nodes.empty() && quads.empty() && lines.empty()) return;

  // Parts: a changed quad or line element joins its corners or ends, before and after. A changed
  // node's footprint is the unchanged quads around it; it does not join them (two parts may move
  // corners of one quad: a region restore checks such quads when it undoes one part of the two).
  Parts parts;
  std::vector<std::vector<std::size_t>> footprint(nodes.size());
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    parts.id(node_kind, node_index[k]);
    auto it = quads_at.find(node_index[k]);
    if (it == quads_at.end()) continue;  // a node of a flipped curve: its position does not change
    for (std::size_t q : it->second)
      if (!changed_quads.count(q)) footprint[k].push_back(q);
  }
  for (std::size_t k = 0; k < quads.size(); ++k) {
    const std::size_t i = quad_index[k];
    const int me = parts.id(quad_kind, i);
    for (Node v : corners_after[i]) parts.join(me, parts.id(node_kind, v.idx()));
    for (Node v : st.corner_indices(i)) parts.join(me, parts.id(node_kind, v.idx()));
  }
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const std::size_t i = line_index[k];
    const int me = parts.id(line_kind, i);
    for (Node v : ends_after[i]) parts.join(me, parts.id(node_kind, v.idx()));
    for (Node v : st.line_indices(i)) parts.join(me, parts.id(node_kind, v.idx()));
  }
  if (flip) {
    // One part: the parameters of a curve come and go together.
    int first = -1;
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      const int me = parts.id(node_kind, node_index[k]);
      if (first < 0) first = me;
      else parts.join(first, me);
    }
    for (std::size_t k = 0; k < quads.size(); ++k) parts.join(first < 0 ? (first = parts.id(quad_kind, quad_index[k])) : first, parts.id(quad_kind, quad_index[k]));
    for (std::size_t k = 0; k < lines.size(); ++k) parts.join(first < 0 ? (first = parts.id(line_kind, line_index[k])) : first, parts.id(line_kind, line_index[k]));
  }

  // Parts in a fixed order: the order their first change has in (nodes, quads, lines) by tag.
  struct Entry {
    int kind;
    std::size_t tag, k;
  };
  std::vector<Entry> entries;
  for (std::size_t k = 0; k < nodes.size(); ++k) entries.push_back({node_kind, nodes[k].tag, k});
  for (std::size_t k = 0; k < quads.size(); ++k) entries.push_back({quad_kind, quads[k].tag, k});
  for (std::size_t k = 0; k < lines.size(); ++k) entries.push_back({line_kind, lines[k].tag, k});
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.kind != b.kind ? a.kind < b.kind : a.tag < b.tag;
  });
  std::map<int, std::size_t> part_of_root;  // root -> index in out
  const std::size_t first_out = out.size();
  // Each entry's group, and each new group's list lengths (nodes, quads, lines, footprint), so
  // that its lists are filled at their exact lengths.
  std::vector<std::size_t> group_of(entries.size());
  std::vector<std::array<std::size_t, 4>> sizes;
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const Entry& en = entries[k];
    const std::size_t index = en.kind == node_kind ? node_index[en.k] : en.kind == quad_kind ? quad_index[en.k] : line_index[en.k];
    const int r = parts.root(parts.id(en.kind, index));
    auto [it, fresh] = part_of_root.emplace(r, out.size());
    if (fresh) {
      out.emplace_back();
      sizes.push_back({0, 0, 0, 0});
    }
    group_of[k] = it->second;
    auto& z = sizes[it->second - first_out];
    if (en.kind == node_kind) {
      ++z[0];
      z[3] += footprint[en.k].size();
    } else {
      ++z[en.kind == quad_kind ? 1 : 2];
    }
  }
  for (std::size_t g = 0; g < sizes.size(); ++g) {
    out[first_out + g].nodes.reserve(sizes[g][0]);
    out[first_out + g].quads.reserve(sizes[g][1]);
    out[first_out + g].lines.reserve(sizes[g][2]);
    out[first_out + g].footprint.reserve(sizes[g][3]);
  }
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const Entry& en = entries[k];
    LogGroup& g = out[group_of[k]];
    if (en.kind == node_kind) {
      g.nodes.push_back(nodes[en.k]);
      for (std::size_t q : footprint[en.k]) g.footprint.push_back(st.quad_tag(q));
    } else if (en.kind == quad_kind) {
      g.quads.push_back(quads[en.k]);
    } else {
      g.lines.push_back(lines[en.k]);
    }
  }
  for (std::size_t k = first_out; k < out.size(); ++k) {
    std::vector<std::size_t>& f = out[k].footprint;
    std::sort(f.begin(), f.end());
    f.erase(std::unique(f.begin(), f.end()), f.end());
  }
}

}  // namespace

std::size_t group_count(const QLog& log) {
  std::size_t n = 0;
  for (const LogPass& p : log.passes) n += p.groups.size();
  return n;
}

// ================================================================================== recording

LogRecorder::LogRecorder(const MshDocument& doc, const Journal& journal)
    : start_(journal.mark()), original_(fingerprint(doc)), frame_(frame_of(doc)), views_(doc.views) {}

LogRecorder::LogRecorder(MshDocument& doc, const Journal& journal, const QLog& chain, const std::string& mesh_name,
                         const std::string& log_name)
    : start_(journal.mark()), views_(doc.views) {
  if (chain.version < 2)
    throw LogError(fmt::format("{} is a version {} log: it cannot be continued (restore {} with it first, or coarsen the "
                               "original again)",
                               log_name, chain.version, mesh_name));
  const std::optional<int> state = log_state(chain, fingerprint(doc));
  if (!state)
    throw LogError(fmt::format("{} does not belong to {}: the log's last mesh has fingerprint {}, {} has {}", log_name,
                               mesh_name, chain.undoes.substr(0, 16), mesh_name, fingerprint(doc).substr(0, 16)));
  chain_ = chain;
  chain_.passes.resize(static_cast<std::size_t>(*state));
  frame_ = chain.frame;
  original_ = *state == 0 ? chain.restores : chain_.passes.back().after;
  // The state the run starts from, in the chain's terms (its frame), must be the chain's.
  if (fingerprint(document_of(frame_, TagState(doc.mesh).build(log_name))) != original_)
    throw LogError(fmt::format("{} does not describe {} in the terms of its original (its frame): it cannot be continued",
                               log_name, mesh_name));
  std::size_t node_marks = doc.mesh.max_node_tag(), element_marks = doc.mesh.max_element_tag();
  for (const LogPass& p : chain_.passes) {
    node_marks = std::max({node_marks, p.node_tags_before, p.node_tags_after});
    element_marks = std::max({element_marks, p.element_tags_before, p.element_tags_after});
  }
  doc.mesh.raw_set_high_water(node_marks, element_marks);
}

QLog LogRecorder::finish(const MshDocument& doc, const Journal& journal, const std::vector<PassMark>& marks,
                         std::string_view written, int written_format) const {
  if (&journal.mesh() != &doc.mesh) throw Error(ExitCode::internal, "the log's journal does not edit the document's mesh");
  const EditRecords& records = journal.records();
  const std::size_t end = records.size();
  std::size_t previous = start_;
  for (std::size_t p = 0; p < marks.size(); ++p) {
    const PassMark& pm = marks[p];
    if (pm.journal_mark < previous || pm.journal_mark > end)
      throw Error(ExitCode::internal, "pass marks are not in journal order");
    previous = pm.journal_mark;
    const std::size_t pass_end = p + 1 < marks.size() ? marks[p + 1].journal_mark : end;
    std::size_t g_previous = pm.journal_mark;
    for (std::size_t g : pm.group_marks) {
      if (g < g_previous || g > pass_end) throw Error(ExitCode::internal, "group marks are not in journal order within their pass");
      g_previous = g;
    }
  }
  if (marks.empty() && end != start_) throw Error(ExitCode::internal, "the journal has edits outside any pass");

  QLog log = chain_;
  log.version = QLog::format_version;
  log.output_format = written_format;
  log.frame = frame_;
  const std::size_t earlier = log.passes.size();
  const std::size_t n_passes = marks.size();
  std::vector<LogPass> passes(n_passes);
  std::vector<std::string> fps(n_passes + 1);

  IndexState st(doc.mesh, frame_);
  fps[n_passes] = fingerprint(document_of(frame_, st.build()));
  for (std::size_t p = n_passes; p-- > 0;) {
    const std::size_t s = p == 0 ? start_ : marks[p].journal_mark;
    const std::size_t e = p + 1 < n_passes ? marks[p + 1].journal_mark : end;
    LogPass& lp = passes[p];
    lp.number = static_cast<int>(earlier + p + 1);
    lp.removed = marks[p].removed;
    lp.lassos = marks[p].lassos;
    lp.edge_swaps = marks[p].edge_swaps;
    lp.face_opens = marks[p].face_opens;
    lp.templates = marks[p].templates;
    lp.node_tags_after = st.node_tags();
    lp.element_tags_after = st.element_tags();
    // The pass's groups: from each group mark to the next; records before the first mark are a
    // group of their own.
    std::vector<std::size_t> bounds{s};
    for (std::size_t g : marks[p].group_marks)
      if (g > bounds.back() && g < e) bounds.push_back(g);
    std::vector<std::vector<LogGroup>> groups(bounds.size());
    for (std::size_t k = bounds.size(); k-- > 0;)
      record_group(st, records, bounds[k], k + 1 < bounds.size() ? bounds[k + 1] : e, groups[k]);
    for (auto& g : groups)
      for (LogGroup& part : g) lp.groups.push_back(std::move(part));
    lp.node_tags_before = st.node_tags();
    lp.element_tags_before = st.element_tags();
    fps[p] = fingerprint(document_of(frame_, st.build()));
  }
  if (fps[0] != original_)
    throw Error(ExitCode::internal, "the edit journal does not lead back to the input mesh; no log written");
  std::size_t number = group_count(log);
  for (std::size_t p = 0; p < n_passes; ++p) {
    passes[p].before = fps[p];
    passes[p].after = fps[p + 1];
    for (LogGroup& g : passes[p].groups) g.number = ++number;
    log.passes.push_back(std::move(passes[p]));
  }
  if (earlier == 0 && chain_.restores.empty()) log.restores = fps[0];

  // The file as it will be read back, and the whole log through its own text, checked end to end.
  const MshDocument back = to_document(parse_msh(written, "the coarsened mesh"), "the coarsened mesh");
  log.undoes = fingerprint(back);

  // Views: for each of the input's, the original values of what the new passes change, with the
  // chain's where its record of the view still holds, and the digest of the view as written.
  {
    detail::TouchedTags now, before;
    for (std::size_t p = earlier; p < log.passes.size(); ++p) now.add(log.passes[p]);
    for (std::size_t p = 0; p < earlier; ++p) before.add(log.passes[p]);
    std::vector<LogView> kept;
    for (std::size_t k = 0; k < views_.size(); ++k) {
      const MshView& v = views_[k];
      LogView r = detail::record_for(v);
      const LogView* old = detail::record_of(chain_.views, views_, k);
      const bool old_holds = old && old->digest == view_digest(v);
      if (old_holds) r.values = old->values;
      const std::size_t comp = v.components > 0 ? static_cast<std::size_t>(v.components) : 1;
      std::size_t at = 0;
      for (std::size_t i = 0; i < v.tags.size(); ++i) {
        std::size_t n = comp;
        if (v.kind == MshView::Kind::element_node_data)
          n *= i < v.nodes_per_element.size() ? static_cast<std::size_t>(std::max(0, v.nodes_per_element[i])) : 0;
        if (at + n > v.values.size()) break;
        const std::size_t tag = v.tags[i];
        if (now.has(v.kind, tag) && !before.has(v.kind, tag) && !r.values.count(tag))
          r.values.emplace(tag, std::vector<double>(v.values.begin() + static_cast<std::ptrdiff_t>(at),
                                                    v.values.begin() + static_cast<std::ptrdiff_t>(at + n)));
        at += n;
      }
      // The view as the coarsened file has it (the same one, carried over to the new mesh).
      for (std::size_t w = 0, ordinal = 0; w < back.views.size(); ++w) {
        if (!detail::same_view(r, back.views[w])) continue;
        std::size_t mine = 0;
        for (std::size_t i = 0; i < k; ++i) mine += detail::same_view(r, views_[i]);
        if (ordinal++ == mine) {
          r.digest = view_digest(back.views[w]);
          break;
        }
      }
      if (!r.digest.empty()) kept.push_back(std::move(r));
    }
    // Views the coarsened file has that the input did not: made for the coarsened mesh.
    std::vector<std::uint8_t> matched(back.views.size(), 0);
    for (std::size_t k = 0; k < views_.size(); ++k)
      for (std::size_t w = 0, ordinal = 0, mine = 0; w < back.views.size(); ++w) {
        if (w == 0)
          for (std::size_t i = 0; i < k; ++i) mine += detail::same_view(detail::record_for(views_[k]), views_[i]);
        if (!detail::same_view(detail::record_for(views_[k]), back.views[w])) continue;
        if (ordinal++ == mine) {
          matched[w] = 1;
          break;
        }
      }
    for (std::size_t w = 0; w < back.views.size(); ++w)
      if (!matched[w]) {
        LogView r = detail::record_for(back.views[w]);
        r.digest = view_digest(back.views[w]);
        r.made = true;
        kept.push_back(std::move(r));
      }
    log.views = std::move(kept);
  }
  const QLog reread = parse_log(format_log(log), "the new log");
  verify_chain(back, reread);
  if (!reread.passes.empty() && reread.passes.front().before != log.restores)
    throw Error(ExitCode::internal, "the chained log does not start from the mesh it restores; no log written");
  return log;
}

// ================================================================================== text

namespace {

using Out = std::string;

void put_hex64(Out& o, double v) { fmt::format_to(std::back_inserter(o), "{:016x}", bits_of(v)); }

// Names as one token: '=' then the bytes, with '%', space and non-printable bytes as %XX.
void put_name(Out& o, const std::string& s) {
  o += '=';
  for (unsigned char c : s) {
    if (c <= 0x20 || c >= 0x7f || c == '%') fmt::format_to(std::back_inserter(o), "%{:02x}", static_cast<unsigned>(c));
    else o += static_cast<char>(c);
  }
}

template <class T>
void put_list(Out& o, const std::vector<T>& v) {
  if (v.empty()) {
    o += '-';
    return;
  }
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) o += ',';
    fmt::format_to(std::back_inserter(o), "{}", v[i]);
  }
}

void put(Out& o, const std::optional<LoggedNode>& n) {
  if (!n) {
    o += '-';
    return;
  }
  put_hex64(o, n->pos.x());
  o += ',';
  put_hex64(o, n->pos.y());
  o += ',';
  put_hex64(o, n->pos.z());
  fmt::format_to(std::back_inserter(o), ",{},{}", static_cast<int>(n->cls.dim), n->cls.entity);
  if (!std::isnan(n->cls.u)) {
    o += ',';
    put_hex64(o, n->cls.u);
  }
}
void put(Out& o, const std::optional<LoggedQuad>& q) {
  if (!q) o += '-';
  else fmt::format_to(std::back_inserter(o), "{},{},{},{}", q->nodes[0], q->nodes[1], q->nodes[2], q->nodes[3]);
}
void put(Out& o, const std::optional<LoggedLine>& l) {
  if (!l) o += '-';
  else fmt::format_to(std::back_inserter(o), "{},{}", l->nodes[0], l->nodes[1]);
}

void put_changes(Out& o, const LogGroup& g) {
  for (const auto& c : g.nodes) {
    fmt::format_to(std::back_inserter(o), "N {} ", c.tag);
    put(o, c.before);
    o += ' ';
    put(o, c.after);
    o += '\n';
  }
  for (const auto& c : g.quads) {
    fmt::format_to(std::back_inserter(o), "Q {} {} ", c.tag, (c.before ? c.before : c.after)->surface);
    put(o, c.before);
    o += ' ';
    put(o, c.after);
    o += '\n';
  }
  for (const auto& c : g.lines) {
    fmt::format_to(std::back_inserter(o), "L {} {} ", c.tag, (c.before ? c.before : c.after)->curve);
    put(o, c.before);
    o += ' ';
    put(o, c.after);
    o += '\n';
  }
}

const char* format_name(int version) { return version == 2 ? "msh22" : "msh41"; }

const char* view_kind_name(MshView::Kind k) {
  switch (k) {
    case MshView::Kind::node_data: return "node";
    case MshView::Kind::element_data: return "element";
    case MshView::Kind::element_node_data: return "element-node";
  }
  return "node";
}

}  // namespace

std::string format_log(const QLog& log) {
  Out o;
  std::size_t estimate = 4096;
  for (const LogPass& p : log.passes)
    for (const LogGroup& g : p.groups) estimate += 130 * g.nodes.size() + 60 * (g.quads.size() + g.lines.size()) + 12 * g.footprint.size() + 60;
  o.reserve(estimate);
  fmt::format_to(std::back_inserter(o), "quadlasso-qlog {}\n", log.version == 1 || log.version == 2 ? log.version : QLog::format_version);
  fmt::format_to(std::back_inserter(o), "undoes {}\nrestores {}\npasses {}\noutput-format {}\n", log.undoes, log.restores,
                 log.passes.size(), format_name(log.output_format));

  const LogFrame& f = log.frame;
  o += "frame\n";
  fmt::format_to(std::back_inserter(o), "format {} {}\n", f.header.version_major, f.header.version_minor);
  for (const MshPhysicalName& p : f.header.physical_names) {
    fmt::format_to(std::back_inserter(o), "physical-name {} {} ", p.dim, p.tag);
    put_name(o, p.name);
    o += '\n';
  }
  for (const MshEntity& e : f.header.entities) {
    fmt::format_to(std::back_inserter(o), "entity {} {}", e.dim, e.tag);
    for (double b : e.box) {
      o += ' ';
      put_hex64(o, b);
    }
    o += ' ';
    put_list(o, e.physicals);
    o += ' ';
    put_list(o, e.bounding);
    o += '\n';
  }
  for (const auto& b : f.block_order) fmt::format_to(std::back_inserter(o), "block {} {} {}\n", b[0], b[1], b[2]);
  for (const auto& [dim, tag] : f.parametric_entities) fmt::format_to(std::back_inserter(o), "parametric {} {}\n", dim, tag);
  for (const auto& [curve, points] : f.curve_points) {
    fmt::format_to(std::back_inserter(o), "curve-points {} ", curve);
    put_list(o, points);
    o += '\n';
  }
  for (const MshPeriodic& pe : f.header.periodic) {
    fmt::format_to(std::back_inserter(o), "periodic {} {} {} ", pe.dim, pe.tag, pe.master);
    if (pe.affine.empty()) o += '-';
    for (std::size_t k = 0; k < pe.affine.size(); ++k) {
      if (k) o += ',';
      put_hex64(o, pe.affine[k]);
    }
    o += ' ';
    put_list(o, pe.nodes);
    o += '\n';
  }
  for (const MshElementBlock& b : f.verbatim_blocks) {
    fmt::format_to(std::back_inserter(o), "verbatim {} {} {} ", b.dim, b.tag, b.type);
    put_list(o, b.tags);
    o += ' ';
    put_list(o, b.nodes);
    o += '\n';
  }
  o += "end-frame\n";
  if (log.version != 1 && log.version != 2)
    for (const LogView& v : log.views) {
      fmt::format_to(std::back_inserter(o), "{} {} {} {} ", v.made ? "made-view" : "view", view_kind_name(v.kind), v.components,
                     v.time_step);
      put_name(o, v.name);
      if (v.made) {
        fmt::format_to(std::back_inserter(o), " {}\n", v.digest);
        continue;
      }
      fmt::format_to(std::back_inserter(o), " {} {}\n", v.digest, v.values.size());
      for (const auto& [tag, vals] : v.values) {
        fmt::format_to(std::back_inserter(o), "V {} ", tag);
        for (std::size_t i = 0; i < vals.size(); ++i) {
          if (i) o += ',';
          put_hex64(o, vals[i]);
        }
        o += '\n';
      }
      o += "end-view\n";
    }

  for (const LogPass& p : log.passes) {
    fmt::format_to(std::back_inserter(o), "pass {} {} {}\n", p.number, p.before, p.after);
    fmt::format_to(std::back_inserter(o), "tags {} {} {} {}\n", p.node_tags_before, p.element_tags_before, p.node_tags_after,
                   p.element_tags_after);
    fmt::format_to(std::back_inserter(o), "ops removed={} lassos={} edge-swaps={} face-opens={} templates={}\n", p.removed,
                   p.lassos, p.edge_swaps, p.face_opens, p.templates);
    if (log.version == 1) {
      // Version 1: the pass's one net change, without a group line or a footprint.
      std::size_t n = 0, q = 0, l = 0;
      for (const LogGroup& g : p.groups) {
        put_changes(o, g);
        n += g.nodes.size();
        q += g.quads.size();
        l += g.lines.size();
      }
      fmt::format_to(std::back_inserter(o), "end-pass {} {} {} {}\n", p.number, n, q, l);
      continue;
    }
    for (const LogGroup& g : p.groups) {
      fmt::format_to(std::back_inserter(o), "group {}\n", g.number);
      put_changes(o, g);
      o += "F ";
      put_list(o, g.footprint);
      o += '\n';
      fmt::format_to(std::back_inserter(o), "end-group {} {} {} {}\n", g.number, g.nodes.size(), g.quads.size(), g.lines.size());
    }
    fmt::format_to(std::back_inserter(o), "end-pass {} {}\n", p.number, p.groups.size());
  }
  o += "end\n";
  const std::string sum = sha256_hex(o);
  o += "sha256 ";
  o += sum;
  o += '\n';
  return o;
}

// ================================================================================== parsing

namespace {

constexpr std::string_view magic = "quadlasso-qlog ";

class Parser {
 public:
  Parser(std::string_view body, const std::string& name) : text_(body), name_(name) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw LogError(fmt::format("{} line {}: {}", name_, line_no_, what));
  }

  bool at_end() const { return pos_ >= text_.size(); }

  // The next line, split into space-separated tokens.
  const std::vector<std::string_view>& next() {
    if (at_end()) fail("unexpected end of the log");
    std::size_t e = text_.find('\n', pos_);
    if (e == std::string_view::npos) e = text_.size();
    line_ = text_.substr(pos_, e - pos_);
    pos_ = e + 1;
    ++line_no_;
    tokens_.clear();
    std::size_t s = 0;
    while (s <= line_.size()) {
      std::size_t t = line_.find(' ', s);
      if (t == std::string_view::npos) t = line_.size();
      tokens_.push_back(line_.substr(s, t - s));
      s = t + 1;
    }
    for (std::string_view t : tokens_)
      if (t.empty()) fail("empty field (two spaces in a row, or a space at an end of the line)");
    return tokens_;
  }
  std::string_view peek_keyword() const {
    if (at_end()) return {};
    std::size_t e = text_.find_first_of(" \n", pos_);
    if (e == std::string_view::npos) e = text_.size();
    return text_.substr(pos_, e - pos_);
  }

  void expect(const std::vector<std::string_view>& t, std::string_view keyword, std::size_t count) const {
    if (t[0] != keyword) fail(fmt::format("expected '{}', found '{}'", keyword, std::string(t[0].substr(0, 40))));
    if (t.size() != count) fail(fmt::format("'{}' takes {} fields, found {}", keyword, count - 1, t.size() - 1));
  }

  template <class Int>
  Int integer(std::string_view s, Int lo = std::numeric_limits<Int>::min(), Int hi = std::numeric_limits<Int>::max()) const {
    Int v{};
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size() || (s.size() > 1 && s[0] == '0') || (s.size() > 1 && s[0] == '-' && s[1] == '0'))
      fail(fmt::format("'{}' is not an integer", std::string(s.substr(0, 40))));
    if (v < lo || v > hi) fail(fmt::format("{} is out of range", v));
    return v;
  }
  std::size_t tag(std::string_view s) const { return integer<std::size_t>(s, 1); }
  std::size_t count(std::string_view s) const { return integer<std::size_t>(s, 0); }

  double hex64(std::string_view s) const {
    if (s.size() != 16) fail(fmt::format("'{}' is not 16 hexadecimal digits", std::string(s.substr(0, 40))));
    for (char c : s)
      if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) fail(fmt::format("'{}' is not 16 lowercase hexadecimal digits", std::string(s)));
    std::uint64_t b = 0;
    std::from_chars(s.data(), s.data() + s.size(), b, 16);
    return from_bits(b);
  }

  std::string name(std::string_view s) const {
    if (s.empty() || s[0] != '=') fail("a name must start with '='");
    std::string out;
    for (std::size_t i = 1; i < s.size(); ++i) {
      if (s[i] != '%') {
        out += s[i];
        continue;
      }
      if (i + 2 >= s.size()) fail("a name ends inside a %XX escape");
      unsigned v = 0;
      const auto r = std::from_chars(s.data() + i + 1, s.data() + i + 3, v, 16);
      if (r.ec != std::errc() || r.ptr != s.data() + i + 3) fail("a name has a malformed %XX escape");
      out += static_cast<char>(v);
      i += 2;
    }
    return out;
  }

  std::vector<std::string_view> split(std::string_view s, char sep) const {
    std::vector<std::string_view> parts;
    std::size_t b = 0;
    while (true) {
      std::size_t e = s.find(sep, b);
      if (e == std::string_view::npos) e = s.size();
      parts.push_back(s.substr(b, e - b));
      if (e == s.size()) break;
      b = e + 1;
    }
    return parts;
  }

  template <class Int>
  std::vector<Int> list(std::string_view s) const {
    std::vector<Int> v;
    if (s == "-") return v;
    for (std::string_view p : split(s, ',')) v.push_back(integer<Int>(p));
    return v;
  }

  std::string fingerprint_field(std::string_view s) const {
    if (s.size() != 64) fail("a fingerprint must be 64 hexadecimal digits");
    for (char c : s)
      if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) fail("a fingerprint must be lowercase hexadecimal");
    return std::string(s);
  }

  std::optional<LoggedNode> node(std::string_view s) const {
    if (s == "-") return std::nullopt;
    const auto f = split(s, ',');
    if (f.size() != 5 && f.size() != 6) fail("a node state is x,y,z,dim,entity[,u] or '-'");
    LoggedNode n;
    n.pos = Vec3(hex64(f[0]), hex64(f[1]), hex64(f[2]));
    n.cls.dim = static_cast<GeomDim>(integer<int>(f[3], 0, 2));
    n.cls.entity = integer<int>(f[4]);
    n.cls.u = f.size() == 6 ? hex64(f[5]) : nan_value;
    if (f.size() == 6 && std::isnan(n.cls.u)) fail("a node's curve parameter is NaN (write it by leaving it out)");
    return n;
  }
  std::optional<LoggedQuad> quad(std::string_view s, int surface) const {
    if (s == "-") return std::nullopt;
    const auto f = split(s, ',');
    if (f.size() != 4) fail("a quad state is four node tags or '-'");
    LoggedQuad q;
    q.surface = surface;
    for (std::size_t k = 0; k < 4; ++k) q.nodes[k] = tag(f[k]);
    return q;
  }
  std::optional<LoggedLine> line(std::string_view s, int curve) const {
    if (s == "-") return std::nullopt;
    const auto f = split(s, ',');
    if (f.size() != 2) fail("a line state is two node tags or '-'");
    LoggedLine l;
    l.curve = curve;
    l.nodes = {tag(f[0]), tag(f[1])};
    return l;
  }

 private:
  std::string_view text_;
  const std::string& name_;
  std::size_t pos_ = 0;
  int line_no_ = 0;
  std::string_view line_;
  std::vector<std::string_view> tokens_;
};

int format_version_of(std::string_view s, const Parser& p) {
  if (s == "msh41") return 4;
  if (s == "msh22") return 2;
  p.fail(fmt::format("unknown output format '{}'", std::string(s.substr(0, 20))));
}

template <class T>
void check_order(const std::vector<LogChange<T>>& v, const Parser& p, const char* what) {
  if (!v.empty() && !v.back().before && !v.back().after) p.fail(fmt::format("a {} change with neither a before nor an after state", what));
  if (v.size() >= 2 && v[v.size() - 2].tag >= v.back().tag) p.fail(fmt::format("{} changes are not in increasing tag order", what));
}

// N, Q and L lines into `g`, each kind in increasing tag order; returns the first other line.
const std::vector<std::string_view>& parse_changes(Parser& p, LogGroup& g) {
  int kind = 0;  // N, then Q, then L
  while (true) {
    const auto& t = p.next();
    if (t[0] == "N") {
      p.expect(t, "N", 4);
      if (kind > 0) p.fail("a node change after the quad or line changes");
      LogChange<LoggedNode> c;
      c.tag = p.tag(t[1]);
      c.before = p.node(t[2]);
      c.after = p.node(t[3]);
      g.nodes.push_back(std::move(c));
      check_order(g.nodes, p, "node");
    } else if (t[0] == "Q") {
      p.expect(t, "Q", 5);
      if (kind > 1) p.fail("a quad change after the line changes");
      kind = 1;
      LogChange<LoggedQuad> c;
      c.tag = p.tag(t[1]);
      const int surface = p.integer<int>(t[2]);
      c.before = p.quad(t[3], surface);
      c.after = p.quad(t[4], surface);
      g.quads.push_back(std::move(c));
      check_order(g.quads, p, "quad");
    } else if (t[0] == "L") {
      p.expect(t, "L", 5);
      kind = 2;
      LogChange<LoggedLine> c;
      c.tag = p.tag(t[1]);
      const int curve = p.integer<int>(t[2]);
      c.before = p.line(t[3], curve);
      c.after = p.line(t[4], curve);
      g.lines.push_back(std::move(c));
      check_order(g.lines, p, "line");
    } else {
      return t;
    }
  }
}

}  // namespace

QLog parse_log(std::string_view text, const std::string& name) {
  if (text.empty()) throw LogError(fmt::format("{} is empty", name));
  // A file cut inside the first line still starts like a log: it is a truncated one.
  const bool has_magic = text.substr(0, magic.size()) == magic ||
                         (text.size() < magic.size() && magic.substr(0, text.size()) == text);
  // The checksum line: the last line, "sha256 " and 64 lowercase hexadecimal digits.
  const std::size_t checksum_len = 7 + 64 + 1;
  const bool ends_well = text.size() >= checksum_len && text.back() == '\n' &&
                         text.substr(text.size() - checksum_len, 7) == "sha256 " &&
                         (text.size() == checksum_len || text[text.size() - checksum_len - 1] == '\n');
  if (!has_magic && !ends_well) throw LogError(fmt::format("{} is not a quadlasso coarsening log", name));
  if (!ends_well)
    throw LogError(fmt::format("{} is truncated or its last line is damaged: it does not end with its sha256 checksum line", name));
  const std::string_view body = text.substr(0, text.size() - checksum_len);
  const std::string_view stated = text.substr(text.size() - checksum_len + 7, 64);
  if (sha256_hex(body) != stated)
    throw LogError(fmt::format("{} is corrupt: its content does not match its sha256 checksum", name));
  if (!has_magic) throw LogError(fmt::format("{} is not a quadlasso coarsening log", name));

  Parser p(body, name);
  QLog log;
  {
    const auto& t = p.next();
    p.expect(t, "quadlasso-qlog", 2);
    const int v = p.integer<int>(t[1]);
    if (v < 1 || v > QLog::format_version)
      throw LogError(fmt::format("{} is a version {} coarsening log; this quadlasso reads versions 1 to {}", name, v,
                                 QLog::format_version));
    log.version = v;
  }
  {
    const auto& t = p.next();
    p.expect(t, "undoes", 2);
    log.undoes = p.fingerprint_field(t[1]);
  }
  {
    const auto& t = p.next();
    p.expect(t, "restores", 2);
    log.restores = p.fingerprint_field(t[1]);
  }
  std::size_t n_passes = 0;
  {
    const auto& t = p.next();
    p.expect(t, "passes", 2);
    n_passes = p.count(t[1]);
  }
  {
    const auto& t = p.next();
    p.expect(t, "output-format", 2);
    log.output_format = format_version_of(t[1], p);
  }
  p.expect(p.next(), "frame", 1);
  LogFrame& f = log.frame;
  {
    const auto& t = p.next();
    p.expect(t, "format", 3);
    f.header.version_major = p.integer<int>(t[1]);
    f.header.version_minor = p.integer<int>(t[2]);
    if (!((f.header.version_major == 4 && f.header.version_minor == 1) || (f.header.version_major == 2 && f.header.version_minor == 2)))
      p.fail(fmt::format("unsupported mesh format {}.{}", f.header.version_major, f.header.version_minor));
  }
  std::set<std::pair<int, int>> entity_keys;
  std::set<std::array<int, 3>> block_keys;
  while (true) {
    const auto& t = p.next();
    if (t[0] == "end-frame") {
      p.expect(t, "end-frame", 1);
      break;
    }
    if (t[0] == "physical-name") {
      p.expect(t, "physical-name", 4);
      MshPhysicalName n;
      n.dim = p.integer<int>(t[1], 0, 3);
      n.tag = p.integer<int>(t[2]);
      n.name = p.name(t[3]);
      if (n.name.find_first_of("\"\n\r") != std::string::npos) p.fail("a physical name has a double quote or a line break");
      f.header.physical_names.push_back(std::move(n));
    } else if (t[0] == "entity") {
      p.expect(t, "entity", 11);
      MshEntity e;
      e.dim = p.integer<int>(t[1], 0, 3);
      e.tag = p.integer<int>(t[2]);
      for (std::size_t k = 0; k < 6; ++k) e.box[k] = p.hex64(t[3 + k]);
      e.physicals = p.list<int>(t[9]);
      e.bounding = p.list<int>(t[10]);
      if (!entity_keys.insert({e.dim, e.tag}).second)
        p.fail(fmt::format("entity of dimension {} with tag {} is listed twice", e.dim, e.tag));
      f.header.entities.push_back(std::move(e));
    } else if (t[0] == "skipped") {
      // Written by earlier versions, which skipped such sections; they are carried through now.
      p.expect(t, "skipped", 2);
      (void)p.name(t[1]);
    } else if (t[0] == "block") {
      p.expect(t, "block", 4);
      const std::array<int, 3> key{p.integer<int>(t[1], 0, 3), p.integer<int>(t[2]), p.integer<int>(t[3])};
      // A file holds one element block per entity and element type: listed twice, it would be
      // written twice, every element tag in it used twice.
      if (!block_keys.insert(key).second)
        p.fail(fmt::format("the element block of dimension {}, entity {}, type {} is listed twice", key[0], key[1], key[2]));
      f.block_order.push_back(key);
    } else if (t[0] == "parametric") {
      p.expect(t, "parametric", 3);
      f.parametric_entities.insert({p.integer<int>(t[1], 0, 3), p.integer<int>(t[2])});
    } else if (t[0] == "curve-points") {
      p.expect(t, "curve-points", 3);
      f.curve_points[p.integer<int>(t[1])] = p.list<int>(t[2]);
    } else if (t[0] == "periodic") {
      p.expect(t, "periodic", 6);
      MshPeriodic pe;
      pe.dim = p.integer<int>(t[1], 0, 3);
      pe.tag = p.integer<int>(t[2]);
      pe.master = p.integer<int>(t[3]);
      if (t[4] != "-") {
        std::string_view rest = t[4];
        while (true) {
          const std::size_t comma = rest.find(',');
          pe.affine.push_back(p.hex64(rest.substr(0, comma)));
          if (comma == std::string_view::npos) break;
          rest.remove_prefix(comma + 1);
        }
        if (pe.affine.size() != 16) p.fail("a periodic entity's affine map does not have 16 values");
      }
      pe.nodes = p.list<std::size_t>(t[5]);
      if (pe.nodes.size() % 2) p.fail("a periodic entity has an odd number of node tags");
      f.header.periodic.push_back(std::move(pe));
    } else if (t[0] == "verbatim") {
      p.expect(t, "verbatim", 6);
      MshElementBlock b;
      b.dim = p.integer<int>(t[1], 0, 3);
      b.tag = p.integer<int>(t[2]);
      b.type = p.integer<int>(t[3]);
      const int per = msh_nodes_per_element(b.type);
      if (per <= 0) p.fail(fmt::format("unknown element type {}", b.type));
      b.tags = p.list<std::size_t>(t[4]);
      b.nodes = p.list<std::size_t>(t[5]);
      if (b.nodes.size() != b.tags.size() * static_cast<std::size_t>(per)) p.fail("a verbatim block's node count does not match its elements");
      f.verbatim_blocks.push_back(std::move(b));
    } else {
      p.fail(fmt::format("unknown frame line '{}'", std::string(t[0].substr(0, 40))));
    }
  }

  while (log.version >= 3 && (p.peek_keyword() == "view" || p.peek_keyword() == "made-view")) {
    const auto& t = p.next();
    LogView v;
    v.made = t[0] == "made-view";
    p.expect(t, v.made ? "made-view" : "view", v.made ? 6 : 7);
    if (t[1] == "node") v.kind = MshView::Kind::node_data;
    else if (t[1] == "element") v.kind = MshView::Kind::element_data;
    else if (t[1] == "element-node") v.kind = MshView::Kind::element_node_data;
    else p.fail(fmt::format("unknown view kind '{}'", std::string(t[1].substr(0, 20))));
    v.components = p.integer<int>(t[2], 1, 1 << 20);
    v.time_step = p.integer<long long>(t[3]);
    v.name = p.name(t[4]);
    if (v.name.find_first_of("\"\n\r") != std::string::npos) p.fail("a view name has a double quote or a line break");
    v.digest = p.fingerprint_field(t[5]);
    if (v.made) {
      log.views.push_back(std::move(v));
      continue;
    }
    const std::size_t entries = p.count(t[6]);
    std::size_t last = 0;
    while (true) {
      const auto& e = p.next();
      if (e[0] == "end-view") {
        p.expect(e, "end-view", 1);
        break;
      }
      p.expect(e, "V", 3);
      const std::size_t tag = p.tag(e[1]);
      if (tag <= last) p.fail("view values are not in increasing tag order");
      last = tag;
      std::vector<double> vals;
      for (std::string_view x : p.split(e[2], ',')) vals.push_back(p.hex64(x));
      const std::size_t comp = static_cast<std::size_t>(v.components);
      if (vals.empty() || vals.size() % comp != 0 || (v.kind != MshView::Kind::element_node_data && vals.size() != comp))
        p.fail(fmt::format("view values of {} do not fit {} component{}", tag, comp, comp == 1 ? "" : "s"));
      v.values.emplace(tag, std::move(vals));
      if (v.values.size() > entries) break;
    }
    if (v.values.size() != entries) p.fail("a view's entry count does not match its values");
    log.views.push_back(std::move(v));
  }

  std::size_t groups = 0;
  for (std::size_t k = 0; k < n_passes; ++k) {
    LogPass lp;
    {
      const auto& t = p.next();
      p.expect(t, "pass", 4);
      lp.number = p.integer<int>(t[1], 1);
      if (lp.number != static_cast<int>(k + 1)) p.fail(fmt::format("pass {} where pass {} was expected", lp.number, k + 1));
      lp.before = p.fingerprint_field(t[2]);
      lp.after = p.fingerprint_field(t[3]);
    }
    {
      const auto& t = p.next();
      p.expect(t, "tags", 5);
      lp.node_tags_before = p.count(t[1]);
      lp.element_tags_before = p.count(t[2]);
      lp.node_tags_after = p.count(t[3]);
      lp.element_tags_after = p.count(t[4]);
    }
    {
      const auto& t = p.next();
      p.expect(t, "ops", 6);
      std::size_t* fields[5] = {&lp.removed, &lp.lassos, &lp.edge_swaps, &lp.face_opens, &lp.templates};
      const char* keys[5] = {"removed=", "lassos=", "edge-swaps=", "face-opens=", "templates="};
      for (std::size_t i = 0; i < 5; ++i) {
        const std::string_view key = keys[i];
        if (t[1 + i].substr(0, key.size()) != key) p.fail(fmt::format("expected '{}'", key));
        *fields[i] = p.count(t[1 + i].substr(key.size()));
      }
    }
    if (log.version == 1) {
      // The pass's one net change: a group without a number or a footprint.
      LogGroup g;
      const auto& t = parse_changes(p, g);
      p.expect(t, "end-pass", 5);
      if (p.integer<int>(t[1]) != lp.number) p.fail("end-pass closes another pass");
      if (p.count(t[2]) != g.nodes.size() || p.count(t[3]) != g.quads.size() || p.count(t[4]) != g.lines.size())
        p.fail(fmt::format("pass {}'s change counts do not match its entries", lp.number));
      lp.groups.push_back(std::move(g));
    } else {
      while (true) {
        const auto& t = p.next();
        if (t[0] == "end-pass") {
          p.expect(t, "end-pass", 3);
          if (p.integer<int>(t[1]) != lp.number) p.fail("end-pass closes another pass");
          if (p.count(t[2]) != lp.groups.size()) p.fail(fmt::format("pass {}'s group count does not match its groups", lp.number));
          break;
        }
        p.expect(t, "group", 2);
        LogGroup g;
        g.number = p.integer<std::size_t>(t[1], 1);
        if (g.number != ++groups) p.fail(fmt::format("group {} where group {} was expected", g.number, groups));
        {
          const auto& ft = parse_changes(p, g);
          p.expect(ft, "F", 2);
          g.footprint = p.list<std::size_t>(ft[1]);
          for (std::size_t i = 0; i < g.footprint.size(); ++i) {
            if (g.footprint[i] == 0) p.fail("a footprint quad tag is zero");
            if (i > 0 && g.footprint[i] <= g.footprint[i - 1]) p.fail("a group's footprint is not in increasing tag order");
          }
        }
        const auto& t2 = p.next();
        p.expect(t2, "end-group", 5);
        if (p.integer<std::size_t>(t2[1]) != g.number) p.fail("end-group closes another group");
        if (p.count(t2[2]) != g.nodes.size() || p.count(t2[3]) != g.quads.size() || p.count(t2[4]) != g.lines.size())
          p.fail(fmt::format("group {}'s change counts do not match its entries", g.number));
        if (g.nodes.empty() && g.quads.empty() && g.lines.empty()) p.fail(fmt::format("group {} changes nothing", g.number));
        lp.groups.push_back(std::move(g));
      }
    }
    if (k > 0 && log.passes.back().after != lp.before) p.fail(fmt::format("pass {} does not start where pass {} ended", k + 1, k));
    log.passes.push_back(std::move(lp));
  }
  p.expect(p.next(), "end", 1);
  if (!p.at_end()) p.fail("content after 'end'");
  if (!log.passes.empty() && log.passes.front().before != log.restores) p.fail("pass 1 does not start from the mesh the log restores");
  return log;
}

QLog read_log(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("cannot read the log {}: {}", path, std::strerror(errno)), ExitCode::input_missing);
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw InputError(fmt::format("cannot read the log {}", path), ExitCode::input_missing);
  return parse_log(s.str(), path);
}

// ================================================================================== restoring

namespace {

// The input's raw sections are written through; its views are carried onto the restored mesh,
// with the log's original values where the log's record of a view still holds and an entity is
// back as the original had it (no group still in the log touches it).
void carry_pass_through(const MshDocument& from, const QLog& log, const detail::TouchedTags& still, MshDocument& to,
                        std::size_t* given) {
  to.raw_sections = from.raw_sections;
  to.views = from.views;
  const std::vector<ViewValues> values = detail::original_values(log, from.views, still, given);
  carry_views(from.mesh, file_order(from), to, &values);
  detail::leave_made_views(log, from, to);
}

}  // namespace

std::optional<int> log_state(const QLog& log, const std::string& fp) {
  const int n = static_cast<int>(log.passes.size());
  if (fp == log.undoes) return n;
  for (int k = n; k >= 1; --k)
    if (log.passes[static_cast<std::size_t>(k - 1)].after == fp) return k;
  if (fp == log.restores) return 0;
  return std::nullopt;
}

RestoreResult restore_text(const MshDocument& doc, const QLog& log, std::optional<int> passes, int version,
                           const std::string& mesh_name, const std::string& log_name) {
  const std::string fp = fingerprint(doc);
  const std::optional<int> state = log_state(log, fp);
  if (!state)
    throw LogError(fmt::format("{} does not belong to {}: the log undoes a mesh with fingerprint {}, {} has {}", log_name,
                               mesh_name, log.undoes.substr(0, 16), mesh_name, fp.substr(0, 16)));
  const int n = static_cast<int>(log.passes.size());
  RestoreResult r;
  if (*state == 0 && n == 0 && !passes) {
    // A run that changed nothing: its log restores the mesh as it is (a cycling script need not
    // tell such runs apart).
    r.version = version != 0 ? version : log.frame.header.version_major == 2 ? 2 : 4;
    MshDocument same = document_of(log.frame, TagState(doc.mesh).build(log_name));
    carry_pass_through(doc, log, {}, same, &r.values_given);
    // What the log's frame gives must be the mesh it says it restores (the one it undoes).
    r.fingerprint = fingerprint(same);
    if (r.fingerprint != log.restores || r.fingerprint != fp)
      throw LogError(fmt::format("{} does not restore {} exactly: it restores a mesh with fingerprint {}, its frame gives {}",
                                 log_name, mesh_name, log.restores.substr(0, 16), r.fingerprint.substr(0, 16)));
    r.text = format_msh(to_msh(same, &r.warnings), MshWriteOptions{r.version});
    r.quads = same.mesh.n_quads();
    return r;
  }
  if (*state == 0)
    throw LogError(fmt::format("{} is already the mesh {} restores: there is nothing to undo", mesh_name, log_name));
  const int undo = passes ? *passes : *state;
  if (undo < 1 || undo > *state)
    throw InputError(fmt::format("--passes {} is out of range: {} has had {} pass{} of {}", undo, mesh_name, *state,
                                 *state == 1 ? "" : "es", log_name),
                     ExitCode::usage);
  TagState st(doc.mesh);
  for (int k = *state; k > *state - undo; --k) st.undo(log.passes[static_cast<std::size_t>(k - 1)], log_name, mesh_name);
  r.from_state = *state;
  r.to_state = *state - undo;
  MshDocument out = document_of(log.frame, st.build(log_name));
  detail::TouchedTags still;
  for (int k = 0; k < r.to_state; ++k) still.add(log.passes[static_cast<std::size_t>(k)]);
  carry_pass_through(doc, log, still, out, &r.values_given);
  // Every tag in use lies at or below the high-water marks the run had then.
  const LogPass& first_undone = log.passes[static_cast<std::size_t>(r.to_state)];
  if (out.mesh.max_node_tag() > first_undone.node_tags_before || out.mesh.max_element_tag() > first_undone.element_tags_before)
    throw LogError(fmt::format("{} is inconsistent: the mesh before pass {} uses tags above the ones allocated then", log_name,
                               r.to_state + 1));
  r.fingerprint = fingerprint(out);
  r.quads = out.mesh.n_quads();
  const std::string& expected = log.passes[static_cast<std::size_t>(r.to_state)].before;
  if (r.fingerprint != expected)
    throw LogError(fmt::format("{} does not restore {} exactly: the mesh before pass {} has fingerprint {}, the result {}",
                               log_name, mesh_name, r.to_state + 1, expected.substr(0, 16), r.fingerprint.substr(0, 16)));
  r.version = version != 0 ? version : r.to_state == 0 ? (log.frame.header.version_major == 2 ? 2 : 4) : log.output_format;
  r.text = format_msh(to_msh(out, &r.warnings), MshWriteOptions{r.version});
  return r;
}

MshDocument restore(const MshDocument& doc, const QLog& log, std::optional<int> passes) {
  const RestoreResult r = restore_text(doc, log, passes, 0, doc.source.empty() ? "the mesh" : doc.source, "the log");
  return to_document(parse_msh(r.text, "the restored mesh"), "the restored mesh");
}

}  // namespace quadlasso
