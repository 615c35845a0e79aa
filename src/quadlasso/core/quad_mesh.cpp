#include "quadlasso/core/quad_mesh.h"

#include <algorithm>
#include <cassert>
#include <numeric>
#include <queue>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include <fmt/format.h>

namespace quadlasso {

namespace {

constexpr std::uint64_t edge_key(Node a, Node b) {
  return (static_cast<std::uint64_t>(a.idx()) << 32) | b.idx();
}

// Guards loops that walk around a node against corrupted connectivity (never hit on valid meshes).
constexpr int kMaxFan = 1 << 16;

}  // namespace

// ---------------------------------------------------------------------------------- building

Node QuadMesh::add_node(const Vec3& p, std::size_t tag, NodeClass c) { return raw_add_node(p, tag, c); }

Quad QuadMesh::add_quad(const std::array<Node, 4>& corners, int surface, std::size_t tag) {
  surfaces_.try_emplace(surface);
  return raw_add_quad(corners, surface, tag);
}

Line QuadMesh::add_line(Node a, Node b, int curve, std::size_t tag) { return raw_add_line(a, b, curve, tag); }

void QuadMesh::set_curve_points(int curve, std::vector<int> points) {
  std::sort(points.begin(), points.end());
  curve_points_[curve] = std::move(points);
}

void QuadMesh::set_fixed(Node v, bool fixed) {
  if (!fixed && v.idx() >= node_fixed_.size()) return;
  if (v.idx() >= node_fixed_.size()) node_fixed_.resize(node_capacity(), 0);
  node_fixed_[v.idx()] = fixed;
}

void QuadMesh::add_model_point(int point) {
  auto it = std::lower_bound(model_points_.begin(), model_points_.end(), point);
  if (it == model_points_.end() || *it != point) model_points_.insert(it, point);
}

bool QuadMesh::curve_has_point(int curve, int point) const {
  auto it = curve_points_.find(curve);
  if (it == curve_points_.end()) return false;
  return std::binary_search(it->second.begin(), it->second.end(), point);
}

bool QuadMesh::is_model_point(int point) const {
  return std::binary_search(model_points_.begin(), model_points_.end(), point);
}

const SurfaceInfo& QuadMesh::surface_info(int surface) const {
  static const SurfaceInfo fallback{};
  auto it = surfaces_.find(surface);
  return it == surfaces_.end() ? fallback : it->second;
}

std::vector<BuildProblem> QuadMesh::finalize() {
  std::vector<BuildProblem> problems;
  for (std::size_t q = 0; q < quad_capacity(); ++q) {
    if (quad_deleted_[q]) continue;
    const Node* c = &corner_[q * 4];
    bool repeated = false;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) repeated |= (c[i] == c[j]);
    if (repeated)
      problems.push_back({BuildProblem::Kind::degenerate_quad, {quad_tag_[q]},
                          fmt::format("quad {} repeats a node", quad_tag_[q])});
  }
  orient_surfaces(problems);
  link_all_twins(problems);
  update_surface_normals();
  // The shape of each curved surface, from the quads as they are now (once: copies and later
  // edits keep it, so it stays the surface the input mesh gave).
  for (auto& [s, info] : surfaces_)
    if (!info.planar && !info.shape) info.shape = SurfaceShape::of_mesh(*this, s);
  compute_all_canonical_out();
  finalized_ = true;
  return problems;
}

namespace {

// Outgoing half-edges grouped by their start node (compressed rows), for building connectivity.
struct OutTable {
  std::vector<std::uint32_t> start;  // size n_nodes + 1
  std::vector<std::uint32_t> he;     // half-edge indices
};

}  // namespace

void QuadMesh::orient_surfaces(std::vector<BuildProblem>& problems) {
  // Per edge, compare the directions in which neighbouring quads run along it. Within a surface
  // the two must be opposite; across surfaces, equal directions mean one surface must be flipped.
  const std::size_t nn = node_capacity();
  OutTable t;
  t.start.assign(nn + 1, 0);
  for (std::size_t h = 0; h < corner_.size(); ++h)
    if (!quad_deleted_[h / 4]) ++t.start[corner_[h].idx() + 1];
  std::partial_sum(t.start.begin(), t.start.end(), t.start.begin());
  t.he.resize(t.start.back());
  std::vector<std::uint32_t> fill(t.start.begin(), t.start.end() - 1);
  for (std::size_t h = 0; h < corner_.size(); ++h)
    if (!quad_deleted_[h / 4]) t.he[fill[corner_[h].idx()]++] = static_cast<std::uint32_t>(h);

  // surface adjacency constraints: (s1, s2, same_direction)
  std::map<int, int> sindex;
  std::vector<int> stags;
  for (auto& [s, info] : surfaces_) {
    sindex[s] = static_cast<int>(stags.size());
    stags.push_back(s);
  }
  const int ns = static_cast<int>(stags.size());
  std::vector<std::vector<std::pair<int, bool>>> adj(ns);
  std::set<std::pair<std::size_t, std::size_t>> reported;
  for (std::size_t h = 0; h < corner_.size(); ++h) {
    if (quad_deleted_[h / 4]) continue;
    const Node a = corner_[h];
    const Node b = corner_[next(HalfEdge(static_cast<std::uint32_t>(h))).idx()];
    if (a == b) continue;
    const int sa = sindex[quad_surface_[h / 4]];
    for (std::uint32_t k = t.start[a.idx()]; k < t.start[a.idx() + 1]; ++k) {
      const std::uint32_t g = t.he[k];
      if (g <= h) continue;  // each same-direction pair once
      if (corner_[next(HalfEdge(g)).idx()] != b) continue;
      const int sg = sindex[quad_surface_[g / 4]];
      if (sg == sa) {
        const std::pair<std::size_t, std::size_t> key = std::minmax(quad_tag_[h / 4], quad_tag_[g / 4]);
        if (reported.insert(key).second)
          problems.push_back({BuildProblem::Kind::orientation, {key.first, key.second},
                              fmt::format("quads {} and {} of surface {} run the same way along edge {}-{} "
                                          "(inconsistent orientation)",
                                          key.first, key.second, quad_surface_[h / 4], node_tag_[a.idx()],
                                          node_tag_[b.idx()])});
      } else {
        adj[sa].push_back({sg, true});
        adj[sg].push_back({sa, true});
      }
    }
    for (std::uint32_t k = t.start[b.idx()]; k < t.start[b.idx() + 1]; ++k) {
      const std::uint32_t g = t.he[k];
      if (corner_[next(HalfEdge(g)).idx()] != a) continue;
      const int sg = sindex[quad_surface_[g / 4]];
      if (sg != sa && h < g) {
        adj[sa].push_back({sg, false});
        adj[sg].push_back({sa, false});
      }
    }
  }
  // Breadth-first propagation of flips, the lowest surface tag of each component unflipped.
  std::vector<int> flip(ns, -1);
  for (int s0 = 0; s0 < ns; ++s0) {
    if (flip[s0] >= 0) continue;
    flip[s0] = 0;
    std::queue<int> todo;
    todo.push(s0);
    while (!todo.empty()) {
      int s = todo.front();
      todo.pop();
      for (auto [o, same] : adj[s]) {
        const int want = same ? 1 - flip[s] : flip[s];
        if (flip[o] < 0) {
          flip[o] = want;
          todo.push(o);
        } else if (flip[o] != want) {
          const std::pair<int, int> key = std::minmax(stags[s], stags[o]);
          if (reported.insert({static_cast<std::size_t>(-1) - key.first, static_cast<std::size_t>(key.second)})
                  .second)
            problems.push_back({BuildProblem::Kind::surface_orientation_conflict, {},
                                fmt::format("surfaces {} and {} cannot be oriented consistently", key.first,
                                            key.second)});
        }
      }
    }
  }
  for (int s = 0; s < ns; ++s) {
    SurfaceInfo& info = surfaces_[stags[s]];
    const bool want = flip[s] == 1;
    if (info.flipped == want) continue;
    info.flipped = want;
    for (std::size_t q = 0; q < quad_capacity(); ++q)
      if (quad_surface_[q] == stags[s]) std::swap(corner_[q * 4 + 1], corner_[q * 4 + 3]);
  }
}

void QuadMesh::link_all_twins(std::vector<BuildProblem>& problems) {
  const std::size_t nn = node_capacity();
  OutTable t;
  t.start.assign(nn + 1, 0);
  for (std::size_t h = 0; h < corner_.size(); ++h)
    if (!quad_deleted_[h / 4]) ++t.start[corner_[h].idx() + 1];
  std::partial_sum(t.start.begin(), t.start.end(), t.start.begin());
  t.he.resize(t.start.back());
  std::vector<std::uint32_t> fill(t.start.begin(), t.start.end() - 1);
  for (std::size_t h = 0; h < corner_.size(); ++h)
    if (!quad_deleted_[h / 4]) t.he[fill[corner_[h].idx()]++] = static_cast<std::uint32_t>(h);

  std::fill(twin_.begin(), twin_.end(), HalfEdge());
  std::unordered_set<std::uint64_t> reported;
  for (std::size_t h = 0; h < corner_.size(); ++h) {
    if (quad_deleted_[h / 4]) continue;
    const Node a = corner_[h];
    const Node b = corner_[next(HalfEdge(static_cast<std::uint32_t>(h))).idx()];
    if (a == b) continue;
    int n_same = 0, n_rev = 0;
    std::uint32_t rev = 0;
    for (std::uint32_t k = t.start[a.idx()]; k < t.start[a.idx() + 1]; ++k)
      n_same += corner_[next(HalfEdge(t.he[k])).idx()] == b;
    for (std::uint32_t k = t.start[b.idx()]; k < t.start[b.idx() + 1]; ++k)
      if (corner_[next(HalfEdge(t.he[k])).idx()] == a) {
        ++n_rev;
        rev = t.he[k];
      }
    if (n_same == 1 && n_rev == 1) {
      twin_[h] = HalfEdge(rev);
    } else if (n_same + n_rev > 2) {
      const std::uint64_t key = edge_key(std::min(a, b), std::max(a, b));
      if (reported.insert(key).second) {
        std::vector<std::size_t> tags;
        for (Node s : {a, b}) {
          Node e = s == a ? b : a;
          for (std::uint32_t k = t.start[s.idx()]; k < t.start[s.idx() + 1]; ++k)
            if (corner_[next(HalfEdge(t.he[k])).idx()] == e) tags.push_back(quad_tag_[t.he[k] / 4]);
        }
        std::sort(tags.begin(), tags.end());
        problems.push_back({BuildProblem::Kind::nonmanifold_edge, tags,
                            fmt::format("edge {}-{} is used by {} quads", node_tag_[a.idx()], node_tag_[b.idx()],
                                        n_same + n_rev)});
      }
    }
  }
}

void QuadMesh::update_surface_normals() {
  std::map<int, Vec3> sum;
  std::map<int, Vec3> centre;
  std::map<int, std::size_t> count;
  for (auto& [s, info] : surfaces_) {
    sum[s] = Vec3::Zero();
    centre[s] = Vec3::Zero();
    count[s] = 0;
  }
  for (std::size_t q = 0; q < quad_capacity(); ++q) {
    if (quad_deleted_[q]) continue;
    const int s = quad_surface_[q];
    const Vec3& p0 = pos_[corner_[q * 4].idx()];
    const Vec3& p1 = pos_[corner_[q * 4 + 1].idx()];
    const Vec3& p2 = pos_[corner_[q * 4 + 2].idx()];
    const Vec3& p3 = pos_[corner_[q * 4 + 3].idx()];
    sum[s] += 0.5 * (p2 - p0).cross(p3 - p1);
    centre[s] += 0.25 * (p0 + p1 + p2 + p3);
    ++count[s];
  }
  for (auto& [s, info] : surfaces_) {
    if (count[s] == 0) continue;
    const double len = sum[s].norm();
    if (len > 0) info.normal = sum[s] / len;
    centre[s] /= static_cast<double>(count[s]);
  }
  // Planarity: the largest distance of a corner from the plane through the centre.
  std::map<int, double> err;
  std::map<int, Eigen::AlignedBox3d> box;
  for (std::size_t q = 0; q < quad_capacity(); ++q) {
    if (quad_deleted_[q]) continue;
    const int s = quad_surface_[q];
    const SurfaceInfo& info = surfaces_[s];
    for (int i = 0; i < 4; ++i) {
      const Vec3& p = pos_[corner_[q * 4 + static_cast<unsigned>(i)].idx()];
      err[s] = std::max(err[s], std::abs((p - centre[s]).dot(info.normal)));
      box[s].extend(p);
    }
  }
  for (auto& [s, info] : surfaces_) {
    if (count[s] == 0) continue;
    info.planarity_error = err[s];
    const double diag = box[s].diagonal().norm();
    info.planar = err[s] <= 1e-7 * std::max(diag, 1e-300);
  }
}

void QuadMesh::compute_all_canonical_out() {
  std::fill(node_he_.begin(), node_he_.end(), HalfEdge());
  std::vector<std::uint8_t> has_boundary(node_capacity(), 0);
  for (std::size_t h = 0; h < corner_.size(); ++h) {
    if (quad_deleted_[h / 4]) continue;
    const std::uint32_t v = corner_[h].idx();
    const bool b = !twin_[h].is_valid();
    if (!node_he_[v].is_valid() || (b && !has_boundary[v])) {
      node_he_[v] = HalfEdge(static_cast<std::uint32_t>(h));
      has_boundary[v] = b;
    }
  }
}

void QuadMesh::compute_canonical_out(Node v, HalfEdge any_out) {
  if (!any_out.is_valid()) {
    node_he_[v.idx()] = HalfEdge();
    return;
  }
  HalfEdge h = any_out, best = any_out;
  for (int guard = 0; guard < kMaxFan; ++guard) {
    if (!twin(h).is_valid()) {  // the boundary outgoing half-edge of this fan
      node_he_[v.idx()] = h;
      return;
    }
    if (h < best) best = h;
    h = cw_rotated(h);
    if (h == any_out) break;
  }
  node_he_[v.idx()] = best;
}

// ---------------------------------------------------------------------------------- queries

bool QuadMesh::is_boundary(Node v) const {
  const HalfEdge h = node_he_[v.idx()];
  return h.is_valid() && !twin_[h.idx()].is_valid();
}

void QuadMesh::outgoing(Node v, std::vector<HalfEdge>& out) const {
  out.clear();
  const HalfEdge start = node_he_[v.idx()];
  if (!start.is_valid()) return;
  HalfEdge h = start;
  for (int guard = 0; guard < kMaxFan; ++guard) {
    out.push_back(h);
    h = ccw_rotated(h);
    if (!h.is_valid() || h == start) return;
  }
}

int QuadMesh::valence(Node v) const {
  const HalfEdge start = node_he_[v.idx()];
  if (!start.is_valid()) return 0;
  int n = 0;
  HalfEdge h = start;
  for (int guard = 0; guard < kMaxFan; ++guard) {
    ++n;
    h = ccw_rotated(h);
    if (!h.is_valid() || h == start) break;
  }
  return n;
}

void QuadMesh::quads_around(Node v, std::vector<Quad>& out) const {
  out.clear();
  const HalfEdge start = node_he_[v.idx()];
  if (!start.is_valid()) return;
  HalfEdge h = start;
  for (int guard = 0; guard < kMaxFan; ++guard) {
    out.push_back(quad_of(h));
    h = ccw_rotated(h);
    if (!h.is_valid() || h == start) return;
  }
}

void QuadMesh::neighbours(Node v, std::vector<Node>& out) const {
  out.clear();
  const HalfEdge start = node_he_[v.idx()];
  if (!start.is_valid()) return;
  HalfEdge h = start, last = start;
  for (int guard = 0; guard < kMaxFan; ++guard) {
    out.push_back(to(h));
    last = h;
    h = ccw_rotated(h);
    if (!h.is_valid()) {
      out.push_back(from(prev(last)));
      return;
    }
    if (h == start) return;
  }
}

std::array<Node, 4> QuadMesh::corners(Quad q) const {
  const Node* c = &corner_[q.idx() * 4];
  return {c[0], c[1], c[2], c[3]};
}

std::array<Node, 4> QuadMesh::file_corners(Quad q) const {
  const Node* c = &corner_[q.idx() * 4];
  if (surface_info(quad_surface_[q.idx()]).flipped) return {c[0], c[3], c[2], c[1]};
  return {c[0], c[1], c[2], c[3]};
}

std::array<Vec3, 4> QuadMesh::points(Quad q) const {
  const Node* c = &corner_[q.idx() * 4];
  return {pos_[c[0].idx()], pos_[c[1].idx()], pos_[c[2].idx()], pos_[c[3].idx()]};
}

Vec3 QuadMesh::normal(Quad q) const {
  const SurfaceInfo& info = surface_info(quad_surface_[q.idx()]);
  if (!info.shape) return info.normal;
  return info.shape->normal_at(centroid(q));
}

Vec3 QuadMesh::normal_at(int surface, const Vec3& p) const {
  const SurfaceInfo& info = surface_info(surface);
  if (!info.shape) return info.normal;
  return info.shape->normal_at(p);
}

void QuadMesh::set_surface_shape(int surface, std::shared_ptr<const SurfaceShape> shape) {
  auto it = surfaces_.find(surface);
  if (it != surfaces_.end() && !it->second.planar) it->second.shape = std::move(shape);
}

double QuadMesh::area(Quad q) const {
  const auto p = points(q);
  return 0.5 * (p[2] - p[0]).cross(p[3] - p[1]).dot(normal(q));
}

Vec3 QuadMesh::centroid(Quad q) const {
  const auto p = points(q);
  return 0.25 * (p[0] + p[1] + p[2] + p[3]);
}

HalfEdge QuadMesh::find_half_edge(Quad q, Node a, Node b) const {
  for (int i = 0; i < 4; ++i) {
    HalfEdge h = half_edge(q, i);
    if (from(h) == a && to(h) == b) return h;
  }
  return {};
}

HalfEdge QuadMesh::find_half_edge(Node a, Node b) const {
  const HalfEdge start = node_he_[a.idx()];
  if (!start.is_valid()) return {};
  HalfEdge h = start;
  for (int guard = 0; guard < kMaxFan; ++guard) {
    if (to(h) == b) return h;
    h = ccw_rotated(h);
    if (!h.is_valid() || h == start) return {};
  }
  return {};
}

// ---------------------------------------------------------------------------------- raw edits

Node QuadMesh::raw_add_node(const Vec3& p, std::size_t tag, NodeClass c) {
  pos_.push_back(p);
  node_tag_.push_back(tag);
  node_class_.push_back(c);
  node_he_.push_back(HalfEdge());
  node_deleted_.push_back(0);
  ++n_live_nodes_;
  max_node_tag_ = std::max(max_node_tag_, tag);
  return Node(static_cast<std::uint32_t>(pos_.size() - 1));
}

void QuadMesh::raw_pop_node() {
  assert(!pos_.empty());
  if (!node_deleted_.back()) --n_live_nodes_;
  pos_.pop_back();
  node_tag_.pop_back();
  node_class_.pop_back();
  node_he_.pop_back();
  node_deleted_.pop_back();
  if (node_fixed_.size() > pos_.size()) node_fixed_.pop_back();
}

void QuadMesh::raw_set_node_deleted(Node v, bool deleted) {
  std::uint8_t& f = node_deleted_[v.idx()];
  if (f == static_cast<std::uint8_t>(deleted)) return;
  f = deleted;
  if (deleted) {
    --n_live_nodes_;
    node_he_[v.idx()] = HalfEdge();
  } else {
    ++n_live_nodes_;
  }
}

Quad QuadMesh::raw_add_quad(const std::array<Node, 4>& corners, int surface, std::size_t tag) {
  for (Node c : corners) corner_.push_back(c);
  for (int i = 0; i < 4; ++i) twin_.push_back(HalfEdge());
  quad_tag_.push_back(tag);
  quad_surface_.push_back(surface);
  quad_deleted_.push_back(0);
  ++n_live_quads_;
  max_element_tag_ = std::max(max_element_tag_, tag);
  return Quad(static_cast<std::uint32_t>(quad_tag_.size() - 1));
}

void QuadMesh::raw_pop_quad() {
  assert(!quad_tag_.empty());
  if (!quad_deleted_.back()) --n_live_quads_;
  corner_.resize(corner_.size() - 4);
  twin_.resize(twin_.size() - 4);
  quad_tag_.pop_back();
  quad_surface_.pop_back();
  quad_deleted_.pop_back();
}

void QuadMesh::raw_set_quad_deleted(Quad q, bool deleted) {
  std::uint8_t& f = quad_deleted_[q.idx()];
  if (f == static_cast<std::uint8_t>(deleted)) return;
  f = deleted;
  if (deleted)
    --n_live_quads_;
  else
    ++n_live_quads_;
}

void QuadMesh::raw_set_corners(Quad q, const std::array<Node, 4>& corners) {
  for (int i = 0; i < 4; ++i) corner_[q.idx() * 4 + static_cast<unsigned>(i)] = corners[static_cast<unsigned>(i)];
}

Line QuadMesh::raw_add_line(Node a, Node b, int curve, std::size_t tag) {
  line_nodes_.push_back({a, b});
  line_tag_.push_back(tag);
  line_curve_.push_back(curve);
  line_deleted_.push_back(0);
  ++n_live_lines_;
  max_element_tag_ = std::max(max_element_tag_, tag);
  return Line(static_cast<std::uint32_t>(line_tag_.size() - 1));
}

void QuadMesh::raw_pop_line() {
  assert(!line_tag_.empty());
  if (!line_deleted_.back()) --n_live_lines_;
  line_nodes_.pop_back();
  line_tag_.pop_back();
  line_curve_.pop_back();
  line_deleted_.pop_back();
}

void QuadMesh::raw_set_line_deleted(Line l, bool deleted) {
  std::uint8_t& f = line_deleted_[l.idx()];
  if (f == static_cast<std::uint8_t>(deleted)) return;
  f = deleted;
  if (deleted)
    --n_live_lines_;
  else
    ++n_live_lines_;
}

void QuadMesh::raw_set_high_water(std::size_t node_tag, std::size_t element_tag) {
  max_node_tag_ = node_tag;
  max_element_tag_ = element_tag;
}

bool QuadMesh::relink(const std::vector<Quad>& quads, const std::vector<Node>& extra_nodes) {
  bool ok = true;
  RelinkScratch& sc = *relink_scratch_;
  // The quads of the set, without repeats; the live ones sorted.
  sc.in_set.clear();
  sc.members.clear();
  sc.live.clear();
  for (Quad q : quads)
    if (q.idx() < quad_capacity() && sc.in_set.insert(q.idx())) {
      sc.members.push_back(q);
      if (!is_deleted(q)) sc.live.push_back(q);
    }
  std::sort(sc.live.begin(), sc.live.end());
  auto in_set = [&](Quad q) { return sc.in_set.contains(q.idx()); };

  sc.local.reset(sc.live.size() * 4);
  for (Quad q : sc.live)
    for (int i = 0; i < 4; ++i) {
      const HalfEdge h = half_edge(q, i);
      if (from(h) == to(h)) continue;
      if (!sc.local.insert(edge_key(from(h), to(h)), h.idx())) ok = false;  // directed edge twice
    }

  // A twin pointing past the end belongs to a quad that was popped: it is gone.
  auto gone = [&](HalfEdge t) { return !t.is_valid() || t.idx() >= twin_.size() || is_deleted(quad_of(t)); };
  // Deleted quads of the set: detach them from neighbours outside the set.
  for (Quad q : sc.members) {
    if (!is_deleted(q)) continue;
    for (int i = 0; i < 4; ++i) {
      const HalfEdge h = half_edge(q, i);
      const HalfEdge t = twin_[h.idx()];
      if (!gone(t) && !in_set(quad_of(t)) && twin_[t.idx()] == h) twin_[t.idx()] = HalfEdge();
      twin_[h.idx()] = HalfEdge();
    }
  }
  for (Quad q : sc.live)
    for (int i = 0; i < 4; ++i) {
      const HalfEdge h = half_edge(q, i);
      const Node a = from(h), b = to(h);
      const HalfEdge old = twin_[h.idx()];
      HalfEdge now;
      if (a != b) {
        if (const std::uint32_t* t = sc.local.find(edge_key(b, a))) {
          now = HalfEdge(*t);
        } else if (!gone(old) && !in_set(quad_of(old)) && from(old) == b && to(old) == a) {
          now = old;
          twin_[old.idx()] = h;
        }
      }
      if (!gone(old) && old != now && !in_set(quad_of(old)) && twin_[old.idx()] == h) {
        // A neighbour outside the set lost its partner: it must now be a boundary edge, or the
        // edge is shared by three quads.
        twin_[old.idx()] = HalfEdge();
        if (now.is_valid()) ok = false;
      }
      twin_[h.idx()] = now;
    }

  // Outgoing half-edges of every node involved: any live outgoing half-edge of the set, else
  // the node's current one if it still starts there outside the set.
  sc.any_out.clear();
  sc.nodes.clear();
  auto involve = [&](Node v) {
    bool fresh = false;
    sc.any_out.get(v.idx(), HalfEdge(), &fresh);
    if (fresh) sc.nodes.push_back(v.idx());
  };
  for (Quad q : sc.members)
    for (int i = 0; i < 4; ++i) involve(corner(q, i));
  for (Node v : extra_nodes)
    if (v.idx() < node_capacity()) involve(v);
  for (Quad q : sc.live)
    for (int i = 0; i < 4; ++i) {
      HalfEdge& slot = sc.any_out.get(corner(q, i).idx(), HalfEdge());
      if (!slot.is_valid()) slot = half_edge(q, i);
    }
  std::sort(sc.nodes.begin(), sc.nodes.end());
  for (std::uint32_t vi : sc.nodes) {
    const Node v(vi);
    if (node_deleted_[vi]) {
      node_he_[vi] = HalfEdge();
      continue;
    }
    HalfEdge h = sc.any_out.get(vi, HalfEdge());
    if (!h.is_valid()) {
      const HalfEdge cur = node_he_[vi];
      if (!gone(cur) && !in_set(quad_of(cur)) && from(cur) == v) h = cur;
    }
    compute_canonical_out(v, h);
  }
  if (sc.members.capacity() > kKeepScratchUpTo) sc = RelinkScratch{};
  return ok;
}

void QuadMesh::extract(const std::vector<Quad>& quads, const std::vector<Line>& lines, SubMesh& out) const {
  thread_local StampMap<std::uint32_t> local_node;
  thread_local StampMap<std::uint32_t> local_quad;
  local_node.clear();
  local_quad.clear();
  out.node.clear();
  out.quad = quads;
  out.line.clear();
  for (std::uint32_t i = 0; i < quads.size(); ++i) {
    local_quad.set(quads[i].idx(), i);
    for (int k = 0; k < 4; ++k) out.node.push_back(corner(quads[i], k));
  }
  std::sort(out.node.begin(), out.node.end());
  out.node.erase(std::unique(out.node.begin(), out.node.end()), out.node.end());
  QuadMesh& c = out.mesh;
  c = QuadMesh();
  c.pos_.reserve(out.node.size());
  for (std::uint32_t i = 0; i < out.node.size(); ++i) {
    const Node v = out.node[i];
    local_node.set(v.idx(), i);
    c.pos_.push_back(pos_[v.idx()]);
    c.node_tag_.push_back(node_tag_[v.idx()]);
    c.node_class_.push_back(node_class_[v.idx()]);
  }
  if (has_fixed_nodes()) {  // periodic nodes stay fixed in the copy
    c.node_fixed_.assign(out.node.size(), 0);
    for (std::uint32_t i = 0; i < out.node.size(); ++i) c.node_fixed_[i] = is_fixed(out.node[i]) ? 1 : 0;
  }
  c.node_he_.assign(out.node.size(), HalfEdge());
  c.node_deleted_.assign(out.node.size(), 0);
  c.corner_.resize(quads.size() * 4);
  c.twin_.resize(quads.size() * 4);
  for (std::uint32_t i = 0; i < quads.size(); ++i) {
    const Quad q = quads[i];
    for (std::uint32_t k = 0; k < 4; ++k) {
      const std::uint32_t* lc = local_node.find(corner_[q.idx() * 4 + k].idx());  // every corner is in out.node
      assert(lc != nullptr);
      c.corner_[i * 4 + k] = Node(lc != nullptr ? *lc : 0);
      const HalfEdge t = twin_[q.idx() * 4 + k];
      const std::uint32_t* tq = t.is_valid() ? local_quad.find(quad_of(t).idx()) : nullptr;
      c.twin_[i * 4 + k] = tq != nullptr ? HalfEdge(*tq * 4 + static_cast<std::uint32_t>(corner_of(t))) : HalfEdge();
    }
    c.quad_tag_.push_back(quad_tag_[q.idx()]);
    c.quad_surface_.push_back(quad_surface_[q.idx()]);
  }
  c.quad_deleted_.assign(quads.size(), 0);
  for (Line l : lines) {
    const auto [a, b] = line_nodes_[l.idx()];
    const std::uint32_t* la = local_node.find(a.idx());
    const std::uint32_t* lb = local_node.find(b.idx());
    if (la == nullptr || lb == nullptr) continue;
    out.line.push_back(l);
    c.line_nodes_.push_back({Node(*la), Node(*lb)});
    c.line_tag_.push_back(line_tag_[l.idx()]);
    c.line_curve_.push_back(line_curve_[l.idx()]);
  }
  c.line_deleted_.assign(out.line.size(), 0);
  c.surfaces_ = surfaces_;
  c.curve_points_ = curve_points_;
  c.model_points_ = model_points_;
  c.n_live_nodes_ = out.node.size();
  c.n_live_quads_ = quads.size();
  c.n_live_lines_ = out.line.size();
  c.max_node_tag_ = max_node_tag_;
  c.max_element_tag_ = max_element_tag_;
  c.finalized_ = true;
  // Outgoing half-edges, and which nodes have quads outside the copy.
  out.frozen.assign(out.node.size(), 0);
  for (std::uint32_t i = 0; i < quads.size() * 4; ++i) {
    const std::uint32_t v = c.corner_[i].idx();
    if (!c.node_he_[v].is_valid()) c.node_he_[v] = HalfEdge(i);
  }
  for (std::uint32_t v = 0; v < out.node.size(); ++v) {
    c.compute_canonical_out(Node(v), c.node_he_[v]);
    // Every quad around the source node must be in the copy (the fan is walked counter-clockwise
    // from the canonical half-edge: all the way round, or to the boundary).
    const HalfEdge start = node_he_[out.node[v].idx()];
    HalfEdge h = start;
    for (int guard = 0; guard < kMaxFan && h.is_valid(); ++guard) {
      if (!local_quad.contains(quad_of(h).idx())) {
        out.frozen[v] = 1;
        break;
      }
      h = ccw_rotated(h);
      if (h == start) break;
    }
  }
}

void QuadMesh::compact() {
  std::vector<std::uint32_t> node_map(node_capacity(), Node::invalid_index);
  std::uint32_t n = 0;
  for (std::size_t v = 0; v < node_capacity(); ++v)
    if (!node_deleted_[v]) node_map[v] = n++;
  std::vector<std::uint32_t> quad_map(quad_capacity(), Quad::invalid_index);
  std::uint32_t nq = 0;
  for (std::size_t q = 0; q < quad_capacity(); ++q)
    if (!quad_deleted_[q]) quad_map[q] = nq++;

  auto map_he = [&](HalfEdge h) {
    if (!h.is_valid()) return HalfEdge();
    const std::uint32_t q = quad_map[h.idx() / 4];
    return q == Quad::invalid_index ? HalfEdge() : HalfEdge(q * 4 + h.idx() % 4);
  };

  std::size_t w = 0;
  for (std::size_t v = 0; v < node_capacity(); ++v) {
    if (node_deleted_[v]) continue;
    pos_[w] = pos_[v];
    node_tag_[w] = node_tag_[v];
    node_class_[w] = node_class_[v];
    node_he_[w] = map_he(node_he_[v]);
    node_deleted_[w] = 0;
    if (w < node_fixed_.size()) node_fixed_[w] = v < node_fixed_.size() ? node_fixed_[v] : 0;
    ++w;
  }
  if (node_fixed_.size() > w) node_fixed_.resize(w);
  pos_.resize(w);
  node_tag_.resize(w);
  node_class_.resize(w);
  node_he_.resize(w);
  node_deleted_.resize(w);

  w = 0;
  for (std::size_t q = 0; q < quad_capacity(); ++q) {
    if (quad_deleted_[q]) continue;
    for (int i = 0; i < 4; ++i) {
      corner_[w * 4 + static_cast<unsigned>(i)] = Node(node_map[corner_[q * 4 + static_cast<unsigned>(i)].idx()]);
      twin_[w * 4 + static_cast<unsigned>(i)] = map_he(twin_[q * 4 + static_cast<unsigned>(i)]);
    }
    quad_tag_[w] = quad_tag_[q];
    quad_surface_[w] = quad_surface_[q];
    quad_deleted_[w] = 0;
    ++w;
  }
  corner_.resize(w * 4);
  twin_.resize(w * 4);
  quad_tag_.resize(w);
  quad_surface_.resize(w);
  quad_deleted_.resize(w);

  w = 0;
  for (std::size_t l = 0; l < line_capacity(); ++l) {
    if (line_deleted_[l]) continue;
    line_nodes_[w] = {Node(node_map[line_nodes_[l][0].idx()]), Node(node_map[line_nodes_[l][1].idx()])};
    line_tag_[w] = line_tag_[l];
    line_curve_[w] = line_curve_[l];
    line_deleted_[w] = 0;
    ++w;
  }
  line_nodes_.resize(w);
  line_tag_.resize(w);
  line_curve_.resize(w);
  line_deleted_.resize(w);
}

}  // namespace quadlasso
