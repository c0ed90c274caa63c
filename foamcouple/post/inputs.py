"""The result files ``foamcouple post`` reads back, parsed and checked before anything is written (issue 11).

A missing, truncated, garbage or valid-but-wrong file (an array of the wrong shape or with NaN, JSON of the
wrong type, a CSV without a column or with a non-numeric cell, a series naming a file outside the case) is one
:class:`FoamcoupleError` naming the file and the way out (:mod:`foamcouple.case.reading` reads them), which
depends on who writes the file:

* ``statistics.npz``: each outer iteration; ``foamcouple run`` finishes an interrupted run, a finished run only
  gets it back with ``foamcouple run --restart``;
* ``coupling.json``: ``foamcouple run`` writes it again from the checkpoint (a finished run without a new outer
  iteration), as it does ``history.csv``, which the case reads (:meth:`foamcouple.case.Case.history`);
* ``particles/particles.vtp.series``: the particle snapshots; post draws none without it;
* a box's ``box.csv`` and ``summary.json``: ``foamcouple run`` runs the box again.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from foamcouple.case import Case
from foamcouple.case.history import REWRITTEN_BY_RUN
from foamcouple.case.reading import Damaged, csv_rows, failure, json_object, number, read_npz
from foamcouple.snapshots import SERIES

BOX_PLOTTED = ("t", "T", "Txx", "Tyy", "Tzz", "Trot")


def _fix_statistics(case: Case) -> str:
    return (f"it is written by each outer iteration: 'foamcouple run {case}' finishes an interrupted run, a "
            f"finished one needs 'foamcouple run --restart {case}'")


def _fix_series(case: Case) -> str:
    return f"remove it (post then draws no particle snapshot) or start over with 'foamcouple run --restart {case}'"


def _fix_box(case: Case) -> str:
    return f"'foamcouple run {case}' runs the box again"


def _array(arrays: dict, name: str, shape: tuple, low: float, high: float) -> np.ndarray:
    """``arrays[name]`` as float: the shape (None: any length), finite, within [low, high]."""
    if name not in arrays:
        raise Damaged(f"no array '{name}'")
    values = arrays[name]
    if values.dtype.kind not in "fiu" or values.ndim != len(shape) or any(
            want is not None and got != want for got, want in zip(values.shape, shape)):
        raise Damaged(f"array '{name}' is {values.dtype} {values.shape}, expected floats of shape "
                      f"{tuple('any' if s is None else s for s in shape)}")
    values = values.astype(float)
    if not np.all(np.isfinite(values)) or (values.size and (values.min() < low or values.max() > high)):
        raise Damaged(f"array '{name}' holds NaN, inf or values outside [{low:g}, {high:g}]")
    return values


def read_statistics(case: Case, n_cells: int, with_velocity: bool = False) -> dict[str, np.ndarray]:
    """``alpha`` (n_cells,) and ``alpha_batches`` (B >= 1, n_cells) of the last averaging window; with
    ``with_velocity`` also the mean particle ``velocity`` (n_cells, 3) and ``axial_velocity_batches`` (B, n_cells)."""
    path = case.statistics_file
    try:
        if not path.exists():
            raise Damaged("missing")
        try:
            arrays = read_npz(path)
        except ValueError as exc:
            raise Damaged(f"not a readable npz archive ({exc})") from None
        alpha = _array(arrays, "alpha", (n_cells,), 0.0, 1.0)
        batches = _array(arrays, "alpha_batches", (None, n_cells), 0.0, 1.0)
        if len(batches) < 1:
            raise Damaged("array 'alpha_batches' has no batch")
        read = {"alpha": alpha, "alpha_batches": batches}
        if with_velocity:
            read["velocity"] = _array(arrays, "velocity", (n_cells, 3), -math.inf, math.inf)
            read["axial_velocity_batches"] = _array(arrays, "axial_velocity_batches", (len(batches), n_cells),
                                                    -math.inf, math.inf)
    except Damaged as why:
        raise failure(path, str(why), _fix_statistics(case)) from None
    return read


def read_coupling(case: Case) -> dict:
    """The run's counters and verdict (``coupling.json``): a JSON object; ``standard_errors`` a table."""
    path = case.coupling_file
    try:
        run = json_object(path)
        if not isinstance(run.get("standard_errors", {}), dict):
            raise Damaged("'standard_errors' is not an object")
    except Damaged as why:
        raise failure(path, str(why), REWRITTEN_BY_RUN.format(case=case)) from None
    return run


def read_snapshot(case: Case) -> tuple[np.ndarray, np.ndarray] | None:
    """(points (n, 3), speed (n,)) of the last particle snapshot the series names, None without a series.
    The series may name only a ``.vtp`` file of its own directory (no path: it is the case's file)."""
    series = case.particles_dir / SERIES
    if not series.exists() and not series.is_symlink():
        return None
    try:
        files = json_object(series).get("files")
        if not isinstance(files, list) or not files or not isinstance(files[-1], dict):
            raise Damaged("no 'files' list of snapshots")
        name = files[-1].get("name")
        if not (isinstance(name, str) and name.endswith(".vtp") and name == Path(name).name
                and "\\" not in name and "\x00" not in name):
            raise Damaged(f"the last snapshot's name {str(name)[:40]!r} is not a .vtp file of its directory")
        path = series.parent / name
        if not path.is_file():
            raise Damaged(f"it names {name}, which is missing")
        try:
            import pyvista

            cloud = pyvista.read(path)
            points = np.asarray(cloud.points, dtype=float).reshape(-1, 3)
            speed = np.asarray(cloud.point_data["speed"], dtype=float).reshape(-1)
        except Exception as exc:  # noqa: BLE001 - VTK on untrusted bytes: any failure means a damaged file
            raise Damaged(f"its snapshot {name} is not readable ({type(exc).__name__})") from None
        if len(speed) != len(points) or not (np.all(np.isfinite(points)) and np.all(np.isfinite(speed))):
            raise Damaged(f"its snapshot {name} has {len(points)} points, {len(speed)} speeds or NaN")
    except Damaged as why:
        raise failure(series, str(why), _fix_series(case)) from None
    return points, speed


def read_box(case: Case) -> tuple[dict[str, np.ndarray], dict]:
    """The columns of ``box.csv`` that post plots (finite numbers) and the box's ``summary.json`` (an object)."""
    path = case.box_file
    try:
        rows = csv_rows(path, BOX_PLOTTED)
        columns = {key: np.array([number(row[key], f"line {n}: {key}") for n, row in enumerate(rows, start=2)])
                   for key in BOX_PLOTTED}
        if not all(np.all(np.isfinite(v)) for v in columns.values()):
            raise Damaged("a plotted column holds nan or inf")
    except Damaged as why:
        raise failure(path, str(why), _fix_box(case)) from None
    path = case.summary_file
    try:
        summary = json_object(path)
    except Damaged as why:
        raise failure(path, str(why), _fix_box(case)) from None
    return columns, summary


def read_gas_summary(case: Case) -> dict:
    """A gas-only case's ``summary.json`` (written by ``foamcouple run``)."""
    path = case.summary_file
    try:
        summary = json_object(path)
    except Damaged as why:
        raise failure(path, str(why), f"'foamcouple run {case}' writes it") from None
    return summary
