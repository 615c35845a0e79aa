#pragma once
//! \file classify.h
//! Geometric classification for meshes that come without it (msh 2.2 files, meshes built
//! through the API): nodes on *feature edges* — boundary edges, edges between quads of
//! different surfaces, and edges of line elements — are put on curves, and the nodes where
//! such curves meet or turn sharply on model points, so that coarsening keeps the boundary.

#include <set>
#include <vector>

#include "quadlasso/core/geometry.h"
#include "quadlasso/core/quad_mesh.h"

namespace quadlasso {

struct ClassifyResult {
  int curves_added = 0;
  int points_added = 0;
};

//! Classifies every surface-classified node that lies on a feature edge. Existing point and curve
//! classifications are kept; new curves and points get tags above the largest tag in use. A node
//! where feature edges turn by more than `feature_angle_deg` becomes a model point.
ClassifyResult derive_classification(QuadMesh& m, double feature_angle_deg = 30.0);

struct LineRepair {
  std::size_t lines_split = 0;       //!< line elements replaced by a chain of quad edges
  std::size_t lines_added = 0;       //!< line elements added for the chains
  std::vector<Node> nodes_on_curves;  //!< nodes of the chains put on the line's curve (were on the surface)
  std::set<int> curves;              //!< curves whose lines were split
};

//! Gmsh 4.8's full-quad subdivision splits every edge of the recombined mesh at its midpoint but
//! leaves the line elements of an embedded curve (`Curve{..} In Surface{..}`) whole: each spans
//! two quad edges, and the midpoint node between them is classified on the surface. This splits
//! every line element that is not a quad edge at the nodes of the shortest chain of quad edges
//! between its ends that runs along it (every node within a quarter of the line's length of the
//! segment, in order along it, none on another curve or model point); the first piece keeps
//! the line's tag, the others get tags from `next_element_tag` on (which is advanced). The chain's
//! surface nodes are put on the line's curve (parameter unknown). A line without such a chain is
//! left as it is (validity then reports it). Works on a mesh that is not yet finalized.
LineRepair split_lines_along_quad_edges(QuadMesh& m, std::size_t& next_element_tag);

//! Moves `nodes` (curve nodes) onto their curve: the exact projection of `geometry`. A node whose
//! move would turn a corner of one of its quads to a non-positive Jacobian stays where it is;
//! returns how many stayed. The mesh must be finalized.
std::size_t place_on_curves(QuadMesh& m, const std::vector<Node>& nodes, const Geometry& geometry);

}  // namespace quadlasso
