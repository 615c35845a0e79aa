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
//!
//! Views and the sections quadlasso does not interpret are carried through: a view is written
//! back as it was read while the mesh under it is unchanged (every node it names at the same
//! coordinates, every element it names with the same nodes), and left out, with a one-line
//! reason, once coarsening has changed that part of the mesh. Raw sections ($Comments,
//! $InterpolationScheme, sections of other programs) are always written back.

#include <functional>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "quadlasso/core/quad_mesh.h"
#include "quadlasso/io/msh_model.h"

namespace quadlasso {

//! What a view was read over: the mesh under it, to tell whether that is still the same when the
//! view is written.
struct MshViewBasis {
  bool known = false;                      //!< false: no record (a view made in code): only the tags are checked
  std::vector<double> node_xyz;            //!< node views: 3 coordinates per tag of the view
  std::vector<std::size_t> element_nodes;  //!< element views: the node tags of each element, in file order
};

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
  //! Nodes that reading put on an embedded curve when it split line elements Gmsh's subdivision
  //! left whole (core/classify.h, split_lines_along_quad_edges): they lie where Gmsh put them,
  //! possibly off the curve; `place_on_curves` with the model's geometry puts them on it.
  std::vector<Node> nodes_put_on_curves;
  std::string source;  //!< the file it was read from, for messages
  //! The file's views, in file order, and what each was read over (`view_basis[i]` for
  //! `views[i]`; a view without an entry is checked by its tags only).
  std::vector<MshView> views;
  std::vector<MshViewBasis> view_basis;
  //! The file's sections kept as text, in file order (MshRawSection::view counts in `views`).
  std::vector<MshRawSection> raw_sections;
};

//! Builds the document. Line elements that are not quad edges but run along a chain of them are
//! split along it, with a note in `warnings`. Throws TopologyError (invalid_mesh) when the file is not an all-quad
//! surface mesh: the message counts the other elements and says how to make an all-quad mesh.
MshDocument to_document(MshFile file, const std::string& source);

//! The file content of a document (for writing). Views whose mesh has changed are left out; when
//! `left_out` is given, a one-line reason for each is appended to it. Without
//! `with_pass_through`, no view and no raw section is written (the mesh alone, as fingerprints
//! of the coarsening log see it).
MshFile to_msh(const MshDocument& doc, std::vector<std::string>* left_out = nullptr, bool with_pass_through = true);

//! The reasons to_msh would leave views out, one line each (empty when every view is written).
std::vector<std::string> views_left_out(const MshDocument& doc);

//! read_msh + to_document.
MshDocument read_document(const std::string& path);

//! to_msh + write_msh, in format 4.1 (`version_major` 4) or 2.2 (2).
void write_document(const std::string& path, const MshDocument& doc, int version_major = 4);
std::string format_document(const MshDocument& doc, int version_major = 4, bool with_pass_through = true);
//! The text of format_document handed to `sink` piece by piece (stream_msh).
void stream_document(const MshDocument& doc, const std::function<void(std::string_view)>& sink, int version_major = 4,
                     bool with_pass_through = true);

}  // namespace quadlasso
