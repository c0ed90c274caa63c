"""``foamcouple doctor``: what a user needs to know before a run, each missing piece with its fix."""

from __future__ import annotations

import shutil
from importlib import metadata

from foamcouple.errors import FoamcoupleError

PYTHON_PACKAGES = ("numpy", "numba", "meshio", "pyvista", "PyFoam", "rich", "matplotlib", "tomli-w", "dask",
                   "distributed", "bokeh", "SALib")


def _line(ok: bool, what: str, detail: str) -> bool:
    print(f"  [{'ok' if ok else 'MISSING'}] {what}: {detail}")
    return ok


def _openfoam() -> bool:
    from foamcouple.foam.library import openfoam_version
    from foamcouple.foam.runner import openfoam_bin_dir

    try:
        bin_dir = openfoam_bin_dir()
    except FoamcoupleError as exc:
        return _line(False, "OpenFOAM", str(exc))
    version = openfoam_version() or "unknown version (not the Debian package?)"
    ok = _line(True, "OpenFOAM", f"{version}, applications in {bin_dir}")
    mpirun = shutil.which("mpirun")
    ok = _line(mpirun is not None, "mpirun", mpirun or "not found (needed for --np > 1): run 'make system'") and ok
    pvbatch = shutil.which("pvbatch")
    missing = "not found (opens case.foam headless): run 'make system'"
    return _line(pvbatch is not None, "ParaView pvbatch", pvbatch or missing) and ok


def _library() -> bool:
    """The compiled pieces: the fvOption library (two-way coupling) and particleSimpleFoam (gas.solver)."""
    from foamcouple.foam import library

    ok = True
    for target, what in ((library.FVOPTION, "fvOption library"), (library.SOLVER, "particleSimpleFoam solver")):
        stamp = library.read_stamp(target)
        if library.is_current(target):
            ok = _line(True, what, f"{target.output_file()} (built for openfoam {stamp['openfoam_version']})") and ok
        elif stamp is None or not target.output_file().is_file():
            ok = _line(False, what, f"not built in {target.cache_dir}: {library.FIX}") and ok
        else:
            ok = _line(False, what, f"out of date (built for openfoam {stamp.get('openfoam_version')} from other "
                                    f"source): {library.FIX}") and ok
    return ok


def _package_data() -> bool:
    """The built-in scenes and the templates, shipped as package data (a broken install lacks them)."""
    from foamcouple import data
    from foamcouple.scene import builtin_scenes

    scenes = builtin_scenes()
    templates = data.TEMPLATES_DIR / "openfoam" / "common" / "system" / "controlDict"
    source = data.TEMPLATES_DIR / "fvoption" / "particleSources" / "Make.toml"
    ok = bool(scenes) and templates.is_file() and source.is_file()
    detail = f"scenes {', '.join(scenes)}; templates in {data.TEMPLATES_DIR}" if ok else (
        f"missing under {data.data_path()}: reinstall foamcouple ('pip install .' ships cases/ and templates/)")
    return _line(ok, "package data", detail)


def _packages() -> bool:
    ok = True
    for name in PYTHON_PACKAGES:
        try:
            _line(True, f"python {name}", metadata.version(name))
        except metadata.PackageNotFoundError:
            ok = _line(False, f"python {name}", "not installed: run 'make venv'")
    return ok


def _numba_threads() -> bool:
    try:
        import numba
    except ImportError:
        return _line(False, "Numba threads", "numba not installed: run 'make venv'")
    return _line(True, "Numba threads", f"{numba.config.NUMBA_NUM_THREADS} (set NUMBA_NUM_THREADS or run.threads)")


def doctor() -> bool:
    """Print one line per piece; True when everything a riser run needs is in place."""
    print("foamcouple doctor")
    results = [_openfoam(), _library(), _package_data(), _packages(), _numba_threads()]
    return all(results)
