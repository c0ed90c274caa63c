"""What an OpenFOAM user expects around a run (issue 15, items 1, 2, 5 and the live status), end to end through
the CLI with real OpenFOAM on a tiny riser (20 x 20 cells, 300 parcels, 2 outer iterations of 60 SIMPLE
iterations): a log per gas solve, ``log.foamcouple``, plain progress lines off a terminal, ``status.json``,
and OpenFOAM's failures as one readable line."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from foamcouple.coupling.console import HEADER
from tests.conftest import foamcouple_cli

pytestmark = pytest.mark.openfoam

TINY = ("particles.parcels=300", "geometry.cells_axial=20", "gas.max_iterations=60", "coupling.max_iterations=2",
        "coupling.warmup_time=0.2", "coupling.rewarm_time=0.1", "coupling.averaging_time=0.2")
QUICK_LINES = dict(os.environ, FOAMCOUPLE_PROGRESS_INTERVAL="0.02")


def _status(case: Path) -> dict:
    return json.loads((case / "postProcessing" / "foamcouple" / "status.json").read_text())


def _set_up(case: Path, *overrides: str) -> Path:
    proc = foamcouple_cli("setup", "riser", "-o", str(case), *overrides)
    assert proc.returncode == 0, proc.stderr
    return case


@pytest.fixture(scope="module")
def coupled(tmp_path_factory) -> tuple[Path, subprocess.CompletedProcess]:
    """The tiny two-way riser, run once (stdout and stderr captured: not a terminal)."""
    case = _set_up(tmp_path_factory.mktemp("logs") / "two-way", *TINY)
    proc = foamcouple_cli("run", str(case), env=QUICK_LINES)
    assert proc.returncode in (0, 3), proc.stderr
    return case, proc


def test_every_gas_solve_keeps_its_log_and_the_latest_is_log_simplefoam(coupled):
    case, _ = coupled
    assert sorted(p.name for p in case.glob("log.simpleFoam*")) == ["log.simpleFoam", "log.simpleFoam.0",
                                                                     "log.simpleFoam.1"]
    first, second = (case / "log.simpleFoam.0").read_text(), (case / "log.simpleFoam.1").read_text()
    assert "\nTime = 1\n" in first and "\nTime = 61\n" in second and "\nTime = 61\n" not in first
    latest = case / "log.simpleFoam"
    assert latest.read_text() == second
    assert not os.path.samefile(latest, case / "log.simpleFoam.1")  # a copy: rewriting one leaves the other


def test_log_foamcouple_holds_the_header_the_table_and_the_end(coupled):
    case, proc = coupled
    lines = (case / "log.foamcouple").read_text().splitlines()
    assert lines[0].startswith("=== ") and f"run {case}" in lines[0]
    rows = [line for line in proc.stdout.splitlines() if line.startswith("   ")]
    assert len(rows) == 2 and HEADER in lines and all(row in lines for row in rows)
    assert "foamcouple: warning: simpleFoam reached gas.max_iterations=60" in "\n".join(lines)
    assert lines[-1].startswith("foamcouple: NOT converged after 2 outer iterations") == (proc.returncode == 3)


def test_off_a_terminal_each_phase_says_a_line_on_stderr(coupled):
    _, proc = coupled
    err = proc.stderr
    for line in ("foamcouple: iteration 0: simpleFoam started from time 0",
                 "foamcouple: iteration 0: tracking started", "foamcouple: iteration 0: tracking finished",
                 "foamcouple: iteration 1: simpleFoam started from time 60",
                 "foamcouple: iteration 1: simpleFoam stopped without meeting residualControl after 60 iterations (p "):
        assert line in err, line
    during = [line for line in err.splitlines() if line.startswith("foamcouple: iteration 1: simpleFoam [two-way]: ")]
    assert during and all(" %  it " in line and " p " in line for line in during[1:]), err
    tracking = [line for line in err.splitlines() if line.startswith("foamcouple: iteration 0: particles: ")]
    assert tracking and all(re.search(r": \d\.\d{3}/0\.400 s \(\d+ %\)$", line) for line in tracking), err
    assert all(len(re.findall(r"\biteration \d", line)) <= 1 for line in err.splitlines()), err  # said once


def test_the_status_of_a_finished_run(coupled):
    case, proc = coupled
    status = _status(case)
    assert status["state"] == "finished" and status["phase"] == "done" and status["message"] == ""
    assert status["iteration"] == 2 and status["max_iterations"] == 2 and len(status["iteration_wall_times_s"]) == 2
    assert status["gas_iterations"] == 60 and status["gas_max_iterations"] == 60 and status["residuals"]["p"] > 0
    assert status["converged"] is (proc.returncode == 0) and status["case"] == str(case)
    assert status["wall_time_s"] >= sum(status["iteration_wall_times_s"]) * 0.99
    assert status["command"].startswith("foamcouple run ") and status["pid"] != os.getpid()


def test_a_resumed_run_numbers_on_and_keeps_the_earlier_logs(coupled, tmp_path):
    case = tmp_path / "resumed"
    shutil.copytree(coupled[0], case)
    earlier = {name: (case / name).read_bytes() for name in ("log.simpleFoam.0", "log.simpleFoam.1")}
    scene = case / "scene.toml"
    scene.write_text(scene.read_text().replace("max_iterations = 2\n", "max_iterations = 3\n", 1))  # coupling's
    proc = foamcouple_cli("run", str(case))
    assert proc.returncode in (0, 3), proc.stderr
    assert {name: (case / name).read_bytes() for name in earlier} == earlier
    assert (case / "log.simpleFoam").read_text() == (case / "log.simpleFoam.2").read_text()
    log = (case / "log.foamcouple").read_text()
    second_run = log[log.rindex("=== "):].splitlines()
    assert log.count("=== ") == 2 and f"foamcouple: resuming {case} after outer iteration 1" in second_run
    assert second_run.index(HEADER) < next(i for i, line in enumerate(second_run) if line.startswith("   2 "))
    status = _status(case)
    assert status["iteration"] == 3 and len(status["iteration_wall_times_s"]) == 3
    assert status["iteration_wall_times_s"][:2] == _status(coupled[0])["iteration_wall_times_s"]


def _one_line(proc: subprocess.CompletedProcess) -> str:
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert lines[-1].startswith("foamcouple: ") and "#0" not in proc.stderr and "Foam::error" not in proc.stderr
    return lines[-1]


def test_a_missing_field_file_is_openfoam_s_message_with_its_place_and_the_log(tmp_path):
    case = _set_up(tmp_path / "no-epsilon", *TINY)
    (case / "0" / "epsilon").unlink()
    line = _one_line(foamcouple_cli("run", str(case)))
    assert line.startswith('foamcouple: gas solver simpleFoam failed: cannot find file "0/epsilon" (')
    assert line.endswith(f".C:{line.rsplit('.C:', 1)[1].split(')')[0]}); full log: {case / 'log.simpleFoam.0'}")
    status = _status(case)
    assert status["state"] == "failed" and status["phase"] == "gas" and status["iteration"] == 0
    assert status["message"] == line.removeprefix("foamcouple: ")
    assert (case / "log.foamcouple").read_text().splitlines()[-1] == line


def test_a_broken_dictionary_entry_names_the_entry_and_the_file(tmp_path):
    case = _set_up(tmp_path / "gas", "coupling.mode=off", "geometry.cells_axial=20", "gas.max_iterations=5")
    schemes = case / "system" / "fvSchemes"
    schemes.write_text(schemes.read_text().replace("div(phi,U)", "div(phi,UU)"))
    line = _one_line(foamcouple_cli("run", str(case)))
    assert line.startswith("foamcouple: gas solver simpleFoam failed: Entry 'div(phi,U)' not found in dictionary "
                           "\"system/fvSchemes.divSchemes\"; file: system/fvSchemes.divSchemes from line ")
    assert "(dictionary.C:" in line and line.endswith(f"); full log: {case / 'log.simpleFoam'}")
    assert _status(case)["state"] == "failed"


def test_allrun_reproduces_the_gas_run_with_a_log_per_application(tmp_path):
    case = _set_up(tmp_path / "gas", "coupling.mode=off", "geometry.cells_axial=20")
    copy = tmp_path / "by-allrun"
    shutil.copytree(case, copy)
    assert foamcouple_cli("run", str(case)).returncode == 0
    (copy / "log.simpleFoam.0").write_text("an outer iteration's log")
    os.link(copy / "log.simpleFoam.0", copy / "log.simpleFoam")  # as a coupled run killed mid-solve leaves it
    proc = subprocess.run(["./Allrun"], cwd=copy, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert (copy / "log.simpleFoam.0").read_text() == "an outer iteration's log"
    for app in ("blockMesh", "checkMesh", "simpleFoam"):
        assert (copy / f"log.{app}").is_file(), app

    def converged(log: Path) -> str:
        return next(line for line in log.read_text().splitlines() if "solution converged in" in line)

    assert converged(copy / "log.simpleFoam") == converged(case / "log.simpleFoam")
    assert _status(case)["converged"] is True and _status(case)["iteration"] == 1
