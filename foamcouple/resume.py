"""Resuming a coupled run safely (issue 11): what a resume removes, what it refuses, and ``--restart``.

* **Checkpoint** (``postProcessing/foamcouple/checkpoint.npz``, :mod:`foamcouple.case.checkpoint`): written
  with the scene's fingerprint (:func:`scene_fingerprint`: every key but ``run.np``, ``run.threads`` and
  ``coupling.max_iterations``, which a resume may change) and validated on load.
* **Journal** (``iteration.json``, :meth:`foamcouple.case.Case.begin_iteration`): written before an outer
  iteration touches the case, removed when its checkpoint is saved. Time directories newer than the checkpoint
  are removed on resume only when the journal says an iteration was in progress from exactly that time
  (:func:`clean_interrupted`); others (a ``simpleFoam`` run by hand, say) make ``run`` refuse, naming them.
* **Lock**: :mod:`foamcouple.run_lock` (held by :func:`foamcouple.verbs.run` for every scene kind).
* ``--restart`` (:func:`restart`) moves the time directories after 0, ``processor*``, the function objects'
  output and foamcouple's state (all of ``postProcessing`` but the lock) into ``foamcouple-aside-<stamp>/`` in
  the case (never deletes them) and says so.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import time
from pathlib import Path

from foamcouple.case import RESTART, Case
from foamcouple.errors import FoamcoupleError
from foamcouple.run_lock import LOCK_NAME

RESUME_FREE_KEYS = {("run", "np"), ("run", "threads"), ("coupling", "max_iterations")}
COUPLED_FIELDS = ("alpha.particles", "particleForce")


def scene_fingerprint(scene) -> str:
    """sha256 of the resolved scene without the keys a resume may change."""
    data = scene.to_dict()
    for section, key in RESUME_FREE_KEYS:
        data[section].pop(key, None)
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def clean_interrupted(case: Case, resume_time: str) -> None:
    """Remove what an interrupted outer iteration left (time directories newer than ``resume_time``,
    decomposed processors) when the journal says it started from ``resume_time``; refuse otherwise."""
    newer = [d for d in case.times if float(d.name) > float(resume_time)]
    if newer and str(case.journal_start()) != resume_time:
        names = ", ".join(d.name for d in newer)
        raise FoamcoupleError(f"{case}: time directories {names} are newer than the last coupled iteration "
                              f"({resume_time}) and were not written by it: move them away, or "
                              + RESTART.format(case=case))
    for directory in newer:
        shutil.rmtree(directory)
    for processor in case.processors:
        shutil.rmtree(processor)
    case.end_iteration()


def refuse_orphan_results(case: Case) -> None:
    """Without a checkpoint, a time directory holding coupled fields means the run state was lost."""
    coupled = [d.name for d in case.times if float(d.name) > 0 and any((d / f).is_file() for f in COUPLED_FIELDS)]
    if coupled:
        raise FoamcoupleError(f"{case}: coupled results in {', '.join(coupled)} but no checkpoint "
                              "(postProcessing/foamcouple/checkpoint.npz): " + RESTART.format(case=case))


def restart(case: Case, say=print) -> Path | None:
    """Move the time directories after 0, the processor directories, the gas logs of the outer iterations and
    foamcouple's state aside, and ``say`` so; returns the folder (None when there was nothing to move)."""
    out = case.output
    movable = [d for d in case.times if float(d.name) > 0] + case.processors
    movable += case.iteration_logs  # the outer iterations' gas logs
    post = out.parent  # postProcessing/: the function objects' rows (pressure) and foamcouple's state
    if post.is_dir():
        movable += sorted(p for p in post.iterdir() if p != out)
    if out.is_dir():
        movable += sorted(p for p in out.iterdir() if p.name != LOCK_NAME)
    if not movable:
        return None
    aside = case.path(f"foamcouple-aside-{time.strftime('%Y%m%d-%H%M%S')}")
    aside.mkdir()
    for path in movable:
        target = aside / path.relative_to(case.root)
        target.parent.mkdir(parents=True, exist_ok=True)
        path.rename(target)
    say(f"foamcouple: --restart moved {len(movable)} time directories, logs and state files to {aside}")
    return aside
