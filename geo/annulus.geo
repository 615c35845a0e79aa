// Structured O-grid annulus, inner radius 1, outer radius 2: four transfinite quarter
// patches with Recombine, nt cells round (nt/4 per quarter) and nr rings.
// Cell counts follow the mesh size factor (Mesh.MeshSizeFactor / -clscale, when set before
// this file is read): a factor of 0.5 doubles the cells each way.
SetFactory("Built-in");

sf = Mesh.MeshSizeFactor;
nq = Max(1, Round(8 / sf));   // cells per quarter round (nt = 4 nq = 32)
nr = Max(1, Round(8 / sf));   // rings
Ri = 1; Ro = 2;

Point(1) = {0, 0, 0};   // centre (construction point only)
For k In {0 : 3}
  Point(2 + k) = {Ri * Cos(k * Pi / 2), Ri * Sin(k * Pi / 2), 0};   // inner: 2..5
  Point(6 + k) = {Ro * Cos(k * Pi / 2), Ro * Sin(k * Pi / 2), 0};   // outer: 6..9
EndFor
For k In {0 : 3}
  Line(1 + k) = {2 + k, 6 + k};                         // radial lines 1..4
  Circle(5 + k) = {2 + k, 1, 2 + (k + 1) % 4};          // inner arcs 5..8
  Circle(9 + k) = {6 + k, 1, 6 + (k + 1) % 4};          // outer arcs 9..12
EndFor
For k In {0 : 3}
  Curve Loop(1 + k) = {1 + k, 9 + k, -(1 + (k + 1) % 4), -(5 + k)};
  Plane Surface(1 + k) = {1 + k};
  Transfinite Surface {1 + k} = {2 + k, 6 + k, 6 + (k + 1) % 4, 2 + (k + 1) % 4};
EndFor
Transfinite Curve {5 : 12} = nq + 1;
Transfinite Curve {1 : 4} = nr + 1;
Recombine Surface {1 : 4};

Physical Surface("ring") = {1 : 4};
Physical Curve("inner") = {5 : 8};
Physical Curve("outer") = {9 : 12};
