#pragma once
//! \file lasso.h
//! Lassos (paper, section 4): loops of quads, each sharing an edge with the next, that separate an
//! inside from an outside. Pulling one removes its quads and stitches the nodes joined by the edges
//! between consecutive quads (its *rungs*).
//!
//! Where a region meets the domain boundary, its lassos end there: a lasso then runs along the
//! region's border inside the domain from one boundary edge to another, and those two end edges
//! are rungs too (they collapse along the boundary curve, as the ends of a pulled straight chord
//! do). A region whose border is entirely the domain boundary gets a closed lasso along it; its
//! pull is legal only where the boundary turns smoothly (a corner quad there would merge nodes of
//! two curves, which the stitch refuses).

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "quadlasso/core/quad_mesh.h"
#include "quadlasso/core/scratch.h"

namespace quadlasso {

//! How a lasso was found: kept as a kind and a number (a pass holds tens of thousands of lassos;
//! a formatted text for each cost a heap string apiece), spelt out by text().
struct LassoOrigin {
  enum class Kind : std::uint8_t {
    unknown,      //!< made by hand
    concentric,   //!< `at`: the depth of the layer (0: the region's border)
    ring_at_quad, //!< `at`: the tag of the quad it surrounds
    ring_at_node, //!< `at`: the tag of the node it surrounds
    chord_at_quad //!< `at`: the tag of a quad the chord crosses
  };
  Kind kind = Kind::unknown;
  std::size_t at = 0;
  //! "concentric 2", "ring at quad 1234", "ring at node 56", "chord at quad 78", or "".
  std::string text() const;
  bool is_border() const { return kind == Kind::concentric && at == 0; }  //!< "concentric 0"
};

struct Lasso {
  std::vector<Quad> quads;  //!< in order along the loop
  //! exits[k]: the half-edge of quads[k] shared with quads[k+1] (closed: the last leads to the
  //! first). Open lassos have one exit fewer than quads.
  std::vector<HalfEdge> exits;
  bool closed = true;
  HalfEdge first_end, last_end;  //!< open lassos: the boundary half-edges of the end quads
  LassoOrigin origin;            //!< how it was found
  int family = -1;               //!< small rings of one lattice share a family number

  std::size_t size() const { return quads.size(); }
  //! The node pairs to stitch: both ends of every rung.
  std::vector<std::pair<Node, Node>> joins(const QuadMesh& m) const;
  //! The half-edge through which quads[k] is entered (invalid for the first quad of an open lasso).
  HalfEdge entry(const QuadMesh& m, std::size_t k) const;
  //! quads[k] turns: it is entered and left through adjacent edges.
  bool is_corner(const QuadMesh& m, std::size_t k) const;
};

//! Why a loop of quads cannot be pulled as one lasso, or "" when it can. `culprits`, when given,
//! receives the quads at fault (met twice, or running alongside each other).
std::string lasso_defect(const QuadMesh& m, const Lasso& l, std::vector<Quad>* culprits = nullptr);

//! The lassos bounding a set of quads (flags per quad index): one per boundary polygon of the set,
//! or, where a polygon meets the domain boundary, one open lasso per stretch of it inside the
//! domain. Loops that are not simple (a quad met twice) or that run alongside themselves are left
//! out. Deterministic.
std::vector<Lasso> bounding_lassos(const QuadMesh& m, const std::vector<std::uint8_t>& in_set);

//! Section 4.3, "forming a set of available lassos": the concentric lassos (the region's border
//! quads, peeled layer by layer) and the small lassos (the ring of quads one layer around a quad),
//! seeded on a lattice so that neighbouring rings share one corner quad; all inside the region.
//! A set of quads to look for lassos in: its members (live quads, increasing) and a label per quad
//! index telling membership (`label[q] == id`), so that the parts of a region can share one
//! labelling and the work stays proportional to the part, not to the mesh.
struct QuadSet {
  const std::vector<Quad>* members = nullptr;
  const std::vector<std::int32_t>* label = nullptr;
  std::int32_t id = 1;
  bool contains(Quad q) const { return q.idx() < label->size() && (*label)[q.idx()] == id; }
};

struct CandidateOptions {
  bool concentric = true;
  bool small_rings = true;
  std::size_t max_small_rings = 100000;  //!< at most this many small rings
  std::size_t all_rings_up_to = 400;     //!< regions up to this size get a ring around every quad and node
};
std::vector<Lasso> candidate_lassos(const QuadMesh& m, const QuadSet& region, const CandidateOptions& options = {});
//! The single chords of a set (paper, section 3) as lassos without corners: every chord whose
//! quads all lie in the set, closed, or open with both ends on the domain boundary (a chord that
//! runs out of the set cannot be pulled without changing quads outside it). Pulling one is the
//! chord's collapse. Chords that cross or run alongside themselves are left out. Each is found
//! once, from its first quad in the set's order; deterministic.
std::vector<Lasso> region_chords(const QuadMesh& m, const QuadSet& region);
//! The same for a region given as flags per quad index (1 = in the region).
std::vector<Lasso> candidate_lassos(const QuadMesh& m, const std::vector<std::uint8_t>& region,
                                    const CandidateOptions& options = {});

}  // namespace quadlasso
