"""``history.csv``, one row per outer iteration (written by :class:`foamcouple.coupling.files.RunFiles`), read by
one parser in two modes:

* **strict** (``post``): the file must be a CSV table with ``iteration`` (an integer)
  and the plotted changes (:data:`HISTORY_PLOTTED`: numbers, '' or 'nan'), else a one-line error naming the
  file, the line and the way out;
* **lenient** (``status`` and ``monitor``, its table and its plot, which read a file a running run is rewriting): what can be read, a
  cell that is no number as nan, no rows for a file missing or damaged.

Both give the rows as ``{column: float}``, ``converged`` and ``gas_converged`` as 1.0/0.0.
"""

from __future__ import annotations

import math
from pathlib import Path

from foamcouple.case.reading import Damaged, csv_rows, failure, number

#: the changes and their noise levels, which post and the monitor plot
HISTORY_PLOTTED = ("dU", "dalpha", "dsource", "dalpha_noise", "dsource_noise")
FLAGS = ("converged", "gas_converged")
#: the way out of a damaged file that ``foamcouple run`` writes again from the checkpoint
REWRITTEN_BY_RUN = ("'foamcouple run {case}' writes it again (a finished run from its checkpoint, without new "
                    "iterations)")


def _cell(cell) -> float:
    try:
        return float(cell)
    except (TypeError, ValueError):
        return math.nan


def _check(rows: list[dict]) -> None:
    """The strict mode's checks: integer iterations, then the plotted columns' numbers."""
    for line, row in enumerate(rows, start=2):
        text = row["iteration"]
        try:
            int(text)
        except (TypeError, ValueError):
            raise Damaged(f"line {line}: iteration = {str(text)[:20]!r} is not an integer") from None
    for key in HISTORY_PLOTTED:
        for line, row in enumerate(rows, start=2):
            number(row[key], f"line {line}: {key}")


def read_history(path: Path, *, strict: bool, fix: str) -> list[dict[str, float]]:
    """The rows of the history in ``path`` (module docstring; ``fix``: the way out a strict error names)."""
    try:
        rows = csv_rows(path, ("iteration", *HISTORY_PLOTTED) if strict else ())
        if strict:
            _check(rows)
    except Damaged as why:
        if not strict:
            return []
        raise failure(path, str(why), fix) from None
    return [{key: (1.0 if cell == "True" else 0.0) if key in FLAGS else _cell(cell)
             for key, cell in row.items() if key is not None} for row in rows]


def plotted(rows: list[dict[str, float]]) -> tuple[list[int], dict[str, list[float]]]:
    """(the outer iterations, {change: values} of :data:`HISTORY_PLOTTED`, nan where not measured) of the rows
    with an iteration (a lenient read may hold others): what :func:`foamcouple.post.plots.draw_convergence` draws."""
    rows = [row for row in rows if math.isfinite(row.get("iteration", math.nan))]
    return ([int(row["iteration"]) for row in rows],
            {key: [row.get(key, math.nan) for row in rows] for key in HISTORY_PLOTTED})
