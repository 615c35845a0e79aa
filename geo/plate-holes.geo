// Rectangular plate 4 x 2 with two circular holes of radius 0.35, one in each half.
// Unstructured frontal quads, slightly finer on the holes.
// Scale every size with `lc` (or -clscale / Mesh.MeshSizeFactor).
SetFactory("Built-in");

DefineConstant[ lc = 0.06 ];   // element size on the plate
lch = lc * 2 / 3;              // element size on the holes
L = 4; H = 2;                  // plate
r = 0.35;                      // holes
x1 = 1.0; y1 = 0.9;            // left hole
x2 = 3.1; y2 = 1.15;           // right hole

Point(1) = {0, 0, 0, lc};
Point(2) = {L, 0, 0, lc};
Point(3) = {L, H, 0, lc};
Point(4) = {0, H, 0, lc};
Line(1) = {1, 2};   // bottom
Line(2) = {2, 3};   // right
Line(3) = {3, 4};   // top
Line(4) = {4, 1};   // left

Point(5) = {x1, y1, 0, lch};
Point(6) = {x1 + r, y1, 0, lch};
Point(7) = {x1, y1 + r, 0, lch};
Point(8) = {x1 - r, y1, 0, lch};
Point(9) = {x1, y1 - r, 0, lch};
Circle(5) = {6, 5, 7};
Circle(6) = {7, 5, 8};
Circle(7) = {8, 5, 9};
Circle(8) = {9, 5, 6};

Point(10) = {x2, y2, 0, lch};
Point(11) = {x2 + r, y2, 0, lch};
Point(12) = {x2, y2 + r, 0, lch};
Point(13) = {x2 - r, y2, 0, lch};
Point(14) = {x2, y2 - r, 0, lch};
Circle(9) = {11, 10, 12};
Circle(10) = {12, 10, 13};
Circle(11) = {13, 10, 14};
Circle(12) = {14, 10, 11};

Curve Loop(1) = {1, 2, 3, 4};
Curve Loop(2) = {5, 6, 7, 8};
Curve Loop(3) = {9, 10, 11, 12};
Plane Surface(1) = {1, 2, 3};

Physical Surface("plate") = {1};
Physical Curve("left") = {4};
Physical Curve("right") = {2};
Physical Curve("holes") = {5, 6, 7, 8, 9, 10, 11, 12};
Physical Curve("edges") = {1, 3};
