"""Particle snapshots as VTK PolyData (``.vtp``) with a ParaView ``.series`` file that plays them in time.

Written by the coupled run (``postProcessing/foamcouple/particles/``), read back by ``post``: a low layer
(it imports only :mod:`foamcouple.atomic` and :mod:`foamcouple.errors`), so the run does not import ``post``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from foamcouple import atomic
from foamcouple.errors import FoamcoupleError


def write_snapshot(directory: Path, index: int, time: float, points: np.ndarray,
                   point_data: dict[str, np.ndarray]) -> Path:
    """Write ``particles_<index>.vtp`` atomically and add it to ``particles.vtp.series``."""
    import pyvista

    directory.mkdir(parents=True, exist_ok=True)
    name = f"particles_{index:04d}.vtp"
    cloud = pyvista.PolyData(np.ascontiguousarray(points, dtype=np.float64))
    for key, values in point_data.items():
        cloud.point_data[key] = np.ascontiguousarray(values)
    tmp = directory / f".tmp_{name}"
    cloud.save(tmp)
    os.replace(tmp, directory / name)
    _add_to_series(directory / "particles.vtp.series", name, time)
    return directory / name


def _add_to_series(series: Path, name: str, time: float) -> None:
    entries = _entries(series) if series.exists() else []
    entries = [e for e in entries if e["name"] != name] + [{"name": name, "time": float(time)}]
    entries.sort(key=lambda e: e["time"])
    atomic.write_text(series, json.dumps({"file-series-version": "1.0", "files": entries}, indent=1) + "\n")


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
