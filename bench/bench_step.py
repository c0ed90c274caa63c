"""Full particle step throughput: move + eddy dispersion + sort + nanbu_babovsky collisions + PSIC and
statistics, per phase, in parcel-steps per second (a benchmark, not a test).

Problem: the seed riser (D = 0.28 m, 20 radial cells graded as ``scene.Geometry``'s defaults, axial
cells 25 mm high) made taller with the parcel count so that there are ~20 parcels per cell at every
size: ``cells_axial = parcels / (20 * 20)``, ``length = 0.025 m * cells_axial`` (so each parcel does the
same work at every size and the O(N) check compares like with like). Parcels of the seed (406 um,
1038 kg/m^3, weight from the seed's 30 kg/m^2 s), uniform over the volume, rising at u_g - v_t, shuffled
(SPARTA's habit) before timing; dt = 2 ms, the default wall and collision models.

Gas: an analytic surrogate of the seed riser's k-epsilon solution (fitted to the radial profiles at
mid-height of a converged coupled seed-riser run): u_z = 8.3 (1 - 0.2 x^12), k = 0.095 + 0.41 (x/0.983)^80,
epsilon = 0.21 + 0.6 x^4 + 60 (x/0.983)^60 with x = r/R. Its interaction time min(t_e, t_r) at the
terminal slip (1.69 m/s) is 14 ms on the axis, falls below dt = 2 ms for r/R > 0.92 (as in that run's field)
and is ~0.55 ms in the two wall cells; the move counts ~1.73 sub-steps and ~0.73 new eddies per parcel-step
(a seed-riser run counted 1.57 and 0.65).

``python bench/bench_step.py [--parcels 1e5,1e6,1e7] [--threads 1,2] [--steps 5] [--repeats 2]``;
:func:`measure_full_step` is what ``bench/run.py`` imports.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from foamcouple.backends.numba import move as _move
from foamcouple.collider import Collider
from foamcouple.gas_field import GasField
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.physics.drag import drag_model, terminal_velocity
from foamcouple.scene import Scene
from foamcouple.timers import PhaseTimers
from foamcouple.tracker import Tracker

PARCELS_PER_CELL = 20
CELL_HEIGHT = 0.025  # the seed riser's 5 m / 200 cells
PHASES = ("move", "sort", "collide", "statistics")


def surrogate_gas(mesh: AxisymmetricMesh, gas_density: float, viscosity: float) -> GasField:
    """The seed riser's k-epsilon field as radial profiles, the same at every height (module docstring)."""
    r, _ = mesh.cell_centres_rz()
    x = r / mesh.radius
    u_z = 8.3 * (1.0 - 0.2 * x**12)
    k = 0.095 + 0.41 * (x / 0.983) ** 80
    epsilon = 0.21 + 0.6 * x**4 + 60.0 * (x / 0.983) ** 60
    return GasField(mesh, np.zeros_like(r), u_z, k, epsilon, 0.09 * k**2 / epsilon, gas_density, viscosity)


def build(parcels: int, threads: int, seed: int = 1) -> tuple[Tracker, Collider]:
    """Tracker and collider on the scaled seed riser with ``parcels`` parcels (module docstring)."""
    cells_axial = max(1, round(parcels / (PARCELS_PER_CELL * Scene().geometry.cells_radial)))
    scene = Scene().replace(**{"geometry.cells_axial": cells_axial, "geometry.length": CELL_HEIGHT * cells_axial,
                               "run.threads": threads, "particles.parcels": parcels})
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    gas = surrogate_gas(mesh, scene.gas.density, scene.gas.viscosity)
    tracker = Tracker(scene, gas, inject=False)
    p = scene.particles
    rng = np.random.default_rng(seed)
    radius = (mesh.radius - p.diameter) * np.sqrt(rng.random(parcels))
    phi = rng.uniform(0.0, 2.0 * np.pi, parcels)
    position = np.column_stack((radius * np.cos(phi), radius * np.sin(phi), rng.uniform(0.0, mesh.length, parcels)))
    cell = mesh.locate(radius, position[:, 2])
    v_t = terminal_velocity(drag_model(p.drag), p.diameter, p.density, gas.density, gas.viscosity)
    velocity = 0.1 * rng.standard_normal((parcels, 3))
    velocity[:, 2] += gas.u_z[cell] - v_t
    tracker.add_parcels(position, velocity)
    return tracker, Collider(scene, mesh.ring_volumes())


def _shuffle(tracker: Tracker, seed: int) -> None:
    """Put the parcels in random slot order (SPARTA disorders particles before timing)."""
    c = tracker.cloud
    order = np.random.default_rng(seed).permutation(c.n)
    for name in ("position", "velocity", "omega", "eddy_velocity", "weight", "diameter", "density", "eddy_age",
                 "eddy_lifetime", "cell", "ident"):
        array = getattr(c, name)
        array[: c.n] = array[order]


def measure_full_step(parcels: int, threads: int, *, steps: int = 5, repeats: int = 2, dt: float = 0.002,
                      warmup_steps: int = 2) -> dict:
    """Best of ``repeats`` runs of ``steps`` full steps on a freshly built and shuffled cloud.

    Returns parcel-steps per second for the ``full_step`` and per phase (``move`` with eddy dispersion and
    the PSIC accumulation, ``sort``, ``collide`` (nanbu_babovsky), ``statistics``), the seconds per step
    of each, and the move kernel's sub-steps and new eddies per parcel-step."""
    best: dict | None = None
    for repeat in range(repeats):
        tracker, collider = build(parcels, threads, seed=1 + repeat)
        psic, statistics = tracker.psic_accumulator(), tracker.cell_statistics()
        for _ in range(warmup_steps):  # compile, and relax the eddies drawn at the first sub-step
            tracker.step(dt, psic=psic, statistics=statistics, collide=collider.collide)
        _shuffle(tracker, seed=100 + repeat)
        timers = PhaseTimers()
        resident, done, substeps, eddies = tracker.cloud.resident_count, 0, 0.0, 0.0
        began = time.perf_counter()
        for _ in range(steps):
            done += resident
            counters = tracker.step(dt, psic=psic, statistics=statistics, collide=collider.collide, timers=timers)
            resident -= int(counters[_move.OUTLET_COUNT] + counters[_move.INLET_COUNT])  # no injection
            substeps += counters[_move.SUBSTEPS]
            eddies += counters[_move.EDDIES]
        elapsed = time.perf_counter() - began
        result = {"parcels": parcels, "threads": tracker.threads, "cells": tracker.mesh.n_cells, "steps": steps,
                  "full_step": done / elapsed, "seconds_per_step": elapsed / steps,
                  "substeps_per_parcel_step": substeps / done, "eddies_per_parcel_step": eddies / done}
        for phase in PHASES:
            seconds = timers.seconds.get(phase, 0.0)
            result[phase] = done / seconds if seconds > 0.0 else float("inf")
            result[f"{phase}_seconds_per_step"] = seconds / steps
        if best is None or result["full_step"] > best["full_step"]:
            best = result
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--parcels", default="1e5,1e6,1e7", help="comma-separated parcel counts")
    parser.add_argument("--threads", default="1,2", help="comma-separated thread counts")
    parser.add_argument("--steps", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    print("full step on the scaled seed riser, dt = 2 ms, ~20 parcels per cell [parcel-steps/s]")
    print(f"{'parcels':>8}{'thr':>4}{'full step':>11}" + "".join(f"{p:>11}" for p in PHASES)
          + f"{'sub/step':>9}{'eddy/step':>10}")
    for parcels in (int(float(p)) for p in args.parcels.split(",")):
        for threads in (int(t) for t in args.threads.split(",")):
            r = measure_full_step(parcels, threads, steps=args.steps, repeats=args.repeats)
            print(f"{parcels:>8.0e}{r['threads']:>4}{r['full_step']:>11.3e}"
                  + "".join(f"{r[p]:>11.3e}" for p in PHASES)
                  + f"{r['substeps_per_parcel_step']:>9.2f}{r['eddies_per_parcel_step']:>10.2f}", flush=True)


if __name__ == "__main__":
    main()
