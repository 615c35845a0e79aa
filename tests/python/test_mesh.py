"""quadlasso.Mesh: meshes held as numpy arrays (nodes N x 3, quads M x 4, tags), for scripts outside
Gmsh, such as meshio users."""

import contextlib
import io
import json
import subprocess

import numpy as np
import pytest

from conftest import CLI, gmsh, quadlasso


def grid(n=16):
    """An n x n grid of unit squares: nodes row by row, quads counter-clockwise."""
    xs, ys = np.meshgrid(np.arange(n + 1, dtype=float), np.arange(n + 1, dtype=float))
    nodes = np.column_stack([xs.ravel(), ys.ravel(), np.zeros(xs.size)])
    quads = []
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            quads.append([a, a + 1, a + n + 2, a + n + 1])
    return nodes, np.array(quads)


def test_a_grid_is_coarsened_in_place_and_stays_valid():
    nodes, quads = grid()
    m = quadlasso.Mesh(nodes, quads)
    assert m.check() == []
    assert m.quads.shape == (256, 4) and m.nodes.shape == (289, 3)
    assert list(m.node_tags) == list(range(1, 290)) and list(m.quad_tags) == list(range(1, 257))
    np.testing.assert_array_equal(m.nodes, nodes)
    np.testing.assert_array_equal(m.quads, quads)
    report = m.coarsen(region="box:3,3,13,13", ratio=0.5)
    assert report["input"] == "the mesh" and report["removed"] > 0
    assert m.quads.shape[0] == 256 - report["removed"]
    assert m.check() == []
    q = m.quality()
    assert q["quads"] == m.quads.shape[0] and q["inverted"] == 0 and q["min_scaled_jacobian"] > 0.3
    # Corners of the square are model points: they never move.
    corners = {(0.0, 0.0), (16.0, 0.0), (16.0, 16.0), (0.0, 16.0)}
    assert corners <= {(x, y) for x, y, _ in m.nodes}
    # Quads far from the box are the input's.
    far = [i for i, q in enumerate(quads) if nodes[q, 0].max() <= 2 or nodes[q, 0].min() >= 14]
    kept = {int(t): tuple(int(m.node_tags[k]) for k in row) for t, row in zip(m.quad_tags, m.quads)}
    for i in far:
        assert kept[i + 1] == tuple(int(v) + 1 for v in quads[i])


def test_quality_has_the_keys_of_the_command(tmp_path):
    m = quadlasso.Mesh(*grid(4))
    m.write(str(tmp_path / "g.msh"))
    cli = json.loads(subprocess.run([CLI, "quality", str(tmp_path / "g.msh"), "--json"], check=True, capture_output=True,
                                    text=True).stdout)
    assert m.quality() == cli


def test_restore_gives_the_arrays_back_and_the_log_serves_the_command_too(tmp_path):
    nodes, quads = grid()
    m = quadlasso.Mesh(nodes * 0.1, quads, node_tags=np.arange(101, 101 + len(nodes)), quad_tags=np.arange(7, 7 + len(quads)))
    m.write(tmp_path / "fine.msh")
    m.coarsen(region="disk:0.8,0.8,0.5", ratio=0.5, log=tmp_path / "g.qlog")
    m.write(tmp_path / "coarse.msh")
    # The command restores what the Mesh wrote with the Mesh's log ...
    subprocess.run([CLI, "-q", "restore", str(tmp_path / "coarse.msh"), "--log", str(tmp_path / "g.qlog"), "-o",
                    str(tmp_path / "again.msh")], check=True)
    assert (tmp_path / "again.msh").read_bytes() == (tmp_path / "fine.msh").read_bytes()
    # ... and so does the Mesh itself.
    r = m.restore(tmp_path / "g.qlog")
    assert r["passes_after"] == 0 and r["quads_after"] == len(quads)
    np.testing.assert_array_equal(m.nodes, nodes * 0.1)
    np.testing.assert_array_equal(m.quads, quads)
    assert list(m.node_tags) == list(range(101, 101 + len(nodes)))
    with pytest.raises(quadlasso.LogError, match="already the mesh"):
        m.restore(tmp_path / "g.qlog")


def test_a_callable_size_field_needs_no_gmsh():
    nodes, quads = grid()
    m = quadlasso.Mesh(nodes, quads)
    report = m.coarsen(size_field=lambda xyz: np.where(xyz[:, 0] > 8, 3.0, 1.0))
    assert report["size_field"]["kind"] == "function" and report["removed"] > 0
    assert all(x > 7 for x, _, _ in m.nodes[np.isin(m.node_tags, np.arange(1, 290), invert=True)])


def test_an_expression_size_field_starts_gmsh_when_the_script_did_not():
    nodes, quads = grid()
    a, b = quadlasso.Mesh(nodes, quads), quadlasso.Mesh(nodes, quads)
    ra = a.coarsen(size_field="1+2*Step(x-8)")
    rb = b.coarsen(size_field=lambda xyz: 1 + 2 * (xyz[:, 0] - 8 >= 0))
    assert ra["removed"] == rb["removed"] > 0
    np.testing.assert_array_equal(a.nodes, b.nodes)
    np.testing.assert_array_equal(a.quads, b.quads)
    # Inside the script's own Gmsh it leaves its models alone.
    gmsh.initialize()
    try:
        gmsh.model.add("mine")
        models = list(gmsh.model.list())
        quadlasso.Mesh(nodes, quads).coarsen(size_field="1+2*Step(x-8)")
        assert list(gmsh.model.list()) == models and gmsh.model.getCurrent() == "mine"
    finally:
        gmsh.finalize()


def test_line_elements_and_surfaces_are_carried():
    nodes, quads = grid(8)
    bottom = np.array([[i, i + 1] for i in range(8)])
    m = quadlasso.Mesh(nodes, quads, surfaces=np.where(np.arange(64) < 32, 1, 2), lines=bottom, curves=np.full(8, 5))
    assert sorted(set(m.surfaces)) == [1, 2] and list(m.curves) == [5] * 8
    assert list(m.line_tags) == list(range(65, 73))
    m.coarsen(region="box:1,1,7,7", ratio=0.4)
    assert m.check() == []
    assert sorted({tuple(sorted(m.nodes[l, 0])) for l in m.lines}) == [(float(i), float(i + 1)) for i in range(8)]


def test_bad_arrays_are_refused_with_one_line():
    nodes, quads = grid(2)
    cases = [
        (lambda: quadlasso.Mesh(nodes[:, :1], quads), "nodes must be an N x 3"),
        (lambda: quadlasso.Mesh(nodes, quads[:, :3]), "quads must be an M x 4"),
        (lambda: quadlasso.Mesh(nodes, quads + 5), "refers to node"),
        (lambda: quadlasso.Mesh(np.where(nodes == 1, np.nan, nodes), quads), "not finite"),
        (lambda: quadlasso.Mesh(nodes, quads, node_tags=[1] * len(nodes)), "node_tags has tag 1 twice"),
        (lambda: quadlasso.Mesh(nodes, quads, quad_tags=[0, 1, 2, 3]), "tags start at 1"),
        (lambda: quadlasso.Mesh(nodes, quads, node_tags=[1, 2]), "node_tags must hold 9 integers"),
        (lambda: quadlasso.Mesh(nodes, quads, curves=[1]), "go with lines"),
    ]
    for make, text in cases:
        with pytest.raises(quadlasso.InputError) as e:
            make()
        assert text in str(e.value) and "\n" not in str(e.value)
    twisted = quads.copy()
    twisted[0] = twisted[0][[0, 2, 1, 3]]
    problems = quadlasso.Mesh(nodes, twisted).check()
    assert problems and all(isinstance(p, str) for p in problems)
    with pytest.raises(quadlasso.TopologyError, match="is not a valid mesh"):
        quadlasso.Mesh(nodes, twisted).coarsen(region="box:0,0,2,2")
    m = quadlasso.Mesh(nodes, quads)
    with pytest.raises(quadlasso.SpecError):
        m.coarsen(region="box:10,10,11,11")
    assert m.quads.shape == (4, 4)


def test_meshio_meshes_go_in_and_out(tmp_path):
    meshio = pytest.importorskip("meshio")
    nodes, quads = grid(10)
    meshio.write(str(tmp_path / "in.msh"), meshio.Mesh(nodes, [("quad", quads)]), file_format="gmsh22", binary=False)
    with contextlib.redirect_stdout(io.StringIO()):  # meshio 5.0 prints while it reads
        read = meshio.read(str(tmp_path / "in.msh"))
    m = quadlasso.Mesh(read.points, read.cells_dict["quad"])
    m.coarsen(region="box:2,2,8,8", ratio=0.5)
    out = meshio.Mesh(m.nodes, [("quad", m.quads)])
    meshio.write(str(tmp_path / "out.vtk"), out)
    assert len(out.cells_dict["quad"]) < 100
    assert quadlasso.Mesh.read(tmp_path / "in.msh").quads.shape == (100, 4)


def test_restoring_a_region_of_a_mesh(tmp_path):
    nodes, quads = grid(24)
    m = quadlasso.Mesh(nodes, quads)
    m.coarsen(region="box:2,2,9,22+box:15,2,22,22", ratio=0.5, log=tmp_path / "c.qlog")
    coarse = m.quads.shape[0]
    r = m.restore(tmp_path / "c.qlog", region="box:2,2,9,22", log_out=tmp_path / "rest.qlog")
    assert r["undone"] > 0 and coarse < m.quads.shape[0] < len(quads)
    assert m.check() == []
    m.restore(tmp_path / "rest.qlog")
    np.testing.assert_array_equal(m.quads, quads)
    np.testing.assert_array_equal(m.nodes, nodes)
