#include "quadlasso/core/quality.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "quadlasso/core/quad_mesh.h"

namespace quadlasso {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Corners {
  std::array<Vec3, 4> e;      // e[i] = p[i+1] - p[i]
  std::array<double, 4> len;  // |e[i]|
  std::array<double, 4> area; // signed corner area at corner i: n . (e[i-1] x e[i])
};

Corners corners_of(const std::array<Vec3, 4>& p, const Vec3& n) {
  Corners c;
  for (int i = 0; i < 4; ++i) {
    c.e[i] = p[(i + 1) % 4] - p[i];
    c.len[i] = c.e[i].norm();
  }
  for (int i = 0; i < 4; ++i) c.area[i] = n.dot(c.e[(i + 3) % 4].cross(c.e[i]));
  return c;
}

Corners corners_of(const std::array<Vec3, 4>& p, const std::array<Vec3, 4>& n) {
  Corners c;
  for (int i = 0; i < 4; ++i) {
    c.e[i] = p[(i + 1) % 4] - p[i];
    c.len[i] = c.e[i].norm();
  }
  for (int i = 0; i < 4; ++i) c.area[i] = n[i].dot(c.e[(i + 3) % 4].cross(c.e[i]));
  return c;
}

double scaled_jacobian_of(const Corners& c) {
  for (double l : c.len)
    if (l < DBL_MIN) return 0.0;
  double sj = DBL_MAX;
  for (int i = 0; i < 4; ++i) sj = std::min(sj, c.area[i] / (c.len[i] * c.len[(i + 3) % 4]));
  return sj;
}

QuadQuality quality_of(const Corners& c);

}  // namespace

double corner_scaled_jacobian(const std::array<Vec3, 4>& p, const Vec3& n, int i) {
  const Vec3 a = p[(i + 3) % 4] - p[i];  // towards the previous corner
  const Vec3 b = p[(i + 1) % 4] - p[i];  // towards the next corner
  const double la = a.norm(), lb = b.norm();
  if (la < DBL_MIN || lb < DBL_MIN) return 0.0;
  return n.dot(b.cross(a)) / (la * lb);
}

double scaled_jacobian(const std::array<Vec3, 4>& p, const Vec3& n) { return scaled_jacobian_of(corners_of(p, n)); }
double scaled_jacobian(const std::array<Vec3, 4>& p, const std::array<Vec3, 4>& n) {
  return scaled_jacobian_of(corners_of(p, n));
}
QuadQuality quad_quality(const std::array<Vec3, 4>& p, const Vec3& n) { return quality_of(corners_of(p, n)); }
QuadQuality quad_quality(const std::array<Vec3, 4>& p, const std::array<Vec3, 4>& n) {
  return quality_of(corners_of(p, n));
}

namespace {

QuadQuality quality_of(const Corners& c) {
  QuadQuality q;
  bool short_edge = false;
  for (double l : c.len) short_edge |= l < DBL_MIN;
  q.area = 0.25 * (c.area[0] + c.area[1] + c.area[2] + c.area[3]);

  if (short_edge) {
    q.scaled_jacobian = 0.0;
    q.shape = 0.0;
    q.condition = DBL_MAX;
    q.min_angle_deg = 360.0;  // Verdict's values for a zero-length edge
    q.max_angle_deg = 0.0;
    q.aspect_ratio = DBL_MAX;
    return q;
  }
  double sj = DBL_MAX, shape = DBL_MAX, cond = 0.0;
  bool negative = false;
  for (int i = 0; i < 4; ++i) {
    const int j = (i + 3) % 4;
    sj = std::min(sj, c.area[i] / (c.len[i] * c.len[j]));
    shape = std::min(shape, c.area[i] / (c.len[i] * c.len[i] + c.len[j] * c.len[j]));
    const double ci = c.area[i] < DBL_MIN ? DBL_MAX : (c.len[i] * c.len[i] + c.len[j] * c.len[j]) / c.area[i];
    cond = std::max(cond, ci);
    negative |= c.area[i] < 0;
  }
  q.scaled_jacobian = sj;
  shape *= 2.0;
  q.shape = shape < DBL_MIN ? 0.0 : shape;
  q.condition = cond >= DBL_MAX ? DBL_MAX : cond / 2.0;

  double amin = 360.0, amax = 0.0;
  for (int i = 0; i < 4; ++i) {
    const int k = (i + 1) % 4;
    const double cosv = std::clamp(-c.e[i].dot(c.e[k]) / (c.len[i] * c.len[k]), -1.0, 1.0);
    const double a = std::acos(cosv) * 180.0 / kPi;
    amin = std::min(amin, a);
    amax = std::max(amax, a);
  }
  if (negative) amax = 360.0 - amax;
  q.min_angle_deg = amin;
  q.max_angle_deg = amax;

  const double hm = std::max({c.len[0], c.len[1], c.len[2], c.len[3]});
  const double denom = c.area[0] + c.area[1] + c.area[2] + c.area[3];
  const double ar = hm * (c.len[0] + c.len[1] + c.len[2] + c.len[3]) / denom;
  q.aspect_ratio = denom <= 0 ? DBL_MAX : std::min(ar, DBL_MAX);
  return q;
}

}  // namespace

std::array<Vec3, 4> corner_normals(const QuadMesh& m, int surface, const std::array<Vec3, 4>& p) {
  const SurfaceInfo& info = m.surface_info(surface);
  if (!info.shape) return {info.normal, info.normal, info.normal, info.normal};
  return {info.shape->normal_at(p[0]), info.shape->normal_at(p[1]), info.shape->normal_at(p[2]),
          info.shape->normal_at(p[3])};
}

double corner_scaled_jacobian(const QuadMesh& m, int surface, const std::array<Vec3, 4>& p, int i) {
  return corner_scaled_jacobian(p, m.normal_at(surface, p[static_cast<std::size_t>(i)]), i);
}

double scaled_jacobian(const QuadMesh& m, int surface, const std::array<Vec3, 4>& p) {
  const SurfaceInfo& info = m.surface_info(surface);
  if (!info.shape) return scaled_jacobian(p, info.normal);
  return scaled_jacobian(p, corner_normals(m, surface, p));
}

double scaled_jacobian(const QuadMesh& m, Quad q) { return scaled_jacobian(m, m.surface(q), m.points(q)); }
QuadQuality quad_quality(const QuadMesh& m, Quad q) {
  const SurfaceInfo& info = m.surface_info(m.surface(q));
  const auto p = m.points(q);
  if (!info.shape) return quad_quality(p, info.normal);
  return quad_quality(p, corner_normals(m, m.surface(q), p));
}

QualitySummary summarize_quality(const QuadMesh& m) {
  QualitySummary s;
  s.min_scaled_jacobian = DBL_MAX;
  s.min_shape = DBL_MAX;
  s.min_angle_deg = 360.0;
  double sum_sj = 0, sum_shape = 0;
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (m.is_deleted(q)) continue;
    const QuadQuality qq = quad_quality(m, q);
    ++s.quads;
    s.min_scaled_jacobian = std::min(s.min_scaled_jacobian, qq.scaled_jacobian);
    sum_sj += qq.scaled_jacobian;
    s.inverted += qq.scaled_jacobian <= 0.0;
    s.min_shape = std::min(s.min_shape, qq.shape);
    sum_shape += qq.shape;
    s.max_condition = std::max(s.max_condition, qq.condition);
    s.min_angle_deg = std::min(s.min_angle_deg, qq.min_angle_deg);
    s.max_angle_deg = std::max(s.max_angle_deg, qq.max_angle_deg);
    s.max_aspect_ratio = std::max(s.max_aspect_ratio, qq.aspect_ratio);
    s.area += qq.area;
    // Clamped as a double: a scaled Jacobian that is not finite must not reach the conversion.
    const double tenths = std::floor(qq.scaled_jacobian * 10.0);
    const int bin = !(tenths > 0.0) ? 0 : tenths >= 9.0 ? 9 : static_cast<int>(tenths);
    ++s.sj_histogram[static_cast<std::size_t>(bin)];
  }
  if (s.quads == 0) {
    s.min_scaled_jacobian = s.min_shape = 0;
    s.min_angle_deg = 0;
  } else {
    s.mean_scaled_jacobian = sum_sj / static_cast<double>(s.quads);
    s.mean_shape = sum_shape / static_cast<double>(s.quads);
  }
  for (std::size_t i = 0; i < m.node_capacity(); ++i) {
    const Node v(static_cast<std::uint32_t>(i));
    if (m.is_deleted(v) || m.is_isolated(v)) continue;
    ++s.nodes;
    if (!m.is_boundary(v)) ++s.valence[m.valence(v)];
  }
  return s;
}

}  // namespace quadlasso
