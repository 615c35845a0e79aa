#pragma once
//! \file msh_model.h
//! The content of a Gmsh `.msh` file (formats 4.1 and 2.2, ASCII), as plain data.
//!
//! This is what the reader fills and the writer prints; `msh_convert.h` turns it into a
//! QuadMesh and back. It keeps everything a round trip needs: entities with their bounding
//! boxes, bounding entities and physical tags, physical names, node blocks per entity (with
//! parametric coordinates when the file has them) and element blocks per entity and type, in
//! file order; post-processing views; and the sections it does not interpret, as text.

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace quadlasso {

//! Gmsh element type numbers used here.
enum MshElementType : int {
  msh_line = 1,
  msh_triangle = 2,
  msh_quad = 3,
  msh_point = 15,
};

//! Nodes per element for a Gmsh element type; 0 when the type is unknown.
int msh_nodes_per_element(int type);
//! Dimension of a Gmsh element type; -1 when unknown.
int msh_element_dim(int type);
//! A readable name ("3-node triangle") for messages.
std::string msh_element_name(int type);

struct MshPhysicalName {
  int dim = 0;
  int tag = 0;
  std::string name;
};

//! One model entity of the $Entities section (4.1). For 2.2 files the reader derives entities
//! from the elements' elementary tags (bounding boxes from nodes, bounding entities empty).
struct MshEntity {
  int dim = 0;
  int tag = 0;
  //! Points: x, y, z in [0..2] (and [3..5] equal to them). Others: min x, y, z, max x, y, z.
  std::array<double, 6> box{};
  std::vector<int> physicals;  //!< physical tags (may be negative as Gmsh allows)
  std::vector<int> bounding;   //!< signed tags of bounding entities (curves: points; surfaces: curves)
};

//! A node block: the nodes classified on one entity.
struct MshNodeBlock {
  int dim = 0;
  int tag = 0;
  bool parametric = false;
  std::vector<std::size_t> tags;
  std::vector<double> xyz;  //!< 3 per node
  std::vector<double> uvw;  //!< `dim` per node when parametric (points have none)
};

//! An element block: elements of one type on one entity.
struct MshElementBlock {
  int dim = 0;
  int tag = 0;  //!< entity tag
  int type = 0;
  std::vector<std::size_t> tags;
  std::vector<std::size_t> nodes;  //!< msh_nodes_per_element(type) per element
};

//! One periodic correspondence of the $Periodic section: every node of entity (dim, tag) is the
//! image of a node of entity (dim, master) under the affine map. Gmsh writes the points at the
//! ends of periodic curves as periodic entities of their own (msh 4.1 only).
struct MshPeriodic {
  int dim = 0;
  int tag = 0;     //!< the entity whose nodes are images
  int master = 0;  //!< the entity they are images of
  //! The map as Gmsh writes it (16 numbers: a 4 x 4 matrix by rows), or empty when the file gives
  //! none (msh 4.1: a count of 0; msh 2.2: no "Affine" line).
  std::vector<double> affine;
  std::vector<std::size_t> nodes;  //!< pairs, in file order: node of `tag`, its node of `master`
};

//! One post-processing view section: $NodeData, $ElementData or $ElementNodeData.
//!
//! The layout is the same in msh 4.1 and 2.2: string tags, real tags, integer tags, then one line
//! per node or element (`tag value...`; element-node data: `tag nodes-per-element value...`).
//! A view of several time steps is one section per step, each its own MshView. In msh 2.2 an
//! element written once per physical group has one line per copy in an element view; the reader
//! keeps one entry (the copies must carry the same values) and the writer repeats it again.
struct MshView {
  enum class Kind { node_data, element_data, element_node_data };
  Kind kind = Kind::node_data;
  std::vector<std::string> string_tags;  //!< [0] is the view's name; none holds a double quote or line break
  std::vector<double> real_tags;         //!< [0] is the time
  //! [0] time step, [1] components, [2] entries, [3] partition (as in the file). The writer
  //! writes them as they are, except [2], which it sets to the number of lines it writes.
  std::vector<long long> int_tags;
  int components = 1;
  std::vector<std::size_t> tags;         //!< node or element tags, in file order
  std::vector<int> nodes_per_element;    //!< element_node_data only: values per element = components * this
  std::vector<double> values;            //!< all values, in file order
  bool appended = false;                 //!< it followed a second $MeshFormat (written back the same way)
  //! With `appended`: the mesh sections were repeated after that $MeshFormat, as Gmsh appends a
  //! view with PostProcessing.SaveMesh = 1 (its default); the writer repeats the mesh it writes.
  bool appended_mesh = false;

  //! "$NodeData", "$ElementData" or "$ElementNodeData".
  const char* section() const;
  //! The view's name (its first string tag), or "" when it has none.
  std::string name() const { return string_tags.empty() ? std::string() : string_tags.front(); }
};

//! A section quadlasso does not interpret ($InterpolationScheme, $Comments, a section of another
//! program): kept as text and written back where it was, unchanged.
struct MshRawSection {
  std::string name;  //!< the header, e.g. "$Comments"
  std::string body;  //!< every byte between the header and the `$End...` line, as in the file
  //! Where it was. Among the mesh sections (before any view or appended $MeshFormat): `view` is
  //! -1 and `after` names the section it followed ("$MeshFormat", "$Nodes", ...). Otherwise it
  //! came before view number `view` (after that view's appended $MeshFormat and mesh), or after
  //! the last view when `view` is the number of views.
  int view = -1;
  std::string after;
};

struct MshFile {
  int version_major = 4;  //!< 4 (4.1) or 2 (2.2)
  int version_minor = 1;
  std::vector<MshPhysicalName> physical_names;
  std::vector<MshEntity> entities;  //!< points, then curves, surfaces, volumes, in file order
  std::vector<MshNodeBlock> node_blocks;
  std::vector<MshElementBlock> element_blocks;
  std::vector<MshPeriodic> periodic;  //!< the $Periodic section, in file order
  //! Views, in file order.
  std::vector<MshView> views;
  //! Sections kept as text, in file order.
  std::vector<MshRawSection> raw_sections;

  //! 2.2 files only: each element's physical tags as written (an element written once per
  //! group it belongs to is merged back into one element). Entities derived from elementary
  //! tags carry the union of the physicals of their elements in `entities[i].physicals`.
  bool from_msh22() const { return version_major == 2; }

  std::size_t node_count() const;
  std::size_t element_count() const;
  const MshEntity* find_entity(int dim, int tag) const;
};

}  // namespace quadlasso
