#pragma once
//! \file collapse.h
//! Remove quads and merge groups of nodes: the one primitive behind pulling a chord (the 2-D
//! analogue of hexahedral sheet extraction, paper section 2), closing a face (section 3.2) and
//! pulling a lasso (section 4.1, stitching).
//!
//! The caller names the quads to remove and the node pairs to join (for a chord or a lasso: the
//! two ends of every edge shared by consecutive removed quads). Joined pairs are grouped (a lasso
//! corner gives a group of three) and each group becomes one node:
//! - a model point never moves or vanishes: a group holding one keeps it; a group may hold only
//!   one model point, and its curve nodes must lie on curves that the point bounds; a fixed node
//!   (QuadMesh::is_fixed: periodic nodes) is kept the same way, and a group holds at most one
//!   node that must stay;
//! - otherwise a group with curve nodes keeps them on their curve: one curve node keeps its
//!   position, several (all on the same curve) meet at their centroid projected on the curve;
//!   nodes of two different curves are never merged; nodes of one boundary curve merge only where
//!   the curve is straight (elsewhere the boundary would lose area), nodes of an embedded curve
//!   (no boundary node among them) anywhere;
//! - otherwise the group meets at its centroid, put back on the surface when it is curved (the
//!   exact surface when `geometry` knows it, the input facets otherwise: place_on_surface).
//! Line elements follow their nodes; a line whose two ends merge disappears.
//! The edit is one transaction: a collapse that would leave an invalid mesh is refused and leaves
//! the mesh exactly as it was.

#include <string>
#include <utility>
#include <vector>

#include "quadlasso/core/geometry.h"
#include "quadlasso/core/quad_mesh.h"
#include "quadlasso/history/journal.h"

namespace quadlasso {

struct MergeGroup {
  std::vector<Node> nodes;  //!< sorted; `keep` among them
  Node keep;                //!< the node that stays (a model point or curve node if any)
  Vec3 target;              //!< where it goes
  NodeClass cls;            //!< its classification afterwards
};

struct CollapsePlan {
  std::vector<Quad> remove;
  std::vector<MergeGroup> groups;
  std::string refusal;  //!< why the collapse is not allowed (empty when it is)
  bool ok() const { return refusal.empty(); }
};

//! Groups the joins and decides, for each group, which node stays and where it goes, or why the
//! merge is not allowed. Does not change the mesh. `geometry` may be null (curve nodes then do not
//! move when several meet: the first one's position is kept).
CollapsePlan plan_collapse(const QuadMesh& m, const std::vector<Quad>& remove,
                           const std::vector<std::pair<Node, Node>>& joins, const Geometry* geometry);
//! The same into `out`, reusing its memory (for callers that plan many collapses).
void plan_collapse(const QuadMesh& m, const std::vector<Quad>& remove, const std::vector<std::pair<Node, Node>>& joins,
                   const Geometry* geometry, CollapsePlan& out);

//! The paired check: is_collapse_ok() answers without editing whether plan_collapse allows it.
bool is_collapse_ok(const QuadMesh& m, const std::vector<Quad>& remove, const std::vector<std::pair<Node, Node>>& joins,
                    const Geometry* geometry, std::string* why = nullptr);

//! Applies a plan as edits in the open transaction of `j` (no commit): removes the quads, rewrites
//! the corners of every quad at a merged node, moves and reclassifies the kept nodes, updates line
//! elements and deletes the merged-away nodes. The caller commits (or smooths first, then commits).
void apply_collapse_edits(Journal& j, const CollapsePlan& plan);

//! plan + edits + commit in one transaction. Returns false (mesh unchanged) when refused or when
//! the result fails `check`; `why` says which.
bool collapse(Journal& j, const std::vector<Quad>& remove, const std::vector<std::pair<Node, Node>>& joins,
              const Geometry* geometry, const CommitCheck& check = {}, std::string* why = nullptr);

}  // namespace quadlasso
