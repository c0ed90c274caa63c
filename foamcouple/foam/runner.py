"""Run OpenFOAM applications: the right environment, a log per application, the progress, failures.

Debian's openfoam 1912 needs only ``WM_PROJECT_DIR`` (DESIGN §2; never source its etc/bashrc). The
applications are looked up on ``PATH``, or only in ``$FOAMCOUPLE_OPENFOAM_BIN`` when that is set. The
solver's output goes line by line through PyFoam's log analysers (:mod:`foamcouple.foam.solver_log`): each
new SIMPLE iteration moves the run's progress (:class:`foamcouple.progress.RunReport`: a bar with the initial
residuals whose completion is the way to residualControl, or plain lines off a terminal, and status.json),
its residuals and convergence make the :class:`GasRunResult`. The gas solve of outer iteration k of a coupled
run logs to ``log.<solver>.k``, and ``log.<solver>`` is that log too (a hard link while it runs, an
independent copy once it ended), so every reader of ``log.<solver>`` finds the latest solve.

A non-zero exit, a floating point exception, NaN residuals or exploding continuity errors end the run with a
one-line :class:`FoamcoupleError`: OpenFOAM's own ``FOAM FATAL (IO) ERROR`` message and where it was raised
(:func:`foamcouple.foam.solver_log.fatal_error`), or the short reason, and the path of the full log.
controlDict's ``endTime`` is moved on in place, the file's layout kept (:func:`foamcouple.foam.dictionary.set_entries`).
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import tempfile
import time
from collections import deque
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from string import Template

import numpy as np

from foamcouple import atomic, data
from foamcouple.case import OUTPUT_DIR, Case
from foamcouple.errors import FoamcoupleError, warn
from foamcouple.foam import solver_log
from foamcouple.foam.dictionary import set_entries
from foamcouple.foam.library import SOLVER, built_path, library_file, solver_file
from foamcouple.foam.scan import warn_executable_entries
from foamcouple.foam.quoting import foam_comment, foam_number
from foamcouple.foam.solver_log import SolverLogAnalyzer, controlled_fields, fatal_error
from foamcouple.progress import RunReport
from foamcouple.scene import Scene

WM_PROJECT_DIR = "/usr/share/openfoam"
BIN_ENV = "FOAMCOUPLE_OPENFOAM_BIN"
#: A continuity error this large means the solution has blown up (the check is in the solver log analyser).
CONTINUITY_BLOWUP = solver_log.CONTINUITY_BLOWUP
#: The template :func:`write_decompose_par_dict` fills (the one ``foamcouple setup`` writes the case's from).
DECOMPOSE_TEMPLATE = data.TEMPLATES_DIR / "openfoam" / "common" / "system" / "decomposeParDict"
#: The run's decomposeParDict, case-relative (a run output given to decomposePar and the solver as
#: ``-decomposeParDict``): system/decomposeParDict stays as setup wrote it whatever ``--np`` a run has.
RUN_DECOMPOSE_DICT = f"{OUTPUT_DIR}/decomposeParDict"
#: The most cells per MPI rank at which 2 ranks were measured slower than 1 (the riser's gas solve, 4000 to 64000
#: cells, on 2 cores that other work shared: README, "Using it"); a run with as few cells per rank is told so.
NO_GAIN_CELLS_PER_RANK = 32000


@dataclass
class GasRunResult:
    """One gas solver run (simpleFoam or particleSimpleFoam): iterations done, last initial residual per solved field, converged flag; the
    initial residuals per iteration (``{"time": [...], "Ux": [...], ...}``, PyFoam's timelines)."""

    iterations: int
    converged: bool
    residuals: dict[str, float] = field(default_factory=dict)
    wall_time_s: float = 0.0
    end_time: str = "0"
    residual_history: dict[str, list[float]] = field(default_factory=dict)


def openfoam_bin_dir() -> Path:
    """The directory holding the OpenFOAM applications; raises with the fix when there is none."""
    override = os.environ.get(BIN_ENV)
    found = shutil.which("simpleFoam", path=override) if override is not None else shutil.which("simpleFoam")
    if found is None:
        where = f"${BIN_ENV}={override}" if override is not None else "PATH"
        raise FoamcoupleError(f"OpenFOAM not found (no simpleFoam in {where}): run 'make system'")
    return Path(found).parent


def openfoam_env() -> dict[str, str]:
    """Environment for OpenFOAM apps: WM_PROJECT_DIR, the apps first on PATH (then particleSimpleFoam's directory,
    when built), the fvOption library's directory first on LD_LIBRARY_PATH (controlDict names it without a
    path), mpirun allowed as root and its waiting ranks yielding their cores."""
    env = dict(os.environ)
    env.setdefault("WM_PROJECT_DIR", WM_PROJECT_DIR)
    bindirs = [str(openfoam_bin_dir())]
    if solver_file().parent.is_dir():
        bindirs.append(str(solver_file().parent))
    env["PATH"] = os.pathsep.join([*bindirs, env.get("PATH", "")])
    libdir = library_file().parent
    if libdir.is_dir():
        env["LD_LIBRARY_PATH"] = os.pathsep.join(x for x in (str(libdir), env.get("LD_LIBRARY_PATH")) if x)
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    env.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    # a rank waiting for the others gives its core away instead of spinning: on a host whose cores other work
    # shares, np=2 of the 4000-cell riser took 12-13 s instead of 22-23 s (100 iterations)
    env.setdefault("OMPI_MCA_mpi_yield_when_idle", "1")
    return env


#: Lines of a log the failure message is looked for in (the FATAL block is at its end).
_TAIL = 80


def _failure(label: str, log: Path, reason: str, tail: Sequence[str], case: Case) -> FoamcoupleError:
    """One line: ``<label> failed: <OpenFOAM's FATAL message> (file.C:N); full log: <log>`` when the log ends in
    a FATAL block, else ``<label> <reason>; full log: <log>``."""
    message = fatal_error(tail, case.root)
    if message is not None:
        return FoamcoupleError(f"{label} failed: {message}; full log: {log}")
    return FoamcoupleError(f"{label} {reason}; full log: {log}")


def _exit_reason(returncode: int) -> str:
    """``failed (exit code 1)``, or ``killed by SIGSEGV`` for a signal."""
    if returncode < 0:
        try:
            return f"killed by {signal.Signals(-returncode).name}"
        except ValueError:
            return f"killed by signal {-returncode}"
    return f"failed (exit code {returncode})"


def _link_atomically(target: Path, alias: Path) -> None:
    """``alias`` becomes another name of ``target`` (a hard link, swapped in by rename: never missing)."""
    fd, tmp = tempfile.mkstemp(prefix=f".{alias.name[:32]}.", suffix=".tmp", dir=alias.parent)
    os.close(fd)
    os.unlink(tmp)
    try:
        os.link(target, tmp)
        os.replace(tmp, alias)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def run_app(
    case: Case,
    app: str,
    args: Sequence[str] = (),
    *,
    log: Path | None = None,
    alias: Path | None = None,
    label: str | None = None,
    progress: Callable[[SolverLogAnalyzer], None] | None = None,
    np_ranks: int = 1,
    analyzer: SolverLogAnalyzer | None = None,
) -> list[str]:
    """Run ``app`` in ``case`` (``mpirun -np N app -parallel`` when ``np_ranks`` > 1), log to the case's
    ``log`` (default ``log.<app>``; a new file, even where an old one was linked elsewhere) and,
    with ``alias``, under that name too (linked while it runs, a copy after); returns the log lines. With an
    ``analyzer`` (a solver), every line goes through it as it comes: ``progress`` (a callable) gets it after
    each new iteration, a diverged solve stops the solver. Raises FoamcoupleError on failure or divergence,
    naming the app as ``label`` (default: its name)."""
    env = openfoam_env()
    command = [app, *args]
    if np_ranks > 1:
        mpirun = shutil.which("mpirun", path=env["PATH"])
        if mpirun is None:
            raise FoamcoupleError("mpirun not found (openmpi-bin): run 'make system'")
        command = [mpirun, "--oversubscribe", "-np", str(np_ranks), app, *args, "-parallel"]
    log = log or case.log(app)
    lines: list[str] = []
    tail: deque[str] = deque(maxlen=_TAIL)
    log.unlink(missing_ok=True)
    with open(log, "w") as handle:
        if alias is not None:
            _link_atomically(log, alias)
        try:
            proc = subprocess.Popen(command, cwd=case.root, env=env, stdout=subprocess.PIPE,
                                    stderr=subprocess.STDOUT, text=True)
            reason = None
            for line in proc.stdout:
                handle.write(line)
                lines.append(line)
                tail.append(line)
                if analyzer is not None:
                    before = analyzer.iterations
                    analyzer.analyzeLine(line)
                    if analyzer.iterations > before and progress is not None:
                        progress(analyzer)
                    reason = reason or analyzer.diverged
                if "sigFpe::sigHandler" in line:
                    reason = reason or "diverged (floating point exception)"
                if reason:
                    proc.kill()
            returncode = proc.wait()
        finally:
            handle.flush()
            if alias is not None:
                atomic.write_bytes(alias, log.read_bytes())
    label = label or app
    if reason:
        if analyzer is not None:
            reason += f" after {analyzer.iterations} iterations"
        raise _failure(label, log, reason, (), case)
    if returncode != 0 or fatal_error(tail) is not None:
        raise _failure(label, log, _exit_reason(returncode), tail, case)
    return lines


def _set_end_time(case: Case, end_time: float) -> None:
    """controlDict's endTime (and writeInterval, so the last iteration is written) set to ``end_time``."""
    value = int(end_time) if float(end_time).is_integer() else float(end_time)
    set_entries(case.path("system/controlDict"), {"endTime": value, "writeInterval": value},
                required=("endTime",))


def write_decompose_par_dict(scene: Scene, case: Case, np_ranks: int) -> Path:
    """Write the run's decomposeParDict (:data:`RUN_DECOMPOSE_DICT`) for ``np_ranks`` axial slices, from the
    case's template; returns its path."""
    text = DECOMPOSE_TEMPLATE.read_text()
    values = {"scene_name": foam_comment(scene.scene.name), "np": foam_number(int(np_ranks))}
    path = case.path(RUN_DECOMPOSE_DICT)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic.write_text(path, Template(text).substitute(values))
    return path


def warn_few_cells_per_rank(scene: Scene) -> None:
    """The hint that ``run.np`` ranks get too few cells each for MPI to gain (:data:`NO_GAIN_CELLS_PER_RANK`)."""
    cells, np_ranks = scene.geometry.cells_radial * scene.geometry.cells_axial, scene.run.np
    if np_ranks > 1 and cells // np_ranks <= NO_GAIN_CELLS_PER_RANK:
        warn(f"run.np = {np_ranks} gives {cells // np_ranks} cells per rank: at {NO_GAIN_CELLS_PER_RANK} cells per "
             "rank and fewer the gas solve was measured slower in parallel than on one rank (MPI, decomposePar and "
             "reconstructPar cost more than they save): use --np 1")


def decompose(case: Case, scene: Scene, *, fields_only: bool, report: RunReport) -> None:
    """The latest time into ``processor*`` for ``run.np`` ranks (:func:`write_decompose_par_dict`): the mesh and
    the fields (``decomposePar -force``), or, where this run has decomposed the case already, the fields only
    (``decomposePar -fields``: the sources written since go to the ranks; log ``log.decomposePar.fields``)."""
    write_decompose_par_dict(scene, case, scene.run.np)
    began = time.perf_counter()
    args = ["-fields"] if fields_only else ["-force"]
    run_app(case, "decomposePar", [*args, "-latestTime", "-decomposeParDict", RUN_DECOMPOSE_DICT],
            log=case.log("decomposePar.fields") if fields_only else None)
    what = "the latest fields" if fields_only else "the mesh and the latest fields"
    report.note(f"decomposePar{' -fields' if fields_only else ''}: {what} to {scene.run.np} ranks, "
                f"{time.perf_counter() - began:.2f} s")


def remove_processor_dirs(case: Case) -> None:
    """Remove the case's ``processor*`` directories (a symbolic link as a link, never followed)."""
    for path in case.processors:
        if path.is_symlink() or not path.is_dir():
            path.unlink()
        else:
            shutil.rmtree(path)


@contextmanager
def processors_removed(case: Case, scene: Scene) -> Iterator[None]:
    """A run with ``run.np`` > 1: the hint when it has too few cells per rank first, and its ``processor*``
    removed when it ends, however it ends (a failure, Ctrl-C)."""
    warn_few_cells_per_rank(scene)
    try:
        yield
    finally:
        if scene.run.np > 1:
            remove_processor_dirs(case)


def residual_text(residuals: dict[str, float], fields: Sequence[str]) -> str:
    """``p 1.2e-03  k 3.4e-04  epsilon 5.6e-04``: the initial residuals of ``fields`` that were solved."""
    return "  ".join(f"{name} {residuals[name]:.1e}" for name in fields if name in residuals)


def run_gas_solver(case: Case, scene: Scene, *, progress: bool = True, report: RunReport | None = None,
                   log_index: int | None = None, decomposed: bool = False) -> GasRunResult:
    """The scene's gas solver (``gas.solver``: simpleFoam or particleSimpleFoam) from the latest time for up to
    ``gas.max_iterations`` (until residualControl holds); its log ``log.<solver>``, or ``log.<solver>.<log_index>``
    (then ``log.<solver>`` is the same log). Its progress goes to ``report`` (default: the console only,
    ``progress=False``: nothing): start and end lines, a bar or lines with the residuals, and status.json's
    ``gas_iterations`` and ``residuals``.

    The coupling loop calls this once per outer iteration after rewriting the source fields (and
    alpha.particles) in the latest time directory. With ``run.np`` > 1: :func:`decompose` (``decomposed``: the
    ranks hold this run's decomposition already, only the latest fields go to them), mpirun, and
    ``reconstructPar -latestTime`` (the tracker and the summary read the reconstructed case); the caller removes
    ``processor*`` when the run ends (:func:`processors_removed`).
    """
    report = report if report is not None else RunReport(progress=progress)
    solver, gas = scene.gas.solver, scene.gas
    if solver == "particleSimpleFoam":
        built_path(SOLVER)  # built and current, or the error with its fix
    start = float(case.latest_time.name)
    _set_end_time(case, start + gas.max_iterations)
    np_ranks = scene.run.np
    fields = controlled_fields(gas.model)
    began = time.perf_counter()
    if np_ranks > 1:
        decompose(case, scene, fields_only=decomposed, report=report)
    log = SolverLogAnalyzer()
    log_file = case.solver_log(solver, log_index)
    report.note(f"{solver} started from time {start:g} (at most {gas.max_iterations} iterations to residuals "
                f"{gas.tolerance:g}; log {log_file})")
    report.update(gas_iterations=0, residuals={})

    def advanced(analyzer: SolverLogAnalyzer) -> None:
        residuals = analyzer.residuals
        task.update(analyzer.convergence(fields, gas.tolerance),
                    f"it {analyzer.iterations}  {residual_text(residuals, fields)}")
        report.update(throttle=True, gas_iterations=analyzer.iterations, residuals=residuals)

    try:
        with report.task(f"{solver} [{case.name}]", 1.0, counted=False) as task:
            run_app(case, solver, ["-decomposeParDict", RUN_DECOMPOSE_DICT] if np_ranks > 1 else [],
                    log=log_file, alias=None if log_index is None else case.solver_log(solver),
                    label=f"gas solver {solver}", progress=advanced, np_ranks=np_ranks, analyzer=log)
            advanced(log)  # the bar, which stays, ends where the solve did: its last iteration's residuals
    finally:
        log.close()
        report.update(gas_iterations=log.iterations, residuals=log.residuals)
    if np_ranks > 1:
        reconstructing = time.perf_counter()
        run_app(case, "reconstructPar", ["-latestTime"])
        report.note(f"reconstructPar -latestTime: {time.perf_counter() - reconstructing:.2f} s")
    wall = time.perf_counter() - began
    verdict = "converged" if log.converged else "stopped without meeting residualControl"
    report.note(f"{solver} {verdict} after {log.iterations} iterations ({residual_text(log.residuals, fields)}), "
                f"{wall:.1f} s")
    return GasRunResult(iterations=log.iterations, converged=log.converged, residuals=log.residuals,
                        wall_time_s=wall, end_time=log.end_time, residual_history=log.residual_history())


def mesh_case(case: Case) -> None:
    """blockMesh and checkMesh (once: skipped when the mesh exists); warns first when the dictionaries may run
    code foamcouple did not write (:func:`foamcouple.foam.scan.warn_executable_entries`, with the environment
    OpenFOAM will run with)."""
    warn_executable_entries(case, openfoam_env())
    if case.path("constant/polyMesh/owner").is_file():
        return
    run_app(case, "blockMesh")
    lines = run_app(case, "checkMesh")
    if not any("Mesh OK." in line for line in lines):
        raise FoamcoupleError(f"checkMesh failed for {case} (see {case.log('checkMesh')})")


_POINT = re.compile(rb"\(\s*([-+0-9.eE]+)\s+([-+0-9.eE]+)\s+([-+0-9.eE]+)\s*\)")


def check_mesh_matches(case: Case, mesh) -> None:
    """The OpenFOAM mesh (``constant/polyMesh/points``) must be the scene's: the same radial faces and axial
    levels (a blockMeshDict or scene.toml edited after setup would otherwise track on another mesh)."""
    path = case.path("constant/polyMesh/points")
    try:
        points = np.array(_POINT.findall(path.read_bytes()), dtype=float)
    except (OSError, ValueError) as exc:
        raise FoamcoupleError(f"{path}: cannot read the mesh points ({exc})") from None
    radii = np.unique(np.round(np.hypot(points[:, 0], points[:, 1]) / mesh.radius, 9)) * mesh.radius if len(points) else []
    levels = np.unique(np.round(points[:, 2] / mesh.length, 9)) * mesh.length if len(points) else []
    same = (len(radii) == len(mesh.r_faces) and len(levels) == len(mesh.z_faces)
            and np.allclose(radii, mesh.r_faces, rtol=1e-6, atol=1e-9 * mesh.radius)
            and np.allclose(levels, mesh.z_faces, rtol=1e-6, atol=1e-9 * mesh.length))
    if not same:
        raise FoamcoupleError(f"{path}: the mesh ({len(radii) - 1} x {len(levels) - 1} cells) is not the one scene.toml "
                              f"describes ({mesh.cells_radial} x {mesh.cells_axial}, grading {mesh.radial_grading}): "
                              "set up the case again with 'foamcouple setup' instead of editing blockMeshDict or "
                              "scene.toml")
