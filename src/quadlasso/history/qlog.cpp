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

std::string fingerprint(const MshDocument& doc) { return sha256_hex(format_document(doc, 4, false)); }

// ================================================================================== states

namespace {

constexpr double nan_value = std::numeric_limits<double>::quiet_NaN();

std::uint64_t bits_of(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}
double from_bits(std::uint64_t b) {
  double v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

// Equality as a file sees it: coordinates bit for bit, parameters both absent or equal bits.
bool same_u(double a, double b) { return (std::isnan(a) && std::isnan(b)) || bits_of(a) == bits_of(b); }
bool same(const LoggedNode& a, const LoggedNode& b) {
  return bits_of(a.pos.x()) == bits_of(b.pos.x()) && bits_of(a.pos.y()) == bits_of(b.pos.y()) &&
         bits_of(a.pos.z()) == bits_of(b.pos.z()) && a.cls.dim == b.cls.dim && a.cls.entity == b.cls.entity &&
         same_u(a.cls.u, b.cls.u);
}
bool same(const LoggedQuad& a, const LoggedQuad& b) { return a.surface == b.surface && a.nodes == b.nodes; }
bool same(const LoggedLine& a, const LoggedLine& b) { return a.curve == b.curve && a.nodes == b.nodes; }
template <class T>
bool same(const std::optional<T>& a, const std::optional<T>& b) {
  return a.has_value() == b.has_value() && (!a || same(*a, *b));
}

LogFrame frame_of(const MshDocument& d) {
  LogFrame f;
  f.header = d.header;
  f.header.node_blocks.clear();
  f.header.element_blocks.clear();
  f.verbatim_blocks = d.verbatim_blocks;
  f.block_order = d.block_order;
  f.parametric_entities = d.parametric_entities;
  f.curve_points = d.mesh.curve_points();
  return f;
}

// The document a frame and a mesh make. The mesh need not be finalized: writing needs tags,
// positions, classification, file corner order and curve end points only.
MshDocument document_of(const LogFrame& f, QuadMesh mesh) {
  MshDocument d;
  d.header = f.header;
  d.verbatim_blocks = f.verbatim_blocks;
  d.block_order = f.block_order;
  d.parametric_entities = f.parametric_entities;
  for (const auto& [curve, points] : f.curve_points) mesh.set_curve_points(curve, points);
  d.mesh = std::move(mesh);
  return d;
}

// Curves whose nodes a file would write with their parameter, in one state: parametric in the
// document and every node on them has one (as `to_msh` decides).
template <class ForEachNode>
std::set<int> parametric_curves(const LogFrame& f, ForEachNode for_each_node) {
  std::set<int> ok;
  for (const auto& [dim, tag] : f.parametric_entities)
    if (dim == 1) ok.insert(tag);
  if (ok.empty()) return ok;
  std::set<int> missing;
  for_each_node([&](const NodeClass& c) {
    if (c.dim == GeomDim::curve && std::isnan(c.u)) missing.insert(c.entity);
  });
  for (int c : missing) ok.erase(c);
  return ok;
}

NodeClass canonical(NodeClass c, const std::set<int>& parametric) {
  if (c.dim != GeomDim::curve || !parametric.count(c.entity)) c.u = nan_value;
  return c;
}

// The mesh in memory, by index, replayed backwards through the journal's records without
// touching the mesh itself (a copy of what `Journal::undo_to` does to the arrays). Tags, surfaces
// and curves never change for an index, so they are read from the mesh.
class IndexState {
 public:
  explicit IndexState(const QuadMesh& m) : m_(m) {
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
    for (std::size_t i = 0; i < n_quads_; ++i) {
      const Quad q(static_cast<std::uint32_t>(i));
      corners_[i] = m.corners(q);
      quad_deleted_[i] = m.is_deleted(q);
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
  }

  void undo(const EditRecord& r) {
    const std::size_t i = r.index;
    auto bad = [&](std::size_t n) {
      if (i >= n) throw Error(ExitCode::internal, fmt::format("journal record for index {} beyond the mesh ({})", i, n));
    };
    switch (r.kind) {
      case EditRecord::Kind::add_node:
        if (i + 1 != n_nodes_) throw Error(ExitCode::internal, "journal: an added node is not the last one");
        n_nodes_ = i;
        set_tags(r);
        break;
      case EditRecord::Kind::delete_node: bad(n_nodes_); node_deleted_[i] = 0; break;
      case EditRecord::Kind::move_node: bad(n_nodes_); pos_[i] = r.pos; break;
      case EditRecord::Kind::set_class: bad(n_nodes_); cls_[i] = r.cls; break;
      case EditRecord::Kind::add_quad:
        if (i + 1 != n_quads_) throw Error(ExitCode::internal, "journal: an added quad is not the last one");
        n_quads_ = i;
        set_tags(r);
        break;
      case EditRecord::Kind::delete_quad: bad(n_quads_); quad_deleted_[i] = 0; break;
      case EditRecord::Kind::set_corners: bad(n_quads_); corners_[i] = r.corners; break;
      case EditRecord::Kind::add_line:
        if (i + 1 != n_lines_) throw Error(ExitCode::internal, "journal: an added line is not the last one");
        n_lines_ = i;
        set_tags(r);
        break;
      case EditRecord::Kind::delete_line: bad(n_lines_); line_deleted_[i] = 0; break;
      case EditRecord::Kind::set_line_nodes: bad(n_lines_); line_nodes_[i] = r.line; break;
    }
  }

  bool node_live(std::size_t i) const { return i < n_nodes_ && !node_deleted_[i]; }
  bool quad_live(std::size_t i) const { return i < n_quads_ && !quad_deleted_[i]; }
  bool line_live(std::size_t i) const { return i < n_lines_ && !line_deleted_[i]; }

  std::size_t node_tag(std::size_t i) const { return m_.tag(Node(static_cast<std::uint32_t>(i))); }
  std::size_t quad_tag(std::size_t i) const { return m_.tag(Quad(static_cast<std::uint32_t>(i))); }
  std::size_t line_tag(std::size_t i) const { return m_.tag(Line(static_cast<std::uint32_t>(i))); }
  const NodeClass& raw_class(std::size_t i) const { return cls_[i]; }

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

  template <class F>
  void for_each_live_class(F f) const {
    for (std::size_t i = 0; i < n_nodes_; ++i)
      if (!node_deleted_[i]) f(cls_[i]);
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
    node_tags_ = r.high_water_node;
    element_tags_ = r.high_water_element;
  }
  std::array<Node, 4> file_corners(std::size_t i) const {
    const std::array<Node, 4>& c = corners_[i];
    if (m_.surface_info(m_.surface(Quad(static_cast<std::uint32_t>(i)))).flipped) return {c[0], c[3], c[2], c[1]};
    return c;
  }

  const QuadMesh& m_;
  std::size_t n_nodes_ = 0, n_quads_ = 0, n_lines_ = 0;
  std::vector<Vec3> pos_;
  std::vector<NodeClass> cls_;
  std::vector<std::uint8_t> node_deleted_;
  std::vector<std::array<Node, 4>> corners_;
  std::vector<std::uint8_t> quad_deleted_;
  std::vector<std::array<Node, 2>> line_nodes_;
  std::vector<std::uint8_t> line_deleted_;
  std::size_t node_tags_ = 0, element_tags_ = 0;
};

// A mesh by tag, as a file holds it: what restoring edits.
struct TagState {
  std::unordered_map<std::size_t, LoggedNode> nodes;
  std::unordered_map<std::size_t, LoggedQuad> quads;
  std::unordered_map<std::size_t, LoggedLine> lines;

  explicit TagState(const QuadMesh& m) {
    nodes.reserve(m.n_nodes());
    quads.reserve(m.n_quads());
    lines.reserve(m.n_lines());
    for (std::size_t i = 0; i < m.node_capacity(); ++i) {
      const Node v(static_cast<std::uint32_t>(i));
      if (!m.is_deleted(v)) nodes[m.tag(v)] = LoggedNode{m.position(v), m.classification(v)};
    }
    for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
      const Quad q(static_cast<std::uint32_t>(i));
      if (m.is_deleted(q)) continue;
      LoggedQuad lq;
      lq.surface = m.surface(q);
      const std::array<Node, 4> c = m.file_corners(q);
      for (std::size_t k = 0; k < 4; ++k) lq.nodes[k] = m.tag(c[k]);
      quads[m.tag(q)] = lq;
    }
    for (std::size_t i = 0; i < m.line_capacity(); ++i) {
      const Line l(static_cast<std::uint32_t>(i));
      if (m.is_deleted(l)) continue;
      const auto ends = m.line_nodes(l);
      lines[m.tag(l)] = LoggedLine{m.curve(l), {m.tag(ends[0]), m.tag(ends[1])}};
    }
  }

  // Undoes one pass: every entry must find what the pass left, then gets what the pass found.
  void undo(const LogPass& p, const std::string& log_name, const std::string& mesh_name) {
    auto mismatch = [&](const char* what, std::size_t tag) {
      return LogError(fmt::format("{} does not apply to {}: its {} {} is not as pass {} of the log left it", log_name, mesh_name,
                                  what, tag, p.number));
    };
    apply(nodes, p.nodes, [&](std::size_t t) { return mismatch("node", t); });
    apply(quads, p.quads, [&](std::size_t t) { return mismatch("quad", t); });
    apply(lines, p.lines, [&](std::size_t t) { return mismatch("line element", t); });
  }

  template <class T, class Err>
  static void apply(std::unordered_map<std::size_t, T>& state, const std::vector<LogChange<T>>& changes, Err err) {
    for (const LogChange<T>& c : changes) {
      auto it = state.find(c.tag);
      const bool has = it != state.end();
      if (has != c.after.has_value() || (has && !same(it->second, *c.after))) throw err(c.tag);
    }
    for (const LogChange<T>& c : changes) {
      if (c.before) state.insert_or_assign(c.tag, *c.before);
      else state.erase(c.tag);
    }
  }

  // The state as a mesh (for writing); refuses references to nodes that are not there.
  QuadMesh build(const std::string& log_name) const {
    QuadMesh out;
    std::vector<std::size_t> tags;
    tags.reserve(nodes.size());
    for (const auto& [t, n] : nodes) tags.push_back(t);
    std::sort(tags.begin(), tags.end());
    std::unordered_map<std::size_t, Node> to;
    to.reserve(tags.size());
    std::size_t max_node = 0, max_element = 0;
    for (std::size_t t : tags) {
      const LoggedNode& n = nodes.at(t);
      to[t] = out.add_node(n.pos, t, n.cls);
      max_node = std::max(max_node, t);
    }
    auto node = [&](std::size_t t, const char* what, std::size_t owner) {
      auto it = to.find(t);
      if (it == to.end())
        throw LogError(fmt::format("{} is inconsistent: restored {} {} uses node {}, which does not exist", log_name, what, owner, t));
      return it->second;
    };
    std::vector<std::size_t> etags;
    for (const auto& [t, q] : quads) etags.push_back(t);
    std::sort(etags.begin(), etags.end());
    for (std::size_t t : etags) {
      const LoggedQuad& q = quads.at(t);
      std::array<Node, 4> c;
      for (std::size_t k = 0; k < 4; ++k) c[k] = node(q.nodes[k], "quad", t);
      out.add_quad(c, q.surface, t);
      max_element = std::max(max_element, t);
    }
    etags.clear();
    for (const auto& [t, l] : lines) {
      if (quads.count(t))
        throw LogError(fmt::format("{} is inconsistent: element tag {} is both a quad and a line element", log_name, t));
      etags.push_back(t);
    }
    std::sort(etags.begin(), etags.end());
    for (std::size_t t : etags) {
      const LoggedLine& l = lines.at(t);
      out.add_line(node(l.nodes[0], "line element", t), node(l.nodes[1], "line element", t), l.curve, t);
      max_element = std::max(max_element, t);
    }
    out.raw_set_high_water(max_node, max_element);
    return out;
  }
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

}  // namespace

// ================================================================================== recording

LogRecorder::LogRecorder(const MshDocument& doc, const Journal& journal)
    : start_(journal.mark()), original_(fingerprint(doc)), frame_(frame_of(doc)) {}

QLog LogRecorder::finish(const MshDocument& doc, const Journal& journal, const std::vector<PassMark>& marks,
                         std::string_view written, int written_format) const {
  if (&journal.mesh() != &doc.mesh) throw Error(ExitCode::internal, "the log's journal does not edit the document's mesh");
  const std::vector<EditRecord>& records = journal.records();
  const std::size_t end = records.size();
  std::size_t previous = start_;
  for (const PassMark& pm : marks) {
    if (pm.journal_mark < previous || pm.journal_mark > end)
      throw Error(ExitCode::internal, "pass marks are not in journal order");
    previous = pm.journal_mark;
  }
  if (marks.empty() && end != start_) throw Error(ExitCode::internal, "the journal has edits outside any pass");

  QLog log;
  log.output_format = written_format;
  log.frame = frame_;
  const std::size_t n_passes = marks.size();
  log.passes.resize(n_passes);
  std::vector<std::string> fps(n_passes + 1);
  fps[n_passes] = fingerprint(doc);

  IndexState st(doc.mesh);
  auto classes = [&](auto f) { st.for_each_live_class(f); };
  for (std::size_t p = n_passes; p-- > 0;) {
    const std::size_t s = p == 0 ? start_ : marks[p].journal_mark;
    const std::size_t e = p + 1 < n_passes ? marks[p + 1].journal_mark : end;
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
    LogPass& lp = log.passes[p];
    lp.number = static_cast<int>(p + 1);
    lp.removed = marks[p].removed;
    lp.lassos = marks[p].lassos;
    lp.edge_swaps = marks[p].edge_swaps;
    lp.face_opens = marks[p].face_opens;
    lp.templates = marks[p].templates;
    lp.node_tags_after = st.node_tags();
    lp.element_tags_after = st.element_tags();

    const std::set<int> par_after = parametric_curves(log.frame, classes);
    std::map<std::size_t, std::optional<LoggedNode>> node_after;
    std::map<std::size_t, std::optional<LoggedQuad>> quad_after;
    std::map<std::size_t, std::optional<LoggedLine>> line_after;
    for (std::size_t i : tn) node_after[i] = st.node(i, par_after);
    for (std::size_t i : tq) quad_after[i] = st.quad(i);
    for (std::size_t i : tl) line_after[i] = st.line(i);
    for (std::size_t r = e; r-- > s;) st.undo(records[r]);
    const std::set<int> par_before = parametric_curves(log.frame, classes);

    // A curve that stops (or starts) being written with parameters changes every node on it.
    if (par_before != par_after) {
      std::set<int> flipped;
      std::set_symmetric_difference(par_before.begin(), par_before.end(), par_after.begin(), par_after.end(),
                                    std::inserter(flipped, flipped.end()));
      for (std::size_t i = 0; i < st.node_count(); ++i) {
        const NodeClass& c = st.raw_class(i);
        if (tn.count(i) || c.dim != GeomDim::curve || !flipped.count(c.entity)) continue;
        if (!st.node_live(i)) continue;
        tn.insert(i);
        node_after[i] = st.node(i, par_after);  // untouched by the pass: only its parameter's fate changes
      }
    }
    for (std::size_t i : tn) {
      LogChange<LoggedNode> c;
      c.tag = st.node_tag(i);
      c.before = st.node(i, par_before);
      c.after = node_after[i];
      if (!same(c.before, c.after)) lp.nodes.push_back(c);
    }
    for (std::size_t i : tq) {
      LogChange<LoggedQuad> c;
      c.tag = st.quad_tag(i);
      c.before = st.quad(i);
      c.after = quad_after[i];
      if (!same(c.before, c.after)) lp.quads.push_back(c);
    }
    for (std::size_t i : tl) {
      LogChange<LoggedLine> c;
      c.tag = st.line_tag(i);
      c.before = st.line(i);
      c.after = line_after[i];
      if (!same(c.before, c.after)) lp.lines.push_back(c);
    }
    sort_changes(lp.nodes);
    sort_changes(lp.quads);
    sort_changes(lp.lines);
    lp.node_tags_before = st.node_tags();
    lp.element_tags_before = st.element_tags();
    fps[p] = fingerprint(document_of(log.frame, st.build()));
  }
  if (fps[0] != original_)
    throw Error(ExitCode::internal, "the edit journal does not lead back to the input mesh; no log written");
  for (std::size_t p = 0; p < n_passes; ++p) {
    log.passes[p].before = fps[p];
    log.passes[p].after = fps[p + 1];
  }
  log.restores = fps[0];

  // The file as it will be read back, and the whole log through its own text, checked end to end.
  const MshDocument back = to_document(parse_msh(written, "the coarsened mesh"), "the coarsened mesh");
  log.undoes = fingerprint(back);
  const QLog reread = parse_log(format_log(log), "the new log");
  verify_chain(back, reread);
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

const char* format_name(int version) { return version == 2 ? "msh22" : "msh41"; }

}  // namespace

std::string format_log(const QLog& log) {
  Out o;
  std::size_t estimate = 4096;
  for (const LogPass& p : log.passes) estimate += 130 * p.nodes.size() + 60 * (p.quads.size() + p.lines.size()) + 300;
  o.reserve(estimate);
  fmt::format_to(std::back_inserter(o), "quadlasso-qlog {}\n", QLog::format_version);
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
  for (const MshElementBlock& b : f.verbatim_blocks) {
    fmt::format_to(std::back_inserter(o), "verbatim {} {} {} ", b.dim, b.tag, b.type);
    put_list(o, b.tags);
    o += ' ';
    put_list(o, b.nodes);
    o += '\n';
  }
  o += "end-frame\n";

  for (const LogPass& p : log.passes) {
    fmt::format_to(std::back_inserter(o), "pass {} {} {}\n", p.number, p.before, p.after);
    fmt::format_to(std::back_inserter(o), "tags {} {} {} {}\n", p.node_tags_before, p.element_tags_before, p.node_tags_after,
                   p.element_tags_after);
    fmt::format_to(std::back_inserter(o), "ops removed={} lassos={} edge-swaps={} face-opens={} templates={}\n", p.removed,
                   p.lassos, p.edge_swaps, p.face_opens, p.templates);
    for (const auto& c : p.nodes) {
      fmt::format_to(std::back_inserter(o), "N {} ", c.tag);
      put(o, c.before);
      o += ' ';
      put(o, c.after);
      o += '\n';
    }
    for (const auto& c : p.quads) {
      fmt::format_to(std::back_inserter(o), "Q {} {} ", c.tag, (c.before ? c.before : c.after)->surface);
      put(o, c.before);
      o += ' ';
      put(o, c.after);
      o += '\n';
    }
    for (const auto& c : p.lines) {
      fmt::format_to(std::back_inserter(o), "L {} {} ", c.tag, (c.before ? c.before : c.after)->curve);
      put(o, c.before);
      o += ' ';
      put(o, c.after);
      o += '\n';
    }
    fmt::format_to(std::back_inserter(o), "end-pass {} {} {} {}\n", p.number, p.nodes.size(), p.quads.size(), p.lines.size());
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
    if (v != QLog::format_version)
      throw LogError(fmt::format("{} is a version {} coarsening log; this quadlasso reads version {}", name, v, QLog::format_version));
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
      f.header.entities.push_back(std::move(e));
    } else if (t[0] == "skipped") {
      // Written by earlier versions, which skipped such sections; they are carried through now.
      p.expect(t, "skipped", 2);
      (void)p.name(t[1]);
    } else if (t[0] == "block") {
      p.expect(t, "block", 4);
      f.block_order.push_back({p.integer<int>(t[1], 0, 3), p.integer<int>(t[2]), p.integer<int>(t[3])});
    } else if (t[0] == "parametric") {
      p.expect(t, "parametric", 3);
      f.parametric_entities.insert({p.integer<int>(t[1], 0, 3), p.integer<int>(t[2])});
    } else if (t[0] == "curve-points") {
      p.expect(t, "curve-points", 3);
      f.curve_points[p.integer<int>(t[1])] = p.list<int>(t[2]);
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
    while (true) {
      const auto& t = p.next();
      if (t[0] == "N") {
        p.expect(t, "N", 4);
        LogChange<LoggedNode> c;
        c.tag = p.tag(t[1]);
        c.before = p.node(t[2]);
        c.after = p.node(t[3]);
        lp.nodes.push_back(std::move(c));
        check_order(lp.nodes, p, "node");
      } else if (t[0] == "Q") {
        p.expect(t, "Q", 5);
        LogChange<LoggedQuad> c;
        c.tag = p.tag(t[1]);
        const int surface = p.integer<int>(t[2]);
        c.before = p.quad(t[3], surface);
        c.after = p.quad(t[4], surface);
        lp.quads.push_back(std::move(c));
        check_order(lp.quads, p, "quad");
      } else if (t[0] == "L") {
        p.expect(t, "L", 5);
        LogChange<LoggedLine> c;
        c.tag = p.tag(t[1]);
        const int curve = p.integer<int>(t[2]);
        c.before = p.line(t[3], curve);
        c.after = p.line(t[4], curve);
        lp.lines.push_back(std::move(c));
        check_order(lp.lines, p, "line");
      } else {
        p.expect(t, "end-pass", 5);
        if (p.integer<int>(t[1]) != lp.number) p.fail("end-pass closes another pass");
        if (p.count(t[2]) != lp.nodes.size() || p.count(t[3]) != lp.quads.size() || p.count(t[4]) != lp.lines.size())
          p.fail(fmt::format("pass {}'s change counts do not match its entries", lp.number));
        break;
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

// Views and raw sections are not in the log: the restored file carries the input's, and writing
// leaves out the views whose mesh the restore has changed.
void carry_pass_through(const MshDocument& from, MshDocument& to) {
  to.views = from.views;
  to.view_basis = from.view_basis;
  to.raw_sections = from.raw_sections;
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
    carry_pass_through(doc, same);
    r.text = format_msh(to_msh(same, &r.warnings), MshWriteOptions{r.version});
    r.fingerprint = log.restores;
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
  carry_pass_through(doc, out);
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
