#pragma once
//! \file geometry.h
//! What the algorithm needs to know about the model's geometry, behind a small interface: the
//! coarsening core never includes gmsh.h. `gmsh/` implements it exactly from a .geo model; the
//! polyline fallback here uses the input mesh's own curve edges, so nodes that slide along a curve
//! stay on the curve as the input mesh discretised it.

#include <limits>
#include <map>
#include <vector>

#include "quadlasso/core/quad_mesh.h"

namespace quadlasso {

struct CurvePoint {
  Vec3 p = Vec3::Zero();
  double u = std::numeric_limits<double>::quiet_NaN();  //!< the curve's parameter at p
};

class Geometry {
 public:
  virtual ~Geometry() = default;
  //! The point of model curve `curve` closest to p. Returns p itself (u NaN) when the curve is
  //! unknown.
  virtual CurvePoint project_to_curve(int curve, const Vec3& p) const = 0;
  //! Whether parameters returned by project_to_curve are the model's own (written to files).
  virtual bool exact() const = 0;
  //! Whether the curve is a straight segment. Nodes of a straight curve may merge along it and the
  //! mesh keeps its area exactly; on a curved one a merge would cut a corner off the boundary.
  virtual bool straight(int curve) const = 0;
  //! The point of model surface `surface` closest to p and the surface's unit normal there (in the
  //! model's orientation, which need not be the mesh's). `ok` is false when the geometry does not
  //! know the surface exactly: the mesh's own shape of the surface serves then (the default).
  virtual SurfacePoint project_to_surface(int surface, const Vec3& p) const {
    (void)surface;
    SurfacePoint s;
    s.p = p;
    return s;
  }
};

//! Where a node of `surface` that is to go to p goes: on a planar surface p itself; on a curved
//! one the closest point of the exact surface when `g` knows it, else of the mesh's shape of it
//! (the input facets). The normal is the mesh's orientation of the surface there.
SurfacePoint place_on_surface(const QuadMesh& m, const Geometry* g, int surface, const Vec3& p);

//! Gives every curved surface of `m` the exact normals of `g` at the nodes of its shape (turned to
//! the mesh's orientation), so that corners are signed against the model's normal. Surfaces `g`
//! does not know keep the input's vertex normals.
void use_geometry_normals(QuadMesh& m, const Geometry& g);

//! Curves as the polylines of the input mesh: each curve's line elements, and the boundary or
//! interface edges whose nodes lie on it. It knows no parametrisation: projected points carry
//! no parameter (u is NaN), so moved curve nodes are written without one.
class PolylineGeometry : public Geometry {
 public:
  explicit PolylineGeometry(const QuadMesh& m);
  CurvePoint project_to_curve(int curve, const Vec3& p) const override;
  bool exact() const override { return false; }
  bool straight(int curve) const override;
  //! Segments known for a curve (for tests).
  std::size_t segments(int curve) const;

 private:
  struct Segment {
    Vec3 a, b;
  };
  std::map<int, std::vector<Segment>> curves_;
  std::map<int, bool> straight_;
};

}  // namespace quadlasso
