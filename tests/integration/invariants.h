#pragma once
// The invariants of DESIGN.md, checked between a mesh and its coarsened version.

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "quadlasso/io/msh_convert.h"

namespace quadlasso::test {

struct InvariantReport {
  std::vector<std::string> failures;
  bool ok() const { return failures.empty(); }
  std::string text() const;
};

struct InvariantOptions {
  //! Relative tolerance on the total area (exact for straight boundaries; curved boundaries lose a
  //! little area when boundary nodes merge along them).
  double area_tolerance = 1e-9;
  //! Allow interior nodes of valence 6 or more only where the input had them already.
  bool no_new_high_valence = true;
  //! How far a curve node may lie from the input's polyline of its curve; 0: 1e-9 times the
  //! model's size. Runs with exact geometry slide nodes along the exact curve, off the polyline by
  //! up to the polyline's chordal error.
  double curve_tolerance = 0;
};

//! Invariants 1 (valid), 2 (local), 3 (geometry) of DESIGN.md. `region_tags`: Gmsh tags of the
//! input quads that were allowed to change; every input quad that shares no node with them must be
//! in the output unchanged (tag, corner node tags, coordinates bit for bit).
InvariantReport check_invariants(const MshDocument& before, const MshDocument& after,
                                 const std::set<std::size_t>& region_tags, const InvariantOptions& opt = {});

//! The Gmsh tags of every quad of a document (a run that may change any of them).
std::set<std::size_t> all_quad_tags(const MshDocument& doc);

//! The Gmsh tags of the quads a region specification selects in a document.
std::set<std::size_t> region_tags(const MshDocument& doc, const std::string& spec);

}  // namespace quadlasso::test
