"""``foamcouple monitor DIR``: a live view of a run's convergence, in the spirit of OpenFOAM's foamMonitor.

Two panels, redrawn every ``--interval`` seconds while the case's run holds its lock (once, for a run that is
not running, or with ``--once``):

- the gas solver's initial residuals (of the fields residualControl holds to ``gas.tolerance``) against the SIMPLE iterations of all outer iterations (its logs:
  ``log.<solver>.<outer iteration>``, else ``log.<solver>``), with ``gas.tolerance`` and a dotted line where
  each outer iteration's solve starts;
- the coupling changes of every outer iteration (``history.csv``, read once per refresh for both panels and the
  status: dU, dalpha, dsource) against
  ``coupling.tolerance`` and the Monte Carlo noise of dalpha and dsource, which the convergence test also holds
  them against (:mod:`foamcouple.convergence`).

Where it draws: ``--png FILE`` (headless: the figure rewritten atomically at every refresh); a matplotlib
window when there is a display; else a text table on the terminal (the last outer iterations and the status).
"""

from __future__ import annotations

import io
import math
import os
import sys
import time
from pathlib import Path

from foamcouple import atomic
from foamcouple.case import Case
from foamcouple.case.history import plotted
from foamcouple.errors import FoamcoupleError, one_line
from foamcouple.foam.solver_log import analyze_log_file, controlled_fields
from foamcouple.post.plots import draw_convergence
from foamcouple.status import case_status, format_status


def gas_residuals(case: Case, solver: str, fields: tuple[str, ...]) -> tuple[list[int], dict[str, list[float]],
                                                                              list[int]]:
    """(SIMPLE iteration counted over all logs, {field: initial residual} of ``fields``, the iteration where each
    log starts)."""
    iterations: list[int] = []
    residuals: dict[str, list[float]] = {name: [] for name in fields}
    starts: list[int] = []
    for log in case.solver_logs(solver):
        try:
            history = analyze_log_file(log).residual_history()
        except OSError:
            continue
        count = len(history["time"])
        if count == 0:
            continue
        starts.append(len(iterations) + 1)
        iterations += [starts[-1] + i for i in range(count)]
        for name in fields:
            values = history.get(name, [])
            residuals[name] += list(values) if len(values) == count else [math.nan] * count
    return iterations, {name: values for name, values in residuals.items()
                        if any(math.isfinite(v) for v in values)}, starts


def _title(case: Case, status: dict) -> str:
    state = status["state"] + (f", outer iteration {status['iteration']}, {status['phase']}"
                               if status["state"] == "running" else "")
    return f"{case.name}: scene {status['scene']}, {status['coupling_mode']} coupling — {state}"


def draw(fig, case: Case, scene, status: dict, history: list[dict[str, float]]) -> None:
    """Redraw ``fig`` (two axes) from the case's logs and ``history`` (its rows)."""
    from matplotlib.ticker import MaxNLocator

    fig.clear()
    gas_ax, coupling_ax = fig.subplots(1, 2)
    iterations, residuals, starts = gas_residuals(case, scene.gas.solver, controlled_fields(scene.gas.model))
    for name, values in residuals.items():
        gas_ax.semilogy(iterations, values, label=name, lw=1.2)
    gas_ax.axhline(scene.gas.tolerance, color="k", ls="--", lw=1, label=f"gas.tolerance {scene.gas.tolerance:g}")
    for start in starts[1:]:
        gas_ax.axvline(start, color="0.6", ls=":", lw=0.8)
    gas_ax.set_xlabel("SIMPLE iteration (all outer iterations; dotted: a new outer iteration)")
    gas_ax.set_ylabel("initial residual")
    gas_ax.set_title(f"gas ({scene.gas.solver}): the residuals residualControl holds to gas.tolerance", fontsize=10)
    if residuals:
        gas_ax.legend(fontsize=8)
    gas_ax.xaxis.set_major_locator(MaxNLocator(integer=True))

    history = plotted(history)  # no rows before the first outer iteration ends
    draw_convergence(coupling_ax, history, scene.coupling.tolerance)
    coupling_ax.set_title("coupling: the changes the convergence test holds to coupling.tolerance", fontsize=10)
    if history[0]:
        coupling_ax.set_xlim(min(history[0]) - 0.5, max(history[0]) + 0.5)
    fig.suptitle(_title(case, status), fontsize=10)
    fig.tight_layout()


def table(case: Case, rows: int = 12) -> str:
    """The terminal view: the status lines and the last ``rows`` outer iterations."""
    history = case.history(strict=False)
    lines = [format_status(case_status(case, history)), "",
             f"{'it':>4} {'gasIt':>6} {'res_p':>9} {'dU':>9} {'dalpha':>9} {'(noise)':>9} {'dsource':>9} {'(noise)':>9}"]
    for row in history[-rows:]:
        values = [row.get(k, math.nan) for k in ("res_p", "dU", "dalpha", "dalpha_noise", "dsource", "dsource_noise")]
        lines.append(f"{int(row['iteration']):4d} {int(row.get('gas_iterations', 0)):6d} "
                     + " ".join(f"{v:9.2e}" for v in values))
    return "\n".join(lines)


def _running(case: Case) -> bool:
    return case.running_pid is not None


def monitor(case: Case, *, png: str | Path | None = None, interval: float = 5.0, once: bool = False,
            window: bool | None = None) -> None:
    """Draw the case's convergence until its run stops (``once``: one draw). ``window``: a matplotlib window
    (None: when there is a display and no ``png``)."""
    scene = case.scene
    if interval <= 0:
        raise FoamcoupleError(f"--interval {interval:g} must be > 0 seconds")
    if window is None:
        window = png is None and bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    if png is None and not window:
        _follow_text(case, interval, once)
        return
    import matplotlib

    if not window:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(12, 4.8))
    while True:
        running = _running(case)
        history = case.history(strict=False)
        draw(fig, case, scene, case_status(case, history), history)
        if png is not None:
            atomic.write_bytes(Path(png), _png_bytes(fig))
        if once or not running:
            break
        if window:
            plt.pause(interval)
        else:
            time.sleep(interval)
    if window:
        plt.show()
    plt.close(fig)


def _png_bytes(fig) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    return buffer.getvalue()


def _follow_text(case: Case, interval: float, once: bool) -> None:
    """The text view: on a terminal, redrawn in place every interval while the run runs; else printed once,
    then one status line per interval while the run runs (a log or a pipe gets no escape codes)."""
    if sys.stdout.isatty() and not once and _running(case):
        from rich.live import Live
        from rich.text import Text

        with Live(Text(table(case)), refresh_per_second=1) as live:
            while _running(case):
                time.sleep(interval)
                live.update(Text(table(case)))
        return
    print(table(case), flush=True)
    while not once and _running(case):
        time.sleep(interval)
        print(one_line(format_status(case_status(case)).splitlines()[1]), flush=True)
