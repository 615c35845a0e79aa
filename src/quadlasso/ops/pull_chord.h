#pragma once
//! \file pull_chord.h
//! Pulling a whole chord (paper, section 2; Borden's hexahedral sheet extraction in 2-D): its
//! quads are removed and the two ends of every edge it crosses are merged. The mesh coarsens
//! along the chord, wherever the chord goes: that is why the adaptive chord method (section 3)
//! first makes a closed chord inside the region.
//!
//! Chords: the pulled chord disappears; every chord that crossed it loses the quads where they
//! crossed (each becomes shorter by one quad per crossing); no other chord changes.

#include <string>

#include "quadlasso/core/geometry.h"
#include "quadlasso/dual/chords.h"
#include "quadlasso/history/journal.h"

namespace quadlasso {

//! Quads to remove and node pairs to join for pulling `chord`.
void chord_pull_joins(const QuadMesh& m, const Chord& chord, std::vector<Quad>& remove,
                      std::vector<std::pair<Node, Node>>& joins);

//! The paired check: false (with the reason) when the pull would merge nodes that geometry keeps
//! apart (two model points, two curves), leave a node without quads, or break validity.
bool is_chord_pull_ok(const QuadMesh& m, const Chord& chord, const Geometry* geometry, std::string* why = nullptr);

//! Pulls the chord in one transaction; returns false and leaves the mesh unchanged when refused.
bool pull_chord(Journal& j, const Chord& chord, const Geometry* geometry, const CommitCheck& check = {},
                std::string* why = nullptr);

}  // namespace quadlasso
