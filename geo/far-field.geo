// A cylinder of radius 0.5 in a 20 x 10 far-field box, flow in +x.
// Meshed uniformly (the same size everywhere), so most of the far field is finer than needed:
// the typical case for coarsening away from the body. Unstructured frontal quads.
// Scale every size with `lc` (or -clscale / Mesh.MeshSizeFactor).
SetFactory("Built-in");

DefineConstant[ lc = 0.19 ];   // element size everywhere
L = 20; H = 10;                // box
xc = 6; yc = 5; r = 0.5;       // cylinder

Point(1) = {0, 0, 0, lc};
Point(2) = {L, 0, 0, lc};
Point(3) = {L, H, 0, lc};
Point(4) = {0, H, 0, lc};
Line(1) = {1, 2};   // lower side
Line(2) = {2, 3};   // outflow
Line(3) = {3, 4};   // upper side
Line(4) = {4, 1};   // inflow

Point(5) = {xc, yc, 0, lc};
Point(6) = {xc + r, yc, 0, lc};
Point(7) = {xc, yc + r, 0, lc};
Point(8) = {xc - r, yc, 0, lc};
Point(9) = {xc, yc - r, 0, lc};
Circle(5) = {6, 5, 7};
Circle(6) = {7, 5, 8};
Circle(7) = {8, 5, 9};
Circle(8) = {9, 5, 6};

Curve Loop(1) = {1, 2, 3, 4};
Curve Loop(2) = {5, 6, 7, 8};
Plane Surface(1) = {1, 2};

Physical Surface("air") = {1};
Physical Curve("body") = {5, 6, 7, 8};
Physical Curve("inflow") = {4};
Physical Curve("outflow") = {2};
Physical Curve("sides") = {1, 3};
