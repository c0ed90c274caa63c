"""Key figures of a finished gas run, for ``postProcessing/foamcouple/summary.json``.

simpleFoam solves for the kinematic pressure p/ρ; the figures in Pa multiply by the scene's density.
- riser: ``dp_total_Pa`` = ρ (area-averaged p on the inlet − on the outlet), from the
  ``surfaceFieldValue`` function objects of ``system/functions``; ``Uc_over_Ub`` = axial velocity of the
  axis cell in the outlet row over the inlet (= bulk) velocity.
- pipe: ``dp_dz`` = ρ × meanVelocityForce's pressure gradient (its last ``pressure gradient =`` log line,
  read by PyFoam's log analyser);
  ``dp_total_Pa`` = dp_dz × length; ``Uc_over_Ub`` from the axis cell (every row is the same).
"""

from __future__ import annotations

import math
from foamcouple.case import Case
from foamcouple.errors import FoamcoupleError
from foamcouple.foam.fields import read_gas_field
from foamcouple.foam.solver_log import analyze_log_file
from foamcouple.scene import Scene


def patch_average_pressure(case: Case, function_name: str) -> float:
    """The value a ``surfaceFieldValue`` function object wrote for the case's latest time directory, over all
    its files: after a restart OpenFOAM keeps the old ``surfaceFieldValue.dat`` beside
    ``surfaceFieldValue_<t>.dat``, and an interrupted solve leaves rows past the time on disk, so the row is
    chosen by its time (the latest not after the latest time directory; on a tie, the latest restart's)."""
    files = sorted(case.path(f"postProcessing/{function_name}").glob("*/surfaceFieldValue*.dat"))
    if not files:
        raise FoamcoupleError(f"{case}: no postProcessing/{function_name} output (did simpleFoam run?)")
    times = [float(d.name) for d in case.times]
    limit = (max(times) if times else math.inf) * (1.0 + 1e-12) + 1e-12
    best: tuple[tuple[float, float, int], float] | None = None
    for path in files:
        try:
            started = float(path.parent.name)
        except ValueError:
            started = -math.inf
        for index, line in enumerate(path.read_text(errors="replace").splitlines()):
            fields = line.split()
            if len(fields) < 2 or line.startswith("#"):
                continue
            try:
                time_, value = float(fields[0]), float(fields[1])
            except ValueError:
                continue
            key = (time_, started, index)
            if time_ <= limit and (best is None or key > best[0]):
                best = (key, value)
    if best is None:
        raise FoamcoupleError(f"{files[-1].parent}: the surfaceFieldValue files hold no row up to the latest time")
    return best[1]


def kinematic_pressure_drop(case: Case) -> float:
    """Inlet minus outlet area-averaged kinematic pressure of a riser case [m^2/s^2]."""
    return patch_average_pressure(case, "inletPressure") - patch_average_pressure(case, "outletPressure")


def pipe_pressure_gradient(case: Case, solver: str = "simpleFoam") -> float:
    """meanVelocityForce's kinematic pressure gradient [m/s^2] from the last log of the gas solver (its last
    ``pressure gradient =`` line, found by the PyFoam log analyser of :mod:`foamcouple.foam.solver_log`). With
    particleSimpleFoam it is the source per unit mixture volume, alpha_c times the gas's pressure gradient."""
    log = case.log(solver)
    found = analyze_log_file(log).pressure_gradient if log.is_file() else None
    if found is None:
        raise FoamcoupleError(f"{log}: no 'pressure gradient =' line (is meanVelocityForce active?)")
    return found


def gas_summary(scene: Scene, case: Case, result) -> dict:
    """The summary dict of a gas run (without wall time, which the caller knows)."""
    gas = read_gas_field(case, scene)
    nr, nz = scene.geometry.cells_radial, scene.geometry.cells_axial
    summary = {
        "scene": scene.scene.name,
        "kind": scene.scene.kind,
        "converged": result.converged,
        "iterations": int(float(result.end_time)),  # total SIMPLE iterations of the case (resumes add up)
        "residuals": result.residuals,
        "Uc_over_Ub": float(gas.u_z[(nz - 1) * nr] / scene.gas.velocity),
    }
    summary.update(scene.scene_kind.gas_figures(scene, case))  # the kind's pressure figures
    return summary
