"""A steady solver's log read by PyFoam's log analysers (:mod:`PyFoam.LogAnalysis`), line by line as the
solver writes it (the runner feeds :class:`SolverLogAnalyzer` while simpleFoam runs) or from a finished log
file (:func:`analyze_log_file`).

What it gathers: the SIMPLE iterations (PyFoam's time analyser: one ``Time =`` line per iteration, which also
drives the progress bar), the linear solvers' initial residuals (PyFoam's linear-solver analyser: the last
one per field, and its timeline per iteration), the continuity errors, meanVelocityForce's pressure gradient
(the pipe) and the solver's ``solution converged`` line. A NaN or infinite residual, or a continuity error
above :data:`CONTINUITY_BLOWUP`, marks the solve as diverged (:attr:`SolverLogAnalyzer.diverged`), so the
runner can stop the solver at once.

:meth:`SolverLogAnalyzer.convergence` says how far the solve is from residualControl (the progress bar's
completion) and :func:`fatal_error` condenses an application's ``FOAM FATAL (IO) ERROR`` block into one line
(the failure message of the runner).
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable
from pathlib import Path

from PyFoam.Basics.TimeLineCollection import allLines
from PyFoam.LogAnalysis.ContinuityLineAnalyzer import GeneralContinuityLineAnalyzer
from PyFoam.LogAnalysis.FoamLogAnalyzer import FoamLogAnalyzer
from PyFoam.LogAnalysis.LinearSolverLineAnalyzer import GeneralLinearSolverLineAnalyzer
from PyFoam.LogAnalysis.LogLineAnalyzer import LogLineAnalyzer
from PyFoam.LogAnalysis.SimpleLineAnalyzer import GeneralSimpleLineAnalyzer

#: A continuity error this large means the solution has blown up (a converging run is far below 1).
CONTINUITY_BLOWUP = 1e3
_CONVERGED = "solution converged in"
#: The longest message :func:`fatal_error` quotes (cut at a word boundary beyond it).
MESSAGE_LIMIT = 400


def as_float(text: str) -> float:
    """``float(text)``, NaN for what is not a number."""
    try:
        return float(text)
    except ValueError:
        return math.nan


def time_name(value: float) -> str:
    """A time as OpenFOAM names it with ``timePrecision 6`` (``76``, ``0.5``)."""
    return f"{value:g}"


class _InitialResiduals(GeneralLinearSolverLineAnalyzer):
    """PyFoam's linear-solver analyser (a timeline of the initial residual per field; ``Ux``, ``p``, ...), plus
    the last initial residual of each field and the divergence check on it."""

    def __init__(self):
        super().__init__(doTimelines=True, doFiles=False)
        self.first: dict[str, float] = {}
        self.last: dict[str, float] = {}

    def startAnalysis(self, match):
        name, initial = match.group(2), match.group(3)
        value = as_float(initial)
        self.first.setdefault(name, value)
        self.last[name] = value
        if not math.isfinite(value):
            self.parent.mark_diverged(f"diverged (residual of {name} is {initial})")


class _Continuity(GeneralContinuityLineAnalyzer):
    """PyFoam's continuity analyser, with the blow-up check on the local sum."""

    def __init__(self):
        super().__init__(doTimelines=False, doFiles=False)

    def startAnalysis(self, match):
        local = match.group(1)
        if not as_float(local) < CONTINUITY_BLOWUP:
            self.parent.mark_diverged(f"diverged (continuity error {local})")


class _PressureGradient(GeneralSimpleLineAnalyzer):
    """meanVelocityForce's kinematic pressure gradient (``Initial pressure gradient = ...`` and every
    ``Pressure gradient source: ..., pressure gradient = ...``); the last one."""

    def __init__(self):
        super().__init__("pressureGradient", r".*pressure gradient = (\S+)", doTimelines=False, doFiles=False)
        self.last: float | None = None

    def startAnalysis(self, match):
        self.last = as_float(match.group(1))


class _Converged(LogLineAnalyzer):
    """The solver's own verdict: ``SIMPLE solution converged in N iterations`` (residualControl met)."""

    def __init__(self):
        super().__init__()
        self.converged = False

    def doAnalysis(self, line):
        self.converged = self.converged or _CONVERGED in line


class SolverLogAnalyzer(FoamLogAnalyzer):
    """PyFoam's log analyser set up for simpleFoam (see the module docstring). Feed it with
    :meth:`analyzeLine` (or :meth:`analyze` a file handle), then read :attr:`iterations`, :attr:`end_time`,
    :attr:`residuals`, :attr:`converged`, :attr:`diverged`, :attr:`pressure_gradient`,
    :meth:`residual_history`; :meth:`close` drops PyFoam's global reference to its timelines."""

    def __init__(self):
        super().__init__(progress=False)
        self.iterations = 0
        self.end_time = "0"
        self.diverged: str | None = None
        self._residuals = _InitialResiduals()
        self._pressure_gradient = _PressureGradient()
        self._converged = _Converged()
        self.addAnalyzer("Linear", self._residuals)
        self.addAnalyzer("Continuity", _Continuity())
        self.addAnalyzer("PressureGradient", self._pressure_gradient)
        self.addAnalyzer("Converged", self._converged)
        self.getAnalyzer("Time").addListener(self._new_iteration)

    def _new_iteration(self, time: float) -> None:
        self.iterations += 1
        self.end_time = time_name(time)

    def mark_diverged(self, reason: str) -> None:
        self.diverged = self.diverged or reason

    @property
    def residuals(self) -> dict[str, float]:
        """The last initial residual of every solved field (``Ux``, ``Uy``, ``Uz``, ``p``, ``k``, ``epsilon``)."""
        return dict(self._residuals.last)

    @property
    def converged(self) -> bool:
        return self._converged.converged

    @property
    def pressure_gradient(self) -> float | None:
        return self._pressure_gradient.last

    def convergence(self, fields: Iterable[str], tolerance: float) -> float:
        """How far the solve has come to residualControl, 0 to 1: per field of ``fields`` (those of
        :func:`controlled_fields`) log(r0/r) / log(r0/tolerance), r0 its first initial residual of this solve and r
        its latest; the slowest field's, capped to [0, 1] (1 for a field that started below ``tolerance``)."""
        fractions = [convergence_fraction(self._residuals.first[name], self._residuals.last[name], tolerance)
                     for name in fields if name in self._residuals.last]
        return min(fractions) if fractions else 0.0

    def residual_history(self) -> dict[str, list[float]]:
        """``{"time": [...], field: [initial residual per iteration], ...}`` from PyFoam's timelines."""
        lines = self._residuals.lines
        names = [n for n in lines.getValueNames() if not n.endswith(("_final", "_iterations"))]
        return {"time": list(lines.getTimes()), **{n: list(lines.getValues(n)) for n in names}}

    def close(self) -> None:
        """Tear the analysers down and drop PyFoam's registry entries of their timelines (else each analyser
        of a long coupled run would stay in memory)."""
        self.tearDown()
        for analyzer in (self._residuals, self._pressure_gradient):
            if analyzer.lines is not None:
                allLines().lines.pop(analyzer.lines.lineNr, None)


def controlled_fields(model: str) -> tuple[str, ...]:
    """The fields residualControl holds to ``gas.tolerance`` for the gas model (``gas.model``)."""
    return ("p", "k", "epsilon") if model == "kEpsilon" else ("p",)


def convergence_fraction(first: float, latest: float, tolerance: float) -> float:
    """log(first/latest) / log(first/tolerance), capped to [0, 1]: the share of the way, in decades, from a
    field's first initial residual down to the tolerance (1 when it started at or below it; 0 for NaN)."""
    if not (math.isfinite(first) and math.isfinite(latest)):
        return 0.0
    if first <= tolerance or latest <= tolerance:
        return 1.0
    return min(1.0, max(0.0, math.log(first / latest) / math.log(first / tolerance)))


_RANK = re.compile(r"^\[\d+\] ?")  # mpirun's rank prefix
_FATAL = re.compile(r"FOAM FATAL (?:IO )?ERROR:?(.*)")
_LOCATION = re.compile(r"^in file (\S+) at line (\d+)")
_BLOCK_END = ("From function", "From Foam::", "FOAM exiting", "FOAM aborting", "FOAM parallel run", "#0 ")


def shorten(text: str, limit: int = MESSAGE_LIMIT) -> str:
    """``text`` up to ``limit`` characters, cut at a word boundary with "…" when longer (never mid-word)."""
    if len(text) <= limit:
        return text
    cut = text[:limit + 1].rsplit(" ", 1)[0] if " " in text[:limit + 1] else text[:limit]
    return cut.rstrip(" ,;:") + " …"


def fatal_error(lines: Iterable[str], root: str | Path | None = None) -> str | None:
    """The last ``FOAM FATAL ERROR`` / ``FOAM FATAL IO ERROR`` of a log as one line: its message (the lines after
    the banner up to ``From function``, the stack trace or ``FOAM exiting``; an IO error's ``file: ...`` line
    after "; "), then where it was raised, ``in file ... at line N.`` condensed to ``(file.C:N)``; paths inside
    ``root`` (the case's directory) relative to it; at most :data:`MESSAGE_LIMIT` characters. None when the log
    holds no such block."""
    plain = [" ".join(_RANK.sub("", line).split()) for line in lines]  # tabs and runs of blanks: one space
    starts = [i for i, line in enumerate(plain) if _FATAL.search(line)]
    if not starts:
        return None
    end = next((i for i in range(starts[-1] + 1, len(plain)) if plain[i].startswith(_BLOCK_END)), len(plain))
    parts = [_FATAL.search(plain[starts[-1]]).group(1).strip(), *plain[starts[-1] + 1:end]]
    text = ""
    for part in filter(None, parts):
        text += (("; " if part.startswith("file:") else " ") if text else "") + part
    if root is not None:
        for prefix in {str(Path(root).absolute()), str(Path(root).resolve())}:
            text = text.replace(prefix.rstrip("/") + "/", "")
    text = shorten(text or "(no message)")
    for line in plain[end:]:
        if line.startswith("#0 "):  # the stack trace: no location after it
            break
        found = _LOCATION.match(line)
        if found:
            return f"{text} ({Path(found.group(1)).name}:{found.group(2)})"
    return text


def analyze_log_file(path: str | Path) -> SolverLogAnalyzer:
    """A finished solver log analysed by :class:`SolverLogAnalyzer` (closed: its figures stay readable)."""
    analyzer = SolverLogAnalyzer()
    with open(path, errors="replace") as handle:
        analyzer.analyze(handle)
    analyzer.close()
    return analyzer
