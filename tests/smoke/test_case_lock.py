"""Every verb that writes into a case holds its lock (:mod:`foamcouple.run_lock`): while one ``foamcouple run`` —
coupled, gas-only or box — has the case, a second run, ``post``, ``clean`` and ``setup --force`` are each one line
(exit 2) and change nothing. Real runs through the CLI; the first run is paused (SIGSTOP) as soon as it holds the
lock, so the second verbs meet it running however fast or slow the machine is, and then it goes on to its end.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from foamcouple.case import Case
from tests.conftest import foamcouple_cli, hang_guard

SMALL_GAS = ("geometry.cells_radial=4", "geometry.cells_axial=8")
HANG_GUARD_S = hang_guard(2)  # a hang guard only: the lock is taken within ~2 s of the start on a quiet machine


def _start_paused(case: Path) -> subprocess.Popen:
    """``foamcouple run CASE`` in the background, stopped (SIGSTOP) once it holds the case's lock."""
    run = subprocess.Popen([sys.executable, "-m", "foamcouple.cli", "run", str(case)], stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True)
    began = time.monotonic()
    while Case(case).running_pid != run.pid:
        assert run.poll() is None, run.communicate()
        assert time.monotonic() - began < HANG_GUARD_S, "the run never took its lock"
        time.sleep(0.02)
    os.kill(run.pid, signal.SIGSTOP)
    return run


def _refused(*args: str) -> str:
    proc = foamcouple_cli(*args)
    lines = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(lines) == 1 and lines[0].startswith("foamcouple: "), proc.stderr
    assert "another 'foamcouple run'" in lines[0], lines[0]
    return lines[0]


def _files(case: Path) -> dict[str, bytes]:
    return {str(p.relative_to(case)): p.read_bytes() for p in sorted(case.rglob("*")) if p.is_file()}


def _setup(case: Path, scene: str, *overrides: str) -> None:
    proc = foamcouple_cli("setup", scene, "-o", str(case), *overrides)
    assert proc.returncode == 0, proc.stderr


@pytest.mark.parametrize("scene, overrides", [
    pytest.param("box", ("box.cells=4", "particles.parcels=2000"), id="box"),
    pytest.param("riser", (*SMALL_GAS, "coupling.mode=off"), id="gas-only", marks=pytest.mark.openfoam),
])
def test_while_a_run_holds_the_case_no_other_verb_writes_into_it(tmp_path, scene, overrides):
    case = tmp_path / "case"
    _setup(case, scene, *overrides)
    first = _start_paused(case)
    try:
        before = _files(case)
        _refused("run", str(case))
        _refused("post", str(case))
        _refused("clean", str(case))
        _refused("setup", scene, "-o", str(case), "--force", *overrides)
        assert _files(case) == before  # none of them wrote, moved or removed a file
    finally:
        os.kill(first.pid, signal.SIGCONT)
    stdout, stderr = first.communicate(timeout=HANG_GUARD_S)
    assert first.returncode == 0, stderr
    assert (case / "postProcessing" / "foamcouple" / "summary.json").is_file()
    assert foamcouple_cli("post", str(case)).returncode == 0  # the lock went with the run


@pytest.mark.openfoam
def test_a_coupled_run_holds_the_case_and_a_killed_one_lets_it_go(tmp_path):
    case = tmp_path / "case"
    _setup(case, "riser", *SMALL_GAS, "particles.parcels=200", "coupling.max_iterations=1")
    first = _start_paused(case)
    try:
        _refused("run", str(case))
        _refused("setup", "riser", "-o", str(case), "--force", *SMALL_GAS)
    finally:
        first.kill()
        first.communicate()
    assert Case(case).running_pid is None
    proc = foamcouple_cli("status", str(case), "--json")
    assert proc.returncode == 0 and json.loads(proc.stdout)["state"] != "running", proc.stdout
