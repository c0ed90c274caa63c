"""The peer: OpenFOAM's DPMFoam on a problem equivalent to ours, particle part timed (a benchmark, not a test).

A closed box column of ``parcels / parcels_per_cell`` cubic cells (``nz = 4 nx``), quiescent air, the seed's
particles (0.406 mm, 1038 kg/m^3) placed uniformly at random, ``sphereDrag`` + ``gravity``, rebounding walls,
two-way coupled (as our PSIC step); then the same with its DEM soft-sphere pairs (``pairCollision``,
``pairSpringSliderDashpot``, the Goldschmidt tutorial's coefficients). The case is generated from
``bench/templates/dpmfoam/`` (``$name`` placeholders, :class:`string.Template`) into a temp dir and run with
:func:`foamcouple.foam.runner.run_app`.

Timing: DPMFoam prints ``ExecutionTime = t s`` after every step: the process's CPU time (OpenFOAM's
``elapsedCpuTime``; ``ClockTime`` is the wall), so the ratios set our CPU time against it. The particle part
is the mean step time
of the run with parcels minus that of the same case with the cloud inactive (same mesh, same steps),
skipping the first ``warmup`` steps (injection: manualInjection locates every parcel at step 1). The log's
clock has 10 ms resolution; the mean over k steps telescopes, so its error is 10 ms / k. With parcels the
gas responds (GAMG ~6.6 p iterations per solve against ~0.6 for the resting empty gas); that extra gas work
is inside the subtraction, but measured with ``coupled false`` the figure is the same within 2 %.

DEM needs its contacts resolved: ``pairSpringSliderDashpot`` sub-cycles each step into move-collide
sub-steps of a fraction (1/collisionResolutionSteps) of the Hertz contact time; the log says ``N move-collide
subCycles`` per step (measured ~130 per 2e-5 s step for these particles). At our Δt = 2 ms that would be
~13 000 sub-steps, far beyond a bench budget, so the collision run uses the Goldschmidt tutorial's step
(``collision_dt`` = 2e-5 s) at a smaller size, and returns parcel-steps/s at that step, parcel-sub-steps/s and
parcel-seconds of simulated time per CPU second (the fair figure against a DSMC step of 2 ms).

Run: ``python bench/peer_dpmfoam.py [--parcels 20000] [--steps 30] [--collision-parcels 2000] ...``
"""

from __future__ import annotations

import argparse
import json
import math
import re
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from string import Template

import numpy as np

from foamcouple.case import Case
from foamcouple.foam.runner import run_app

TEMPLATE_DIR = Path(__file__).resolve().parent / "templates" / "dpmfoam"
_EXECUTION_TIME = re.compile(r"^ExecutionTime = (\S+) s")
_SUBCYCLES = re.compile(r"^\s*(\d+) move-collide subCycles")


@dataclass(frozen=True)
class PeerProblem:
    """One DPMFoam box: mesh, parcels, physics; the defaults are the seed scene's particles and gas."""

    parcels: int = 20_000
    parcels_per_cell: float = 20.0
    cell_size: float = 5e-3
    steps: int = 30
    dt: float = 2e-3
    collisions: bool = False
    coupled: bool = True  # two-way (particle sources in the gas), as our PSIC step
    particle_diameter: float = 0.406e-3
    particle_density: float = 1038.0
    parcel_weight: float = 1.0
    gas_density: float = 1.2
    gas_nu: float = 1.5e-5
    wall_restitution: float = 0.9
    wall_friction: float = 0.3
    youngs_modulus: float = 1e8
    collision_resolution_steps: int = 12

    def mesh_shape(self) -> tuple[int, int, int]:
        """(nx, ny, nz) with nx = ny, nz ≈ 4 nx and nx·ny·nz ≈ parcels / parcels_per_cell."""
        cells = max(self.parcels / self.parcels_per_cell, 4.0)
        nx = max(1, round((cells / 4.0) ** (1.0 / 3.0)))
        nz = max(1, round(cells / (nx * nx)))
        return nx, nx, nz


@dataclass
class PeerRun:
    """Mean CPU time per step (after warm-up; its ExecutionTime) of one DPMFoam run, and its whole wall time."""

    parcels: int
    cells: int
    steps: int
    seconds_per_step: float
    wall_s: float
    subcycles_per_step: float = 0.0


def _values(problem: PeerProblem, active: bool) -> dict[str, str]:
    nx, ny, nz = problem.mesh_shape()
    h = problem.cell_size
    return {
        "steps": str(problem.steps), "dt": f"{problem.dt:.10g}", "end_time": f"{problem.steps * problem.dt:.10g}",
        "nx": str(nx), "ny": str(ny), "nz": str(nz), "cell_size": f"{h:g}",
        "lx": f"{nx * h:.10g}", "ly": f"{ny * h:.10g}", "lz": f"{nz * h:.10g}",
        "cloud_active": "true" if active else "false", "coupled": "true" if problem.coupled else "false",
        "collision_model": "pairCollision" if problem.collisions else "none",
        "interaction_distance": f"{problem.particle_diameter:.10g}",
        "particle_density": f"{problem.particle_density:g}", "particle_diameter": f"{problem.particle_diameter:.10g}",
        "parcel_weight": f"{problem.parcel_weight:g}", "youngs_modulus": f"{problem.youngs_modulus:g}",
        "gas_density": f"{problem.gas_density:g}", "gas_nu": f"{problem.gas_nu:g}",
        "wall_restitution": f"{problem.wall_restitution:g}", "wall_friction": f"{problem.wall_friction:g}",
        "collision_resolution_steps": str(problem.collision_resolution_steps),
    }


def write_case(problem: PeerProblem, case_dir: Path, *, active: bool = True, seed: int = 1) -> None:
    """Fill the templates into ``case_dir`` and write the parcel positions (uniform, one diameter off walls)."""
    values = _values(problem, active)
    for template in TEMPLATE_DIR.rglob("*"):
        if template.is_file():
            target = case_dir / template.relative_to(TEMPLATE_DIR)
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_text(Template(template.read_text()).substitute(values))
    nx, ny, nz = problem.mesh_shape()
    extent = np.array([nx, ny, nz]) * problem.cell_size
    margin = problem.particle_diameter
    rng = np.random.default_rng(seed)
    positions = margin + rng.random((problem.parcels, 3)) * (extent - 2 * margin)
    lines = "\n".join(f"({x:.8g} {y:.8g} {z:.8g})" for x, y, z in positions)
    header = ("FoamFile\n{\n    version     2.0;\n    format      ascii;\n    class       vectorField;\n"
              "    object      kinematicCloudPositions;\n}\n")
    (case_dir / "constant" / "kinematicCloudPositions").write_text(f"{header}\n{problem.parcels}\n(\n{lines}\n)\n")


def step_times(lines: list[str]) -> list[float]:
    """CPU time of every step from the ``ExecutionTime = t s`` lines (differences; the first from 0)."""
    stamps = [float(m.group(1)) for line in lines if (m := _EXECUTION_TIME.match(line))]
    return [b - a for a, b in zip([0.0, *stamps[:-1]], stamps)]


def run_case(problem: PeerProblem, work: Path, *, active: bool, warmup: int = 2) -> PeerRun:
    """Generate, mesh and run one case; mean step time over the steps after ``warmup``."""
    case_dir = work / ("parcels" if active else "empty") / ("dem" if problem.collisions else "drag")
    case_dir.mkdir(parents=True, exist_ok=True)
    write_case(problem, case_dir, active=active)
    case = Case(case_dir)
    run_app(case, "blockMesh")
    began = time.perf_counter()
    lines = run_app(case, "DPMFoam")
    wall = time.perf_counter() - began
    times = step_times(lines)
    if len(times) < problem.steps:
        raise RuntimeError(f"DPMFoam ran {len(times)} of {problem.steps} steps (log {case_dir / 'log.DPMFoam'})")
    kept = times[min(warmup, len(times) - 1):]
    nx, ny, nz = problem.mesh_shape()
    subcycles = [int(m.group(1)) for line in lines if (m := _SUBCYCLES.match(line))]
    subcycles = subcycles[min(warmup, len(subcycles) - 1):] if subcycles else [0]
    return PeerRun(parcels=problem.parcels if active else 0, cells=nx * ny * nz, steps=len(times),
                   seconds_per_step=float(np.mean(kept)), wall_s=wall, subcycles_per_step=float(np.mean(subcycles)))


def particle_throughput(problem: PeerProblem, work: Path | None = None, *, warmup: int = 2) -> dict:
    """Parcel-steps/s of DPMFoam's particle part: (t_step(parcels) − t_step(empty)) / parcels."""
    with tempfile.TemporaryDirectory(prefix="foamcouple-peer-") as tmp:
        root = Path(work) if work is not None else Path(tmp)
        loaded = run_case(problem, root, active=True, warmup=warmup)
        empty = run_case(problem, root, active=False, warmup=warmup)
    particle_seconds = loaded.seconds_per_step - empty.seconds_per_step
    rate = problem.parcels / particle_seconds if particle_seconds > 0 else math.nan
    return {
        "parcels": problem.parcels, "cells": loaded.cells, "steps": problem.steps, "dt": problem.dt,
        "collisions": "pairCollision" if problem.collisions else "none",
        "step_s_with_parcels": loaded.seconds_per_step, "step_s_empty": empty.seconds_per_step,
        "particle_s_per_step": particle_seconds, "parcel_steps_per_s": rate,
        "parcel_seconds_per_s": rate * problem.dt,
        "dem_subcycles_per_step": loaded.subcycles_per_step,
        "parcel_substeps_per_s": rate * max(loaded.subcycles_per_step, 1.0),
        "wall_s": loaded.wall_s + empty.wall_s,
    }


def measure_peer(parcels: int = 20_000, steps: int = 30, *, collision_parcels: int = 2_000,
                 collision_steps: int = 6, dt: float = 2e-3, collision_dt: float = 2e-5,
                 collisions: bool = True) -> dict:
    """Both peer figures: ``{'drag': {...}, 'collisions': {...}}`` (see :func:`particle_throughput`)."""
    result = {"drag": particle_throughput(PeerProblem(parcels=parcels, steps=steps, dt=dt))}
    if collisions:
        result["collisions"] = particle_throughput(PeerProblem(parcels=collision_parcels, steps=collision_steps,
                                                               dt=collision_dt, collisions=True))
    result["problem"] = {k: v for k, v in asdict(PeerProblem()).items() if k not in ("parcels", "steps", "dt")}
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--parcels", type=int, default=20_000)
    parser.add_argument("--steps", type=int, default=30)
    parser.add_argument("--dt", type=float, default=2e-3)
    parser.add_argument("--collision-parcels", type=int, default=2_000)
    parser.add_argument("--collision-steps", type=int, default=6)
    parser.add_argument("--collision-dt", type=float, default=2e-5)
    parser.add_argument("--no-collisions", action="store_true")
    args = parser.parse_args()
    result = measure_peer(args.parcels, args.steps, collision_parcels=args.collision_parcels,
                          collision_steps=args.collision_steps, dt=args.dt, collision_dt=args.collision_dt,
                          collisions=not args.no_collisions)
    print(f"{'DPMFoam':<28}{'parcels':>9}{'cells':>7}{'dt [s]':>9}{'parcel-steps/s':>16}{'wall [s]':>10}")
    for label in ("drag", "collisions"):
        if label in result:
            r = result[label]
            print(f"{label + ' (' + r['collisions'] + ')':<28}{r['parcels']:>9}{r['cells']:>7}{r['dt']:>9.0e}"
                  f"{r['parcel_steps_per_s']:>16.3e}{r['wall_s']:>10.1f}")
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
