// Rectangular plate 4 x 2 with an off-centre circular hole of radius 0.4.
// Unstructured frontal quads, slightly finer on the hole.
// Scale every size with `lc` (or -clscale / Mesh.MeshSizeFactor).
SetFactory("Built-in");

DefineConstant[ lc = 0.06 ];   // element size on the plate
lch = lc * 2 / 3;              // element size on the hole
L = 4; H = 2;     // plate
xc = 1.3; yc = 1.1; r = 0.4;   // hole

Point(1) = {0, 0, 0, lc};
Point(2) = {L, 0, 0, lc};
Point(3) = {L, H, 0, lc};
Point(4) = {0, H, 0, lc};
Line(1) = {1, 2};   // bottom
Line(2) = {2, 3};   // right
Line(3) = {3, 4};   // top
Line(4) = {4, 1};   // left

Point(5) = {xc, yc, 0, lch};
Point(6) = {xc + r, yc, 0, lch};
Point(7) = {xc, yc + r, 0, lch};
Point(8) = {xc - r, yc, 0, lch};
Point(9) = {xc, yc - r, 0, lch};
Circle(5) = {6, 5, 7};
Circle(6) = {7, 5, 8};
Circle(7) = {8, 5, 9};
Circle(8) = {9, 5, 6};

Curve Loop(1) = {1, 2, 3, 4};
Curve Loop(2) = {5, 6, 7, 8};
Plane Surface(1) = {1, 2};

Physical Surface("plate") = {1};
Physical Curve("left") = {4};
Physical Curve("right") = {2};
Physical Curve("hole") = {5, 6, 7, 8};
Physical Curve("edges") = {1, 3};
