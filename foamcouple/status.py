"""``foamcouple status DIR``: where a run of a case stands — running or not, outer iteration and phase, the gas
residuals, the coupling changes against their tolerance and noise, converged or not, wall time so far and what
is left.

It reads what the run writes as it goes and changes nothing: the live status file
(:attr:`foamcouple.case.Case.status_file`, rewritten at every phase), the outer iterations (``history.csv``,
read leniently: :meth:`foamcouple.case.Case.history`), the final summary (``coupling.json``, or ``summary.json``
of a gas-only or box run) and the case lock (:attr:`foamcouple.case.Case.running_pid`: a run whose status says
``running`` but whose lock nobody holds was stopped without finishing, and resumes with ``foamcouple run``).
"""

from __future__ import annotations

import math

from foamcouple.case import Case
from foamcouple.case.reading import json_or_none
from foamcouple.errors import one_line
from foamcouple.foam.solver_log import controlled_fields

#: The coupling changes of history.csv that the convergence test holds against coupling.tolerance, each with
#: the Monte Carlo noise column it is also held against ("" when it has none).
CHANGES = (("dU", ""), ("dalpha", "dalpha_noise"), ("dsource", "dsource_noise"))


def case_status(case: Case, history: list[dict[str, float]] | None = None) -> dict:
    """The status of ``case`` as a dict (what ``foamcouple status --json`` prints); ``history``: its rows when
    the caller has read them already (the monitor, once per refresh)."""
    scene = case.scene
    live = json_or_none(case.status_file) or {}
    final = json_or_none(case.coupling_file) or json_or_none(case.summary_file)
    history = case.history(strict=False) if history is None else history
    holder = case.running_pid
    if holder is not None:
        state = "running"
    elif live.get("state") == "running":
        state = "interrupted"  # the status says running, but no process holds the run's lock
    elif live.get("state") in ("finished", "failed", "interrupted"):
        state = live["state"]
    elif final is not None:
        state = "finished"
    elif history:
        state = "interrupted"
    else:
        state = "not run"
    done = len(history) if history else int(live.get("iteration", 0) if state != "running" else 0)
    max_iterations = int(live.get("max_iterations", scene.coupling.max_iterations))
    times = [float(t) for t in live.get("iteration_wall_times_s", []) if isinstance(t, (int, float))]
    if not times and history:
        walls = [row.get("wall_time_s", math.nan) for row in history]
        times = [b - a for a, b in zip([0.0, *walls[:-1]], walls)]
    wall = live.get("wall_time_s", history[-1].get("wall_time_s") if history else None)
    if final is not None and state == "finished":
        wall = final.get("wall_time_s", wall)  # the run's own figure (status.json's includes writing the summary)
    converged = final.get("converged") if final is not None and state != "running" else live.get("converged")
    left = 0 if converged else max(max_iterations - done, 0)
    mean_time = sum(times) / len(times) if times else None
    return {
        "case": str(case), "scene": scene.scene.name, "kind": scene.scene.kind,
        "coupling_mode": scene.coupling.mode, "state": state, "pid": holder if holder else live.get("pid"),
        "phase": live.get("phase") if state == "running" else None,
        "iteration": live.get("iteration", done) if state == "running" else done,
        "iterations_done": done, "max_iterations": max_iterations,
        "gas_iterations": live.get("gas_iterations"), "gas_max_iterations": live.get("gas_max_iterations"),
        "residuals": _controlled(live.get("residuals") or _history_residuals(history), scene.gas.model),
        "gas_tolerance": live.get("gas_tolerance", scene.gas.tolerance),
        "coupling_tolerance": live.get("coupling_tolerance", scene.coupling.tolerance),
        "changes": _last_changes(history),
        "converged": converged, "convergence_failures": (final or {}).get("convergence_failures"),
        "wall_time_s": wall, "mean_iteration_time_s": mean_time,
        "iterations_left_at_most": left,
        "time_left_at_most_s": left * mean_time if mean_time is not None else None,
        "message": live.get("message") or "",
        "updated": live.get("updated"),
    }


def _controlled(residuals: dict, model: str) -> dict[str, float]:
    """The residuals residualControl holds to gas.tolerance (a wedge's Uy, say, is not)."""
    return {name: residuals[name] for name in controlled_fields(model) if name in residuals}


def _history_residuals(history: list[dict]) -> dict[str, float]:
    if not history:
        return {}
    return {key[4:]: value for key, value in history[-1].items() if key.startswith("res_") and math.isfinite(value)}


def _last_changes(history: list[dict]) -> dict[str, float]:
    if not history:
        return {}
    last = history[-1]
    names = [name for change in CHANGES for name in change if name]
    return {name: last[name] for name in names if name in last and math.isfinite(last[name])}


def _seconds(value) -> str:
    if value is None or not math.isfinite(value):
        return "?"
    return f"{value:.0f} s" if value < 600 else f"{value / 60:.1f} min"


def format_status(status: dict) -> str:
    """The lines ``foamcouple status`` prints."""
    case = one_line(status["case"])
    lines = [f"case       {case} (scene {status['scene']}, kind {status['kind']}, coupling {status['coupling_mode']})"]
    state = status["state"]
    if state == "running":
        where = f"outer iteration {status['iteration']} of at most {status['max_iterations']}, phase {status['phase']}"
        if status["phase"] == "gas" and status.get("gas_iterations") is not None:
            where += f" (SIMPLE iteration {status['gas_iterations']} of at most {status['gas_max_iterations']})"
        lines.append(f"state      running (pid {status['pid']}): {where}")
    elif state == "not run":
        lines.append(f"state      not run yet: 'foamcouple run {case}' starts it")
    else:
        detail = {"finished": "finished", "failed": "FAILED", "interrupted": "interrupted (stopped before its end)"}
        message = status["message"] if status["message"] != state else ""  # an interrupt's message is "interrupted"
        lines.append(f"state      {detail[state]} after {_outer(status['iterations_done'])}"
                     + (f": {one_line(message)}" if message else ""))
    if status["residuals"]:
        shown = "  ".join(f"{name} {value:.2e}" for name, value in status["residuals"].items())
        lines.append(f"residuals  {shown}  (initial, of the last SIMPLE iteration; gas.tolerance {status['gas_tolerance']:g})")
    if status["changes"]:
        changes = status["changes"]
        shown = ", ".join(f"{name} {changes[name]:.2e}" + (f" (noise {changes[noise]:.2e})" if noise in changes else "")
                          for name, noise in CHANGES if name in changes)
        lines.append(f"coupling   last outer iteration: {shown}; coupling.tolerance {status['coupling_tolerance']:g}")
    if status["converged"] is not None:
        failed = ", ".join(status["convergence_failures"] or {}) if not status["converged"] else ""
        lines.append("converged  " + ("yes" if status["converged"] else "no" + (f" ({failed})" if failed else "")))
    if state == "not run":
        return "\n".join(lines)
    mean = status["mean_iteration_time_s"]
    lines.append(f"wall time  {_seconds(status['wall_time_s'])}" + (" so far" if state != "finished" else "")
                 + (f", {_seconds(mean)} per outer iteration" if mean is not None else ""))
    lines.append("left       " + _left(status, case))
    return "\n".join(lines)


def _outer(count: int) -> str:
    """``1 outer iteration``, ``2 outer iterations``."""
    return f"{count} outer iteration" + ("" if count == 1 else "s")


def _left(status: dict, case: str) -> str:
    left = status["iterations_left_at_most"]
    if status["converged"]:
        return f"nothing: converged; 'foamcouple post {case}' makes the plots"
    if left == 0:
        return (f"nothing within coupling.max_iterations = {status['max_iterations']}: raise it "
                f"('foamcouple run {case}' then resumes) or see the convergence failures")
    eta = status["time_left_at_most_s"]
    what = f"at most {_outer(left)}" + (f", at most ~{_seconds(eta)}" if eta is not None else "")
    if status["state"] == "running":
        return what
    return f"{what}; 'foamcouple run {case}' resumes from the last finished outer iteration"
