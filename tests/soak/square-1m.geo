// The soak test's mesh: a unit square, 1000 x 1000 structured quads (1,000,000 quads).
SetFactory("Built-in");
DefineConstant[ n = 1000 ];   // cells per side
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
Transfinite Curve{1, 2, 3, 4} = n + 1;
Transfinite Surface{1};
Recombine Surface{1};
Physical Surface("square") = {1};
Physical Curve("boundary") = {1, 2, 3, 4};
