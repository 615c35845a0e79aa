#include "quadlasso/dual/chords.h"

#include <algorithm>

namespace quadlasso {

std::size_t ChordSet::straight() const {
  return static_cast<std::size_t>(std::count_if(chords.begin(), chords.end(), [](const Chord& c) { return !c.circular; }));
}
std::size_t ChordSet::circular() const { return chords.size() - straight(); }
std::size_t ChordSet::self_crossing() const {
  return static_cast<std::size_t>(std::count_if(chords.begin(), chords.end(), [](const Chord& c) { return c.self_crossing; }));
}
std::size_t ChordSet::self_adjacent() const {
  return static_cast<std::size_t>(std::count_if(chords.begin(), chords.end(), [](const Chord& c) { return c.self_adjacent; }));
}

Chord walk_chord(const QuadMesh& m, Quad q, int d) {
  Chord c;
  // Walk backwards (through edge d) to the boundary, or all the way round.
  HalfEdge entry = half_edge(q, d);
  const HalfEdge start = entry;
  const std::size_t limit = 4 * m.quad_capacity() + 4;
  for (std::size_t guard = 0; guard < limit; ++guard) {
    const HalfEdge t = m.twin(entry);
    if (!t.is_valid()) break;  // entry is on the boundary: the chord starts here
    const HalfEdge back_entry = opposite_in_quad(t);
    if (back_entry == start) {
      c.circular = true;
      entry = start;  // a circular chord is listed from the quad it was asked for
      break;
    }
    entry = back_entry;
  }
  // Walk forwards from there.
  const HalfEdge first = entry;
  for (std::size_t guard = 0; guard < limit; ++guard) {
    c.crossings.push_back(entry);
    const HalfEdge out = opposite_in_quad(entry);
    const HalfEdge t = m.twin(out);
    if (!t.is_valid()) break;
    if (t == first) break;  // closed
    entry = t;
  }
  return c;
}

ChordSet extract_chords(const QuadMesh& m) {
  ChordSet set;
  const std::size_t nq = m.quad_capacity();
  set.chord_of.assign(2 * nq, -1);
  for (std::size_t qi = 0; qi < nq; ++qi) {
    const Quad q(static_cast<std::uint32_t>(qi));
    if (m.is_deleted(q)) continue;
    for (int d = 0; d < 2; ++d) {
      if (set.chord_of[2 * qi + static_cast<unsigned>(d)] >= 0) continue;
      Chord c = walk_chord(m, q, d);
      const auto id = static_cast<std::int32_t>(set.chords.size());
      for (HalfEdge h : c.crossings) {
        std::int32_t& slot = set.chord_of[2 * quad_of(h).idx() + static_cast<unsigned>(edge_pair(h))];
        slot = id;
      }
      // Self-crossing: a quad crossed in both directions by this chord.
      for (HalfEdge h : c.crossings)
        if (set.chord_of[2 * quad_of(h).idx() + static_cast<unsigned>(1 - edge_pair(h))] == id) c.self_crossing = true;
      set.chords.push_back(std::move(c));
    }
  }
  // Self-adjacency: across a side edge (one the chord runs along), the neighbour is crossed by the
  // same chord running parallel to that edge.
  for (std::size_t id = 0; id < set.chords.size(); ++id) {
    Chord& c = set.chords[id];
    for (HalfEdge h : c.crossings) {
      for (int side : {1, 3}) {
        const HalfEdge s = half_edge(quad_of(h), (corner_of(h) + side) % 4);
        const HalfEdge t = m.twin(s);
        if (!t.is_valid()) continue;
        // In the neighbour, the chord running parallel to edge t crosses the other edge pair.
        if (set.chord_of[2 * quad_of(t).idx() + static_cast<unsigned>(1 - edge_pair(t))] == static_cast<std::int32_t>(id)) {
          c.self_adjacent = true;
          break;
        }
      }
      if (c.self_adjacent) break;
    }
  }
  return set;
}

}  // namespace quadlasso
