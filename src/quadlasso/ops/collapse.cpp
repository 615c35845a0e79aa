#include "quadlasso/ops/collapse.h"

#include <algorithm>

#include <fmt/format.h>

#include "quadlasso/core/scratch.h"

namespace quadlasso {

namespace {

const char* dim_name(GeomDim d) {
  return d == GeomDim::point ? "model point" : d == GeomDim::curve ? "curve" : "surface";
}

// Working memory of plan_collapse, one per thread.
struct PlanScratch {
  std::vector<std::uint32_t> nodes;   // every joined node, sorted, once
  std::vector<std::uint32_t> parent;  // union-find over positions in `nodes`
  std::vector<std::pair<std::uint32_t, std::uint32_t>> by_root;  // (root's node, node)
  StampMap<std::uint32_t> position;    // joined node -> its position in `nodes`
  StampSet removed;                    // quads to remove
  std::vector<Quad> fan;
  std::vector<Node> points, curve_nodes, fixed;
  std::vector<int> point_tags, curve_tags, surface_tags;
};

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  std::uint32_t r = x;
  while (parent[r] != r) r = parent[r];
  while (parent[x] != r) {
    const std::uint32_t n = parent[x];
    parent[x] = r;
    x = n;
  }
  return r;
}

// The distinct values of `tags`, sorted (tags are few: a group's curves or points).
void distinct(std::vector<int>& tags) {
  std::sort(tags.begin(), tags.end());
  tags.erase(std::unique(tags.begin(), tags.end()), tags.end());
}

}  // namespace

CollapsePlan plan_collapse(const QuadMesh& m, const std::vector<Quad>& remove,
                           const std::vector<std::pair<Node, Node>>& joins, const Geometry* geometry) {
  CollapsePlan plan;
  plan_collapse(m, remove, joins, geometry, plan);
  return plan;
}

namespace {

void plan_collapse_with(const QuadMesh& m, const std::vector<Quad>& remove, const std::vector<std::pair<Node, Node>>& joins,
                        const Geometry* geometry, CollapsePlan& plan, PlanScratch& sc) {
  plan.refusal.clear();
  std::size_t n_groups = 0;
  // Groups are filled in place, so their node lists keep their memory from call to call.
  auto done = [&]() { plan.groups.resize(n_groups); };
  plan.remove = remove;
  std::sort(plan.remove.begin(), plan.remove.end());
  plan.remove.erase(std::unique(plan.remove.begin(), plan.remove.end()), plan.remove.end());
  // Joined nodes grouped by union-find; the lowest node index of a group is its root, and groups
  // come in increasing order of their roots.
  sc.nodes.clear();
  for (auto [a, b] : joins) {
    sc.nodes.push_back(a.idx());
    sc.nodes.push_back(b.idx());
  }
  std::sort(sc.nodes.begin(), sc.nodes.end());
  sc.nodes.erase(std::unique(sc.nodes.begin(), sc.nodes.end()), sc.nodes.end());
  sc.position.clear();
  for (std::uint32_t i = 0; i < sc.nodes.size(); ++i) sc.position.set(sc.nodes[i], i);
  auto pos = [&](Node v) { return sc.position.get(v.idx(), 0); };  // every joined node is there
  sc.parent.resize(sc.nodes.size());
  for (std::uint32_t i = 0; i < sc.parent.size(); ++i) sc.parent[i] = i;
  for (auto [a, b] : joins) {
    const std::uint32_t ra = find_root(sc.parent, pos(a)), rb = find_root(sc.parent, pos(b));
    if (ra != rb) sc.parent[std::max(ra, rb)] = std::min(ra, rb);  // positions follow node order
  }
  sc.by_root.clear();
  for (std::uint32_t i = 0; i < sc.nodes.size(); ++i) sc.by_root.emplace_back(find_root(sc.parent, i), sc.nodes[i]);
  std::sort(sc.by_root.begin(), sc.by_root.end());

  for (std::size_t g0 = 0; g0 < sc.by_root.size();) {
    std::size_t g1 = g0;
    while (g1 < sc.by_root.size() && sc.by_root[g1].first == sc.by_root[g0].first) ++g1;
    if (plan.groups.size() <= n_groups) plan.groups.emplace_back();
    MergeGroup& g = plan.groups[n_groups];
    g.nodes.clear();
    for (std::size_t k = g0; k < g1; ++k) g.nodes.push_back(Node(sc.by_root[k].second));
    g0 = g1;
    std::vector<Node>& points = sc.points;
    std::vector<Node>& curve_nodes = sc.curve_nodes;
    std::vector<int>& point_tags = sc.point_tags;
    std::vector<int>& curve_tags = sc.curve_tags;
    std::vector<int>& surface_tags = sc.surface_tags;
    points.clear();
    curve_nodes.clear();
    point_tags.clear();
    curve_tags.clear();
    surface_tags.clear();
    for (Node v : g.nodes) {
      const NodeClass& c = m.classification(v);
      if (c.dim == GeomDim::point) {
        points.push_back(v);
        point_tags.push_back(c.entity);
      } else if (c.dim == GeomDim::curve) {
        curve_nodes.push_back(v);
        curve_tags.push_back(c.entity);
      } else {
        surface_tags.push_back(c.entity);
      }
    }
    distinct(point_tags);
    distinct(curve_tags);
    distinct(surface_tags);
    // Fixed nodes (periodic ones) are kept like model points: at most one a group.
    std::vector<Node>& fixed = sc.fixed;
    fixed.clear();
    for (Node v : g.nodes)
      if (m.is_fixed(v)) fixed.push_back(v);
    if (fixed.size() > 1 || (fixed.size() == 1 && !points.empty() && points[0] != fixed[0])) {
      const Node other = fixed.size() > 1 ? fixed[1] : points[0];
      plan.refusal = fmt::format("it would merge nodes {} and {}, which must stay (periodic nodes or model points)",
                                 m.tag(fixed[0]), m.tag(other));
      done();
      return;
    }
    if (point_tags.size() > 1) {
      plan.refusal = fmt::format("it would merge model points {} and {} (nodes {} and {})", point_tags[0], point_tags[1],
                                 m.tag(points[0]), m.tag(points[1]));
      done();
      return;
    }
    if (!points.empty()) {
      const int p = point_tags[0];
      for (Node v : curve_nodes)
        if (!m.curve_has_point(m.classification(v).entity, p)) {
          plan.refusal = fmt::format("it would move node {} of curve {} onto model point {}, which does not bound it",
                                     m.tag(v), m.classification(v).entity, p);
          done();
          return;
        }
      // An embedded (interior) curve loses no area when its node merges into the point.
      if (geometry)
        for (Node v : curve_nodes)
          if (!geometry->straight(m.classification(v).entity) && m.is_boundary(v)) {
            plan.refusal = fmt::format("it would merge node {} into model point {} along curve {}, which is not straight",
                                       m.tag(v), p, m.classification(v).entity);
            done();
            return;
          }
      g.keep = points[0];
      g.target = m.position(g.keep);
      g.cls = m.classification(g.keep);
    } else if (curve_tags.size() > 1) {
      plan.refusal = fmt::format("it would merge nodes of curves {} and {} (nodes {} and {})", curve_tags[0], curve_tags[1],
                                 m.tag(curve_nodes.front()), m.tag(curve_nodes.back()));
      done();
      return;
    } else if (!curve_nodes.empty()) {
      g.keep = curve_nodes[0];
      g.cls = m.classification(g.keep);
      // Along an embedded (interior) curve the merged node goes onto the curve and no area is lost.
      const bool embedded = std::none_of(curve_nodes.begin(), curve_nodes.end(), [&](Node v) { return m.is_boundary(v); });
      if (curve_nodes.size() > 1 && geometry && !geometry->straight(g.cls.entity) && !embedded) {
        plan.refusal = fmt::format("it would merge nodes {} and {} along curve {}, which is not straight (the boundary "
                                   "would lose area)",
                                   m.tag(curve_nodes[0]), m.tag(curve_nodes[1]), g.cls.entity);
        done();
        return;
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
        plan.refusal = fmt::format("it would merge interior nodes of surfaces {} and {}", surface_tags[0], surface_tags[1]);
        done();
        return;
      }
      g.keep = g.nodes[0];
      g.cls = m.classification(g.keep);
      Vec3 c = Vec3::Zero();
      for (Node v : g.nodes) c += m.position(v);
      g.target = c / static_cast<double>(g.nodes.size());
      // On a curved surface the centroid lies inside it: back onto the surface (exact with a CAD
      // model, the input facets otherwise).
      if (g.cls.dim == GeomDim::surface && m.surface_info(g.cls.entity).shape)
        g.target = place_on_surface(m, geometry, g.cls.entity, g.target).p;
    }
    if (fixed.size() == 1) {
      g.keep = fixed[0];
      g.target = m.position(g.keep);
      g.cls = m.classification(g.keep);
    }
    ++n_groups;
  }
  done();

  // A node of the removed quads that keeps no quad and is not merged would be left alone.
  sc.removed.clear();
  for (Quad q : plan.remove) sc.removed.insert(q.idx());
  auto removed = [&](Quad q) { return sc.removed.contains(q.idx()); };
  for (Quad q : plan.remove) {
    if (m.is_deleted(q)) {
      plan.refusal = fmt::format("quad {} is already deleted", m.tag(q));
      done();
      return;
    }
    for (int k = 0; k < 4; ++k) {
      const Node v = m.corner(q, k);
      if (sc.position.contains(v.idx())) continue;  // a joined node
      m.quads_around(v, sc.fan);
      const bool keeps_one = std::any_of(sc.fan.begin(), sc.fan.end(), [&](Quad f) { return !removed(f); });
      if (!keeps_one) {
        plan.refusal = fmt::format("it would leave {} node {} without quads", dim_name(m.classification(v).dim), m.tag(v));
        done();
        return;
      }
    }
  }
}

}  // namespace

void plan_collapse(const QuadMesh& m, const std::vector<Quad>& remove, const std::vector<std::pair<Node, Node>>& joins,
                   const Geometry* geometry, CollapsePlan& plan) {
  thread_local PlanScratch sc;
  plan_collapse_with(m, remove, joins, geometry, plan, sc);
  if (sc.nodes.capacity() > kKeepScratchUpTo) sc = PlanScratch{};
}

bool is_collapse_ok(const QuadMesh& m, const std::vector<Quad>& remove, const std::vector<std::pair<Node, Node>>& joins,
                    const Geometry* geometry, std::string* why) {
  const CollapsePlan plan = plan_collapse(m, remove, joins, geometry);
  if (why) *why = plan.refusal;
  return plan.ok();
}

void apply_collapse_edits(Journal& j, const CollapsePlan& plan) {
  const QuadMesh& m = j.mesh();
  thread_local StampMap<Node> to_keep;
  thread_local std::vector<Quad> affected, fan;
  thread_local std::vector<Line> lines;
  thread_local std::vector<std::pair<std::uint64_t, Line>> line_keys;
  to_keep.clear();
  for (const MergeGroup& g : plan.groups)
    for (Node v : g.nodes) to_keep.set(v.idx(), g.keep);
  // Quads at merged-away nodes, gathered before anything changes, in increasing order.
  affected.clear();
  for (const MergeGroup& g : plan.groups)
    for (Node v : g.nodes) {
      if (v == g.keep) continue;
      m.quads_around(v, fan);
      affected.insert(affected.end(), fan.begin(), fan.end());
    }
  std::sort(affected.begin(), affected.end());
  affected.erase(std::unique(affected.begin(), affected.end()), affected.end());
  lines.clear();
  for (const MergeGroup& g : plan.groups)
    for (Node v : g.nodes)
      for (Line l : j.lines_at(v)) lines.push_back(l);
  std::sort(lines.begin(), lines.end());
  lines.erase(std::unique(lines.begin(), lines.end()), lines.end());

  for (Quad q : plan.remove) j.delete_quad(q);
  for (Quad q : affected) {
    if (std::binary_search(plan.remove.begin(), plan.remove.end(), q)) continue;  // plan.remove is sorted
    auto c = m.corners(q);
    bool changed = false;
    for (Node& v : c) {
      const Node* k = to_keep.find(v.idx());
      if (k != nullptr && *k != v) {
        v = *k;
        changed = true;
      }
    }
    if (changed) j.set_corners(q, c);
  }
  // Lines follow their nodes; one whose ends merge disappears; two that now coincide become one
  // (the lower tag stays).
  auto map = [&](Node v) {
    const Node* k = to_keep.find(v.idx());
    return k == nullptr ? v : *k;
  };
  for (Line l : lines) {
    auto [a, b] = m.line_nodes(l);
    const Node a2 = map(a), b2 = map(b);
    if (a2 == b2) {
      j.delete_line(l);
      continue;
    }
    if (a2 != a || b2 != b) j.set_line_nodes(l, a2, b2);
  }
  line_keys.clear();
  for (Line l : lines) {
    if (m.is_deleted(l)) continue;
    auto [a, b] = m.line_nodes(l);
    const std::uint64_t lo = std::min(a.idx(), b.idx()), hi = std::max(a.idx(), b.idx());
    line_keys.emplace_back((lo << 32) | hi, l);
  }
  // Per edge, in increasing line order: the line of lowest tag stays.
  std::stable_sort(line_keys.begin(), line_keys.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  for (std::size_t i = 0; i < line_keys.size();) {
    std::size_t e = i;
    while (e < line_keys.size() && line_keys[e].first == line_keys[i].first) ++e;
    if (e - i > 1) {
      Line keep = line_keys[i].second;
      for (std::size_t k = i + 1; k < e; ++k)
        if (m.tag(line_keys[k].second) < m.tag(keep)) keep = line_keys[k].second;
      for (std::size_t k = i; k < e; ++k)
        if (line_keys[k].second != keep) j.delete_line(line_keys[k].second);
    }
    i = e;
  }
  for (const MergeGroup& g : plan.groups)
    for (Node v : g.nodes)
      if (v != g.keep) j.delete_node(v);
  for (const MergeGroup& g : plan.groups) {
    if (m.position(g.keep) != g.target) j.move_node(g.keep, g.target);
    if (m.classification(g.keep) != g.cls) j.set_class(g.keep, g.cls);
  }
  if (affected.capacity() > kKeepScratchUpTo || lines.capacity() > kKeepScratchUpTo) {
    to_keep = StampMap<Node>{};
    std::vector<Quad>().swap(affected);
    std::vector<Quad>().swap(fan);
    std::vector<Line>().swap(lines);
    std::vector<std::pair<std::uint64_t, Line>>().swap(line_keys);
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
