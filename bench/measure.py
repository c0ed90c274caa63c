"""How every benchmark is timed: ``Tracker.step`` on the shared problem (``bench/problem.py``), each phase
timed by :class:`foamcouple.timers.PhaseTimers` — the timers whose table ``foamcouple run`` prints.

One timed loop, :func:`measure_steps`; the named measurements are its settings:

- :func:`measure_full_step` — the step ``foamcouple run`` takes with the scene's default models: move +
  ``langevin`` dispersion (DISPERSION) + PSIC accumulation + cell statistics + sort + ``babovsky_pairs``
  collisions (FULL_STEP_SCHEME);
- :func:`measure_move` — the same step without collisions or statistics (dispersion model and PSIC as asked):
  its ``move`` phase;
- :func:`measure_collide` — the full step with another collision scheme: its ``collide`` phase;
- :func:`measure_thread_pairs` — the full step on 1 and on more threads, measured in interleaved pairs so that
  a slow spell of a shared machine falls on both members of a pair: the speed-up is the median of the pairs'.

Protocol: build, shuffle (SPARTA disorders particles before timing), ``warmup_steps`` untimed steps (compile,
sort from the shuffled order, let the eddies drawn at the first sub-step expire), keep the state, then time.
Nothing is injected, so parcels leave at the outlet (~0.5 cell heights per step): when a tenth of them has
left, the kept state is restored, so every timed step sees ~20 parcels per cell. Rates are parcel-steps per
second: resident parcels at the start of each step, summed, over the seconds spent — wall seconds, and beside
them process CPU seconds (every thread of the process: what the step costs the machine, the basis SPARTA
reports).
"""

from __future__ import annotations

import gc
import math
import time
from statistics import median

from problem import DISPERSION, DT, FULL_STEP_SCHEME, build, shuffle

from foamcouple.backends.numba import move as _move
from foamcouple.timers import PhaseTimers

TARGET_PARCEL_STEPS = 10_000_000  # per measurement: steps = clamp(target / parcels, min_steps, max_steps)
PHASES = ("move", "sort", "collide")  # the cell statistics are integrated in the move
RESTORE_BELOW = 0.9  # restore the kept state once fewer than this fraction of the parcels is resident


def steps_for(parcels: int, *, min_steps: int = 3, max_steps: int = 100) -> int:
    """Timed steps for a measurement at ``parcels``: ~TARGET_PARCEL_STEPS parcel-steps, clamped."""
    return int(min(max_steps, max(min_steps, TARGET_PARCEL_STEPS // max(parcels, 1))))


def measure_steps(parcels: int, threads: int = 1, *, steps: int | None = None, dispersion: str = DISPERSION,
                  psic: bool = True, statistics: bool = True, scheme: str | None = FULL_STEP_SCHEME,
                  repeats: int = 1, warmup_steps: int = 2, seed: int = 1) -> dict:
    """Best of ``repeats`` runs of ``steps`` timed ``Tracker.step`` calls (module docstring).

    ``scheme=None``: no collisions (the cloud is still sorted every ``particles.sort_interval`` steps).
    Returns ``parcels``, ``threads``, ``cells``, ``steps``; ``step`` (parcel-steps/s of the whole step) and
    ``seconds_per_step``, ``step_cpu`` and ``cpu_seconds_per_step`` (the same in process CPU time); per phase of
    PHASES that ran, its parcel-steps/s, ``<phase>_seconds_per_step`` and in CPU time ``<phase>_cpu`` and
    ``<phase>_cpu_seconds_per_step``;
    the move kernel's ``substeps_per_parcel_step`` and ``eddies_per_parcel_step``; with collisions
    ``accepted_per_parcel_step``."""
    steps = steps or steps_for(parcels)
    tracker, collider = build(parcels, threads, dispersion=dispersion, scheme=scheme or FULL_STEP_SCHEME, seed=seed)
    step_arguments = {"psic": tracker.psic_accumulator() if psic else None,
                      "statistics": tracker.cell_statistics() if statistics else None,
                      "collide": collider.collide if scheme else None}
    shuffle(tracker, seed=100 + seed)
    for _ in range(warmup_steps):
        tracker.step(DT, **step_arguments)
    kept, kept_count = tracker.state(), tracker.cloud.resident_count
    best: dict | None = None
    for _ in range(repeats):
        collider.reset_counters()
        timers = PhaseTimers()
        done, elapsed, elapsed_cpu, substeps, eddies = 0, 0.0, 0.0, 0.0, 0.0
        for _ in range(steps):
            resident = tracker.cloud.resident_count
            if resident < RESTORE_BELOW * kept_count:
                tracker.restore(kept)
                resident = tracker.cloud.resident_count
            began, began_cpu = time.perf_counter(), time.process_time()
            counters = tracker.step(DT, timers=timers, **step_arguments)
            elapsed += time.perf_counter() - began
            elapsed_cpu += time.process_time() - began_cpu
            done += resident
            substeps += counters[_move.SUBSTEPS]
            eddies += counters[_move.EDDIES]
        result = {"parcels": parcels, "threads": tracker.threads, "cells": tracker.mesh.n_cells, "steps": steps,
                  "step": done / elapsed, "seconds_per_step": elapsed / steps,
                  "step_cpu": done / elapsed_cpu, "cpu_seconds_per_step": elapsed_cpu / steps,
                  "substeps_per_parcel_step": substeps / done, "eddies_per_parcel_step": eddies / done}
        for phase in PHASES:
            seconds = timers.seconds.get(phase, 0.0)
            if seconds > 0.0:
                result[phase] = done / seconds
                result[f"{phase}_seconds_per_step"] = seconds / steps
                cpu_seconds = timers.cpu_seconds[phase]
                result[f"{phase}_cpu"] = done / cpu_seconds if cpu_seconds > 0.0 else math.inf
                result[f"{phase}_cpu_seconds_per_step"] = cpu_seconds / steps
        if scheme:
            result["accepted_per_parcel_step"] = collider.totals.accepted / done
        if best is None or result["step"] > best["step"]:
            best = result
    del tracker, collider, kept, step_arguments
    gc.collect()
    # what outlives a measurement (Numba's compiled kernels and their type machinery) is not garbage: frozen, the
    # next measurement's collection does not scan it again (~0.1 s each, a third of a --quick measurement)
    gc.freeze()
    return best


def measure_full_step(parcels: int, threads: int = 1, **options) -> dict:
    """The step ``foamcouple run`` takes (module docstring); ``full_step`` is its parcel-steps/s."""
    result = measure_steps(parcels, threads, **options)
    result["full_step"] = result["step"]
    return result


def measure_move(parcels: int, threads: int = 1, *, dispersion: str = DISPERSION, psic: bool = False,
                 **options) -> dict:
    """The step without collisions or statistics: its ``move`` phase is drag + gravity + walls
    [+ ``dispersion`` (``off``: none)] [+ PSIC accumulation]."""
    return measure_steps(parcels, threads, dispersion=dispersion, psic=psic, statistics=False, scheme=None,
                         **options)


def measure_collide(scheme: str, parcels: int, threads: int = 1, **options) -> dict:
    """The full step with ``scheme`` collisions: its ``collide`` phase is the DSMC collision step."""
    return measure_steps(parcels, threads, scheme=scheme, **options)


def measure_thread_pairs(parcels: int, pairs: int, threads: int = 2, **options) -> dict:
    """``pairs`` interleaved (1-thread, ``threads``-thread) full-step measurements (module docstring).

    Returns ``pairs``, the per-pair rates (``one_thread``, ``threaded``: parcel-steps/s, wall) and ratios
    (``speedups``), their medians ``full_step_1thread``, ``full_step_threaded`` and ``speedup``, and the ratios'
    ``speedup_spread`` [min, max]."""
    one, threaded = [], []
    for _ in range(pairs):
        one.append(measure_full_step(parcels, 1, **options)["full_step"])
        threaded.append(measure_full_step(parcels, threads, **options)["full_step"])
    speedups = [t / o for o, t in zip(one, threaded)]
    return {"pairs": pairs, "threads": threads, "one_thread": one, "threaded": threaded, "speedups": speedups,
            "full_step_1thread": median(one), "full_step_threaded": median(threaded),
            "speedup": median(speedups), "speedup_spread": [min(speedups), max(speedups)]}
