// L-shaped bracket: a 2 x 1 leg and a 1 x 2 leg, two surfaces sharing one curve.
// Unstructured frontal quads, graded towards the re-entrant corner. The two curve loops run opposite ways on purpose:
// surface 1 is counter-clockwise (normal +z), surface 2 clockwise (normal -z).
// Scale every size with `lc` (or -clscale / Mesh.MeshSizeFactor).
SetFactory("Built-in");

DefineConstant[ lc = 0.05 ];   // element size away from the inner corner
lci = lc / 2;                  // element size at the re-entrant (inner) corner

Point(1) = {0, 0, 0, lc};
Point(2) = {2, 0, 0, lc};
Point(3) = {2, 1, 0, lc};
Point(4) = {1, 1, 0, lci};   // re-entrant corner
Point(5) = {0, 1, 0, lc};
Point(6) = {1, 3, 0, lc};
Point(7) = {0, 3, 0, lc};

Line(1) = {1, 2};   // bottom of the horizontal leg
Line(2) = {2, 3};   // right end of the horizontal leg (load)
Line(3) = {3, 4};   // top of the horizontal leg
Line(4) = {5, 4};   // shared curve between the legs
Line(5) = {5, 1};   // left side, lower part
Line(6) = {4, 6};   // right side of the vertical leg
Line(7) = {6, 7};   // top end of the vertical leg (fixed)
Line(8) = {7, 5};   // left side, upper part

// Horizontal leg, counter-clockwise: 1 -> 2 -> 3 -> 4 -> 5 -> 1.
Curve Loop(1) = {1, 2, 3, -4, 5};
Plane Surface(1) = {1};
// Vertical leg, clockwise: 5 -> 7 -> 6 -> 4 -> 5.
Curve Loop(2) = {-8, -7, -6, -4};
Plane Surface(2) = {2};

Physical Surface("bracket") = {1, 2};
Physical Curve("fixed") = {7};
Physical Curve("load") = {2};
