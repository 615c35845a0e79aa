// A closed 3-D shell of two faces: the cap of the unit sphere above z = 1/2 (polar angle up to
// 60 degrees) and the flat disk closing it (z = 1/2, radius sqrt(3)/2), sharing one circle.
// The sphere face is periodic (full-quad recombination refused): `quadlasso mesh` takes the
// per-surface fallback there; the disk keeps the frontal-quad algorithm.
// Scale every size with `lc` (or -clscale / Mesh.MeshSizeFactor).
SetFactory("OpenCASCADE");

DefineConstant[ lc = 0.15 ];    // element size asked for (all-quad subdivision halves it)

Sphere(1) = {0, 0, 0, 1, Pi/6, Pi/2, 2*Pi};
Delete { Volume{1}; }
MeshSize{ PointsOf{ Surface{:}; } } = lc;

Physical Surface("cap") = {1};
Physical Surface("lid") = {2};
