#pragma once
//! \file face_close.h
//! Face close (paper, section 3.2): the quad's two opposite corners k and k+2 are brought together
//! and the quad vanishes; each pair of edges at the other two corners becomes one edge.
//! Counts: -1 node, -1 quad. The merged node goes where collapse() puts it (a model point or
//! curve node stays where it is; two interior nodes meet at their midpoint).
//!
//! Chords: with the quad's edges E0 = (ck, ck+1), E1, E2, E3 in order, the chord that crossed E0
//! and E2 now passes from the neighbour across E0 straight into the neighbour across E1 (it turns
//! at ck+1), and the chord that crossed E1 and E3 passes from the neighbour across E2 into the
//! neighbour across E3 (it turns at ck+3). The two chords no longer cross there. For coarsening this
//! is the same topology as a doublet insertion followed by the pull of the doublet's two quads.

#include <string>

#include "quadlasso/core/geometry.h"
#include "quadlasso/history/journal.h"

namespace quadlasso {

bool is_face_close_ok(const QuadMesh& m, Quad q, int k, const Geometry* geometry, std::string* why = nullptr);
bool close_face(Journal& j, Quad q, int k, const Geometry* geometry, const CommitCheck& check = {});

}  // namespace quadlasso
