"""Parcel-steps per second of the move kernel (a benchmark, not a test).

Seed-riser mesh (20 x 200, graded), a core–annulus gas field whose eddy interaction time falls below
dt near the wall (sub-steps there, as in DESIGN §4), 1e6 parcels spread uniformly in the riser and
shuffled (not sorted by cell) before timing. Prints figures with and without dispersion and with the
PSIC accumulation on. Size knob: ``--parcels``; ``--threads`` for the threaded kernel.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from foamcouple.backends.numba import move as _move
from foamcouple.gas_field import GasField
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.scene import Scene
from foamcouple.tracker import Tracker


def build(parcels: int, dispersion: str, threads: int) -> Tracker:
    scene = Scene().replace(**{"dispersion.model": dispersion, "run.threads": threads, "particles.parcels": parcels})
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    r, _ = mesh.cell_centres_rz()
    x = r / mesh.radius
    u_z = 9.0 * (1 - x**8) + 0.3
    k = 0.1 + 1.5 * x**10
    eps = 0.6 + 300.0 * x**14
    gas = GasField(mesh, np.zeros_like(r), u_z, k, eps, 0.09 * k**2 / eps, 1.2, 1.8e-5)
    tracker = Tracker(scene, gas, inject=False)
    rng = np.random.default_rng(1)
    rad = (mesh.radius - scene.particles.diameter) * np.sqrt(rng.random(parcels))
    phi = rng.uniform(0, 2 * np.pi, parcels)
    position = np.column_stack((rad * np.cos(phi), rad * np.sin(phi), rng.uniform(0, mesh.length, parcels)))
    velocity = np.column_stack((np.zeros(parcels), np.zeros(parcels), np.full(parcels, 2.0)))
    tracker.add_parcels(position, velocity)
    return tracker


def bench(parcels: int, dispersion: str, threads: int, steps: int, psic: bool) -> tuple[float, float]:
    tracker = build(parcels, dispersion, threads)
    accumulator = tracker.psic_accumulator() if psic else None
    tracker.move(1e-6, accumulator)  # compile / warm caches
    elapsed, done, substeps = 0.0, 0, 0.0
    for _ in range(steps):
        n = tracker.cloud.resident_count
        start = time.perf_counter()
        counters = tracker.move(0.002, accumulator)
        elapsed += time.perf_counter() - start
        done += n
        substeps += counters[_move.SUBSTEPS]
    return done / elapsed, substeps / done


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--parcels", type=int, default=1_000_000)
    parser.add_argument("--steps", type=int, default=5)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    print(f"move kernel, {args.parcels:.0e} parcels, dt = 2 ms, {args.threads} thread(s), seed-riser mesh 20x200")
    print(f"{'case':<34}{'parcel-steps/s':>16}{'sub-steps/step':>16}")
    for label, dispersion, psic in (("no dispersion", "off", False), ("eddy dispersion", "eddy", False),
                                    ("eddy dispersion + PSIC accumulate", "eddy", True)):
        rate, sub = bench(args.parcels, dispersion, args.threads, args.steps, psic)
        print(f"{label:<34}{rate:>16.3e}{sub:>16.2f}")


if __name__ == "__main__":
    main()
