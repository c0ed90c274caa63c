"""What ``foamcouple setup`` wrote into a case: the manifest (``.foamcouple-manifest.json``, every file setup
wrote, case-relative, itself included), and the entries of a case that neither setup nor a run wrote — what
``setup --force`` must not delete (:func:`foreign_entries`).

The walk never follows a symbolic link: a link is an entry of its own (a linked ``constant/`` is foreign,
whatever it points to), so nothing outside the case is ever listed, kept or removed through one.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from foamcouple import atomic
from foamcouple.case import Case
from foamcouple.case.reading import json_or_none

MANIFEST = ".foamcouple-manifest.json"


def case_files(case: Case) -> list[str]:
    """Every file (and symbolic link) of ``case``, case-relative with '/', sorted; links not followed."""
    found = []
    stack = [case.root]
    while stack:
        with os.scandir(stack.pop()) as entries:
            for entry in entries:
                if entry.is_dir(follow_symlinks=False):
                    stack.append(Path(entry.path))
                else:
                    found.append(Path(entry.path).relative_to(case.root).as_posix())
    return sorted(found)


def setup_texts(scene) -> dict[str, bytes]:
    """What setup writes for ``scene`` but scene.toml and the manifest (its kind's ``write_case``, into a scratch
    directory): case-relative name -> bytes."""
    with tempfile.TemporaryDirectory(prefix="foamcouple-setup-") as scratch:
        case = Case(scratch)
        scene.scene_kind.write_case(scene, case)
        return {name: case.path(name).read_bytes() for name in case_files(case)}


def write_manifest(case: Case, files: set[str] | None = None) -> None:
    """Record ``files`` (default: every file now in ``case``, a freshly written case) as setup's, the manifest
    included."""
    files = sorted({*(case_files(case) if files is None else files), MANIFEST})
    atomic.write_json(case.path(MANIFEST), {"written_by": "foamcouple setup", "files": files})


def read_manifest(case: Case) -> set[str] | None:
    """The files the manifest of ``case`` lists; None when there is none or it cannot be read as one."""
    files = (json_or_none(case.path(MANIFEST)) or {}).get("files")
    if not isinstance(files, list) or not all(isinstance(name, str) for name in files):
        return None
    return set(files)


def foreign_entries(case: Case, setup_files: set[str], kept: list[Path]) -> list[str]:
    """The entries of ``case`` (case-relative, sorted) that are neither ``setup_files`` nor inside one of
    ``kept`` (a run's outputs, what the user named away): files, links and empty directories, each foreign
    directory named once rather than file by file."""
    kept_names = {path.relative_to(case.root).as_posix() for path in kept}
    wanted_dirs = {parent for name in setup_files for parent in _parents(name)}
    foreign = []
    stack = [case.root]
    while stack:
        with os.scandir(stack.pop()) as entries:
            for entry in entries:
                name = Path(entry.path).relative_to(case.root).as_posix()
                if name in kept_names or name in setup_files:
                    continue
                if entry.is_dir(follow_symlinks=False) and name in wanted_dirs:
                    stack.append(Path(entry.path))
                else:
                    foreign.append(name + ("/" if entry.is_dir(follow_symlinks=False) else ""))
    return sorted(foreign)


def _parents(name: str) -> list[str]:
    parts = name.split("/")[:-1]
    return ["/".join(parts[:i + 1]) for i in range(len(parts))]
