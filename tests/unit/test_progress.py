"""The run's reporter (issue 15, items 2 and the live status): log.foamcouple, progress lines off a terminal,
status.json's contract and its end on a failure or an interrupt, a box run reporting like the others; the bar's
amount in its unit, rate and time left and the table's rows (issue 33, item 3; on a real terminal:
tests/smoke/test_terminal_progress.py)."""

from __future__ import annotations

import json
import math
import re
import warnings

import pytest
from rich.progress import Progress

from foamcouple.case import Case
from foamcouple.box import run_box
from foamcouple.errors import FoamcoupleError, FoamcoupleWarning, warn
from foamcouple.coupling.console import ConsoleTable
from foamcouple.progress import PHASES, PROGRESS_INTERVAL_ENV, STATES, PaceColumn, RunReport
from foamcouple.scene import Scene, load_scene

#: The status.json contract that ``foamcouple status`` / ``monitor`` read (key -> type).
STATUS_KEYS = {"case": str, "pid": int, "host": str, "command": str, "started": str, "updated": str, "state": str,
               "phase": str, "iteration": int, "max_iterations": int, "gas_iterations": int,
               "gas_max_iterations": int, "residuals": dict, "gas_tolerance": float, "coupling_tolerance": float,
               "converged": (bool, type(None)), "wall_time_s": float, "iteration_wall_times_s": list,
               "message": str}


def _status(case: Case) -> dict:
    return json.loads(case.status_file.read_text())


def _assert_contract(status: dict) -> None:
    assert set(status) == set(STATUS_KEYS)
    for key, kind in STATUS_KEYS.items():
        assert isinstance(status[key], kind), (key, status[key])
    assert status["state"] in STATES and status["phase"] in PHASES


def test_the_status_follows_the_phases_and_ends_finished(tmp_path):
    case = Case(tmp_path)
    with RunReport.for_scene(Scene(), case, max_iterations=12) as report:
        assert _status(case)["state"] == "running" and _status(case)["phase"] == "prepare"
        report.begin_iteration(0)
        report.phase("gas")
        running = _status(case)
        report.update(throttle=True, gas_iterations=7, residuals={"p": 0.5})  # within 2 s of the last write
        assert _status(case)["gas_iterations"] == 0
        report.phase("track")
        assert _status(case)["gas_iterations"] == 7 and _status(case)["residuals"] == {"p": 0.5}
        report.wall_time(30.0)  # a resumed run's earlier invocations
    _assert_contract(running)
    assert running["phase"] == "gas" and running["iteration"] == 0 and running["max_iterations"] == 12
    assert running["gas_max_iterations"] == 2000 and running["gas_tolerance"] == 1e-4
    assert running["case"] == str(tmp_path)
    done = _status(case)
    _assert_contract(done)
    assert done["state"] == "finished" and done["phase"] == "done" and done["message"] == ""
    assert done["wall_time_s"] >= 30.0


@pytest.mark.parametrize("error, state, says", [
    (FoamcoupleError("gas solver simpleFoam failed: bad\nthing"), "failed",
     "gas solver simpleFoam failed: bad\\nthing"),
    (KeyboardInterrupt(), "interrupted", "interrupted"),
])  # fmt: skip
def test_an_exception_ends_the_status_and_propagates(tmp_path, error, state, says):
    with pytest.raises(type(error)):
        with RunReport(Case(tmp_path)) as report:
            report.phase("track")
            raise error
    status = _status(Case(tmp_path))
    _assert_contract(status)
    assert status["state"] == state and status["message"] == says and status["phase"] == "track"
    assert Case(tmp_path).log_file.read_text().splitlines()[-1] == f"foamcouple: {says}"


def test_the_log_gets_a_header_per_invocation_the_lines_and_the_warnings(tmp_path, capsys):
    for run in range(2):
        with warnings.catch_warnings(record=True) as caught, RunReport(Case(tmp_path)) as report:
            warnings.simplefilter("always")
            report.say(f"row {run}")
            report.say("not converged", error=True)
            warn("a result to look at")
        assert [str(w.message) for w in caught] == ["a result to look at"]  # still issued as before
    lines = Case(tmp_path).log_file.read_text().splitlines()
    assert [line.startswith("=== ") and " (pid " in line for line in lines] == [True, False, False, False] * 2
    assert lines[1:4] == ["row 0", "not converged", "foamcouple: warning: a result to look at"]
    assert capsys.readouterr().out == "row 0\nrow 1\n"


def test_off_a_terminal_progress_goes_to_stderr_in_lines(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv(PROGRESS_INTERVAL_ENV, "0")
    with RunReport(Case(tmp_path), terminal=False) as report:
        report.begin_iteration(3)
        report.note("tracking started")
        with report.task("particles", 4) as task:
            task.advance()
            task.update(4)
    err = capsys.readouterr().err.splitlines()
    assert err == ["foamcouple: iteration 3: tracking started", "foamcouple: iteration 3: particles: 1/4 (25 %)",
                   "foamcouple: iteration 3: particles: 4/4 (100 %)"]
    assert Case(tmp_path).log_file.read_text().count("particles: ") == 2  # timestamped there


def test_a_task_in_simulated_seconds_says_its_unit_and_the_iteration_once(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv(PROGRESS_INTERVAL_ENV, "0")
    with RunReport(Case(tmp_path), terminal=False) as report:
        report.begin_iteration(0)
        with report.task("particles", 200 * 0.002, unit="s") as task:
            task.update(50 * 0.002)
            task.update(200 * 0.002)
    assert capsys.readouterr().err.splitlines() == ["foamcouple: iteration 0: particles: 0.100/0.400 s (25 %)",
                                                    "foamcouple: iteration 0: particles: 0.400/0.400 s (100 %)"]


def test_a_counted_bar_shows_its_rate_and_time_left_then_the_time_it_took():
    now = [0.0]
    bar = Progress(get_time=lambda: now[0], disable=True)
    handle = bar.add_task("particles", total=0.4)
    pace = PaceColumn("s")
    assert pace.render(bar.tasks[0]).plain == "? s/s  ? left"
    for now[0] in (1.0, 2.0):
        bar.update(handle, completed=0.1 * now[0])
    assert pace.render(bar.tasks[0]).plain == "0.1 s/s  0:00:02 left"
    now[0] = 4.0
    bar.update(handle, completed=0.4)
    assert pace.render(bar.tasks[0]).plain == PaceColumn(None).render(bar.tasks[0]).plain == "0:00:04"


def test_the_table_rows_are_aligned_with_the_first_iteration_s_unknown_changes(capsys):
    table = ConsoleTable("riser")
    row = dict(iteration=0, gas_iterations=48, res_p=9.93e-5, dU=math.nan, dalpha=math.nan, dalpha_noise=0.313,
               dsource=1.0, dsource_noise=0.18, parcels=101, collisions=599.0, t_gas=0.5, t_move=20.1,
               t_collide=0.0, t_write=0.5)
    table.row(row)
    table.row(row | dict(iteration=1, dU=0.0945, dalpha=0.574))
    _, first, second = capsys.readouterr().out.splitlines()
    assert "nan" not in first and len(first) == len(second)
    assert [m.end() for m in re.finditer(r"\S+", first)] == [m.end() for m in re.finditer(r"\S+", second)]


def test_progress_lines_wait_for_the_interval_and_a_quiet_report_prints_none(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv(PROGRESS_INTERVAL_ENV, "3600")
    with RunReport(Case(tmp_path), terminal=False) as report, report.task("gas", 1.0, counted=False) as task:
        task.update(0.5, "p 1e-3")
    monkeypatch.setenv(PROGRESS_INTERVAL_ENV, "0")
    quiet = RunReport(progress=False, terminal=False)
    with quiet.task("gas", 1.0, counted=False) as task:
        task.update(0.5, "p 1e-3")
    quiet.note("started")
    assert capsys.readouterr().err == ""


def test_a_bad_interval_is_a_one_line_error(monkeypatch):
    monkeypatch.setenv(PROGRESS_INTERVAL_ENV, "soon")
    with pytest.raises(FoamcoupleError, match=PROGRESS_INTERVAL_ENV):
        RunReport()


def test_an_unknown_phase_or_status_key_is_refused():
    report = RunReport()
    with pytest.raises(ValueError, match="valid: prepare"):
        report.phase("meshing")
    with pytest.raises(ValueError, match="unknown status keys"):
        report.update(iterations=3)


def test_a_box_run_reports_like_the_others(tmp_path, capsys):
    scene = load_scene("box").replace(**{"box.end_time": 0.01, "particles.parcels": 200})
    run_box(scene, Case(tmp_path))
    status = _status(Case(tmp_path))
    _assert_contract(status)
    assert status["state"] == "finished" and status["iteration"] == 1 and status["converged"] is None
    log = Case(tmp_path).log_file.read_text()
    assert "foamcouple: box babovsky_pairs: 200 parcels" in log and "box started" in log


def test_a_failed_box_run_ends_failed(tmp_path):
    # Txx = 1e10 passes the scene's sub-cycle check (nu0 at the scene's temperature) but its drawn cells need more
    # sub-cycles than a step may take: the kernel refuses the run (a particle larger than a cell, this test's
    # failure before issue 32, is now refused by the scene)
    scene = load_scene("box").replace(**{"box.end_time": 0.01, "box.cells": 2, "particles.parcels": 300,
                                         "box.Txx": 1e10})
    with pytest.raises(FoamcoupleError, match=r"sub-cycles \(limit 100000\)"):
        run_box(scene, Case(tmp_path))
    status = _status(Case(tmp_path))
    assert status["state"] == "failed" and "lower particles.dt" in status["message"]


def test_the_box_warnings_reach_the_log(tmp_path):
    scene = load_scene("box").replace(**{
        "collisions.scheme": "nanbu_babovsky", "collisions.g0": "CarnahanStarling", "box.volume_fraction": 0.3,
        "particles.parcels": 1280, "box.cells": 4, "box.end_time": 0.002})  # fmt: skip
    with pytest.warns(FoamcoupleWarning):
        run_box(scene, Case(tmp_path))
    assert "foamcouple: warning: collisions.scheme = 'nanbu_babovsky' undercounts" in Case(tmp_path).log_file.read_text()
