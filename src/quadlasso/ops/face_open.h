#pragma once
//! \file face_open.h
//! Face open (paper, section 3.4): an interior node v is split in two along two of its edges that
//! are not edges of one quad, and a new quad fills the gap. Counts: +1 node, +1 quad.
//!
//! With outgoing half-edges ha (v -> a) and hb (v -> b): the quads counter-clockwise from ha up to
//! hb take a new node v', the others keep v, and the new quad is (v, a, v', b). v and v' move a
//! third of the way towards the centroids of their sides, so every quad stays valid.
//!
//! Chords: the chords crossing the edges v-a and v-b ran parallel past v; now each crosses the new
//! quad and they cross each other there (each switches to the other's side). This turns two
//! consecutive corners of a lasso at once, which is why it mends jagged lassos (section 4.4).

#include <string>

#include "quadlasso/history/journal.h"

namespace quadlasso {

bool is_face_open_ok(const QuadMesh& m, HalfEdge ha, HalfEdge hb, std::string* why = nullptr);
//! Returns the new quad (invalid when refused; the mesh is then unchanged).
Quad open_face(Journal& j, HalfEdge ha, HalfEdge hb, const CommitCheck& check = {});

}  // namespace quadlasso
