#pragma once
// Meshes the micro-benchmarks run on: structured N x N grids of the unit square built in code, and
// frontal (unstructured) meshes of geo/plate-hole.geo made by Gmsh at growing sizes. Both come
// with the region the end-to-end benchmark coarsens: the right half of the domain.

#include <cstdint>
#include <string>
#include <vector>

#include "quadlasso/coarsen/lasso.h"
#include "quadlasso/coarsen/region.h"
#include "quadlasso/core/quad_mesh.h"

namespace quadlasso::bench {

//! The unit square as n x n quads, classified like a Gmsh rectangle: corners are model points 1..4
//! (counter-clockwise from the origin), sides curves 1..4 (bottom, right, top, left) with line
//! elements, surface 1. Node (i, j) has index j*(n+1)+i; quad (i, j) index j*n+i.
QuadMesh structured_square(int n);

//! geo/plate-hole.geo (a 4 x 2 plate with a hole) meshed by Gmsh with frontal quads at
//! `Mesh.MeshSizeFactor` = size_factor, read back into a mesh. Meshed once per process and
//! size factor (Gmsh runs in a child process, as `quadlasso mesh` runs it).
const QuadMesh& frontal_plate(double size_factor);

//! structured_square(n), made once per process and n.
const QuadMesh& square(int n);

//! The frontal sizes the benchmarks use, by index 0, 1, 2: size factors 1, 0.5, 0.25
//! (about 2.6k, 10k and 42k quads).
double frontal_size_factor(int index);

//! The mesh of a benchmark argument: square(arg) when `frontal` is false, else
//! frontal_plate(frontal_size_factor(arg)).
const QuadMesh& mesh_for(bool frontal, long arg);

//! Quads whose centroid has x >= x_min: the right half of the square (x_min = 0.5) or of the
//! plate (x_min = 2).
Region right_of(const QuadMesh& m, double x_min);

//! The right half of a mesh made by structured_square (x >= 0.5) or frontal_plate (x >= 2),
//! told apart by their extent.
Region right_half(const QuadMesh& m);

//! candidate_lassos(m, region) with default options.
std::vector<Lasso> candidates(const QuadMesh& m, const Region& region);

//! Quads in the region's lassos, summed.
std::size_t total_quads(const std::vector<Lasso>& lassos);

}  // namespace quadlasso::bench
