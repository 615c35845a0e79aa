#include "bench_meshes.h"

#include <algorithm>
#include <map>
#include <memory>

#include "quadlasso/gmsh/mesher.h"
#include "quadlasso/io/msh_convert.h"

namespace quadlasso::bench {

QuadMesh structured_square(int n) {
  QuadMesh m;
  const auto node = [n](int i, int j) { return Node(static_cast<std::uint32_t>(j * (n + 1) + i)); };
  const double h = 1.0 / n;
  std::size_t tag = 1;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      NodeClass c;
      const bool bottom = j == 0, top = j == n, left = i == 0, right = i == n;
      if ((bottom || top) && (left || right)) {
        c.dim = GeomDim::point;
        c.entity = bottom ? (left ? 1 : 2) : (right ? 3 : 4);
      } else if (bottom || top || left || right) {
        c.dim = GeomDim::curve;
        c.entity = bottom ? 1 : right ? 2 : top ? 3 : 4;
      } else {
        c.entity = 1;
      }
      m.add_node(Vec3(i * h, j * h, 0.0), tag++, c);
    }
  for (int p = 1; p <= 4; ++p) m.add_model_point(p);
  m.set_curve_points(1, {1, 2});
  m.set_curve_points(2, {2, 3});
  m.set_curve_points(3, {3, 4});
  m.set_curve_points(4, {4, 1});
  std::size_t etag = 1;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) m.add_quad({node(i, j), node(i + 1, j), node(i + 1, j + 1), node(i, j + 1)}, 1, etag++);
  for (int i = 0; i < n; ++i) m.add_line(node(i, 0), node(i + 1, 0), 1, etag++);
  for (int j = 0; j < n; ++j) m.add_line(node(n, j), node(n, j + 1), 2, etag++);
  for (int i = n; i > 0; --i) m.add_line(node(i, n), node(i - 1, n), 3, etag++);
  for (int j = n; j > 0; --j) m.add_line(node(0, j), node(0, j - 1), 4, etag++);
  m.finalize();
  return m;
}

const QuadMesh& square(int n) {
  static std::map<int, std::unique_ptr<QuadMesh>> cache;
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, std::make_unique<QuadMesh>(structured_square(n))).first;
  return *it->second;
}

const QuadMesh& frontal_plate(double size_factor) {
  static std::map<double, std::unique_ptr<QuadMesh>> cache;
  auto it = cache.find(size_factor);
  if (it != cache.end()) return *it->second;
  MeshOptions opt;
  opt.size_factor = size_factor;
  const std::string geo = std::string(QUADLASSO_SOURCE_DIR) + "/geo/plate-hole.geo";
  MshDocument doc = to_document(mesh_geo(geo, opt), geo);
  auto mesh = std::make_unique<QuadMesh>(std::move(doc.mesh));
  return *cache.emplace(size_factor, std::move(mesh)).first->second;
}

double frontal_size_factor(int index) {
  static const double factors[] = {1.0, 0.5, 0.25};
  return factors[index];
}

const QuadMesh& mesh_for(bool frontal, long arg) {
  return frontal ? frontal_plate(frontal_size_factor(static_cast<int>(arg))) : square(static_cast<int>(arg));
}

Region right_of(const QuadMesh& m, double x_min) {
  Region r;
  r.in.assign(m.quad_capacity(), 0);
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (!m.is_deleted(q) && m.centroid(q).x() >= x_min) r.in[i] = 1;
  }
  return r;
}

Region right_half(const QuadMesh& m) {
  double x_max = 0;
  for (std::size_t i = 0; i < m.node_capacity(); ++i) x_max = std::max(x_max, m.position(Node(static_cast<std::uint32_t>(i))).x());
  return right_of(m, 0.5 * x_max);
}

std::vector<Lasso> candidates(const QuadMesh& m, const Region& region) { return candidate_lassos(m, region.in); }

std::size_t total_quads(const std::vector<Lasso>& lassos) {
  std::size_t n = 0;
  for (const Lasso& l : lassos) n += l.size();
  return n;
}

}  // namespace quadlasso::bench
