#include "quadlasso/coarsen/projection.h"

#include <algorithm>
#include <cfloat>
#include <unordered_map>
#include <unordered_set>

#include "quadlasso/core/quality.h"
#include "quadlasso/ops/collapse.h"

namespace quadlasso {

Projection project_pull(const QuadMesh& m, const std::vector<Quad>& remove, const std::vector<std::pair<Node, Node>>& joins,
                        const Geometry* geometry, const ProjectionOptions& options, const std::vector<Node>& focus) {
  Projection p;
  const CollapsePlan plan = plan_collapse(m, remove, joins, geometry);
  p.removed = plan.remove.size();
  if (!plan.ok()) {
    p.refusal = plan.refusal;
    return p;
  }
  p.legal = true;
  // Node -> the node it becomes, and where the kept nodes go.
  std::unordered_map<std::uint32_t, std::uint32_t> keep_of;
  std::unordered_map<std::uint32_t, Vec3> pos;
  std::unordered_map<std::uint32_t, std::size_t> group_of;
  for (std::size_t g = 0; g < plan.groups.size(); ++g) {
    const MergeGroup& grp = plan.groups[g];
    for (Node v : grp.nodes) {
      keep_of[v.idx()] = grp.keep.idx();
      group_of[v.idx()] = g;
    }
    pos[grp.keep.idx()] = grp.target;
  }
  std::vector<std::uint8_t> measured(plan.groups.size(), focus.empty() ? 1 : 0);
  for (Node v : focus) {
    auto it = group_of.find(v.idx());
    if (it != group_of.end()) measured[it->second] = 1;
  }
  std::unordered_set<std::uint32_t> removed;
  for (Quad q : plan.remove) removed.insert(q.idx());

  // The quads that survive around merged nodes, with their corners after the stitch.
  struct Affected {
    Quad q;
    std::array<std::uint32_t, 4> c;
  };
  std::vector<Affected> affected;
  std::unordered_set<std::uint32_t> seen;
  std::vector<Quad> fan;
  for (std::size_t g = 0; g < plan.groups.size(); ++g) {
    if (!measured[g]) continue;
    for (Node v : plan.groups[g].nodes) {
      m.quads_around(v, fan);
      for (Quad q : fan) {
        if (removed.count(q.idx()) || !seen.insert(q.idx()).second) continue;
        Affected a{q, {}};
        for (int k = 0; k < 4; ++k) {
          const std::uint32_t n = m.corner(q, k).idx();
          auto it = keep_of.find(n);
          a.c[static_cast<std::size_t>(k)] = it == keep_of.end() ? n : it->second;
        }
        affected.push_back(a);
      }
    }
  }
  auto position = [&](std::uint32_t n) -> const Vec3& {
    auto it = pos.find(n);
    return it == pos.end() ? m.position(Node(n)) : it->second;
  };
  auto after = [&](std::uint32_t n) {
    auto it = keep_of.find(n);
    return it == keep_of.end() ? n : it->second;
  };
  // Valence of the merged nodes after the stitch.
  std::unordered_map<std::uint32_t, int> valence;
  for (const Affected& a : affected)
    for (std::uint32_t n : a.c)
      if (pos.count(n)) ++valence[n];
  // Relax the merged interior nodes and their interior neighbours towards the mean of their
  // neighbours after the stitch: a stand-in for the smoothing that follows every pull. The quads
  // around the neighbours are measured too, since they move.
  std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> nbrs;
  auto add_quad_links = [&](const std::array<std::uint32_t, 4>& c) {
    for (int k = 0; k < 4; ++k) {
      auto& list = nbrs[c[static_cast<std::size_t>(k)]];
      list.push_back(c[static_cast<std::size_t>((k + 1) % 4)]);
      list.push_back(c[static_cast<std::size_t>((k + 3) % 4)]);
    }
  };
  for (const Affected& a : affected) add_quad_links(a.c);
  std::vector<std::uint32_t> ring;
  for (const Affected& a : affected)
    for (std::uint32_t n : a.c)
      if (!pos.count(n)) ring.push_back(n);
  std::sort(ring.begin(), ring.end());
  ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
  std::vector<std::uint32_t> free_nodes;
  for (auto& [n, list] : nbrs)
    if (pos.count(n) && m.classification(Node(n)).dim == GeomDim::surface && !m.is_boundary(Node(n))) free_nodes.push_back(n);
  for (std::uint32_t n : ring) {
    const Node v(n);
    if (m.classification(v).dim != GeomDim::surface || m.is_boundary(v)) continue;
    m.quads_around(v, fan);
    for (Quad q : fan) {
      if (removed.count(q.idx()) || seen.count(q.idx())) continue;
      seen.insert(q.idx());
      Affected a{q, {}};
      for (int k = 0; k < 4; ++k) a.c[static_cast<std::size_t>(k)] = after(m.corner(q, k).idx());
      affected.push_back(a);
      add_quad_links(a.c);
    }
    free_nodes.push_back(n);
  }
  for (auto& [n, list] : nbrs) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  std::sort(free_nodes.begin(), free_nodes.end());
  free_nodes.erase(std::unique(free_nodes.begin(), free_nodes.end()), free_nodes.end());
  for (int it = 0; it < options.relax_iterations; ++it)
    for (std::uint32_t n : free_nodes) {
      const auto& list = nbrs[n];
      if (list.empty()) continue;
      Vec3 c = Vec3::Zero();
      for (std::uint32_t o : list) c += position(o);
      pos[n] = c / static_cast<double>(list.size());
    }
  // Quality, overall and per group.
  std::vector<double> group_q(plan.groups.size(), DBL_MAX);
  p.min_quality = DBL_MAX;
  for (const Affected& a : affected) {
    std::array<Vec3, 4> pts;
    bool degenerate = false;
    for (int k = 0; k < 4; ++k) {
      pts[static_cast<std::size_t>(k)] = position(a.c[static_cast<std::size_t>(k)]);
      for (int j = 0; j < k; ++j) degenerate |= a.c[static_cast<std::size_t>(j)] == a.c[static_cast<std::size_t>(k)];
    }
    const double sj = degenerate ? -1.0 : scaled_jacobian(pts, m.normal(a.q));
    p.min_quality = std::min(p.min_quality, sj);
    for (std::uint32_t n : a.c) {
      auto it = group_of.find(n);
      if (it != group_of.end()) group_q[it->second] = std::min(group_q[it->second], sj);
    }
  }
  if (affected.empty()) p.min_quality = 1.0;
  for (auto& [n, val] : valence)
    if (m.classification(Node(n)).dim == GeomDim::surface && !m.is_boundary(Node(n))) {
      p.max_valence = std::max(p.max_valence, val);
      // A face open splits a node of valence v into two of about v/2 + 1.
      for (int v = val; v >= 6; v = (v + 1) / 2 + 1) ++p.valence_repairs;
    }
  for (std::size_t g = 0; g < plan.groups.size(); ++g)
    if (measured[g]) p.max_group = std::max(p.max_group, plan.groups[g].nodes.size());
  p.join_quality.resize(joins.size(), DBL_MAX);
  for (std::size_t i = 0; i < joins.size(); ++i) {
    auto it = group_of.find(joins[i].first.idx());
    if (it != group_of.end()) p.join_quality[i] = group_q[it->second];
  }
  return p;
}

}  // namespace quadlasso
