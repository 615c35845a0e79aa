"""Reads a .msh with meshio and prints what it found as one JSON object.

    /usr/bin/python3 read_with_meshio.py MESH.msh

Prints {"points": N, "cells": {TYPE: COUNT}, "physical": [{"name", "dim", "tag", "elements"}]},
where "elements" counts the cells meshio tagged with that physical group (cell data
"gmsh:physical") among cells of the group's dimension. The integration tests compare this with
what quadlasso wrote. Exit code 1 with the error on stderr when meshio cannot read the file.
"""

import contextlib
import json
import sys

import meshio

DIM = {"vertex": 0, "line": 1, "triangle": 2, "quad": 2}


def main(path):
    try:
        # meshio 5.0 prints an empty line while reading: keep stdout for the JSON alone.
        with contextlib.redirect_stdout(sys.stderr):
            mesh = meshio.read(path)
    except Exception as e:  # meshio raises many kinds: report any of them as "cannot read"
        print(f"meshio cannot read {path}: {e}", file=sys.stderr)
        return 1
    cells = {}
    tagged = {}  # (dim, tag) -> cells
    physical = mesh.cell_data.get("gmsh:physical")
    for i, block in enumerate(mesh.cells):
        cells[block.type] = cells.get(block.type, 0) + len(block.data)
        if physical is None:
            continue
        dim = DIM.get(block.type)
        for tag in physical[i]:
            tagged[(dim, int(tag))] = tagged.get((dim, int(tag)), 0) + 1
    groups = []
    for name, (tag, dim) in sorted(mesh.field_data.items()):
        groups.append({"name": name, "dim": int(dim), "tag": int(tag),
                       "elements": tagged.get((int(dim), int(tag)), 0)})
    print(json.dumps({"points": len(mesh.points), "cells": cells, "physical": groups}, sort_keys=True))
    return 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print("usage: read_with_meshio.py MESH.msh", file=sys.stderr)
        sys.exit(2)
    sys.exit(main(sys.argv[1]))
