"""Shared set-up of the Python module's tests (pytest on the system's Python, /usr/bin/python3).

ctest runs them with QUADLASSO_PYTHON_DIR (the folder holding the built module),
QUADLASSO_SOURCE_DIR and QUADLASSO_CLI set; run by hand from the source tree they fall back to
build/release.
"""

import os
import sys

import pytest

SOURCE_DIR = os.environ.get("QUADLASSO_SOURCE_DIR") or os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
PYTHON_DIR = os.environ.get("QUADLASSO_PYTHON_DIR") or os.path.join(SOURCE_DIR, "build", "release", "python")
CLI = os.environ.get("QUADLASSO_CLI") or os.path.join(SOURCE_DIR, "build", "release", "bin", "quadlasso")
sys.path.insert(0, PYTHON_DIR)

import gmsh  # noqa: E402  (Debian's python3-gmsh)
import quadlasso  # noqa: E402

# The options `quadlasso mesh` meshes with (frontal quads, blossom full-quad recombination); the
# cross-field option avoids a crash of algorithm 8 in this Gmsh build.
MESH_OPTIONS = {
    "General.NumThreads": 1,
    "Mesh.Algorithm": 8,
    "Mesh.CrossFieldClosestPoint": 0,
    "Mesh.RecombineAll": 1,
    "Mesh.RecombinationAlgorithm": 3,
}


def pytest_configure(config):
    # A goal not reached is a warning the reports also hold: the tests read the reports.
    config.addinivalue_line("filterwarnings", "ignore::quadlasso.QuadlassoWarning")


def geo(name):
    return os.path.join(SOURCE_DIR, "geo", name + ".geo")


@pytest.fixture
def session():
    """Gmsh initialised for one test, silent, finalised after it."""
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    yield gmsh
    gmsh.finalize()


def mesh_model(name, size_factor=2.0):
    """Opens geo/NAME.geo into Gmsh and meshes it with frontal quads (a few hundred quads at the
    default size factor, so that each test takes well under a second)."""
    gmsh.option.setNumber("Mesh.MeshSizeFactor", size_factor)
    gmsh.open(geo(name))
    for key, value in MESH_OPTIONS.items():
        gmsh.option.setNumber(key, value)
    gmsh.model.mesh.generate(2)


def snapshot():
    """Everything of the current model's mesh, per entity: node tags, coordinates and
    parametric coordinates; element types, tags and nodes; physical groups with names and
    entities."""
    nodes, elements = {}, {}
    for dim, tag in gmsh.model.getEntities():
        t, x, u = gmsh.model.mesh.getNodes(dim, tag, False, True)
        nodes[(dim, tag)] = ([int(a) for a in t], [float(a) for a in x], [float(a) for a in u])
        types, etags, enodes = gmsh.model.mesh.getElements(dim, tag)
        elements[(dim, tag)] = [(int(ty), [int(x) for x in a], [int(x) for x in b]) for ty, a, b in zip(types, etags, enodes)]
    return {"nodes": nodes, "elements": elements, "groups": physical_groups()}


def physical_groups():
    out = {}
    for dim, tag in gmsh.model.getPhysicalGroups():
        out[(dim, tag)] = (gmsh.model.getPhysicalName(dim, tag), sorted(int(e) for e in gmsh.model.getEntitiesForPhysicalGroup(dim, tag)))
    return out


def quads_of_model():
    """{quad tag: (surface, node tags)} of the current model."""
    out = {}
    for dim, tag in gmsh.model.getEntities(2):
        types, etags, enodes = gmsh.model.mesh.getElements(dim, tag)
        for ty, a, b in zip(types, etags, enodes):
            if ty == 3:
                for i, e in enumerate(a):
                    out[int(e)] = (tag, tuple(int(n) for n in b[4 * i:4 * i + 4]))
    return out


def gmsh_state():
    """What a quadlasso call must leave as it found it besides the mesh."""
    return {
        "models": list(gmsh.model.list()),
        "current": gmsh.model.getCurrent(),
        "views": [int(v) for v in gmsh.view.getTags()],
        "terminal": gmsh.option.getNumber("General.Terminal"),
        "verbosity": gmsh.option.getNumber("General.Verbosity"),
    }
