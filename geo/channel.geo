// Structured channel 6 x 1: transfinite surface with Recombine, nx x ny cells.
// Cell counts follow the mesh size factor (Mesh.MeshSizeFactor / -clscale, when set before
// this file is read): a factor of 0.5 doubles the cells each way.
SetFactory("Built-in");

sf = Mesh.MeshSizeFactor;
nx = Max(1, Round(60 / sf));   // cells along the channel
ny = Max(1, Round(20 / sf));   // cells across the channel
L = 6; H = 1;

Point(1) = {0, 0, 0};
Point(2) = {L, 0, 0};
Point(3) = {L, H, 0};
Point(4) = {0, H, 0};
Line(1) = {1, 2};   // bottom wall
Line(2) = {2, 3};   // outlet
Line(3) = {3, 4};   // top wall
Line(4) = {4, 1};   // inlet

Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};

Transfinite Curve {1, 3} = nx + 1;
Transfinite Curve {2, 4} = ny + 1;
Transfinite Surface {1} = {1, 2, 3, 4};
Recombine Surface {1};

Physical Surface("fluid") = {1};
Physical Curve("inlet") = {4};
Physical Curve("outlet") = {2};
Physical Curve("walls") = {1, 3};
