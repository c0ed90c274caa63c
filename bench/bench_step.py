"""Full particle step throughput per phase, in parcel-steps per second (a benchmark, not a test).

The step ``foamcouple run`` takes with the scene's default models — move + ``langevin`` dispersion + PSIC
accumulation + statistics + sort + ``babovsky_pairs`` collisions — on the shared problem (``bench/problem.py``:
the seed riser made taller with the parcel count, ~20 parcels per cell, the surrogate of its k-epsilon field),
timed per phase by the run's PhaseTimers (``bench/measure.py``).

``python bench/bench_step.py [--parcels 1e5,1e6,1e7] [--threads 1,2] [--steps 5] [--repeats 2]``
"""

from __future__ import annotations

import argparse

from measure import PHASES, measure_full_step


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--parcels", default="1e5,1e6,1e7", help="comma-separated parcel counts")
    parser.add_argument("--threads", default="1,2", help="comma-separated thread counts")
    parser.add_argument("--steps", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    print("full step on the scaled seed riser, dt = 2 ms, ~20 parcels per cell [parcel-steps/s; CPU: per process"
          " CPU second]")
    print(f"{'parcels':>8}{'thr':>4}{'full step':>11}" + "".join(f"{p:>11}" for p in PHASES)
          + f"{'sub/step':>9}{'full, CPU':>11}")
    for parcels in (int(float(p)) for p in args.parcels.split(",")):
        for threads in (int(t) for t in args.threads.split(",")):
            r = measure_full_step(parcels, threads, steps=args.steps, repeats=args.repeats)
            print(f"{parcels:>8.0e}{r['threads']:>4}{r['full_step']:>11.3e}"
                  + "".join(f"{r.get(p, float('nan')):>11.3e}" for p in PHASES)
                  + f"{r['substeps_per_parcel_step']:>9.2f}{r['step_cpu']:>11.3e}", flush=True)


if __name__ == "__main__":
    main()
