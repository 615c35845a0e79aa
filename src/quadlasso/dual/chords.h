#pragma once
//! \file chords.h
//! Chords of the dual (paper, section 2): the sequence of quads reached by entering a quad through
//! one edge and leaving through the opposite edge. Every quad is crossed by exactly two chords,
//! one per pair of opposite edges. A chord either ends on the boundary at both ends (straight)
//! or closes on itself (circular).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "quadlasso/core/quad_mesh.h"

namespace quadlasso {

struct Chord {
  //! For each step, the half-edge (of the quad being entered) through which the chord enters.
  //! For a straight chord the first one is a boundary half-edge; the chord leaves the last quad
  //! through opposite_in_quad(crossings.back()), also on the boundary. For a circular chord the
  //! crossings close: the last quad's opposite edge is the twin of the first crossing.
  std::vector<HalfEdge> crossings;
  bool circular = false;
  //! Crosses itself: some quad is crossed by this chord in both directions.
  bool self_crossing = false;
  //! Runs parallel and adjacent to itself: two of its quads share an edge that it runs along.
  bool self_adjacent = false;
  //! Quads visited (a quad crossed twice counts twice).
  std::size_t length() const { return crossings.size(); }
};

//! Direction index of a half-edge's edge pair within its quad: 0 for edges {0, 2}, 1 for {1, 3}.
inline int edge_pair(HalfEdge h) { return corner_of(h) % 2; }

struct ChordSet {
  std::vector<Chord> chords;
  //! chord_of[2*q + d]: the chord crossing quad q through edge pair d; -1 for deleted quads.
  std::vector<std::int32_t> chord_of;
  std::size_t straight() const;
  std::size_t circular() const;
  std::size_t self_crossing() const;
  std::size_t self_adjacent() const;
  //! The chord crossing quad q through the edge pair of h.
  std::int32_t chord_through(HalfEdge h) const { return chord_of[2 * quad_of(h).idx() + static_cast<unsigned>(edge_pair(h))]; }
};

//! Extracts every chord of the mesh, in a deterministic order (by the lowest quad they cross).
ChordSet extract_chords(const QuadMesh& m);

//! The chord through quad q along edge pair d (0 or 1), walked alone.
Chord walk_chord(const QuadMesh& m, Quad q, int d);

}  // namespace quadlasso
