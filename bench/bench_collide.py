"""Collision-step throughput: parcel-steps per second at 1e6 parcels, ~20 per cell, per scheme (issue 4); and the
collide kernel's budget (issue 30 item 4): ns per parcel-step with nothing accepted, ns per accepted collision.

A benchmark, not a test. The shared problem (``bench/problem.py``: the scaled seed riser, the seed's
particles with a 0.1 m/s spread, the scene's collision model), timed through ``Tracker.step`` and its
PhaseTimers (``bench/measure.py``): the ``collide`` phase of the full step with each scheme.

``python bench/bench_collide.py [parcels] [steps] [threads]``

**The budget** (``budget`` as the first argument): ``collide_cells`` alone (no Tracker, no Python side but its
own), 1 thread, CPU time (``time.process_time``), on a state like the box's at SPARTA's 1e5 (``bench/box_problem.py``):
22^3 cells of 2 mm, 106 480 parcels placed uniformly (so Poisson counts, mean 10), sorted by cell, Maxwellian
velocities of sqrt(T) = 0.1 m/s, spins of I<w^2>/(3m) = T, 1 mm spheres, equal weights. Cases (``babovsky_pairs``):

- ``none``: Δt such that no pair is accepted (the box's Δt × 1e-9): the per-cell work (bounds, shuffle, tests);
- ``smooth``: elastic smooth spheres, Δt for 0.070 accepted pairs per parcel-step (the box's ν·Δt = 0.14);
- ``spin``: e = 0.9, μ = 0.3 (sticking and sliding, the spins turned), the same Δt.

All cases run with ``max_probability = 1`` (``--max-probability``) so that (almost) every cell takes one sub-cycle
in every case; the cost of an accepted collision is then (t_case − t_none) / accepted, per round of the interleaved
samples, median over rounds. ``--indexed``: the cells' members a random permutation of the slots, as between the
box's sorts (each parcel's loads miss the caches). Each sample restores the start state (outside the
timed region) and times ``calls`` calls with steps 0..calls−1, so every sample does the same work.

With ``--ref PATH`` (repeatable) the module at PATH (e.g. ``git show main:foamcouple/backends/numba/collide.py >
/tmp/ref.py``) is timed too, interleaved sample by sample with the current one in the same process, and the results
are compared bit for bit (velocities, spins, per-cell counters, signs of zeros included).

``python bench/bench_collide.py budget [--ref PATH]... [--samples 15] [--calls 5] [--cases none,smooth,spin]
[--cells 22] [--max-probability 1] [--indexed] [--scheme babovsky_pairs]``
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import sys
import time
from statistics import median

import numba
import numpy as np
from measure import measure_collide
from numba.core.caching import NullCache
from problem import SCHEMES

from foamcouple.backends.numba import collide as current
from foamcouple.physics.collision import COLLISION_SCHEMES


def main(parcels: int = 1_000_000, steps: int = 5, threads: int = 1) -> None:
    print(f"collision step, {parcels:.0e} parcels, ~20 per cell, dt = 2 ms, {threads} thread(s)")
    for scheme in SCHEMES:
        r = measure_collide(scheme, parcels, threads, steps=steps)
        print(f"{scheme:>16}: {r['collide']:.3e} parcel-steps/s ({r['collide_seconds_per_step'] * 1e3:.1f} ms/step, "
              f"{r['accepted_per_parcel_step']:.3f} accepted per parcel-step)", flush=True)


# --- the budget (issue 30 item 4) -------------------------------------------------------------------------------
CELLS_PER_SIDE, PARCELS_PER_CELL, CELL_SIDE = 22, 10, 0.002
DIAMETER, DENSITY, T = 1e-3, 2500.0, 0.01
ACCEPTED_PER_PARCEL_STEP = 0.070
CASES = {"none": (1.0, 0.0, 1e-9), "smooth": (1.0, 0.0, 1.0), "spin": (0.9, 0.3, 1.0)}  # e, mu, dt factor


def load(path, k=0):
    """The collide module at ``path`` under its own name, its kernels compiled in memory (not cached: a file's cache
    is keyed by its path, and a reference module's file is rewritten between runs)."""
    name = f"collide_ref{k}"
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    for value in vars(module).values():
        if isinstance(value, numba.core.dispatcher.Dispatcher) and value.py_func.__module__ == name:
            value._cache = NullCache()
    return module


def state(seed=1, cells_per_side=CELLS_PER_SIDE):
    rng = np.random.default_rng(seed)
    n_cells = cells_per_side**3
    n = PARCELS_PER_CELL * n_cells
    cell = np.sort(rng.integers(0, n_cells, n))
    cell_start = np.zeros(n_cells + 1, dtype=np.int64)
    np.cumsum(np.bincount(cell, minlength=n_cells), out=cell_start[1:])
    velocity = rng.standard_normal((n, 3)) * math.sqrt(T)
    velocity -= velocity.mean(axis=0)
    omega = rng.standard_normal((n, 3)) * math.sqrt(10.0 * T) / DIAMETER
    return dict(perm=np.zeros(n, dtype=np.int64), old=np.zeros((n, 6)), per_cell=np.zeros((n_cells, 9)),
                velocity=velocity, omega=omega, diameter=np.full(n, DIAMETER), density=np.full(n, DENSITY),
                weight=np.ones(n), cell_start=cell_start, members=np.arange(n, dtype=np.int64),
                cell_volume=np.full(n_cells, CELL_SIDE**3), g0_cell=np.ones(n_cells))


def run(module, s, v0, w0, case, dt, calls, scheme, max_probability=1.0, members=None):
    """Restore, then time ``calls`` calls; (CPU seconds, accepted, sub-cycles, per_cell of the last call)."""
    restitution, friction, factor = CASES[case]
    perm, old, per_cell = s["perm"], s["old"], s["per_cell"]  # one workspace, as the collider keeps (first touch)
    np.copyto(s["velocity"], v0)
    np.copyto(s["omega"], w0)
    accepted = sub = 0.0
    t0 = time.process_time()
    for step in range(calls):
        per_cell[:] = 0.0
        totals, _ = module.collide_cells(
            scheme, s["velocity"], s["omega"], s["diameter"], s["density"], s["weight"], s["cell_start"],
            s["members"] if members is None else members, s["cell_volume"], s["g0_cell"], dt * factor, restitution,
            friction, max_probability, 1000, 7, step, perm, old, per_cell)
        accepted += totals[1]
        sub += totals[4]
    return time.process_time() - t0, accepted, sub, per_cell.copy()


def budget(argv=None):
    """The budget (module docstring)."""
    parser = argparse.ArgumentParser(prog="bench_collide.py budget")
    parser.add_argument("--ref", action="append", default=[],
                        help="a module to time beside the current one (repeatable)")
    parser.add_argument("--samples", type=int, default=15)
    parser.add_argument("--calls", type=int, default=5)
    parser.add_argument("--scheme", default="babovsky_pairs")
    parser.add_argument("--cases", default="none,smooth,spin")
    parser.add_argument("--max-probability", type=float, default=1.0,
                        help="collisions.max_probability (the box's 0.5 sub-cycles some cells)")
    parser.add_argument("--indexed", action="store_true",
                        help="members a random permutation (between the box's sorts parcels are read through an index)")
    parser.add_argument("--cells", type=int, default=CELLS_PER_SIDE, help="cells per side (22: SPARTA's 1e5)")
    args = parser.parse_args(argv)
    numba.set_num_threads(1)
    scheme = COLLISION_SCHEMES.pick(args.scheme).code
    s = state(cells_per_side=args.cells)
    v0, w0 = s["velocity"].copy(), s["omega"].copy()
    n = v0.shape[0]
    members = np.random.default_rng(2).permutation(n).astype(np.int64) if args.indexed else None
    modules = {("ref" if k == 0 else f"ref{k}"): load(path, k) for k, path in enumerate(args.ref)}
    modules["new"] = current
    # calibrate dt on the current module: accepted pairs per parcel-step ∝ dt while p << 1
    dt = 1e-3
    for _ in range(3):
        _, acc, _, _ = run(current, s, v0, w0, "smooth", dt, 1, scheme)
        dt *= ACCEPTED_PER_PARCEL_STEP / (acc / n)
    cases = args.cases.split(",")
    times = {(m, c): [] for m in modules for c in cases}
    info = {}
    for name, module in modules.items():  # compile, and compare bits
        for case in cases:
            _, acc, sub, per_cell = run(module, s, v0, w0, case, dt, args.calls, scheme, args.max_probability, members)
            info[name, case] = (acc, sub, s["velocity"].copy(), s["omega"].copy(), per_cell)
    for _ in range(args.samples):
        for case in cases:
            for name, module in modules.items():
                seconds, *_ = run(module, s, v0, w0, case, dt, args.calls, scheme, args.max_probability, members)
                times[name, case].append(seconds)
    steps = n * args.calls
    print(f"{args.scheme}, {n} parcels in {args.cells}^3 cells, dt = {dt:.4g} s, 1 thread, CPU time, "
          f"median of {args.samples} samples of {args.calls} calls (min in brackets)")
    for name in modules:
        for case in cases:
            t = median(times[name, case])
            acc, sub, *_ = info[name, case]
            line = (f"  {name:>5} {case:>6}: {t / steps * 1e9:6.2f} ns per parcel-step "
                    f"[{min(times[name, case]) / steps * 1e9:6.2f}], {acc / steps:.4f} accepted per parcel-step, "
                    f"{sub / (args.calls * np.count_nonzero(np.diff(s['cell_start']) >= 2)):.3f} sub-cycles per cell")
            if "none" in cases and case != "none" and acc > 0:
                # per round (the cases of one module run back to back): less exposed to a slow spell than medians
                per_round = [(a - b) / acc * 1e9 for a, b in zip(times[name, case], times[name, "none"])]
                line += f", {median(per_round):6.1f} ns per accepted collision"
            print(line)
    for name in modules:
        if name == "new":
            continue
        for case in cases:
            a, b = info[name, case], info["new", case]
            same = all(np.array_equal(x, y) and np.array_equal(np.signbit(x), np.signbit(y))
                       for x, y in zip(a[2:], b[2:]))
            print(f"  {case}: bit-identical to {name}: {same}")


if __name__ == "__main__":
    if sys.argv[1:2] == ["budget"]:
        budget(sys.argv[2:])
    else:
        main(*(int(float(a)) for a in sys.argv[1:4]))
