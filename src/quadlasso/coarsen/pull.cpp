#include "quadlasso/coarsen/pull.h"

#include <algorithm>
#include <iterator>

#include "quadlasso/core/quality.h"
#include "quadlasso/ops/collapse.h"
#include "quadlasso/ops/doublet.h"
#include "quadlasso/ops/face_open.h"
#include "quadlasso/smooth/smooth.h"

namespace quadlasso {

namespace {

// The worst scaled Jacobian of every live quad the edits since `mark` changed, added or moved a
// corner of.
double worst_since(const Journal& j, std::size_t mark) {
  const QuadMesh& m = j.mesh();
  thread_local std::vector<Quad> quads, fan;
  quads.clear();
  const auto& recs = j.records();
  for (std::size_t r = mark; r < recs.size(); ++r) {
    const EditRecord& rec = recs[r];
    switch (rec.kind) {
      case EditRecord::Kind::add_quad:
      case EditRecord::Kind::set_corners:
        if (rec.index < m.quad_capacity()) quads.push_back(Quad(rec.index));
        break;
      case EditRecord::Kind::move_node:
      case EditRecord::Kind::add_node:
        if (rec.index < m.node_capacity() && !m.is_deleted(Node(rec.index))) {
          m.quads_around(Node(rec.index), fan);
          quads.insert(quads.end(), fan.begin(), fan.end());
        }
        break;
      default:
        break;
    }
  }
  std::sort(quads.begin(), quads.end());
  quads.erase(std::unique(quads.begin(), quads.end()), quads.end());
  double w = 2.0;
  for (Quad q : quads)
    if (!m.is_deleted(q)) w = std::min(w, scaled_jacobian(m, q));
  return w;
}

// Splits an interior node of too high valence in two by a face open along two opposite edges,
// choosing the pair that leaves the best quads after a local smoothing.
template <class Movable>
bool split_node(Journal& j, Node v, const Geometry* geometry, int iterations, const Movable& movable) {
  QuadMesh& m = j.mesh();
  std::vector<HalfEdge> out;
  m.outgoing(v, out);
  const std::size_t val = out.size();
  if (val < 4) return false;
  CommitCheck topo;
  topo.require_positive = false;
  auto attempt = [&](std::size_t offset) {
    const Quad fresh = open_face(j, out[offset], out[(offset + val / 2) % val], topo);
    if (!fresh.is_valid()) return false;
    std::vector<Node> local{v, m.corner(fresh, 2)};
    std::vector<Node> nb;
    for (Node x : {v, m.corner(fresh, 2)}) {
      m.neighbours(x, nb);
      for (Node y : nb)
        if (m.classification(y).dim == GeomDim::surface && !m.is_boundary(y) && movable(y)) local.push_back(y);
    }
    std::sort(local.begin(), local.end());
    local.erase(std::unique(local.begin(), local.end()), local.end());
    SmoothOptions so;
    so.iterations = iterations;
    smooth_nodes(j, local, geometry, so);
    return true;
  };
  double best = -3;
  std::size_t best_offset = val;
  for (std::size_t offset = 0; offset < (val + 1) / 2; ++offset) {
    const std::size_t mark = j.mark();
    m.outgoing(v, out);
    if (attempt(offset)) {
      const double w = worst_since(j, mark);
      if (w > best) {
        best = w;
        best_offset = offset;
      }
    }
    j.undo_to(mark);
  }
  if (best_offset == val) return false;
  m.outgoing(v, out);
  return attempt(best_offset);
}

}  // namespace

PullOutcome pull_lasso(Journal& j, const LassoPlan& plan, const Geometry* geometry, const PullOptions& opt) {
  return pull_lassos(j, {&plan}, geometry, opt);
}

PullOutcome pull_lassos(Journal& j, const std::vector<const LassoPlan*>& plans, const Geometry* geometry,
                        const PullOptions& opt) {
  PullOutcome out;
  QuadMesh& m = j.mesh();
  const std::size_t mark = j.mark();
  const std::size_t before = m.n_quads();
  auto fail = [&](const std::string& why) {
    j.undo_to(mark);
    out = PullOutcome{};
    out.why = why;
    return out;
  };
  std::vector<Quad> quads;
  std::vector<std::pair<Node, Node>> joins;
  for (const LassoPlan* plan : plans) {
    RungLasso routed;
    if (!apply_corner_ops(j, *plan, routed)) return fail("a corner operation was refused");
    quads.insert(quads.end(), routed.quads.begin(), routed.quads.end());
    const auto js = routed.joins();
    joins.insert(joins.end(), js.begin(), js.end());
    out.ops.insert(out.ops.end(), plan->ops.begin(), plan->ops.end());
  }
  std::sort(quads.begin(), quads.end());
  quads.erase(std::unique(quads.begin(), quads.end()), quads.end());
  CollapsePlan cp = plan_collapse(m, quads, joins, geometry);
  if (!cp.ok()) return fail(cp.refusal);
  CommitCheck topo;
  topo.require_positive = false;
  // Nodes of the lasso that no rung joins keep their place but lose quads; one that had three
  // quads around it, two of them pulled, is left with two: a doublet, removed right after.
  std::vector<Node> grouped;
  for (const MergeGroup& g : cp.groups) grouped.insert(grouped.end(), g.nodes.begin(), g.nodes.end());
  std::sort(grouped.begin(), grouped.end());
  std::vector<Node> loose;
  for (Quad q : quads)
    for (int k = 0; k < 4; ++k)
      if (!std::binary_search(grouped.begin(), grouped.end(), m.corner(q, k))) loose.push_back(m.corner(q, k));
  // What must stay inside the mesh: the loose nodes and the merged nodes of groups that are all
  // interior (a stitch that opened a hole in the mesh would leave some of them on a new boundary).
  std::vector<Node> interior;
  for (Node v : loose)
    if (!m.is_boundary(v)) interior.push_back(v);
  for (const MergeGroup& g : cp.groups)
    if (std::none_of(g.nodes.begin(), g.nodes.end(), [&](Node v) { return m.is_boundary(v); })) interior.push_back(g.keep);
  {
    CommitCheck allow = topo;
    allow.allow_doublets = true;
    Transaction tx(j);
    apply_collapse_edits(j, cp);
    if (!tx.commit(allow)) return fail("the stitch would not leave a valid mesh");
  }
  // From here on the plan is read as its groups' kept nodes only (a lattice's plan across half a
  // 1M-quad square is about 30 MB).
  std::vector<Node> keeps;
  keeps.reserve(cp.groups.size());
  for (const MergeGroup& g : cp.groups) keeps.push_back(g.keep);
  cp = CollapsePlan{};
  // Doublets left by the stitch, and the chains their removal leaves (ops/doublet.h).
  std::vector<Node> watched = loose;
  if (!remove_doublets(j, loose, topo, &watched)) return fail("the stitch leaves a doublet");
  for (Node v : interior)
    if (!m.is_deleted(v) && m.is_boundary(v)) return fail("the stitch would open a hole in the mesh");
  // Smooth the stitched nodes and the nodes next to them.
  auto movable = [&](Node v) {
    return !opt.movable || v.idx() >= opt.movable->size() || (*opt.movable)[v.idx()] != 0;
  };
  // The stitched nodes and `smooth_rings` rings of nodes around them, in increasing order.
  std::vector<Node> reach, frontier, next_frontier, nb;
  for (Node k : keeps) {
    out.stitched.push_back(k);
    if (!m.is_deleted(k)) frontier.push_back(k);
  }
  std::sort(frontier.begin(), frontier.end());
  frontier.erase(std::unique(frontier.begin(), frontier.end()), frontier.end());
  reach = frontier;
  for (int ring = 0; ring < opt.smooth_rings; ++ring) {
    next_frontier.clear();
    for (Node v : frontier) {
      m.neighbours(v, nb);
      next_frontier.insert(next_frontier.end(), nb.begin(), nb.end());
    }
    std::sort(next_frontier.begin(), next_frontier.end());
    next_frontier.erase(std::unique(next_frontier.begin(), next_frontier.end()), next_frontier.end());
    frontier.clear();
    std::set_difference(next_frontier.begin(), next_frontier.end(), reach.begin(), reach.end(), std::back_inserter(frontier));
    const std::size_t mid = reach.size();
    reach.insert(reach.end(), frontier.begin(), frontier.end());
    std::inplace_merge(reach.begin(), reach.begin() + static_cast<std::ptrdiff_t>(mid), reach.end());
  }
  std::vector<Node> free_list;
  for (Node v : reach)
    if (movable(v)) free_list.push_back(v);
  SmoothOptions so;
  so.iterations = opt.smooth_iterations;
  smooth_nodes(j, free_list, geometry, so);
  // Valence repair: no interior node the pull touched keeps more than max_valence quads (merged
  // nodes, and nodes that corner operations gave an edge more). Where a face open cannot split it
  // (a node on a curve, or one that may not move), the pull is refused.
  // A face open gives its two edge ends a quad more, so the scan starts again after each split.
  // The splits are bounded by 64 and one per merged node: a stitch of thousands of lassos (a
  // long chain of crossing rings) needs hundreds, and a fixed 64 refused it whole.
  const std::size_t max_splits = 64 + keeps.size();
  std::vector<Node> touched = keeps;
  std::size_t scanned = mark;  // records before this one have been looked at
  for (int round = 0;; ++round) {
    // The nodes of every quad the pull changed or made (a split adds records: scanned once each).
    const auto& recs = j.records();
    for (; scanned < recs.size(); ++scanned)
      if ((recs[scanned].kind == EditRecord::Kind::set_corners || recs[scanned].kind == EditRecord::Kind::add_quad) &&
          recs[scanned].index < m.quad_capacity() && !m.is_deleted(Quad(recs[scanned].index)))
        for (int k = 0; k < 4; ++k) touched.push_back(m.corner(Quad(recs[scanned].index), k));
    std::sort(touched.begin(), touched.end());
    touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
    Node high;
    for (Node v : touched)
      if (!m.is_deleted(v) && !m.is_boundary(v) && m.valence(v) > opt.max_valence) {
        high = v;
        break;
      }
    if (!high.is_valid()) break;
    if (static_cast<std::size_t>(round) >= max_splits || m.classification(high).dim != GeomDim::surface || !movable(high))
      return fail("the stitch would leave a node of too high valence");
    if (!split_node(j, high, geometry, opt.smooth_iterations, movable))
      return fail("a stitched node of too high valence could not be split");
    ++out.valence_repairs;
  }
  for (Node v : watched)
    if (!m.is_deleted(v) && !m.is_boundary(v) && m.valence(v) < 3) return fail("the stitch leaves a doublet");
  // Every quad the pull changed or moved must be valid now.
  const double worst = worst_since(j, mark);
  if (worst <= 0.0) return fail("the stitch leaves an inverted quad even after smoothing");
  out.ok = true;
  out.min_quality = worst;
  out.removed = m.n_quads() < before ? before - m.n_quads() : 0;
  return out;
}

PullOutcome try_pull(Journal& j, const LassoPlan& plan, const Geometry* geometry, const PullOptions& options) {
  const std::size_t mark = j.mark();
  PullOutcome out = pull_lasso(j, plan, geometry, options);
  j.undo_to(mark);
  return out;
}

}  // namespace quadlasso
