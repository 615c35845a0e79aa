#!/usr/bin/env python3
"""The one table of workflows/bench, as Markdown, from what it measured.

Usage: bench_table.py OUT_DIR CASE...

Each CASE is a folder of OUT_DIR holding case.txt and results.txt (key=value lines), LABEL.time
files ("wall_s peak_kB exit_status user_s sys_s" from GNU time), coarsen.json (the `quadlasso coarsen
--report`) and *.quality.json (`quadlasso quality --json`). Nothing is estimated: a value that
was not measured is shown as a dash, a run stopped by the time limit as "cut off at T s".
"""

import json
import os
import sys


def read_kv(path):
    kv = {}
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                if "=" in line:
                    k, v = line.rstrip("\n").split("=", 1)
                    kv[k] = v
    return kv


def read_json(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


class Run:
    """One timed command: seconds, peak memory (kB), status; ok when it finished with status 0."""

    def __init__(self, folder, label, status, timeout, res):
        self.status = None if status is None else int(status)
        self.timeout = timeout
        self.seconds = self.peak_kb = self.cpu = None
        self.load = (res.get(label + "_load_before"), res.get(label + "_load_after"))
        path = os.path.join(folder, label + ".time")
        if os.path.exists(path):
            with open(path) as f:
                # GNU time writes "Command exited with non-zero status N" before the format line.
                lines = [l.split() for l in f if l.strip() and not l.startswith("Command")]
            if lines and len(lines[-1]) >= 2:
                self.seconds = float(lines[-1][0])
                self.peak_kb = int(lines[-1][1])
                if len(lines[-1]) >= 5:
                    self.cpu = float(lines[-1][3]) + float(lines[-1][4])

    @property
    def ok(self):
        return self.status == 0

    @property
    def cut_off(self):
        return self.status == 124

    def time_cell(self):
        if self.status is None:
            return "—"
        if self.cut_off:
            return f"cut off at {self.timeout} s"
        if not self.ok:
            return f"failed (status {self.status})"
        return f"{self.seconds:.2f}"


def num(x, digits=0):
    if x is None:
        return "—"
    if digits == 0:
        return f"{x:,.0f}"
    return f"{x:,.{digits}f}"


def ratio(a, b, digits=2):
    if a is None or b is None or b == 0:
        return None
    return round(a / b, digits)


def main():
    out = sys.argv[1]
    cases = sys.argv[2:]
    cols = []
    for name in cases:
        d = os.path.join(out, name)
        info = read_kv(os.path.join(d, "case.txt"))
        res = read_kv(os.path.join(d, "results.txt"))
        timeout = res.get("timeout", "?")
        c = {"name": name, "label": info.get("label", name), "kind": info.get("kind", "")}
        c["mesh"] = Run(d, "mesh", res.get("mesh_status"), timeout, res)
        c["rw"] = Run(d, "gmsh_rw", res.get("gmsh_rw_status"), timeout, res)
        c["coarsen"] = Run(d, "coarsen", res.get("coarsen_status"), timeout, res)
        c["remesh"] = Run(d, "remesh", res.get("remesh_status"), timeout, res)
        c["fine_q"] = read_json(os.path.join(d, "fine.quality.json"))
        c["coarse_q"] = read_json(os.path.join(d, "coarse.quality.json")) if c["coarsen"].ok else None
        c["remesh_q"] = read_json(os.path.join(d, "remesh.quality.json")) if c["remesh"].ok else None
        c["report"] = read_json(os.path.join(d, "coarsen.json")) if c["coarsen"].ok else None
        for key in ("coarsen_unchanged", "remesh_unchanged"):
            v = res.get(key, "").split()
            c[key] = (int(v[0]), int(v[1])) if len(v) == 2 else None
        cols.append(c)

    rows = []  # (label, [cell per case]) or a section title (str)

    def row(label, f):
        cells = []
        for c in cols:
            try:
                v = f(c)
            except (KeyError, TypeError, ZeroDivisionError, IndexError):
                v = None
            cells.append("—" if v is None else v)
        rows.append((label, cells))

    def quads(c):
        return c["fine_q"]["quads"] if c["fine_q"] else None

    def phase(c, key):
        r = c["report"]
        return sum(p["seconds"][key] for p in r["passes"]) if r else None

    def pass_work(p):
        return sum(p["seconds"].values())

    def mb(kb):
        return None if kb is None else kb / 1024.0

    rows.append("Input")
    row("quads", lambda c: num(quads(c)))
    row("quads in the too-fine region (right half)", lambda c: num(c["report"]["region_before"]))
    row("making the mesh (`quadlasso mesh`, Gmsh), s", lambda c: c["mesh"].time_cell())

    rows.append("`quadlasso coarsen --size-field` (whole command)")
    row("wall time, s", lambda c: c["coarsen"].time_cell())
    row("  CPU time (user + system), s", lambda c: num(c["coarsen"].cpu, 2) if c["coarsen"].ok else None)
    row("  load average before, after", lambda c: "{}, {}".format(*c["coarsen"].load) if c["coarsen"].load[0] else None)
    row("  start-up, read, checks, write, s",
        lambda c: num(c["coarsen"].seconds - c["report"]["seconds"], 2) if c["report"] else None)
    row("  size field evaluation (Gmsh), s", lambda c: num(c["report"]["seconds_size_field"], 2))
    row("  candidate lassos, s", lambda c: num(phase(c, "candidates"), 2))
    row("  projection, corner ops, trial pulls, s", lambda c: num(phase(c, "projection"), 2))
    row("  selection (conflicts + branch and bound), s", lambda c: num(phase(c, "selection"), 2))
    row("  pull + stitch, s", lambda c: num(phase(c, "pull"), 2))
    row("  smoothing, s", lambda c: num(phase(c, "smooth"), 2))
    row("passes", lambda c: num(len(c["report"]["passes"])))
    for key, what in (("candidates", "candidates"), ("projection", "projection"), ("selection", "selection"),
                      ("pull", "pull"), ("smooth", "smoothing")):
        row(f"  {what}, µs per region quad", lambda c, key=key: num(1e6 * phase(c, key) / c["report"]["region_before"], 1))
    row("input quads per second (whole command)", lambda c: num(quads(c) / c["coarsen"].seconds) if c["coarsen"].ok else None)
    row("region quads per second, coarsening work of pass 1 (target ≥ 1,000,000)",
        lambda c: num(c["report"]["region_before"] / pass_work(c["report"]["passes"][0])))
    row("peak memory, MB", lambda c: num(mb(c["coarsen"].peak_kb), 0) if c["coarsen"].ok else None)
    row("peak memory per input quad, bytes", lambda c: num(c["coarsen"].peak_kb * 1024 / quads(c)) if c["coarsen"].ok else None)
    row("quads removed (size field's goal)",
        lambda c: f"{num(c['report']['removed'])} ({num(c['report']['goal'])})")
    row("reach: removed ÷ goal (target ≥ 90%)", lambda c: f"{100 * c['report']['removed'] / c['report']['goal']:.1f}%")

    def calibration(c):
        ps = c["report"]["passes"]
        if not ps or "repaired" not in ps[0]:
            return None
        chosen = sum(p["chosen"] for p in ps)
        refused = sum(p["refused"] for p in ps)
        over = sum(p["projection"]["quality_overestimated"] for p in ps)
        return f"{num(chosen)}: {num(refused)}, {num(over)}"

    row("projection against the real pulls: chosen lassos: refused after the pull, pulled below their projected quality", calibration)
    row("quads after", lambda c: num(c["coarse_q"]["quads"]))
    row("min scaled Jacobian after (before)",
        lambda c: f"{c['coarse_q']['min_scaled_jacobian']:.3f} ({c['fine_q']['min_scaled_jacobian']:.3f})")
    row("input quads left untouched", lambda c: f"{100 * c['coarsen_unchanged'][1] / c['coarsen_unchanged'][0]:.1f}%")
    row("branch and bound: search nodes, passes proven optimal",
        lambda c: f"{num(sum(p['branch_and_bound']['nodes'] for p in c['report']['passes']))}, "
                  f"{sum(1 for p in c['report']['passes'] if p['branch_and_bound']['optimal'])} of {len(c['report']['passes'])}")
    row("selection share of the coarsening work (target < 10%)",
        lambda c: f"{100 * phase(c, 'selection') / sum(pass_work(p) for p in c['report']['passes']):.1f}%")

    rows.append("Reference: Gmsh reads and writes the same .msh (`gmsh IN.msh -save -o OUT.msh`)")
    row("wall time, s", lambda c: c["rw"].time_cell())
    row("  CPU time, s", lambda c: num(c["rw"].cpu, 2) if c["rw"].ok else None)
    row("peak memory, MB", lambda c: num(mb(c["rw"].peak_kb)) if c["rw"].ok else None)

    rows.append("Reference: Gmsh re-meshes the model, the size field as background mesh (same options as `quadlasso mesh`)")
    row("wall time, s", lambda c: c["remesh"].time_cell())
    row("  CPU time, s", lambda c: num(c["remesh"].cpu, 2) if c["remesh"].ok else None)
    row("  load average before, after", lambda c: "{}, {}".format(*c["remesh"].load) if c["remesh"].load[0] else None)
    row("peak memory, MB", lambda c: num(mb(c["remesh"].peak_kb)) if c["remesh"].ok else None)
    row("quads", lambda c: num(c["remesh_q"]["quads"]))
    row("min scaled Jacobian", lambda c: f"{c['remesh_q']['min_scaled_jacobian']:.3f}")
    row("input quads left untouched", lambda c: f"{100 * c['remesh_unchanged'][1] / c['remesh_unchanged'][0]:.1f}%")

    rows.append("Targets (measured value; target)")
    row("coarsen time ÷ Gmsh read + write time (frontal ≤ 4, structured ≤ 3; stretch 2, 1.5)",
        lambda c: num(ratio(c["coarsen"].seconds, c["rw"].seconds), 1) if c["coarsen"].ok and c["rw"].ok else None)
    row("coarsen peak memory ÷ Gmsh read + write peak (≤ 2)",
        lambda c: num(ratio(c["coarsen"].peak_kb, c["rw"].peak_kb), 2) if c["coarsen"].ok and c["rw"].ok else None)

    def growth(c):
        i = cols.index(c)
        prev = next((p for p in reversed(cols[:i]) if p["kind"] == c["kind"]), None)
        if prev is None or not (prev["coarsen"].ok and c["coarsen"].ok):
            return None
        return f"×{quads(c) / quads(prev):.1f} quads: ×{c['coarsen'].seconds / prev['coarsen'].seconds:.1f} time"

    row("growth from the previous size of the same kind (≤ ×4.5 time for ×4 quads)", growth)

    def speedup(c):
        if not c["coarsen"].ok:
            return None
        if c["remesh"].ok:
            return num(c["remesh"].seconds / c["coarsen"].seconds, 2)
        if c["remesh"].cut_off:
            return f"> {float(c['remesh'].timeout) / c['coarsen'].seconds:.2f}"
        return None

    row("Gmsh re-mesh time ÷ coarsen time (≥ 3; stretch 10)", speedup)

    def reference_plate():
        for kind in ("frontal-holes", "frontal"):
            done = [p for p in cols if p["kind"] == kind and p["report"]]
            if done:
                return max(done, key=lambda p: p["report"]["region_before"])
        return None

    def worst_share(c):
        ref = reference_plate()
        if c["kind"] != "degenerate" or ref is None or not c["report"]:
            return None
        worst, name = 0.0, None
        for key in ("candidates", "projection", "selection", "pull", "smooth"):
            mine = phase(c, key) / c["report"]["region_before"]
            theirs = phase(ref, key) / ref["report"]["region_before"]
            if theirs > 0 and mine / theirs > worst:
                worst, name = mine / theirs, key
        return f"×{worst:.1f} ({name}, against {ref['label']})" if name else None

    row("nearly flat quads: the worst phase's time per region quad ÷ the plate's (≤ 5)", worst_share)

    header = "| | " + " | ".join(c["label"] for c in cols) + " |"
    print(header)
    print("|---" * (len(cols) + 1) + "|")
    for r in rows:
        if isinstance(r, str):
            print(f"| **{r}** |" + " |" * len(cols))
        else:
            print(f"| {r[0]} | " + " | ".join(r[1]) + " |")


if __name__ == "__main__":
    main()
