"""Parcel-steps per second of the move kernel at 1e6 parcels (a benchmark, not a test; issue 3).

The shared problem (``bench/problem.py``: the seed riser made taller with the parcel count, ~20 parcels per
cell, the surrogate of its k-epsilon field, whose interaction time falls below dt near the wall so the move
sub-steps there), timed through ``Tracker.step`` and its PhaseTimers (``bench/measure.py``). Prints the
``move`` phase without dispersion, with each dispersion model (``eddy``; ``langevin``, the scene's default),
and with the PSIC accumulation on.

``python bench/bench_move.py [--parcels 1000000] [--steps 5] [--threads 1]``
"""

from __future__ import annotations

import argparse

from measure import measure_move


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--parcels", type=int, default=1_000_000)
    parser.add_argument("--steps", type=int, default=5)
    parser.add_argument("--threads", type=int, default=1)
    args = parser.parse_args()
    print(f"move kernel, {args.parcels:.0e} parcels, dt = 2 ms, {args.threads} thread(s), scaled seed riser")
    print(f"{'case':<38}{'parcel-steps/s':>16}{'sub-steps/step':>16}")
    for label, dispersion, psic in (("no dispersion", "off", False), ("eddy dispersion", "eddy", False),
                                    ("eddy dispersion + PSIC accumulate", "eddy", True),
                                    ("langevin dispersion", "langevin", False),
                                    ("langevin dispersion + PSIC accumulate", "langevin", True)):
        r = measure_move(args.parcels, args.threads, dispersion=dispersion, psic=psic, steps=args.steps)
        print(f"{label:<38}{r['move']:>16.3e}{r['substeps_per_parcel_step']:>16.2f}", flush=True)


if __name__ == "__main__":
    main()
