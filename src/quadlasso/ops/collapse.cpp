#include "quadlasso/ops/collapse.h"

#include <algorithm>
#include <map>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include <fmt/format.h>

namespace quadlasso {

namespace {

struct UnionFind {
  std::unordered_map<std::uint32_t, std::uint32_t> parent;
  std::uint32_t find(std::uint32_t x) {
    auto it = parent.find(x);
    if (it == parent.end()) {
      parent.emplace(x, x);
      return x;
    }
    std::uint32_t r = x;
    while (parent[r] != r) r = parent[r];
    while (parent[x] != r) {
      const std::uint32_t n = parent[x];
      parent[x] = r;
      x = n;
    }
    return r;
  }
  void join(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

const char* dim_name(GeomDim d) {
  return d == GeomDim::point ? "model point" : d == GeomDim::curve ? "curve" : "surface";
}

}  // namespace

CollapsePlan plan_collapse(const QuadMesh& m, const std::vector<Quad>& remove,
                           const std::vector<std::pair<Node, Node>>& joins, const Geometry* geometry) {
  CollapsePlan plan;
  plan.remove = remove;
  std::sort(plan.remove.begin(), plan.remove.end());
  plan.remove.erase(std::unique(plan.remove.begin(), plan.remove.end()), plan.remove.end());
  UnionFind uf;
  for (auto [a, b] : joins) uf.join(a.idx(), b.idx());
  std::map<std::uint32_t, std::vector<Node>> by_root;
  for (auto& [x, p] : uf.parent) by_root[uf.find(x)].push_back(Node(x));

  for (auto& [root, nodes] : by_root) {
    std::sort(nodes.begin(), nodes.end());
    MergeGroup g;
    g.nodes = nodes;
    std::vector<Node> points, curve_nodes;
    std::set<int> point_tags, curve_tags, surface_tags;
    for (Node v : nodes) {
      const NodeClass& c = m.classification(v);
      if (c.dim == GeomDim::point) {
        points.push_back(v);
        point_tags.insert(c.entity);
      } else if (c.dim == GeomDim::curve) {
        curve_nodes.push_back(v);
        curve_tags.insert(c.entity);
      } else {
        surface_tags.insert(c.entity);
      }
    }
    // Fixed nodes (periodic ones) are kept like model points: at most one a group.
    std::vector<Node> fixed;
    for (Node v : nodes)
      if (m.is_fixed(v)) fixed.push_back(v);
    if (fixed.size() > 1 || (fixed.size() == 1 && !points.empty() && points[0] != fixed[0])) {
      const Node other = fixed.size() > 1 ? fixed[1] : points[0];
      plan.refusal = fmt::format("it would merge nodes {} and {}, which must stay (periodic nodes or model points)",
                                 m.tag(fixed[0]), m.tag(other));
      return plan;
    }
    if (point_tags.size() > 1) {
      plan.refusal = fmt::format("it would merge model points {} and {} (nodes {} and {})", *point_tags.begin(),
                                 *std::next(point_tags.begin()), m.tag(points[0]), m.tag(points[1]));
      return plan;
    }
    if (!points.empty()) {
      const int p = *point_tags.begin();
      for (Node v : curve_nodes)
        if (!m.curve_has_point(m.classification(v).entity, p)) {
          plan.refusal = fmt::format("it would move node {} of curve {} onto model point {}, which does not bound it",
                                     m.tag(v), m.classification(v).entity, p);
          return plan;
        }
      // An embedded (interior) curve loses no area when its node merges into the point.
      if (geometry)
        for (Node v : curve_nodes)
          if (!geometry->straight(m.classification(v).entity) && m.is_boundary(v)) {
            plan.refusal = fmt::format("it would merge node {} into model point {} along curve {}, which is not straight",
                                       m.tag(v), p, m.classification(v).entity);
            return plan;
          }
      g.keep = points[0];
      g.target = m.position(g.keep);
      g.cls = m.classification(g.keep);
    } else if (curve_tags.size() > 1) {
      plan.refusal = fmt::format("it would merge nodes of curves {} and {} (nodes {} and {})", *curve_tags.begin(),
                                 *std::next(curve_tags.begin()), m.tag(curve_nodes.front()), m.tag(curve_nodes.back()));
      return plan;
    } else if (!curve_nodes.empty()) {
      g.keep = curve_nodes[0];
      g.cls = m.classification(g.keep);
      // Along an embedded (interior) curve the merged node goes onto the curve and no area is lost.
      const bool embedded = std::none_of(curve_nodes.begin(), curve_nodes.end(), [&](Node v) { return m.is_boundary(v); });
      if (curve_nodes.size() > 1 && geometry && !geometry->straight(g.cls.entity) && !embedded) {
        plan.refusal = fmt::format("it would merge nodes {} and {} along curve {}, which is not straight (the boundary "
                                   "would lose area)",
                                   m.tag(curve_nodes[0]), m.tag(curve_nodes[1]), g.cls.entity);
        return plan;
      }
      if (curve_nodes.size() == 1) {
        g.target = m.position(g.keep);
      } else {
        Vec3 c = Vec3::Zero();
        for (Node v : curve_nodes) c += m.position(v);
        c /= static_cast<double>(curve_nodes.size());
        if (geometry) {
          const CurvePoint cp = geometry->project_to_curve(g.cls.entity, c);
          g.target = cp.p;
          g.cls.u = cp.u;
        } else {
          g.target = m.position(g.keep);
        }
      }
    } else {
      if (surface_tags.size() > 1) {
        plan.refusal = fmt::format("it would merge interior nodes of surfaces {} and {}", *surface_tags.begin(),
                                   *std::next(surface_tags.begin()));
        return plan;
      }
      g.keep = nodes[0];
      g.cls = m.classification(g.keep);
      Vec3 c = Vec3::Zero();
      for (Node v : nodes) c += m.position(v);
      g.target = c / static_cast<double>(nodes.size());
    }
    if (fixed.size() == 1) {
      g.keep = fixed[0];
      g.target = m.position(g.keep);
      g.cls = m.classification(g.keep);
    }
    plan.groups.push_back(std::move(g));
  }

  // A node of the removed quads that keeps no quad and is not merged would be left alone.
  std::unordered_set<std::uint32_t> removed;
  for (Quad q : plan.remove) removed.insert(q.idx());
  std::unordered_set<std::uint32_t> grouped;
  for (const MergeGroup& g : plan.groups)
    for (Node v : g.nodes) grouped.insert(v.idx());
  std::vector<Quad> fan;
  for (Quad q : plan.remove) {
    if (m.is_deleted(q)) {
      plan.refusal = fmt::format("quad {} is already deleted", m.tag(q));
      return plan;
    }
    for (int k = 0; k < 4; ++k) {
      const Node v = m.corner(q, k);
      if (grouped.count(v.idx())) continue;
      m.quads_around(v, fan);
      const bool keeps_one = std::any_of(fan.begin(), fan.end(), [&](Quad f) { return !removed.count(f.idx()); });
      if (!keeps_one)
        plan.refusal = fmt::format("it would leave {} node {} without quads", dim_name(m.classification(v).dim), m.tag(v));
      if (!plan.ok()) return plan;
    }
  }
  return plan;
}

bool is_collapse_ok(const QuadMesh& m, const std::vector<Quad>& remove, const std::vector<std::pair<Node, Node>>& joins,
                    const Geometry* geometry, std::string* why) {
  const CollapsePlan plan = plan_collapse(m, remove, joins, geometry);
  if (why) *why = plan.refusal;
  return plan.ok();
}

void apply_collapse_edits(Journal& j, const CollapsePlan& plan) {
  const QuadMesh& m = j.mesh();
  std::unordered_map<std::uint32_t, Node> to_keep;
  for (const MergeGroup& g : plan.groups)
    for (Node v : g.nodes) to_keep[v.idx()] = g.keep;
  // Quads at merged-away nodes, gathered before anything changes.
  std::set<Quad> affected;
  std::vector<Quad> fan;
  for (const MergeGroup& g : plan.groups)
    for (Node v : g.nodes) {
      if (v == g.keep) continue;
      m.quads_around(v, fan);
      affected.insert(fan.begin(), fan.end());
    }
  std::set<Line> lines;
  for (const MergeGroup& g : plan.groups)
    for (Node v : g.nodes)
      for (Line l : j.lines_at(v)) lines.insert(l);

  const std::set<Quad> removed(plan.remove.begin(), plan.remove.end());
  for (Quad q : plan.remove) j.delete_quad(q);
  for (Quad q : affected) {
    if (removed.count(q)) continue;
    auto c = m.corners(q);
    bool changed = false;
    for (Node& v : c) {
      auto it = to_keep.find(v.idx());
      if (it != to_keep.end() && it->second != v) {
        v = it->second;
        changed = true;
      }
    }
    if (changed) j.set_corners(q, c);
  }
  // Lines follow their nodes; one whose ends merge disappears; two that now coincide become one
  // (the lower tag stays).
  std::map<std::pair<std::uint32_t, std::uint32_t>, Line> kept_line;
  for (Line l : lines) {
    auto [a, b] = m.line_nodes(l);
    auto map = [&](Node v) {
      auto it = to_keep.find(v.idx());
      return it == to_keep.end() ? v : it->second;
    };
    const Node a2 = map(a), b2 = map(b);
    if (a2 == b2) {
      j.delete_line(l);
      continue;
    }
    if (a2 != a || b2 != b) j.set_line_nodes(l, a2, b2);
  }
  for (Line l : lines) {
    if (m.is_deleted(l)) continue;
    auto [a, b] = m.line_nodes(l);
    const std::pair<std::uint32_t, std::uint32_t> key = std::minmax(a.idx(), b.idx());
    auto [it, fresh] = kept_line.emplace(std::make_pair(key.first, key.second), l);
    if (!fresh) {
      if (m.tag(l) < m.tag(it->second)) std::swap(it->second, l);
      j.delete_line(l);
    }
  }
  for (const MergeGroup& g : plan.groups)
    for (Node v : g.nodes)
      if (v != g.keep) j.delete_node(v);
  for (const MergeGroup& g : plan.groups) {
    if (m.position(g.keep) != g.target) j.move_node(g.keep, g.target);
    if (m.classification(g.keep) != g.cls) j.set_class(g.keep, g.cls);
  }
}

bool collapse(Journal& j, const std::vector<Quad>& remove, const std::vector<std::pair<Node, Node>>& joins,
              const Geometry* geometry, const CommitCheck& check, std::string* why) {
  const CollapsePlan plan = plan_collapse(j.mesh(), remove, joins, geometry);
  if (!plan.ok()) {
    if (why) *why = plan.refusal;
    return false;
  }
  Transaction tx(j);
  apply_collapse_edits(j, plan);
  if (!tx.commit(check)) {
    if (why) *why = "the result would not be a valid mesh";
    return false;
  }
  if (why) why->clear();
  return true;
}

}  // namespace quadlasso
