"""Particle snapshots as VTK PolyData (``.vtp``) with a ParaView ``.series`` file that plays them in time.

Written by the coupled run (``postProcessing/foamcouple/particles/``), read back by ``post``: a low layer
(it imports only :mod:`foamcouple.atomic` and :mod:`foamcouple.errors`), so the run does not import ``post``.

**One time axis with the gas.** The series stamps each snapshot with the time its caller gives. The coupled run
gives the gas time directory of the outer iteration (:meth:`foamcouple.coupling.files.RunFiles.snapshot`), so
ParaView plays ``case.foam`` and the series together; the particle time in seconds travels inside each snapshot
as field data (``particle_time``). A series lists one snapshot per time value: a later snapshot stamped with the
time of an earlier one (a one-way run's outer iterations all belong to the one gas solution) takes its place,
and the earlier file is removed, just as the gas time directory's particle fields are overwritten.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import numpy as np

from foamcouple import atomic
from foamcouple.errors import FoamcoupleError

SERIES = "particles.vtp.series"
_NAME = re.compile(r"particles_\d{4,}\.vtp")


def write_snapshot(directory: Path, index: int, time: float, points: np.ndarray,
                   point_data: dict[str, np.ndarray], field_data: dict[str, float] | None = None) -> Path:
    """Write ``particles_<index>.vtp`` atomically and list it at ``time`` in ``particles.vtp.series``;
    ``field_data``: values of the whole snapshot (one number each, e.g. the particle time)."""
    import pyvista

    directory.mkdir(parents=True, exist_ok=True)
    name = f"particles_{index:04d}.vtp"
    cloud = pyvista.PolyData(np.ascontiguousarray(points, dtype=np.float64))
    for key, values in point_data.items():
        cloud.point_data[key] = np.ascontiguousarray(values)
    for key, value in (field_data or {}).items():
        cloud.field_data[key] = np.array([value], dtype=np.float64)
    tmp = directory / f".tmp_{name}"
    cloud.save(tmp)
    os.replace(tmp, directory / name)
    for superseded in _add_to_series(directory / SERIES, name, time):
        (directory / superseded).unlink(missing_ok=True)
    return directory / name


def _add_to_series(series: Path, name: str, time: float) -> list[str]:
    """List ``name`` at ``time``; returns the names of the other snapshots that were listed at that time (only
    names of the form ``particles_NNNN.vtp``: a hand-edited series cannot make the run remove other files)."""
    entries = _entries(series) if series.exists() else []
    superseded = [e["name"] for e in entries if e["name"] != name and float(e["time"]) == float(time)]
    entries = [e for e in entries if e["name"] != name and e["name"] not in superseded]
    entries = sorted(entries + [{"name": name, "time": float(time)}], key=lambda e: e["time"])
    atomic.write_text(series, json.dumps({"file-series-version": "1.0", "files": entries}, indent=1) + "\n")
    return [n for n in superseded if _NAME.fullmatch(n)]


def _entries(series: Path) -> list[dict]:
    """The snapshots a series lists; a damaged series (an interrupted run resumed on it) is one line."""
    try:
        entries = json.loads(series.read_bytes().decode("utf-8"))["files"]
        if not all(isinstance(e, dict) and isinstance(e.get("name"), str) and isinstance(e.get("time"), (int, float))
                   for e in entries):
            raise ValueError("an entry without a name or time")
        return entries
    except (OSError, ValueError, KeyError, TypeError, RecursionError) as exc:
        raise FoamcoupleError(f"{series}: damaged ({type(exc).__name__}): remove it (the series then lists the "
                              "snapshots from now on) or start over with 'foamcouple run --restart'") from None
