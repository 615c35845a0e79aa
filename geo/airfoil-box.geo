// A NACA 2412 airfoil (4-digit series: 2% camber at 40% of the chord, 12% thick; chord 1, sharp
// trailing edge) in a 6 x 3 box, its leading edge at (2, 1.5). Each side of the airfoil is one
// spline through 41 points of the section, spaced by cosine so that they gather at both edges.
// Unstructured frontal quads, three times finer on the airfoil than in the box.
// Scale every size with `lc` (or -clscale / Mesh.MeshSizeFactor).
SetFactory("Built-in");

DefineConstant[ lc = 0.12 ];   // element size in the box
lcf = lc / 3;                  // on the airfoil
L = 6; H = 3;                  // box
xa = 2; ya = 1.5;              // leading edge
m = 0.02; p = 0.4; t = 0.12;   // NACA 2412: camber, its position, thickness
n = 40;                        // intervals along the chord

Point(1) = {0, 0, 0, lc};
Point(2) = {L, 0, 0, lc};
Point(3) = {L, H, 0, lc};
Point(4) = {0, H, 0, lc};
Line(1) = {1, 2};   // bottom
Line(2) = {2, 3};   // right (outflow)
Line(3) = {3, 4};   // top
Line(4) = {4, 1};   // left (inflow)

// Point 100 is the leading edge, 100 + n the trailing edge; 100 + i (upper side) and
// 200 + i (lower side) lie at chord position x_i.
For i In {0 : n}
  x = 0.5 * (1 - Cos(Pi * i / n));
  yt = 5 * t * (0.2969 * Sqrt(x) - 0.1260 * x - 0.3516 * x^2 + 0.2843 * x^3 - 0.1036 * x^4);
  If (x < p)
    yc = m / p^2 * (2 * p * x - x^2);
    dyc = 2 * m / p^2 * (p - x);
  Else
    yc = m / (1 - p)^2 * (1 - 2 * p + 2 * p * x - x^2);
    dyc = 2 * m / (1 - p)^2 * (p - x);
  EndIf
  th = Atan(dyc);
  If (i == 0 || i == n)
    Point(100 + i) = {xa + x, ya + yc, 0, lcf};
  Else
    Point(100 + i) = {xa + x - yt * Sin(th), ya + yc + yt * Cos(th), 0, lcf};
    Point(200 + i) = {xa + x + yt * Sin(th), ya + yc - yt * Cos(th), 0, lcf};
  EndIf
EndFor
upper[] = {};
For i In {0 : n}
  upper[] += {100 + n - i};
EndFor
lower[] = {100};
For i In {1 : n - 1}
  lower[] += {200 + i};
EndFor
lower[] += {100 + n};
Spline(5) = upper[];   // trailing edge to leading edge over the top
Spline(6) = lower[];   // leading edge to trailing edge underneath

Curve Loop(1) = {1, 2, 3, 4};
Curve Loop(2) = {5, 6};
Plane Surface(1) = {1, 2};

Physical Surface("fluid") = {1};
Physical Curve("inflow") = {4};
Physical Curve("outflow") = {2};
Physical Curve("walls") = {1, 3};
Physical Curve("airfoil") = {5, 6};
