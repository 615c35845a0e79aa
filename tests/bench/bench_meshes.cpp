#include "bench_meshes.h"

#include <algorithm>
#include <map>
#include <memory>

#include "quadlasso/gmsh/mesher.h"
#include "quadlasso/io/msh_convert.h"
#include "unit/mesh_builders.h"

namespace quadlasso::bench {

QuadMesh structured_square(int n) {
  const double h = 1.0 / n;
  test::Frame unit;
  unit.ex = Vec3(h, 0, 0);
  unit.ey = Vec3(0, h, 0);
  return std::move(test::make_grid(n, n, unit).mesh);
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
