#pragma once
//! \file patch.h
//! Pulls worked on in patches: copies of the mesh around a few chosen lassos, edited on their own
//! (so that several threads can pull lassos at once), whose net changes are then written into the
//! mesh through its journal, one accepted pull after another, in a fixed order.
//!
//! A patch is the quads within `radius` rings of its lassos' quads. Its nodes that have quads
//! outside the patch are frozen: nothing moves, merges or splits them, so what a patch changes is
//! invisible to any patch that shares no quad with it. Patches of one batch share no quad; each
//! is worked on from the mesh as the batch found it, and the results are written in batch order:
//! the outcome is the same whatever thread worked on which patch, and whatever their number.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "quadlasso/coarsen/corner_ops.h"
#include "quadlasso/coarsen/lasso.h"
#include "quadlasso/coarsen/pull.h"
#include "quadlasso/core/geometry.h"
#include "quadlasso/history/journal.h"

namespace quadlasso {

//! One pull to try: lassos pulled together as one stitch, each with or without a plan of corner
//! operations (made in the patch, just before the pull).
struct PatchPull {
  std::vector<const Lasso*> lassos;
  //! Per lasso: 0 the plain stitch, 1 corner operations chosen first where the stitch falls
  //! short, 2 an operation at every corner that straightens it into a chord (the adaptive chord
  //! method), refused when a corner is left.
  std::vector<std::uint8_t> plan_ops;
  //! The quality asked (`--min-quality`). The pull must leave at least the lower of this and the
  //! worst scaled Jacobian its footprint (the quads it changes or whose corners it moves) had
  //! before it: its *relative floor* (see relative_floor).
  double floor = 0.3;
  //! When the joint pull is refused, try the lassos one by one (each against the same floor).
  bool singly_if_refused = true;
  //! Pull the lassos one by one (each against the floor, after the ones before it) without
  //! trying them together: each accepted lasso is a delta, and an edit group, of its own.
  bool one_by_one = false;
  //! Per lasso, the unit it belongs to (empty: each its own): the lassos of one unit are never
  //! pulled apart (a two-ring-wide lasso's rings share no quad, yet only keep their floor
  //! together), like lassos that share a quad.
  std::vector<std::uint32_t> unit;
};

struct PatchOptions {
  int radius = 4;        //!< rings of quads around the lassos' quads
  PlanOptions plan;      //!< corner operations
  PullOptions pull;      //!< `movable` is ignored (see `movable`)
  const Geometry* geometry = nullptr;
  //! Nodes of the mesh that may move (per node index; beyond the end: may move).
  const std::vector<std::uint8_t>* movable = nullptr;
};

//! The net change of one accepted pull, in the patch's local numbering.
struct PatchDelta {
  struct NodeState {
    std::uint32_t local = 0;
    bool live = false;
    Vec3 pos = Vec3::Zero();
    NodeClass cls;
  };
  struct QuadState {
    std::uint32_t local = 0;
    bool live = false;
    std::array<std::uint32_t, 4> corners{};
    int surface = 0;
  };
  struct LineState {
    std::uint32_t local = 0;
    bool live = false;
    std::array<std::uint32_t, 2> nodes{};
    int curve = 0;
  };
  std::vector<NodeState> nodes;  //!< increasing local index
  std::vector<QuadState> quads;
  std::vector<LineState> lines;
  std::size_t pull = 0;          //!< which PatchPull (index in the patch's list)
  std::size_t lassos = 0;        //!< lassos it pulled
  std::size_t removed = 0;       //!< net quads removed
  double min_quality = 0;        //!< worst scaled Jacobian it left
  double floor = 0;              //!< the relative floor it had to keep
  std::size_t edge_swaps = 0, face_opens = 0, templates = 0, valence_repairs = 0;
};

//! What working on one patch gave.
struct PatchResult {
  SubMesh sub;                     //!< the copy (its local numbering is the deltas')
  std::vector<PatchDelta> deltas;  //!< accepted pulls, in the order they were made
  std::size_t refused_lassos = 0;  //!< lassos whose pull was refused
  std::vector<std::uint8_t> accepted;  //!< per PatchPull: at least one of its lassos was pulled
};

//! A pull that keeps its footprint's worst quality exactly (a straight chord pulled through a
//! sheared grid) may leave it lower by rounding: a floor is kept within this much.
inline constexpr double kFloorSlack = 1e-9;

//! The relative floor of a pull before it is made: the lower of `asked` and the worst scaled
//! Jacobian of `quads` and of the quads that share a node with them (a lasso's quads: the quads its
//! stitch changes). Reads the mesh only.
//! `quality`, when given, holds the scaled Jacobian of every quad the footprint can meet (by quad
//! index; NaN where not measured): lassos of one pass share most of their footprints, so a pass
//! measures each quad once.
double footprint_floor(const QuadMesh& m, const std::vector<Quad>& quads, double asked,
                       const std::vector<double>* quality = nullptr);

//! The worst scaled Jacobian, before the edits since `mark`, of the quads those edits changed
//! (corners set, deleted) or whose corners they moved, among the quads that existed at `mark`
//! (`quads_at_mark`: the mesh's quad capacity then). 2 when there are none. Rebuilt from the
//! journal's records, without undoing anything.
double worst_before(const Journal& j, std::size_t mark, std::size_t quads_at_mark);

//! The quads within `radius` rings (sharing a node) of `seeds`, sorted. Reads the mesh only.
std::vector<Quad> patch_quads(const QuadMesh& m, const std::vector<Quad>& seeds, int radius);

//! Copies the patch `quads` out of the journal's mesh and makes the pulls in it, in order, each
//! accepted when its result keeps its floor. Reads the mesh only (the journal's line index must
//! be built): patches that share no quad may be worked on at the same time.
PatchResult work_patch(const Journal& j, const std::vector<Quad>& quads, const std::vector<PatchPull>& pulls,
                       const PatchOptions& options);

//! The pulls of a patch made on the journal's mesh itself instead of a copy (for a cluster worked
//! on alone: the copy of a big one, its records and its deltas cost as much as the pulls), by
//! work_patch's rules, except that no rim is frozen. `quads` is the patch (its nodes the run may
//! not move are kept in place like model points while it is worked on). After each pull that
//! keeps its floor, `accept(delta, mark)` is asked (the delta without states; `mark`: the
//! journal's before the pull); false undoes the pull and ends the patch, every pull not yet made
//! counted in `held_back`. Returns the refusals and accepted flags (`sub` and `deltas` empty).
struct InPlaceResult {
  std::size_t refused_lassos = 0;
  std::size_t held_back = 0;            //!< lassos of the pull accept refused and of those after it
  std::vector<std::uint8_t> accepted;   //!< per PatchPull: at least one of its lassos was pulled
};
InPlaceResult work_in_place(Journal& j, const std::vector<Quad>& quads, const std::vector<PatchPull>& pulls,
                            const PatchOptions& options, const std::function<bool(const PatchDelta&, std::size_t)>& accept);

//! What planning a lasso's corner operations gives, planned on a copy of the quads within
//! `radius` rings of it (so that many lassos can be planned at once, each on its own copy).
struct PatchPlan {
  bool legal = false;              //!< the plan's stitch respects the geometry
  bool has_ops = false;            //!< it uses operations
  std::size_t removed = 0;         //!< net quads removed (LassoPlan::removed)
  double quality = 0;              //!< projected minimum scaled Jacobian with the operations
  std::size_t corners_left = 0;    //!< corners once the operations are applied
};
PatchPlan plan_in_patch(const Journal& j, const Lasso& lasso, int radius, const Geometry* geometry, const PlanOptions& options);

//! Writes one accepted pull of a patch into the mesh through the journal (one transaction), after
//! the earlier deltas of the same patch. `map` starts empty for each patch and carries the local
//! entities made by earlier deltas. Returns false (nothing written) when the mesh refuses it.
struct PatchMap {
  std::vector<Node> node;
  std::vector<Quad> quad;
  std::vector<Line> line;
};
bool apply_patch_delta(Journal& j, const PatchResult& patch, const PatchDelta& delta, PatchMap& map);

}  // namespace quadlasso
