"""workflows/coarsen-in-gmsh: the example Gmsh script with quadlasso as one of its steps."""

import json
import os
import subprocess
import sys

from conftest import PYTHON_DIR, SOURCE_DIR, geo, quadlasso

SCRIPT = os.path.join(SOURCE_DIR, "workflows", "coarsen-in-gmsh")


def run(*args, cwd):
    env = dict(os.environ, PYTHONPATH=PYTHON_DIR)
    return subprocess.run([SCRIPT, *args], cwd=cwd, env=env, capture_output=True, text=True)


def test_it_writes_the_fine_and_coarse_meshes_the_log_and_the_report(tmp_path):
    r = run(geo("plate-hole"), "--region", "box:0.5,0.3,2.1,1.9", "--ratio", "0.5", "--size-factor", "2", "-o", "out",
            cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = tmp_path / "out"
    assert sorted(os.listdir(out)) == ["plate-hole.coarse.msh", "plate-hole.msh", "plate-hole.qlog", "plate-hole.report.json"]
    report = json.loads((out / "plate-hole.report.json").read_text())
    coarse = quadlasso.Mesh.read(out / "plate-hole.coarse.msh")
    assert coarse.check() == [] and report["removed"] > 0
    assert "restores out/plate-hole.msh exactly" in r.stdout


def test_bad_input_gives_one_line_the_exit_code_and_no_files(tmp_path):
    r = run(geo("plate-hole"), "--region", "box:50,50,60,60", "--size-factor", "3", "-o", "out", cwd=tmp_path)
    assert r.returncode == 10
    assert r.stderr.strip().count("\n") == 0 and "selects no quads" in r.stderr
    assert os.listdir(tmp_path / "out") == []
    r = run(str(tmp_path / "missing.geo"), "--region", "box:0,0,1,1", cwd=tmp_path)
    assert r.returncode == 3 and "cannot read" in r.stderr


def test_help_says_what_it_does_without_building_anything(tmp_path):
    r = subprocess.run([sys.executable, SCRIPT, "--help"], cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode == 0 and "Example" in r.stdout
    assert os.listdir(tmp_path) == []
