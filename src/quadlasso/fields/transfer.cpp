#include "quadlasso/fields/transfer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <optional>

namespace quadlasso {

namespace {

bool same_bits(const Vec3& a, const Vec3& b) { return std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0; }

// The live entities of a mesh by tag.
struct TagIndex {
  std::unordered_map<std::size_t, Node> node;
  std::unordered_map<std::size_t, Quad> quad;
  std::unordered_map<std::size_t, Line> line;
  explicit TagIndex(const QuadMesh& m) {
    node.reserve(m.n_nodes());
    quad.reserve(m.n_quads());
    line.reserve(m.n_lines());
    for (std::size_t i = 0; i < m.node_capacity(); ++i) {
      const Node v(static_cast<std::uint32_t>(i));
      if (!m.is_deleted(v)) node.emplace(m.tag(v), v);
    }
    for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
      const Quad q(static_cast<std::uint32_t>(i));
      if (!m.is_deleted(q)) quad.emplace(m.tag(q), q);
    }
    for (std::size_t i = 0; i < m.line_capacity(); ++i) {
      const Line l(static_cast<std::uint32_t>(i));
      if (!m.is_deleted(l)) line.emplace(m.tag(l), l);
    }
  }
};

std::array<Vec3, 4> file_points(const QuadMesh& m, Quad q) {
  const auto c = m.file_corners(q);
  return {m.position(c[0]), m.position(c[1]), m.position(c[2]), m.position(c[3])};
}

// The bilinear map of a quad (corners in file order) and its inverse.
Vec3 bilinear(const std::array<Vec3, 4>& p, double s, double t) {
  return (1 - s) * (1 - t) * p[0] + s * (1 - t) * p[1] + s * t * p[2] + (1 - s) * t * p[3];
}
std::array<double, 4> shape(double s, double t) { return {(1 - s) * (1 - t), s * (1 - t), s * t, (1 - s) * t}; }

// (s, t) with bilinear(p, s, t) closest to x (Gauss-Newton from the centre); false when it fails.
bool invert(const std::array<Vec3, 4>& p, const Vec3& x, double& s, double& t) {
  s = t = 0.5;
  for (int it = 0; it < 40; ++it) {
    const Vec3 r = bilinear(p, s, t) - x;
    const Vec3 ds = (1 - t) * (p[1] - p[0]) + t * (p[2] - p[3]);
    const Vec3 dt = (1 - s) * (p[3] - p[0]) + s * (p[2] - p[1]);
    const double a = ds.dot(ds), b = ds.dot(dt), c = dt.dot(dt), g1 = ds.dot(r), g2 = dt.dot(r);
    const double det = a * c - b * b;
    if (!(det > 0) || !std::isfinite(det)) return false;
    const double dS = -(c * g1 - b * g2) / det, dT = -(a * g2 - b * g1) / det;
    s += dS;
    t += dT;
    if (!std::isfinite(s) || !std::isfinite(t) || std::abs(s) > 1e6 || std::abs(t) > 1e6) return false;
    if (std::abs(dS) + std::abs(dT) < 1e-15) break;
  }
  return true;
}

// A uniform grid of the old quads' bounding boxes, for point location and overlaps.
class QuadGrid {
 public:
  explicit QuadGrid(const QuadMesh& m) : m_(m) {
    double area = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
      const Quad q(static_cast<std::uint32_t>(i));
      if (m.is_deleted(q)) continue;
      const auto p = file_points(m, q);
      area += 0.5 * (p[2] - p[0]).cross(p[3] - p[1]).norm();
      ++n;
    }
    cell_ = n ? std::sqrt(area / static_cast<double>(n)) : 1.0;
    if (!(cell_ > 0) || !std::isfinite(cell_)) cell_ = 1.0;
    for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
      const Quad q(static_cast<std::uint32_t>(i));
      if (m.is_deleted(q)) continue;
      const auto p = file_points(m, q);
      Vec3 lo = p[0], hi = p[0];
      for (const Vec3& x : p) {
        lo = lo.cwiseMin(x);
        hi = hi.cwiseMax(x);
      }
      // A box over more cells than the grid has quads (a sliver across a file's whole extent,
      // or coordinates far out) is kept aside and returned by every query instead.
      if (cells_in(lo, hi) > static_cast<double>(n) + 64) {
        oversized_.push_back(q.idx());
        continue;
      }
      for_cells(lo, hi, kLowest, kHighest, [&](std::uint64_t key) { cells_[key].push_back(q.idx()); });
      for (int a = 0; a < 3; ++a) {
        first_[a] = std::min(first_[a], coord(lo[a] - pad()));
        last_[a] = std::max(last_[a], coord(hi[a] + pad()));
      }
    }
  }

  // Old quads whose boxes meet the box [lo, hi], each once, in increasing index order.
  std::vector<std::uint32_t> near(const Vec3& lo, const Vec3& hi) const {
    std::vector<std::uint32_t> out = oversized_;
    // Only the cells some quad's box covers: a query box far larger than the grid, or far
    // outside it, costs no more than the grid.
    for_cells(lo, hi, first_, last_, [&](std::uint64_t key) {
      auto it = cells_.find(key);
      if (it != cells_.end()) out.insert(out.end(), it->second.begin(), it->second.end());
    });
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  }
  double cell() const { return cell_; }

 private:
  // A cell coordinate, within +-2^40 (a coordinate beyond, or not a number, lands at the edge:
  // converting an infinite or huge quotient to an integer is undefined).
  static constexpr double kFar = 1099511627776.0;
  long long coord(double x) const {
    const double v = std::floor(x / cell_);
    return static_cast<long long>(v > -kFar ? (v < kFar ? v : kFar) : -kFar);
  }
  double pad() const { return 1e-9 * cell_; }
  double cells_in(const Vec3& lo, const Vec3& hi) const {
    double c = 1;
    for (int k = 0; k < 3; ++k) c *= static_cast<double>(coord(hi[k] + pad()) - coord(lo[k] - pad()) + 1);
    return c;
  }
  using Cells = std::array<long long, 3>;
  static constexpr Cells kLowest{{std::numeric_limits<long long>::min(), std::numeric_limits<long long>::min(),
                               std::numeric_limits<long long>::min()}};
  static constexpr Cells kHighest{{std::numeric_limits<long long>::max(), std::numeric_limits<long long>::max(),
                                std::numeric_limits<long long>::max()}};
  // Every cell of the box [lo, hi] that lies within cells [from, to] per axis.
  template <class F>
  void for_cells(const Vec3& lo, const Vec3& hi, const Cells& from, const Cells& to, F f) const {
    Cells a{}, b{};
    for (int k = 0; k < 3; ++k) {
      a[k] = std::max(coord(lo[k] - pad()), from[k]);
      b[k] = std::min(coord(hi[k] + pad()), to[k]);
    }
    for (long long x = a[0]; x <= b[0]; ++x)
      for (long long y = a[1]; y <= b[1]; ++y)
        for (long long z = a[2]; z <= b[2]; ++z) f(key(x, y, z));
  }
  static std::uint64_t key(long long x, long long y, long long z) {
    auto part = [](long long v) { return static_cast<std::uint64_t>(v + (1LL << 20)) & 0x1fffffULL; };
    return part(x) << 42 | part(y) << 21 | part(z);
  }

  const QuadMesh& m_;
  double cell_ = 1.0;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
  std::vector<std::uint32_t> oversized_;  // quads whose boxes cover too many cells (increasing)
  // The cells the stored boxes cover, per axis (none yet: first above last).
  Cells first_ = kHighest, last_ = kLowest;
};

// Where a point lies in the old mesh: a quad and its (s, t) there.
struct Location {
  Quad quad;
  double s = 0, t = 0;
  bool inside = false;
};

// The old quad containing `x` among those `usable` accepts (the first by index), or the nearest.
template <class Usable>
std::optional<Location> locate(const QuadMesh& m, const QuadGrid& grid, const Vec3& x, Usable usable) {
  const double eps = 1e-9;
  std::optional<Location> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (int ring = 0; ring <= 2; ++ring) {
    const Vec3 r = Vec3::Constant(ring * grid.cell());
    for (std::uint32_t qi : grid.near(x - r, x + r)) {
      const Quad q(qi);
      if (!usable(q)) continue;
      const auto p = file_points(m, q);
      double s = 0, t = 0;
      if (!invert(p, x, s, t)) continue;
      const double size = (p[2] - p[0]).norm() + (p[3] - p[1]).norm();
      const bool in = s >= -eps && s <= 1 + eps && t >= -eps && t <= 1 + eps && (bilinear(p, s, t) - x).norm() <= 1e-9 * size;
      if (in) return Location{q, s, t, true};
      const double cs = std::clamp(s, 0.0, 1.0), ct = std::clamp(t, 0.0, 1.0);
      const double d = (bilinear(p, cs, ct) - x).norm();
      if (d < best_d) {
        best_d = d;
        best = Location{q, cs, ct, false};
      }
    }
    if (best) break;  // nothing contains the point: the nearest of the first ring that has any
  }
  return best;
}

// 2-D polygons in the plane of a quad, for intersections.
using P2 = Eigen::Vector2d;
struct Plane {
  Vec3 o, e1, e2;
  P2 map(const Vec3& x) const { return {(x - o).dot(e1), (x - o).dot(e2)}; }
};
Plane plane_of(const std::array<Vec3, 4>& p) {
  Vec3 n = (p[2] - p[0]).cross(p[3] - p[1]);
  if (n.norm() == 0) n = Vec3::UnitZ();
  n.normalize();
  Vec3 e1 = p[1] - p[0];
  e1 -= e1.dot(n) * n;
  if (e1.norm() == 0) e1 = n.unitOrthogonal();
  e1.normalize();
  return {p[0], e1, n.cross(e1)};
}
double signed_area(const std::vector<P2>& poly) {
  double a = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const P2& u = poly[i];
    const P2& v = poly[(i + 1) % poly.size()];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return 0.5 * a;
}
std::vector<P2> ccw(std::vector<P2> poly) {
  if (signed_area(poly) < 0) std::reverse(poly.begin(), poly.end());
  return poly;
}
// The area of the intersection of two convex polygons (both counter-clockwise): Sutherland-Hodgman.
double overlap_area(const std::vector<P2>& subject, const std::vector<P2>& clip) {
  std::vector<P2> out = subject;
  for (std::size_t i = 0; i < clip.size() && !out.empty(); ++i) {
    const P2 a = clip[i], b = clip[(i + 1) % clip.size()];
    auto side = [&](const P2& p) { return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x()); };
    std::vector<P2> in;
    in.swap(out);
    for (std::size_t k = 0; k < in.size(); ++k) {
      const P2 p = in[k], q = in[(k + 1) % in.size()];
      const double sp = side(p), sq = side(q);
      if (sp >= 0) out.push_back(p);
      if ((sp >= 0) != (sq >= 0)) {
        const double f = sp / (sp - sq);
        out.push_back(p + f * (q - p));
      }
    }
  }
  return out.size() < 3 ? 0.0 : std::max(0.0, signed_area(out));
}

// A view's entries by tag: where each starts in `values` and how many values it has.
struct Entries {
  std::unordered_map<std::size_t, std::pair<std::size_t, std::size_t>> at;
  bool increasing = true;
  Entries(const MshView& v, std::size_t components) {
    at.reserve(v.tags.size());
    std::size_t offset = 0;
    for (std::size_t i = 0; i < v.tags.size(); ++i) {
      std::size_t n = components;
      if (v.kind == MshView::Kind::element_node_data)
        n *= i < v.nodes_per_element.size() && v.nodes_per_element[i] > 0 ? static_cast<std::size_t>(v.nodes_per_element[i]) : 0;
      if (offset + n > v.values.size()) break;
      at.emplace(v.tags[i], std::make_pair(offset, n));
      offset += n;
      if (i > 0 && v.tags[i] <= v.tags[i - 1]) increasing = false;
    }
  }
};

struct Carrier {
  const QuadMesh& from;
  const QuadMesh& to;
  const TagIndex& old;
  const QuadGrid& grid;
  TransferReport& rep;
  const FileOrder* from_order;
  const FileOrder* to_order;

  bool node_unchanged(Node v) const {
    auto it = old.node.find(to.tag(v));
    return it != old.node.end() && same_bits(from.position(it->second), to.position(v));
  }
  bool quad_unchanged(Quad q) const {
    auto it = old.quad.find(to.tag(q));
    if (it == old.quad.end()) return false;
    const auto a = from.file_corners(it->second), b = to.file_corners(q);
    for (int k = 0; k < 4; ++k) {
      const Node x = a[static_cast<std::size_t>(k)], y = b[static_cast<std::size_t>(k)];
      if (from.tag(x) != to.tag(y) || !same_bits(from.position(x), to.position(y))) return false;
    }
    return true;
  }
  bool line_unchanged(Line l) const {
    auto it = old.line.find(to.tag(l));
    if (it == old.line.end()) return false;
    const auto a = from.line_nodes(it->second), b = to.line_nodes(l);
    for (int k = 0; k < 2; ++k) {
      const Node x = a[static_cast<std::size_t>(k)], y = b[static_cast<std::size_t>(k)];
      if (from.tag(x) != to.tag(y) || !same_bits(from.position(x), to.position(y))) return false;
    }
    return true;
  }
};

const double* values_of(const MshView& v, const Entries& e, std::size_t tag, std::size_t n) {
  auto it = e.at.find(tag);
  if (it == e.at.end() || it->second.second != n) return nullptr;
  return v.values.data() + it->second.first;
}

// One view carried over. New entries are collected as (tag, values) and ordered at the end.
MshView carry_view(const Carrier& c, const MshView& v, const ViewValues* given) {
  const std::size_t comp = v.components > 0 ? static_cast<std::size_t>(v.components) : 1;
  const Entries e(v, comp);
  struct Out {
    std::size_t tag;
    std::vector<double> values;
    int npe = 0;
  };
  std::vector<Out> out;
  std::unordered_map<std::size_t, std::size_t> out_at;  // tag -> index in out
  auto put = [&](std::size_t tag, std::vector<double> vals, int npe) {
    out_at.emplace(tag, out.size());
    out.push_back({tag, std::move(vals), npe});
  };
  auto give = [&](std::size_t tag, std::size_t n, int npe) {
    if (!given) return false;
    auto it = given->find(tag);
    if (it == given->end() || it->second.size() != n) return false;
    put(tag, it->second, npe);
    ++c.rep.given;
    return true;
  };
  auto keep = [&](std::size_t tag, std::size_t n, int npe) {
    const double* x = values_of(v, e, tag, n);
    if (!x) return false;
    put(tag, std::vector<double>(x, x + n), npe);
    ++c.rep.kept;
    return true;
  };

  if (v.kind == MshView::Kind::node_data) {
    auto usable = [&](Quad q) {
      for (Node w : c.from.corners(q))
        if (!values_of(v, e, c.from.tag(w), comp)) return false;
      return true;
    };
    for (std::size_t i = 0; i < c.to.node_capacity(); ++i) {
      const Node n(static_cast<std::uint32_t>(i));
      if (c.to.is_deleted(n)) continue;
      const std::size_t tag = c.to.tag(n);
      if (give(tag, comp, 0)) continue;
      if (c.node_unchanged(n)) {
        keep(tag, comp, 0);
        continue;
      }
      const std::optional<Location> at = locate(c.from, c.grid, c.to.position(n), usable);
      if (!at) continue;
      const auto corners = c.from.file_corners(at->quad);
      const auto w = shape(at->s, at->t);
      std::vector<double> vals(comp, 0.0);
      for (std::size_t k = 0; k < 4; ++k) {
        const double* x = values_of(v, e, c.from.tag(corners[k]), comp);
        for (std::size_t j = 0; j < comp; ++j) vals[j] += w[k] * x[j];
      }
      put(tag, std::move(vals), 0);
      ++c.rep.transferred;
      c.rep.extrapolated += !at->inside;
    }
  } else {
    const bool per_node = v.kind == MshView::Kind::element_node_data;
    // Quads.
    for (std::size_t i = 0; i < c.to.quad_capacity(); ++i) {
      const Quad q(static_cast<std::uint32_t>(i));
      if (c.to.is_deleted(q)) continue;
      const std::size_t tag = c.to.tag(q);
      const std::size_t n = per_node ? 4 * comp : comp;
      const int npe = per_node ? 4 : 0;
      if (give(tag, n, npe)) continue;
      if (c.quad_unchanged(q)) {
        keep(tag, n, npe);
        continue;
      }
      const auto p = file_points(c.to, q);
      Vec3 lo = p[0], hi = p[0];
      for (const Vec3& x : p) {
        lo = lo.cwiseMin(x);
        hi = hi.cwiseMax(x);
      }
      const int surface = c.to.surface(q);
      auto source = [&](Quad f) -> const double* {
        if (c.from.surface(f) != surface) return nullptr;
        return values_of(v, e, c.from.tag(f), n);
      };
      std::vector<double> vals(n, 0.0);
      if (!per_node) {
        const Plane pl = plane_of(p);
        const std::vector<P2> clip = ccw({pl.map(p[0]), pl.map(p[1]), pl.map(p[2]), pl.map(p[3])});
        double total = 0;
        for (std::uint32_t fi : c.grid.near(lo, hi)) {
          const Quad f(fi);
          const double* x = source(f);
          if (!x) continue;
          const auto fp = file_points(c.from, f);
          const double a = overlap_area(ccw({pl.map(fp[0]), pl.map(fp[1]), pl.map(fp[2]), pl.map(fp[3])}), clip);
          if (!(a > 0)) continue;
          total += a;
          for (std::size_t j = 0; j < n; ++j) vals[j] += a * x[j];
        }
        if (!(total > 0)) continue;
        for (double& x : vals) x /= total;
      } else {
        // Each corner's values from the old quad that the new quad's corner region lies in.
        const Vec3 centre = 0.25 * (p[0] + p[1] + p[2] + p[3]);
        bool ok = true;
        for (std::size_t k = 0; k < 4 && ok; ++k) {
          const Vec3 inward = p[k] + 1e-6 * (centre - p[k]);
          const std::optional<Location> at =
              locate(c.from, c.grid, inward, [&](Quad f) { return source(f) != nullptr; });
          if (!at) {
            ok = false;
            break;
          }
          const auto fp = file_points(c.from, at->quad);
          double s = 0, t = 0;
          if (!invert(fp, p[k], s, t)) {
            s = at->s;
            t = at->t;
          }
          const auto w = shape(s, t);
          const double* x = source(at->quad);
          for (std::size_t j = 0; j < comp; ++j)
            for (std::size_t m = 0; m < 4; ++m) vals[k * comp + j] += w[m] * x[m * comp + j];
          c.rep.extrapolated += !at->inside;
        }
        if (!ok) continue;
      }
      put(tag, std::move(vals), npe);
      ++c.rep.transferred;
    }
    // Line elements: the old ones of the same curve, by the length shared.
    std::map<int, std::vector<Line>> old_lines;
    for (const auto& [t, l] : c.old.line) old_lines[c.from.curve(l)].push_back(l);
    for (auto& [curve, ls] : old_lines)
      std::sort(ls.begin(), ls.end(), [](Line a, Line b) { return a.idx() < b.idx(); });
    for (std::size_t i = 0; i < c.to.line_capacity(); ++i) {
      const Line l(static_cast<std::uint32_t>(i));
      if (c.to.is_deleted(l)) continue;
      const std::size_t tag = c.to.tag(l);
      const std::size_t n = per_node ? 2 * comp : comp;
      const int npe = per_node ? 2 : 0;
      if (give(tag, n, npe)) continue;
      if (c.line_unchanged(l)) {
        keep(tag, n, npe);
        continue;
      }
      const auto ends = c.to.line_nodes(l);
      const Vec3 a = c.to.position(ends[0]), b = c.to.position(ends[1]);
      const double len = (b - a).norm();
      auto it = old_lines.find(c.to.curve(l));
      if (it == old_lines.end() || !(len > 0)) continue;
      const Vec3 d = (b - a) / len;
      std::vector<double> vals(n, 0.0);
      double total = 0;
      std::array<double, 2> best_gap{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
      for (Line f : it->second) {
        const double* x = values_of(v, e, c.from.tag(f), n);
        if (!x) continue;
        const auto fe = c.from.line_nodes(f);
        const Vec3 pa = c.from.position(fe[0]), pb = c.from.position(fe[1]);
        const Vec3 mid = 0.5 * (pa + pb) - a;
        if ((mid - mid.dot(d) * d).norm() > 0.5 * len) continue;  // another stretch of the curve
        const double ta = (pa - a).dot(d), tb = (pb - a).dot(d);
        if (!per_node) {
          const double o = std::min(std::max(ta, tb), len) - std::max(std::min(ta, tb), 0.0);
          if (!(o > 0)) continue;
          total += o;
          for (std::size_t j = 0; j < n; ++j) vals[j] += o * x[j];
        } else {
          // Each end from the old line element whose span holds it (or comes nearest).
          for (std::size_t k = 0; k < 2; ++k) {
            const double at = k == 0 ? 0.0 : len;
            const double lo2 = std::min(ta, tb), hi2 = std::max(ta, tb);
            const double gap = at < lo2 ? lo2 - at : at > hi2 ? at - hi2 : 0.0;
            if (gap >= best_gap[k] || !(hi2 > lo2)) continue;
            best_gap[k] = gap;
            const double u = std::clamp((at - ta) / (tb - ta), 0.0, 1.0);
            for (std::size_t j = 0; j < comp; ++j) vals[k * comp + j] = (1 - u) * x[j] + u * x[comp + j];
          }
          total = 1;
        }
      }
      if (!(total > 0)) continue;
      if (!per_node)
        for (double& x : vals) x /= total;
      put(tag, std::move(vals), npe);
      ++c.rep.transferred;
    }
  }

  // Elements that are neither quads nor line elements (points): kept as they are.
  MshView r = v;
  r.tags.clear();
  r.values.clear();
  r.nodes_per_element.clear();
  std::vector<Out> others;
  if (v.kind != MshView::Kind::node_data) {
    std::size_t offset = 0;
    for (std::size_t i = 0; i < v.tags.size(); ++i) {
      auto it = e.at.find(v.tags[i]);
      if (it == e.at.end()) break;
      const std::size_t tag = v.tags[i];
      if (!c.old.quad.count(tag) && !c.old.line.count(tag) && !out_at.count(tag)) {
        others.push_back({tag, std::vector<double>(v.values.begin() + static_cast<std::ptrdiff_t>(it->second.first),
                                                   v.values.begin() + static_cast<std::ptrdiff_t>(it->second.first + it->second.second)),
                          i < v.nodes_per_element.size() ? v.nodes_per_element[i] : 0});
        ++c.rep.kept;
      }
      offset += it->second.second;
    }
    for (Out& o : others) {
      out_at.emplace(o.tag, out.size());
      out.push_back(std::move(o));
    }
  }

  // Order: by tag when the old entries were; the new file's order when they followed the old
  // file's; otherwise the old entries' order for the tags still there, then the new ones by tag.
  const bool nodes = v.kind == MshView::Kind::node_data;
  auto follows = [&](const FileOrder* fo) {
    if (!fo) return false;
    const std::vector<std::size_t>& list = nodes ? fo->nodes : fo->elements;
    std::unordered_map<std::size_t, std::size_t> rank;
    rank.reserve(list.size());
    for (std::size_t i = 0; i < list.size(); ++i) rank.emplace(list[i], i);
    std::size_t last = 0;
    for (std::size_t i = 0; i < v.tags.size(); ++i) {
      auto it = rank.find(v.tags[i]);
      if (it == rank.end() || (i > 0 && it->second <= last)) return false;
      last = it->second;
    }
    return true;
  };
  std::vector<std::size_t> order;
  order.reserve(out.size());
  if (!e.increasing && c.to_order && follows(c.from_order)) {
    const std::vector<std::size_t>& list = nodes ? c.to_order->nodes : c.to_order->elements;
    std::vector<std::uint8_t> placed(out.size(), 0);
    for (std::size_t t : list) {
      auto it = out_at.find(t);
      if (it == out_at.end() || placed[it->second]) continue;
      placed[it->second] = 1;
      order.push_back(it->second);
    }
    for (std::size_t k = 0; k < out.size(); ++k)
      if (!placed[k]) order.push_back(k);  // not in the file (cannot happen for a consistent document)
  } else if (e.increasing) {
    for (std::size_t k = 0; k < out.size(); ++k) order.push_back(k);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return out[a].tag < out[b].tag; });
  } else {
    std::vector<std::uint8_t> placed(out.size(), 0);
    for (std::size_t t : v.tags) {
      auto it = out_at.find(t);
      if (it == out_at.end() || placed[it->second]) continue;
      placed[it->second] = 1;
      order.push_back(it->second);
    }
    std::vector<std::size_t> rest;
    for (std::size_t k = 0; k < out.size(); ++k)
      if (!placed[k]) rest.push_back(k);
    std::sort(rest.begin(), rest.end(), [&](std::size_t a, std::size_t b) { return out[a].tag < out[b].tag; });
    order.insert(order.end(), rest.begin(), rest.end());
  }
  for (std::size_t k : order) {
    r.tags.push_back(out[k].tag);
    r.values.insert(r.values.end(), out[k].values.begin(), out[k].values.end());
    if (v.kind == MshView::Kind::element_node_data) r.nodes_per_element.push_back(out[k].npe);
  }
  for (const auto& [tag, where] : e.at) c.rep.dropped += !out_at.count(tag);
  if (r.int_tags.size() >= 3) r.int_tags[2] = static_cast<long long>(r.tags.size());
  return r;
}

}  // namespace

FileOrder file_order(const MshDocument& doc) {
  FileOrder o;
  const MshFile f = to_msh(doc, nullptr, false);
  for (const MshNodeBlock& b : f.node_blocks) o.nodes.insert(o.nodes.end(), b.tags.begin(), b.tags.end());
  for (const MshElementBlock& b : f.element_blocks) o.elements.insert(o.elements.end(), b.tags.begin(), b.tags.end());
  return o;
}

std::vector<MshView> transfer_views(const QuadMesh& from, const std::vector<MshView>& views, const QuadMesh& to,
                                    const std::vector<ViewValues>* given, TransferReport* report, const FileOrder* from_order,
                                    const FileOrder* to_order) {
  TransferReport local;
  TransferReport& rep = report ? *report : local;
  std::vector<MshView> out;
  if (views.empty()) return out;
  const TagIndex old(from);
  const QuadGrid grid(from);
  const Carrier c{from, to, old, grid, rep, from_order, to_order};
  out.reserve(views.size());
  for (std::size_t i = 0; i < views.size(); ++i)
    out.push_back(carry_view(c, views[i], given && i < given->size() ? &(*given)[i] : nullptr));
  return out;
}

MshViewBasis view_basis_of(const MshDocument& doc, const MshView& view) {
  const QuadMesh& m = doc.mesh;
  const TagIndex index(m);
  MshViewBasis b;
  b.known = true;
  if (view.kind == MshView::Kind::node_data) {
    b.node_xyz.reserve(3 * view.tags.size());
    for (std::size_t t : view.tags) {
      auto it = index.node.find(t);
      const Vec3 p = it == index.node.end() ? Vec3::Constant(std::numeric_limits<double>::quiet_NaN()) : m.position(it->second);
      b.node_xyz.insert(b.node_xyz.end(), {p.x(), p.y(), p.z()});
    }
    return b;
  }
  std::unordered_map<std::size_t, std::pair<const MshElementBlock*, std::size_t>> verbatim;
  for (const MshElementBlock& blk : doc.verbatim_blocks)
    for (std::size_t i = 0; i < blk.tags.size(); ++i) verbatim.emplace(blk.tags[i], std::make_pair(&blk, i));
  for (std::size_t t : view.tags) {
    if (auto q = index.quad.find(t); q != index.quad.end()) {
      for (Node v : m.file_corners(q->second)) b.element_nodes.push_back(m.tag(v));
    } else if (auto l = index.line.find(t); l != index.line.end()) {
      for (Node v : m.line_nodes(l->second)) b.element_nodes.push_back(m.tag(v));
    } else if (auto p = verbatim.find(t); p != verbatim.end()) {
      const auto& [blk, i] = p->second;
      const std::size_t per = static_cast<std::size_t>(msh_nodes_per_element(blk->type));
      b.element_nodes.insert(b.element_nodes.end(), blk->nodes.begin() + static_cast<std::ptrdiff_t>(per * i),
                             blk->nodes.begin() + static_cast<std::ptrdiff_t>(per * i + per));
    } else {
      b.known = false;  // an element the document does not have: writing leaves the view out
    }
  }
  return b;
}

TransferReport carry_views(const QuadMesh& from, const FileOrder& from_order, MshDocument& doc,
                           const std::vector<ViewValues>* given) {
  TransferReport rep;
  if (doc.views.empty()) return rep;
  const FileOrder to_order = file_order(doc);
  doc.views = transfer_views(from, doc.views, doc.mesh, given, &rep, &from_order, &to_order);
  doc.view_basis.clear();
  for (const MshView& v : doc.views) doc.view_basis.push_back(view_basis_of(doc, v));
  return rep;
}

}  // namespace quadlasso
