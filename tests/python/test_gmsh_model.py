"""quadlasso.coarsen() and quadlasso.restore() on Gmsh's current model, in place: the script the
README shows (open a .geo, mesh with frontal quads, coarsen a region, write, restore, write)."""

import json
import math
import os
import signal
import subprocess
import time

import pytest

from conftest import CLI, geo, gmsh, gmsh_state, mesh_model, physical_groups, quads_of_model, quadlasso, snapshot

# plate-hole.geo at size factor 2: 676 quads; the box takes in the hole, so boundary nodes move
# on its circle arcs.
PLATE_REGION = "box:0.5,0.3,2.1,1.9"


def read_msh(path):
    return quadlasso.Mesh.read(path)


def test_coarsen_then_restore_gives_a_valid_coarse_mesh_then_the_original_exactly(session, tmp_path):
    mesh_model("plate-hole")
    original = snapshot()
    gmsh.write(str(tmp_path / "fine.msh"))

    report = quadlasso.coarsen(region=PLATE_REGION, ratio=0.5, log=str(tmp_path / "run.qlog"))
    assert report["removed"] > 0 and report["quads_after"] == report["quads_before"] - report["removed"]
    assert report["removed"] >= report["goal"] - report["tolerance"]
    gmsh.write(str(tmp_path / "coarse.msh"))

    # A valid all-quad mesh with the same physical groups, as Gmsh wrote it.
    coarse = read_msh(tmp_path / "coarse.msh")
    assert coarse.check() == []
    assert coarse.quads.shape[0] == report["quads_after"]
    assert physical_groups() == original["groups"]
    gmsh.model.add("reread")
    gmsh.merge(str(tmp_path / "coarse.msh"))
    names = {(d, t): gmsh.model.getPhysicalName(d, t) for d, t in gmsh.model.getPhysicalGroups()}
    assert names == {k: v[0] for k, v in original["groups"].items()}
    gmsh.model.remove()
    gmsh.model.setCurrent("plate-hole")

    # Quads that share no node with the region's quads are the input's, bit for bit: tag, nodes
    # and their coordinates.
    fine = quads_of_model_from(original)
    xyz = node_coordinates(original)
    x0, y0, x1, y1 = (float(v) for v in PLATE_REGION[4:].split(","))

    def centroid(q):
        pts = [xyz[n] for n in q[1]]
        return sum(p[0] for p in pts) / 4, sum(p[1] for p in pts) / 4

    region_nodes = {n for q in fine.values() if x0 <= centroid(q)[0] <= x1 and y0 <= centroid(q)[1] <= y1 for n in q[1]}
    outside = {t: q for t, q in fine.items() if not region_nodes & set(q[1])}
    now, now_xyz = quads_of_model(), node_coordinates(snapshot())
    assert len(outside) > 300
    for t, q in outside.items():
        assert now.get(t) == q, t
        assert all(now_xyz[n] == xyz[n] for n in q[1]), t

    restored = quadlasso.restore(log=str(tmp_path / "run.qlog"))
    assert restored["passes_before"] == len(report["passes"]) and restored["passes_after"] == 0
    assert restored["quads_after"] == report["quads_before"]
    gmsh.write(str(tmp_path / "again.msh"))
    # The original mesh exactly: node tags and coordinates, quads, lines, points, groups.
    assert snapshot()["nodes"].keys() == original["nodes"].keys()
    for key, (tags, xyz, _) in original["nodes"].items():
        now = snapshot()["nodes"][key]
        assert now[0] == tags and now[1] == xyz, key
    assert snapshot()["elements"] == original["elements"]
    assert (tmp_path / "again.msh").read_bytes() == (tmp_path / "fine.msh").read_bytes()


def node_coordinates(snap):
    out = {}
    for tags, x, _ in snap["nodes"].values():
        for i, t in enumerate(tags):
            out[t] = tuple(x[3 * i:3 * i + 3])
    return out


def quads_of_model_from(snap):
    out = {}
    for (dim, tag), blocks in snap["elements"].items():
        for ty, etags, enodes in blocks:
            if ty == 3:
                for i, e in enumerate(etags):
                    out[int(e)] = (tag, tuple(int(n) for n in enodes[4 * i:4 * i + 4]))
    return out


def test_the_report_has_the_keys_of_the_command_report(session, tmp_path):
    mesh_model("plate-hole")
    gmsh.write(str(tmp_path / "fine.msh"))
    report = quadlasso.coarsen(region=PLATE_REGION, ratio=0.5)
    subprocess.run([CLI, "-q", "coarsen", str(tmp_path / "fine.msh"), "-o", str(tmp_path / "c.msh"), "--region", PLATE_REGION,
                    "--geo", geo("plate-hole"), "--report", str(tmp_path / "r.json")], check=True)
    cli = json.loads((tmp_path / "r.json").read_text())
    assert set(report) == set(cli)
    assert set(report["passes"][0]) == set(cli["passes"][0])
    assert report["input"] == report["output"] == "the Gmsh model 'plate-hole'"
    assert report["geo"] == "the Gmsh model 'plate-hole'"


def test_boundary_nodes_stay_on_the_model_curves_with_their_parameters(session):
    mesh_model("plate-hole")
    quadlasso.coarsen(region=PLATE_REGION, ratio=0.5)
    for dim, tag in gmsh.model.getEntities(1):
        tags, xyz, u = gmsh.model.mesh.getNodes(dim, tag, False, True)
        assert len(u) == len(tags) > 0
        on_curve = gmsh.model.getValue(1, tag, list(u))
        assert max(abs(a - b) for a, b in zip(on_curve, xyz)) < 1e-9, tag
    # Surface nodes keep (u, v) coordinates: Gmsh's own for the nodes that did not move.
    tags, xyz, uv = gmsh.model.mesh.getNodes(2, 1, False, True)
    assert len(uv) == 2 * len(tags)


def test_two_surfaces_of_opposite_orientation_round_trip(session, tmp_path):
    mesh_model("l-bracket")
    original = snapshot()
    quadlasso.coarsen(region="box:0,0,1.5,1", ratio=0.5, log=str(tmp_path / "b.qlog"))
    gmsh.write(str(tmp_path / "coarse.msh"))
    assert read_msh(tmp_path / "coarse.msh").check() == []
    quadlasso.restore(str(tmp_path / "b.qlog"))
    assert snapshot() == original


def test_restoring_the_last_passes_gives_the_shorter_run(session, tmp_path):
    mesh_model("disk", 3)
    r2 = quadlasso.coarsen(region="disk:0,0,0.6", ratio=0.7, max_passes=2, log=str(tmp_path / "two.qlog"))
    assert len(r2["passes"]) == 2
    quadlasso.restore(str(tmp_path / "two.qlog"), passes=1)
    after_one = snapshot()
    quadlasso.restore(str(tmp_path / "two.qlog"))  # the rest: back to the original
    r1 = quadlasso.coarsen(region="disk:0,0,0.6", ratio=0.7, max_passes=1)
    assert len(r1["passes"]) == 1
    assert snapshot() == after_one


def test_a_model_opened_from_a_msh_file_is_coarsened_without_exact_geometry(session, tmp_path):
    mesh_model("disk", 3)
    gmsh.write(str(tmp_path / "disk.msh"))
    gmsh.clear()
    gmsh.open(str(tmp_path / "disk.msh"))
    original = snapshot()
    report = quadlasso.coarsen(region="disk:0,0,0.6", ratio=0.5, log=str(tmp_path / "d.qlog"))
    assert "geo" not in report and report["removed"] > 0
    # With the .geo given, boundary nodes slide on its exact curves.
    quadlasso.restore(str(tmp_path / "d.qlog"))
    assert snapshot() == original
    before = gmsh_state()
    report = quadlasso.coarsen(region="disk:0,0,0.6", ratio=0.5, geo=geo("disk"))
    assert report["geo"].endswith("disk.geo")
    assert gmsh_state() == before  # the .geo's model is gone again


def test_a_size_field_as_a_callable_gives_what_the_same_expression_gives(session, tmp_path):
    mesh_model("disk")
    expression = "0.1+0.2*Step(x-0.3)"
    by_expression = quadlasso.coarsen(size_field=expression, log=str(tmp_path / "e.qlog"))
    gmsh.write(str(tmp_path / "expression.msh"))
    quadlasso.restore(str(tmp_path / "e.qlog"))  # the same input again (Gmsh re-meshing in one process may differ)

    seen = []

    def wanted(xyz):
        seen.append(xyz.shape)
        return 0.1 + 0.2 * (xyz[:, 0] - 0.3 >= 0)

    by_callable = quadlasso.coarsen(size_field=wanted)
    gmsh.write(str(tmp_path / "callable.msh"))
    assert seen and all(len(s) == 2 and s[1] == 3 for s in seen)
    assert by_callable["size_field"] == {"spec": "test_a_size_field_as_a_callable_gives_what_the_same_expression_gives.<locals>.wanted",
                                         "kind": "function", "trigger": 1.5}
    assert by_expression["size_field"]["kind"] == "expression"
    assert by_callable["removed"] == by_expression["removed"] > 0
    assert (tmp_path / "callable.msh").read_bytes() == (tmp_path / "expression.msh").read_bytes()


def test_the_module_and_python_gmsh_share_one_gmsh(session):
    # One libgmsh mapped in this process, the one quadlasso's calls go to.
    with open("/proc/self/maps") as f:
        mapped = {os.path.realpath(line.split()[-1]) for line in f if "libgmsh" in line}
    assert mapped == {quadlasso.gmsh_library()}
    # What Python builds, quadlasso reads; what quadlasso writes, Python sees.
    gmsh.model.add("built-in-python")
    p = [gmsh.model.geo.addPoint(x, y, 0, 0.25) for x, y in ((0, 0), (1, 0), (1, 1), (0, 1))]
    lines = [gmsh.model.geo.addLine(p[i], p[(i + 1) % 4]) for i in range(4)]
    s = gmsh.model.geo.addPlaneSurface([gmsh.model.geo.addCurveLoop(lines)])
    gmsh.model.geo.mesh.setTransfiniteSurface(s)
    for c in lines:
        gmsh.model.geo.mesh.setTransfiniteCurve(c, 9)
    gmsh.model.geo.mesh.setRecombine(2, s)
    gmsh.model.geo.synchronize()
    gmsh.model.addPhysicalGroup(2, [s], 7)
    gmsh.model.mesh.generate(2)
    report = quadlasso.coarsen(region="box:0.2,0.2,0.8,0.8", ratio=0.5)
    assert report["quads_before"] == 64
    assert len(quads_of_model()) == report["quads_after"] < 64
    assert gmsh.model.getCurrent() == "built-in-python"


def test_a_failed_call_leaves_the_model_and_gmsh_as_they_were(session, tmp_path):
    mesh_model("plate-hole")
    gmsh.logger.start()
    original, state = snapshot(), gmsh_state()

    def check(call, error, text):
        with pytest.raises(error) as e:
            call()
        assert text in str(e.value), str(e.value)
        assert "\n" not in str(e.value)
        assert snapshot() == original
        assert gmsh_state() == state
        return e.value

    e = check(lambda: quadlasso.coarsen(region=PLATE_REGION, ratio=1.5), quadlasso.InputError,
              "ratio must be between 0 and 1 (exclusive), not 1.5")
    assert e.exit_code == 2 and isinstance(e, ValueError)
    check(lambda: quadlasso.coarsen(region=PLATE_REGION, ratio=0.5, goal=10), quadlasso.InputError, "give ratio or goal, not both")
    check(lambda: quadlasso.coarsen(), quadlasso.InputError, "give region SPEC or size_field SPEC: what to coarsen")
    check(lambda: quadlasso.coarsen(region=PLATE_REGION, threads=0), quadlasso.InputError, "threads must be at least 1, not 0")
    check(lambda: quadlasso.coarsen(region=PLATE_REGION, method="paving"), quadlasso.InputError, "unknown method 'paving'")
    e = check(lambda: quadlasso.coarsen(region="disk:100,100,0.1"), quadlasso.SpecError, "selects no quad")
    assert e.exit_code == 10
    check(lambda: quadlasso.coarsen(region="physical:nosuch"), quadlasso.SpecError, "nosuch")
    check(lambda: quadlasso.coarsen(size_field="0.1+"), quadlasso.SpecError, "MathEval")
    check(lambda: quadlasso.coarsen(size_field=lambda xyz: -1.0 + 0 * xyz[:, 0]), quadlasso.SpecError,
          "is -1 at (")
    check(lambda: quadlasso.coarsen(size_field=lambda xyz: [1.0]), quadlasso.SpecError, "must return")

    def broken(xyz):
        raise ZeroDivisionError("from the field")

    check(lambda: quadlasso.coarsen(size_field=broken), ZeroDivisionError, "from the field")
    e = check(lambda: quadlasso.coarsen(region=PLATE_REGION, log=str(tmp_path / "no" / "such" / "x.qlog")),
              quadlasso.OutputError, "x.qlog")
    assert e.exit_code == 7
    check(lambda: quadlasso.coarsen(region=PLATE_REGION, geo=str(tmp_path / "missing.geo")), quadlasso.InputError,
          "cannot read")
    # A log of another mesh, one that is not a log, a mesh already restored.
    (tmp_path / "junk.qlog").write_text("not a log\n")
    check(lambda: quadlasso.restore(str(tmp_path / "junk.qlog")), quadlasso.LogError, "junk.qlog")
    check(lambda: quadlasso.restore(str(tmp_path / "missing.qlog")), quadlasso.InputError, "missing.qlog")
    check(lambda: quadlasso.restore(str(tmp_path / "x.qlog"), region="box:0,0,1,1"), quadlasso.InputError,
          "a region restore needs log_out")
    check(lambda: quadlasso.restore(str(tmp_path / "x.qlog"), passes=1, region="box:0,0,1,1", log_out=str(tmp_path / "r.qlog")),
          quadlasso.InputError, "give it or a region, not both")
    check(lambda: quadlasso.restore(str(tmp_path / "x.qlog"), passes=0), quadlasso.InputError, "passes must be at least 1")
    assert not os.path.exists(tmp_path / "junk.msh")
    # A log for a mesh that is no longer the model's.
    quadlasso.coarsen(region=PLATE_REGION, ratio=0.5, log=str(tmp_path / "run.qlog"))
    quadlasso.restore(str(tmp_path / "run.qlog"))
    check(lambda: quadlasso.restore(str(tmp_path / "run.qlog")), quadlasso.LogError, "already the mesh")
    check(lambda: quadlasso.restore(str(tmp_path / "run.qlog"), passes=5), quadlasso.LogError, "already the mesh")
    gmsh.logger.stop()


def test_a_mesh_that_is_not_all_quads_is_refused_with_the_command_message(session):
    gmsh.open(geo("disk"))
    gmsh.option.setNumber("Mesh.MeshSizeFactor", 3)
    gmsh.model.mesh.generate(2)  # triangles
    original = snapshot()
    with pytest.raises(quadlasso.TopologyError) as e:
        quadlasso.coarsen(region="disk:0,0,0.5")
    assert "is not an all-quad surface mesh" in str(e.value) and e.value.exit_code == 5
    assert snapshot() == original


def test_gmsh_must_be_initialised():
    with pytest.raises(quadlasso.GmshError) as e:
        quadlasso.coarsen(region="box:0,0,1,1")
    assert "gmsh.initialize()" in str(e.value)


def test_warnings_are_python_warnings(session):
    mesh_model("disk", 3)
    with pytest.warns(quadlasso.QuadlassoWarning, match="goal"):
        report = quadlasso.coarsen(region="disk:0,0,0.4", goal=100000, max_passes=1)
    assert report["warnings"] and not report["reached"]


def test_threads_is_accepted(session):
    mesh_model("disk", 3)
    a = quadlasso.coarsen(region="disk:0,0,0.5", ratio=0.5, threads=2)
    assert a["removed"] > 0
    with pytest.raises(TypeError):
        quadlasso.coarsen(region="disk:0,0,0.5", threads=1.5)
    assert math.isfinite(a["seconds"])


def test_ctrl_c_stops_the_run_between_passes_and_leaves_the_model(session):
    mesh_model("plate-hole")
    original = snapshot()
    # A signal while the library works (no Python code runs then): Python notes it, and its
    # handler runs, raising KeyboardInterrupt as Ctrl-C's does, when the pass ends.
    def interrupt(*_):
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGALRM, interrupt)
    signal.setitimer(signal.ITIMER_REAL, 0.01)
    try:
        with pytest.raises(KeyboardInterrupt):
            quadlasso.coarsen(region=PLATE_REGION, ratio=0.5)
            time.sleep(5)  # not reached unless the run ended before the signal came
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    assert snapshot() == original


def test_the_current_model_needs_a_name_of_its_own(session):
    mesh_model("disk", 3)
    gmsh.model.add("disk")  # a second model of that name, now the current one
    with pytest.raises(quadlasso.InputError, match="Gmsh has 2 models named 'disk'"):
        quadlasso.coarsen(region="disk:0,0,0.5")


def logger_running():
    # Starting a running logger logs a warning into it (Gmsh 4.8 has no query); stop it again
    # if this started it.
    gmsh.logger.start()
    running = any("Logger already started" in line for line in gmsh.logger.get())
    if not running:
        gmsh.logger.stop()
    return running


def test_the_logger_is_left_running_or_stopped_as_it_was(session):
    mesh_model("disk", 3)
    assert not logger_running()
    quadlasso.coarsen(region="disk:0,0,0.5", ratio=0.5)
    assert not logger_running()
    gmsh.logger.start()
    quadlasso.coarsen(region="disk:0,0,0.5", ratio=0.5)
    assert logger_running()
    gmsh.logger.stop()


def test_restoring_a_region_brings_back_its_quads_and_the_rest_log_the_rest(session, tmp_path):
    # The plate coarsened round the hole and at its far end; the part round the hole restored.
    mesh_model("plate-hole")
    original = snapshot()
    quadlasso.coarsen(region="box:0,0,2.3,2+box:2.8,0,4,2", ratio=0.4, log=str(tmp_path / "c.qlog"))
    coarse_quads = quads_of_model()
    r = quadlasso.restore(str(tmp_path / "c.qlog"), region="disk:1.3,1.1,0.9", log_out=str(tmp_path / "rest.qlog"))
    assert 0 < r["undone"] <= r["groups"] and r["in_region"] > 0 and r["quads_after"] > r["quads_before"]
    gmsh.write(str(tmp_path / "partly.msh"))
    assert read_msh(tmp_path / "partly.msh").check() == []
    assert len(quads_of_model()) == r["quads_after"]
    # Every original quad near the hole is back, tags and nodes and coordinates.
    fine, xyz = quads_of_model_from(original), node_coordinates(original)
    now, now_xyz = quads_of_model(), node_coordinates(snapshot())
    near = [t for t, q in fine.items()
            if math.hypot(sum(xyz[n][0] for n in q[1]) / 4 - 1.3, sum(xyz[n][1] for n in q[1]) / 4 - 1.1) <= 0.9]
    assert len(near) > 50
    for t in near:
        assert now.get(t) == fine[t], t
        assert all(now_xyz[n] == xyz[n] for n in fine[t][1]), t
    # The far end stays as coarsened, and the rest log restores the original exactly.
    far = [t for t, q in fine.items() if sum(xyz[n][0] for n in q[1]) / 4 > 2.9]
    assert sum(t in coarse_quads for t in far) < len(far)
    assert {t: now.get(t) for t in far} == {t: coarse_quads.get(t) for t in far}
    # Coarsening again elsewhere continues the rest log: one restore leads back to the original.
    quadlasso.coarsen(region="box:0,0,0.9,2", ratio=0.5, log=str(tmp_path / "again.qlog"), chain=str(tmp_path / "rest.qlog"))
    assert len(quads_of_model()) < r["quads_after"]
    done = quadlasso.restore(str(tmp_path / "again.qlog"))
    assert done["passes_after"] == 0
    assert snapshot() == original
    with pytest.raises(quadlasso.InputError, match="chain goes with log"):
        quadlasso.coarsen(region="box:0,0,0.9,2", chain=str(tmp_path / "rest.qlog"))
