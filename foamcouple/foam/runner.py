"""Run OpenFOAM applications: the right environment, a log per application, a progress bar, failures.

Debian's openfoam 1912 needs only ``WM_PROJECT_DIR`` (DESIGN §2; never source its etc/bashrc). The
applications are looked up on ``PATH``, or only in ``$FOAMCOUPLE_OPENFOAM_BIN`` when that is set. The
solver's ``Time = `` lines drive a rich progress bar (as foamlib's ``_cases/_run.py`` does); a non-zero
exit, a floating point exception, NaN residuals or exploding continuity errors end the run with a
:class:`FoamcoupleError` that quotes the log's last lines.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
import sys
import time
import warnings
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from foamcouple import atomic
from foamcouple.errors import FoamcoupleError
from foamcouple.progress import progress_bar
from foamcouple.scene import Scene

WM_PROJECT_DIR = "/usr/share/openfoam"
BIN_ENV = "FOAMCOUPLE_OPENFOAM_BIN"
_TIME = re.compile(r"^Time = (\S+)")
_RESIDUAL = re.compile(r"Solving for (\w+), Initial residual = (\S+?),")
_CONTINUITY = re.compile(r"time step continuity errors : sum local = (\S+?),")
_CONVERGED = "solution converged in"
_FAILURE_MARKS = ("FOAM FATAL ERROR", "FOAM FATAL IO ERROR")
#: A continuity error this large means the solution has blown up (a converging run is far below 1).
CONTINUITY_BLOWUP = 1e3


@dataclass
class GasRunResult:
    """One simpleFoam run: iterations done, last initial residual per solved field, converged flag."""

    iterations: int
    converged: bool
    residuals: dict[str, float] = field(default_factory=dict)
    wall_time_s: float = 0.0
    end_time: str = "0"


def openfoam_bin_dir() -> Path:
    """The directory holding the OpenFOAM applications; raises with the fix when there is none."""
    override = os.environ.get(BIN_ENV)
    found = shutil.which("simpleFoam", path=override) if override is not None else shutil.which("simpleFoam")
    if found is None:
        where = f"${BIN_ENV}={override}" if override is not None else "PATH"
        raise FoamcoupleError(f"OpenFOAM not found (no simpleFoam in {where}): run 'make system'")
    return Path(found).parent


def openfoam_env() -> dict[str, str]:
    """Environment for OpenFOAM apps: WM_PROJECT_DIR, the apps first on PATH, the fvOption library's
    directory first on LD_LIBRARY_PATH (controlDict names it without a path), mpirun allowed as root."""
    from foamcouple.foam.library import library_file

    env = dict(os.environ)
    env.setdefault("WM_PROJECT_DIR", WM_PROJECT_DIR)
    env["PATH"] = f"{openfoam_bin_dir()}{os.pathsep}{env.get('PATH', '')}"
    libdir = library_file().parent
    if libdir.is_dir():
        env["LD_LIBRARY_PATH"] = os.pathsep.join(x for x in (str(libdir), env.get("LD_LIBRARY_PATH")) if x)
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    env.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    return env


def _failure(app: str, log: Path, reason: str, tail: deque[str]) -> FoamcoupleError:
    quoted = " | ".join(line.strip() for line in tail if line.strip())[-600:]
    return FoamcoupleError(f"{app} {reason} (log {log}): {quoted}")


def run_app(
    case_dir: str | Path,
    app: str,
    args: Sequence[str] = (),
    *,
    log_name: str | None = None,
    progress: bool = False,
    total: int | None = None,
    np_ranks: int = 1,
) -> list[str]:
    """Run ``app`` in ``case_dir`` (``mpirun -np N app -parallel`` when ``np_ranks`` > 1), log to
    ``case_dir/log.<app>``; returns the log lines. Raises FoamcoupleError on failure or divergence."""
    case_dir = Path(case_dir)
    env = openfoam_env()
    command = [app, *args]
    if np_ranks > 1:
        mpirun = shutil.which("mpirun", path=env["PATH"])
        if mpirun is None:
            raise FoamcoupleError("mpirun not found (openmpi-bin): run 'make system'")
        command = [mpirun, "--oversubscribe", "-np", str(np_ranks), app, *args, "-parallel"]
    log = case_dir / (log_name or f"log.{app}")
    lines: list[str] = []
    tail: deque[str] = deque(maxlen=8)
    bar = progress_bar(f"{app} [{case_dir.name}]", progress)
    with open(log, "w") as handle, bar:
        task = bar.add_task(app, total=total)
        proc = subprocess.Popen(command, cwd=case_dir, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True)
        reason = None
        for line in proc.stdout:
            handle.write(line)
            lines.append(line)
            tail.append(line)
            reason = reason or _diverged(line)
            if reason:
                proc.kill()
            elif _TIME.match(line):
                bar.advance(task)
        returncode = proc.wait()
    if reason:
        raise _failure(app, log, reason, tail)
    if returncode != 0 or any(mark in line for line in tail for mark in _FAILURE_MARKS):
        raise _failure(app, log, f"failed (exit code {returncode})", tail)
    return lines


def _diverged(line: str) -> str | None:
    """Why this log line shows a diverged solver, or None."""
    if "sigFpe::sigHandler" in line:
        return "diverged (floating point exception)"
    match = _RESIDUAL.search(line)
    if match and not math.isfinite(_as_float(match.group(2))):
        return f"diverged (residual of {match.group(1)} is {match.group(2)})"
    match = _CONTINUITY.search(line)
    if match and not _as_float(match.group(1)) < CONTINUITY_BLOWUP:
        return f"diverged (continuity error {match.group(1)})"
    return None


def _as_float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return math.nan


def _set_end_time(case_dir: Path, end_time: float) -> None:
    path = case_dir / "system" / "controlDict"
    text, count = re.subn(r"(?m)^(endTime\s+)\S+;", rf"\g<1>{end_time:g};", path.read_text())
    if count != 1:
        raise FoamcoupleError(f"{path}: no endTime entry")
    text = re.sub(r"(?m)^(writeInterval\s+)\S+;", rf"\g<1>{end_time:g};", text)
    atomic.write_text(path, text)


def _parse_solver_log(lines: list[str]) -> GasRunResult:
    iterations, converged, residuals, end_time = 0, False, {}, "0"
    for line in lines:
        match = _TIME.match(line)
        if match:
            iterations += 1
            end_time = match.group(1)
        for name, value in _RESIDUAL.findall(line):
            residuals[name] = _as_float(value)
        converged = converged or _CONVERGED in line
    return GasRunResult(iterations=iterations, converged=converged, residuals=residuals, end_time=end_time)


def run_simplefoam(case_dir: str | Path, scene: Scene, *, progress: bool = True) -> GasRunResult:
    """simpleFoam from the latest time for up to ``gas.max_iterations`` (until residualControl holds).

    The coupling loop calls this once per outer iteration after rewriting the source fields in the
    latest time directory. With ``run.np`` > 1: decomposePar (latest time) + mpirun + reconstructPar.
    """
    from foamcouple.foam.case import write_decompose_par_dict
    from foamcouple.foam.fields import latest_time_dir

    case_dir = Path(case_dir)
    start = float(latest_time_dir(case_dir).name)
    _set_end_time(case_dir, start + scene.gas.max_iterations)
    np_ranks = scene.run.np
    began = time.perf_counter()
    if np_ranks > 1:
        write_decompose_par_dict(scene, case_dir, np_ranks)
        run_app(case_dir, "decomposePar", ["-force", "-latestTime"])
    lines = run_app(case_dir, "simpleFoam", progress=progress, total=scene.gas.max_iterations, np_ranks=np_ranks)
    if np_ranks > 1:
        run_app(case_dir, "reconstructPar", ["-latestTime"])
    result = _parse_solver_log(lines)
    result.wall_time_s = time.perf_counter() - began
    return result


_EXECUTABLE = re.compile(r"\bsystemCall\b|#codeStream\b|#calc\b|\bcode(Include|Options|Libs)?\s*#\{|\blibs\s*\(([^)]*)\)")
OWN_LIBRARIES = {"libparticleSources.so", "libfieldFunctionObjects.so"}  # what foamcouple's dictionaries load


def executable_entries(case_dir: str | Path) -> list[str]:
    """``file: entry`` for every place in system/ and constant/ that makes OpenFOAM run code: systemCall,
    #codeStream, #calc, coded entries, and libs other than foamcouple's fvOption."""
    found = []
    case_dir = Path(case_dir)
    for path in sorted([*case_dir.glob("system/*"), *case_dir.glob("constant/*")]):
        if not path.is_file() or path.stat().st_size > 1_000_000:
            continue
        text = path.read_text(errors="replace")
        for match in _EXECUTABLE.finditer(text):
            libs = match.group(2)
            if libs is not None and set(re.findall(r'"([^"]*)"', libs)) <= OWN_LIBRARIES:
                continue
            found.append(f"{path.relative_to(case_dir)}: {match.group(0).strip()[:60]}")
    return found


def warn_executable_entries(case_dir: str | Path) -> None:
    """A case is code, like any OpenFOAM case: say so when its dictionaries run more than foamcouple wrote."""
    found = executable_entries(case_dir)
    if found:
        warnings.warn(f"{case_dir}: the dictionaries run code foamcouple did not write ({'; '.join(found[:4])}"
                      f"{'; ...' if len(found) > 4 else ''}): run only cases you trust", stacklevel=2)


def mesh_case(case_dir: str | Path) -> None:
    """blockMesh and checkMesh (once: skipped when the mesh exists); warns first when the dictionaries run
    code foamcouple did not write (:func:`warn_executable_entries`)."""
    case_dir = Path(case_dir)
    warn_executable_entries(case_dir)
    if (case_dir / "constant" / "polyMesh" / "owner").is_file():
        return
    run_app(case_dir, "blockMesh")
    lines = run_app(case_dir, "checkMesh")
    if not any("Mesh OK." in line for line in lines):
        raise FoamcoupleError(f"checkMesh failed for {case_dir} (see {case_dir / 'log.checkMesh'})")


_POINT = re.compile(rb"\(\s*([-+0-9.eE]+)\s+([-+0-9.eE]+)\s+([-+0-9.eE]+)\s*\)")


def check_mesh_matches(case_dir: str | Path, mesh) -> None:
    """The OpenFOAM mesh (``constant/polyMesh/points``) must be the scene's: the same radial faces and axial
    levels (a blockMeshDict or scene.toml edited after setup would otherwise track on another mesh)."""
    path = Path(case_dir) / "constant" / "polyMesh" / "points"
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


def _require_case(case_dir: Path) -> None:
    for relative in ("system/controlDict", "system/blockMeshDict", "0"):
        if not (case_dir / relative).exists():
            raise FoamcoupleError(f"{case_dir} is not a foamcouple OpenFOAM case (no {relative}): run 'foamcouple setup'")


def run_gas_case(scene: Scene, case_dir: str | Path) -> dict:
    """Mesh, solve the gas to convergence and write ``postProcessing/foamcouple/summary.json``."""
    from foamcouple.foam.summary import gas_summary

    case_dir = Path(case_dir)
    _require_case(case_dir)
    began = time.perf_counter()
    mesh_case(case_dir)
    result = run_simplefoam(case_dir, scene, progress=sys.stderr.isatty())
    summary = gas_summary(scene, case_dir, result)
    summary["wall_time_s"] = time.perf_counter() - began
    atomic.write_json(case_dir / "postProcessing" / "foamcouple" / "summary.json", summary)
    state = "converged" if result.converged else "NOT converged"
    print(f"foamcouple: gas {state} in {result.iterations} iterations; summary in "
          f"{case_dir / 'postProcessing' / 'foamcouple' / 'summary.json'}")
    return summary
