"""``foamcouple doctor``: what a user needs to know before a run, each missing or broken piece with its fix.

Presence first (OpenFOAM, mpirun, pvbatch, the compiled pieces, the package data, the Python packages, each
imported), then function: in throw-away riser cases of 2 x 2 cells in a temporary directory (removed
afterwards, nothing else is written) simpleFoam runs one iteration with the particleSources fvOption loaded
and active, particleSimpleFoam runs one iteration, and pvbatch reads the case with the case's own
``paraview_scene.py --info``. A build whose stamp is current but that does not load (a damaged copy, a changed
OpenFOAM ABI) is found only so. 7 s on a 2-core machine (the package imports and pvbatch about half each).
"""

from __future__ import annotations

import importlib
import json
import shutil
import subprocess
import tempfile
import time
from importlib import metadata
from pathlib import Path

from foamcouple.case import Case
from foamcouple.errors import FoamcoupleError
from foamcouple.extras import INSTALL, STUDIES_PACKAGES

#: (distribution, module, what foamcouple uses it for): each is imported, not only looked up
PYTHON_PACKAGES = (
    ("numpy", "numpy", "arrays"),
    ("numba", "numba", "the tracking and collision kernels"),
    ("pyvista", "pyvista", "the particle snapshots, post's picture"),
    ("PyFoam", "PyFoam", "solver logs and dictionaries: foam/solver_log.py, foam/dictionary.py"),
    ("foamlib", "foamlib", "the scan of a case for code it runs: foam/scan.py"),
    ("rich", "rich", "progress bars"),
    ("matplotlib", "matplotlib", "post's plots"),
    ("tomli-w", "tomli_w", "writes scene.toml"),
)
#: what the fvOption prints when OpenFOAM has constructed it (the library loaded and the type was found)
FVOPTION_CONSTRUCTED = "Selecting finite volume options type particleSources"
REBUILD = "run 'python -m foamcouple.foam.library build --force' (its stamp is current, but it does not work)"
PVBATCH_TIMEOUT_S = 60


def _line(ok: bool | None, what: str, detail: str, failure: str = "MISSING") -> bool:
    """One line; ``ok`` None: not tried (a piece it needs is missing and has its own line), not a failure."""
    mark = "ok" if ok else ("--" if ok is None else failure)
    print(f"  [{mark}] {what}: {detail}")
    return ok is not False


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
    missing = "not found (opens case.foam headless): run 'make system' (apt-get install paraview)"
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
    """The required packages, then the [studies] extra's: one of those missing is said, not a failure."""
    ok = True
    packages = [(*p, False) for p in PYTHON_PACKAGES] + [(*p, True) for p in STUDIES_PACKAGES]
    for distribution, module, use, optional in packages:
        try:
            version = metadata.version(distribution)
        except metadata.PackageNotFoundError:
            if optional:
                _line(None, f"python {distribution}", f"not installed (the [studies] extra, for {use}): {INSTALL}")
            else:
                ok = _line(False, f"python {distribution}", f"not installed (needed for {use}): run 'make venv'")
            continue
        try:
            importlib.import_module(module)
        except Exception as exc:  # noqa: BLE001 - any failure of the import is the finding
            ok = _line(False, f"python {distribution}", f"{version} does not import ({type(exc).__name__}: "
                                                        f"{str(exc)[:120]}): run 'make venv'", "FAILED")
            continue
        _line(True, f"python {distribution}", f"{version} ({use})")
    return ok


def _numba_threads() -> bool:
    try:
        import numba
    except ImportError:
        return _line(False, "Numba threads", "numba not installed: run 'make venv'")
    return _line(True, "Numba threads", f"{numba.config.NUMBA_NUM_THREADS} (set NUMBA_NUM_THREADS or run.threads)")


def _trial_case(root: Path, name: str, overrides: list[str]) -> tuple[Case, str, float]:
    """A riser of 2 x 2 cells in ``root/name``, meshed and solved for one iteration: (case, solver log, seconds);
    raises FoamcoupleError with the log's tail when a step fails."""
    from foamcouple.foam.case import write_foam_case
    from foamcouple.foam.runner import run_app, run_gas_solver
    from foamcouple.scene import load_scene

    began = time.perf_counter()
    scene = load_scene("riser", ["geometry.cells_radial=2", "geometry.cells_axial=2", "gas.max_iterations=1",
                                 f'scene.name="doctor {name}"', *overrides])
    case = Case(root / name)
    write_foam_case(scene, case)
    run_app(case, "blockMesh")
    run_gas_solver(case, scene, progress=False)
    log = case.log(scene.gas.solver).read_text(errors="replace")
    return case, log, time.perf_counter() - began


def _fvoption(root: Path) -> bool:
    """simpleFoam with the particleSources fvOption loaded (controlDict's libs) and active (without the library:
    simpleFoam alone, so that pvbatch still gets a case)."""
    from foamcouple.foam import library
    from foamcouple.foam.runner import openfoam_bin_dir

    what = "fvOption library works"
    try:
        openfoam_bin_dir()
    except FoamcoupleError:
        return _line(None, what, "not tried (needs OpenFOAM)")
    two_way = library.is_current(library.FVOPTION)
    try:
        _, log, seconds = _trial_case(root, "fvoption", [] if two_way else ['coupling.mode="off"'])
    except (FoamcoupleError, OSError) as exc:  # OSError: an application that does not execute
        if not two_way:
            return _line(False, what, f"OpenFOAM without it failed in a test case ({exc}): run 'make system'",
                         "FAILED")
        return _line(False, what, f"OpenFOAM with it loaded failed in a test case ({exc}): {REBUILD}", "FAILED")
    if not two_way:
        return _line(None, what, f"not tried (the library is not built; simpleFoam alone ran, {seconds:.1f} s)")
    if FVOPTION_CONSTRUCTED not in log:
        return _line(False, what, f"simpleFoam ran but did not construct particleSources: {REBUILD}", "FAILED")
    return _line(True, what, f"simpleFoam loaded {library.library_file().name} and applied particleSources for one "
                             f"iteration in a 2 x 2 test case ({seconds:.1f} s)")


def _particle_solver(root: Path) -> bool:
    """particleSimpleFoam for one iteration (gas only: it does not need the fvOption)."""
    from foamcouple.foam import library

    what = "particleSimpleFoam solver works"
    if not library.is_current(library.SOLVER):
        return _line(None, what, "not tried (the solver is not built)")
    try:
        _, _, seconds = _trial_case(root, "solver", ['coupling.mode="off"', 'gas.solver="particleSimpleFoam"'])
    except (FoamcoupleError, OSError) as exc:
        return _line(False, what, f"failed in a test case ({exc}): {REBUILD}", "FAILED")
    return _line(True, what, f"one iteration in a 2 x 2 test case ({seconds:.1f} s)")


def _paraview_reads(root: Path) -> bool:
    """pvbatch runs paraview_scene.py --info in the first test case with a mesh: the OpenFOAM reader opens
    case.foam (the mesh is enough: a solver that failed after blockMesh leaves one)."""
    what = "ParaView reads a case"
    pvbatch = shutil.which("pvbatch")
    case = next((c for c in sorted(root.iterdir()) if Case(c).path("constant/polyMesh").is_dir()), None)
    if pvbatch is None or case is None:
        return _line(None, what, f"not tried (needs {'pvbatch' if pvbatch is None else 'a test case'})")
    began = time.perf_counter()
    fix = "reinstall ParaView: apt-get install --reinstall paraview"
    try:
        proc = subprocess.run([pvbatch, "paraview_scene.py", "--info"], cwd=case, capture_output=True, text=True,
                              timeout=PVBATCH_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return _line(False, what, f"pvbatch took over {PVBATCH_TIMEOUT_S} s on a 2 x 2 test case: {fix}", "FAILED")
    except OSError as exc:
        return _line(False, what, f"pvbatch does not run ({exc}): {fix}", "FAILED")
    try:
        found = json.loads(proc.stdout.strip().splitlines()[-1]) if proc.returncode == 0 else None
    except (ValueError, IndexError):
        found = None
    if not found or found.get("cells") != 4:
        tail = " | ".join((proc.stderr or proc.stdout).strip().splitlines()[-3:])[-300:]
        return _line(False, what, f"pvbatch could not read a 2 x 2 test case (exit code {proc.returncode}: "
                                  f"{tail}): {fix}", "FAILED")
    return _line(True, what, f"pvbatch opened a test case's case.foam with the OpenFOAM reader: {found['cells']} "
                             f"cells, {len(found['cell_arrays'])} cell arrays ({time.perf_counter() - began:.1f} s)")


def _function() -> bool:
    """The compiled pieces and pvbatch at work, in throw-away cases under a temporary directory."""
    with tempfile.TemporaryDirectory(prefix="foamcouple-doctor-") as tmp:
        root = Path(tmp)
        results = [_fvoption(root), _particle_solver(root), _paraview_reads(root)]
    return all(results)


def doctor() -> bool:
    """Print one line per piece; True when everything a riser run needs is in place and works."""
    print("foamcouple doctor")
    results = [_openfoam(), _library(), _package_data(), _packages(), _numba_threads(), _function()]
    return all(results)
