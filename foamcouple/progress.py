"""How a run tells its user where it is (issue 15): the console lines, ``log.foamcouple``, the progress of the
long phases and the live ``status.json``.

:class:`RunReport` is the one reporter of a ``foamcouple run`` (coupled, gas-only or box; the run opens it
with ``with``):

* :meth:`RunReport.say` prints a console line (the outer-iteration table, the resume and final lines) and
  appends it to ``log.foamcouple`` in the case (a header line with the date and the command per run
  invocation); warnings issued during the run go there too, as the user reads them;
* :meth:`RunReport.note` is a phase's start or end line (``foamcouple: iteration 0: tracking finished ...``,
  the gas solve's with the path of its log) and :meth:`RunReport.task` the progress of one long phase (the gas
  solve, the tracking). On a terminal the lines go to stderr and stay in the scrollback, each bar stays below
  its start line once done (a rich bar, as foamlib's ``_cases/_run.py`` draws: the label, the amount done in
  the task's unit, the details, the rate and the time left); off a terminal (nohup, tee, a batch job, CI) the
  same lines on stderr (those of an outer iteration's phases only) and, in place of a bar, a line at most every
  :data:`PROGRESS_INTERVAL_ENV` seconds (default 10). ``log.foamcouple`` gets those lines either way. The
  outer iteration is said once per line, as its prefix (``iteration 0: particles``), never in a label;
* :meth:`RunReport.update` and :meth:`RunReport.phase` keep ``postProcessing/foamcouple/status.json``
  (:attr:`foamcouple.case.Case.status_file`, written atomically at every phase change and at most every :data:`STATUS_INTERVAL`
  seconds in between) for ``foamcouple status`` / ``monitor``; an exception leaving the ``with`` block
  ends it ``failed`` (or ``interrupted``) with the message, then propagates.

Its keys: ``case, pid, host, command, started, updated`` (ISO-8601 UTC), ``state`` (:data:`STATES`), ``phase``
(:data:`PHASES`), ``iteration`` (the outer iteration in progress, 0-based; after the run the number done),
``max_iterations, gas_iterations, gas_max_iterations, residuals`` (latest initial residual per field),
``gas_tolerance, coupling_tolerance, converged`` (None until known), ``wall_time_s`` (the run's, earlier resumed
invocations included), ``iteration_wall_times_s`` (one per finished outer iteration) and ``message`` (the
error line of a failed run, else "").

This module sits above the case (it writes the case's log and status file) and below the OpenFOAM layer, which
reports through it (tests/unit/test_architecture.py); a run hands it the scene's figures.
"""

from __future__ import annotations

import math
import os
import shlex
import socket
import sys
import time
import warnings
from contextlib import contextmanager
from datetime import datetime, timezone
from collections.abc import Iterator
from pathlib import Path

from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, Progress, ProgressColumn, Task, TextColumn
from rich.text import Text

from foamcouple import atomic
from foamcouple.case import Case
from foamcouple.case.reading import json_or_none
from foamcouple.errors import FoamcoupleError, format_warning, one_line

STATES = ("running", "finished", "failed", "interrupted")
PHASES = ("prepare", "gas", "track", "write", "post-iteration", "done")
#: Seconds between two progress lines of one phase off a terminal (and in log.foamcouple); default 10.
PROGRESS_INTERVAL_ENV = "FOAMCOUPLE_PROGRESS_INTERVAL"
DEFAULT_PROGRESS_INTERVAL = 10.0
#: At most one status.json write per this many seconds within a phase.
STATUS_INTERVAL = 2.0


class PaceColumn(ProgressColumn):
    """How fast a counted task goes and how long it has left (``0.012 s/s  0:00:31 left``: ``unit`` per wall
    second, ``s`` for simulated seconds; ``?`` until two updates are timed), the time it took once finished; an
    uncounted one (``unit`` None): the time so far."""

    def __init__(self, unit: str | None) -> None:
        super().__init__()
        self.unit = unit

    def render(self, task: Task) -> Text:
        if task.finished or self.unit is None:
            return Text(_clock(task.finished_time if task.finished else task.elapsed), style="progress.elapsed")
        rate = f"{task.speed:.3g} {self.unit}/s" if task.speed else f"? {self.unit}/s"
        left = task.time_remaining
        return Text(f"{rate}  {_clock(left) if left is not None else '?'} left", style="progress.remaining")


def _clock(seconds: float | None) -> str:
    """``h:mm:ss`` (``0:00:00`` for None)."""
    minutes, second = divmod(int(seconds or 0), 60)
    return f"{minutes // 60:d}:{minutes % 60:02d}:{second:02d}"


def progress_bar(label: str, enabled: bool | None = None, *, counted: bool = True, unit: str = "",
                 console: Console | None = None) -> Progress:
    """A bar on stderr (or ``console``) that stays once done, ``label ━━━━ amount details pace``: the amount as
    :meth:`ProgressTask.amount` writes it, the pace a :class:`PaceColumn` (in ``unit`` per second, steps when
    none; ``counted=False``: a fraction, the time so far only); ``enabled=None`` means: if stderr is a
    terminal."""
    if enabled is None:
        enabled = sys.stderr.isatty()
    return Progress(TextColumn(escape(label)), BarColumn(bar_width=30),
                    TextColumn("{task.fields[amount]}", markup=False),
                    TextColumn("{task.fields[details]}", markup=False),
                    PaceColumn((unit or "steps") if counted else None),
                    console=console if console is not None else Console(stderr=True), disable=not enabled,
                    transient=False)


def progress_interval() -> float:
    """Seconds between progress lines: ``$FOAMCOUPLE_PROGRESS_INTERVAL``, else 10 (a bad value is an error)."""
    text = os.environ.get(PROGRESS_INTERVAL_ENV)
    if text is None:
        return DEFAULT_PROGRESS_INTERVAL
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not value >= 0:
        raise FoamcoupleError(f"${PROGRESS_INTERVAL_ENV} = {text!r} is not a number of seconds >= 0: "
                              "unset it or give e.g. 10")
    return value


def last_run_state(case: Case) -> str:
    """How the last run of a case ended, as its ``status.json`` tells: "finished", or "interrupted" when it
    stopped before its end (killed: its status still says running; Ctrl-C; an error). "finished" where there is
    no status file (a box, a case run before status files). What ``post`` stamps on a summary (``run_state``): it
    holds the case lock, so no run is going while it reads."""
    state = (json_or_none(case.status_file) or {}).get("state")
    return "finished" if state in (None, "finished") else "interrupted"


def utc_now() -> str:
    """The time now as ISO-8601 UTC, to the second (``2024-05-01T12:00:00+00:00``)."""
    return datetime.now(timezone.utc).isoformat(timespec="seconds")


def command_line() -> str:
    """The command this process runs, as a shell would read it (``foamcouple run runs/riser``)."""
    program = Path(sys.argv[0]).name if sys.argv and sys.argv[0] else "python"
    if program == "cli.py":  # python -m foamcouple.cli
        program = "foamcouple"
    return shlex.join([program, *sys.argv[1:]])


class ProgressTask:
    """The progress of one phase (:meth:`RunReport.task`): :meth:`update` or :meth:`advance` it."""

    def __init__(self, report: "RunReport", label: str, total: float, counted: bool, bar: Progress | None,
                 unit: str = ""):
        self.report, self.label, self.total, self.counted, self.unit = report, label, total, counted, unit
        self.completed = 0.0
        self._bar = bar
        self._handle = bar.add_task(label, total=total, details="", amount=self.amount()) if bar is not None else None
        self._last_line = time.monotonic()

    def update(self, completed: float, details: str = "") -> None:
        """Set the amount done (of ``total``) and the details shown beside it (residuals, ...)."""
        self.completed = completed
        if self._bar is not None:
            self._bar.update(self._handle, completed=completed, details=details, amount=self.amount())
        now = time.monotonic()
        if now - self._last_line >= self.report.interval:
            self._last_line = now
            self.report.note(f"{self.label}: {self.amount()}  {details}".rstrip(), during=True)

    def advance(self, steps: int = 1) -> None:
        self.update(self.completed + steps)

    def amount(self) -> str:
        """``n/total (p %)``, in the task's unit ``0.100/0.400 s (25 %)`` (three figures of the total), or
        ``p %``."""
        percent = 100.0 * self.completed / self.total if self.total else 100.0
        if not self.counted:
            return f"{percent:.0f} %"
        if not self.unit:
            return f"{self.completed:.0f}/{self.total:.0f} ({percent:.0f} %)"
        digits = max(0, 2 - math.floor(math.log10(self.total))) if self.total > 0 else 0
        return f"{self.completed:.{digits}f}/{self.total:.{digits}f} {self.unit} ({percent:.0f} %)"


class RunReport:
    """The reporter of one run (module docstring) in ``case``. Without a case (a run driven from Python, a test)
    it writes no file and only prints; ``progress=False`` shows no bars and no progress lines;
    ``terminal=None``: whether stderr is a terminal."""

    def __init__(self, case: Case | None = None, *,
                 progress: bool = True, terminal: bool | None = None) -> None:
        self.log_path = case.log_file if case is not None else None
        self.status_path = case.status_file if case is not None else None
        self.progress = progress
        self.terminal = sys.stderr.isatty() if terminal is None else terminal
        self.console = Console(stderr=True)  # the lines and bars on a terminal: a line goes above a live bar
        self.interval = progress_interval()
        self.iteration: int | None = None  # the outer iteration in progress (coupled runs; None: no prefix)
        self._wall_base, self._wall_mark = 0.0, time.monotonic()  # the wall time: base + time since the mark
        self._status_written = -float("inf")
        self._show_warning = None
        self.status: dict = {
            "case": str(case.root.absolute()) if case is not None else "", "pid": os.getpid(),
            "host": socket.gethostname(), "command": command_line(), "started": utc_now(), "updated": "",
            "state": "running", "phase": "prepare", "iteration": 0, "max_iterations": 1, "gas_iterations": 0,
            "gas_max_iterations": 0, "residuals": {}, "gas_tolerance": 0.0, "coupling_tolerance": 0.0,
            "converged": None, "wall_time_s": 0.0, "iteration_wall_times_s": [], "message": "",
        }

    @classmethod
    def for_scene(cls, scene, case: Case, *, max_iterations: int = 1) -> "RunReport":
        """The report of a run of ``scene`` (a :class:`foamcouple.scene.Scene`) in ``case``, its status in the
        case's ``status.json``, ``max_iterations`` outer iterations at most (1: a gas-only or box run)."""
        report = cls(case)
        report.status.update(max_iterations=int(max_iterations), gas_max_iterations=int(scene.gas.max_iterations),
                             gas_tolerance=float(scene.gas.tolerance),
                             coupling_tolerance=float(scene.coupling.tolerance))
        return report

    # --- the with block: the log's header, warnings into the log, the status's end -------------------------
    def __enter__(self) -> "RunReport":
        self._log(f"=== {self.status['started']} {self.status['command']} (pid {self.status['pid']} on "
                  f"{self.status['host']}) ===")
        self._show_warning = warnings.showwarning
        warnings.showwarning = self._warning
        self._write_status()
        return self

    def __exit__(self, kind, error, traceback) -> None:
        warnings.showwarning = self._show_warning
        wall = self._wall_base + time.monotonic() - self._wall_mark
        if error is None:
            self.update(state="finished", phase="done", wall_time_s=wall)
            return
        interrupted = isinstance(error, KeyboardInterrupt)
        message = "interrupted" if interrupted else one_line(str(error) or type(error).__name__)
        self._log(f"foamcouple: {message}")
        self.update(state="interrupted" if interrupted else "failed", message=message, wall_time_s=wall)

    def _warning(self, message, category, filename, lineno, file=None, line=None) -> None:
        self._show_warning(message, category, filename, lineno, file, line)
        self._log(format_warning(message, category, filename, lineno).rstrip("\n"))

    # --- lines -------------------------------------------------------------------------------------------
    def say(self, text: str, *, error: bool = False) -> None:
        """A console line (stdout, or stderr with ``error``), also appended to log.foamcouple."""
        print(text, file=sys.stderr if error else sys.stdout, flush=True)
        self._log(text)

    def note(self, text: str, *, during: bool = False) -> None:
        """A progress line (prefixed with the outer iteration), in log.foamcouple always (time-stamped) and,
        with ``progress``, on stderr: on a terminal a phase's start or end (above a live bar; ``during`` a
        phase the bar says it), off a terminal a phase's start or end within an outer iteration (a gas-only or
        box run is one phase, which its command line starts and its last line ends) or ``during`` a phase."""
        line = f"foamcouple: {self._prefix()}{text}"
        if self.progress and self.terminal and not during:
            self.console.print(line, markup=False, highlight=False, emoji=False, soft_wrap=True)
        elif self.progress and not self.terminal and (during or self.iteration is not None):
            print(line, file=sys.stderr, flush=True)
        self._log(f"{utc_now()} {line}")

    def _prefix(self) -> str:
        """``iteration k: `` in an outer iteration, else nothing."""
        return "" if self.iteration is None else f"iteration {self.iteration}: "

    def _log(self, text: str) -> None:
        if self.log_path is None:
            return
        with open(self.log_path, "a") as handle:
            handle.write(text + "\n")

    @contextmanager
    def task(self, label: str, total: float, *, counted: bool = True, unit: str = "") -> Iterator[ProgressTask]:
        """The progress of one phase of ``total`` (steps, ``unit`` such as ``s`` of simulated time, or 1.0 for
        a fraction with ``counted=False``): a bar on a terminal (the label after the outer iteration), lines at
        most every :attr:`interval` seconds elsewhere (:class:`ProgressTask`)."""
        show_bar = self.progress and self.terminal
        bar = (progress_bar(self._prefix() + label, True, counted=counted, unit=unit, console=self.console)
               if show_bar else None)
        if bar is None:
            yield ProgressTask(self, label, total, counted, None, unit)
            return
        with bar:
            yield ProgressTask(self, label, total, counted, bar, unit)

    # --- status.json -------------------------------------------------------------------------------------
    def begin_iteration(self, iteration: int) -> None:
        """Outer iteration ``iteration`` (0-based) starts: the lines name it, the status holds it."""
        self.iteration = iteration
        self.update(iteration=int(iteration))

    def phase(self, name: str) -> None:
        """A phase of :data:`PHASES` starts (status.json written now)."""
        if name not in PHASES:
            raise ValueError(f"unknown phase {name!r} (valid: {', '.join(PHASES)})")
        self.update(phase=name)

    def wall_time(self, seconds: float) -> None:
        """The run's wall time so far is ``seconds`` (earlier invocations included); it grows from now on."""
        self._wall_base, self._wall_mark = float(seconds), time.monotonic()

    def update(self, *, throttle: bool = False, **fields) -> None:
        """Set status fields and write status.json; ``throttle``: only when the last write is
        :data:`STATUS_INTERVAL` seconds old (the fields are kept either way)."""
        unknown = set(fields) - set(self.status)
        if unknown:
            raise ValueError(f"unknown status keys {sorted(unknown)}")
        self.status.update(fields)
        if throttle and time.monotonic() - self._status_written < STATUS_INTERVAL:
            return
        self._write_status()

    def _write_status(self) -> None:
        if self.status["state"] == "running":  # the end's is set by __exit__
            self.status["wall_time_s"] = self._wall_base + time.monotonic() - self._wall_mark
        self.status["updated"] = utc_now()
        self._status_written = time.monotonic()
        if self.status_path is not None:
            atomic.write_json(self.status_path, self.status)
