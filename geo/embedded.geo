// Square 2 x 2 with a spline drawn inside it (a crack path or a material interface) and three
// points inside it (probe or load points): Curve{..} In Surface and Point{..} In Surface.
// Unstructured frontal quads. Scale every size with `lc` (or -clscale / Mesh.MeshSizeFactor).
SetFactory("Built-in");

DefineConstant[ lc = 0.06 ];
L = 2;

Point(1) = {0, 0, 0, lc};
Point(2) = {L, 0, 0, lc};
Point(3) = {L, L, 0, lc};
Point(4) = {0, L, 0, lc};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};

// The embedded spline, from (0.3, 0.6) to (1.7, 1.4).
Point(5) = {0.3, 0.6, 0, lc};
Point(6) = {0.7, 1.2, 0, lc};
Point(7) = {1.2, 0.7, 0, lc};
Point(8) = {1.7, 1.4, 0, lc};
Spline(5) = {5, 6, 7, 8};
Curve{5} In Surface{1};

// Three embedded points.
Point(9) = {0.5, 1.6, 0, lc};
Point(10) = {1.5, 0.4, 0, lc};
Point(11) = {1.0, 1.5, 0, lc};
Point{9, 10, 11} In Surface{1};

Physical Surface("square") = {1};
Physical Curve("edges") = {1, 2, 3, 4};
Physical Curve("crack") = {5};
Physical Point("probes") = {9, 10, 11};
