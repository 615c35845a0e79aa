// Rectangular plate 4 x 2 with a rounded slot: two straight sides 1.2 long, 0.4 apart, closed by
// half circles of radius 0.2, centred at (1.8, 1.05) and turned 15 degrees from the x axis.
// Unstructured frontal quads, slightly finer on the slot.
// Scale every size with `lc` (or -clscale / Mesh.MeshSizeFactor).
SetFactory("Built-in");

DefineConstant[ lc = 0.07 ];   // element size on the plate
lcs = lc * 2 / 3;              // element size on the slot
L = 4; H = 2;                  // plate
xs = 1.8; ys = 1.05;           // centre of the slot
a = 0.6;                       // half the distance between the centres of the two ends
r = 0.2;                       // radius of the ends (half the width)
th = 15 * Pi / 180;            // turn of the slot
ux = Cos(th); uy = Sin(th);    // along the slot
vx = -uy; vy = ux;             // across it

Point(1) = {0, 0, 0, lc};
Point(2) = {L, 0, 0, lc};
Point(3) = {L, H, 0, lc};
Point(4) = {0, H, 0, lc};
Line(1) = {1, 2};   // bottom
Line(2) = {2, 3};   // right
Line(3) = {3, 4};   // top
Line(4) = {4, 1};   // left

// Centres of the two ends, then the four corners where the sides meet the half circles and the
// tip of each end (each half circle is two quarter circles).
Point(5) = {xs + a * ux, ys + a * uy, 0, lcs};
Point(6) = {xs - a * ux, ys - a * uy, 0, lcs};
Point(7) = {xs + a * ux - r * vx, ys + a * uy - r * vy, 0, lcs};
Point(8) = {xs + a * ux + r * vx, ys + a * uy + r * vy, 0, lcs};
Point(9) = {xs - a * ux + r * vx, ys - a * uy + r * vy, 0, lcs};
Point(10) = {xs - a * ux - r * vx, ys - a * uy - r * vy, 0, lcs};
Point(11) = {xs + (a + r) * ux, ys + (a + r) * uy, 0, lcs};
Point(12) = {xs - (a + r) * ux, ys - (a + r) * uy, 0, lcs};
Circle(5) = {7, 5, 11};
Circle(6) = {11, 5, 8};
Line(7) = {8, 9};
Circle(8) = {9, 6, 12};
Circle(9) = {12, 6, 10};
Line(10) = {10, 7};

Curve Loop(1) = {1, 2, 3, 4};
Curve Loop(2) = {5, 6, 7, 8, 9, 10};
Plane Surface(1) = {1, 2};

Physical Surface("plate") = {1};
Physical Curve("left") = {4};
Physical Curve("right") = {2};
Physical Curve("edges") = {1, 3};
Physical Curve("slot") = {5 : 10};
