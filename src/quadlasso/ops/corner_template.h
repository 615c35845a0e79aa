#pragma once
//! \file corner_template.h
//! Template insertion (paper, section 3.5), in this project's own pattern. The paper inserts a
//! template just inside a lasso corner so that the corner's chords merge with valid elements;
//! here the template is placed on the corner itself:
//!
//!     a_i ---- i ---- b_i            a_i ---- i ---- b_i
//!      |   A   |   B   |              |  P1 /   \ P2  |
//!     a_o ---- x ---- y/b_o   ==>    a_o --- r ------ b_o
//!              |   C   |                 O1 |  \  O2
//!              x ----- o                    x -- o -- y
//!
//! Three quads A, C, B around a node i, where A and B each share an edge with C at i (C is the
//! corner quad, o its corner opposite i), become four: P1 = (a_o, r, i, a_i) and P2 = (r, b_o,
//! b_i, i) carry a chord straight across the corner, O1 = (a_o, x, o, r) and O2 = (o, y, b_o, r)
//! fill the outside of the corner. A new node r goes at C's centroid and x and y move a quarter of
//! their distance to it away from it (they would otherwise be straight corners of O1 and O2), so
//! every element stays valid. Counts: +1 node, +1 quad (A, B and C keep
//! their tags as P1, P2 and O1).
//!
//! Chords: the chord that entered A through a_o-a_i and crossed C now runs through P1 and P2 and
//! leaves through B's edge b_i-b_o: it turns the corner at i. In a lasso A-C-B, pulling P1 and P2
//! instead of A, C and B stitches the nodes one to one (a_o to a_i, r to i, b_o to b_i) instead of
//! merging three nodes at the corner; O1 and O2 stay, so the lasso removes two quads fewer.

#include <string>

#include "quadlasso/history/journal.h"

namespace quadlasso {

struct CornerTemplate {
  Quad a, c, b;      //!< the lasso quads before and after the corner, and the corner quad
  Node i;            //!< their shared node
  Quad p1, p2;       //!< after insertion: the quads that carry the chord (A's and B's tags)
  Quad o1, o2;       //!< the outside quads (C's tag, and a new one)
  Node r;            //!< the new node
};

//! The template at corner quad `c` and its corner `k` (the node i); A and B are its neighbours
//! across the two edges at i. Fills `t` with A, C, B and i when the configuration exists.
bool corner_template_site(const QuadMesh& m, Quad c, int k, CornerTemplate& t);

bool is_corner_template_ok(const QuadMesh& m, Quad c, int k, std::string* why = nullptr);
//! Inserts it; returns false (mesh unchanged) when refused. `t` gets the new quads.
bool insert_corner_template(Journal& j, Quad c, int k, CornerTemplate& t, const CommitCheck& check = {});

}  // namespace quadlasso
