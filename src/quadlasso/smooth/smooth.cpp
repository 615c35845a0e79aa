#include "quadlasso/smooth/smooth.h"

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include <Eigen/LU>

#include "quadlasso/core/quality.h"
#include "quadlasso/core/scratch.h"

namespace quadlasso {

namespace {

constexpr double kTwoPi = 6.28318530717958647692;
// The largest fan whose Chebyshev centre is computed when untangling (see visit()).
constexpr std::size_t kChebyshevFan = 8;

// The quality of the quads around one node. `better` is the acceptance rule: a move may never
// lower the worst scaled Jacobian nor add to the number of inverted quads (so a fan without one
// never gets one); among moves that do neither, a higher worst value wins, then fewer inverted
// quads, then a higher mean. In a tangled fan it may trade one inverted quad for another as long
// as the worst value does not drop: untangling a block of folded nodes needs such steps. The rule
// is transitive, so a chain of improvements is an improvement.
struct FanQuality {
  double min = DBL_MAX;
  std::size_t inverted = 0;
  double mean = 0;
};

bool better(const FanQuality& a, const FanQuality& b) {
  if (a.min < b.min || a.inverted > b.inverted) return false;
  if (a.min > b.min || a.inverted < b.inverted) return true;
  return a.mean > b.mean;
}

// A corner of a quad: a free node (its slot in the working arrays) or a node that stays put.
struct Ref {
  int slot = -1;
  Node node;
};

struct LocalQuad {
  std::array<Ref, 4> corner;
  Vec3 normal = Vec3::UnitZ();
};

// A run of entries [b, e) of one of the smoother's arrays, and a view of it.
struct Range {
  std::uint32_t b = 0, e = 0;
};
template <class T>
struct Slice {
  const T* first = nullptr;
  const T* last = nullptr;
  const T* begin() const { return first; }
  const T* end() const { return last; }
  std::size_t size() const { return static_cast<std::size_t>(last - first); }
  bool empty() const { return first == last; }
  const T& operator[](std::size_t i) const { return first[i]; }
  const T& back() const { return last[-1]; }
};
template <class T>
Slice<T> slice(const std::vector<T>& v, Range r) {
  return {v.data() + r.b, v.data() + r.e};
}

// Quad `quad` (local index) has the node at corner `k`.
struct FanEntry {
  int quad = 0;
  int k = 0;
};

struct FreeNode {
  Node v;
  NodeClass cls;
  bool on_curve = false;
  bool closed = false;              // interior node: its quads go all the way round
  // Its lists, as ranges of the smoother's shared arrays (see Smoother::fan() and the others):
  Range fan;               // counter-clockwise, as QuadMesh::quads_around gives them
  Range edge_neighbours;
  Range curve_neighbours;  // neighbours on the same curve or on one of its end points
  Range ring;              // closed fans only: a0, c0, a1, c1, ... (counter-clockwise)
  Range wake;              // other free nodes sharing a quad with this one
  Vec3 origin = Vec3::Zero();       // surface nodes: the plane the node moves in
  int surface = 0;                  // surface nodes: the surface they lie on
  bool curved = false;              // ... and it is curved: the node moves on its shape
  Vec3 n = Vec3::UnitZ(), t1 = Vec3::UnitX(), t2 = Vec3::UnitY();
};

// An orthonormal basis (t1, t2) of the plane with unit normal n, chosen deterministically.
void plane_basis(const Vec3& n, Vec3& t1, Vec3& t2) {
  const Vec3 a = std::abs(n.x()) <= std::abs(n.y()) && std::abs(n.x()) <= std::abs(n.z()) ? Vec3::UnitX()
                 : std::abs(n.y()) <= std::abs(n.z())                                     ? Vec3::UnitY()
                                                                                          : Vec3::UnitZ();
  t1 = n.cross(a).normalized();
  t2 = n.cross(t1);
}

// Whether the geometry knows `curve`: it returns the query point itself for an unknown curve, and
// a probe off in an arbitrary direction is almost surely not on a known one.
bool knows_curve(const Geometry& g, int curve, const Vec3& p, double h) {
  const Vec3 probe = p + h * Vec3(0.5377, 0.8123, 0.2263);
  const CurvePoint cp = g.project_to_curve(curve, probe);
  return cp.p.allFinite() && cp.p != probe;
}

class Smoother {
 public:
  std::size_t capacity() const { return nodes_.capacity(); }  // free nodes it has room for
  // One per thread, reused from call to call so that its arrays keep their memory.
  void reset(const QuadMesh& m, const Geometry* g, const SmoothOptions& o) {
    m_ = &m;
    geo_ = g;
    opt_ = &o;
    nodes_.clear();
    quads_.clear();
    work_.clear();
    u_.clear();
    fan_all_.clear();
    nb_all_.clear();
    cnb_all_.clear();
    ring_all_.clear();
    wake_all_.clear();
    known_curves_.clear();
  }

  void setup(const std::vector<Node>& listed, SmoothReport& report);
  void run(SmoothReport& report);
  void stats(bool after, double& min, std::size_t& inverted) const;
  void write(Journal& j, SmoothReport& report) const;

 private:
  const Vec3& pos(const Ref& r) const { return r.slot >= 0 ? work_[static_cast<std::size_t>(r.slot)] : m_->position(r.node); }
  Slice<FanEntry> fan(const FreeNode& f) const { return slice(fan_all_, f.fan); }
  Slice<Ref> edge_neighbours(const FreeNode& f) const { return slice(nb_all_, f.edge_neighbours); }
  Slice<Ref> curve_neighbours(const FreeNode& f) const { return slice(cnb_all_, f.curve_neighbours); }
  Slice<Ref> ring(const FreeNode& f) const { return slice(ring_all_, f.ring); }
  Slice<int> wake(const FreeNode& f) const { return slice(wake_all_, f.wake); }
  bool knows(int curve, const Vec3& p, double h);
  // What a visit of one node needs about each quad of its fan: the other three corners (fixed
  // while the node is visited) and what does not depend on the node.
  struct FanTerm {
    Vec3 a, b, c, n;       // corners after, opposite and before the node's; the quad's normal
    double ca = 0, cb = 0;  // |c - a|, |c - b|
    double at_c = 0;        // scaled Jacobian of the corner at c
    bool short_edge = false;  // an edge not at the node has no length: the quad scores 0
  };
  void prepare(const FreeNode& f);
  FanQuality evaluate(const FreeNode& f, const Vec3& x, const FanQuality* rival = nullptr) const;
  bool constrain(const FreeNode& f, const Vec3& c, Vec3& x, double& u) const;
  void raw_candidates(const FreeNode& f, const Vec3& p, std::vector<Vec3>& out) const;
  double local_size(const FreeNode& f, const Vec3& p) const;
  bool chebyshev_centre(const FreeNode& f, const Vec3& p, double h, Vec3& out) const;
  bool visit(std::size_t i);

  const QuadMesh* m_ = nullptr;
  const Geometry* geo_ = nullptr;
  const SmoothOptions* opt_ = nullptr;
  std::vector<FreeNode> nodes_;
  std::vector<FanEntry> fan_all_;
  std::vector<Ref> nb_all_, cnb_all_, ring_all_;
  std::vector<int> wake_all_;
  std::vector<std::pair<int, bool>> known_curves_;  // curves asked about: does the geometry know them
  StampMap<int> slot_of_, quad_of_;
  std::vector<LocalQuad> quads_;
  std::vector<Vec3> work_;   // current positions of the free nodes
  std::vector<double> u_;    // current curve parameters of the free nodes
  std::vector<Vec3> targets_;  // scratch for visit(), kept to avoid an allocation per node
  std::vector<FanTerm> terms_;  // the fan of the node being visited (prepare())
  std::vector<std::uint8_t> untangled_;  // per node: Chebyshev targets tried this call (bounded)
};

bool Smoother::knows(int curve, const Vec3& p, double h) {
  for (const auto& [c, k] : known_curves_)
    if (c == curve) return k;
  const bool k = knows_curve(*geo_, curve, p, h);
  known_curves_.emplace_back(curve, k);
  return k;
}

void Smoother::setup(const std::vector<Node>& listed, SmoothReport& report) {
  const QuadMesh& m = *m_;
  thread_local std::vector<Quad> fan_quads;
  std::vector<Quad>& fan = fan_quads;
  slot_of_.clear();
  quad_of_.clear();
  // Which listed nodes may move.
  for (Node v : listed) {
    if (!v.is_valid() || v.idx() >= m.node_capacity()) {
      ++report.skipped;
      continue;
    }
    bool fresh = false;
    int& slot = slot_of_.get(v.idx(), -1, &fresh);  // seen; -1 until it gets a slot
    if (!fresh) continue;
    if (m.is_deleted(v) || m.is_isolated(v)) {
      ++report.skipped;
      continue;
    }
    if (m.is_fixed(v)) {  // periodic nodes never move
      ++report.skipped;
      continue;
    }
    const NodeClass& c = m.classification(v);
    m.quads_around(v, fan);
    bool movable = false;
    FreeNode f;
    f.v = v;
    f.cls = c;
    f.closed = !m.is_boundary(v);
    if (c.dim == GeomDim::curve) {
      f.on_curve = true;
      if (geo_ != nullptr) {
        double h = 0;
        for (Quad q : fan) h = std::max(h, std::sqrt(std::abs(m.area(q))));
        // Only along straight curves: a node sliding along a curved one would cut a corner off
        // the boundary, and the mesh would lose area; along an embedded (interior) curve it loses
        // none, and slides on it when the geometry is exact.
        movable = h > 0 && (geo_->straight(c.entity) || (f.closed && geo_->exact())) &&
                  knows(c.entity, m.position(v), h);
      }
    } else if (c.dim == GeomDim::surface && f.closed && !fan.empty()) {
      // One surface around the node: it moves in that plane, or on a curved surface on the
      // surface's shape (and onto the exact surface when the geometry knows it: write()).
      const int sf = m.surface(fan.front());
      const SurfaceInfo& info = m.surface_info(sf);
      movable = info.planar || info.shape != nullptr;
      f.surface = sf;
      f.curved = info.shape != nullptr;
      for (Quad q : fan) movable = movable && m.surface(q) == sf;
      f.origin = m.position(v);
      f.n = f.curved ? m.normal_at(sf, m.position(v)) : m.normal(fan.front());
      plane_basis(f.n, f.t1, f.t2);
    }
    if (!movable) {
      ++report.skipped;
      continue;
    }
    slot = static_cast<int>(nodes_.size());
    nodes_.push_back(f);
    work_.push_back(m.position(v));
    u_.push_back(c.u);
  }
  report.nodes = nodes_.size();

  auto ref = [&](Node n) {
    const int* sl = slot_of_.find(n.idx());
    return Ref{sl == nullptr ? -1 : *sl, n};
  };
  auto here = [](const auto& v) { return static_cast<std::uint32_t>(v.size()); };
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    FreeNode& f = nodes_[i];
    m.quads_around(f.v, fan);
    f.fan.b = here(fan_all_);
    f.edge_neighbours.b = here(nb_all_);
    f.ring.b = here(ring_all_);
    f.wake.b = here(wake_all_);
    for (Quad q : fan) {
      bool fresh = false;
      int& li = quad_of_.get(q.idx(), 0, &fresh);
      if (fresh) {
        li = static_cast<int>(quads_.size());
        LocalQuad lq;
        for (int k = 0; k < 4; ++k) lq.corner[static_cast<std::size_t>(k)] = ref(m.corner(q, k));
        lq.normal = m.normal(q);
        quads_.push_back(lq);
      }
      const int qi = li;
      const LocalQuad& lq = quads_[static_cast<std::size_t>(qi)];
      int k = 0;
      while (lq.corner[static_cast<std::size_t>(k)].node != f.v) ++k;
      fan_all_.push_back({qi, k});
      const Ref a = lq.corner[static_cast<std::size_t>((k + 1) % 4)];
      const Ref c = lq.corner[static_cast<std::size_t>((k + 2) % 4)];
      nb_all_.push_back(a);
      if (f.closed) {
        ring_all_.push_back(a);
        ring_all_.push_back(c);
      }
      for (const Ref& r : lq.corner)
        if (r.slot >= 0 && r.slot != static_cast<int>(i)) wake_all_.push_back(r.slot);
    }
    f.fan.e = here(fan_all_);
    if (!f.closed && f.fan.e > f.fan.b) {
      const FanEntry& last = fan_all_.back();
      nb_all_.push_back(quads_[static_cast<std::size_t>(last.quad)].corner[static_cast<std::size_t>((last.k + 3) % 4)]);
    }
    f.edge_neighbours.e = here(nb_all_);
    f.ring.e = here(ring_all_);
    std::sort(wake_all_.begin() + f.wake.b, wake_all_.end());
    wake_all_.erase(std::unique(wake_all_.begin() + f.wake.b, wake_all_.end()), wake_all_.end());
    f.wake.e = here(wake_all_);
    f.curve_neighbours.b = here(cnb_all_);
    if (f.on_curve) {
      for (const Ref& r : edge_neighbours(f)) {
        const NodeClass& c = m.classification(r.node);
        const bool same_curve = c.dim == GeomDim::curve && c.entity == f.cls.entity;
        const bool end_point = c.dim == GeomDim::point && m.curve_has_point(f.cls.entity, c.entity);
        if (same_curve || end_point) cnb_all_.push_back(r);
      }
    }
    f.curve_neighbours.e = here(cnb_all_);
  }
}

// The quality of the fan with the node at x. With a rival, it stops as soon as the position
// cannot be better() than the rival (a quad below the rival's worst, or more inverted quads) and
// returns a quality that is not better() than it: the search gets the same answer with fewer quads
// measured.
void Smoother::prepare(const FreeNode& f) {
  terms_.resize(fan(f).size());
  for (std::size_t i = 0; i < fan(f).size(); ++i) {
    const FanEntry& e = fan(f)[i];
    const LocalQuad& lq = quads_[static_cast<std::size_t>(e.quad)];
    FanTerm& t = terms_[i];
    t.a = pos(lq.corner[static_cast<std::size_t>((e.k + 1) % 4)]);
    t.c = pos(lq.corner[static_cast<std::size_t>((e.k + 2) % 4)]);
    t.b = pos(lq.corner[static_cast<std::size_t>((e.k + 3) % 4)]);
    t.n = lq.normal;
    t.ca = (t.c - t.a).norm();
    t.cb = (t.c - t.b).norm();
    t.short_edge = t.ca < DBL_MIN || t.cb < DBL_MIN;
    t.at_c = t.short_edge ? 0.0 : t.n.dot((t.b - t.c).cross(t.a - t.c)) / (t.ca * t.cb);
  }
}

// The quality of the fan with the node at x, from the terms prepare() made: per quad only the
// three corners that depend on the node are measured (the scaled Jacobian of corner_scaled_jacobian
// at each). With a rival, it stops as soon as the position cannot be better() than the rival (a
// quad below the rival's worst, or more inverted quads) and returns a quality that is not better()
// than it: the search gets the same answer with fewer quads measured.
FanQuality Smoother::evaluate(const FreeNode& f, const Vec3& x, const FanQuality* rival) const {
  FanQuality fq;
  double sum = 0;
  for (const FanTerm& t : terms_) {
    const Vec3 xa = t.a - x, xb = t.b - x;
    const double la = xa.norm(), lb = xb.norm();
    double sj;
    if (t.short_edge || la < DBL_MIN || lb < DBL_MIN) {
      sj = 0.0;
    } else {
      const double at_x = t.n.dot(xa.cross(xb)) / (la * lb);                 // corner at the node
      const double at_a = t.n.dot((t.c - t.a).cross(x - t.a)) / (t.ca * la);  // corner after it
      const double at_b = t.n.dot((x - t.b).cross(t.c - t.b)) / (lb * t.cb);  // corner before it
      sj = std::min(std::min(at_x, at_a), std::min(at_b, t.at_c));
    }
    fq.min = std::min(fq.min, sj);
    fq.inverted += sj <= 0.0;
    sum += sj;
    if (rival != nullptr && (fq.min < rival->min || fq.inverted > rival->inverted)) return fq;
  }
  fq.mean = fan(f).empty() ? 0.0 : sum / static_cast<double>(fan(f).size());
  return fq;
}

// Puts a target position where the node may be: on its curve, or in its plane. The plane
// projection is taken from the node's original position, so that rounding does not accumulate
// over sweeps and the node never leaves the plane, however tilted.
bool Smoother::constrain(const FreeNode& f, const Vec3& c, Vec3& x, double& u) const {
  if (!c.allFinite()) return false;
  if (f.on_curve) {
    const CurvePoint cp = geo_->project_to_curve(f.cls.entity, c);
    if (!cp.p.allFinite()) return false;
    x = cp.p;
    u = cp.u;
    return true;
  }
  if (f.curved) {
    const SurfacePoint sp = m_->surface_info(f.surface).shape->closest(c);
    if (!sp.ok) return false;
    x = sp.p;
    u = f.cls.u;
    return true;
  }
  const Vec3 d = c - f.origin;
  x = f.origin + (d - f.n * f.n.dot(d));
  u = f.cls.u;
  return true;
}

// Target positions before the constraint: the Laplacian, the area-weighted centroid mean, the
// isoparametric mean, the angle-based target (interior nodes) and the curve midpoint (curve nodes).
void Smoother::raw_candidates(const FreeNode& f, const Vec3& p, std::vector<Vec3>& out) const {
  out.clear();
  if (!edge_neighbours(f).empty()) {
    Vec3 s = Vec3::Zero();
    for (const Ref& r : edge_neighbours(f)) s += pos(r);
    out.push_back(s / static_cast<double>(edge_neighbours(f).size()));
  }
  Vec3 cw = Vec3::Zero(), iso = Vec3::Zero();
  double wsum = 0;
  for (const FanEntry& e : fan(f)) {
    const LocalQuad& lq = quads_[static_cast<std::size_t>(e.quad)];
    std::array<Vec3, 4> q;
    for (int c = 0; c < 4; ++c) q[static_cast<std::size_t>(c)] = c == e.k ? p : pos(lq.corner[static_cast<std::size_t>(c)]);
    const double w = std::abs(0.5 * (q[2] - q[0]).cross(q[3] - q[1]).dot(lq.normal));
    cw += w * 0.25 * (q[0] + q[1] + q[2] + q[3]);
    wsum += w;
    // The node that makes this quad a parallelogram with its three other corners.
    const std::size_t k = static_cast<std::size_t>(e.k);
    iso += q[(k + 1) % 4] + q[(k + 3) % 4] - q[(k + 2) % 4];
  }
  if (wsum > 0) out.push_back(cw / wsum);
  if (!fan(f).empty()) out.push_back(iso / static_cast<double>(fan(f).size()));
  if (f.closed && !f.on_curve && ring(f).size() >= 4) {
    // Zhou and Shimada: rotate the node about each ring node onto the bisector of the ring's
    // angle there, keeping its distance; average the rotated positions. The bisector of the
    // angle counter-clockwise from `next` to `prev` (in the node's plane): the sum of the two
    // unit directions when that angle is below a half turn, its opposite above, `next` itself
    // when they point the same way, and `next` turned by a quarter at exactly a half turn.
    const Slice<Ref> rg = ring(f);
    const std::size_t nr = rg.size();
    Vec3 s = Vec3::Zero();
    for (std::size_t jr = 0; jr < nr; ++jr) {
      const Vec3& nj = pos(rg[jr]);
      const Vec3 prev = pos(rg[(jr + nr - 1) % nr]) - nj, next = pos(rg[(jr + 1) % nr]) - nj;
      const double px = prev.dot(f.t1), py = prev.dot(f.t2), nx = next.dot(f.t1), ny = next.dot(f.t2);
      const double lp = std::sqrt(px * px + py * py), ln = std::sqrt(nx * nx + ny * ny);
      double bx, by;
      if (!(lp > 0) || !(ln > 0)) {
        bx = 0;
        by = 0;
      } else {
        const double ux = px / lp, uy = py / lp, vx = nx / ln, vy = ny / ln;
        const double cross = vx * uy - vy * ux;  // > 0: prev lies within a half turn of next
        double sx = ux + vx, sy = uy + vy;
        const double ls = std::sqrt(sx * sx + sy * sy);
        if (ls > 1e-12 && cross != 0) {
          const double sign = cross > 0 ? 1.0 : -1.0;
          bx = sign * sx / ls;
          by = sign * sy / ls;
        } else if (ls > 1e-12) {
          bx = vx;  // the same direction (no angle): next itself
          by = vy;
        } else {
          bx = -vy;  // a half turn: next turned by a quarter, counter-clockwise
          by = vx;
        }
      }
      const double r = (p - nj).norm();
      s += nj + r * (bx * f.t1 + by * f.t2);
    }
    out.push_back(s / static_cast<double>(nr));
  }
  if (f.on_curve && curve_neighbours(f).size() == 2) out.push_back(0.5 * (pos(curve_neighbours(f)[0]) + pos(curve_neighbours(f)[1])));
  // Half steps: where the full step would overshoot into a worse fan.
  const std::size_t full = out.size();
  for (std::size_t c = 0; c < full; ++c) out.push_back(p + 0.5 * (out[c] - p));
}

double Smoother::local_size(const FreeNode& f, const Vec3& p) const {
  double s = 0;
  for (const Ref& r : edge_neighbours(f)) s += (pos(r) - p).norm();
  return edge_neighbours(f).empty() ? 0.0 : s / static_cast<double>(edge_neighbours(f).size());
}

// For a node inside a surface, every corner of its fan that depends on it has a signed area that
// is affine in the node's position (the corner at the node, and the corners at its two edge
// neighbours in each quad; the opposite corner does not depend on it). The quads around the node
// are all valid exactly where every such area is positive: an intersection of half-planes, convex.
// Its Chebyshev centre (the point deepest inside, by distance to the half-planes' lines) is found
// by a three-variable linear program, solved by enumerating vertices (at most a few thousand tiny
// 3x3 systems, and only for tangled nodes). If the region is empty, the point that violates the
// constraints least comes out instead (negative depth), which is still a useful start.
bool Smoother::chebyshev_centre(const FreeNode& f, const Vec3& p, double h, Vec3& out) const {
  struct HalfPlane {
    double gx, gy, c;  // gx*x + gy*y + c >= depth, (gx, gy) unit, in plane coordinates about p
  };
  std::vector<HalfPlane> hp;
  hp.reserve(3 * fan(f).size() + 4);
  const Vec3& n = f.n;
  auto add = [&](const Vec3& g, double c) {
    const double gx = g.dot(f.t1), gy = g.dot(f.t2), len = std::hypot(gx, gy);
    if (!(len > 1e-300)) return;  // an area that does not depend on the node
    hp.push_back({gx / len, gy / len, c / len});
  };
  double reach = h;
  for (const FanEntry& e : fan(f)) {
    const LocalQuad& lq = quads_[static_cast<std::size_t>(e.quad)];
    const std::size_t k = static_cast<std::size_t>(e.k);
    const Vec3 a = pos(lq.corner[(k + 1) % 4]) - p, c = pos(lq.corner[(k + 2) % 4]) - p,
               b = pos(lq.corner[(k + 3) % 4]) - p;
    // With the node at p + d: corner at the node n.((a-d) x (b-d)), at a n.((c-a) x (d-a)),
    // at b n.((d-b) x (c-b)); by n.(u x d) = d.(n x u) each is g.d + constant.
    add(n.cross(b - a), n.dot(a.cross(b)));
    add(n.cross(c - a), n.dot(a.cross(c)));
    add(n.cross(b - c), -n.dot(b.cross(c)));
    reach = std::max({reach, a.norm(), b.norm(), c.norm()});
  }
  // A box far outside the fan keeps the program bounded when the region is not.
  const double box = 4 * reach;
  hp.push_back({1, 0, box});
  hp.push_back({-1, 0, box});
  hp.push_back({0, 1, box});
  hp.push_back({0, -1, box});
  const std::size_t m = hp.size();
  const double slack = 1e-12 * reach;
  double best = -DBL_MAX, bx = 0, by = 0;
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = i + 1; j < m; ++j)
      for (std::size_t k = j + 1; k < m; ++k) {
        // The vertex where three constraints hold with equality: (gx, gy, -1) . (x, y, depth) = -c.
        const HalfPlane &p1 = hp[i], &p2 = hp[j], &p3 = hp[k];
        Eigen::Matrix3d a;
        a << p1.gx, p1.gy, -1, p2.gx, p2.gy, -1, p3.gx, p3.gy, -1;
        if (std::abs(a.determinant()) < 1e-12) continue;  // parallel lines: no single vertex
        const Eigen::Vector3d v = a.inverse() * Eigen::Vector3d(-p1.c, -p2.c, -p3.c);
        const double x = v.x(), y = v.y(), depth = v.z();
        if (!(depth > best)) continue;
        bool feasible = true;
        for (const HalfPlane& q : hp)
          if (q.gx * x + q.gy * y + q.c - depth < -slack) {
            feasible = false;
            break;
          }
        if (!feasible) continue;
        best = depth;
        bx = x;
        by = y;
      }
  if (best == -DBL_MAX) return false;
  out = p + bx * f.t1 + by * f.t2;
  return true;
}

bool Smoother::visit(std::size_t i) {
  const FreeNode& f = nodes_[i];
  const Vec3 p = work_[i];
  const double h = local_size(f, p);
  if (!(h > 0) || !std::isfinite(h)) return false;
  prepare(f);
  const FanQuality q0 = evaluate(f, p);
  Vec3 bx = p;
  double bu = u_[i];
  FanQuality bq = q0;
  std::vector<Vec3>& raw = targets_;
  raw_candidates(f, p, raw);
  for (const Vec3& c : raw) {
    Vec3 x;
    double u;
    if (!constrain(f, c, x, u)) continue;
    const FanQuality q = evaluate(f, x, &bq);
    if (better(q, bq)) {
      bx = x;
      bu = u;
      bq = q;
    }
  }
  if (opt_->untangle && bq.inverted > 0) {
    // Still tangled: targets made for untangling. Inside a surface, the Chebyshev centre of the
    // valid region, and part way to it (when the region is empty, or neighbours are tangled too,
    // the full step can be refused where a shorter one is not). On a curve, positions spread
    // between the two curve neighbours.
    raw.clear();
    Vec3 c;
    // The Chebyshev centre costs O(valence^4): tried at most twice a call for each node, and only
    // where the fan is not larger than kChebyshevFan quads, so a node's cost stays bounded.
    if (!f.on_curve && fan(f).size() <= kChebyshevFan && untangled_[i] < 2 && chebyshev_centre(f, p, h, c)) {
      ++untangled_[i];
      raw.push_back(c);
      raw.push_back(p + 0.5 * (c - p));
      raw.push_back(p + 0.25 * (c - p));
    } else if (f.on_curve && curve_neighbours(f).size() == 2) {
      const Vec3 a = pos(curve_neighbours(f)[0]), b = pos(curve_neighbours(f)[1]);
      for (int t = 1; t < 8; ++t) raw.push_back(a + (t / 8.0) * (b - a));
    }
    for (const Vec3& t : raw) {
      Vec3 x;
      double u;
      if (!constrain(f, t, x, u)) continue;
      const FanQuality q = evaluate(f, x, &bq);
      if (better(q, bq)) {
        bx = x;
        bu = u;
        bq = q;
      }
    }
  }
  if (!better(bq, q0) || !((bx - p).norm() > opt_->tolerance * h)) return false;
  work_[i] = bx;
  u_[i] = bu;
  return true;
}

void Smoother::run(SmoothReport& report) {
  std::vector<std::uint8_t> active(nodes_.size(), 1);
  untangled_.assign(nodes_.size(), 0);
  for (int sweep = 0; sweep < opt_->iterations; ++sweep) {
    ++report.sweeps;
    bool moved = false;
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      if (!active[i]) continue;
      active[i] = 0;  // rests until it or a free node sharing one of its quads moves
      if (!visit(i)) continue;
      moved = true;
      ++report.moves;
      active[i] = 1;
      for (int w : wake(nodes_[i])) active[static_cast<std::size_t>(w)] = 1;
    }
    if (!moved) break;
  }
}

void Smoother::stats(bool after, double& min, std::size_t& inverted) const {
  min = quads_.empty() ? 0.0 : DBL_MAX;
  inverted = 0;
  for (const LocalQuad& lq : quads_) {
    std::array<Vec3, 4> p;
    for (std::size_t c = 0; c < 4; ++c) p[c] = after ? pos(lq.corner[c]) : m_->position(lq.corner[c].node);
    const double sj = scaled_jacobian(p, lq.normal);
    min = std::min(min, sj);
    inverted += sj <= 0.0;
  }
}

void Smoother::write(Journal& j, SmoothReport& report) const {
  bool any = false;
  for (std::size_t i = 0; i < nodes_.size(); ++i) any = any || work_[i] != m_->position(nodes_[i].v);
  if (!any) return;
  Transaction tx(j);
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const FreeNode& f = nodes_[i];
    if (work_[i] == m_->position(f.v)) continue;
    // On a curved surface the node was moved on the input's shape: onto the exact surface now,
    // when the geometry knows it (once per moved node: Gmsh's projection is slow).
    j.move_node(f.v, f.curved ? place_on_surface(*m_, geo_, f.surface, work_[i]).p : work_[i]);
    if (f.on_curve) {
      // The parameter follows the node: the model's own one, or none (NaN) along a polyline.
      NodeClass c = f.cls;
      c.u = u_[i];
      if (c != m_->classification(f.v)) j.set_class(f.v, c);
    }
  }
  // Moves change no connectivity; positivity is the caller's decision (see the header), and
  // doublets that were there before are not this edit's business.
  CommitCheck check;
  check.require_positive = false;
  check.allow_doublets = true;
  if (!tx.commit(check)) {
    report.committed = false;
    report.moves = 0;
    report.min_after = report.min_before;
    report.inverted_after = report.inverted_before;
  }
}

}  // namespace

SmoothReport smooth_nodes(Journal& j, const std::vector<Node>& free_nodes, const Geometry* geometry,
                          const SmoothOptions& options) {
  SmoothReport report;
  thread_local Smoother s;
  s.reset(j.mesh(), geometry, options);
  s.setup(free_nodes, report);
  s.stats(false, report.min_before, report.inverted_before);
  s.run(report);
  s.stats(true, report.min_after, report.inverted_after);
  s.write(j, report);
  if (s.capacity() > kKeepScratchUpTo) s = Smoother{};
  return report;
}

}  // namespace quadlasso
