#include "quadlasso/core/geometry.h"

#include <algorithm>
#include <set>

namespace quadlasso {

PolylineGeometry::PolylineGeometry(const QuadMesh& m) {
  // Candidate edges: line elements (by their curve), then boundary and interface edges.
  std::map<int, std::set<std::pair<std::uint32_t, std::uint32_t>>> edges;
  for (std::size_t i = 0; i < m.line_capacity(); ++i) {
    const Line l(static_cast<std::uint32_t>(i));
    if (m.is_deleted(l)) continue;
    auto [a, b] = m.line_nodes(l);
    edges[m.curve(l)].insert(std::minmax(a.idx(), b.idx()));
  }
  auto on_curve = [&](Node v, int& curve) {
    const NodeClass& c = m.classification(v);
    if (c.dim != GeomDim::curve) return false;
    curve = c.entity;
    return true;
  };
  for (std::size_t qi = 0; qi < m.quad_capacity(); ++qi) {
    const Quad q(static_cast<std::uint32_t>(qi));
    if (m.is_deleted(q)) continue;
    for (int k = 0; k < 4; ++k) {
      const HalfEdge h = half_edge(q, k);
      const HalfEdge t = m.twin(h);
      if (t.is_valid() && (t < h || m.surface(quad_of(t)) == m.surface(q))) continue;
      const Node a = m.from(h), b = m.to(h);
      int ca = -1, cb = -1;
      const bool ia = on_curve(a, ca), ib = on_curve(b, cb);
      int curve = -1;
      if (ia && ib && ca == cb) curve = ca;
      else if (ia && !ib && m.classification(b).dim == GeomDim::point && m.curve_has_point(ca, m.classification(b).entity)) curve = ca;
      else if (ib && !ia && m.classification(a).dim == GeomDim::point && m.curve_has_point(cb, m.classification(a).entity)) curve = cb;
      if (curve >= 0) edges[curve].insert(std::minmax(a.idx(), b.idx()));
    }
  }
  for (auto& [curve, set] : edges) {
    std::vector<Segment>& segs = curves_[curve];
    for (auto [a, b] : set) segs.push_back({m.position(Node(a)), m.position(Node(b))});
    // Straight when every segment end lies on the line through the curve's two farthest points.
    Vec3 p0 = segs.front().a, p1 = segs.front().a;
    double far = 0;
    for (const Segment& s : segs)
      for (const Vec3& x : {s.a, s.b})
        if ((x - p0).norm() > far) {
          far = (x - p0).norm();
          p1 = x;
        }
    bool line = far > 0;
    const Vec3 dir = line ? Vec3((p1 - p0) / far) : Vec3::UnitX();
    for (const Segment& s : segs)
      for (const Vec3& x : {s.a, s.b}) line = line && ((x - p0) - (x - p0).dot(dir) * dir).norm() <= 1e-12 * far;
    straight_[curve] = line;
  }
}

bool PolylineGeometry::straight(int curve) const {
  auto it = straight_.find(curve);
  return it != straight_.end() && it->second;
}

std::size_t PolylineGeometry::segments(int curve) const {
  auto it = curves_.find(curve);
  return it == curves_.end() ? 0 : it->second.size();
}

CurvePoint PolylineGeometry::project_to_curve(int curve, const Vec3& p) const {
  CurvePoint best;
  best.p = p;
  auto it = curves_.find(curve);
  if (it == curves_.end() || it->second.empty()) return best;
  double best_d = std::numeric_limits<double>::infinity();
  for (const Segment& s : it->second) {
    const Vec3 ab = s.b - s.a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0 ? std::clamp((p - s.a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const Vec3 q = s.a + t * ab;
    const double d = (q - p).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best.p = q;
    }
  }
  return best;
}

SurfacePoint place_on_surface(const QuadMesh& m, const Geometry* g, int surface, const Vec3& p) {
  const SurfaceInfo& info = m.surface_info(surface);
  SurfacePoint out;
  out.p = p;
  out.n = info.normal;
  if (!info.shape) {
    out.ok = true;
    return out;
  }
  const SurfacePoint own = info.shape->closest(p);
  if (g != nullptr) {
    SurfacePoint exact = g->project_to_surface(surface, p);
    if (exact.ok && exact.p.allFinite() && exact.n.allFinite()) {
      if (own.ok && exact.n.dot(own.n) < 0) exact.n = -exact.n;
      return exact;
    }
  }
  return own.ok ? own : out;
}

void use_geometry_normals(QuadMesh& m, const Geometry& g) {
  std::vector<std::pair<int, std::shared_ptr<const SurfaceShape>>> todo;
  for (const auto& [s, info] : m.surfaces())
    if (info.shape) todo.emplace_back(s, info.shape);
  for (auto& [s, shape] : todo) {
    std::vector<Vec3> n = shape->normals();
    bool known = !n.empty();
    for (std::size_t i = 0; i < n.size() && known; ++i) {
      const SurfacePoint e = g.project_to_surface(s, shape->points()[i]);
      known = e.ok && e.n.allFinite();
      if (known) n[i] = e.n.dot(shape->normals()[i]) < 0 ? Vec3(-e.n) : e.n;
    }
    if (known) m.set_surface_shape(s, shape->with_normals(std::move(n)));
  }
}

}  // namespace quadlasso
