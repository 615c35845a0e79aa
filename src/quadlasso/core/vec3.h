#pragma once
//! \file vec3.h
//! 3-D points and vectors (Eigen), and the few geometric helpers every layer uses.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace quadlasso {

using Vec3 = Eigen::Vector3d;

//! Signed area of triangle (a, b, c) measured against the unit normal n.
inline double signed_area(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& n) {
  return 0.5 * (b - a).cross(c - a).dot(n);
}

}  // namespace quadlasso
