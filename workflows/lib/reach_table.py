#!/usr/bin/env python3
"""The size fields and the table of workflows/reach.

Usage:
  reach_table.py fields MODEL_DIR   writes MODEL_DIR/size.expr, fields.geo and view.pos from
                                    MODEL_DIR/fine.msh and fine.quality.json
  reach_table.py table OUT_DIR RATIO
                                    the Markdown table, from OUT_DIR/models.txt and what each
                                    model's folder holds

The three size fields ask for the same sizes: S = sqrt(area / quads), the mesh's mean quad size,
is wanted twice as large (2 S) where the centroid lies beyond the middle of the bounding box along
its longest side, and S / 2 elsewhere (there nothing is too fine: the quads stay as they are).
The expression is a Gmsh MathEval formula with a Step; the .geo file a Box field (VIn on the fine
half, VOut beyond it); the view two scalar hexahedra (SH) covering the box's two halves, each with
its constant value.

Per model and run (ratio, expression, geo, view) the folder holds RUN.json (the coarsen
--report), RUN.quality.json and RUN.status. Nothing is estimated: what was not measured is a dash.
"""

import json
import math
import os
import sys

RUNS = [("ratio", "`--ratio`"), ("expression", "expression"), ("geo", "`.geo` field"), ("view", "view")]


def load(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def node_bounds(msh):
    """The bounding box of the nodes of an msh 4.1 ASCII file."""
    lo, hi = [math.inf] * 3, [-math.inf] * 3
    with open(msh) as f:
        lines = iter(f.read().split("\n"))
    for line in lines:
        if line.strip() == "$Nodes":
            break
    blocks = int(next(lines).split()[0])
    for _ in range(blocks):
        _dim, _tag, parametric, n = (int(v) for v in next(lines).split())
        for _ in range(n):
            next(lines)
        for _ in range(n):
            xyz = [float(v) for v in next(lines).split()[:3]]
            for k in range(3):
                lo[k] = min(lo[k], xyz[k])
                hi[k] = max(hi[k], xyz[k])
    return lo, hi


def fields(d):
    q = load(os.path.join(d, "fine.quality.json"))
    s = math.sqrt(q["area"] / q["quads"])
    lo, hi = node_bounds(os.path.join(d, "fine.msh"))
    axis = max(range(3), key=lambda k: hi[k] - lo[k])
    name = "xyz"[axis]
    mid = 0.5 * (lo[axis] + hi[axis])
    fine, coarse = 0.5 * s, 2 * s
    # Boxes a little larger than the mesh, so that every centroid lies strictly inside one.
    pad = [max(1e-3, 0.01 * (hi[k] - lo[k])) for k in range(3)]
    a = [lo[k] - pad[k] for k in range(3)]
    b = [hi[k] + pad[k] for k in range(3)]
    with open(os.path.join(d, "size.expr"), "w") as f:
        f.write(f"{fine:.6g}+{coarse - fine:.6g}*Step({name}-({mid:.9g}))\n")
    box_hi = list(b)
    box_hi[axis] = mid
    with open(os.path.join(d, "fields.geo"), "w") as f:
        f.write(f"// Twice the mean quad size ({coarse:.6g}) where {name} > {mid:.9g}, half of it elsewhere.\n"
                "Field[1] = Box;\n"
                f"Field[1].VIn = {fine:.6g};\n"
                f"Field[1].VOut = {coarse:.6g};\n")
        for k, c in enumerate("XYZ"):
            f.write(f"Field[1].{c}Min = {a[k]:.9g};\nField[1].{c}Max = {box_hi[k]:.9g};\n")
        f.write("Background Field = 1;\n")

    def hexahedron(lo3, hi3, value):
        x0, y0, z0 = lo3
        x1, y1, z1 = hi3
        pts = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
               (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
        coords = ",".join(f"{c:.9g}" for p in pts for c in p)
        return f"SH({coords}){{{','.join([f'{value:.6g}'] * 8)}}};\n"

    lo_half, hi_half = list(a), list(b)
    hi_half[axis] = mid
    lo_coarse = list(a)
    lo_coarse[axis] = mid
    with open(os.path.join(d, "view.pos"), "w") as f:
        f.write('View "wanted size" {\n')
        f.write(hexahedron(lo_half, hi_half, fine))
        f.write(hexahedron(lo_coarse, b, coarse))
        f.write("};\n")
    with open(os.path.join(d, "split.json"), "w") as f:
        json.dump({"axis": name, "middle": mid, "mean_size": s, "fine": fine, "coarse": coarse}, f)


def pct(x):
    return f"{100 * x:.1f}%"


def table(out, ratio):
    with open(os.path.join(out, "models.txt")) as f:
        models = [l.strip() for l in f if l.strip()]
    print(f"Every model meshed with `quadlasso mesh`, then coarsened four ways: the whole mesh with "
          f"`--ratio {ratio:g}`, and with `--size-field` as an expression, a `.geo` Box field and a view "
          "(all three the same sizes: twice the mean quad size beyond the middle of the bounding box's "
          "longest side, half of it on the other half), each with `--geo MODEL.geo`. "
          "Share: removed / quads of the mesh (`--ratio`), removed / asked (size fields). "
          "Parts ≥ 90%: the parts of the size field's region that lost at least 90% of their own goal "
          "(quads before less quads after, over the part's goal). Floor: the lowest relative floor a pull kept "
          "(`lowest_floor`; the `--min-quality` 0.3 where no region was already worse). "
          "Size field forms whose figures are all the same share a row (\"expression = view\").")
    print()
    print("| model | quads | run | asked | removed | share | parts ≥ 90% | min SJ before | min SJ after "
          "| floor | passes | stop reason |")
    print("|---" * 12 + "|")
    for name in models:
        d = os.path.join(out, name)
        fine = load(os.path.join(d, "fine.quality.json"))
        rows = []  # (labels, cells); a size field form whose figures equal an earlier one's joins its row
        for run, label in RUNS:
            rep = load(os.path.join(d, run + ".json"))
            q = load(os.path.join(d, run + ".quality.json"))
            if rep is None or q is None:
                sp = os.path.join(d, run + ".status")
                status = open(sp).read().strip() if os.path.exists(sp) else "?"
                rows.append(([label], f"| — | failed (status {status}) |" + " — |" * 8))
                continue
            if run == "ratio":
                share = rep["removed"] / fine["quads"]
                parts = "—"
            else:
                share = rep["removed"] / rep["goal"] if rep["goal"] else 0.0
                ps = [p for p in rep.get("parts", []) if p["goal"] > 0]
                ok = sum(1 for p in ps if p["quads_before"] - p["quads_after"] >= 0.9 * p["goal"])
                parts = f"{ok} of {len(ps)}"
            cells = (f"| {rep['goal']:,} | {rep['removed']:,} | {pct(share)} | {parts} "
                     f"| {fine['min_scaled_jacobian']:.3f} | {q['min_scaled_jacobian']:.3f} | {rep['lowest_floor']:.3f} "
                     f"| {len(rep['passes'])} | {rep['stop_reason']} |")
            same = [r for r in rows if run != "ratio" and r[0][0] != RUNS[0][1] and r[1] == cells]
            if same:
                same[0][0].append(label)
            else:
                rows.append(([label], cells))
        for i, (labels, cells) in enumerate(rows):
            head = f"| {name} | {fine['quads']:,} " if i == 0 else "| | "
            print(head + "| " + " = ".join(labels) + " " + cells)


def passes(out):
    """Per run, what each pass removed and why candidates dropped out, for reading the shortfalls."""
    with open(os.path.join(out, "models.txt")) as f:
        models = [l.strip() for l in f if l.strip()]
    print("| model | run | removed per pass | candidates, feasible, chosen, refused, held back (pass 1; last pass) | operations (edge swap, face open, template) |")
    print("|---" * 5 + "|")
    for name in models:
        for run, label in RUNS:
            rep = load(os.path.join(out, name, run + ".json"))
            if rep is None:
                continue
            ps = rep["passes"]
            seq = ", ".join(str(p["removed"]) for p in ps)

            def counts(p):
                return ", ".join(str(p.get(k, "—")) for k in ("candidates", "feasible", "chosen", "refused", "held_back"))

            cand = f"{counts(ps[0])}; {counts(ps[-1])}" if ps else "—"
            ops = [0, 0, 0]
            for p in ps:
                o = p.get("operations", {})
                for k, key in enumerate(("edge_swap", "face_open", "template")):
                    ops[k] += o.get(key, 0)
            print(f"| {name} | {label} | {seq} | {cand} | {', '.join(map(str, ops))} |")


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "fields":
        fields(sys.argv[2])
    elif len(sys.argv) == 4 and sys.argv[1] == "table":
        table(sys.argv[2], float(sys.argv[3]))
    elif len(sys.argv) == 3 and sys.argv[1] == "passes":
        passes(sys.argv[2])
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main()
