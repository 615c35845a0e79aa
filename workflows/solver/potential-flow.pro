// Potential flow past the cylinder of geo/far-field.geo, solved with GetDP on a quad mesh.
//
// The velocity potential phi satisfies Laplace's equation in the air. The flow enters at the
// inflow side (phi = 0) and leaves at the outflow side (phi = U L): a uniform stream of speed U
// in +x far from the body. The body and the sides are walls (zero normal velocity, the natural
// condition). The velocity is grad phi.
//
// The answer of interest is near the body, where the mesh is kept fine: the speed on a ring of
// probe points around the cylinder (the flow speeds up over its top and bottom to about twice
// U) and the potential there. Far from the body the flow is nearly uniform, which is why a much
// coarser mesh there hardly changes that answer.
//
// The physical tags differ from mesh to mesh only if the .geo changes; they are parameters so
// that the calling script can pass the ones it reads from the file's $PhysicalNames:
//   getdp potential-flow.pro -msh MESH.msh -setnumber tag_air 1 -setnumber tag_inflow 3 \
//     -setnumber tag_outflow 4 -setstring probes OUT.txt -solve Flow -pos Probes
// GetDP reads msh 2.2.

DefineConstant[
  tag_air = 1, tag_inflow = 3, tag_outflow = 4,
  U = 1,                      // free-stream speed
  L = 20,                     // distance from inflow to outflow
  xc = 6, yc = 5,             // centre of the cylinder (radius 0.5)
  r_probe = 0.75,             // radius of the ring of probe points
  n_probe = 16,               // probe points on the ring
  probes = "probes.txt",      // where the probe values are printed
  nodes = "nodes.txt"         // where NodeValues prints phi at every node
];

Group {
  Air = Region[ {tag_air} ];
  Inflow = Region[ {tag_inflow} ];
  Outflow = Region[ {tag_outflow} ];
}

Constraint {
  { Name Potential;
    Case {
      { Region Inflow; Value 0; }
      { Region Outflow; Value U * L; }
    }
  }
}

Jacobian {
  { Name Vol; Case { { Region All; Jacobian Vol; } } }
}

Integration {
  { Name Gauss4;
    Case { { Type Gauss;
             Case { { GeoElement Quadrangle; NumberOfPoints 4; }
                    { GeoElement Triangle; NumberOfPoints 3; }
                    { GeoElement Line; NumberOfPoints 2; } } } }
  }
}

FunctionSpace {
  { Name Hgrad; Type Form0;
    BasisFunction {
      { Name sn; NameOfCoef phin; Function BF_Node; Support Air; Entity NodesOf[ All ]; }
    }
    Constraint {
      { NameOfCoef phin; EntityType NodesOf; NameOfConstraint Potential; }
    }
  }
}

Formulation {
  { Name Laplace; Type FemEquation;
    Quantity {
      { Name phi; Type Local; NameOfSpace Hgrad; }
    }
    Equation {
      Galerkin { [ Dof{d phi}, {d phi} ]; In Air; Jacobian Vol; Integration Gauss4; }
    }
  }
}

Resolution {
  { Name Flow;
    System { { Name A; NameOfFormulation Laplace; } }
    Operation { Generate[A]; Solve[A]; SaveSolution[A]; }
  }
}

PostProcessing {
  { Name Flow; NameOfFormulation Laplace;
    Quantity {
      { Name phi; Value { Local { [ {phi} ]; In Air; Jacobian Vol; } } }
      { Name speed; Value { Local { [ Norm[ {d phi} ] ]; In Air; Jacobian Vol; } } }
    }
  }
}

// One line per probe point: angle index, x, y, z, value ($A is the angle on the ring).
PostOperation {
  { Name Probes; NameOfPostProcessing Flow;
    Operation {
      Print[ speed, OnGrid { xc + r_probe * Cos[$A], yc + r_probe * Sin[$A], 0 }
                           { 0 : 2 * Pi * (n_probe - 0.5) / n_probe : 2 * Pi / n_probe, {0}, {0} },
             Format SimpleTable, File probes ];
      Print[ phi, OnGrid { xc + r_probe * Cos[$A], yc + r_probe * Sin[$A], 0 }
                         { 0 : 2 * Pi * (n_probe - 0.5) / n_probe : 2 * Pi / n_probe, {0}, {0} },
             Format SimpleTable, File >> probes ];
    }
  }
}

// phi at every node of the air: a count line, then one "tag value" line a node (GetDP's
// NodeTable), for scripts that write the solution into the mesh file as a view
// (workflows/moving-front).
PostOperation {
  { Name NodeValues; NameOfPostProcessing Flow;
    Operation { Print[ phi, OnElementsOf Air, Format NodeTable, File nodes ]; }
  }
}
