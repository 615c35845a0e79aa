#include "quadlasso/coarsen/lasso.h"

#include <algorithm>
#include <deque>
#include <unordered_map>
#include <unordered_set>

#include <fmt/format.h>

namespace quadlasso {

std::vector<std::pair<Node, Node>> Lasso::joins(const QuadMesh& m) const {
  std::vector<std::pair<Node, Node>> j;
  j.reserve(exits.size() + 2);
  for (HalfEdge h : exits) j.emplace_back(m.from(h), m.to(h));
  if (!closed) {
    if (first_end.is_valid()) j.emplace_back(m.from(first_end), m.to(first_end));
    if (last_end.is_valid()) j.emplace_back(m.from(last_end), m.to(last_end));
  }
  return j;
}

HalfEdge Lasso::entry(const QuadMesh& m, std::size_t k) const {
  if (k == 0) return closed ? m.twin(exits.back()) : first_end;
  return m.twin(exits[k - 1]);
}

bool Lasso::is_corner(const QuadMesh& m, std::size_t k) const {
  const HalfEdge in = entry(m, k);
  const HalfEdge out = (!closed && k + 1 == quads.size()) ? last_end : exits[k];
  if (!in.is_valid() || !out.is_valid()) return false;
  return opposite_in_quad(in) != out;
}

std::string LassoOrigin::text() const {
  switch (kind) {
    case Kind::concentric: return fmt::format("concentric {}", at);
    case Kind::ring_at_quad: return fmt::format("ring at quad {}", at);
    case Kind::ring_at_node: return fmt::format("ring at node {}", at);
    case Kind::chord_at_quad: return fmt::format("chord at quad {}", at);
    case Kind::unknown: break;
  }
  return {};
}

std::string lasso_defect(const QuadMesh& m, const Lasso& l, std::vector<Quad>* culprits) {
  if (l.quads.size() < (l.closed ? 3u : 1u)) return "too short";
  for (Quad q : l.quads)
    if (q.idx() >= m.quad_capacity() || m.is_deleted(q)) return "one of its quads is gone";
  std::unordered_map<std::uint32_t, std::size_t> at;
  for (std::size_t k = 0; k < l.quads.size(); ++k)
    if (!at.emplace(l.quads[k].idx(), k).second) {
      if (culprits) culprits->insert(culprits->end(), {l.quads[k], l.quads[k]});
      return fmt::format("quad {} is met twice", m.tag(l.quads[k]));
    }
  const std::size_t n = l.quads.size();
  for (std::size_t k = 0; k < l.exits.size(); ++k) {
    const HalfEdge h = l.exits[k];
    const HalfEdge t = m.twin(h);
    const std::size_t next_k = (k + 1) % n;
    if (quad_of(h) != l.quads[k] || !t.is_valid() || quad_of(t) != l.quads[next_k]) return "consecutive quads do not share the rung";
    if (l.entry(m, k) == h) return "the loop turns back on itself";
  }
  // Running alongside itself: two quads that are not neighbours in the loop share an edge.
  for (std::size_t k = 0; k < n; ++k)
    for (int e = 0; e < 4; ++e) {
      const HalfEdge t = m.twin(half_edge(l.quads[k], e));
      if (!t.is_valid()) continue;
      auto it = at.find(quad_of(t).idx());
      if (it == at.end()) continue;
      const std::size_t j = it->second;
      const bool neighbours = (j + 1) % n == k || (k + 1) % n == j;
      if (!neighbours || (!l.closed && ((j == 0 && k == n - 1) || (k == 0 && j == n - 1)) && n > 2)) {
        if (culprits) {
          culprits->push_back(l.quads[k]);
          culprits->push_back(l.quads[j]);
        }
        return fmt::format("it runs alongside itself at quads {} and {}", m.tag(l.quads[k]), m.tag(l.quads[j]));
      }
    }
  return {};
}

namespace {

bool in_flags(const std::vector<std::uint8_t>& s, Quad q) { return q.idx() < s.size() && s[q.idx()] != 0; }

Lasso make_from_crossings(const std::vector<HalfEdge>& crossings, bool closed) {
  Lasso l;
  l.closed = closed;
  for (HalfEdge c : crossings) {
    l.quads.push_back(quad_of(c));
    l.exits.push_back(c);
  }
  return l;
}

// The border polygons of a set of quads, given by a membership test and the quads that may lie on
// its border (every member touching a non-member must be listed; others may be). Walking a
// polygon with the set on its left, the quads of the set around each polygon node, from one border
// edge to the next, follow each other across the edges at that node: those edges are the rungs.
template <class Contains>
std::vector<Lasso> border_lassos(const QuadMesh& m, const Contains& contains, const std::vector<Quad>& candidates,
                                 std::vector<Quad>* culprits = nullptr) {
  auto on_border = [&](HalfEdge h) {
    const HalfEdge t = m.twin(h);
    return !t.is_valid() || !contains(quad_of(t));
  };
  auto next_border = [&](HalfEdge h, std::vector<HalfEdge>& crossed) {
    HalfEdge cur = next(h);
    for (int guard = 0; guard < 1 << 16; ++guard) {
      if (on_border(cur)) return cur;
      crossed.push_back(cur);
      cur = next(m.twin(cur));
    }
    return HalfEdge();
  };
  std::vector<Lasso> out;
  std::unordered_set<std::uint32_t> done;
  for (Quad q : candidates) {
    if (m.is_deleted(q) || !contains(q)) continue;
    for (int e = 0; e < 4; ++e) {
      const HalfEdge start = half_edge(q, e);
      if (!on_border(start) || done.count(start.idx())) continue;
      std::vector<HalfEdge> border;
      std::vector<std::vector<HalfEdge>> crossed;
      HalfEdge h = start;
      bool ok = false;
      for (std::size_t guard = 0; guard <= 4 * m.quad_capacity(); ++guard) {
        done.insert(h.idx());
        border.push_back(h);
        crossed.emplace_back();
        const HalfEdge n = next_border(h, crossed.back());
        if (!n.is_valid()) break;
        if (n == start) {
          ok = true;
          break;
        }
        h = n;
      }
      if (!ok) continue;
      const std::size_t nb = border.size();
      std::vector<bool> domain(nb);
      bool any_domain = false, any_inner = false;
      for (std::size_t k = 0; k < nb; ++k) {
        domain[k] = !m.twin(border[k]).is_valid();
        any_domain |= domain[k];
        any_inner |= !domain[k];
      }
      if (!any_domain || !any_inner) {
        std::vector<HalfEdge> all;
        for (auto& c : crossed) all.insert(all.end(), c.begin(), c.end());
        if (all.size() >= 3) out.push_back(make_from_crossings(all, true));
        continue;
      }
      // Each run of inner border edges between two domain edges is an open lasso.
      for (std::size_t d = 0; d < nb; ++d) {
        if (!domain[d] || domain[(d + 1) % nb]) continue;
        std::vector<HalfEdge> cs = crossed[d];
        std::size_t k = (d + 1) % nb;
        while (!domain[k]) {
          cs.insert(cs.end(), crossed[k].begin(), crossed[k].end());
          k = (k + 1) % nb;
        }
        Lasso l = make_from_crossings(cs, false);
        l.quads.push_back(quad_of(border[k]));
        l.first_end = border[d];
        l.last_end = border[k];
        out.push_back(std::move(l));
      }
    }
  }
  std::vector<Lasso> good;
  for (Lasso& l : out)
    if (lasso_defect(m, l, culprits).empty()) good.push_back(std::move(l));
  return good;
}

// Smooths the border of a set before its lasso is taken: quads that stick out (three border
// edges), one-quad-wide necks (two opposite border edges) and quads at pinch nodes (where the set
// touches itself at a node) leave the set, repeatedly, so the border polygon is simple and its
// lasso has fewer corners. The paper leaves out such quads too ("border quads that run two wide
// would be excluded"). `members` (the border quads) gains the quads that become border quads.
template <class Contains>
void regularize(const QuadMesh& m, const Contains& contains, std::vector<Quad>& members, StampSet& excluded,
                std::vector<Quad>& excluded_list) {
  // `contains` already leaves out what `excluded` holds.
  std::deque<Quad> todo(members.begin(), members.end());
  std::vector<Quad> fan;
  std::vector<HalfEdge> out;
  std::size_t guard = 0;
  while (!todo.empty() && guard++ < 64 * (members.size() + 16)) {
    const Quad q = todo.front();
    todo.pop_front();
    if (m.is_deleted(q) || !contains(q)) continue;
    bool border[4];
    int n = 0;
    for (int e = 0; e < 4; ++e) {
      const HalfEdge t = m.twin(half_edge(q, e));
      border[e] = !t.is_valid() || !contains(quad_of(t));
      n += border[e];
    }
    bool drop = n >= 3 || (border[0] && border[2]) || (border[1] && border[3]);
    for (int k = 0; k < 4 && !drop; ++k) {
      // Around the node, the quads of the set must form one run (a pinch has two or more).
      const Node v = m.corner(q, k);
      m.outgoing(v, out);
      int runs = 0;
      const std::size_t deg = out.size();
      for (std::size_t i = 0; i < deg; ++i) {
        const bool here = contains(quad_of(out[i]));
        const bool before = i > 0 ? contains(quad_of(out[i - 1])) : (m.is_boundary(v) ? false : contains(quad_of(out[deg - 1])));
        runs += here && !before;
      }
      if (!m.is_boundary(v) && runs == 0 && deg > 0 && contains(quad_of(out[0]))) runs = 1;  // all around
      drop = runs > 1;
    }
    if (!drop) continue;
    if (excluded.insert(q.idx())) excluded_list.push_back(q);
    for (int k = 0; k < 4; ++k) {
      m.quads_around(m.corner(q, k), fan);
      for (Quad f : fan)
        if (contains(f)) {
          todo.push_back(f);
          members.push_back(f);
        }
    }
  }
  std::sort(members.begin(), members.end());
  members.erase(std::unique(members.begin(), members.end()), members.end());
}

}  // namespace

std::vector<Lasso> bounding_lassos(const QuadMesh& m, const std::vector<std::uint8_t>& s) {
  std::vector<Quad> members;
  for (std::size_t qi = 0; qi < m.quad_capacity(); ++qi)
    if (in_flags(s, Quad(static_cast<std::uint32_t>(qi)))) members.push_back(Quad(static_cast<std::uint32_t>(qi)));
  return border_lassos(m, [&](Quad q) { return in_flags(s, q); }, members);
}

std::vector<Lasso> candidate_lassos(const QuadMesh& m, const std::vector<std::uint8_t>& region,
                                    const CandidateOptions& opt) {
  std::vector<Quad> members;
  std::vector<std::int32_t> label(m.quad_capacity(), 0);
  for (std::size_t qi = 0; qi < m.quad_capacity(); ++qi) {
    const Quad q(static_cast<std::uint32_t>(qi));
    if (m.is_deleted(q) || !in_flags(region, q)) continue;
    members.push_back(q);
    label[qi] = 1;
  }
  return candidate_lassos(m, QuadSet{&members, &label, 1}, opt);
}

std::vector<Lasso> region_chords(const QuadMesh& m, const QuadSet& region) {
  std::vector<Lasso> out;
  thread_local StampSet seen;  // 2 * quad + edge pair: the chords already walked through it
  seen.clear();
  const std::vector<Quad>& quads = *region.members;
  std::vector<HalfEdge> crossings;
  for (Quad q : quads) {
    if (m.is_deleted(q)) continue;
    for (int d = 0; d < 2; ++d) {
      if (seen.contains(2 * q.idx() + static_cast<std::uint32_t>(d))) continue;
      // Back to where the chord enters the set: the boundary, or all the way round.
      const HalfEdge start = half_edge(q, d);
      HalfEdge entry = start;
      bool inside = true, closed = false;
      for (;;) {
        const HalfEdge t = m.twin(entry);
        if (!t.is_valid()) break;
        if (!region.contains(quad_of(t))) {
          inside = false;
          break;
        }
        const HalfEdge back = opposite_in_quad(t);
        if (back == start) {
          closed = true;
          break;
        }
        entry = back;
        if (seen.contains(2 * quad_of(entry).idx() + static_cast<std::uint32_t>(corner_of(entry) % 2))) {
          inside = false;  // met again: it crosses itself (and was walked from there)
          break;
        }
      }
      // Forwards from there, marking every quad crossed.
      crossings.clear();
      const HalfEdge first = entry;
      for (;;) {
        crossings.push_back(entry);
        seen.insert(2 * quad_of(entry).idx() + static_cast<std::uint32_t>(corner_of(entry) % 2));
        const HalfEdge t = m.twin(opposite_in_quad(entry));
        if (!t.is_valid()) break;
        if (t == first) break;
        if (!region.contains(quad_of(t))) {
          inside = false;
          break;
        }
        if (seen.contains(2 * quad_of(t).idx() + static_cast<std::uint32_t>(corner_of(t) % 2))) {
          inside = false;  // a quad crossed twice the same way: the walk would not end
          break;
        }
        entry = t;
      }
      if (!inside) continue;
      Lasso l;
      l.closed = closed;
      l.quads.reserve(crossings.size());
      for (HalfEdge h : crossings) l.quads.push_back(quad_of(h));
      const std::size_t n = crossings.size();
      for (std::size_t k = 0; k + 1 < n; ++k) l.exits.push_back(opposite_in_quad(crossings[k]));
      if (closed) {
        l.exits.push_back(opposite_in_quad(crossings.back()));
      } else {
        l.first_end = crossings.front();
        l.last_end = opposite_in_quad(crossings.back());
      }
      if (!lasso_defect(m, l).empty()) continue;
      l.origin = {LassoOrigin::Kind::chord_at_quad, m.tag(q)};
      out.push_back(std::move(l));
    }
  }
  return out;
}

std::vector<Lasso> candidate_lassos(const QuadMesh& m, const QuadSet& region, const CandidateOptions& opt) {
  std::vector<Lasso> out;
  const std::vector<Quad>& region_quads = *region.members;
  if (opt.concentric) {
    // Peel layer by layer. Each layer's lasso hugs the previous one: after a layer's loop and the
    // quads left out of it leave the set, the next border is made of the quads that touched them.
    thread_local StampSet alive;
    alive.clear();
    std::vector<Quad> members;
    std::vector<Quad> fan;
    for (Quad q : region_quads)
      if (!m.is_deleted(q)) alive.insert(q.idx());
    auto base = [&](Quad q) { return alive.contains(q.idx()); };
    for (Quad q : region_quads) {
      if (!alive.contains(q.idx())) continue;
      bool border = false;
      for (int k = 0; k < 4 && !border; ++k) {
        m.quads_around(m.corner(q, k), fan);
        for (Quad f : fan) border |= !base(f);
      }
      if (!border)  // a region covering whole surfaces starts at the domain boundary
        for (int k = 0; k < 4 && !border; ++k) border = m.is_boundary(m.corner(q, k));
      if (border) members.push_back(q);
    }
    for (int depth = 0; !members.empty(); ++depth) {
      thread_local StampSet excluded;
      excluded.clear();
      std::vector<Quad> excluded_list;
      auto contains = [&](Quad q) { return base(q) && !excluded.contains(q.idx()); };
      std::vector<Lasso> found;
      // Where the loop meets itself or runs alongside itself (the set is two quads wide there),
      // one quad at fault leaves the set and the loop is traced again.
      for (int attempt = 0; attempt < 16; ++attempt) {
        regularize(m, contains, members, excluded, excluded_list);
        std::vector<Quad> culprits;
        found = border_lassos(m, contains, members, &culprits);
        if (culprits.empty()) break;
        // Of each pair at fault, the quad more exposed to the border goes (fewer quads lost).
        std::vector<Quad> drop;
        auto exposure = [&](Quad c) {
          int n = 0;
          for (int e = 0; e < 4; ++e) {
            const HalfEdge t = m.twin(half_edge(c, e));
            n += !t.is_valid() || !contains(quad_of(t));
          }
          return n;
        };
        for (std::size_t i = 0; i + 1 < culprits.size(); i += 2)
          drop.push_back(exposure(culprits[i + 1]) > exposure(culprits[i]) ? culprits[i + 1] : culprits[i]);
        for (Quad c : drop) {
          if (excluded.insert(c.idx())) excluded_list.push_back(c);
          for (int i = 0; i < 4; ++i) {
            m.quads_around(m.corner(c, i), fan);
            members.insert(members.end(), fan.begin(), fan.end());
          }
        }
        std::sort(members.begin(), members.end());
        members.erase(std::unique(members.begin(), members.end()), members.end());
      }
      // What leaves the set: the loops' quads and the quads left out; with no usable loop, the
      // whole border band, so that peeling goes on.
      std::vector<Quad> leaving;
      leaving = excluded_list;
      if (found.empty()) {
        for (Quad q : members)
          if (contains(q)) leaving.push_back(q);
      }
      for (Lasso& l : found) {
        leaving.insert(leaving.end(), l.quads.begin(), l.quads.end());
        l.origin = {LassoOrigin::Kind::concentric, static_cast<std::size_t>(depth)};
        out.push_back(std::move(l));
      }
      for (Quad q : leaving) alive.erase(q.idx());
      std::vector<Quad> next;
      for (Quad q : leaving)
        for (int k = 0; k < 4; ++k) {
          m.quads_around(m.corner(q, k), fan);
          for (Quad f : fan)
            if (base(f)) next.push_back(f);
        }
      std::sort(next.begin(), next.end());
      next.erase(std::unique(next.begin(), next.end()), next.end());
      members.swap(next);
    }
  }
  if (opt.small_rings) {
    // Rings of quads one layer around a quad, seeded on a lattice: from a seed, the next seeds are
    // the quads diagonally beyond the ring's corner quads, so neighbouring rings share exactly one
    // corner quad. The paper allows lassos that share a corner quad to be pulled together, and
    // such a lattice coarsens both ways at once, like pulling every other chord of a grid in both
    // directions (section 4.3). Irregular nodes end a lattice; the next one starts from the first
    // region quad no ring covers yet.
    thread_local StampSet covered, seeded;
    covered.clear();
    seeded.clear();
    std::size_t seeds = 0;
    std::vector<Quad> fan;
    auto ring_of = [&](Quad q, std::vector<Quad>& ring) {
      ring.clear();
      for (int k = 0; k < 4; ++k) {
        m.quads_around(m.corner(q, k), fan);
        ring.insert(ring.end(), fan.begin(), fan.end());
      }
      std::sort(ring.begin(), ring.end());
      ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
      return std::all_of(ring.begin(), ring.end(), [&](Quad f) { return region.contains(f); });
    };
    // The quad across node v from quad q, when v is interior with four quads.
    auto across = [&](Quad q, Node v) -> Quad {
      if (m.is_boundary(v)) return {};
      m.quads_around(v, fan);
      if (fan.size() != 4) return {};
      for (std::size_t k = 0; k < 4; ++k)
        if (fan[k] == q) return fan[(k + 2) % 4];
      return {};
    };
    auto opposite_corner = [&](Quad q, Node v) -> Node {
      for (int k = 0; k < 4; ++k)
        if (m.corner(q, k) == v) return m.corner(q, (k + 2) % 4);
      return {};
    };
    std::vector<Quad> ring;
    // A small region gets a ring around every quad that has one (every lattice offset, so the
    // selection can choose the best); a large one gets lattices started only where none is yet.
    const bool all_rings = region_quads.size() <= opt.all_rings_up_to;
    int families = 0;
    for (std::size_t ri = 0; ri < region_quads.size() && seeds < opt.max_small_rings; ++ri) {
      const Quad start = region_quads[ri];
      if (m.is_deleted(start) || seeded.contains(start.idx())) continue;
      if (covered.contains(start.idx()) && !all_rings) continue;
      std::deque<Quad> todo{start};
      const int family = families++;
      while (!todo.empty() && seeds < opt.max_small_rings) {
        const Quad q = todo.front();
        todo.pop_front();
        if (seeded.contains(q.idx()) || !ring_of(q, ring)) continue;
        seeded.insert(q.idx());
        auto contains = [&](Quad f) { return std::binary_search(ring.begin(), ring.end(), f); };
        for (Lasso& l : border_lassos(m, contains, ring)) {
          l.origin = {LassoOrigin::Kind::ring_at_quad, m.tag(q)};
          l.family = family;
          out.push_back(std::move(l));
        }
        ++seeds;
        for (Quad r : ring) covered.insert(r.idx());
        for (int k = 0; k < 4; ++k) {
          const Node i = m.corner(q, k);
          const Quad c = across(q, i);
          if (!c.is_valid()) continue;
          const Quad next = across(c, opposite_corner(c, i));
          if (next.is_valid() && !seeded.contains(next.idx()) && region.contains(next)) todo.push_back(next);
        }
      }
    }
  }
  if (opt.small_rings) {
    // Rings one layer around a node: the quads that share a node with the node's quads, less those.
    // Offered for small regions (around every interior node whose ring fits).
    if (region_quads.size() <= opt.all_rings_up_to) {
      thread_local StampSet done;
      done.clear();
      std::vector<Quad> fan, inner, set;
      for (Quad q : region_quads) {
        if (m.is_deleted(q)) continue;
        for (int k = 0; k < 4; ++k) {
          const Node v = m.corner(q, k);
          if (done.contains(v.idx()) || m.is_boundary(v)) continue;
          done.insert(v.idx());
          m.quads_around(v, inner);
          set.clear();
          for (Quad f : inner)
            for (int c = 0; c < 4; ++c) {
              m.quads_around(m.corner(f, c), fan);
              set.insert(set.end(), fan.begin(), fan.end());
            }
          std::sort(set.begin(), set.end());
          set.erase(std::unique(set.begin(), set.end()), set.end());
          if (!std::all_of(set.begin(), set.end(), [&](Quad f) { return region.contains(f); })) continue;
          auto contains = [&](Quad f) { return std::binary_search(set.begin(), set.end(), f); };
          for (Lasso& l : border_lassos(m, contains, set)) {
            l.origin = {LassoOrigin::Kind::ring_at_node, m.tag(v)};
            out.push_back(std::move(l));
          }
        }
      }
    }
  }
  return out;
}

}  // namespace quadlasso
