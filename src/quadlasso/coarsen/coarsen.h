#pragma once
//! \file coarsen.h
//! The pass driver: `quadlasso::coarsen(mesh, region, options)`.
//!
//! Lasso method (paper, section 4), pass by pass: candidate lassos in the region (concentric and
//! small) -> each projected, with its corner quality operations -> a feasible set chosen by
//! branch and bound (goal, minimum quality, no two lassos side by side) -> each pulled, stitched
//! and smoothed locally -> the region shrinks by what was removed -> next pass, until the goal is
//! met or nothing feasible is left.
//!
//! Adaptive chord method (section 3): each pass turns the region's bounding lasso into one chord
//! (a quality operation at every corner) and pulls it.
//!
//! Only quads of the region and nodes of region quads change; a quad that shares no node with the
//! region is untouched, bit for bit. Every edit goes through the journal, so the whole run, or any
//! number of its last passes, can be undone exactly.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "quadlasso/coarsen/corner_ops.h"
#include "quadlasso/coarsen/lasso.h"
#include "quadlasso/coarsen/region.h"
#include "quadlasso/coarsen/selection.h"
#include "quadlasso/core/geometry.h"
#include "quadlasso/history/journal.h"

namespace quadlasso {

enum class CoarsenMethod { lasso, adaptive_chord };

//! The search budget a pass gives branch and bound: enough to prove the optimum on the problems
//! a pass usually makes (hundreds of candidates with sparse conflicts), bounded so that a large
//! problem (thousands of candidates in one conflict component) settles for the best set found
//! within a fraction of a second.
inline SelectionOptions small_selection_budget() {
  SelectionOptions s;
  s.max_nodes = 20'000;
  // Measured on geo/far-field.geo's far field (2821 feasible candidates in one component): the
  // same set at 5e5 as at 2e6 and at 20'000 nodes, in 0.35 s instead of 0.8 s and 6.1 s.
  s.max_work = 500'000;
  // Measured on a 1,491-quad plate with a 1-degree spike (866 candidates, dense conflicts): the
  // same sets at 300 per candidate as at 5e5 in all, in a fifth of the time; the paper's paved
  // disk (127 candidates) needs about 300 per candidate for its 63 of 113 quads (100 gives 58).
  s.max_work_per_candidate = 300;
  return s;
}

struct CoarsenOptions {
  CoarsenMethod method = CoarsenMethod::lasso;
  //! The goal: quads to remove. Unset: `ratio` times the region's quads.
  std::optional<std::size_t> goal;
  double ratio = 0.5;
  //! Tolerance on the goal. Unset: `tolerance_ratio` times the goal (at least 1).
  std::optional<std::size_t> tolerance;
  double tolerance_ratio = 0.1;
  //! The scaled Jacobian a pull must keep, or, where its footprint (the quads it changes or whose
  //! corners it moves) is already worse, that footprint's worst before the pull: the pull's
  //! *relative floor*, so poor regions still coarsen and none is made worse than it was.
  double min_quality = 0.3;
  int max_valence = 5;         //!< no stitched interior node may get more quads than this
  int max_passes = 0;          //!< 0: until the goal is met or nothing feasible is left
  QualityOpSet quality_ops;
  CandidateOptions candidates;
  SelectionOptions selection = small_selection_budget();
  int smooth_iterations = 6;
  //! Threads for projection, selection and the pulls (in patches); 0: every core. The result
  //! does not depend on it, bit for bit.
  int threads = 0;
  //! Planning corner operations for candidates whose plain stitch projects short of their floor
  //! (each planned for real, through the journal, and undone) costs about the square of the
  //! lasso's length: a pass plans them shortest first while the squares add up to at most
  //! plan_budget per region quad, or plan_budget_min.
  double plan_budget = 16;
  double plan_budget_min = 250'000;
  //! Curve geometry for sliding boundary nodes; null: the input mesh's polylines are used.
  const Geometry* geometry = nullptr;
  //! Called after each pass (pass number, quads removed so far, quads left in the region).
  std::function<void(int, std::size_t, std::size_t)> progress;
};

struct PassReport {
  int pass = 0;
  std::size_t candidates = 0, feasible = 0, chosen = 0, pulled = 0, refused = 0;
  std::size_t repaired = 0;  //!< lassos pulled in the repair round (kept out by a chosen one that was refused)
  //! Lassos whose real pull would have taken their part past goal + tolerance (it removed more
  //! than projected), left for a later pass.
  std::size_t held_back = 0;
  //! Lassos short of their floor whose corner operations were planned, and those left unplanned
  //! (offered plain only) because the pass's planning budget was spent on shorter ones.
  std::size_t planned = 0, plans_skipped = 0;
  //! Single chords offered where a part's lassos ran dry (counted in `candidates` too).
  std::size_t chords = 0;
  //! Bounding lassos of such parts that the adaptive chord method could straighten into a chord
  //! (offered to the same selection).
  std::size_t straightened = 0;
  //! Of those, the ones pulled (in accepted pulls).
  std::size_t chords_pulled = 0, straightened_pulled = 0;
  //! Two-ring-wide lassos offered (two concentric layers pulled as one stitch, where one of them
  //! cannot keep its floor alone; counted in `feasible`), and those pulled.
  std::size_t bands = 0, bands_pulled = 0;
  //! How the projection compared with the real pulls: quads the pulled lassos were projected to
  //! remove (to compare with `removed`), and pulls that left a quality more than 0.05 below their
  //! projected one (`refused` counts those that fell below the floor).
  std::size_t projected_removed = 0, quality_overestimated = 0;
  std::size_t removed = 0;
  std::size_t edge_swaps = 0, face_opens = 0, templates = 0;
  std::size_t bb_nodes = 0;
  bool bb_optimal = true;
  std::size_t bb_components = 0;
  double projected_min_quality = 0;
  //! The lowest relative floor an accepted pull of the pass had to keep (the lower of
  //! `min_quality` and the worst quality its footprint had before it); `min_quality` when none.
  double lowest_floor = 2;
  double min_quality_before = 0, mean_quality_before = 0;
  double min_quality_after = 0, mean_quality_after = 0;
  double seconds_candidates = 0, seconds_projection = 0, seconds_selection = 0, seconds_pull = 0, seconds_smooth = 0;
  std::size_t journal_mark = 0;  //!< journal position at the start of the pass
  //! Journal positions where each kept edit group of the pass starts, in journal order: one pull
  //! (a lasso or a cluster pulled together, with its corner operations and its own smoothing),
  //! or a smoothing of the pass. A group ends where the next one (or the next pass) starts.
  std::vector<std::size_t> group_marks;
};

//! One connected part of the too-fine region of a size field, as it was before coarsening.
struct PartReport {
  std::size_t quads_before = 0, quads_after = 0;
  std::size_t goal = 0;               //!< quads it would lose at the wanted size
  double median_ratio_before = 0;     //!< median over its quads of own size / wanted size
  double median_ratio_after = 0;      //!< the same over the quads now covering it
};

struct CoarsenReport {
  std::size_t quads_before = 0, quads_after = 0;
  std::size_t region_before = 0, region_after = 0;
  std::size_t goal = 0, tolerance = 0, removed = 0;
  double min_quality = 0;   //!< the quality asked (`CoarsenOptions::min_quality`)
  //! The lowest relative floor a pull of the run had to keep: below `min_quality` where the region
  //! was already worse than that (each pull keeps the lower of the two), else `min_quality`.
  double lowest_floor = 0;
  bool reached = false;
  std::string stop_reason;
  std::vector<PassReport> passes;
  std::vector<std::string> warnings;
  std::vector<PartReport> parts;       //!< size-field coarsening: per part of the too-fine region
  double seconds_size_field = 0;       //!< time spent evaluating the size field
  double seconds = 0;
};

//! Coarsens `region` of the mesh through the journal `j` (which must wrap the mesh). Throws
//! SpecError for an empty region or a goal of zero; an impossible goal gives the best feasible
//! result and a warning in the report saying how far it fell short.
CoarsenReport coarsen(Journal& j, Region region, const CoarsenOptions& options);

//! Convenience: coarsens with a journal of its own (the edits cannot be undone afterwards).
CoarsenReport coarsen(QuadMesh& m, const Region& region, const CoarsenOptions& options);

//! The wanted element size at points: `sizes` gets one value per point. The coarsening core never
//! evaluates a field itself: gmsh/size_field.h builds one from a Gmsh expression, field or view.
using SizeFunction = std::function<void(const std::vector<Vec3>& points, std::vector<double>& sizes)>;

struct SizeFieldOptions {
  SizeFunction size;
  double trigger = 1.5;  //!< a quad is too fine where the wanted size is at least this times its own
};

//! The quads a size field finds too fine (1 per quad index; 0 for deleted quads): the wanted size
//! at the centroid is at least `trigger` times the quad's own size (the square root of its area).
//! The rule coarsen_to_size applies, for pictures and reports of the region it will work on.
//! Throws SpecError when the field gives a value that is not finite and positive.
std::vector<std::uint8_t> too_fine_quads(const QuadMesh& m, const SizeFieldOptions& field);

//! Coarsens where a size field says the mesh is finer than wanted. A quad's own size is the square
//! root of its area; it is *too fine* where the wanted size at its centroid is at least `trigger`
//! times that. The region is the set of too-fine quads, split into connected parts; each part's
//! goal is the number of quads it would lose at the wanted size, the sum over its quads of
//! 1 - (own / wanted)^2. Passes go on until every part is within tolerance of its goal, the sum
//! of what was removed is within tolerance of the sum of the goals, or nothing feasible is left,
//! the field being evaluated again after each pass. Quads that are not too fine
//! at the start are never coarsened (they change only as the smoothing halo of a pull next to
//! them); a quad of the region stays in it, in later passes, while it is finer than wanted at all
//! (the goal counts it to the wanted size, not to wanted / trigger).
//! `options.goal` and `options.ratio` are not used; `options.tolerance_ratio` is.
CoarsenReport coarsen_to_size(Journal& j, const SizeFieldOptions& field, const CoarsenOptions& options);

}  // namespace quadlasso
