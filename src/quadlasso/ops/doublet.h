#pragma once
//! \file doublet.h
//! Doublet insertion (paper, section 3.1) and its inverse.
//!
//! `insert_doublet(j, q, k)` splits quad q = (c0, c1, c2, c3) along its diagonal from corner k to
//! corner k+2, through a new node e at the quad's centroid: q becomes (ck, ck+1, ck+2, e) (it keeps
//! its tag) and a new quad (ck, e, ck+2, ck+3) is added. Counts: +1 node, +1 quad.
//!
//! Chords: q's edges E0 = (ck, ck+1), E1 = (ck+1, ck+2), E2, E3 in order. Before, one chord
//! crossed E0 and E2 and the other E1 and E3. After, the chord through E0 turns at ck and leaves
//! through E3, and the chord through E1 turns at ck+2 and leaves through E2; both cross both new
//! quads. No other chord changes.
//!
//! The result is *temporary by design*: e is an interior node of valence 2 (a doublet), and the
//! two quads meet at e at an angle of 180 degrees, so the mesh is not valid until the two quads are
//! pulled (as part of an adaptive chord) or the doublet is removed. The commit accepts exactly
//! this state. `remove_doublet` is the inverse, so that no valence-2 node survives a completed
//! coarsening: the quad with the lower tag takes the union of the two, the other quad and e go.

#include <string>
#include <vector>

#include "quadlasso/history/journal.h"

namespace quadlasso {

bool is_doublet_insertion_ok(const QuadMesh& m, Quad q, int k, std::string* why = nullptr);
//! Returns the new node (invalid when refused; the mesh is then unchanged).
Node insert_doublet(Journal& j, Quad q, int k);

//! True for an interior node with exactly two quads that share both its edges.
bool is_doublet(const QuadMesh& m, Node e);
//! Refused for a node on an (embedded) curve or model point: those never vanish.
bool is_doublet_removal_ok(const QuadMesh& m, Node e, std::string* why = nullptr);
bool remove_doublet(Journal& j, Node e, const CommitCheck& check = {});
//! Removes the doublets among `nodes` and those their removal leaves: removing one takes a quad
//! from the two nodes its quads shared, which may then be doublets in turn (a stitch of many small
//! rings leaves whole chains of them). Each removal is committed with `check`, doublets allowed,
//! since it may leave the next; the caller checks that none is left (every node looked at is
//! appended to `seen`). False when one cannot be removed (the removals made stay committed).
bool remove_doublets(Journal& j, const std::vector<Node>& nodes, const CommitCheck& check, std::vector<Node>* seen = nullptr);

}  // namespace quadlasso
