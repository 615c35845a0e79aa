// A 2 x 1 plate with a circular hole of radius 0.25, in a plane that is not parallel to
// z = 0: built in the xy plane, then rotated 30 degrees about the x axis and 20 degrees
// about the y axis (both through the origin). Unstructured frontal quads.
// Scale every size with `lc` (or -clscale / Mesh.MeshSizeFactor).
SetFactory("Built-in");

DefineConstant[ lc = 0.045 ];   // element size everywhere
L = 2; H = 1;                   // plate
xc = 0.7; yc = 0.55; r = 0.25;  // hole

Point(1) = {0, 0, 0, lc};
Point(2) = {L, 0, 0, lc};
Point(3) = {L, H, 0, lc};
Point(4) = {0, H, 0, lc};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};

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

Rotate {{1, 0, 0}, {0, 0, 0}, 30 * Pi / 180} { Surface{1}; Point{5}; }
Rotate {{0, 1, 0}, {0, 0, 0}, 20 * Pi / 180} { Surface{1}; Point{5}; }

Physical Surface("tilted") = {1};
Physical Curve("rim") = {5, 6, 7, 8};   // the rim of the hole
