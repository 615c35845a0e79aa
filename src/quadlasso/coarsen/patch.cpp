#include "quadlasso/coarsen/patch.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>

#include "quadlasso/core/quality.h"
#include "quadlasso/core/scratch.h"

namespace quadlasso {

namespace {

// A lasso of the mesh in the patch's numbering (quads keep their corner order, so half-edges map
// by corner). False when one of its quads is not in the patch.
bool to_local(const StampMap<std::uint32_t>& local, const Lasso& l, Lasso& out) {
  out = Lasso{};
  out.closed = l.closed;
  out.origin = l.origin;
  out.family = l.family;
  auto quad = [&](Quad q, Quad& lq) {
    const std::uint32_t* i = local.find(q.idx());
    if (i == nullptr) return false;
    lq = Quad(*i);
    return true;
  };
  auto half = [&](HalfEdge h, HalfEdge& lh) {
    if (!h.is_valid()) {
      lh = HalfEdge();
      return true;
    }
    Quad lq;
    if (!quad(quad_of(h), lq)) return false;
    lh = half_edge(lq, corner_of(h));
    return true;
  };
  out.quads.resize(l.quads.size());
  for (std::size_t k = 0; k < l.quads.size(); ++k)
    if (!quad(l.quads[k], out.quads[k])) return false;
  out.exits.resize(l.exits.size());
  for (std::size_t k = 0; k < l.exits.size(); ++k)
    if (!half(l.exits[k], out.exits[k])) return false;
  return half(l.first_end, out.first_end) && half(l.last_end, out.last_end);
}

bool frozen(const SubMesh& sub, Node v) { return v.idx() < sub.frozen.size() && sub.frozen[v.idx()] != 0; }

// Whether the edits since `mark` touch a frozen node: move, merge, reclassify it, or change which
// quads it has (the patch does not see all of them, so it cannot judge such a change).
bool touches_frozen(const Journal& j, std::size_t mark, const SubMesh& sub) {
  const QuadMesh& m = j.mesh();
  const auto& recs = j.records();
  for (std::size_t r = mark; r < recs.size(); ++r) {
    const EditRecord& rec = recs[r];
    switch (rec.kind) {
      case EditRecord::Kind::move_node:
      case EditRecord::Kind::delete_node:
      case EditRecord::Kind::set_class:
        if (frozen(sub, Node(rec.index))) return true;
        break;
      case EditRecord::Kind::add_quad:
      case EditRecord::Kind::delete_quad:
        if (rec.index < m.quad_capacity())
          for (int k = 0; k < 4; ++k)
            if (frozen(sub, m.corner(Quad(rec.index), k))) return true;
        break;
      case EditRecord::Kind::set_corners: {
        // The frozen corners before and after must be the same nodes.
        const auto now = m.corners(Quad(rec.index));
        const auto was = rec.corners();
        for (Node a : was)
          if (frozen(sub, a) && std::find(now.begin(), now.end(), a) == now.end()) return true;
        for (Node b : now)
          if (frozen(sub, b) && std::find(was.begin(), was.end(), b) == was.end()) return true;
        break;
      }
      default:
        break;
    }
  }
  return false;
}

// The net change since `mark`: every entity a record names, in its state now.
void capture(const Journal& j, std::size_t mark, PatchDelta& d) {
  const QuadMesh& m = j.mesh();
  thread_local StampSet seen_nodes, seen_quads, seen_lines;
  seen_nodes.clear();
  seen_quads.clear();
  seen_lines.clear();
  std::vector<std::uint32_t> nodes, quads, lines;
  const auto& recs = j.records();
  for (std::size_t r = mark; r < recs.size(); ++r) {
    const EditRecord& rec = recs[r];
    switch (rec.kind) {
      case EditRecord::Kind::add_node:
      case EditRecord::Kind::delete_node:
      case EditRecord::Kind::move_node:
      case EditRecord::Kind::set_class:
        if (seen_nodes.insert(rec.index)) nodes.push_back(rec.index);
        break;
      case EditRecord::Kind::add_quad:
      case EditRecord::Kind::delete_quad:
      case EditRecord::Kind::set_corners:
        if (seen_quads.insert(rec.index)) quads.push_back(rec.index);
        break;
      case EditRecord::Kind::add_line:
      case EditRecord::Kind::delete_line:
      case EditRecord::Kind::set_line_nodes:
        if (seen_lines.insert(rec.index)) lines.push_back(rec.index);
        break;
    }
  }
  std::sort(nodes.begin(), nodes.end());
  std::sort(quads.begin(), quads.end());
  std::sort(lines.begin(), lines.end());
  // Exactly as long as needed: a big cluster's delta holds a node state for every node it moved
  // until it is written (a growing vector would keep up to twice that).
  d.nodes.reserve(nodes.size());
  d.quads.reserve(quads.size());
  d.lines.reserve(lines.size());
  for (std::uint32_t i : nodes) {
    PatchDelta::NodeState s;
    s.local = i;
    s.live = i < m.node_capacity() && !m.is_deleted(Node(i));
    if (s.live) {
      s.pos = m.position(Node(i));
      s.cls = m.classification(Node(i));
    }
    d.nodes.push_back(s);
  }
  for (std::uint32_t i : quads) {
    PatchDelta::QuadState s;
    s.local = i;
    s.live = i < m.quad_capacity() && !m.is_deleted(Quad(i));
    if (s.live) {
      for (int k = 0; k < 4; ++k) s.corners[static_cast<std::size_t>(k)] = m.corner(Quad(i), k).idx();
      s.surface = m.surface(Quad(i));
    }
    d.quads.push_back(s);
  }
  for (std::uint32_t i : lines) {
    PatchDelta::LineState s;
    s.local = i;
    s.live = i < m.line_capacity() && !m.is_deleted(Line(i));
    if (s.live) {
      const auto ln = m.line_nodes(Line(i));
      s.nodes = {ln[0].idx(), ln[1].idx()};
      s.curve = m.curve(Line(i));
    }
    d.lines.push_back(s);
  }
}

}  // namespace

double footprint_floor(const QuadMesh& m, const std::vector<Quad>& quads, double asked, const std::vector<double>* quality) {
  thread_local StampSet seen;
  thread_local std::vector<Quad> fan;
  seen.clear();
  double worst = asked;
  for (Quad q : quads) {
    if (m.is_deleted(q)) continue;
    for (int k = 0; k < 4; ++k) {
      m.quads_around(m.corner(q, k), fan);
      for (Quad f : fan)
        if (seen.insert(f.idx())) {
          const double known = quality && f.idx() < quality->size() ? (*quality)[f.idx()] : std::nan("");
          worst = std::min(worst, std::isnan(known) ? scaled_jacobian(m, f) : known);
        }
    }
  }
  return worst;
}

double worst_before(const Journal& j, std::size_t mark, std::size_t quads_at_mark) {
  const QuadMesh& m = j.mesh();
  const auto& recs = j.records();
  // The first record of a node's move or a quad's corners holds its state at `mark`.
  thread_local StampMap<std::size_t> first_move, first_corners;
  thread_local StampSet seen;
  thread_local std::vector<Quad> fan;
  thread_local std::vector<Quad> quads;
  first_move.clear();
  first_corners.clear();
  seen.clear();
  quads.clear();
  const std::size_t nodes_at_mark = [&] {
    for (std::size_t r = mark; r < recs.size(); ++r)
      if (recs[r].kind == EditRecord::Kind::add_node) return recs[r].high_water_node();
    return m.node_capacity();
  }();
  auto add = [&](std::uint32_t q) {
    if (q < quads_at_mark && seen.insert(q)) quads.push_back(Quad(q));
  };
  for (std::size_t r = mark; r < recs.size(); ++r) {
    const EditRecord& rec = recs[r];
    switch (rec.kind) {
      case EditRecord::Kind::move_node:
        first_move.get(rec.index, r);
        break;
      case EditRecord::Kind::set_corners:
        first_corners.get(rec.index, r);
        add(rec.index);
        break;
      case EditRecord::Kind::delete_quad:
        add(rec.index);
        break;
      default:
        break;
    }
  }
  // Quads at a moved node that kept their corners (the others are in already).
  for (std::size_t r = mark; r < recs.size(); ++r) {
    const EditRecord& rec = recs[r];
    if (rec.kind != EditRecord::Kind::move_node || rec.index >= nodes_at_mark || m.is_deleted(Node(rec.index))) continue;
    m.quads_around(Node(rec.index), fan);
    for (Quad f : fan) add(f.idx());
  }
  double worst = 2.0;
  for (Quad q : quads) {
    std::array<Node, 4> c = m.corners(q);
    if (const std::size_t* r = first_corners.find(q.idx())) c = recs[*r].corners();
    std::array<Vec3, 4> p;
    for (std::size_t k = 0; k < 4; ++k) {
      const std::size_t* r = first_move.find(c[k].idx());
      p[k] = r ? recs[*r].pos() : m.position(c[k]);
    }
    worst = std::min(worst, scaled_jacobian(p, m.normal(q)));
  }
  return worst;
}

std::vector<Quad> patch_quads(const QuadMesh& m, const std::vector<Quad>& seeds, int radius) {
  thread_local StampSet in;
  thread_local std::vector<Quad> frontier, next, fan;
  in.clear();
  std::vector<Quad> out;
  frontier.clear();
  for (Quad q : seeds)
    if (!m.is_deleted(q) && in.insert(q.idx())) frontier.push_back(q);
  out = frontier;
  for (int r = 0; r < radius && !frontier.empty(); ++r) {
    next.clear();
    for (Quad q : frontier)
      for (int k = 0; k < 4; ++k) {
        m.quads_around(m.corner(q, k), fan);
        for (Quad f : fan)
          if (in.insert(f.idx())) next.push_back(f);
      }
    out.insert(out.end(), next.begin(), next.end());
    frontier.swap(next);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Sharing groups refused at least this large are tried again in halves (make_pulls).
constexpr std::size_t kBisectFrom = 16;

// The lassos in groups of those that share a quad, or a unit (PatchPull::unit), directly or
// through others; each group in increasing order, the groups by their first lasso.
std::vector<std::vector<std::size_t>> sharing_groups(const std::vector<Lasso>& lassos, const std::vector<std::uint32_t>& unit) {
  std::vector<std::size_t> parent(lassos.size());
  for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = i;
  auto root = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  // Lassos of one unit stay together (they are listed side by side).
  for (std::size_t i = 1; i < lassos.size() && i < unit.size(); ++i)
    if (unit[i] == unit[i - 1]) {
      const std::size_t a = root(i), b = root(i - 1);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  thread_local StampMap<std::uint32_t> owner;
  owner.clear();
  for (std::size_t i = 0; i < lassos.size(); ++i)
    for (Quad q : lassos[i].quads) {
      bool fresh = false;
      const std::uint32_t o = owner.get(q.idx(), static_cast<std::uint32_t>(i), &fresh);
      if (fresh) continue;
      const std::size_t a = root(i), b = root(o);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  std::vector<std::vector<std::size_t>> groups;
  std::vector<std::size_t> index_of(lassos.size(), SIZE_MAX);
  for (std::size_t i = 0; i < lassos.size(); ++i) {
    const std::size_t r = root(i);
    if (index_of[r] == SIZE_MAX) {
      index_of[r] = groups.size();
      groups.emplace_back();
    }
    groups[index_of[r]].push_back(i);
  }
  return groups;
}

namespace {

// The pulls of a patch by work_patch's rules, on journal `j` (a patch's copy, or the mesh itself:
// work_in_place). `lassos_of(k, out)` puts pull k's lassos into `out` in j's numbering (false:
// the pull is refused). Each lasso must still be a loop of the mesh as it is; those planned with
// operations get them; the lassos of a pull are pulled together, else (`singly_if_refused`, or
// `one_by_one`) group by group of lassos that share a quad. A pull that removes nothing, leaves
// less than its floor or touches `frozen`'s rim (when given) is undone. After each other pull,
// `keep(delta, mark)` gets its figures (`mark`: the journal's before it); false undoes it and
// ends the patch, every lasso not yet pulled counted as held back.
template <class LassosOf, class Keep>
void make_pulls(Journal& j, const SubMesh* frozen, const std::vector<PatchPull>& pulls, const PatchOptions& opt,
                const PullOptions& po, const LassosOf& lassos_of, const Keep& keep, std::size_t& refused,
                std::size_t& held_back, std::vector<std::uint8_t>& accepted) {
  const QuadMesh& m = j.mesh();
  accepted.assign(pulls.size(), 0);
  bool stopped = false;
  std::vector<Lasso> lassos;
  for (std::size_t k = 0; k < pulls.size(); ++k) {
    const PatchPull& pull = pulls[k];
    if (stopped) {
      held_back += pull.lassos.size();
      continue;
    }
    if (!lassos_of(k, lassos)) {
      refused += pull.lassos.size();
      continue;
    }
    // 1: pulled; 0: refused; -1: `keep` said no (the patch ends).
    auto attempt = [&](const std::vector<std::size_t>& which) -> int {
      // A lasso is a loop of half-edges found on the mesh as it was at the start of the pass.
      // Pulls written since (earlier pulls of this patch, or of patches written before it) may
      // have changed its quads: a doublet removed at the end of a chain gives its quad new
      // corners, and the loop's half-edges then name other edges (one such loop turned back on
      // itself, and its stitch opened a hole in the mesh). Such a lasso is refused; a later pass
      // finds it again on the mesh as it is.
      for (std::size_t i : which)
        if (!lasso_defect(m, lassos[i]).empty()) return 0;
      std::vector<LassoPlan> plans(which.size());
      for (std::size_t i = 0; i < which.size(); ++i) {
        const Lasso& l = lassos[which[i]];
        if (pull.plan_ops[which[i]]) {
          // Operations where the plain stitch falls short of the lasso's own floor (as planned
          // for the selection: coarsen.cpp).
          PlanOptions plan = opt.plan;
          plan.min_quality = footprint_floor(m, l.quads, pull.floor);
          if (pull.plan_ops[which[i]] == 2) plan.ops.straighten = true;
          plans[i] = plan_lasso(j, l, opt.geometry, plan);
          if (!plans[i].projection.legal) return 0;
          if (plan.ops.straighten && plans[i].corners_left > 0) return 0;
        } else {
          plans[i].lasso = to_rungs(m, l);
        }
      }
      std::vector<const LassoPlan*> ptrs;
      for (const LassoPlan& pl : plans) ptrs.push_back(&pl);
      const std::size_t mark = j.mark();
      const std::size_t quads_at_mark = m.quad_capacity();
      const PullOutcome out = pull_lassos(j, ptrs, opt.geometry, po);
      if (!out.ok) return 0;
      // A pull whose operations add as many quads as it removes is no coarsening; one that leaves
      // its footprint worse than both the quality asked and the footprint's own worst is refused.
      const double floor = std::min(pull.floor, worst_before(j, mark, quads_at_mark));
      if (out.removed == 0 || out.min_quality < floor - kFloorSlack || (frozen != nullptr && touches_frozen(j, mark, *frozen))) {
        j.undo_to(mark);
        return 0;
      }
      PatchDelta d;
      d.pull = k;
      d.lassos = which.size();
      d.removed = out.removed;
      d.min_quality = out.min_quality;
      d.floor = floor;
      d.valence_repairs = out.valence_repairs;
      for (const CornerOp& op : out.ops) {
        if (op.kind == CornerOp::Kind::edge_swap) ++d.edge_swaps;
        if (op.kind == CornerOp::Kind::face_open) ++d.face_opens;
        if (op.kind == CornerOp::Kind::template_insertion) ++d.templates;
      }
      if (!keep(d, mark)) {
        j.undo_to(mark);
        return -1;
      }
      accepted[k] = 1;
      return 1;
    };
    // What a group's attempt gave, counted: false when the patch ends.
    auto tally = [&](int r, std::size_t n) {
      if (r == 0) refused += n;
      if (r < 0) {
        stopped = true;
        held_back += n;
      }
      return r >= 0;
    };
    std::vector<std::size_t> all(lassos.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
    if (!pull.one_by_one) {
      const int r = attempt(all);
      if (r != 0 || all.size() == 1 || !pull.singly_if_refused) {
        tally(r, all.size());
        continue;
      }
    }
    // One by one, except lassos that share a quad (a corner quad two lassos share is gone after
    // the first pull: they only stitch together). A group of kBisectFrom lassos or more whose
    // stitch is refused is tried again in halves, and each half that is refused in halves again:
    // any part of a group can be pulled (a lasso of the other part that shared one of its quads
    // is no longer a loop, and is refused by itself), so that one lasso short of its floor, or a
    // node of too high valence that cannot be split, costs its own pull and not a chain of
    // thousands. A smaller group refused is left whole to the pass's repair rounds, which give
    // its neighbours their chance (a part of it pulled would make them stale).
    std::function<void(const std::vector<std::size_t>&)> pull_group = [&](const std::vector<std::size_t>& g) {
      if (stopped) {
        held_back += g.size();
        return;
      }
      const int r = attempt(g);
      // Halves that keep each unit whole: the cut nearest the middle between two units.
      const auto same_unit = [&](std::size_t a, std::size_t b) {
        return a < pull.unit.size() && b < pull.unit.size() && pull.unit[a] == pull.unit[b];
      };
      std::size_t cut = g.size();
      if (r == 0 && g.size() >= kBisectFrom)
        for (std::size_t d = 0; d < g.size() && cut == g.size(); ++d)
          for (const std::size_t c : {g.size() / 2 + d, g.size() / 2 - std::min(d, g.size() / 2)})
            if (c > 0 && c < g.size() && !same_unit(g[c - 1], g[c])) {
              cut = c;
              break;
            }
      if (cut == g.size()) {  // pulled, stopped, too small to halve, or one unit
        tally(r, g.size());
        return;
      }
      pull_group(std::vector<std::size_t>(g.begin(), g.begin() + static_cast<std::ptrdiff_t>(cut)));
      pull_group(std::vector<std::size_t>(g.begin() + static_cast<std::ptrdiff_t>(cut), g.end()));
    };
    for (const std::vector<std::size_t>& g : sharing_groups(lassos, pull.unit)) pull_group(g);
  }
}

}  // namespace

PatchResult work_patch(const Journal& j, const std::vector<Quad>& quads, const std::vector<PatchPull>& pulls,
                       const PatchOptions& opt) {
  const QuadMesh& gm = j.mesh();
  PatchResult res;
  std::vector<Line> lines;
  for (Quad q : quads)
    for (int k = 0; k < 4; ++k) j.lines_at(gm.corner(q, k), lines);
  std::sort(lines.begin(), lines.end());
  lines.erase(std::unique(lines.begin(), lines.end()), lines.end());
  gm.extract(quads, lines, res.sub);
  QuadMesh& lm = res.sub.mesh;
  std::vector<std::uint8_t> movable(lm.node_capacity(), 0);
  for (std::size_t i = 0; i < movable.size(); ++i) {
    const Node g = res.sub.node[i];
    const bool region = opt.movable == nullptr || g.idx() >= opt.movable->size() || (*opt.movable)[g.idx()] != 0;
    movable[i] = !res.sub.frozen[i] && region;
    // A node the run may not move (outside the region: a quad a corner operation made may have it)
    // is kept where it is if a stitch merges it, like a model point.
    if (!region) lm.set_fixed(Node(static_cast<std::uint32_t>(i)));
  }
  thread_local StampMap<std::uint32_t> local;
  local.clear();
  for (std::uint32_t i = 0; i < quads.size(); ++i) local.set(quads[i].idx(), i);

  Journal lj(lm);
  PullOptions po = opt.pull;
  po.movable = &movable;  // nodes made in the patch lie beyond its end: they may move
  std::size_t held_back = 0;  // (nothing is: every pull that keeps its floor is kept)
  make_pulls(
      lj, &res.sub, pulls, opt, po,
      [&](std::size_t k, std::vector<Lasso>& out) {
        out.assign(pulls[k].lassos.size(), Lasso{});
        for (std::size_t i = 0; i < out.size(); ++i)
          if (!to_local(local, *pulls[k].lassos[i], out[i])) return false;
        return true;
      },
      [&](PatchDelta& d, std::size_t mark) {
        capture(lj, mark, d);
        res.deltas.push_back(std::move(d));
        return true;
      },
      res.refused_lassos, held_back, res.accepted);
  return res;
}

InPlaceResult work_in_place(Journal& j, const std::vector<Quad>& quads, const std::vector<PatchPull>& pulls,
                            const PatchOptions& opt, const std::function<bool(const PatchDelta&, std::size_t)>& accept) {
  QuadMesh& m = j.mesh();
  InPlaceResult res;
  // The patch's nodes the run may not move are kept in place if a stitch merges them, as in a
  // patch copy (work_patch); only those this call marks are unmarked at the end.
  std::vector<Node> marked;
  for (Quad q : quads)
    for (int k = 0; k < 4; ++k) {
      const Node v = m.corner(q, k);
      const bool region = opt.movable == nullptr || v.idx() >= opt.movable->size() || (*opt.movable)[v.idx()] != 0;
      if (!region && !m.is_fixed(v)) {
        m.set_fixed(v);
        marked.push_back(v);
      }
    }
  PullOptions po = opt.pull;
  po.movable = opt.movable;
  make_pulls(
      j, nullptr, pulls, opt, po,
      [&](std::size_t k, std::vector<Lasso>& out) {
        out.clear();
        for (const Lasso* l : pulls[k].lassos) out.push_back(*l);
        return true;
      },
      [&](const PatchDelta& d, std::size_t mark) { return accept(d, mark); }, res.refused_lassos, res.held_back,
      res.accepted);
  for (Node v : marked) m.set_fixed(v, false);
  return res;
}

PatchPlan plan_in_patch(const Journal& j, const Lasso& lasso, int radius, const Geometry* geometry, const PlanOptions& options) {
  const QuadMesh& gm = j.mesh();
  const std::vector<Quad> quads = patch_quads(gm, lasso.quads, radius);
  std::vector<Line> lines;
  for (Quad q : quads)
    for (int k = 0; k < 4; ++k) j.lines_at(gm.corner(q, k), lines);
  std::sort(lines.begin(), lines.end());
  lines.erase(std::unique(lines.begin(), lines.end()), lines.end());
  thread_local SubMesh sub;
  gm.extract(quads, lines, sub);
  thread_local StampMap<std::uint32_t> local;
  local.clear();
  for (std::uint32_t i = 0; i < quads.size(); ++i) local.set(quads[i].idx(), i);
  PatchPlan out;
  Lasso l;
  if (!to_local(local, lasso, l)) return out;
  Journal lj(sub.mesh);
  const LassoPlan plan = plan_lasso(lj, l, geometry, options);
  out.legal = plan.projection.legal;
  out.has_ops = !plan.ops.empty();
  out.removed = plan.removed;
  out.quality = plan.projection.min_quality;
  out.corners_left = plan.corners_left;
  return out;
}

bool apply_patch_delta(Journal& j, const PatchResult& patch, const PatchDelta& delta, PatchMap& map) {
  const QuadMesh& m = j.mesh();
  if (map.node.empty() && map.quad.empty()) {
    map.node = patch.sub.node;
    map.quad = patch.sub.quad;
    map.line = patch.sub.line;
  }
  // Entries this delta makes, to forget if the mesh refuses it.
  std::vector<std::uint32_t> made_nodes, made_quads, made_lines;
  auto node = [&](std::uint32_t local) { return local < map.node.size() ? map.node[local] : Node(); };
  Transaction tx(j);
  std::vector<Node> deletes;
  for (const PatchDelta::NodeState& s : delta.nodes) {
    const Node g = node(s.local);
    if (!g.is_valid()) {
      if (!s.live) continue;  // made and removed again in the patch
      if (map.node.size() <= s.local) map.node.resize(s.local + 1);
      map.node[s.local] = j.add_node(s.pos, s.cls);
      made_nodes.push_back(s.local);
      continue;
    }
    if (!s.live) {
      deletes.push_back(g);
      continue;
    }
    if (m.position(g) != s.pos) j.move_node(g, s.pos);
    if (m.classification(g) != s.cls) j.set_class(g, s.cls);
  }
  bool ok = true;
  for (const PatchDelta::QuadState& s : delta.quads) {
    const Quad g = s.local < map.quad.size() ? map.quad[s.local] : Quad();
    std::array<Node, 4> corners{};
    if (s.live)
      for (std::size_t k = 0; k < 4; ++k) {
        corners[k] = node(s.corners[k]);
        ok = ok && corners[k].is_valid();
      }
    if (!ok) break;
    if (!g.is_valid()) {
      if (!s.live) continue;
      if (map.quad.size() <= s.local) map.quad.resize(s.local + 1);
      map.quad[s.local] = j.add_quad(corners, s.surface);
      made_quads.push_back(s.local);
      continue;
    }
    if (!s.live) j.delete_quad(g);
    else if (m.corners(g) != corners) j.set_corners(g, corners);
  }
  for (const PatchDelta::LineState& s : delta.lines) {
    if (!ok) break;
    const Line g = s.local < map.line.size() ? map.line[s.local] : Line();
    const Node a = s.live ? node(s.nodes[0]) : Node(), b = s.live ? node(s.nodes[1]) : Node();
    if (s.live && (!a.is_valid() || !b.is_valid())) {
      ok = false;
      break;
    }
    if (!g.is_valid()) {
      if (!s.live) continue;
      if (map.line.size() <= s.local) map.line.resize(s.local + 1);
      map.line[s.local] = j.add_line(a, b, s.curve);
      made_lines.push_back(s.local);
      continue;
    }
    if (!s.live) j.delete_line(g);
    else if (m.line_nodes(g) != std::array<Node, 2>{a, b}) j.set_line_nodes(g, a, b);
  }
  if (ok)
    for (Node v : deletes) j.delete_node(v);
  // The patch checked the quality; the mesh checks that the change fits where it goes.
  CommitCheck check;
  check.require_positive = false;
  check.allow_doublets = true;
  if (ok && tx.commit(check)) return true;
  tx.rollback();  // (a refused commit has rolled back already)
  for (std::uint32_t i : made_nodes) map.node[i] = Node();
  for (std::uint32_t i : made_quads) map.quad[i] = Quad();
  for (std::uint32_t i : made_lines) map.line[i] = Line();
  return false;
}

}  // namespace quadlasso
