#pragma once
//! \file msh_convert.h
//! Between a Gmsh file (MshFile) and the working mesh (QuadMesh).
//!
//! An MshDocument is a QuadMesh plus everything of the file that coarsening does not change but
//! the output must carry: entities, physical groups and names, point elements, the order of the
//! element blocks and which entities had parametric coordinates. Writing a document that was
//! read and not changed reproduces the file's content exactly: the same entities, physical
//! groups, node and element tags, coordinates (bit for bit) and element-saving policy (only the
//! elements the input had are written). Within an entity, nodes and elements are written in
//! increasing tag order, as Gmsh writes them.

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "quadlasso/core/quad_mesh.h"
#include "quadlasso/io/msh_model.h"

namespace quadlasso {

struct MshDocument {
  //! The file's header: format, physical names, entities (node and element blocks emptied).
  MshFile header;
  //! Element blocks kept as they are (point elements on model points).
  std::vector<MshElementBlock> verbatim_blocks;
  //! (dim, entity, type) of the input's element blocks, in file order.
  std::vector<std::array<int, 3>> block_order;
  //! Entities whose node block had parametric coordinates.
  std::set<std::pair<int, int>> parametric_entities;
  QuadMesh mesh;
  std::vector<BuildProblem> build_problems;
  std::vector<std::string> warnings;
  std::string source;  //!< the file it was read from, for messages
};

//! Builds the document. Throws TopologyError (invalid_mesh) when the file is not an all-quad
//! surface mesh: the message counts the other elements and says how to make an all-quad mesh.
MshDocument to_document(MshFile file, const std::string& source);

//! The file content of a document (for writing).
MshFile to_msh(const MshDocument& doc);

//! read_msh + to_document.
MshDocument read_document(const std::string& path);

//! to_msh + write_msh, in format 4.1 (`version_major` 4) or 2.2 (2).
void write_document(const std::string& path, const MshDocument& doc, int version_major = 4);
std::string format_document(const MshDocument& doc, int version_major = 4);

}  // namespace quadlasso
