#include "quadlasso/core/classify.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include "quadlasso/core/quality.h"

namespace quadlasso {

namespace {

struct FeatureEdge {
  Node a, b;
};

int find_root(std::vector<int>& parent, int i) {
  while (parent[static_cast<std::size_t>(i)] != i) {
    parent[static_cast<std::size_t>(i)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(i)])];
    i = parent[static_cast<std::size_t>(i)];
  }
  return i;
}

}  // namespace

ClassifyResult derive_classification(QuadMesh& m, double feature_angle_deg) {
  ClassifyResult result;
  // Feature edges, each once.
  std::vector<FeatureEdge> edges;
  std::set<std::pair<std::uint32_t, std::uint32_t>> line_edges;
  for (std::size_t i = 0; i < m.line_capacity(); ++i) {
    const Line l(static_cast<std::uint32_t>(i));
    if (m.is_deleted(l)) continue;
    auto [a, b] = m.line_nodes(l);
    line_edges.insert(std::minmax(a.idx(), b.idx()));
  }
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (m.is_deleted(q)) continue;
    for (int k = 0; k < 4; ++k) {
      const HalfEdge h = half_edge(q, k);
      const HalfEdge t = m.twin(h);
      const Node a = m.from(h), b = m.to(h);
      bool feature = false;
      if (!t.is_valid()) {
        feature = true;
      } else if (h < t) {
        feature = m.surface(quad_of(t)) != m.surface(q) || line_edges.count(std::minmax(a.idx(), b.idx()));
      }
      if (feature && a != b) edges.push_back({a, b});
    }
  }
  // Incident feature edges per node.
  std::map<std::uint32_t, std::vector<std::size_t>> at;
  for (std::size_t e = 0; e < edges.size(); ++e) {
    at[edges[e].a.idx()].push_back(e);
    at[edges[e].b.idx()].push_back(e);
  }
  int max_curve = 0, max_point = 0;
  for (std::size_t i = 0; i < m.node_capacity(); ++i) {
    const NodeClass& c = m.classification(Node(static_cast<std::uint32_t>(i)));
    if (c.dim == GeomDim::curve) max_curve = std::max(max_curve, c.entity);
    if (c.dim == GeomDim::point) max_point = std::max(max_point, c.entity);
  }
  for (auto& [c, pts] : m.curve_points()) {
    max_curve = std::max(max_curve, c);
    for (int p : pts) max_point = std::max(max_point, p);
  }
  for (std::size_t i = 0; i < m.line_capacity(); ++i) max_curve = std::max(max_curve, m.curve(Line(static_cast<std::uint32_t>(i))));

  const double cos_limit = std::cos(feature_angle_deg * 3.14159265358979323846 / 180.0);
  // Surface nodes on features: corners become points, the rest join chains.
  std::vector<std::uint32_t> chain_nodes;
  for (auto& [vi, inc] : at) {
    const Node v(vi);
    if (m.classification(v).dim != GeomDim::surface) continue;
    bool corner = inc.size() != 2;
    if (!corner) {
      const FeatureEdge& e0 = edges[inc[0]];
      const FeatureEdge& e1 = edges[inc[1]];
      const Node o0 = e0.a == v ? e0.b : e0.a;
      const Node o1 = e1.a == v ? e1.b : e1.a;
      const Vec3 d0 = (m.position(v) - m.position(o0)).normalized();
      const Vec3 d1 = (m.position(o1) - m.position(v)).normalized();
      corner = d0.dot(d1) < cos_limit;
    }
    if (corner) {
      NodeClass c;
      c.dim = GeomDim::point;
      c.entity = ++max_point;
      m.raw_set_class(v, c);
      m.add_model_point(c.entity);
      ++result.points_added;
    } else {
      chain_nodes.push_back(vi);
    }
  }
  // Chains: feature edges joined at the chain nodes.
  std::vector<int> parent(edges.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (std::uint32_t vi : chain_nodes) {
    const auto& inc = at[vi];
    const int r0 = find_root(parent, static_cast<int>(inc[0]));
    const int r1 = find_root(parent, static_cast<int>(inc[1]));
    if (r0 != r1) parent[static_cast<std::size_t>(r1)] = r0;
  }
  std::map<int, int> curve_of_root;
  std::map<int, std::set<int>> points_of_curve;
  for (std::uint32_t vi : chain_nodes) {
    const int root = find_root(parent, static_cast<int>(at[vi][0]));
    auto [it, fresh] = curve_of_root.emplace(root, 0);
    if (fresh) {
      it->second = ++max_curve;
      ++result.curves_added;
    }
    NodeClass c;
    c.dim = GeomDim::curve;
    c.entity = it->second;
    m.raw_set_class(Node(vi), c);
  }
  // End points of the new curves: point nodes on their edges.
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const int root = find_root(parent, static_cast<int>(e));
    auto it = curve_of_root.find(root);
    if (it == curve_of_root.end()) continue;
    for (Node v : {edges[e].a, edges[e].b})
      if (m.classification(v).dim == GeomDim::point) points_of_curve[it->second].insert(m.classification(v).entity);
  }
  for (auto& [root, c] : curve_of_root) m.set_curve_points(c, {points_of_curve[c].begin(), points_of_curve[c].end()});
  return result;
}

LineRepair split_lines_along_quad_edges(QuadMesh& m, std::size_t& next_element_tag) {
  LineRepair r;
  auto key = [](Node a, Node b) {
    const std::uint64_t lo = std::min(a.idx(), b.idx()), hi = std::max(a.idx(), b.idx());
    return (lo << 32) | hi;
  };
  // The quad edges between line nodes: usually every line is one of them, and nothing else is
  // needed (this runs on every file read).
  std::vector<std::uint8_t> on_line(m.node_capacity(), 0);
  for (std::size_t i = 0; i < m.line_capacity(); ++i) {
    const Line l(static_cast<std::uint32_t>(i));
    if (m.is_deleted(l)) continue;
    for (Node v : m.line_nodes(l)) on_line[v.idx()] = 1;
  }
  std::unordered_set<std::uint64_t> edges;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (m.is_deleted(q)) continue;
    for (int k = 0; k < 4; ++k) {
      const Node a = m.corner(q, k), b = m.corner(q, (k + 1) % 4);
      if (on_line[a.idx()] && on_line[b.idx()]) edges.insert(key(a, b));
    }
  }
  std::vector<Line> off;
  for (std::size_t i = 0; i < m.line_capacity(); ++i) {
    const Line l(static_cast<std::uint32_t>(i));
    if (m.is_deleted(l)) continue;
    const auto [a, b] = m.line_nodes(l);
    if (a != b && !edges.count(key(a, b))) off.push_back(l);
  }
  if (off.empty()) return r;
  // The neighbours of each node along quad edges, for the chains.
  std::unordered_map<std::uint32_t, std::vector<Node>> around;
  edges.clear();
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (m.is_deleted(q)) continue;
    for (int k = 0; k < 4; ++k) {
      const Node a = m.corner(q, k), b = m.corner(q, (k + 1) % 4);
      if (a == b || !edges.insert(key(a, b)).second) continue;
      around[a.idx()].push_back(b);
      around[b.idx()].push_back(a);
    }
  }
  for (Line l : off) {
    const auto [a, b] = m.line_nodes(l);
    const int curve = m.curve(l);
    const Vec3 pa = m.position(a), ab = m.position(b) - pa;
    const double len2 = ab.squaredNorm();
    if (!(len2 > 0)) continue;
    // May node v be inside the chain? Near the segment, strictly between its ends, not bound to
    // another curve or a model point.
    auto along = [&](Node v, double& t) {
      const NodeClass& c = m.classification(v);
      if (c.dim == GeomDim::point || (c.dim == GeomDim::curve && c.entity != curve)) return false;
      const Vec3 d = m.position(v) - pa;
      t = d.dot(ab) / len2;
      if (!(t > 0 && t < 1)) return false;
      return (d - t * ab).squaredNorm() <= len2 / 16;
    };
    // Breadth first from a, moving forward along the segment: the chain with the fewest edges
    // (ties: the first found, in the order of the neighbour lists, which follow the quads).
    std::unordered_map<std::uint32_t, Node> from;
    std::vector<Node> layer{a}, next;
    from.emplace(a.idx(), Node());
    bool found = false;
    for (int depth = 0; depth < 8 && !found && !layer.empty(); ++depth) {
      next.clear();
      for (Node v : layer) {
        double tv = 0;
        if (v != a) along(v, tv);
        const auto it = around.find(v.idx());
        if (it == around.end()) continue;
        for (Node w : it->second) {
          if (from.count(w.idx())) continue;
          if (w == b) {
            if (depth == 0) continue;  // a quad edge after all (cannot happen: lines on edges are not here)
            from.emplace(w.idx(), v);
            found = true;
            break;
          }
          double tw = 0;
          if (!along(w, tw) || tw <= tv) continue;
          from.emplace(w.idx(), v);
          next.push_back(w);
        }
        if (found) break;
      }
      layer.swap(next);
    }
    if (!found) continue;
    std::vector<Node> chain{b};
    while (chain.back() != a) chain.push_back(from.at(chain.back().idx()));
    std::reverse(chain.begin(), chain.end());
    m.raw_set_line_nodes(l, chain[0], chain[1]);
    for (std::size_t k = 1; k + 1 < chain.size(); ++k) {
      m.add_line(chain[k], chain[k + 1], curve, next_element_tag++);
      ++r.lines_added;
    }
    for (std::size_t k = 1; k + 1 < chain.size(); ++k) {
      const Node v = chain[k];
      if (m.classification(v).dim != GeomDim::surface) continue;
      NodeClass c;
      c.dim = GeomDim::curve;
      c.entity = curve;
      m.raw_set_class(v, c);
      r.nodes_on_curves.push_back(v);
    }
    ++r.lines_split;
    r.curves.insert(curve);
  }
  return r;
}

std::size_t place_on_curves(QuadMesh& m, const std::vector<Node>& nodes, const Geometry& geometry) {
  std::size_t stayed = 0;
  std::vector<Quad> fan;
  for (Node v : nodes) {
    const NodeClass c = m.classification(v);
    if (c.dim != GeomDim::curve) continue;
    const CurvePoint cp = geometry.project_to_curve(c.entity, m.position(v));
    if (!cp.p.allFinite()) {
      ++stayed;
      continue;
    }
    const Vec3 before = m.position(v);
    m.raw_set_position(v, cp.p);
    m.quads_around(v, fan);
    bool ok = true;
    for (Quad q : fan) ok = ok && scaled_jacobian(m, q) > 0;
    if (!ok) {
      m.raw_set_position(v, before);
      ++stayed;
      continue;
    }
    NodeClass moved = c;
    if (geometry.exact()) moved.u = cp.u;
    m.raw_set_class(v, moved);
  }
  return stayed;
}

}  // namespace quadlasso
