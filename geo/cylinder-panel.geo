// A curved shell panel: a quarter of the lateral face of a cylinder of radius 1 about the z axis,
// 2 long (x^2 + y^2 = 1, x >= 0, y >= 0, 0 <= z <= 2). The OpenCASCADE primitive gives the exact
// cylinder (a filling through four curves would be a B-spline near it, not on it). Gmsh refuses
// full-quad recombination on this periodic face: `quadlasso mesh` takes the per-surface fallback.
// Scale every size with `lc` (or -clscale / Mesh.MeshSizeFactor).
SetFactory("OpenCASCADE");

DefineConstant[ lc = 0.12 ];    // element size asked for (all-quad subdivision halves it)

Cylinder(1) = {0, 0, 0, 0, 0, 2, 1, Pi/2};
Delete { Volume{1}; }
Delete { Surface{2, 3, 4, 5}; }  // the two quarter disks and the two flat sides
Delete { Curve{5:9}; }           // and their edges that do not bound the panel
Delete { Point{5, 6}; }
MeshSize{ PointsOf{ Surface{1}; } } = lc;

Physical Surface("panel") = {1};
Physical Curve("straight") = {2, 4};  // the two generating lines (x = 0, y = 1 and x = 1, y = 0)
Physical Curve("arcs") = {1, 3};      // the two quarter circles (z = 2 and z = 0)
