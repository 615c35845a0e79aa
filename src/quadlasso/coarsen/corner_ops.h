#pragma once
//! \file corner_ops.h
//! Chord operations as quality operations at lasso corners (paper, section 4.2).
//!
//! Where a lasso turns, its pull merges three nodes into one (four or more where it turns twice in
//! a row: a *jagged* lasso), and the quads around cramp. The paper's insight: the edge swap, face
//! open and template insertion restore the one-to-one matching of nodes across the loop. Here each
//! is tried for real, through the journal, and rolled back, at every corner whose projected quality
//! falls below the goal: a face open at a jagged pair of corners, an edge swap at a sharp corner
//! (either rung, either spin: whichever projects best), or a template insertion. After an
//! operation the lasso is re-routed: from the rung before the corner it walks straight through the
//! changed quads until it meets the rung after it; an operation after which no straight route
//! exists is not used. The best option is kept only if it projects better than the plain stitch.

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "quadlasso/coarsen/lasso.h"
#include "quadlasso/coarsen/projection.h"
#include "quadlasso/history/journal.h"

namespace quadlasso {

//! Which quality operations may be used (`--quality-ops auto|none|LIST`).
struct QualityOpSet {
  bool edge_swap = true;
  bool face_open = true;
  bool template_insertion = true;
  //! false: operations are used only where the plain stitch projects below the minimum quality;
  //! true: wherever they project better.
  bool everywhere = false;
  //! The adaptive chord method (section 3): at every corner, the operation that straightens the
  //! lasso there (best projection among those that do) is used even if the plain stitch projects
  //! better, so that the lasso becomes one chord.
  bool straighten = false;
  bool any() const { return edge_swap || face_open || template_insertion; }
};

//! Parses "auto", "none", or a comma-separated list of edge-swap, face-open, template.
//! Throws InputError (usage) otherwise.
QualityOpSet parse_quality_ops(const std::string& spec);

//! One chosen operation, described by the nodes and quads it acts on (stable while other corners
//! of the same lasso are changed).
struct CornerOp {
  enum class Kind { edge_swap, face_open, template_insertion };
  CornerOp() = default;
  explicit CornerOp(Kind k) : kind(k) {}
  Kind kind = Kind::edge_swap;
  Node a, b;          //!< edge swap: the rung's nodes; face open: the node split and its first edge's end
  Node c;             //!< face open: the second edge's end
  Quad quad;          //!< template: the corner quad
  Node corner;        //!< template: the corner node
  bool clockwise = false;  //!< edge swap spin
  double quality_before = 0, quality_after = 0;
};

const char* to_string(CornerOp::Kind k);

//! A lasso as node pairs, which survive the edits of corner operations elsewhere on the loop.
struct RungLasso {
  std::vector<Quad> quads;
  std::vector<std::pair<Node, Node>> rungs;  //!< rungs[k] between quads[k] and quads[k+1] (cyclic when closed)
  bool closed = true;
  std::pair<Node, Node> first_end, last_end;  //!< open lassos: the end edges on the domain boundary
  LassoOrigin origin;
  int family = -1;
  std::vector<std::pair<Node, Node>> joins() const;
};

RungLasso to_rungs(const QuadMesh& m, const Lasso& l);

//! A lasso ready to pull: the operations to apply first, and its projection with them.
struct LassoPlan {
  RungLasso lasso;             //!< as it was found (before operations)
  std::vector<CornerOp> ops;   //!< in order along the loop
  Projection projection;       //!< of the pull after the operations
  std::size_t removed = 0;     //!< net quads removed: pulled quads minus quads the operations add
  std::size_t corners_left = 0;  //!< corners of the lasso once the operations are applied
};

struct PlanOptions {
  double min_quality = 0.3;
  QualityOpSet ops;
  ProjectionOptions projection;
};

//! Projects the lasso's pull and chooses its corner operations; leaves the mesh exactly as it was
//! (every trial is rolled back). `j` must not be inside a transaction.
LassoPlan plan_lasso(Journal& j, const Lasso& lasso, const Geometry* geometry, const PlanOptions& options);

//! Applies the plan's operations (each committed) and returns the lasso as re-routed through them,
//! or false when an operation is refused or leaves no straight route (the caller undoes to its mark).
bool apply_corner_ops(Journal& j, const LassoPlan& plan, RungLasso& routed);

}  // namespace quadlasso
