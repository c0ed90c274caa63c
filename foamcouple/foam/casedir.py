"""The layout of a case directory, spelled once: foamcouple's output directory, the time directories, the
patches of the mesh.

Every module that reads or writes a case finds its places here (the layers of
``tests/unit/test_architecture.py``: this module imports only :mod:`foamcouple.foam.dictionary` and
:mod:`foamcouple.errors`, so the runner, the field reader and writer, the case writer, the summary and the
coupled run all use it without importing each other).
"""

from __future__ import annotations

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
