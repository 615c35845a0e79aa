#include "quadlasso/coarsen/projection.h"

#include <algorithm>
#include <cfloat>

#include "quadlasso/core/quality.h"
#include "quadlasso/core/scratch.h"
#include "quadlasso/ops/collapse.h"

namespace quadlasso {

namespace {

// A node the projection meets: where it goes and what it becomes. Indexed by a local number.
struct LocalNode {
  std::uint32_t node = 0;  // mesh index
  int after = -1;          // local number of the node it becomes (itself unless merged away)
  int group = -1;          // merge group, or -1
  bool placed = false;     // `pos` holds its projected position (kept nodes, relaxed nodes)
  Vec3 pos = Vec3::Zero();
};

struct Affected {
  Quad q;
  std::array<int, 4> c;  // local numbers of its corners after the stitch
};

// Working memory, one per thread: the projection runs for every candidate of a pass.
struct ProjectionScratch {
  StampMap<int> local_of;  // mesh node index -> local number
  StampSet removed, seen;  // quads
  std::vector<LocalNode> nodes;
  std::vector<Affected> affected;
  std::vector<int> free_slot;              // local number -> index in free_nodes, or -1
  std::vector<int> link_start, link_end, link_fill, link_to;  // neighbours of free nodes, compressed
  std::vector<int> valence, ring, free_nodes;
  std::vector<std::uint8_t> measured;
  std::vector<Quad> fan;
  CollapsePlan plan;
};

}  // namespace

Projection project_pull(const QuadMesh& m, const std::vector<Quad>& remove, const std::vector<std::pair<Node, Node>>& joins,
                        const Geometry* geometry, const ProjectionOptions& options, const std::vector<Node>& focus) {
  thread_local ProjectionScratch sc;
  Projection p;
  CollapsePlan& plan = sc.plan;
  plan_collapse(m, remove, joins, geometry, plan);
  p.removed = plan.remove.size();
  if (!plan.ok()) {
    p.refusal = plan.refusal;
    return p;
  }
  p.legal = true;
  sc.local_of.clear();
  sc.nodes.clear();
  auto local = [&](std::uint32_t n) {
    bool fresh = false;
    int& l = sc.local_of.get(n, 0, &fresh);
    if (fresh) {
      l = static_cast<int>(sc.nodes.size());
      LocalNode ln;
      ln.node = n;
      ln.after = l;
      sc.nodes.push_back(ln);
    }
    return l;
  };
  // Each group's nodes become its kept node, which goes to the group's target.
  for (std::size_t g = 0; g < plan.groups.size(); ++g) {
    const MergeGroup& grp = plan.groups[g];
    const int keep = local(grp.keep.idx());
    for (Node v : grp.nodes) {
      const int l = local(v.idx());
      sc.nodes[static_cast<std::size_t>(l)].after = keep;
      sc.nodes[static_cast<std::size_t>(l)].group = static_cast<int>(g);
    }
    sc.nodes[static_cast<std::size_t>(keep)].placed = true;
    sc.nodes[static_cast<std::size_t>(keep)].pos = grp.target;
  }
  sc.measured.assign(plan.groups.size(), focus.empty() ? 1 : 0);
  for (Node v : focus)
    if (const int* l = sc.local_of.find(v.idx()); l != nullptr && sc.nodes[static_cast<std::size_t>(*l)].group >= 0)
      sc.measured[static_cast<std::size_t>(sc.nodes[static_cast<std::size_t>(*l)].group)] = 1;
  sc.removed.clear();
  for (Quad q : plan.remove) sc.removed.insert(q.idx());
  auto after = [&](std::uint32_t n) { return sc.nodes[static_cast<std::size_t>(local(n))].after; };

  // The quads that survive around merged nodes, with their corners after the stitch.
  sc.affected.clear();
  sc.seen.clear();
  auto add_affected = [&](Quad q) {
    Affected a{q, {}};
    for (int k = 0; k < 4; ++k) a.c[static_cast<std::size_t>(k)] = after(m.corner(q, k).idx());
    sc.affected.push_back(a);
  };
  for (std::size_t g = 0; g < plan.groups.size(); ++g) {
    if (!sc.measured[g]) continue;
    for (Node v : plan.groups[g].nodes) {
      m.quads_around(v, sc.fan);
      for (Quad q : sc.fan)
        if (!sc.removed.contains(q.idx()) && sc.seen.insert(q.idx())) add_affected(q);
    }
  }
  auto position = [&](int l) -> const Vec3& {
    const LocalNode& ln = sc.nodes[static_cast<std::size_t>(l)];
    return ln.placed ? ln.pos : m.position(Node(ln.node));
  };
  auto is_kept = [&](int l) { return sc.nodes[static_cast<std::size_t>(l)].group >= 0 && sc.nodes[static_cast<std::size_t>(l)].after == l; };
  auto interior_surface = [&](int l) {
    const Node v(sc.nodes[static_cast<std::size_t>(l)].node);
    return m.classification(v).dim == GeomDim::surface && !m.is_boundary(v);
  };
  // Valence of the merged nodes after the stitch.
  sc.valence.assign(sc.nodes.size(), 0);
  for (const Affected& a : sc.affected)
    for (int n : a.c)
      if (is_kept(n)) ++sc.valence[static_cast<std::size_t>(n)];
  // Relax the merged interior nodes and their interior neighbours towards the mean of their
  // neighbours after the stitch: a stand-in for the smoothing that follows every pull. The quads
  // around the neighbours are measured too, since they move.
  sc.ring.clear();
  sc.free_nodes.clear();
  for (const Affected& a : sc.affected)
    for (int n : a.c) {
      if (!is_kept(n)) sc.ring.push_back(n);
      else if (interior_surface(n)) sc.free_nodes.push_back(n);
    }
  // Ring nodes in increasing mesh order.
  auto by_node = [&](int a, int b) { return sc.nodes[static_cast<std::size_t>(a)].node < sc.nodes[static_cast<std::size_t>(b)].node; };
  std::sort(sc.ring.begin(), sc.ring.end(), by_node);
  sc.ring.erase(std::unique(sc.ring.begin(), sc.ring.end()), sc.ring.end());
  for (int n : sc.ring) {
    if (!interior_surface(n)) continue;
    m.quads_around(Node(sc.nodes[static_cast<std::size_t>(n)].node), sc.fan);
    for (Quad q : sc.fan)
      if (!sc.removed.contains(q.idx()) && sc.seen.insert(q.idx())) add_affected(q);
    sc.free_nodes.push_back(n);
  }
  std::sort(sc.free_nodes.begin(), sc.free_nodes.end(), by_node);
  sc.free_nodes.erase(std::unique(sc.free_nodes.begin(), sc.free_nodes.end()), sc.free_nodes.end());
  // The neighbours of each free node after the stitch (its edge neighbours in the quads around
  // it), each once, in compressed rows. A free node has all its quads among the affected ones.
  sc.free_slot.assign(sc.nodes.size(), -1);
  for (std::size_t i = 0; i < sc.free_nodes.size(); ++i) sc.free_slot[static_cast<std::size_t>(sc.free_nodes[i])] = static_cast<int>(i);
  sc.link_start.assign(sc.free_nodes.size() + 1, 0);
  for (const Affected& a : sc.affected)
    for (std::size_t k = 0; k < 4; ++k)
      if (const int f = sc.free_slot[static_cast<std::size_t>(a.c[k])]; f >= 0) sc.link_start[static_cast<std::size_t>(f) + 1] += 2;
  for (std::size_t i = 0; i < sc.free_nodes.size(); ++i) sc.link_start[i + 1] += sc.link_start[i];
  sc.link_to.resize(static_cast<std::size_t>(sc.link_start.back()));
  sc.link_fill.assign(sc.link_start.begin(), sc.link_start.end() - 1);
  for (const Affected& a : sc.affected)
    for (std::size_t k = 0; k < 4; ++k)
      if (const int f = sc.free_slot[static_cast<std::size_t>(a.c[k])]; f >= 0) {
        int& at = sc.link_fill[static_cast<std::size_t>(f)];
        sc.link_to[static_cast<std::size_t>(at++)] = a.c[(k + 1) % 4];
        sc.link_to[static_cast<std::size_t>(at++)] = a.c[(k + 3) % 4];
      }
  sc.link_end.assign(sc.free_nodes.size(), 0);
  for (std::size_t i = 0; i < sc.free_nodes.size(); ++i) {
    // Few entries: an insertion sort, then drop repeats.
    const int s = sc.link_start[i], e = sc.link_start[i + 1];
    for (int x = s + 1; x < e; ++x)
      for (int y = x; y > s && sc.link_to[static_cast<std::size_t>(y - 1)] > sc.link_to[static_cast<std::size_t>(y)]; --y)
        std::swap(sc.link_to[static_cast<std::size_t>(y - 1)], sc.link_to[static_cast<std::size_t>(y)]);
    int w = s;
    for (int x = s; x < e; ++x)
      if (x == s || sc.link_to[static_cast<std::size_t>(x)] != sc.link_to[static_cast<std::size_t>(w - 1)]) sc.link_to[static_cast<std::size_t>(w++)] = sc.link_to[static_cast<std::size_t>(x)];
    sc.link_end[i] = w;
  }
  for (int it = 0; it < options.relax_iterations; ++it)
    for (std::size_t i = 0; i < sc.free_nodes.size(); ++i) {
      const int s = sc.link_start[i], e = sc.link_end[i];
      if (s == e) continue;
      Vec3 c = Vec3::Zero();
      for (int k = s; k < e; ++k) c += position(sc.link_to[static_cast<std::size_t>(k)]);
      LocalNode& ln = sc.nodes[static_cast<std::size_t>(sc.free_nodes[i])];
      ln.pos = c / static_cast<double>(e - s);
      ln.placed = true;
    }
  // Quality, relaxed; and, when asked, as stitched: every kept node at its group's target, every
  // other node where the mesh has it.
  auto worst = [&](auto&& at) {
    double w = DBL_MAX;
    for (const Affected& a : sc.affected) {
      std::array<Vec3, 4> pts;
      bool degenerate = false;
      for (std::size_t k = 0; k < 4; ++k) {
        pts[k] = at(a.c[k]);
        for (std::size_t j = 0; j < k; ++j) degenerate |= a.c[j] == a.c[k];
      }
      const double sj = degenerate ? -1.0 : scaled_jacobian(m, m.surface(a.q), pts);
      w = std::min(w, sj);
    }
    return sc.affected.empty() ? 1.0 : w;
  };
  p.min_quality = worst(position);
  if (p.min_quality < options.check_stitch_below)
    p.min_quality_as_stitched = worst([&](int l) -> const Vec3& {
      const LocalNode& ln = sc.nodes[static_cast<std::size_t>(l)];
      return is_kept(l) ? plan.groups[static_cast<std::size_t>(ln.group)].target : m.position(Node(ln.node));
    });
  sc.valence.resize(sc.nodes.size(), 0);  // nodes met around the ring after the count have none
  for (std::size_t n = 0; n < sc.nodes.size(); ++n) {
    const int val = sc.valence[n];
    if (val == 0 || !interior_surface(static_cast<int>(n))) continue;
    p.max_valence = std::max(p.max_valence, val);
    // A face open splits a node of valence v into two of about v/2 + 1.
    for (int v = val; v >= 6; v = (v + 1) / 2 + 1) ++p.valence_repairs;
  }
  for (std::size_t g = 0; g < plan.groups.size(); ++g)
    if (sc.measured[g]) p.max_group = std::max(p.max_group, plan.groups[g].nodes.size());
  return p;
}

}  // namespace quadlasso
