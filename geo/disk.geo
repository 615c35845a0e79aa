// Circular disk of radius 1, unstructured frontal (paved-like) quads.
// Scale every size with `lc` (or -clscale / Mesh.MeshSizeFactor).
SetFactory("Built-in");

DefineConstant[ lc = 0.048 ];   // element size everywhere
R = 1;

Point(1) = {0, 0, 0, lc};   // centre (construction point only)
Point(2) = {R, 0, 0, lc};
Point(3) = {0, R, 0, lc};
Point(4) = {-R, 0, 0, lc};
Point(5) = {0, -R, 0, lc};
Circle(1) = {2, 1, 3};
Circle(2) = {3, 1, 4};
Circle(3) = {4, 1, 5};
Circle(4) = {5, 1, 2};

Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};

Physical Surface("disk") = {1};
Physical Curve("rim") = {1, 2, 3, 4};
