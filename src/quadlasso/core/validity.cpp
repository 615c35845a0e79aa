#include "quadlasso/core/validity.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cmath>
#include <map>
#include <unordered_map>

#include <fmt/format.h>

#include "quadlasso/core/quality.h"

namespace quadlasso {

const char* to_string(Problem::Kind k) {
  switch (k) {
    case Problem::Kind::degenerate_quad: return "degenerate quad";
    case Problem::Kind::duplicate_quad: return "duplicated quad";
    case Problem::Kind::nonmanifold_edge: return "edge with more than two quads";
    case Problem::Kind::nonmanifold_node: return "non-manifold node";
    case Problem::Kind::orientation: return "inconsistent orientation";
    case Problem::Kind::inverted_quad: return "inverted quad";
    case Problem::Kind::interior_valence_2: return "interior node of valence 2";
    case Problem::Kind::line_not_edge: return "line element off the quad mesh";
    case Problem::Kind::duplicate_line: return "duplicated line element";
    case Problem::Kind::line_gap: return "boundary edge without its line element";
    case Problem::Kind::no_quads: return "no quads";
  }
  return "problem";
}

std::string ValidityReport::to_text() const {
  std::string s;
  for (const Problem& p : problems) s += fmt::format("{}: {}\n", to_string(p.kind), p.message);
  if (total > problems.size()) s += fmt::format("... and {} more problems\n", total - problems.size());
  return s;
}

std::string ValidityReport::first_line() const {
  if (problems.empty()) return "valid";
  const Problem& p = problems.front();
  std::string s = fmt::format("{}: {}", to_string(p.kind), p.message);
  if (total > 1) s += fmt::format(" (and {} more problems)", total - 1);
  return s;
}

namespace {

class Collector {
 public:
  Collector(ValidityReport& r, std::size_t max_listed) : r_(r), max_(max_listed) {}
  void add(Problem p) {
    ++r_.total;
    if (count_[p.kind]++ < max_) r_.problems.push_back(std::move(p));
  }

 private:
  ValidityReport& r_;
  std::size_t max_;
  std::map<Problem::Kind, std::size_t> count_;
};

std::string tag_list(const std::vector<std::size_t>& tags) {
  std::string s;
  for (std::size_t i = 0; i < tags.size(); ++i) s += (i ? ", " : "") + std::to_string(tags[i]);
  return s;
}

}  // namespace

ValidityReport check_validity(const QuadMesh& m, const std::vector<BuildProblem>& build, const ValidityOptions& opt) {
  ValidityReport report;
  Collector out(report, opt.max_listed);

  for (const BuildProblem& b : build) {
    Problem::Kind k = Problem::Kind::orientation;
    switch (b.kind) {
      case BuildProblem::Kind::degenerate_quad: k = Problem::Kind::degenerate_quad; break;
      case BuildProblem::Kind::nonmanifold_edge: k = Problem::Kind::nonmanifold_edge; break;
      case BuildProblem::Kind::orientation:
      case BuildProblem::Kind::surface_orientation_conflict: k = Problem::Kind::orientation; break;
    }
    out.add({k, b.quad_tags, {}, b.message});
  }
  if (m.n_quads() == 0) out.add({Problem::Kind::no_quads, {}, {}, "the mesh has no quadrilaterals"});

  // Duplicates: the quads' sorted corner lists, sorted; a quad whose list an earlier quad has too
  // is that quad's duplicate (reported below, in quad order). Quads repeating a node are left out.
  std::vector<std::pair<std::array<std::uint32_t, 4>, std::uint32_t>> keys;
  keys.reserve(m.n_quads());
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (m.is_deleted(q)) continue;
    const auto c = m.corners(q);
    std::array<std::uint32_t, 4> key{c[0].idx(), c[1].idx(), c[2].idx(), c[3].idx()};
    std::sort(key.begin(), key.end());
    if (key[0] == key[1] || key[1] == key[2] || key[2] == key[3]) continue;
    keys.emplace_back(key, static_cast<std::uint32_t>(i));
  }
  std::sort(keys.begin(), keys.end());
  std::vector<std::uint32_t> duplicate_of(m.quad_capacity(), UINT32_MAX);
  for (std::size_t g = 0; g < keys.size();) {
    std::size_t e = g + 1;
    while (e < keys.size() && keys[e].first == keys[g].first) {
      duplicate_of[keys[e].second] = keys[g].second;
      ++e;
    }
    g = e;
  }
  std::vector<std::pair<std::array<std::uint32_t, 4>, std::uint32_t>>().swap(keys);

  // Per quad: geometry against the surface normal, and duplicates.
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (m.is_deleted(q)) continue;
    auto c = m.corners(q);
    bool repeated = false;
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) repeated |= c[a] == c[b];
    if (repeated) {
      bool reported = false;
      for (const BuildProblem& b : build)
        reported |= b.kind == BuildProblem::Kind::degenerate_quad && !b.quad_tags.empty() && b.quad_tags[0] == m.tag(q);
      if (!reported) out.add({Problem::Kind::degenerate_quad, {m.tag(q)}, {}, fmt::format("quad {} repeats a node", m.tag(q))});
      continue;
    }
    const auto p = m.points(q);
    const std::array<Vec3, 4> n = corner_normals(m, m.surface(q), p);
    double worst = 2.0;
    int worst_corner = 0;
    for (int k = 0; k < 4; ++k) {
      const double sj = corner_scaled_jacobian(p, n[static_cast<std::size_t>(k)], k);
      if (sj < worst || std::isnan(sj)) {  // NaN: geometry beyond the range of doubles
        worst = sj;
        worst_corner = k;
      }
    }
    if (!(worst > 0.0)) {
      if (std::isnan(m.area(q)) || std::isnan(worst))
        out.add({Problem::Kind::degenerate_quad, {m.tag(q)}, {},
                 fmt::format("quad {} has no finite area (coordinates beyond the range of doubles)", m.tag(q))});
      else if (std::abs(m.area(q)) <= 0.0)
        out.add({Problem::Kind::degenerate_quad, {m.tag(q)}, {}, fmt::format("quad {} has no area", m.tag(q))});
      else
        out.add({Problem::Kind::inverted_quad, {m.tag(q)}, {m.tag(c[worst_corner])},
                 fmt::format("quad {} has signed Jacobian {:.3g} at node {}", m.tag(q), worst, m.tag(c[worst_corner]))});
    }
    if (duplicate_of[i] != UINT32_MAX) {
      const std::size_t first = m.tag(Quad(duplicate_of[i]));
      out.add({Problem::Kind::duplicate_quad, {first, m.tag(q)}, {},
               fmt::format("quads {} and {} have the same nodes", first, m.tag(q))});
    }
  }

  // Per node: one fan, and no interior doublets.
  std::vector<int> incident(m.node_capacity(), 0);
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (m.is_deleted(q)) continue;
    for (int k = 0; k < 4; ++k) ++incident[m.corner(q, k).idx()];
  }
  std::vector<Quad> fan;
  for (std::size_t i = 0; i < m.node_capacity(); ++i) {
    const Node v(static_cast<std::uint32_t>(i));
    if (m.is_deleted(v) || incident[i] == 0) continue;
    m.quads_around(v, fan);
    if (static_cast<int>(fan.size()) != incident[i]) {
      out.add({Problem::Kind::nonmanifold_node, {}, {m.tag(v)},
               fmt::format("the {} quads at node {} do not form one fan", incident[i], m.tag(v))});
      continue;
    }
    if (!opt.allow_doublets && !m.is_boundary(v) && incident[i] <= 2) {
      std::vector<std::size_t> tags;
      for (Quad q : fan) tags.push_back(m.tag(q));
      out.add({Problem::Kind::interior_valence_2, tags, {m.tag(v)},
               fmt::format("interior node {} is shared by only {} quads ({})", m.tag(v), incident[i], tag_list(tags))});
    }
  }

  // Line elements: on mesh edges, not repeated, and covering the boundary of their curves.
  std::unordered_map<std::uint64_t, std::size_t> line_at;
  std::map<int, bool> curve_has_lines;
  for (std::size_t i = 0; i < m.line_capacity(); ++i) {
    const Line l(static_cast<std::uint32_t>(i));
    if (m.is_deleted(l)) continue;
    auto [a, b] = m.line_nodes(l);
    curve_has_lines[m.curve(l)] = true;
    if (m.find_half_edge(a, b).is_valid() == false && m.find_half_edge(b, a).is_valid() == false) {
      out.add({Problem::Kind::line_not_edge, {m.tag(l)}, {m.tag(a), m.tag(b)},
               fmt::format("line {} ({}-{}) is not an edge of any quad", m.tag(l), m.tag(a), m.tag(b))});
      continue;
    }
    const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b).idx()) << 32) | std::max(a, b).idx();
    auto [it, fresh] = line_at.emplace(key, m.tag(l));
    if (!fresh)
      out.add({Problem::Kind::duplicate_line, {it->second, m.tag(l)}, {},
               fmt::format("lines {} and {} lie on the same edge", it->second, m.tag(l))});
  }
  for (std::size_t i = 0; i < m.quad_capacity(); ++i) {
    const Quad q(static_cast<std::uint32_t>(i));
    if (m.is_deleted(q)) continue;
    for (int k = 0; k < 4; ++k) {
      const HalfEdge h = half_edge(q, k);
      if (!m.is_boundary(h)) continue;
      const Node a = m.from(h), b = m.to(h);
      if (a == b) continue;
      const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b).idx()) << 32) | std::max(a, b).idx();
      if (line_at.count(key)) continue;
      for (Node v : {a, b}) {
        const NodeClass& c = m.classification(v);
        if (c.dim == GeomDim::curve && curve_has_lines.count(c.entity)) {
          out.add({Problem::Kind::line_gap, {m.tag(q)}, {m.tag(a), m.tag(b)},
                   fmt::format("boundary edge {}-{} of quad {} lies on curve {} but has no line element", m.tag(a),
                               m.tag(b), m.tag(q), c.entity)});
          break;
        }
      }
    }
  }
  return report;
}

}  // namespace quadlasso
