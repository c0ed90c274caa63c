"""Collision-step throughput: parcel-steps per second at 1e6 parcels, ~20 per cell, per scheme (issue 4).

A benchmark, not a test. The shared problem (``bench/problem.py``: the scaled seed riser, the seed's
particles with a 0.1 m/s spread, the scene's collision model), timed through ``Tracker.step`` and its
PhaseTimers (``bench/measure.py``): the ``collide`` phase of the full step with each scheme.

``python bench/bench_collide.py [parcels] [steps] [threads]``
"""

from __future__ import annotations

import sys

from measure import measure_collide
from problem import SCHEMES


def main(parcels: int = 1_000_000, steps: int = 5, threads: int = 1) -> None:
    print(f"collision step, {parcels:.0e} parcels, ~20 per cell, dt = 2 ms, {threads} thread(s)")
    for scheme in SCHEMES:
        r = measure_collide(scheme, parcels, threads, steps=steps)
        print(f"{scheme:>16}: {r['collide']:.3e} parcel-steps/s ({r['collide_seconds_per_step'] * 1e3:.1f} ms/step, "
              f"{r['accepted_per_parcel_step']:.3f} accepted per parcel-step)", flush=True)


if __name__ == "__main__":
    main(*(int(float(a)) for a in sys.argv[1:4]))
