#pragma once
//! \file validity.h
//! Invariant 1 of DESIGN.md, checked and reported: what is wrong and where (Gmsh tags).

#include <cstddef>
#include <string>
#include <vector>

#include "quadlasso/core/quad_mesh.h"

namespace quadlasso {

struct Problem {
  enum class Kind {
    degenerate_quad,      //!< a quad repeats a node or has no area
    duplicate_quad,       //!< two quads on the same four nodes
    nonmanifold_edge,     //!< an edge used by more than two quads
    nonmanifold_node,     //!< the quads around a node form more than one fan
    orientation,          //!< neighbouring quads of a surface disagree on orientation
    inverted_quad,        //!< a corner's signed Jacobian against the surface normal is not positive
    interior_valence_2,   //!< an interior node shared by only two quads (a doublet)
    line_not_edge,        //!< a line element that is not an edge of the quad mesh
    duplicate_line,       //!< two line elements on the same edge
    line_gap,             //!< a boundary edge on a curve with line elements but without one
    no_quads,             //!< nothing to work on
  };
  Kind kind;
  std::vector<std::size_t> element_tags;
  std::vector<std::size_t> node_tags;
  std::string message;
};

const char* to_string(Problem::Kind k);

struct ValidityOptions {
  bool allow_doublets = false;   //!< accept interior nodes of valence 2 (a transient state)
  std::size_t max_listed = 20;   //!< per kind, how many problems are listed in full
};

struct ValidityReport {
  std::vector<Problem> problems;
  std::size_t total = 0;  //!< problems found, including those not listed
  bool ok() const { return total == 0; }
  //! One line per listed problem, plus a count of the rest.
  std::string to_text() const;
  //! The first problem, on one line (for error messages).
  std::string first_line() const;
};

//! Checks every part of invariant 1. `build` are the problems finalize() returned.
ValidityReport check_validity(const QuadMesh& m, const std::vector<BuildProblem>& build = {},
                              const ValidityOptions& opt = {});

}  // namespace quadlasso
