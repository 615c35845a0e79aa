#include "quadlasso/coarsen/corner_ops.h"

#include <algorithm>
#include <set>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include <fmt/format.h>

#include "quadlasso/core/errors.h"
#include "quadlasso/core/scratch.h"
#include "quadlasso/ops/corner_template.h"
#include "quadlasso/ops/edge_swap.h"
#include "quadlasso/ops/face_open.h"

namespace quadlasso {

QualityOpSet parse_quality_ops(const std::string& spec) {
  QualityOpSet s;
  if (spec == "auto") return s;
  if (spec == "none") {
    s.edge_swap = s.face_open = s.template_insertion = false;
    return s;
  }
  s.edge_swap = s.face_open = s.template_insertion = false;
  std::stringstream ss(spec);
  std::string item;
  bool any = false;
  while (std::getline(ss, item, ',')) {
    if (item == "edge-swap") s.edge_swap = true;
    else if (item == "face-open") s.face_open = true;
    else if (item == "template") s.template_insertion = true;
    else if (item == "everywhere") s.everywhere = true;
    else
      throw InputError(fmt::format("--quality-ops: unknown operation '{}' (use auto, none, or a list of edge-swap, "
                                   "face-open, template)",
                                   item),
                       ExitCode::usage);
    any = true;
  }
  if (!any) throw InputError("--quality-ops is empty (use auto, none, or a list of edge-swap, face-open, template)", ExitCode::usage);
  return s;
}

const char* to_string(CornerOp::Kind k) {
  switch (k) {
    case CornerOp::Kind::edge_swap: return "edge swap";
    case CornerOp::Kind::face_open: return "face open";
    case CornerOp::Kind::template_insertion: return "template insertion";
  }
  return "?";
}

std::vector<std::pair<Node, Node>> RungLasso::joins() const {
  std::vector<std::pair<Node, Node>> j = rungs;
  if (!closed) {
    j.push_back(first_end);
    j.push_back(last_end);
  }
  return j;
}

RungLasso to_rungs(const QuadMesh& m, const Lasso& l) {
  RungLasso r;
  r.quads = l.quads;
  r.closed = l.closed;
  r.origin = l.origin;
  r.family = l.family;
  for (HalfEdge h : l.exits) r.rungs.emplace_back(m.from(h), m.to(h));
  if (!l.closed) {
    r.first_end = {m.from(l.first_end), m.to(l.first_end)};
    r.last_end = {m.from(l.last_end), m.to(l.last_end)};
  }
  return r;
}

namespace {

HalfEdge edge_of(const QuadMesh& m, Quad q, Node a, Node b) {
  for (int k = 0; k < 4; ++k) {
    const HalfEdge h = half_edge(q, k);
    if ((m.from(h) == a && m.to(h) == b) || (m.from(h) == b && m.to(h) == a)) return h;
  }
  return {};
}

bool same_edge(const std::pair<Node, Node>& e, Node a, Node b) {
  return (e.first == a && e.second == b) || (e.first == b && e.second == a);
}

bool shares_node(const std::pair<Node, Node>& x, const std::pair<Node, Node>& y) {
  return x.first == y.first || x.first == y.second || x.second == y.first || x.second == y.second;
}

std::size_t n_rungs(const RungLasso& l) { return l.rungs.size(); }

// Entry and exit edges of quads[k].
std::pair<Node, Node> entry_of(const RungLasso& l, std::size_t k) {
  if (k == 0) return l.closed ? l.rungs.back() : l.first_end;
  return l.rungs[k - 1];
}
std::pair<Node, Node> exit_of(const RungLasso& l, std::size_t k) {
  if (!l.closed && k + 1 == l.quads.size()) return l.last_end;
  return l.rungs[k];
}

bool corner_at(const RungLasso& l, std::size_t k) { return shares_node(entry_of(l, k), exit_of(l, k)); }

RungLasso rotated(const RungLasso& l, std::size_t r) {
  RungLasso o = l;
  const std::size_t n = l.quads.size();
  for (std::size_t i = 0; i < n; ++i) {
    o.quads[i] = l.quads[(i + r) % n];
    o.rungs[i] = l.rungs[(i + r) % n];
  }
  return o;
}

// Whether the lasso, sound before an edit changed positions lo+1..hi-1 (and valid around them),
// is still sound there: no quad of the stretch met twice in the loop or running alongside a
// lasso quad that is not its neighbour in the loop, each entered and left through different
// edges, consecutive quads sharing their rung. The rest of the loop is as it was.
bool stretch_is_sound(const QuadMesh& m, const RungLasso& l, std::size_t lo, std::size_t hi) {
  const std::size_t n = l.quads.size();
  if (n < (l.closed ? 3u : 1u)) return false;
  thread_local StampMap<std::uint32_t> at;
  at.clear();
  for (std::size_t k = 0; k < n; ++k) {
    bool fresh = false;
    at.get(l.quads[k].idx(), static_cast<std::uint32_t>(k), &fresh);
    if (!fresh) return false;  // a quad met twice
  }
  hi = std::min(hi, n - 1);
  for (std::size_t k = lo; k <= hi; ++k) {
    const Quad q = l.quads[k];
    if (m.is_deleted(q)) return false;
    if (k < l.rungs.size()) {
      const HalfEdge h = edge_of(m, q, l.rungs[k].first, l.rungs[k].second);
      const std::size_t next_k = (k + 1) % n;
      if (!h.is_valid()) return false;
      const HalfEdge t = m.twin(h);
      if (!t.is_valid() || quad_of(t) != l.quads[next_k]) return false;
      const auto in = entry_of(l, k);
      if (same_edge(in, m.from(h), m.to(h))) return false;  // turns back
    }
    for (int e = 0; e < 4; ++e) {
      const HalfEdge t = m.twin(half_edge(q, e));
      if (!t.is_valid()) continue;
      const std::uint32_t* jp = at.find(quad_of(t).idx());
      if (jp == nullptr) continue;
      const std::size_t j = *jp;
      const bool neighbours = (j + 1) % n == k || (k + 1) % n == j;
      if (!neighbours || (!l.closed && ((j == 0 && k == n - 1) || (k == 0 && j == n - 1)) && n > 2)) return false;
    }
  }
  return true;
}

// Re-routes the lasso after an edit changed its quads at positions s..e: from the rung before s,
// walk straight (through opposite edges) until the rung after e.
bool reroute(const QuadMesh& m, const RungLasso& l, std::size_t s, std::size_t e, RungLasso& out) {
  const std::size_t n = l.quads.size();
  if (s == 0 || e + 1 >= n) return false;  // callers rotate closed lassos; open ends are not changed
  const auto rs = l.rungs[s - 1];
  const auto re = exit_of(l, e);
  const Quad before = l.quads[s - 1];
  if (m.is_deleted(before)) return false;
  HalfEdge h = edge_of(m, before, rs.first, rs.second);
  if (!h.is_valid()) return false;
  HalfEdge entry = m.twin(h);
  std::vector<Quad> walked;
  std::vector<std::pair<Node, Node>> inner;
  for (std::size_t steps = 0; steps < (e - s + 1) + 4; ++steps) {
    if (!entry.is_valid()) return false;
    walked.push_back(quad_of(entry));
    const HalfEdge exit = opposite_in_quad(entry);
    if (same_edge(re, m.from(exit), m.to(exit))) {
      const HalfEdge t = m.twin(exit);
      if (e + 1 < n && (!t.is_valid() || quad_of(t) != l.quads[e + 1])) return false;
      out = l;
      out.quads.clear();
      out.rungs.clear();
      for (std::size_t i = 0; i < s; ++i) {
        out.quads.push_back(l.quads[i]);
        out.rungs.push_back(l.rungs[i]);
      }
      for (std::size_t i = 0; i < walked.size(); ++i) {
        out.quads.push_back(walked[i]);
        out.rungs.push_back(i + 1 < walked.size() ? inner[i] : re);
      }
      for (std::size_t i = e + 1; i < n; ++i) {
        out.quads.push_back(l.quads[i]);
        if (i < l.rungs.size()) out.rungs.push_back(l.rungs[i]);
      }
      return stretch_is_sound(m, out, s - 1, s + walked.size());
    }
    inner.emplace_back(m.from(exit), m.to(exit));
    entry = m.twin(exit);
  }
  return false;
}

// Re-routes the lasso through what the edits since `mark` changed; for a closed lasso whose changed
// stretch runs over its start, the lasso is turned by half first. On success `l` is the re-routed
// lasso and [s, e] the stretch it now takes.
bool reroute_after(const Journal& j, std::size_t mark, const QuadMesh& m, RungLasso& l, std::size_t& s, std::size_t& e);

CommitCheck topological() {
  CommitCheck c;
  c.require_positive = false;
  return c;
}

bool apply_op(Journal& j, const CornerOp& op) {
  const QuadMesh& m = j.mesh();
  switch (op.kind) {
    case CornerOp::Kind::edge_swap: {
      HalfEdge h = m.find_half_edge(op.a, op.b);
      if (!h.is_valid()) h = m.find_half_edge(op.b, op.a);
      if (!h.is_valid()) return false;
      return swap_edge(j, h, op.clockwise ? Spin::clockwise : Spin::counter_clockwise, topological());
    }
    case CornerOp::Kind::face_open: {
      const HalfEdge ha = m.find_half_edge(op.a, op.b), hb = m.find_half_edge(op.a, op.c);
      if (!ha.is_valid() || !hb.is_valid()) return false;
      return open_face(j, ha, hb, topological()).is_valid();
    }
    case CornerOp::Kind::template_insertion: {
      if (m.is_deleted(op.quad)) return false;
      int k = -1;
      for (int i = 0; i < 4; ++i)
        if (m.corner(op.quad, i) == op.corner) k = i;
      if (k < 0) return false;
      CornerTemplate t;
      return insert_corner_template(j, op.quad, k, t, topological());
    }
  }
  return false;
}

// The lasso positions whose quads the journal records since `mark` changed or removed.
bool changed_span(const Journal& j, std::size_t mark, const RungLasso& l, std::size_t& s, std::size_t& e) {
  // Few records, a long loop: the records' quads are looked up in it.
  thread_local std::vector<std::uint32_t> changed;
  changed.clear();
  const auto& recs = j.records();
  for (std::size_t r = mark; r < recs.size(); ++r) {
    const EditRecord& rec = recs[r];
    if (rec.kind == EditRecord::Kind::set_corners || rec.kind == EditRecord::Kind::delete_quad) changed.push_back(rec.index);
  }
  if (changed.empty()) return false;
  std::sort(changed.begin(), changed.end());
  bool any = false;
  for (std::size_t k = 0; k < l.quads.size(); ++k) {
    if (!std::binary_search(changed.begin(), changed.end(), l.quads[k].idx())) continue;
    if (!any) s = k;
    e = k;
    any = true;
  }
  return any;
}

bool reroute_after(const Journal& j, std::size_t mark, const QuadMesh& m, RungLasso& l, std::size_t& s, std::size_t& e) {
  const std::size_t n = l.quads.size();
  RungLasso base = l;
  if (!changed_span(j, mark, base, s, e)) return false;
  if (base.closed && (s == 0 || e + 1 >= n || e - s + 1 > n / 2)) {
    base = rotated(base, n / 2);
    if (!changed_span(j, mark, base, s, e)) return false;
  }
  RungLasso out;
  if (!reroute(m, base, s, e, out)) return false;
  const long new_e = static_cast<long>(e) + static_cast<long>(out.quads.size()) - static_cast<long>(n);
  e = static_cast<std::size_t>(std::max(static_cast<long>(s), new_e));
  l = std::move(out);
  return true;
}

struct Window {
  std::vector<Quad> remove;
  std::vector<std::pair<Node, Node>> joins;
  std::vector<Node> focus;
};

// The quads and rungs of positions s-2..e+2 (clamped), focused on the rungs around s..e.
Window window(const RungLasso& l, std::size_t s, std::size_t e) {
  Window w;
  const std::size_t n = l.quads.size();
  const std::size_t lo = s >= 2 ? s - 2 : 0, hi = std::min(n - 1, e + 2);
  for (std::size_t k = lo; k <= hi; ++k) w.remove.push_back(l.quads[k]);
  for (std::size_t k = lo; k <= hi; ++k) {
    if (k < n_rungs(l) && (k < hi || l.closed)) w.joins.push_back(l.rungs[k]);
    if (k > 0 && k == lo) w.joins.push_back(l.rungs[k - 1]);
  }
  if (!l.closed && lo == 0) w.joins.push_back(l.first_end);
  if (!l.closed && hi == n - 1) w.joins.push_back(l.last_end);
  for (std::size_t k = s >= 1 ? s - 1 : 0; k <= e && k < n_rungs(l); ++k) {
    w.focus.push_back(l.rungs[k].first);
    w.focus.push_back(l.rungs[k].second);
  }
  return w;
}

// Higher is better. Quality first, but a stitch that makes a node of valence 6 or more loses to
// any that does not, and fewer merged nodes count as progress on a jagged stretch even while its
// quality is still hopeless (a long chain of corners only resolves after several operations).
double score(const Projection& p) {
  double s = p.min_quality;
  if (p.max_valence >= 6) s -= 2.0 + 0.1 * (p.max_valence - 5);
  if (p.max_group > 3) s -= 0.05 * static_cast<double>(p.max_group - 3);
  return s;
}

struct Trial {
  CornerOp op;
  double score = -1e300;
  Projection projection;
  std::size_t s = 0, e = 0;
};

}  // namespace

namespace {

// The options worth trying at corner position k of the lasso (whose next position k+1 may be a
// corner too, making a jagged pair).
std::vector<CornerOp> options_at(const QuadMesh& m, const RungLasso& l, std::size_t k, bool jagged_next,
                                 const QualityOpSet& ops) {
  std::vector<CornerOp> options;
  if (ops.face_open && jagged_next) {
    // Split a node of the rung between the two corners along two edges not of one quad.
    std::vector<HalfEdge> out;
    for (Node v : {l.rungs[k].first, l.rungs[k].second}) {
      if (m.is_boundary(v) || m.classification(v).dim != GeomDim::surface) continue;
      m.outgoing(v, out);
      const std::size_t val = out.size();
      if (val < 4) continue;
      for (std::size_t a = 0; a < val; ++a)
        for (std::size_t b = a + 2; b < val; ++b) {
          if ((b + 1) % val == a) continue;
          CornerOp op(CornerOp::Kind::face_open);
          op.a = v;
          op.b = m.to(out[a]);
          op.c = m.to(out[b]);
          options.push_back(op);
        }
    }
  }
  if (ops.edge_swap)
    for (std::size_t r : {k - 1, k})
      for (bool cw : {false, true}) {
        CornerOp op(CornerOp::Kind::edge_swap);
        op.a = l.rungs[r].first;
        op.b = l.rungs[r].second;
        op.clockwise = cw;
        options.push_back(op);
      }
  if (ops.template_insertion) {
    const auto in = entry_of(l, k), out = exit_of(l, k);
    Node i;
    for (Node x : {in.first, in.second})
      if (x == out.first || x == out.second) i = x;
    if (i.is_valid()) {
      CornerOp op(CornerOp::Kind::template_insertion);
      op.quad = l.quads[k];
      op.corner = i;
      options.push_back(op);
    }
  }
  return options;
}

std::size_t count_corners(const RungLasso& l) {
  std::size_t c = 0;
  for (std::size_t k = 0; k < l.quads.size(); ++k) c += corner_at(l, k);
  return c;
}

}  // namespace

LassoPlan plan_lasso(Journal& j, const Lasso& lasso, const Geometry* geometry, const PlanOptions& opt) {
  const QuadMesh& m = j.mesh();
  LassoPlan plan;
  plan.lasso = to_rungs(m, lasso);
  plan.projection = project_pull(m, plan.lasso.quads, plan.lasso.joins(), geometry, opt.projection);
  plan.removed = plan.projection.removed > plan.projection.valence_repairs ? plan.projection.removed - plan.projection.valence_repairs : 0;
  plan.corners_left = count_corners(plan.lasso);
  if (!plan.projection.legal || !opt.ops.any() || plan.lasso.quads.size() < 4 || plan.corners_left == 0) return plan;

  RungLasso l = plan.lasso;
  if (l.closed) {
    // Start on a straight stretch (two straight quads in a row), so no corner run wraps round.
    const std::size_t n = l.quads.size();
    std::size_t rot = n;
    for (std::size_t k = 0; k < n && rot == n; ++k)
      if (!corner_at(l, k) && !corner_at(l, (k + n - 1) % n)) rot = k;
    if (rot == n) return plan;
    l = rotated(l, rot);
  }
  const RungLasso start = l;

  // Sweep along the loop: at each corner whose local projection falls short, try every option
  // (for real, then undone) and keep the best; it stays applied while the sweep goes on, so the
  // corners after it are judged on the mesh as it will be. A second sweep, with the loop turned
  // by half, reaches the corners next to where the first one started. Everything is undone at
  // the end.
  const std::size_t plan_mark = j.mark();
  const std::size_t before_quads = m.n_quads();
  std::vector<CornerOp> kept;
  std::set<std::uint32_t> tried;  // corner quads already judged
  for (int sweep = 0; sweep < 2; ++sweep) {
    bool restart = true;
    while (restart) {
      restart = false;
      for (std::size_t k = 2; k + 2 < l.quads.size(); ++k) {
        if (!corner_at(l, k) || !tried.insert(l.quads[k].idx()).second) continue;
        const bool jagged_next = k + 3 < l.quads.size() && corner_at(l, k + 1);
        const Window w0 = window(l, k, jagged_next ? k + 1 : k);
        const Projection base = project_pull(m, w0.remove, w0.joins, geometry, opt.projection, w0.focus);
        if (!base.legal ||
            (!opt.ops.everywhere && !opt.ops.straighten && base.min_quality >= opt.min_quality && base.max_valence < 6))
          continue;
        Trial best;
        RungLasso best_routed;
        for (const CornerOp& op : options_at(m, l, k, jagged_next, opt.ops)) {
          const std::size_t mark = j.mark();
          if (!apply_op(j, op)) continue;
          std::size_t s = 0, e = 0;
          RungLasso routed = l;
          if (reroute_after(j, mark, m, routed, s, e)) {
            const Window w = window(routed, s, std::max(s, e));
            const Projection p = project_pull(m, w.remove, w.joins, geometry, opt.projection, w.focus);
            const bool straighter = count_corners(routed) < count_corners(l);
            if (p.legal && (!opt.ops.straighten || straighter) && score(p) > best.score) {
              best.op = op;
              best.score = score(p);
              best.projection = p;
              best_routed = std::move(routed);
            }
          }
          j.undo_to(mark);
        }
        const bool better = opt.ops.straighten ? best.score > -1e299 : best.score > score(base) + 1e-9;
        if (better && apply_op(j, best.op)) {
          best.op.quality_before = base.min_quality;
          best.op.quality_after = best.projection.min_quality;
          kept.push_back(best.op);
          l = best_routed;
          restart = true;  // the loop changed: scan it again (judged corners are not tried twice)
          break;
        }
      }
    }
    if (!l.closed) break;
    l = rotated(l, l.quads.size() / 2);
  }
  if (kept.empty()) {
    j.undo_to(plan_mark);
    return plan;
  }
  const Projection full = project_pull(m, l.quads, l.joins(), geometry, opt.projection);
  const std::size_t added = m.n_quads() > before_quads ? m.n_quads() - before_quads : 0;
  const std::size_t corners_left = count_corners(l);
  j.undo_to(plan_mark);
  if (!full.legal || (!opt.ops.straighten && score(full) <= score(plan.projection))) return plan;
  // The operations are re-applied in this order at pull time; they refer to nodes and quads, but
  // re-routing needs the rotated order the sweep used.
  plan.lasso = start;
  plan.ops = kept;
  plan.projection = full;
  plan.removed = full.removed > added + full.valence_repairs ? full.removed - added - full.valence_repairs : 0;
  plan.corners_left = corners_left;
  return plan;
}

bool apply_corner_ops(Journal& j, const LassoPlan& plan, RungLasso& routed) {
  routed = plan.lasso;
  for (const CornerOp& op : plan.ops) {
    const std::size_t mark = j.mark();
    if (!apply_op(j, op)) return false;
    std::size_t s = 0, e = 0;
    if (!reroute_after(j, mark, j.mesh(), routed, s, e)) return false;
  }
  return true;
}

}  // namespace quadlasso
