#include "quadlasso/core/classify.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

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

}  // namespace quadlasso
