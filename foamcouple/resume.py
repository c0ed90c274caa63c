"""Resuming a coupled run safely (issue 11): the checkpoint validated on load, the journal of the outer
iteration in progress, the lock that keeps a second run out, and ``--restart``.

* **Checkpoint** (``postProcessing/foamcouple/checkpoint.npz``): the tracker state, the relaxed sources and the
  history, with the scene's fingerprint (every key but ``run.np``, ``run.threads`` and
  ``coupling.max_iterations``, which a resume may change). On load
  every array is checked (known names, one parcel count, finite values, cell ids in range, source shapes)
  and the meta data (types, a time directory that exists); anything else is a one-line error naming the
  file and ``--restart``.
* **Journal** (``iteration.json``): written before an outer iteration touches the case, removed when its
  checkpoint is saved. Time directories newer than the checkpoint are removed on resume only when the journal
  says an iteration was in progress from exactly that time; others (a ``simpleFoam`` run by hand, say) make
  ``run`` refuse, naming them.
* **Lock**: :mod:`foamcouple.run_lock` (held by :func:`foamcouple.verbs.run` for every scene kind).
* ``--restart`` moves the time directories after 0, ``processor*``, the function objects' output and
  foamcouple's state (all of ``postProcessing`` but the lock) into ``foamcouple-aside-<stamp>/`` in the case
  (never deletes them) and says so.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import re
import shutil
import time
from pathlib import Path

import numpy as np

from foamcouple import atomic
from foamcouple.convergence import ADVICE
from foamcouple.errors import FoamcoupleError
from foamcouple.foam.casedir import time_dirs
from foamcouple.run_lock import LOCK_NAME

RESTART = "run 'foamcouple run --restart {case}' to start the coupled run over (its results are moved aside)"
RESUME_FREE_KEYS = {("run", "np"), ("run", "threads"), ("coupling", "max_iterations")}
META_TYPES = {"iteration": int, "gas_time": str, "wall_time": (int, float), "converged": bool, "history": list,
              "failed": dict, "fingerprint": str, "gas_only_dp": (int, float, type(None)), "budget": (dict, type(None))}
#: the per-parcel arrays of the tracker's state (``cloud_<name>``): 3-vectors, floats, integers
CLOUD_VECTORS = ("position", "velocity", "omega", "eddy_velocity")
CLOUD_POSITIVE = ("weight", "diameter", "density")
CLOUD_INTEGERS = ("cell", "ident")
SCALARS = 6  # injected mass, injected parcels, steps, time, carry, next ident (Tracker.state)
INT_MAX = 2**63 - 1
COUPLED_FIELDS = ("alpha.particles", "particleForce")


def scene_fingerprint(scene) -> str:
    """sha256 of the resolved scene without the keys a resume may change."""
    data = scene.to_dict()
    for section, key in RESUME_FREE_KEYS:
        data[section].pop(key, None)
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def read_npz(path: Path) -> dict[str, np.ndarray]:
    """The arrays of an ``np.savez`` archive; ValueError (naming the cause) for anything else: a missing,
    truncated or garbage file, a directory, a bad CRC, a zip member compressed or encrypted by flipped flag bits
    (zlib.error, NotImplementedError, RuntimeError), a bare ``.npy``, pickled objects, a header claiming an
    array larger than its data."""
    try:
        data = np.load(path, allow_pickle=False)
        if not isinstance(data, np.lib.npyio.NpzFile):
            raise ValueError("a single array, not an npz archive")
        with data:
            return {name: data[name] for name in data.files}
    except Exception as exc:  # noqa: BLE001 - parsing untrusted bytes: every failure means a damaged file
        raise ValueError(f"{type(exc).__name__}: {str(exc)[:80]}") from None


def write_checkpoint(path: Path, meta: dict, arrays: dict[str, np.ndarray]) -> None:
    buffer = io.BytesIO()
    np.savez(buffer, meta=np.array(json.dumps(meta)), **arrays)
    atomic.write_bytes(path, buffer.getvalue())


def read_checkpoint(path: Path, case_dir: Path, *, fingerprint: str, n_cells: int, array_names: set[str],
                    n_rows: int | None = None) -> tuple[dict, dict[str, np.ndarray]] | None:
    """(meta, arrays) of a valid checkpoint, None when there is none; a one-line error for anything else
    (``n_rows``: the mesh's axial rows, the length of ``previous_alpha_rows``)."""
    if not path.exists() and not path.is_symlink():
        return None
    hint = RESTART.format(case=case_dir)

    def corrupt(why: str) -> FoamcoupleError:
        return FoamcoupleError(f"{path}: {why}: {hint}")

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
    if not (math.isfinite(gas_time) and gas_time > 0 and (case_dir / meta["gas_time"]).is_dir()):
        raise corrupt(f"meta 'gas_time' = {meta['gas_time']!r} is not a time directory of the case")
    if meta["iteration"] < 1:
        raise corrupt("meta 'iteration' out of range")
    _check_arrays(arrays, array_names, n_cells, corrupt, n_rows=n_rows)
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


def _check_arrays(arrays: dict[str, np.ndarray], names: set[str], n_cells: int, corrupt, *,
                  n_rows: int | None = None) -> None:
    """Names, kinds, shapes and ranges of the checkpoint's arrays, so that restoring them and tracking on
    (kernels without bounds checks) cannot fail or read out of bounds."""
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
    from foamcouple.backends.numba.move import N_COUNTERS

    if arrays["counters"].shape != (N_COUNTERS,) or arrays["scalars"].shape != (SCALARS,):
        raise corrupt("the counters do not fit the tracker")
    scalars, ident = arrays["scalars"], arrays["cloud_ident"]
    # int() of these goes into int64 arrays and counters (a count of 1e30 was an OverflowError)
    if not (np.all(scalars[:4] >= 0) and scalars[5] >= 0 and np.all(np.abs(scalars) < INT_MAX)
            and (not ident.size or ident.min() >= 0)):
        raise corrupt("the tracker's counts (injected, steps, time, next parcel id) are out of range")
    for name, shape in previous.items():
        if name in arrays and shape is not None and arrays[name].shape != shape:
            raise corrupt(f"array '{name}' does not fit the mesh")


def journal_path(out_dir: Path) -> Path:
    return Path(out_dir) / "iteration.json"


def begin_iteration(out_dir: Path, iteration: int, latest_time: str) -> None:
    atomic.write_json(journal_path(out_dir), {"iteration": iteration, "started_after": latest_time})


def end_iteration(out_dir: Path) -> None:
    journal_path(out_dir).unlink(missing_ok=True)


def clean_interrupted(case_dir: Path, out_dir: Path, resume_time: str) -> None:
    """Remove what an interrupted outer iteration left (time directories newer than ``resume_time``,
    decomposed processors) when the journal says it started from ``resume_time``; refuse otherwise."""
    newer = [d for d in time_dirs(case_dir) if float(d.name) > float(resume_time)]
    journal = journal_path(out_dir)
    started = None
    if journal.is_file():
        try:
            started = json.loads(journal.read_text()).get("started_after")
        except (OSError, ValueError, AttributeError):
            started = None
    if newer and str(started) != resume_time:
        names = ", ".join(d.name for d in newer)
        raise FoamcoupleError(f"{case_dir}: time directories {names} are newer than the last coupled iteration "
                              f"({resume_time}) and were not written by it: move them away, or "
                              + RESTART.format(case=case_dir))
    for directory in newer:
        shutil.rmtree(directory)
    for processor in case_dir.glob("processor*"):
        shutil.rmtree(processor)
    end_iteration(out_dir)


def refuse_orphan_results(case_dir: Path) -> None:
    """Without a checkpoint, a time directory holding coupled fields means the run state was lost."""
    coupled = [d.name for d in time_dirs(case_dir) if float(d.name) > 0 and any((d / f).is_file() for f in COUPLED_FIELDS)]
    if coupled:
        raise FoamcoupleError(f"{case_dir}: coupled results in {', '.join(coupled)} but no checkpoint "
                              "(postProcessing/foamcouple/checkpoint.npz): " + RESTART.format(case=case_dir))


#: The gas solver's log of one outer iteration (``log.simpleFoam.3``): a restart moves them aside.
ITERATION_LOG = re.compile(r"log\.\w+\.\d+")


def restart(case_dir: Path, out_dir: Path, say=print) -> Path | None:
    """Move the time directories after 0, the processor directories, the gas logs of the outer iterations and
    foamcouple's state aside, and ``say`` so; returns the folder (None when there was nothing to move)."""
    movable = [d for d in time_dirs(case_dir) if float(d.name) > 0] + sorted(case_dir.glob("processor*"))
    movable += sorted(log for log in case_dir.glob("log.*") if ITERATION_LOG.fullmatch(log.name))
    post = out_dir.parent  # postProcessing/: the function objects' rows (pressure) and foamcouple's state
    if post.is_dir():
        movable += sorted(p for p in post.iterdir() if p != out_dir)
    if out_dir.is_dir():
        movable += sorted(p for p in out_dir.iterdir() if p.name != LOCK_NAME)
    if not movable:
        return None
    aside = case_dir / f"foamcouple-aside-{time.strftime('%Y%m%d-%H%M%S')}"
    aside.mkdir()
    for path in movable:
        target = aside / path.relative_to(case_dir)
        target.parent.mkdir(parents=True, exist_ok=True)
        path.rename(target)
    say(f"foamcouple: --restart moved {len(movable)} time directories, logs and state files to {aside}")
    return aside
