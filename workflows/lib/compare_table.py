#!/usr/bin/env python3
"""The table of workflows/compare-models, as Markdown, from what it measured.

Usage: compare_table.py OUT_DIR RATIO TAG...

OUT_DIR/models.txt lists the models; each model's folder holds fine.quality.json and, per TAG
(a command: "old", "new"), TAG.json (the coarsen --report), TAG.quality.json, TAG.time (GNU time:
"wall_s peak_kB status user_s sys_s") and TAG.status. Nothing is estimated: what was not
measured is a dash.
"""

import json
import os
import sys


def load(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def seconds(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        lines = [l.split() for l in f if l.strip() and not l.startswith("Command")]
    return float(lines[-1][0]) if lines else None


def main():
    out, ratio, tags = sys.argv[1], float(sys.argv[2]), sys.argv[3:]
    with open(os.path.join(out, "models.txt")) as f:
        models = [l.strip() for l in f if l.strip()]
    print(f"Every model's mesh coarsened whole with `--ratio {ratio:g} --geo MODEL.geo`"
          + (" by each command (" + ", ".join(tags) + ")." if len(tags) > 1 else "."))
    print()
    print("| model | quads | min SJ before | command | asked | removed | share of the mesh | min SJ after "
          "| passes | time, s | chosen: refused after the pull, repaired | pulls below their projected quality |")
    print("|---" * 12 + "|")
    totals = {t: [0, 0, 0, 0] for t in tags}  # asked, removed, chosen, refused
    for name in models:
        d = os.path.join(out, name)
        fine = load(os.path.join(d, "fine.quality.json"))
        for i, t in enumerate(tags):
            head = (f"| {name} | {fine['quads']:,} | {fine['min_scaled_jacobian']:.3f} " if i == 0 else "| | | ")
            rep = load(os.path.join(d, t + ".json"))
            q = load(os.path.join(d, t + ".quality.json"))
            if rep is None or q is None:
                status = open(os.path.join(d, t + ".status")).read().strip() if os.path.exists(os.path.join(d, t + ".status")) else "?"
                print(head + f"| {t} | — | failed (status {status}) |" + " — |" * 6)
                continue
            passes = rep["passes"]
            chosen = sum(p.get("chosen", 0) for p in passes)
            refused = sum(p.get("refused", 0) for p in passes)
            repaired = sum(p.get("repaired", 0) for p in passes)
            over = sum(p.get("projection", {}).get("quality_overestimated", 0) for p in passes)
            calib = f"{chosen:,}: {refused:,}, {repaired:,}" if "repaired" in (passes[0] if passes else {}) else "—"
            overs = f"{over:,}" if passes and "projection" in passes[0] else "—"
            share = rep["removed"] / fine["quads"] if fine["quads"] else 0
            tot = totals[t]
            tot[0] += rep["goal"]
            tot[1] += rep["removed"]
            tot[2] += chosen
            tot[3] += refused
            print(head + f"| {t} | {rep['goal']:,} | {rep['removed']:,} | {100 * share:.1f}% "
                  f"| {q['min_scaled_jacobian']:.3f} | {len(passes)} | {seconds(os.path.join(d, t + '.time')):.2f} "
                  f"| {calib} | {overs} |")
    print()
    for t in tags:
        a, r, c, f = totals[t]
        line = f"{t}: {r:,} removed of {a:,} asked"
        if c:
            line += f"; {f:,} of {c:,} chosen lassos ({100 * f / c:.1f}%) refused after their real pull"
        print(line + ".")


if __name__ == "__main__":
    main()
