#pragma once
//! \file msh_model.h
//! The content of a Gmsh `.msh` file (formats 4.1 and 2.2, ASCII), as plain data.
//!
//! This is what the reader fills and the writer prints; `msh_convert.h` turns it into a
//! QuadMesh and back. It keeps everything a round trip needs: entities with their bounding
//! boxes, bounding entities and physical tags, physical names, node blocks per entity (with
//! parametric coordinates when the file has them) and element blocks per entity and type, in
//! file order.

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

//! A post-processing view with one real value per element, written as an `$ElementData`
//! section after `$Elements` so that Gmsh shows it over the mesh (e.g. a quality map). In msh
//! 2.2 an element written once per physical group gets its value on each of its lines.
struct MshElementData {
  std::string name;                //!< the view's name (string tag); no double quote, no line break
  double time = 0;                 //!< the real tag
  int time_step = 0;               //!< the first integer tag
  std::vector<std::size_t> tags;   //!< element tags, each an element of `element_blocks`
  std::vector<double> values;      //!< one per tag (one component)
};

struct MshFile {
  int version_major = 4;  //!< 4 (4.1) or 2 (2.2)
  int version_minor = 1;
  std::vector<MshPhysicalName> physical_names;
  std::vector<MshEntity> entities;  //!< points, then curves, surfaces, volumes, in file order
  std::vector<MshNodeBlock> node_blocks;
  std::vector<MshElementBlock> element_blocks;
  //! Names of sections that were skipped because they are not mesh data (e.g. "$NodeData").
  std::vector<std::string> skipped_sections;
  //! Views the writer appends (the reader never fills this: it skips `$ElementData` and lists it
  //! in `skipped_sections`).
  std::vector<MshElementData> element_data;

  //! 2.2 files only: each element's physical tags as written (an element written once per
  //! group it belongs to is merged back into one element). Entities derived from elementary
  //! tags carry the union of the physicals of their elements in `entities[i].physicals`.
  bool from_msh22() const { return version_major == 2; }

  std::size_t node_count() const;
  std::size_t element_count() const;
  const MshEntity* find_entity(int dim, int tag) const;
};

}  // namespace quadlasso
