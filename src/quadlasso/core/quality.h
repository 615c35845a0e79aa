#pragma once
//! \file quality.h
//! Quad quality metrics as the Verdict library defines them (scaled Jacobian, shape, condition,
//! minimum and maximum angle, aspect ratio), with one deliberate difference: corner areas are
//! signed against the *surface* normal, not the quad's own centre normal. Verdict's own formula
//! reports a clockwise (inverted) square as perfect; here it scores -1. On a planar surface that
//! is the plane's normal; on a curved one, each corner is signed against the surface's normal at
//! that corner (QuadMesh::normal_at: the CAD normal when the mesh was given one, the input's
//! vertex normal otherwise), so a quad folded over on a cylinder or sphere scores negative too.

#include <array>
#include <cstddef>
#include <map>

#include "quadlasso/core/handles.h"
#include "quadlasso/core/vec3.h"

namespace quadlasso {

class QuadMesh;

struct QuadQuality {
  double scaled_jacobian = 0;  //!< min over corners of sin(angle), signed; [-1, 1], 1 for a square
  double shape = 0;            //!< Verdict shape, [0, 1]; 0 when any corner is not positive
  double condition = 0;        //!< Verdict condition, [1, inf); huge when a corner is not positive
  double min_angle_deg = 0;    //!< smallest interior angle
  double max_angle_deg = 0;    //!< largest interior angle (360 - angle when a corner is inverted)
  double aspect_ratio = 0;     //!< Verdict aspect ratio, 1 for a square
  double area = 0;             //!< signed area (mean of the four signed corner areas)
};

//! All metrics of a quad with corners p (counter-clockwise about n) and unit surface normal n.
QuadQuality quad_quality(const std::array<Vec3, 4>& p, const Vec3& n);
//! Only the signed scaled Jacobian (the hot path of projection and smoothing).
double scaled_jacobian(const std::array<Vec3, 4>& p, const Vec3& n);
//! The signed scaled Jacobian of corner i of the quad.
double corner_scaled_jacobian(const std::array<Vec3, 4>& p, const Vec3& n, int i);

//! The same with a unit normal per corner (corner i signed against n[i]).
QuadQuality quad_quality(const std::array<Vec3, 4>& p, const std::array<Vec3, 4>& n);
double scaled_jacobian(const std::array<Vec3, 4>& p, const std::array<Vec3, 4>& n);

//! The normals the corners of a quad of `surface` with corners p are signed against: the plane's
//! normal four times, or the curved surface's normal at each corner.
std::array<Vec3, 4> corner_normals(const QuadMesh& m, int surface, const std::array<Vec3, 4>& p);
//! The signed scaled Jacobian of corner i of a quad of `surface` with corners p (against the
//! surface's normal at p[i]).
double corner_scaled_jacobian(const QuadMesh& m, int surface, const std::array<Vec3, 4>& p, int i);
//! The signed scaled Jacobian of a quad of `surface` with corners p, which need not be in the mesh
//! (projected quads, smoothing candidates).
double scaled_jacobian(const QuadMesh& m, int surface, const std::array<Vec3, 4>& p);

double scaled_jacobian(const QuadMesh& m, Quad q);
QuadQuality quad_quality(const QuadMesh& m, Quad q);

//! Whole-mesh statistics, as `quadlasso quality` prints them.
struct QualitySummary {
  std::size_t quads = 0;
  std::size_t nodes = 0;
  double min_scaled_jacobian = 0, mean_scaled_jacobian = 0;
  std::size_t inverted = 0;  //!< quads with a corner whose signed Jacobian is not positive
  double min_shape = 0, mean_shape = 0;
  double max_condition = 0;
  double min_angle_deg = 0, max_angle_deg = 0;
  double max_aspect_ratio = 0;
  double area = 0;                      //!< total signed area
  std::map<int, std::size_t> valence;   //!< interior node valence -> count
  std::array<std::size_t, 10> sj_histogram{};  //!< scaled Jacobian in [k/10, (k+1)/10), <0 in bin 0
};

QualitySummary summarize_quality(const QuadMesh& m);

}  // namespace quadlasso
