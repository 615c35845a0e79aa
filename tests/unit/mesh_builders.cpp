#include "unit/mesh_builders.h"

#include <cmath>
#include <cstring>

namespace quadlasso::test {

Grid make_grid(int nx, int ny, const Frame& frame, bool clockwise, bool finalize) {
  Grid g;
  g.nx = nx;
  g.ny = ny;
  QuadMesh& m = g.mesh;
  std::size_t tag = 1;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      NodeClass c;
      const bool bottom = j == 0, top = j == ny, left = i == 0, right = i == nx;
      if ((bottom || top) && (left || right)) {
        c.dim = GeomDim::point;
        c.entity = bottom ? (left ? 1 : 2) : (right ? 3 : 4);
      } else if (bottom || top || left || right) {
        c.dim = GeomDim::curve;
        c.entity = bottom ? 1 : right ? 2 : top ? 3 : 4;
      } else {
        c.dim = GeomDim::surface;
        c.entity = 1;
      }
      m.add_node(frame.map(i, j), tag++, c);
    }
  for (int p = 1; p <= 4; ++p) m.add_model_point(p);
  m.set_curve_points(1, {1, 2});
  m.set_curve_points(2, {2, 3});
  m.set_curve_points(3, {3, 4});
  m.set_curve_points(4, {4, 1});
  std::size_t etag = 1;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      std::array<Node, 4> c{g.node(i, j), g.node(i + 1, j), g.node(i + 1, j + 1), g.node(i, j + 1)};
      if (clockwise) std::swap(c[1], c[3]);
      m.add_quad(c, 1, etag++);
    }
  for (int i = 0; i < nx; ++i) m.add_line(g.node(i, 0), g.node(i + 1, 0), 1, etag++);
  for (int j = 0; j < ny; ++j) m.add_line(g.node(nx, j), g.node(nx, j + 1), 2, etag++);
  for (int i = nx; i > 0; --i) m.add_line(g.node(i, ny), g.node(i - 1, ny), 3, etag++);
  for (int j = ny; j > 0; --j) m.add_line(g.node(0, j), g.node(0, j - 1), 4, etag++);
  if (finalize) m.finalize();
  return g;
}

QuadMesh make_quad(const std::array<Vec3, 4>& p) {
  QuadMesh m;
  std::array<Node, 4> c;
  for (int i = 0; i < 4; ++i) {
    NodeClass k;
    k.dim = GeomDim::point;
    k.entity = i + 1;
    c[static_cast<std::size_t>(i)] = m.add_node(p[static_cast<std::size_t>(i)], static_cast<std::size_t>(i + 1), k);
    m.add_model_point(i + 1);
  }
  m.add_quad(c, 1, 1);
  m.finalize();
  return m;
}

QuadMesh make_annulus(int n_theta, int n_r) {
  QuadMesh m;
  const double pi = 3.14159265358979323846;
  std::size_t tag = 1;
  auto id = [&](int t, int r) { return Node(static_cast<std::uint32_t>(r * n_theta + (t % n_theta))); };
  for (int r = 0; r <= n_r; ++r)
    for (int t = 0; t < n_theta; ++t) {
      const double rad = 1.0 + static_cast<double>(r) / n_r;
      const double a = 2 * pi * t / n_theta;
      NodeClass c;
      if (r == 0 || r == n_r) {
        c.dim = GeomDim::curve;
        c.entity = r == 0 ? 1 : 2;
      } else {
        c.entity = 1;
      }
      m.add_node(Vec3(rad * std::cos(a), rad * std::sin(a), 0), tag++, c);
    }
  m.set_curve_points(1, {});
  m.set_curve_points(2, {});
  std::size_t etag = 1;
  for (int r = 0; r < n_r; ++r)
    for (int t = 0; t < n_theta; ++t) m.add_quad({id(t, r), id(t + 1, r), id(t + 1, r + 1), id(t, r + 1)}, 1, etag++);
  for (int t = 0; t < n_theta; ++t) m.add_line(id(t + 1, 0), id(t, 0), 1, etag++);
  for (int t = 0; t < n_theta; ++t) m.add_line(id(t, n_r), id(t + 1, n_r), 2, etag++);
  m.finalize();
  return m;
}

Snapshot snapshot(const QuadMesh& m) {
  Snapshot s;
  for (std::size_t i = 0; i < m.node_capacity(); ++i) {
    const Node v(static_cast<std::uint32_t>(i));
    s.pos.push_back(m.position(v));
    s.node_tags.push_back(m.tag(v));
    s.classes.push_back(m.classification(v));
    s.node_deleted.push_back(m.is_deleted(v));
    s.out.push_back(m.out_half_edge(v));
  }
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    s.corners.push_back(m.corners(q));
    std::array<HalfEdge, 4> t;
    for (int k = 0; k < 4; ++k) t[static_cast<std::size_t>(k)] = m.twin(half_edge(q, k));
    s.twins.push_back(t);
    s.quad_tags.push_back(m.tag(q));
    s.surfaces.push_back(m.surface(q));
    s.quad_deleted.push_back(m.is_deleted(q));
  }
  for (std::size_t i = 0; i < m.line_capacity(); ++i) {
    const Line l(static_cast<std::uint32_t>(i));
    s.lines.push_back(m.line_nodes(l));
    s.line_tags.push_back(m.tag(l));
    s.line_deleted.push_back(m.is_deleted(l));
  }
  s.max_node_tag = m.max_node_tag();
  s.max_element_tag = m.max_element_tag();
  return s;
}

bool Snapshot::operator==(const Snapshot& o) const {
  if (pos.size() != o.pos.size()) return false;
  for (std::size_t i = 0; i < pos.size(); ++i)
    if (std::memcmp(pos[i].data(), o.pos[i].data(), sizeof(double) * 3) != 0) return false;
  for (std::size_t i = 0; i < classes.size(); ++i) {
    const NodeClass &a = classes[i], &b = o.classes[i];
    if (a.dim != b.dim || a.entity != b.entity || std::memcmp(&a.u, &b.u, sizeof(double)) != 0) return false;
  }
  return node_tags == o.node_tags && node_deleted == o.node_deleted && out == o.out && corners == o.corners &&
         twins == o.twins && quad_tags == o.quad_tags && surfaces == o.surfaces && quad_deleted == o.quad_deleted &&
         lines == o.lines && line_tags == o.line_tags && line_deleted == o.line_deleted &&
         max_node_tag == o.max_node_tag && max_element_tag == o.max_element_tag;
}

}  // namespace quadlasso::test
