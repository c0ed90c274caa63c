"""The result files ``foamcouple post`` reads back, parsed and checked before anything is written (issue 11).

A missing, truncated, garbage or valid-but-wrong file (an array of the wrong shape or with NaN, JSON of the
wrong type, a CSV without a column or with a non-numeric cell, a series naming a file outside the case) is one
:class:`FoamcoupleError` naming the file and the way out, which depends on who writes the file:

* ``statistics.npz``: each outer iteration; ``foamcouple run`` finishes an interrupted run, a finished run only
  gets it back with ``foamcouple run --restart``;
* ``coupling.json``, ``history.csv``: ``foamcouple run`` writes them again from the checkpoint (a finished run
  without a new outer iteration);
* ``particles/particles.vtp.series``: the particle snapshots; post draws none without it;
* a box's ``box.csv`` and ``summary.json``: ``foamcouple run`` runs the box again.
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path

import numpy as np

from foamcouple.errors import FoamcoupleError
from foamcouple.resume import read_npz

HISTORY_PLOTTED = ("dU", "dalpha", "dsource", "dalpha_noise", "dsource_noise")  # the changes and their noise levels
BOX_PLOTTED = ("t", "T", "Txx", "Tyy", "Tzz", "Trot")
SERIES = Path("particles") / "particles.vtp.series"


class _Damaged(Exception):
    """Why a file cannot be used (turned into a FoamcoupleError with the file's way out)."""


def _fix_rerun(case_dir: Path) -> str:
    return f"'foamcouple run {case_dir}' writes it again (a finished run from its checkpoint, without new iterations)"


def _fix_statistics(case_dir: Path) -> str:
    return (f"it is written by each outer iteration: 'foamcouple run {case_dir}' finishes an interrupted run, a "
            f"finished one needs 'foamcouple run --restart {case_dir}'")


def _fix_series(case_dir: Path) -> str:
    return f"remove it (post then draws no particle snapshot) or start over with 'foamcouple run --restart {case_dir}'"


def _fix_box(case_dir: Path) -> str:
    return f"'foamcouple run {case_dir}' runs the box again"


def _fail(path: Path, why: str, fix: str) -> FoamcoupleError:
    return FoamcoupleError(f"{path}: {why}: {fix}")


def _text(path: Path) -> str:
    if not path.exists():
        raise _Damaged("missing")
    try:
        return path.read_bytes().decode("utf-8")
    except OSError as exc:
        raise _Damaged(f"cannot read it ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise _Damaged(f"not UTF-8 text (byte offset {exc.start})") from None


def _json_object(path: Path) -> dict:
    """The JSON object in ``path``."""
    try:
        value = json.loads(_text(path))
    except (ValueError, RecursionError) as exc:  # json.JSONDecodeError, int digit limit, deep nesting
        raise _Damaged(f"not valid JSON ({type(exc).__name__}: {str(exc)[:80]})") from None
    if not isinstance(value, dict):
        raise _Damaged(f"a JSON {type(value).__name__}, not an object")
    return value


def _array(arrays: dict, name: str, shape: tuple, low: float, high: float) -> np.ndarray:
    """``arrays[name]`` as float: the shape (None: any length), finite, within [low, high]."""
    if name not in arrays:
        raise _Damaged(f"no array '{name}'")
    values = arrays[name]
    if values.dtype.kind not in "fiu" or values.ndim != len(shape) or any(
            want is not None and got != want for got, want in zip(values.shape, shape)):
        raise _Damaged(f"array '{name}' is {values.dtype} {values.shape}, expected floats of shape "
                       f"{tuple('any' if s is None else s for s in shape)}")
    values = values.astype(float)
    if not np.all(np.isfinite(values)) or (values.size and (values.min() < low or values.max() > high)):
        raise _Damaged(f"array '{name}' holds NaN, inf or values outside [{low:g}, {high:g}]")
    return values


def read_statistics(out: Path, case_dir: Path, n_cells: int, with_velocity: bool = False) -> dict[str, np.ndarray]:
    """``alpha`` (n_cells,) and ``alpha_batches`` (B >= 1, n_cells) of the last averaging window; with
    ``with_velocity`` also the mean particle ``velocity`` (n_cells, 3) and ``axial_velocity_batches`` (B, n_cells)."""
    path = out / "statistics.npz"
    try:
        if not path.exists():
            raise _Damaged("missing")
        try:
            arrays = read_npz(path)
        except ValueError as exc:
            raise _Damaged(f"not a readable npz archive ({exc})") from None
        alpha = _array(arrays, "alpha", (n_cells,), 0.0, 1.0)
        batches = _array(arrays, "alpha_batches", (None, n_cells), 0.0, 1.0)
        if len(batches) < 1:
            raise _Damaged("array 'alpha_batches' has no batch")
        read = {"alpha": alpha, "alpha_batches": batches}
        if with_velocity:
            read["velocity"] = _array(arrays, "velocity", (n_cells, 3), -math.inf, math.inf)
            read["axial_velocity_batches"] = _array(arrays, "axial_velocity_batches", (len(batches), n_cells),
                                                    -math.inf, math.inf)
    except _Damaged as why:
        raise _fail(path, str(why), _fix_statistics(case_dir)) from None
    return read


def read_coupling(out: Path, case_dir: Path) -> dict:
    """The run's counters and verdict (``coupling.json``): a JSON object; ``standard_errors`` a table."""
    path = out / "coupling.json"
    try:
        run = _json_object(path)
        if not isinstance(run.get("standard_errors", {}), dict):
            raise _Damaged("'standard_errors' is not an object")
    except _Damaged as why:
        raise _fail(path, str(why), _fix_rerun(case_dir)) from None
    return run


def _number(text, where: str) -> float:
    """A history or box cell as a float; '' and 'nan' are nan (an iteration without that figure)."""
    if text is None:
        raise _Damaged(f"{where} is missing (a short row)")
    if text.strip() in ("", "nan"):
        return math.nan
    try:
        return float(text)
    except ValueError:
        raise _Damaged(f"{where} = {text[:20]!r} is not a number") from None


def _rows(path: Path, columns: tuple[str, ...]) -> list[dict]:
    try:
        reader = csv.DictReader(io.StringIO(_text(path), newline=""))
        rows = list(reader)
    except csv.Error as exc:
        raise _Damaged(f"not a CSV table ({exc})") from None
    missing = [c for c in columns if c not in (reader.fieldnames or [])]
    if missing:
        raise _Damaged(f"no column {', '.join(missing)}")
    if not rows:
        raise _Damaged("no rows")
    return rows


def read_history(out: Path, case_dir: Path) -> tuple[list[int], dict[str, list[float]]]:
    """The outer iterations of ``history.csv`` and their dU, dalpha, dsource and the noise levels the alpha and
    source changes are judged against (dalpha_noise, dsource_noise; nan where not measured)."""
    path = out / "history.csv"
    try:
        rows = _rows(path, ("iteration", *HISTORY_PLOTTED))
        iterations = []
        for number, row in enumerate(rows, start=2):
            text = row["iteration"]
            try:
                iterations.append(int(text))
            except (TypeError, ValueError):
                raise _Damaged(f"line {number}: iteration = {str(text)[:20]!r} is not an integer") from None
        values = {key: [_number(row[key], f"line {n}: {key}") for n, row in enumerate(rows, start=2)]
                  for key in HISTORY_PLOTTED}
    except _Damaged as why:
        raise _fail(path, str(why), _fix_rerun(case_dir)) from None
    return iterations, values


def read_snapshot(out: Path, case_dir: Path) -> tuple[np.ndarray, np.ndarray] | None:
    """(points (n, 3), speed (n,)) of the last particle snapshot the series names, None without a series.
    The series may name only a ``.vtp`` file of its own directory (no path: it is the case's file)."""
    series = out / SERIES
    if not series.exists() and not series.is_symlink():
        return None
    try:
        files = _json_object(series).get("files")
        if not isinstance(files, list) or not files or not isinstance(files[-1], dict):
            raise _Damaged("no 'files' list of snapshots")
        name = files[-1].get("name")
        if not (isinstance(name, str) and name.endswith(".vtp") and name == Path(name).name
                and "\\" not in name and "\x00" not in name):
            raise _Damaged(f"the last snapshot's name {str(name)[:40]!r} is not a .vtp file of its directory")
        path = series.parent / name
        if not path.is_file():
            raise _Damaged(f"it names {name}, which is missing")
        try:
            import pyvista

            cloud = pyvista.read(path)
            points = np.asarray(cloud.points, dtype=float).reshape(-1, 3)
            speed = np.asarray(cloud.point_data["speed"], dtype=float).reshape(-1)
        except Exception as exc:  # noqa: BLE001 - VTK on untrusted bytes: any failure means a damaged file
            raise _Damaged(f"its snapshot {name} is not readable ({type(exc).__name__})") from None
        if len(speed) != len(points) or not (np.all(np.isfinite(points)) and np.all(np.isfinite(speed))):
            raise _Damaged(f"its snapshot {name} has {len(points)} points, {len(speed)} speeds or NaN")
    except _Damaged as why:
        raise _fail(series, str(why), _fix_series(case_dir)) from None
    return points, speed


def read_box(out: Path, case_dir: Path) -> tuple[dict[str, np.ndarray], dict]:
    """The columns of ``box.csv`` that post plots (finite numbers) and the box's ``summary.json`` (an object)."""
    path = out / "box.csv"
    try:
        rows = _rows(path, BOX_PLOTTED)
        columns = {key: np.array([_number(row[key], f"line {n}: {key}") for n, row in enumerate(rows, start=2)])
                   for key in BOX_PLOTTED}
        if not all(np.all(np.isfinite(v)) for v in columns.values()):
            raise _Damaged("a plotted column holds nan or inf")
    except _Damaged as why:
        raise _fail(path, str(why), _fix_box(case_dir)) from None
    path = out / "summary.json"
    try:
        summary = _json_object(path)
    except _Damaged as why:
        raise _fail(path, str(why), _fix_box(case_dir)) from None
    return columns, summary


def read_gas_summary(out: Path, case_dir: Path) -> dict:
    """A gas-only case's ``summary.json`` (written by ``foamcouple run``)."""
    path = out / "summary.json"
    try:
        summary = _json_object(path)
    except _Damaged as why:
        raise _fail(path, str(why), f"'foamcouple run {case_dir}' writes it") from None
    return summary
