#pragma once
//! \file surface_shape.h
//! The shape of a curved surface as the input mesh gives it: its facets (each quad split into two
//! triangles along its shorter diagonal) with a unit normal at every input node. It is what a
//! curved surface is when no CAD model is given, and what its corners are signed against:
//! - `closest(p)`: the point of the facets closest to p, lifted onto a smooth local fit of them
//!   (Phong tessellation from the node normals, its offset from the facet at most the chordal
//!   error), with the normal there interpolated (barycentrically) from the facet's node normals;
//!   nodes moved without a CAD model are put there, so they never leave the input mesh by more
//!   than its own chordal error, and follow the surface's curvature rather than its facets;
//! - `normal_at(p)`: that interpolated normal.
//! Node normals are the input's vertex normals (area-weighted mean of the normals of the quads
//! around the node, as the mesh is stored: counter-clockwise about them), or the CAD model's
//! normals at the input nodes when one is given (`with_normals`). A shape never changes once built:
//! the mesh shares it between copies (and threads) and edits never touch it.

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "quadlasso/core/vec3.h"

namespace quadlasso {

class QuadMesh;

struct SurfacePoint {
  Vec3 p = Vec3::Zero();  //!< the point on the surface
  Vec3 n = Vec3::UnitZ(); //!< the unit normal there
  bool ok = false;        //!< false when the surface is unknown (p is then the query point)
};

class SurfaceShape {
 public:
  //! The live quads of `surface` in `m`, as stored (finalized: consistently oriented).
  static std::shared_ptr<const SurfaceShape> of_mesh(const QuadMesh& m, int surface);
  //! The same facets with other node normals (one per `points()` entry, unit, oriented as the
  //! mesh: the caller flips them where needed).
  std::shared_ptr<const SurfaceShape> with_normals(std::vector<Vec3> normals) const;

  SurfacePoint closest(const Vec3& p) const;
  Vec3 normal_at(const Vec3& p) const { return closest(p).n; }

  const std::vector<Vec3>& points() const { return pts_; }
  const std::vector<Vec3>& normals() const { return nrm_; }
  std::size_t triangles() const { return tri_.size(); }
  //! An estimate of how far the facets lie from the smooth surface through the nodes: over the
  //! facet edges (diagonals included), the largest sagitta |d . (n_b - n_a)| / 8 of the chord d
  //! between ends with normals n_a, n_b (the second fundamental form along d, over 8).
  double chordal_error() const { return chordal_error_; }

 private:
  void build_grid();
  std::vector<Vec3> pts_, nrm_;
  std::vector<std::array<std::uint32_t, 3>> tri_;
  double chordal_error_ = 0;
  // A uniform grid over the facets' bounding box: the triangles meeting each cell (compressed rows).
  Vec3 lo_ = Vec3::Zero();
  double cell_ = 1;
  std::array<int, 3> dims_{1, 1, 1};
  std::vector<std::uint32_t> cell_start_, cell_tri_;
};

}  // namespace quadlasso
