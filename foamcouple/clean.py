"""``foamcouple clean DIR``: remove what a run wrote into a case and keep what ``foamcouple setup`` wrote, so
the case runs again from the start (what the case's ``Allclean`` does, from the same list:
:data:`foamcouple.foam.casedir.RUN_OUTPUT_GLOBS`).

A run also rewrites two files setup wrote (:data:`REWRITTEN`): controlDict, whose ``endTime`` and
``writeInterval`` it moves on per gas solve (through PyFoam, which reformats the file), and decomposeParDict,
which it writes again for ``--np``. Clean puts back setup's own text when the run's keys are the only
difference, else only setup's values of those keys, so a user's edits of other entries stay.

Only a foamcouple case (one with ``scene.toml``) is cleaned, never while a run holds its lock, and nothing
outside the case: a symbolic link among the outputs is removed as a link, never followed.
"""

from __future__ import annotations

import contextlib
import shutil
import tempfile
from pathlib import Path

from foamcouple.errors import FoamcoupleError, one_line
from foamcouple import atomic
from foamcouple.foam.casedir import output_dir, run_outputs
from foamcouple.foam.dictionary import read_dictionary, set_entries
from foamcouple.resume import RunLock
from foamcouple.scene import Scene, read_case_scene

#: setup's files that a run rewrites -> the entries the run changes in them (None: the whole file)
REWRITTEN = {"system/controlDict": ("endTime", "writeInterval"), "system/decomposeParDict": None}


def _remove(path: Path) -> None:
    if path.is_symlink() or not path.is_dir():
        path.unlink()
    else:
        shutil.rmtree(path)


def _as_set_up(scene: Scene) -> dict[str, bytes]:
    """The texts setup writes for the :data:`REWRITTEN` files of ``scene`` (a case written to a scratch directory)."""
    with tempfile.TemporaryDirectory(prefix="foamcouple-clean-") as scratch:
        scene.scene_kind.write_case(scene, Path(scratch))
        return {name: (Path(scratch) / name).read_bytes() for name in REWRITTEN if (Path(scratch) / name).is_file()}


def _rewritten(case_dir: Path, scene: Scene) -> dict[str, bytes | dict]:
    """What to put back per rewritten file: setup's text, or setup's values of the run's keys (the file differs
    from setup's in other entries too)."""
    restore: dict[str, bytes | dict] = {}
    for name, text in _as_set_up(scene).items():
        path = case_dir / name
        if not path.is_file() or path.read_bytes() == text:
            continue
        keys = REWRITTEN[name]
        if keys is None:
            restore[name] = text
            continue
        with tempfile.TemporaryDirectory(prefix="foamcouple-clean-") as scratch:
            (Path(scratch) / "dict").write_bytes(text)
            wanted = read_dictionary(Path(scratch) / "dict")
        found = read_dictionary(path)
        others = {k: found[k] for k in found if k not in keys}, {k: wanted[k] for k in wanted if k not in keys}
        restore[name] = text if others[0] == others[1] else {k: wanted[k] for k in keys if k in wanted}
    return restore


def clean(case_dir: str | Path, *, dry_run: bool = False) -> tuple[list[Path], list[Path]]:
    """Remove the run outputs of ``case_dir`` and put back what the run changed in setup's files (``dry_run``:
    only list them); returns (the outputs removed, the setup files restored), case-relative."""
    case_dir = Path(case_dir)
    scene = read_case_scene(case_dir)  # raises with the fix when this is not a foamcouple case
    out = output_dir(case_dir)
    outputs = run_outputs(case_dir)
    restore = _rewritten(case_dir, scene)
    changed = [path.relative_to(case_dir) for path in outputs], [Path(name) for name in restore]
    if dry_run or not any(changed):
        return changed
    # refuses while 'foamcouple run' holds the case's lock (a case never run has no lock to take)
    lock = RunLock(out, case_dir) if out.is_dir() else contextlib.nullcontext()
    try:
        with lock:
            for path in outputs:
                _remove(path)
            for name, what in restore.items():
                if isinstance(what, bytes):
                    atomic.write_bytes(case_dir / name, what)
                else:
                    set_entries(case_dir / name, what)
    except OSError as exc:
        raise FoamcoupleError(f"cannot clean {one_line(str(case_dir))}: {exc.strerror or exc} "
                              f"({one_line(str(exc.filename or ''))})") from None
    return changed


def describe(case_dir: str | Path, changed: tuple[list[Path], list[Path]], *, dry_run: bool) -> str:
    """The line ``foamcouple clean`` prints about what :func:`clean` returned."""
    removed, restored = changed
    case = one_line(str(case_dir))
    if not removed and not restored:
        return f"foamcouple: {case} holds no run outputs: nothing to clean"
    parts = []
    if removed:
        parts.append(f"{'would remove' if dry_run else 'removed'} {len(removed)} run outputs "
                     f"({one_line(', '.join(map(str, removed)))})")
    if restored:
        parts.append(f"{'would restore' if dry_run else 'restored'} {one_line(', '.join(map(str, restored)))} "
                     "as setup wrote it")
    return f"foamcouple: {case}: {'; '.join(parts)}"
