"""The layout of a case directory, spelled once: foamcouple's output directory, the time directories, the
patches of the mesh.

Every module that reads or writes a case finds its places here (the layers of
``tests/unit/test_architecture.py``: this module imports only :mod:`foamcouple.foam.dictionary` and
:mod:`foamcouple.errors`, so the runner, the field reader and writer, the case writer, the summary and the
coupled run all use it without importing each other).
"""

from __future__ import annotations

import math
from pathlib import Path

from foamcouple.errors import FoamcoupleError
from foamcouple.foam.dictionary import boundary_patches

#: foamcouple's own outputs in a case (state, statistics, summary, plots), relative to the case directory.
OUTPUT_DIR = "postProcessing/foamcouple"


def output_dir(case_dir: str | Path) -> Path:
    """``case_dir/postProcessing/foamcouple``: where foamcouple writes its results."""
    return Path(case_dir) / OUTPUT_DIR


def time_dirs(case_dir: str | Path) -> list[Path]:
    """The case's time directories (numeric names), sorted by time."""
    found = []
    for path in Path(case_dir).iterdir():
        try:
            found.append((float(path.name), path))
        except ValueError:
            continue
    return [path for _, path in sorted(found) if path.is_dir()]


#: what ``foamcouple setup`` writes that every gas run needs: the initial fields and the mesh and run controls
SETUP_FILES = ("0", "system/controlDict", "system/blockMeshDict")


def require_setup_files(case_dir: str | Path) -> None:
    """A one-line error naming the first of :data:`SETUP_FILES` missing from ``case_dir`` (a ``0/`` removed
    by hand was an IndexError deep in the coupled run), with the way back: set the case up again."""
    case_dir = Path(case_dir)
    for relative in SETUP_FILES:
        path = case_dir / relative
        if not (path.is_dir() if relative == "0" else path.is_file()):
            what = "0/ (the initial fields)" if relative == "0" else relative
            raise FoamcoupleError(f"{case_dir}: the case has no {what}: set it up again with 'foamcouple setup "
                                  f"{case_dir / 'scene.toml'} -o {case_dir} --force' (its results are replaced)")


def latest_time_dir(case_dir: str | Path) -> Path:
    dirs = time_dirs(case_dir)
    if not dirs:
        raise FoamcoupleError(f"{case_dir} has no time directory (is it an OpenFOAM case?)")
    return dirs[-1]


def patch_types(case_dir: str | Path) -> dict[str, str]:
    """Patch name -> type from ``constant/polyMesh/boundary`` (written by blockMesh; read by PyFoam)."""
    path = Path(case_dir) / "constant" / "polyMesh" / "boundary"
    if not path.is_file():
        raise FoamcoupleError(f"{path} is missing: run blockMesh first")
    return boundary_patches(path)


#: What a run writes into a case and ``foamcouple clean`` / the case's ``Allclean`` remove, as globs relative to
#: the case: the part of OpenFOAM's ``cleanCase`` (bin/tools/CleanFunctions, which the tutorials' Allclean call;
#: Debian's openfoam does not ship it) that applies to these cases, foamcouple's outputs (all in postProcessing/)
#: and what ``foamcouple run --restart`` moved aside. Time directories other than ``0`` are added by
#: :func:`run_outputs`. Everything ``foamcouple setup`` writes (0/, constant/*Properties, system/, Allrun, Allclean,
#: scene.toml, case.foam) stays.
RUN_OUTPUT_GLOBS = ("processor*", "postProcessing", "dynamicCode", "VTK", "log.*", "constant/polyMesh",
                    "foamcouple-aside-*")


def _output_candidates(case_dir: Path) -> set[Path]:
    found = {path for path in time_dirs(case_dir) if math.isfinite(float(path.name)) and float(path.name) != 0.0}
    for pattern in RUN_OUTPUT_GLOBS:
        found.update(path for path in case_dir.glob(pattern) if path.is_symlink() or path.exists())
    return found


def link_above(case_dir: Path, path: Path) -> Path | None:
    """The symbolic link among the directories between ``case_dir`` and ``path`` (None when there is none)."""
    for parent in reversed(path.relative_to(case_dir).parents[:-1]):
        if (case_dir / parent).is_symlink():
            return case_dir / parent
    return None


def run_outputs(case_dir: str | Path) -> list[Path]:
    """The paths of ``case_dir`` that a run wrote (:data:`RUN_OUTPUT_GLOBS` and the time directories after 0),
    sorted, without following symbolic links out of the case: an output that is a link is listed as the link,
    one reached through a linked directory (``constant/polyMesh`` of a linked ``constant/``) is not listed
    (:func:`links_left_alone` names those links)."""
    case_dir = Path(case_dir)
    return sorted(path for path in _output_candidates(case_dir) if link_above(case_dir, path) is None)


def links_left_alone(case_dir: str | Path) -> list[Path]:
    """The linked directories of ``case_dir`` through which a run output would be reached (a ``constant/``
    linked to a shared mesh): what a clean leaves alone, sorted."""
    case_dir = Path(case_dir)
    return sorted({link for path in _output_candidates(case_dir) if (link := link_above(case_dir, path))})


def allclean_commands() -> str:
    """The shell lines of the case's Allclean that remove what :func:`run_outputs` lists (the time directories
    after 0 by a numeric-name test, as OpenFOAM's cleanTimeDirectories does), leaving an output alone when its
    parent directory is a symbolic link (every pattern is at most one directory deep)."""
    globs = " ".join(RUN_OUTPUT_GLOBS)
    return f"""\
for entry in {globs}; do
    [ -e "$entry" ] || [ -L "$entry" ] || continue
    parent="${{entry%/*}}"
    if [ "$parent" != "$entry" ] && [ -L "$parent" ]; then
        echo "Allclean: $entry left alone: $parent is a symbolic link (its target is not this case's)" >&2
        continue
    fi
    rm -rf -- "$entry"
done
for entry in *; do
    case "$entry" in
        0|*[!0-9.eE+-]*|'') continue ;;
    esac
    [ -d "$entry" ] && awk -v t="$entry" 'BEGIN {{ exit !(t + 0 == t && t + 0 != 0) }}' && rm -rf -- "$entry"
done"""
