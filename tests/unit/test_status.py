"""``foamcouple status``'s wording (issue 33, item 10): one outer iteration in the singular, an interrupted run
said interrupted once, no wall time for a case never run and no "so far" for a finished one (the statuses of
real runs: tests/smoke/test_run_tools.py)."""

from __future__ import annotations

import pytest

from foamcouple.status import format_status


def _status(**fields) -> dict:
    """A case_status() dict of a coupled riser stopped after one of three outer iterations, changed by ``fields``."""
    return {
        "case": "runs/riser", "scene": "riser", "kind": "riser", "coupling_mode": "two-way", "state": "interrupted",
        "pid": 4242, "phase": None, "iteration": 1, "iterations_done": 1, "max_iterations": 3, "gas_iterations": 48,
        "gas_max_iterations": 2000, "residuals": {"p": 9.9e-5}, "gas_tolerance": 1e-4, "coupling_tolerance": 0.02,
        "changes": {}, "converged": None, "convergence_failures": None, "wall_time_s": 40.0,
        "mean_iteration_time_s": 40.0, "iterations_left_at_most": 2, "time_left_at_most_s": 80.0,
        "message": "interrupted", "updated": "2026-01-01T00:00:00+00:00",
    } | fields


def test_an_interrupted_run_is_said_interrupted_once_and_one_iteration_in_the_singular():
    lines = format_status(_status()).splitlines()
    assert lines[1] == "state      interrupted (stopped before its end) after 1 outer iteration"
    assert lines[-2] == "wall time  40 s so far, 40 s per outer iteration"
    assert format_status(_status(iterations_left_at_most=1)).splitlines()[-1].startswith(
        "left       at most 1 outer iteration, at most ~80 s; ")


@pytest.mark.parametrize("state, message, says", [
    ("failed", "simpleFoam failed: bad", "FAILED after 2 outer iterations: simpleFoam failed: bad"),
    ("finished", "", "finished after 2 outer iterations"),
])  # fmt: skip
def test_a_failed_run_keeps_its_message_and_a_finished_one_took_its_wall_time(state, message, says):
    lines = format_status(_status(state=state, iterations_done=2, message=message)).splitlines()
    assert lines[1] == f"state      {says}"
    assert lines[-2].startswith("wall time  40 s" + (", " if state == "finished" else " so far, "))


def test_a_case_never_run_has_no_wall_time():
    text = format_status(_status(state="not run", iterations_done=0, residuals={}, wall_time_s=None,
                                 mean_iteration_time_s=None, message=""))
    assert text.splitlines()[-1] == "state      not run yet: 'foamcouple run runs/riser' starts it"
    assert "wall time" not in text and "?" not in text
