#include "quadlasso/history/tag_state.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>

#include "quadlasso/core/errors.h"

namespace quadlasso::detail {

namespace {

bool same_u(double a, double b) { return (std::isnan(a) && std::isnan(b)) || bits_of(a) == bits_of(b); }

std::string where(const ChangeSite& s) {
  return s.group ? fmt::format("group {} (pass {})", s.group, s.pass) : fmt::format("pass {}", s.pass);
}

template <class T, class Err>
void apply(std::unordered_map<std::size_t, T>& state, const std::vector<LogChange<T>>& changes, Err err) {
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

}  // namespace

bool same(const LoggedNode& a, const LoggedNode& b) {
  return bits_of(a.pos.x()) == bits_of(b.pos.x()) && bits_of(a.pos.y()) == bits_of(b.pos.y()) &&
         bits_of(a.pos.z()) == bits_of(b.pos.z()) && a.cls.dim == b.cls.dim && a.cls.entity == b.cls.entity &&
         same_u(a.cls.u, b.cls.u);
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

TagState::TagState(const QuadMesh& m) {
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

void TagState::undo(const LogGroup& g, const ChangeSite& site, const std::string& log_name, const std::string& mesh_name) {
  auto mismatch = [&](const char* what, std::size_t tag) {
    return LogError(fmt::format("{} does not apply to {}: its {} {} is not as {} of the log left it", log_name, mesh_name, what,
                                tag, where(site)));
  };
  apply(nodes, g.nodes, [&](std::size_t t) { return mismatch("node", t); });
  apply(quads, g.quads, [&](std::size_t t) { return mismatch("quad", t); });
  apply(lines, g.lines, [&](std::size_t t) { return mismatch("line element", t); });
}

void TagState::undo(const LogPass& p, const std::string& log_name, const std::string& mesh_name) {
  // A version 1 pass is one group without a number: messages name the pass.
  for (std::size_t k = p.groups.size(); k-- > 0;)
    undo(p.groups[k], ChangeSite{p.number, p.groups[k].number}, log_name, mesh_name);
}

QuadMesh TagState::build(const std::string& log_name) const {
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

void TouchedTags::add(const LogGroup& g) {
  for (const auto& c : g.nodes) nodes.insert(c.tag);
  for (const auto& c : g.quads) elements.insert(c.tag);
  for (const auto& c : g.lines) elements.insert(c.tag);
  elements.insert(g.footprint.begin(), g.footprint.end());
}

bool same_view(const LogView& r, const MshView& v) {
  return r.kind == v.kind && r.name == v.name() && r.time_step == (v.int_tags.empty() ? 0 : v.int_tags[0]) &&
         r.components == v.components;
}

LogView record_for(const MshView& v) {
  LogView r;
  r.kind = v.kind;
  r.name = v.name();
  r.time_step = v.int_tags.empty() ? 0 : v.int_tags[0];
  r.components = v.components;
  return r;
}

const LogView* record_of(const std::vector<LogView>& records, const std::vector<MshView>& views, std::size_t k) {
  const LogView key = record_for(views[k]);
  std::size_t ordinal = 0;
  for (std::size_t i = 0; i < k; ++i) ordinal += same_view(key, views[i]);
  for (const LogView& r : records)
    if (same_view(r, views[k]) && ordinal-- == 0) return &r;
  return nullptr;
}

bool made_view(const QLog& log, const std::vector<MshView>& views, std::size_t k) {
  const LogView* r = record_of(log.views, views, k);
  return r && r->made && r->digest == view_digest(views[k]);
}

void leave_made_views(const QLog& log, const MshDocument& input, MshDocument& out) {
  for (std::size_t k = 0; k < input.views.size() && k < out.views.size(); ++k)
    if (made_view(log, input.views, k)) {
      out.views[k] = input.views[k];
      if (k < out.view_basis.size() && k < input.view_basis.size()) out.view_basis[k] = input.view_basis[k];
    }
}

std::vector<ViewValues> original_values(const QLog& log, const std::vector<MshView>& views, const TouchedTags& still,
                                        std::size_t* given) {
  std::vector<ViewValues> out(views.size());
  for (std::size_t k = 0; k < views.size(); ++k) {
    const LogView* r = record_of(log.views, views, k);
    if (!r || r->made || r->digest != view_digest(views[k])) continue;
    for (const auto& [tag, vals] : r->values)
      if (!still.has(r->kind, tag)) out[k].emplace(tag, vals);
  }
  if (given) {
    *given = 0;
    for (const ViewValues& m : out) *given += m.size();
  }
  return out;
}

std::vector<LogView> records_after(const QLog& log, const std::vector<MshView>& input, const std::vector<MshView>& out,
                                   const TouchedTags& still) {
  std::vector<LogView> records;
  for (std::size_t k = 0; k < out.size(); ++k) {
    if (k < input.size() && made_view(log, input, k)) continue;  // left out of the restored file
    LogView r = record_for(out[k]);
    r.digest = view_digest(out[k]);
    const LogView* old = k < input.size() ? record_of(log.views, input, k) : nullptr;
    if (old && !old->made && old->digest == view_digest(input[k]))
      for (const auto& [tag, vals] : old->values)
        if (still.has(r.kind, tag)) r.values.emplace(tag, vals);
    records.push_back(std::move(r));
  }
  return records;
}

}  // namespace quadlasso::detail
