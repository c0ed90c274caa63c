"""Collision-step throughput: parcel-steps per second at 1e6 parcels, ~20 per cell, per scheme.

A benchmark, not a test. ``python bench/bench_collide.py [parcels] [steps]``. The parcels are placed
at random and sorted by cell; alpha = 1 %, nu dt = 0.05 (the seed's dilute regime), elastic rough
spheres (e = 0.94, mu = 0.3). Compilation is excluded (one warm-up step)."""

from __future__ import annotations

import sys
import time

import numpy as np

from foamcouple.backends.numba import thread_count
from foamcouple.backends.numba.collide import collide
from foamcouple.physics import kinetic


def main(parcels: int = 1_000_000, steps: int = 5) -> None:
    rng = np.random.default_rng(1)
    cells_per_side = round((parcels / 20) ** (1 / 3))
    n_cells = cells_per_side**3
    d, T, alpha = 0.406e-3, 0.01, 0.01
    n = kinetic.number_density(alpha, d)
    cell_volume_value = 20.0 / n  # ~20 parcels per cell with weight 1
    dt = 0.05 / kinetic.collision_frequency(n, d, T)
    cell = np.sort(rng.integers(0, n_cells, parcels))
    cell_start = np.searchsorted(cell, np.arange(n_cells + 1)).astype(np.int64)
    volume = np.full(n_cells, cell_volume_value * parcels / (20.0 * n_cells))
    print(f"{parcels} parcels, {n_cells} cells ({parcels / n_cells:.1f} per cell), {thread_count()} threads")
    for scheme in ("nanbu_babovsky", "babovsky_pairs", "ntc"):
        velocity = rng.standard_normal((parcels, 3)) * np.sqrt(T)
        omega = np.zeros((parcels, 3))
        diameter = np.full(parcels, d)
        density = np.full(parcels, 1038.0)
        weight = np.ones(parcels)
        args = (scheme, velocity, omega, diameter, density, weight, cell_start, volume, dt)
        collide(*args, restitution=0.94, friction=0.3, seed=1, step=0)  # compile / warm up
        start = time.perf_counter()
        accepted = 0
        for step in range(1, steps + 1):
            accepted += collide(*args, restitution=0.94, friction=0.3, seed=1, step=step).accepted
        elapsed = time.perf_counter() - start
        print(f"{scheme:>16}: {parcels * steps / elapsed:.3e} parcel-steps/s ({elapsed / steps * 1e3:.1f} ms/step, "
              f"{accepted / steps:.0f} accepted/step)")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:3]))
