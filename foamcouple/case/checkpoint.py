"""The coupled run's checkpoint (``checkpoint.npz``, issue 11): the tracker state, the relaxed sources and the
history, with meta data — the scene's fingerprint (:func:`foamcouple.resume.scene_fingerprint`) and the number
of the tracker's counters (``n_counters``), so that checking a checkpoint reads its counts from the file and
loads no kernel. On load every array is checked (known names, one parcel count, finite values, cell ids in
range, source shapes, the counters the meta data names) and the meta data (types, a time directory that
exists); anything else is a one-line error naming the file and the way to start over."""

from __future__ import annotations

import io
import json
import math
from pathlib import Path

import numpy as np

from foamcouple import atomic
from foamcouple.case.reading import read_npz
from foamcouple.convergence import ADVICE
from foamcouple.errors import FoamcoupleError

META_TYPES = {"iteration": int, "gas_time": str, "wall_time": (int, float), "converged": bool, "history": list,
              "failed": dict, "fingerprint": str, "gas_only_dp": (int, float, type(None)), "budget": (dict, type(None)),
              "n_counters": int}
#: the per-parcel arrays of the tracker's state (``cloud_<name>``): 3-vectors, floats, integers
CLOUD_VECTORS = ("position", "velocity", "omega", "eddy_velocity")
CLOUD_POSITIVE = ("weight", "diameter", "density")
CLOUD_INTEGERS = ("cell", "ident")
SCALARS = 6  # injected mass, injected parcels, steps, time, carry, next ident (Tracker.state)
INT_MAX = 2**63 - 1


def write_checkpoint(path: Path, meta: dict, arrays: dict[str, np.ndarray]) -> None:
    """``arrays`` and ``meta`` (as JSON text, the ``meta`` array) in one npz archive, written atomically."""
    buffer = io.BytesIO()
    np.savez(buffer, meta=np.array(json.dumps(meta)), **arrays)
    atomic.write_bytes(path, buffer.getvalue())


def damaged(path: Path, why: str, hint: str) -> FoamcoupleError:
    """The one line of a checkpoint that cannot be resumed from: the file, why, ``hint`` (start over)."""
    return FoamcoupleError(f"{path}: {why}: {hint}")


def read_checkpoint(path: Path, *, hint: str, times: set[str], fingerprint: str, n_cells: int,
                    array_names: set[str], n_rows: int | None = None) -> tuple[dict, dict[str, np.ndarray]] | None:
    """(meta, arrays) of a valid checkpoint, None when there is none; a one-line error ending in ``hint`` for
    anything else (``times``: the names of the case's time directories; ``n_rows``: the mesh's axial rows, the
    length of ``previous_alpha_rows``)."""
    if not path.exists() and not path.is_symlink():
        return None

    def corrupt(why: str) -> FoamcoupleError:
        return damaged(path, why, hint)

    try:
        arrays = read_npz(path)
    except ValueError as exc:
        raise corrupt(f"not a readable checkpoint ({exc})") from None
    try:
        meta = arrays.pop("meta")
        if meta.dtype.kind != "U" or meta.ndim != 0:
            raise ValueError("not a text")
        meta = json.loads(str(meta))
    except (ValueError, KeyError, RecursionError) as exc:  # json.JSONDecodeError is a ValueError
        raise corrupt(f"not a readable checkpoint (meta: {type(exc).__name__}: {str(exc)[:80]})") from None
    if not isinstance(meta, dict):
        raise corrupt("no meta data")
    for key, kind in META_TYPES.items():
        if key not in meta or not isinstance(meta[key], kind) or (kind is int and isinstance(meta[key], bool)):
            raise corrupt(f"meta '{key}' missing or of the wrong type")
    _check_meta(meta, corrupt)
    if meta["fingerprint"] != fingerprint:
        raise FoamcoupleError(f"{path} was written for another scene (scene.toml changed since): {hint}")
    try:
        gas_time = float(meta["gas_time"])
    except ValueError:
        gas_time = math.nan
    if not (math.isfinite(gas_time) and gas_time > 0 and meta["gas_time"] in times):
        raise corrupt(f"meta 'gas_time' = {meta['gas_time']!r} is not a time directory of the case")
    if meta["iteration"] < 1:
        raise corrupt("meta 'iteration' out of range")
    _check_arrays(arrays, array_names, n_cells, meta["n_counters"], corrupt, n_rows=n_rows)
    return meta, arrays


def _check_meta(meta: dict, corrupt) -> None:
    """The meta data the resumed run uses beyond its types: a verdict it can print, history rows it can
    write back, finite figures."""
    failed = meta["failed"]
    if not all(name in ADVICE and isinstance(text, str) for name, text in failed.items()):
        raise corrupt("meta 'failed' names unknown convergence tests")
    if not all(isinstance(row, dict) for row in meta["history"]):
        raise corrupt("meta 'history' rows are not tables")
    for key in ("wall_time", "gas_only_dp"):
        if meta[key] is not None and not (math.isfinite(meta[key]) and abs(meta[key]) < 1e300):
            raise corrupt(f"meta '{key}' is not a finite number")


def _check_arrays(arrays: dict[str, np.ndarray], names: set[str], n_cells: int, n_counters: int, corrupt, *,
                  n_rows: int | None = None) -> None:
    """Names, kinds, shapes and ranges of the checkpoint's arrays, so that restoring them and tracking on
    (kernels without bounds checks) cannot fail or read out of bounds; the counters as many as the meta data
    says (whether the tracker counts as many is its caller's check: this module loads no kernel)."""
    previous = {"previous_U": (n_cells, 2), "previous_alpha": (n_cells,),
                "previous_alpha_rows": (n_rows,) if n_rows is not None else None}
    unknown = sorted(set(arrays) - names - set(previous))
    missing = sorted(names - set(arrays))
    if unknown or missing:
        raise corrupt(f"unknown arrays {unknown} or missing arrays {missing}")
    for name, values in arrays.items():
        integer = name in {f"cloud_{k}" for k in CLOUD_INTEGERS}
        if values.dtype.kind not in ("iu" if integer else "f"):
            raise corrupt(f"array '{name}' is not {'integer' if integer else 'floating point'}")
        if values.dtype.kind == "f" and not np.all(np.isfinite(values)):
            raise corrupt(f"array '{name}' holds NaN or inf")
    cloud = {k: v for k, v in arrays.items() if k.startswith("cloud_")}
    counts = {v.shape[0] if v.ndim else -1 for v in cloud.values()}
    if len(counts) != 1 or -1 in counts:
        raise corrupt("the parcel arrays have different lengths")
    for name, values in cloud.items():
        shape = (len(values), 3) if name[len("cloud_"):] in CLOUD_VECTORS else (len(values),)
        if values.shape != shape:
            raise corrupt(f"array '{name}' has shape {values.shape}, not {shape}")
    if not all(np.all(arrays[f"cloud_{k}"] > 0) for k in CLOUD_POSITIVE if f"cloud_{k}" in arrays):
        raise corrupt("parcels with a weight, diameter or density <= 0")
    if not all(np.all(arrays[f"cloud_{k}"] >= 0) for k in ("eddy_age", "eddy_lifetime") if f"cloud_{k}" in arrays):
        raise corrupt("parcels with a negative eddy age or lifetime")
    cells = arrays["cloud_cell"]
    if cells.size and (cells.min() < -1 or cells.max() >= n_cells):
        raise corrupt(f"cell ids outside 0..{n_cells - 1}")
    if arrays["force"].shape != (n_cells, 3) or arrays["sp"].shape != (n_cells,):
        raise corrupt("the source arrays do not fit the mesh")
    if arrays["mean_slip"].shape != (n_cells, 3):
        raise corrupt("the mean slip does not fit the mesh")
    if arrays["volume_fraction"].shape != (n_cells,) or np.any(arrays["volume_fraction"] < 0):
        raise corrupt("the particle volume fraction does not fit the mesh or is negative")
    if arrays["counters"].shape != (n_counters,) or arrays["scalars"].shape != (SCALARS,):
        raise corrupt("the counters do not fit the tracker")
    scalars, ident = arrays["scalars"], arrays["cloud_ident"]
    # int() of these goes into int64 arrays and counters (a count of 1e30 was an OverflowError)
    if not (np.all(scalars[:4] >= 0) and scalars[5] >= 0 and np.all(np.abs(scalars) < INT_MAX)
            and (not ident.size or ident.min() >= 0)):
        raise corrupt("the tracker's counts (injected, steps, time, next parcel id) are out of range")
    for name, shape in previous.items():
        if name in arrays and shape is not None and arrays[name].shape != shape:
            raise corrupt(f"array '{name}' does not fit the mesh")
