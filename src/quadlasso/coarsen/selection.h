#pragma once
//! \file selection.h
//! Section 4.3 of the paper: choosing which lassos to pull together, by branch and bound.
//!
//! A set of candidate lassos is *feasible* when it removes no more than goal + tolerance quads,
//! every lasso's projected quality is at least min_quality, and no two of its lassos conflict
//! (run parallel and adjacent, or share quads other than a crossing). Among feasible sets, the
//! best one:
//!   1. reaches the goal (removes at least goal - tolerance quads), if any feasible set does;
//!   2. then has the highest projected minimum quality (the minimum over its lassos);
//!   3. if no feasible set reaches the goal, removes the most quads (ties: higher minimum quality).
//! Remaining ties are broken deterministically (the result depends only on the problem and the
//! node budget).
//!
//! Details of the ranking, shared by both functions:
//!   - The empty set's minimum quality counts as +infinity (it is reported as 0), so when
//!     goal <= tolerance nothing is pulled: removing nothing is already within tolerance.
//!   - A lasso that removes no quads can never improve a set, and select_lassos never chooses one.
//!   - A pair (i, i) in `conflicts` marks a lasso that runs alongside itself: it is never chosen.
//!   - A conflict naming an index outside `candidates` throws std::invalid_argument.

#include <atomic>
#include <cstddef>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "quadlasso/core/adjacency.h"

namespace quadlasso {

struct LassoCandidate {
  std::size_t removed = 0;  //!< quads the lasso's pull removes (net, after its corner operations)
  double quality = 0;       //!< projected minimum scaled Jacobian after the pull
};

struct SelectionProblem {
  std::vector<LassoCandidate> candidates;
  std::vector<std::pair<int, int>> conflicts;  //!< index pairs that cannot be pulled together
  std::size_t goal = 0;
  std::size_t tolerance = 0;
  double min_quality = 0.3;
};

struct SelectionOptions {
  //! Search-tree nodes, over all sub-searches, before settling for the best set found so far.
  //! Conflict graphs like those of concentric and small lassos take hundreds of nodes; random
  //! ones of 400 lassos with 4 conflicts each on average take about 10^4 (a few 10^5 at worst);
  //! denser ones can use the whole budget, which takes tens of seconds.
  std::size_t max_nodes = 2'000'000;
  //! Work, over all sub-searches, before settling likewise: each search-tree node counts the
  //! lassos it looks at (what remains of its part of the conflict graph), which is what a node
  //! costs. Bounds the time on large dense problems, where one node may look at thousands.
  std::size_t max_work = std::numeric_limits<std::size_t>::max();
  //! And at most this much work per candidate (but at least `min_work`): a small problem gets a
  //! budget of its size, so that the time per candidate stays bounded on small hard problems
  //! (meshes of nearly flat quads make a few hundred candidates with dense conflicts).
  std::size_t max_work_per_candidate = std::numeric_limits<std::size_t>::max();
  std::size_t min_work = 5'000;
  //! When set and it turns true, the search stops as soon as it can and the result means
  //! nothing (for a selection made ahead of knowing whether it will be needed).
  const std::atomic<bool>* cancel = nullptr;
  //! When set: per candidate, the quads to count it for in place of its `removed` (the same
  //! problem weighed otherwise, without a copy of its conflicts; select_lassos only).
  const std::vector<std::size_t>* counts = nullptr;
  //! When set: the problem's conflict graph over all its candidates (conflict_graph), shared by
  //! selections of one problem made at once instead of each building its own. Used when every
  //! candidate can be chosen; otherwise the selection builds the graph of those that can.
  std::shared_ptr<const Adjacency> graph = nullptr;
};

struct Selection {
  std::vector<int> chosen;   //!< sorted candidate indices
  std::size_t removed = 0;   //!< sum of `removed` over the chosen lassos
  double min_quality = 0;    //!< minimum `quality` over the chosen lassos (0 when none)
  bool reaches_goal = false;
  std::size_t nodes_explored = 0;  //!< search-tree nodes visited, over all sub-searches
  //! True: no value of (reaches_goal, min_quality, and removed when the goal is not reached)
  //! is better over all feasible sets. False when the node budget stopped a search early; the
  //! set is still feasible, the best one found.
  bool optimal = true;
  //! Connected components of the conflict graph among the usable lassos (quality >= min_quality,
  //! 0 < removed <= goal + tolerance, not conflicting with themselves).
  std::size_t components = 0;
};

//! The conflict graph of `problem` over all its candidates, for SelectionOptions::graph (pairs
//! (i, i) are left out: such a candidate cannot be chosen, and a selection then builds its own).
std::shared_ptr<const Adjacency> conflict_graph(const SelectionProblem& problem);

//! Branch and bound: independent parts of the conflict graph are searched separately, bounds
//! prune branches that cannot beat the best set found so far, and the node budget keeps it fast.
//!
//! The best minimum quality is found by binary search over the candidates' qualities, each step
//! asking whether the lassos at least that good hold an independent set whose total lies in
//! [goal - tolerance, goal + tolerance]; each question is answered by maximum-weight independent
//! sets of the conflict graph's components (branch and reduce), a subset sum over the components
//! and, when those do not settle it, a branch and bound over all lassos for a total in the window.
//! Among sets of equal value it prefers totals near the goal, without guaranteeing the nearest.
Selection select_lassos(const SelectionProblem& problem, const SelectionOptions& options = {});

//! Every subset, for checking select_lassos on small problems (at most 24 candidates, else
//! std::invalid_argument). Ties go to the lexicographically smallest sorted index list;
//! nodes_explored is the number of subsets, 2^n.
Selection select_lassos_exhaustive(const SelectionProblem& problem);

}  // namespace quadlasso
