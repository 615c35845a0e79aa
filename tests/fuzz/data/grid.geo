// A small structured square (6 x 6 quads) with named physical groups: the model that the meshes
// of tests/fuzz/data and the seeds of the msh and qlog fuzz targets are made from
// (tests/fuzz/make-seeds).
SetFactory("Built-in");
Point(1) = {0, 0, 0, 1};
Point(2) = {1, 0, 0, 1};
Point(3) = {1, 1, 0, 1};
Point(4) = {0, 1, 0, 1};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};
Transfinite Curve{1, 2, 3, 4} = 7;
Transfinite Surface{1};
Recombine Surface{1};
Physical Surface("square") = {1};
Physical Curve("bottom") = {1};
Physical Curve("sides") = {2, 3, 4};
