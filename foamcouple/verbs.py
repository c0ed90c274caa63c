"""The verbs of foamcouple as plain functions: :func:`setup`, :func:`run`, :func:`post` (and
:func:`case_scene`, the scene a run uses). The command line (:mod:`foamcouple.cli`) parses arguments, calls
these and turns their results into exit codes; ``foamcouple study`` (:mod:`foamcouple.studies.study`) calls them
per run.

Every error a user can cause is a :class:`~foamcouple.errors.FoamcoupleError` (a file of the case that cannot
be read or written included), which the caller prints as one line. What differs between scene kinds is the
kind's plug-in (:mod:`foamcouple.scenes`: ``scene.scene_kind.write_case / run / post``); the plug-ins import
the layers below that they need inside those methods (Numba's kernels, foamlib, matplotlib: a ``setup`` or
``post`` does not load the tracker); those imports point down the layers of
``tests/unit/test_architecture.py`` and hide no cycle.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
from pathlib import Path

from foamcouple import atomic
from foamcouple.case import SCENE_FILE, Case
from foamcouple.case_change import change_case
from foamcouple.errors import FoamcoupleError, one_line
from foamcouple.manifest import MANIFEST, foreign_entries, read_manifest, setup_texts, write_manifest
from foamcouple.scene import Scene

#: Prefix of the directories ``setup`` stages a new case in and moves an old one aside to (same parent).
STAGING_PREFIX = ".foamcouple-staging-"
ASIDE_PREFIX = ".foamcouple-old-"
NOT_CONVERGED = 3  # exit code of a coupled run that ended without meeting its convergence tests
INTERRUPTED = "interrupted; 'foamcouple run' resumes from the last completed step"


def _shown(path: str | Path) -> str:
    """A path for a message: one line, printable (control characters and undecodable bytes escaped)."""
    return one_line(str(path))


def setup(scene: Scene, output: str | Path, *, force: bool = False, discard: tuple[str, ...] = ()) -> Path:
    """``foamcouple setup``: write the case of ``scene`` into ``output``, staged beside it and swapped in, with
    its manifest (:mod:`foamcouple.manifest`). ``force``: replace an empty directory or a foamcouple case that
    holds only what setup and a run wrote and the entries named in ``discard`` (case-relative), never while
    its lock is held; a failure leaves what was there as it was."""
    out = Path(output)
    _check_output(out, force)
    case = Case(out)
    replacing = force and case.scene_file.is_file()
    with case.lock("setup --force", create=False) if replacing else contextlib.nullcontext():
        if replacing:
            _refuse_foreign(case, discard)
        elif discard:
            raise FoamcoupleError(f"--discard {_shown(discard[0])}: -o {_shown(out)} is no foamcouple case to "
                                  "replace (--discard goes with --force on an existing case)")
        return _write_swapped(scene, out)


def _write_swapped(scene: Scene, out: Path) -> Path:
    """Write the case staged beside ``out`` and swap it in (the old directory aside, then deleted)."""
    created = _make_parents(out.parent)
    staging = aside = None
    try:
        staging = Path(tempfile.mkdtemp(prefix=STAGING_PREFIX, dir=out.parent))
        os.chmod(staging, atomic.default_dir_mode())  # mkdtemp's 0700 would make the case private
        staged = Case(staging)
        write_case(scene, staged)
        atomic.write_text(staged.scene_file, scene.to_toml())
        write_manifest(staged)
        if out.is_dir():
            # swap: the old case (or empty directory) goes aside, the new one in, then the old one goes
            aside = Path(tempfile.mkdtemp(prefix=ASIDE_PREFIX, dir=out.parent))
            try:
                os.rename(out, aside)  # onto the empty directory mkdtemp made
            except BaseException:
                os.rmdir(aside)
                aside = None
                raise
            try:
                os.rename(staging, out)
            except BaseException:
                os.rename(aside, out)
                aside = None
                raise
        else:
            os.rename(staging, out)
        staging = None
    except OSError as exc:
        raise FoamcoupleError(f"cannot write the case {_shown(out)}: {exc.strerror or exc}") from None
    finally:
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)
            atomic.remove_empty_dirs(created)
    if aside is not None:
        shutil.rmtree(aside, ignore_errors=True)
    print(f"foamcouple: wrote {scene.scene.kind} case '{scene.scene.name}' to {_shown(out)}")
    return out


def _check_output(out: Path, force: bool) -> None:
    """Refuse an ``-o`` that setup could not write in one piece or must not replace (one-line errors)."""
    shown = _shown(out)
    try:
        name_max = os.pathconf(_existing_ancestor(out.parent), "PC_NAME_MAX")
    except (OSError, ValueError):
        name_max = 255
    if any(len(os.fsencode(part)) > name_max for part in out.parts):
        raise FoamcoupleError(f"-o {shown}: a name is longer than the file system allows ({name_max} bytes)")
    try:
        resolved = out.resolve()
        cwd = Path.cwd().resolve()
        is_link, exists, is_dir = out.is_symlink(), out.exists(), out.is_dir()
        entries = sorted(p.name for p in out.iterdir()) if is_dir and not is_link else []
        is_case = is_dir and Case(out).scene_file.is_file()
    except (OSError, ValueError, RuntimeError) as exc:
        raise FoamcoupleError(f"-o {shown}: cannot use it ({getattr(exc, 'strerror', None) or exc})") from None
    home = Path(os.environ.get("HOME") or "/").resolve()
    if resolved == cwd or resolved in cwd.parents:
        raise FoamcoupleError(f"-o {shown} is the current directory or contains it: choose a new directory")
    if resolved == Path("/") or resolved == home or resolved in home.parents:
        raise FoamcoupleError(f"-o {shown} is / or your home directory (or contains it): choose a new directory")
    if is_link:
        raise FoamcoupleError(f"-o {shown} is a symbolic link (to {_shown(os.readlink(out))}): "
                              "give the directory itself or a new name")
    if exists and not is_dir:
        raise FoamcoupleError(f"-o {shown} exists and is not a directory: choose another -o")
    if entries and not force:
        raise FoamcoupleError(f"{shown} exists and is not empty: choose another -o or add --force")
    if entries and not is_case:
        raise FoamcoupleError(f"{shown} is not empty and not a foamcouple case (no scene.toml): --force replaces "
                              "only a case or an empty directory; choose another -o")


def _refuse_foreign(case: Case, discard: tuple[str, ...]) -> None:
    """``setup --force`` deletes only what foamcouple wrote: setup's files (the manifest; for a case set up
    before manifests, what its scene.toml writes), a run's outputs and the entries named in ``discard``."""
    shown = _shown(case)
    named = []
    for name in discard:
        relative = Path(name)
        if relative.is_absolute() or ".." in relative.parts or not relative.parts or relative == Path("."):
            raise FoamcoupleError(f"--discard {_shown(name)}: give a path inside the case, relative to {shown}")
        entry = case.path(relative)
        if not entry.is_symlink() and not entry.exists():
            raise FoamcoupleError(f"--discard {_shown(name)}: {shown} holds no such entry")
        named.append(entry)
    setup_files = read_manifest(case)
    if setup_files is None:
        setup_files = _files_set_up(case)
    try:
        foreign = foreign_entries(case, setup_files, [*case.run_outputs(), *named])
    except OSError as exc:
        raise FoamcoupleError(f"-o {shown}: cannot list it ({exc.strerror or exc}): --force replaces only a case "
                              "it can read whole") from None
    if foreign:
        listed = ", ".join(foreign[:5]) + (f" and {len(foreign) - 5} more" if len(foreign) > 5 else "")
        raise FoamcoupleError(f"{shown} holds files foamcouple did not write ({_shown(listed)}): --force deletes "
                              "only setup's files and a run's outputs; move them out, or name each with "
                              "--discard PATH to delete it with the case")


def _files_set_up(case: Case) -> set[str]:
    """What setup writes for the scene.toml of ``case``, a case set up before manifests existed."""
    try:
        scene = case.scene
    except (FoamcoupleError, OSError) as exc:
        raise FoamcoupleError(f"{_shown(case)} has no {MANIFEST} and its scene.toml cannot be read "
                              f"({one_line(str(exc))}): move the directory away or choose another -o") from None
    return {*setup_texts(scene), SCENE_FILE}


def _existing_ancestor(path: Path) -> Path:
    path = path.absolute()
    while not path.is_dir() and path != path.parent:
        path = path.parent
    return path


def _make_parents(parent: Path) -> list[Path]:
    """Create the missing parents of the case (umask modes); returns them, innermost first."""
    try:
        return atomic.make_dirs(parent)
    except NotADirectoryError as exc:
        raise FoamcoupleError(f"cannot write the case: {_shown(exc.filename)} is not a directory") from None
    except OSError as exc:
        raise FoamcoupleError(f"cannot create {_shown(parent)}: {exc.strerror or exc}") from None


def write_case(scene: Scene, case: Case) -> None:
    """Write every file the scene needs, and nothing it does not (a box has no OpenFOAM files): the scene
    kind's ``write_case`` (:mod:`foamcouple.scenes`)."""
    scene.scene_kind.write_case(scene, case)


def _file_error(exc: OSError, case: Case) -> FoamcoupleError:
    """A file of the case that cannot be read or written (a directory where a result file belongs, no
    permission, a full disk) as one line naming it and the way out."""
    where = _shown(exc.filename2 or exc.filename or case)  # os.replace(tmp, target): name the target
    return FoamcoupleError(f"{where}: {exc.strerror or exc}: fix or move it away (or start the run over with "
                           f"'foamcouple run --restart {_shown(case)}')")


def case_scene(case: Case, *, np: int = 0) -> Scene:
    """The scene a run of ``case`` uses: its ``scene.toml``, with ``run.np`` replaced when ``np`` > 0."""
    try:
        scene = case.scene
    except OSError as exc:
        raise _file_error(exc, case) from None
    return scene.replace(**{"run.np": np}) if np else scene


def run(case_dir: str | Path, *, np: int = 0, restart: bool = False, overrides: tuple[str, ...] = ()) -> bool:
    """``foamcouple run``: a box, a coupled riser (resumable; ``restart`` starts it over) or a gas-only case,
    under the case lock (:mod:`foamcouple.run_lock`). ``overrides`` (``section.key=value``) change the case's
    scene first (:mod:`foamcouple.case_change`: recorded in scene.toml; the run starts over when the checkpoint
    no longer fits). An older ``summary.json`` goes first: it describes a run that this one replaces or
    continues. Returns whether the run met its convergence tests (always True for a box and a gas-only case).
    ``case_dir``: the directory as the user named it (the command line, a study), the case's one :class:`Case`."""
    case = Case(case_dir)
    scene = case_scene(case, np=np)
    try:
        with case.lock("run"):
            if overrides:
                scene, changed = change_case(case, overrides)
                scene, restart = scene.replace(**{"run.np": np}) if np else scene, restart or changed
            case.summary_file.unlink(missing_ok=True)
            return bool(scene.scene_kind.run(scene, case, restart=restart))  # the kind's run (scenes/)
    except OSError as exc:
        raise _file_error(exc, case) from None


def post(case_dir: str | Path) -> dict:
    """``foamcouple post``: summary.json and the plots of a finished (or interrupted) run, under the case lock:
    refused while a run (or another post) has the case. ``case_dir``: the directory as the user named it, the
    case's one :class:`Case`. Every file is read and checked first (:mod:`foamcouple.post.inputs`: a damaged one
    is one line naming it and the way out), then summary.json and the plots are written: a refused post writes
    nothing."""
    case = Case(case_dir)
    scene = case.scene
    try:
        with case.lock("post", create=False):
            return scene.scene_kind.post(scene, case)  # the kind's post (foamcouple/scenes/)
    except OSError as exc:
        raise _file_error(exc, case) from None
