#pragma once
// Tiny meshes built in code, for tests that need exact counts.

#include <array>
#include <vector>

#include "quadlasso/core/quad_mesh.h"

namespace quadlasso::test {

//! A structured nx x ny grid of unit-spaced quads in the plane z = 0 (or mapped by `frame`).
//! Node (i, j) has index j*(nx+1)+i and tag index+1; quad (i, j) index j*nx+i and tag index+1.
//! Classified like a Gmsh rectangle: corners are model points 1..4 (counter-clockwise from the
//! origin), sides curves 1..4 (bottom, right, top, left) with line elements, surface 1.
struct Grid {
  int nx = 0, ny = 0;
  QuadMesh mesh;
  Node node(int i, int j) const { return Node(static_cast<std::uint32_t>(j * (nx + 1) + i)); }
  Quad quad(int i, int j) const { return Quad(static_cast<std::uint32_t>(j * nx + i)); }
};

struct Frame {
  Vec3 origin = Vec3::Zero();
  Vec3 ex = Vec3::UnitX();
  Vec3 ey = Vec3::UnitY();
  Vec3 map(double x, double y) const { return origin + x * ex + y * ey; }
};

//! `clockwise` stores the quads clockwise, as a file of a surface with normal -z would.
Grid make_grid(int nx, int ny, const Frame& frame = {}, bool clockwise = false, bool finalize = true);

//! One quad with the given corners (surface 1, tags 1..4, quad tag 1).
QuadMesh make_quad(const std::array<Vec3, 4>& p);

//! An O-grid annulus: n_theta cells round, n_r rings, radii 1..2; surface 1, inner curve 1,
//! outer curve 2 (no model points: closed curves).
QuadMesh make_annulus(int n_theta, int n_r);

//! A bit-exact snapshot of everything a mesh stores, for undo/restore comparisons.
struct Snapshot {
  std::vector<Vec3> pos;
  std::vector<std::size_t> node_tags;
  std::vector<NodeClass> classes;
  std::vector<bool> node_deleted;
  std::vector<HalfEdge> out;
  std::vector<std::array<Node, 4>> corners;
  std::vector<std::array<HalfEdge, 4>> twins;
  std::vector<std::size_t> quad_tags;
  std::vector<int> surfaces;
  std::vector<bool> quad_deleted;
  std::vector<std::array<Node, 2>> lines;
  std::vector<std::size_t> line_tags;
  std::vector<bool> line_deleted;
  std::size_t max_node_tag = 0, max_element_tag = 0;
  bool operator==(const Snapshot& o) const;
};
Snapshot snapshot(const QuadMesh& m);

}  // namespace quadlasso::test
