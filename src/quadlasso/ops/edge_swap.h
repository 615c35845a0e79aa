#pragma once
//! \file edge_swap.h
//! Edge swap (paper, section 3.3): the edge between two quads is deleted and replaced by an edge
//! between two other nodes of their hexagon, rotated one step clockwise or counter-clockwise.
//! Counts: nodes and quads unchanged; the two quads keep their tags.
//!
//! With h running u -> v in quad Q1 = (u, v, p, q) and its twin v -> u in Q2 = (v, u, r, s), the
//! hexagon is u, r, s, v, p, q. Counter-clockwise the new edge is r-p: Q1 = (p, q, u, r) and
//! Q2 = (r, s, v, p). Clockwise it is q-s: Q1 = (s, v, p, q) and Q2 = (q, u, r, s).
//!
//! Chords (three change): X, the chord crossing the swapped edge (it enters through p-q and r-s),
//! and Y1, Y2, the chords running along it through Q1 (edges v-p, q-u) and Q2 (u-r, s-v).
//! Counter-clockwise: X's end at r-s now continues into Y1's end at v-p, X's end at p-q into Y2's
//! end at u-r, and Y2's end at s-v into Y1's end at q-u through both quads. Clockwise: X's end at
//! p-q joins Y2's end at s-v, X's end at r-s joins Y1's end at q-u, and Y1's end at v-p joins
//! Y2's end at u-r through both quads. Either way two chords turn a tight corner and the third
//! shifts across; which two depends on the spin, so a caller targeting two chords picks it.

#include <string>

#include "quadlasso/history/journal.h"

namespace quadlasso {

enum class Spin { clockwise, counter_clockwise };

//! The corners the two quads would get, without editing.
bool edge_swap_result(const QuadMesh& m, HalfEdge h, Spin spin, std::array<Node, 4>& q1, std::array<Node, 4>& q2);

bool is_edge_swap_ok(const QuadMesh& m, HalfEdge h, Spin spin, std::string* why = nullptr);
bool swap_edge(Journal& j, HalfEdge h, Spin spin, const CommitCheck& check = {});

}  // namespace quadlasso
