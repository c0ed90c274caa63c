"""A case's ``./Allrun`` is the case's run and ``./Allclean`` undoes it (issue 33, item 2): on a copied coupled
case ``./Allrun`` (the mesh, ``foamcouple run .``, ``foamcouple post .``) gives the summary ``foamcouple run`` and
``foamcouple post`` give, timings aside; ``./Allclean`` then leaves the tree a fresh setup writes; ``./Allrun gas``
is the gas alone; without foamcouple Allrun stops with one line before meshing."""

from __future__ import annotations

import hashlib
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import foamcouple_cli

pytestmark = pytest.mark.openfoam

TINY = ("geometry.cells_radial=4", "geometry.cells_axial=8", "particles.parcels=200", "coupling.max_iterations=1",
        "coupling.warmup_time=0.2", "coupling.rewarm_time=0.1", "coupling.averaging_time=0.2")
#: summary.json's keys that are timings or say when and where it ran
NOT_COMPARED = ("wall_time_s", "provenance")


def _tree(case: Path) -> dict[str, str]:
    """Case-relative path -> sha256 of every file."""
    return {str(path.relative_to(case)): hashlib.sha256(path.read_bytes()).hexdigest()
            for path in sorted(case.rglob("*")) if path.is_file()}


def _summary(case: Path) -> dict:
    summary = json.loads((case / "postProcessing" / "foamcouple" / "summary.json").read_text())
    return {key: value for key, value in summary.items() if key not in NOT_COMPARED}


def _same(a, b) -> bool:
    """Equal JSON values, NaN equal to NaN."""
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(map(_same, a, b))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return a == b


def _env(path: str) -> dict[str, str]:
    return dict(os.environ, PATH=path)


@pytest.fixture(scope="module")
def fresh(tmp_path_factory) -> Path:
    case = tmp_path_factory.mktemp("allrun") / "fresh"
    assert foamcouple_cli("setup", "riser", "-o", str(case), *TINY).returncode == 0
    return case


def test_allrun_gives_the_summary_of_foamcouple_run_and_allclean_the_tree_of_setup(fresh, tmp_path):
    by_script, by_verb = tmp_path / "script", tmp_path / "verb"
    for copy in (by_script, by_verb):
        shutil.copytree(fresh, copy)
    foamcouple_on_path = _env(f"{Path(sys.executable).parent}:{os.environ['PATH']}")
    proc = subprocess.run(["./Allrun"], cwd=by_script, capture_output=True, text=True, env=foamcouple_on_path)
    assert proc.returncode in (0, 3), proc.stdout[-2000:] + proc.stderr[-2000:]
    assert foamcouple_cli("run", str(by_verb)).returncode in (0, 3)
    assert foamcouple_cli("post", str(by_verb)).returncode == 0
    script, verb = _summary(by_script), _summary(by_verb)
    assert script.keys() == verb.keys()
    assert [key for key in script if not _same(script[key], verb[key])] == []
    proc = subprocess.run(["./Allclean"], cwd=by_script, capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stderr == ""
    assert _tree(by_script) == _tree(fresh)


def test_allrun_gas_is_the_gas_solve_alone(fresh, tmp_path):
    copy = tmp_path / "gas"
    shutil.copytree(fresh, copy)
    proc = subprocess.run(["./Allrun", "gas"], cwd=copy, capture_output=True, text=True,
                          env=_env(f"{Path(sys.executable).parent}:{os.environ['PATH']}"))
    assert proc.returncode == 0, proc.stderr
    assert "End" in (copy / "log.simpleFoam").read_text()
    assert not (copy / "postProcessing" / "foamcouple").exists()
    proc = subprocess.run(["./Allrun", "particles"], cwd=copy, capture_output=True, text=True)
    assert proc.returncode == 2
    assert proc.stderr == "Allrun: no step 'particles' (steps: run, the default; gas: the gas alone)\n"


def test_allrun_without_foamcouple_says_how_to_find_it_in_one_line(tmp_path):
    case = tmp_path / "one-way"
    assert foamcouple_cli("setup", "riser", "-o", str(case), *TINY, "coupling.mode=one-way").returncode == 0
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "FOAMCOUPLE")}
    proc = subprocess.run(["./Allrun"], cwd=case, capture_output=True, text=True, env=dict(env, PATH="/usr/bin:/bin"))
    assert proc.returncode == 1
    assert proc.stderr == ("Allrun: cannot find foamcouple: put foamcouple on PATH or set FOAMCOUPLE "
                           "(or run './Allrun gas')\n")
    assert not (case / "log.blockMesh").exists()
