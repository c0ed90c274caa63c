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
* **Lock** (``run.lock``, an ``flock`` the kernel releases when the process dies): a second ``foamcouple run``
  of the case is a one-line error.
* ``--restart`` moves the time directories after 0, ``processor*``, the function objects' output and
  foamcouple's state (all of ``postProcessing`` but the lock) into ``foamcouple-aside-<stamp>/`` in the case
  (never deletes them) and says so.
"""

from __future__ import annotations

import fcntl
import hashlib
import io
import json
import math
import os
import shutil
import time
import zipfile
from pathlib import Path

import numpy as np

from foamcouple import atomic
from foamcouple.errors import FoamcoupleError
from foamcouple.foam.fields import time_dirs

RESTART = "run 'foamcouple run --restart {case}' to start the coupled run over (its results are moved aside)"
RESUME_FREE_KEYS = {("run", "np"), ("run", "threads"), ("coupling", "max_iterations")}
META_TYPES = {"iteration": int, "gas_time": str, "wall_time": (int, float), "converged": bool, "history": list,
              "failed": dict, "fingerprint": str}
COUPLED_FIELDS = ("alpha.particles", "particleForce")


def scene_fingerprint(scene) -> str:
    """sha256 of the resolved scene without the keys a resume may change."""
    data = scene.to_dict()
    for section, key in RESUME_FREE_KEYS:
        data[section].pop(key, None)
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def write_checkpoint(path: Path, meta: dict, arrays: dict[str, np.ndarray]) -> None:
    buffer = io.BytesIO()
    np.savez(buffer, meta=np.array(json.dumps(meta)), **arrays)
    atomic.write_bytes(path, buffer.getvalue())


def read_checkpoint(path: Path, case_dir: Path, *, fingerprint: str, n_cells: int,
                    array_names: set[str]) -> tuple[dict, dict[str, np.ndarray]] | None:
    """(meta, arrays) of a valid checkpoint, None when there is none; a one-line error for anything else."""
    if not path.is_file():
        return None
    hint = RESTART.format(case=case_dir)

    def corrupt(why: str) -> FoamcoupleError:
        return FoamcoupleError(f"{path}: {why}: {hint}")

    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
        meta = json.loads(str(arrays.pop("meta")))
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile, json.JSONDecodeError) as exc:
        raise corrupt(f"not a readable checkpoint ({type(exc).__name__})") from None
    if not isinstance(meta, dict):
        raise corrupt("no meta data")
    for key, kind in META_TYPES.items():
        if not isinstance(meta.get(key), kind) or (kind is int and isinstance(meta[key], bool)):
            raise corrupt(f"meta '{key}' missing or of the wrong type")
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
    _check_arrays(arrays, array_names, n_cells, corrupt)
    return meta, arrays


def _check_arrays(arrays: dict[str, np.ndarray], names: set[str], n_cells: int, corrupt) -> None:
    unknown = sorted(set(arrays) - names - {k for k in arrays if k.startswith("previous_")})
    missing = sorted(names - set(arrays))
    if unknown or missing:
        raise corrupt(f"unknown arrays {unknown} or missing arrays {missing}")
    cloud = {k: v for k, v in arrays.items() if k.startswith("cloud_")}
    counts = {v.shape[0] if v.ndim else -1 for v in cloud.values()}
    if len(counts) != 1:
        raise corrupt("the parcel arrays have different lengths")
    for name, values in arrays.items():
        if values.dtype.kind not in "fiub":
            raise corrupt(f"array '{name}' is not numeric")
        if values.dtype.kind == "f" and not np.all(np.isfinite(values)):
            raise corrupt(f"array '{name}' holds NaN or inf")
    cells = arrays["cloud_cell"]
    if cells.size and (cells.min() < -1 or cells.max() >= n_cells):
        raise corrupt(f"cell ids outside 0..{n_cells - 1}")
    if arrays["force"].shape != (n_cells, 3) or arrays["sp"].shape != (n_cells,):
        raise corrupt("the source arrays do not fit the mesh")


class RunLock:
    """``with RunLock(out_dir):`` — the case's run lock (module docstring)."""

    def __init__(self, out_dir: Path, case_dir: Path) -> None:
        self.path, self.case_dir, self._file = Path(out_dir) / "run.lock", case_dir, None

    def __enter__(self) -> "RunLock":
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "a+")
        try:
            fcntl.flock(self._file, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._file.seek(0)
            holder = self._file.read().strip() or "?"
            self._file.close()
            raise FoamcoupleError(f"{self.case_dir} is being run by another 'foamcouple run' (pid {holder}): "
                                  "wait for it or stop it") from None
        self._file.seek(0)
        self._file.truncate()
        self._file.write(str(os.getpid()))
        self._file.flush()
        return self

    def __exit__(self, *exc) -> None:
        self._file.close()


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


def restart(case_dir: Path, out_dir: Path) -> Path | None:
    """Move the time directories after 0, the processor directories and foamcouple's state aside; returns
    the folder (None when there was nothing to move)."""
    movable = [d for d in time_dirs(case_dir) if float(d.name) > 0] + sorted(case_dir.glob("processor*"))
    post = out_dir.parent  # postProcessing/: the function objects' rows (pressure) and foamcouple's state
    if post.is_dir():
        movable += sorted(p for p in post.iterdir() if p != out_dir)
    if out_dir.is_dir():
        movable += sorted(p for p in out_dir.iterdir() if p.name != "run.lock")
    if not movable:
        return None
    aside = case_dir / f"foamcouple-aside-{time.strftime('%Y%m%d-%H%M%S')}"
    aside.mkdir()
    for path in movable:
        target = aside / path.relative_to(case_dir)
        target.parent.mkdir(parents=True, exist_ok=True)
        path.rename(target)
    print(f"foamcouple: --restart moved {len(movable)} time directories and state files to {aside}")
    return aside
