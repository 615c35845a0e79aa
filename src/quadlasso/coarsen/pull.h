#pragma once
//! \file pull.h
//! Pulling a lasso (paper, section 4.1): its corner operations, then the removal of its quads and
//! the stitch — every group of nodes joined across the loop becomes one node — then a local
//! smoothing of the stitched nodes. A stitched interior node left with more than `max_valence`
//! quads (two irregular nodes merged, or a jagged corner) is split by a face open along two
//! opposite edges (section 3.4), so no node of valence 6 or more is created. All of it is one
//! undoable step: when any part is refused, or the result has a quad whose signed Jacobian is not
//! positive, the journal rolls the mesh back to exactly what it was.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "quadlasso/coarsen/corner_ops.h"
#include "quadlasso/history/journal.h"

namespace quadlasso {

struct PullOptions {
  int smooth_iterations = 6;
  int max_valence = 5;  //!< stitched interior nodes with more quads are split
  //! Nodes that may move (per node index; nodes beyond the vector's end may move). Empty: all.
  const std::vector<std::uint8_t>* movable = nullptr;
  //! Rings of nodes around the stitched nodes that are smoothed after the stitch (1: the stitched
  //! nodes and their neighbours).
  int smooth_rings = 1;
};

struct PullOutcome {
  bool ok = false;
  std::string why;               //!< when refused
  std::size_t removed = 0;       //!< net quads removed
  std::vector<Node> stitched;    //!< the nodes the stitch kept (merged groups)
  std::vector<CornerOp> ops;     //!< operations applied
  std::size_t valence_repairs = 0;  //!< face opens made to bring valences down
  double min_quality = 0;           //!< worst scaled Jacobian of the quads the pull changed
};

PullOutcome pull_lasso(Journal& j, const LassoPlan& plan, const Geometry* geometry, const PullOptions& options = {});

//! Several lassos pulled together as one stitch: lassos that cross or share a corner quad (which
//! the paper allows) merge their node groups there, so they cannot be pulled one after the other.
PullOutcome pull_lassos(Journal& j, const std::vector<const LassoPlan*>& plans, const Geometry* geometry,
                        const PullOptions& options = {});

//! The pull tried for real and undone: exactly what pulling this lasso alone would give (quads
//! removed, worst quality after smoothing), with the mesh left bit for bit as it was.
PullOutcome try_pull(Journal& j, const LassoPlan& plan, const Geometry* geometry, const PullOptions& options = {});

}  // namespace quadlasso
