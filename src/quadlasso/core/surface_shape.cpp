#include "quadlasso/core/surface_shape.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <numeric>

#include "quadlasso/core/quad_mesh.h"

namespace quadlasso {

namespace {

// The point of triangle (a, b, c) closest to p and its barycentric coordinates (Ericson, Real-Time
// Collision Detection, 5.1.5).
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, double& u, double& v, double& w) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) {
    u = 1, v = 0, w = 0;
    return a;
  }
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) {
    u = 0, v = 1, w = 0;
    return b;
  }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double t = d1 / (d1 - d3);
    u = 1 - t, v = t, w = 0;
    return a + t * ab;
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) {
    u = 0, v = 0, w = 1;
    return c;
  }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double t = d2 / (d2 - d6);
    u = 1 - t, v = 0, w = t;
    return a + t * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    u = 0, v = 1 - t, w = t;
    return b + t * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  v = vb * denom;
  w = vc * denom;
  u = 1 - v - w;
  return a + ab * v + ac * w;
}

}  // namespace

std::shared_ptr<const SurfaceShape> SurfaceShape::of_mesh(const QuadMesh& m, int surface) {
  auto s = std::make_shared<SurfaceShape>();
  std::vector<std::uint32_t> local(m.node_capacity(), UINT32_MAX);
  auto id = [&](Node v) {
    std::uint32_t& l = local[v.idx()];
    if (l == UINT32_MAX) {
      l = static_cast<std::uint32_t>(s->pts_.size());
      s->pts_.push_back(m.position(v));
      s->nrm_.push_back(Vec3::Zero());
    }
    return l;
  };
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (m.is_deleted(q) || m.surface(q) != surface) continue;
    const auto c = m.corners(q);
    std::array<std::uint32_t, 4> k{id(c[0]), id(c[1]), id(c[2]), id(c[3])};
    const auto p = m.points(q);
    const Vec3 n = 0.5 * (p[2] - p[0]).cross(p[3] - p[1]);
    for (std::uint32_t j : k) s->nrm_[j] += n;
    if ((p[2] - p[0]).squaredNorm() <= (p[3] - p[1]).squaredNorm()) {
      s->tri_.push_back({k[0], k[1], k[2]});
      s->tri_.push_back({k[0], k[2], k[3]});
    } else {
      s->tri_.push_back({k[0], k[1], k[3]});
      s->tri_.push_back({k[1], k[2], k[3]});
    }
  }
  for (Vec3& n : s->nrm_) {
    const double l = n.norm();
    n = l > 0 ? Vec3(n / l) : Vec3::UnitZ();
  }
  s->build_grid();
  return s;
}

std::shared_ptr<const SurfaceShape> SurfaceShape::with_normals(std::vector<Vec3> normals) const {
  auto s = std::make_shared<SurfaceShape>(*this);
  if (normals.size() == pts_.size()) s->nrm_ = std::move(normals);
  s->build_grid();
  return s;
}

void SurfaceShape::build_grid() {
  chordal_error_ = 0;
  Eigen::AlignedBox3d box;
  double edge_sum = 0;
  std::size_t edges = 0;
  for (const auto& t : tri_)
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t a = t[static_cast<std::size_t>(i)], b = t[static_cast<std::size_t>((i + 1) % 3)];
      const double len = (pts_[b] - pts_[a]).norm();
      edge_sum += len;
      ++edges;
      // The midpoint of a chord lies off the surface by about II(d, d) / 8, the second
      // fundamental form along the chord d, which is d . (n_b - n_a) to second order.
      chordal_error_ = std::max(chordal_error_, std::abs((pts_[b] - pts_[a]).dot(nrm_[b] - nrm_[a])) / 8.0);
    }
  for (const Vec3& p : pts_) box.extend(p);
  if (pts_.empty()) {
    cell_start_.assign(2, 0);
    return;
  }
  lo_ = box.min();
  const Vec3 ext = box.max() - box.min();
  // Cells about two mean edge lengths wide, at most about four per triangle.
  double cell = edges ? 2.0 * edge_sum / static_cast<double>(edges) : 1.0;
  if (!(cell > 0)) cell = std::max(ext.maxCoeff(), 1e-300);
  auto count = [&](double c) {
    double n = 1;
    for (int d = 0; d < 3; ++d) n *= std::floor(ext[d] / c) + 1;
    return n;
  };
  while (count(cell) > 4.0 * static_cast<double>(std::max<std::size_t>(tri_.size(), 1)) + 8) cell *= 1.5;
  cell_ = cell;
  for (int d = 0; d < 3; ++d) dims_[static_cast<std::size_t>(d)] = static_cast<int>(std::floor(ext[d] / cell)) + 1;
  const std::size_t ncell = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
  auto cell_range = [&](std::size_t t, std::array<int, 3>& a, std::array<int, 3>& b) {
    Eigen::AlignedBox3d tb;
    for (std::uint32_t k : tri_[t]) tb.extend(pts_[k]);
    for (int d = 0; d < 3; ++d) {
      a[static_cast<std::size_t>(d)] = std::clamp(static_cast<int>(std::floor((tb.min()[d] - lo_[d]) / cell_)), 0, dims_[static_cast<std::size_t>(d)] - 1);
      b[static_cast<std::size_t>(d)] = std::clamp(static_cast<int>(std::floor((tb.max()[d] - lo_[d]) / cell_)), 0, dims_[static_cast<std::size_t>(d)] - 1);
    }
  };
  auto index = [&](int x, int y, int z) { return (static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x; };
  cell_start_.assign(ncell + 1, 0);
  std::array<int, 3> a{}, b{};
  for (std::size_t t = 0; t < tri_.size(); ++t) {
    cell_range(t, a, b);
    for (int z = a[2]; z <= b[2]; ++z)
      for (int y = a[1]; y <= b[1]; ++y)
        for (int x = a[0]; x <= b[0]; ++x) ++cell_start_[index(x, y, z) + 1];
  }
  std::partial_sum(cell_start_.begin(), cell_start_.end(), cell_start_.begin());
  cell_tri_.assign(cell_start_.back(), 0);
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t t = 0; t < tri_.size(); ++t) {
    cell_range(t, a, b);
    for (int z = a[2]; z <= b[2]; ++z)
      for (int y = a[1]; y <= b[1]; ++y)
        for (int x = a[0]; x <= b[0]; ++x) cell_tri_[fill[index(x, y, z)]++] = static_cast<std::uint32_t>(t);
  }
}

SurfacePoint SurfaceShape::closest(const Vec3& p) const {
  SurfacePoint best;
  best.p = p;
  if (tri_.empty() || !p.allFinite()) return best;
  // Rings of cells around the cell of p clamped into the grid's box: every cell of ring r + 1 and
  // beyond is at least r cells from the clamped point, and no point of the box is nearer p than
  // the clamped point's distance to it allows.
  Vec3 pc = p;
  std::array<int, 3> c{};
  for (int d = 0; d < 3; ++d) {
    const double hi = lo_[d] + cell_ * dims_[static_cast<std::size_t>(d)];
    pc[d] = std::clamp(p[d], lo_[d], hi);
    c[static_cast<std::size_t>(d)] = std::clamp(static_cast<int>(std::floor((pc[d] - lo_[d]) / cell_)), 0, dims_[static_cast<std::size_t>(d)] - 1);
  }
  const double base = (p - pc).squaredNorm();
  const int rmax = std::max({dims_[0], dims_[1], dims_[2]});
  double best_d2 = DBL_MAX;
  std::uint32_t best_t = UINT32_MAX;
  double bu = 0, bv = 0, bw = 0;
  for (int r = 0; r <= rmax; ++r) {
    for (int z = c[2] - r; z <= c[2] + r; ++z) {
      if (z < 0 || z >= dims_[2]) continue;
      for (int y = c[1] - r; y <= c[1] + r; ++y) {
        if (y < 0 || y >= dims_[1]) continue;
        for (int x = c[0] - r; x <= c[0] + r; ++x) {
          if (x < 0 || x >= dims_[0]) continue;
          if (std::max({std::abs(x - c[0]), std::abs(y - c[1]), std::abs(z - c[2])}) != r) continue;
          const std::size_t cell = (static_cast<std::size_t>(z) * dims_[1] + y) * dims_[0] + x;
          for (std::uint32_t k = cell_start_[cell]; k < cell_start_[cell + 1]; ++k) {
            const std::uint32_t t = cell_tri_[k];
            const auto& tr = tri_[t];
            double u, v, w;
            const Vec3 q = closest_on_triangle(p, pts_[tr[0]], pts_[tr[1]], pts_[tr[2]], u, v, w);
            const double d2 = (q - p).squaredNorm();
            if (d2 < best_d2 || (d2 == best_d2 && t < best_t)) {
              best_d2 = d2;
              best_t = t;
              best.p = q;
              bu = u, bv = v, bw = w;
            }
          }
        }
      }
    }
    const double reach = r * cell_;
    if (best_t != UINT32_MAX && best_d2 <= base + reach * reach) break;
  }
  if (best_t == UINT32_MAX) return best;
  const auto& tr = tri_[best_t];
  // The smooth fit: Phong tessellation (Boubekeur and Alexa) with shape factor 1/2, the blend of
  // the facet point's projections onto the tangent planes of the facet's nodes, which follows a
  // circle or sphere through the nodes to fourth order in the facet size; its offset from the
  // facet is clamped to the chordal error, so the fit never leaves the input mesh by more.
  const double bary[3] = {bu, bv, bw};
  Vec3 lifted = Vec3::Zero();
  for (std::size_t k = 0; k < 3; ++k) {
    const Vec3& x = pts_[tr[k]];
    const Vec3& nk = nrm_[tr[k]];
    lifted += bary[k] * (best.p - (best.p - x).dot(nk) * nk);
  }
  Vec3 offset = 0.5 * (lifted - best.p);
  const double len = offset.norm();
  if (!(len <= chordal_error_)) offset *= len > 0 && std::isfinite(len) ? chordal_error_ / len : 0.0;
  best.p += offset;
  const Vec3 n = bu * nrm_[tr[0]] + bv * nrm_[tr[1]] + bw * nrm_[tr[2]];
  const double l = n.norm();
  best.n = l > 0 ? Vec3(n / l) : nrm_[tr[0]];
  best.ok = true;
  return best;
}

}  // namespace quadlasso
