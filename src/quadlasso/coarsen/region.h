#pragma once
//! \file region.h
//! The region: the set of quads that coarsening may change.

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "quadlasso/core/quad_mesh.h"

namespace quadlasso {

//! One flag per quad index (1 = in the region).
struct Region {
  std::vector<std::uint8_t> in;
  std::size_t count() const;
  bool contains(Quad q) const { return q.idx() < in.size() && in[q.idx()] != 0; }
};

//! What a region specification may refer to besides the mesh: physical groups by name and tag.
struct RegionContext {
  std::map<std::string, int> physical_by_name;     //!< name -> physical tag (surfaces)
  std::map<int, std::vector<int>> physical_surfaces;  //!< physical tag -> surface entities
};

//! Parses and evaluates a region specification:
//!   `box:x0,y0,x1,y1`  quads whose centroid has x0 <= x <= x1 and y0 <= y <= y1;
//!   `box:x0,y0,z0,x1,y1,z1` the same in three coordinates (3-D shells);
//!   `disk:cx,cy,r`     quads whose centroid is within r of (cx, cy) in x and y;
//!   `ball:cx,cy,cz,r`  quads whose centroid is within r of (cx, cy, cz);
//!   `physical:NAME_OR_TAG` quads of the surfaces in a physical group (dimension 2);
//!   `surface:TAG`      quads of one surface entity;
//!   `elements:FILE`    quads whose element tags are listed in FILE (one a line, # comments).
//! Several specifications joined by `+` are united. Throws SpecError when the specification is
//! malformed, names nothing known, or selects no quad (the message says which).
Region parse_region(const std::string& spec, const QuadMesh& m, const RegionContext& context = {});

}  // namespace quadlasso
