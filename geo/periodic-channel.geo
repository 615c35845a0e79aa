// Periodic channel cell 3 x 1 with a hole (r = 0.2, centre (1.5, 0.5)): the outlet (x = 3) is
// the inlet (x = 0) translated by 3, so the two carry the same nodes (the $Periodic section).
// Unstructured frontal quads. Scale every size with `lc` (or -clscale / Mesh.MeshSizeFactor).
SetFactory("Built-in");

DefineConstant[ lc = 0.05 ];
L = 3; H = 1;
xc = 1.5; yc = 0.5; r = 0.2;

Point(1) = {0, 0, 0, lc};
Point(2) = {L, 0, 0, lc};
Point(3) = {L, H, 0, lc};
Point(4) = {0, H, 0, lc};
Line(1) = {1, 2};   // bottom wall
Line(2) = {2, 3};   // outlet
Line(3) = {3, 4};   // top wall
Line(4) = {4, 1};   // inlet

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

Periodic Curve {2} = {-4} Translate {L, 0, 0};

Physical Surface("fluid") = {1};
Physical Curve("inlet") = {4};
Physical Curve("outlet") = {2};
Physical Curve("walls") = {1, 3};
Physical Curve("hole") = {5, 6, 7, 8};
