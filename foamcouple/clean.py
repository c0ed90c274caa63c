"""``foamcouple clean DIR``: remove what a run wrote into a case and keep what ``foamcouple setup`` wrote, so
the case runs again from the start (what the case's ``Allclean`` does, from the same list:
:data:`foamcouple.case.RUN_OUTPUT_GLOBS`).

A run also rewrites two files setup wrote (:data:`REWRITTEN`): controlDict, whose ``endTime`` and
``writeInterval`` it moves on per gas solve (their value tokens only, the layout kept), and decomposeParDict,
which runs of earlier versions wrote again for ``--np`` (a run now writes its own:
:data:`foamcouple.foam.runner.RUN_DECOMPOSE_DICT`). Clean puts back setup's own text when the run's keys are the only
difference, else only setup's values of those keys, so a user's edits of other entries stay.

Only a foamcouple case (one with ``scene.toml``) is cleaned, never while a run (or another verb writing into
the case) holds its lock, and nothing outside the case: a symbolic link among the outputs is removed as a link,
never followed, and an output or rewritten file reached through a linked directory (``constant/polyMesh`` of a
``constant/`` linked to a shared mesh) is left alone and named.
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path
from typing import NamedTuple

from foamcouple.errors import FoamcoupleError, one_line
from foamcouple import atomic
from foamcouple.case import Case
from foamcouple.foam.dictionary import read_dictionary, set_entries
from foamcouple.manifest import setup_texts
from foamcouple.scene import Scene

#: setup's files that a run rewrites -> the entries the run changes in them (None: the whole file)
REWRITTEN = {"system/controlDict": ("endTime", "writeInterval"), "system/decomposeParDict": None}


def _remove(path: Path) -> None:
    if path.is_symlink() or not path.is_dir():
        path.unlink()
    else:
        shutil.rmtree(path)


class Cleaned(NamedTuple):
    """What :func:`clean` did (or would do), case-relative: the outputs removed, setup's files restored, and the
    symbolic links it left alone (outputs or setup files behind them are not the case's own)."""

    removed: list[Path]
    restored: list[Path]
    left_alone: list[Path]


def _rewritten(case: Case, scene: Scene) -> tuple[dict[str, bytes | dict], list[Path]]:
    """What to put back per rewritten file: setup's text, or setup's values of the run's keys (the file differs
    from setup's in other entries too); and the links through which a rewritten file is not the case's own."""
    restore: dict[str, bytes | dict] = {}
    links = []
    for name, text in setup_texts(scene).items():
        if name not in REWRITTEN:
            continue
        path = case.path(name)
        if not path.is_file() or path.read_bytes() == text:
            continue
        if (link := case.link_above(path) or (path if path.is_symlink() else None)) is not None:
            links.append(link)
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
    return restore, links


def clean(case: Case, *, dry_run: bool = False) -> Cleaned:
    """Remove the run outputs of ``case`` and put back what the run changed in setup's files (``dry_run``: only
    list them), under the case lock; returns what it did (:class:`Cleaned`)."""
    scene = case.scene  # raises with the fix when this is not a foamcouple case
    outputs = case.run_outputs()
    restore, linked = _rewritten(case, scene)
    links = sorted({*case.links_left_alone(), *linked})
    done = Cleaned([path.relative_to(case.root) for path in outputs], [Path(name) for name in restore],
                   [path.relative_to(case.root) for path in links])
    if dry_run or not (done.removed or done.restored):
        return done
    try:
        # refused while another verb holds the case's lock (a case never run has no lock to take)
        with case.lock("clean", create=False):
            for path in outputs:
                _remove(path)
            for name, what in restore.items():
                if isinstance(what, bytes):
                    atomic.write_bytes(case.path(name), what)
                else:
                    set_entries(case.path(name), what)
    except OSError as exc:
        raise FoamcoupleError(f"cannot clean {one_line(str(case))}: {exc.strerror or exc} "
                              f"({one_line(str(exc.filename or ''))})") from None
    return done


def describe(case: Case, done: Cleaned, *, dry_run: bool) -> str:
    """The line ``foamcouple clean`` prints about what :func:`clean` returned."""
    case = one_line(str(case))
    parts = []
    if done.removed:
        parts.append(f"{'would remove' if dry_run else 'removed'} {len(done.removed)} run outputs "
                     f"({one_line(', '.join(map(str, done.removed)))})")
    if done.restored:
        parts.append(f"{'would restore' if dry_run else 'restored'} {one_line(', '.join(map(str, done.restored)))} "
                     "as setup wrote it")
    if done.left_alone:
        parts.append(f"left alone {one_line(', '.join(map(str, done.left_alone)))}: a symbolic link, whose "
                     "target is not this case's")
    if not done.removed and not done.restored:
        return f"foamcouple: {case} holds no run outputs: nothing to clean" + (f"; {parts[-1]}" if parts else "")
    return f"foamcouple: {case}: {'; '.join(parts)}"
