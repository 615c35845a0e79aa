// Rectangular plate 4 x 2 with eight circular holes of three sizes (r = 0.3, 0.18, 0.1), spread
// unevenly, some close to each other and to the edges. Unstructured frontal quads, finer on the
// holes. Scale every size with `lc` (or -clscale / Mesh.MeshSizeFactor).
SetFactory("Built-in");

DefineConstant[ lc = 0.075 ];   // element size on the plate
lch = lc * 2 / 3;              // element size on the holes
L = 4; H = 2;                  // plate

Point(1) = {0, 0, 0, lc};
Point(2) = {L, 0, 0, lc};
Point(3) = {L, H, 0, lc};
Point(4) = {0, H, 0, lc};
Line(1) = {1, 2};   // bottom
Line(2) = {2, 3};   // right
Line(3) = {3, 4};   // top
Line(4) = {4, 1};   // left
Curve Loop(1) = {1, 2, 3, 4};

// Holes: centre x, centre y, radius.
holes[] = {0.7, 0.65, 0.30,
           1.55, 1.35, 0.30,
           2.75, 0.70, 0.30,
           0.45, 1.55, 0.18,
           2.05, 0.45, 0.18,
           3.45, 1.45, 0.18,
           1.25, 0.30, 0.10,
           3.50, 0.45, 0.10};
nh = #holes[] / 3;
loops[] = {1};
For k In {0 : nh - 1}
  xc = holes[3 * k]; yc = holes[3 * k + 1]; r = holes[3 * k + 2];
  p = 10 + 5 * k;   // centre p, then four points on the circle
  c = 10 + 4 * k;   // four quarter circles
  Point(p) = {xc, yc, 0, lch};
  Point(p + 1) = {xc + r, yc, 0, lch};
  Point(p + 2) = {xc, yc + r, 0, lch};
  Point(p + 3) = {xc - r, yc, 0, lch};
  Point(p + 4) = {xc, yc - r, 0, lch};
  Circle(c) = {p + 1, p, p + 2};
  Circle(c + 1) = {p + 2, p, p + 3};
  Circle(c + 2) = {p + 3, p, p + 4};
  Circle(c + 3) = {p + 4, p, p + 1};
  Curve Loop(2 + k) = {c, c + 1, c + 2, c + 3};
  loops[] += {2 + k};
EndFor
Plane Surface(1) = loops[];

Physical Surface("plate") = {1};
Physical Curve("left") = {4};
Physical Curve("right") = {2};
Physical Curve("edges") = {1, 3};
Physical Curve("holes") = {10 : 10 + 4 * nh - 1};
