// A long thin channel, 10 x 0.5 (aspect 20), frontal quads graded along it: size lc at the
// inlet (x = 0), 1.8 lc at the outlet (x = 10), so that the rows of quads end here and there
// rather than run end to end as a grid: about 14 quads across at the inlet, 8 at the outlet.
// Scale every size with `lc` (or -clscale / Mesh.MeshSizeFactor).
SetFactory("Built-in");

DefineConstant[ lc = 0.035 ];   // element size at the inlet
lco = 1.8 * lc;                 // at the outlet
L = 10; H = 0.5;

Point(1) = {0, 0, 0, lc};
Point(2) = {L, 0, 0, lco};
Point(3) = {L, H, 0, lco};
Point(4) = {0, H, 0, lc};
Line(1) = {1, 2};   // lower wall
Line(2) = {2, 3};   // outlet
Line(3) = {3, 4};   // upper wall
Line(4) = {4, 1};   // inlet
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};

Physical Surface("fluid") = {1};
Physical Curve("inlet") = {4};
Physical Curve("outlet") = {2};
Physical Curve("walls") = {1, 3};
