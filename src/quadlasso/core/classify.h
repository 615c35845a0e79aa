#pragma once
//! \file classify.h
//! Geometric classification for meshes that come without it (msh 2.2 files, meshes built
//! through the API): nodes on *feature edges* — boundary edges, edges between quads of
//! different surfaces, and edges of line elements — are put on curves, and the nodes where
//! such curves meet or turn sharply on model points, so that coarsening keeps the boundary.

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

}  // namespace quadlasso
