#pragma once
//! \file smooth.h
//! Local smoothing and untangling after a pull (paper, section 4: "the final, smoothed mesh").
//!
//! Only the nodes it is given move; model points and fixed nodes (periodic ones) never move; curve
//! nodes slide along their curve where it is straight (sliding along a curved one would change
//! the boundary and the area), and along an embedded curve when the geometry is exact
//! (through the Geometry interface: exactly with a .geo model, along the input polyline
//! otherwise); everything else is untouched, bit for bit. A move is accepted only if the worst
//! scaled Jacobian of the quads around the node does not drop; where a quad is inverted, the node
//! is first moved to untangle it. All moves go through the journal, as one transaction.
//!
//! Method (a constrained "smart Laplacian" after Canann and Freitag): each free node, visited in
//! the order given, tries a few candidate positions — the mean of its edge neighbours, the
//! area-weighted mean of its quads' centroids, the mean of the parallelogram completions of its
//! quads (isoparametric), the angle-bisector rotation of Zhou and Shimada (interior nodes), the
//! midpoint of its two curve neighbours (curve nodes), and each of these half way — constrained to
//! the node's plane (on a curved surface: projected onto the surface's shape, the input facets, and
//! when written onto the exact surface if the geometry knows it) or projected onto its curve. The best candidate is taken only if, over the
//! quads around the node, the worst scaled Jacobian does not drop and the number of inverted
//! quads does not grow, so a valid fan stays valid (among such moves: a higher worst value, then
//! fewer inverted quads, then a higher mean). Because a node's move changes only the quads around
//! it, the worst scaled Jacobian over the quads around the free nodes never drops.
//! Where a quad around the node stays inverted, untangling targets follow, under the same rule.
//! For a surface node: the Chebyshev centre of the region where its quads are valid (the signed
//! corner areas that depend on the node are affine in its position, so that region is an
//! intersection of half-planes: a three-variable linear program gives the point deepest inside,
//! or the least violating one when it is empty), and the points half and a quarter of the way
//! there. For a curve node: seven points spread between its two curve neighbours, projected.
//! A node that did not move rests until a free node sharing a quad with it moves; sweeps stop
//! early when nothing moves.
//! Cost: O(free nodes x valence x candidates x sweeps); a tangled surface node of valence k adds
//! the linear program, O(k^4) (560 tiny 3x3 solves at valence 4).

#include <cstddef>
#include <vector>

#include "quadlasso/core/geometry.h"
#include "quadlasso/history/journal.h"

namespace quadlasso {

struct SmoothOptions {
  int iterations = 8;        //!< sweeps over the free nodes
  bool untangle = true;      //!< try to fix inverted quads first
  double tolerance = 1e-12;  //!< moves smaller than this (relative to the local edge length) stop a node
};

struct SmoothReport {
  std::size_t nodes = 0;           //!< free nodes considered (distinct, allowed to move)
  std::size_t moves = 0;           //!< accepted moves, over all sweeps
  double min_before = 0, min_after = 0;  //!< worst scaled Jacobian of the quads around the free nodes
  std::size_t inverted_before = 0, inverted_after = 0;  //!< of those quads, how many are not positive
  std::size_t skipped = 0;         //!< listed nodes that may not move: model points, curve nodes
                                   //!< the geometry does not know (or no geometry), boundary nodes
                                   //!< not on a curve, nodes of more than one surface, deleted or
                                   //!< isolated nodes
  int sweeps = 0;                  //!< sweeps actually made (fewer than asked when nothing moved)
  bool committed = true;           //!< false if the journal refused the transaction (nothing moved)
};

//! Smooths `free_nodes` (the mesh connectivity must be consistent: call it between transactions).
//! Deterministic: nodes are visited in the order given, sweep after sweep; a node listed twice
//! counts once. The statistics of the report are over the quads around the nodes that may move
//! (0 when there are none). The transaction's check does not require positive quads, so a
//! partly untangled state is committed: the caller decides whether to keep it.
SmoothReport smooth_nodes(Journal& j, const std::vector<Node>& free_nodes, const Geometry* geometry,
                          const SmoothOptions& options = {});

}  // namespace quadlasso
