#pragma once
//! \file projection.h
//! Projected quality (paper, section 4.2): the quality the quads around a lasso will have after
//! its pull, computed before the pull, cheaply enough to do for every candidate.
//!
//! The stitch is simulated on the side: each group of joined nodes goes where the pull would put
//! it (collapse.h), then the merged interior nodes are relaxed a few times towards the mean of
//! their new neighbours (a stand-in for the smoothing that follows every pull), and the signed
//! scaled Jacobian of every quad that touches a merged node is measured. The valence of every
//! merged interior node is counted too: merging two irregular nodes makes a node of valence 6 or
//! more, the weak spot the paper reports, which the pull repairs with face opens (counted here).

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "quadlasso/core/geometry.h"
#include "quadlasso/core/quad_mesh.h"

namespace quadlasso {

struct Projection {
  bool legal = false;         //!< the stitch respects the geometry (collapse.h)
  std::string refusal;        //!< why not, when not legal
  double min_quality = -1;    //!< worst projected scaled Jacobian around the stitch
  //! The worst scaled Jacobian around the stitch as it stands, before any relaxation (every merged
  //! group at its target, every other node where it is), measured only when `min_quality` falls
  //! below ProjectionOptions::check_stitch_below (else -1). The smoothing after a pull never lets
  //! the worst quality around a node drop (smooth.h), so the pull keeps at least this much where
  //! it needs no valence repair; the relaxed figure is an estimate that can fall below it.
  double min_quality_as_stitched = -1;
  int max_valence = 0;        //!< highest valence of a merged interior node
  std::size_t max_group = 0;  //!< most nodes merged into one (3 at a plain corner, more where jagged)
  //! Face opens the pull will need to bring every merged interior node back to valence 5 or less
  //! (each splits a node and adds a quad; see pull.h).
  std::size_t valence_repairs = 0;
  std::size_t removed = 0;    //!< quads the pull removes
};

struct ProjectionOptions {
  int relax_iterations = 6;
  //! Measure the stitch as it stands too (Projection::min_quality_as_stitched) when the relaxed
  //! estimate falls below this.
  double check_stitch_below = -2;
};

//! Projects the pull of `remove` with the node pairs `joins`. With `focus` non-empty, only the
//! groups containing a node of `focus` are measured (a local re-projection around one corner).
Projection project_pull(const QuadMesh& m, const std::vector<Quad>& remove, const std::vector<std::pair<Node, Node>>& joins,
                        const Geometry* geometry, const ProjectionOptions& options = {},
                        const std::vector<Node>& focus = {});

}  // namespace quadlasso
