#pragma once
//! \file gmsh_model.h
//! The mesh of a Gmsh model in memory, through the Gmsh API, in both directions: read into the
//! file model (MshFile) that io/msh_convert.h makes a document of, and written back in place of
//! the model's mesh. What `quadlasso.coarsen()` in a Python script stands on; C++ programs that
//! mesh with the Gmsh API use it the same way.
//!
//! Reading takes, for every entity of the current model: its bounding box, physical groups and
//! bounding entities (curves: begin point, then end point negated, as Gmsh writes a .msh), the
//! physical names, and per entity its nodes (with their parametric coordinates when the model
//! has them, queried entity by entity: with includeBoundary Gmsh 4.8 returns a parametric vector
//! of inconsistent length) and its elements by type. Curve parameters go into the file model as
//! a parametric node block; the (u, v) of surface nodes are kept on the side, for writing back.
//!
//! Writing replaces the model's mesh: Gmsh 4.8 has no removeElements, so the mesh is cleared
//! and every entity's nodes and elements are added again (the entities, the geometry and the
//! physical groups stay). Curve nodes get the document's curve parameters (a curve the document
//! writes without them gets none, so that the model reads back as the document). Nodes of a
//! surface whose nodes had (u, v) get them again: the model's own for a node that is unchanged
//! (same tag, same coordinates, bit for bit), else Gmsh's parametrization of the surface at the
//! node (`getParametrization`). Everything is checked before the mesh is cleared;
//! if Gmsh fails while the mesh is added, the mesh that was read is put back.

#include <cstddef>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "quadlasso/io/msh_convert.h"

namespace quadlasso {

//! The mesh of a Gmsh model as read.
struct GmshModelMesh {
  std::string model;  //!< the model's name
  std::string name;   //!< how messages name it: "the Gmsh model 'NAME'"
  //! Version 4.1 content: physical names, entities, node blocks (curve blocks parametric when
  //! the model has curve parameters), element blocks per entity and type, in entity order.
  MshFile file;
  //! Per entity with parametric coordinates, node tag -> coordinates and parameters as read.
  struct Parametric {
    std::map<std::size_t, std::pair<std::array<double, 3>, std::array<double, 2>>> nodes;
  };
  std::map<std::pair<int, int>, Parametric> parametric;
  //! Curves of the model with periodic node correspondences (their nodes mirror another curve's).
  std::vector<int> periodic_curves;
};

//! "the Gmsh model 'NAME'" ("the unnamed Gmsh model" for Gmsh's default model).
std::string gmsh_model_name(const std::string& model);

//! Reads the mesh of Gmsh's current model. Needs a live GmshSession (attached or not). Throws
//! GmshError when Gmsh fails, InputError (usage) when another model has the current one's name
//! (Gmsh finds models by name, and the mesh must go back into this one).
GmshModelMesh read_gmsh_model();

//! The document of a mesh read from a model (to_document of its file model, named as the model):
//! throws as to_document does (an element that is not a quad, line or point, no quad).
MshDocument gmsh_model_document(const GmshModelMesh& mesh);

//! Replaces the mesh of the model `before` was read from (made current) by `mesh`'s nodes and
//! elements. Throws InputError when `mesh` has nodes or elements on an entity the model lacks
//! (the model is then untouched), GmshError when Gmsh fails (the mesh of `before` is then put
//! back).
void write_gmsh_model(const MshFile& mesh, const GmshModelMesh& before);

}  // namespace quadlasso
