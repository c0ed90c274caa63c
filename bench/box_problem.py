"""The periodic DSMC box matched to SPARTA's bench ``in.collide``, and its timing (issue 13).

SPARTA's ``bench/in.collide`` (elastic hard spheres in a periodic box, 10 particles per cell, ν·Δt = 0.14,
so 0.070 collisions per particle-step, statistics every 10th step) is the reference DSMC code's own measure
of a collision step. The same problem on foamcouple's ``box`` scene (``foamcouple.box.simulate_box``, which
times its phases move, sort, collide and statistics with :class:`foamcouple.timers.PhaseTimers`):

- the built-in ``box`` scene with elastic smooth spheres (``collisions.restitution = 1``, ``friction = 0``)
  and no dense-gas factor (``collisions.g0 = "none"``: SPARTA's dilute gas);
- ``box.cells = n`` per side, PARCELS_PER_CELL = 10 parcels per cell: CELLS gives n = 22 (106 480 parcels,
  SPARTA's 1e5) and n = 46 (973 360 parcels, its 1e6); the cell side stays the built-in box's 2 mm
  (``box.length = n * 2 mm``), so the number density, ν and Δt are the same at both sizes;
- Δt = NU_DT / ν with ν = n σ <g> (:func:`foamcouple.physics.kinetic.collision_frequency`, as the box computes
  it, at the scene's temperature (Txx + Tyy + Tzz)/3): each parcel collides ν·Δt = 0.14 times per step, so
  ν·Δt/2 = 0.070 binary collisions per parcel-step;
- ``box.output_interval = 10`` (the moments every 10th step, as SPARTA's bench computes its statistics);
- ``particles.sort_interval = SORT_INTERVAL = 10``: the parcels are moved into cell order every 10th step and only
  indexed by cell between (``Cloud.index``), as SPARTA sorts every step and reorders its particles in memory
  with ``reorder 10`` (measured here at 1e5: sort 41 -> 9 ns and collide 61 -> 74 ns per parcel-step against a
  sort every step, the collide reading parcels spread out in memory; 10 is the best of 2, 4, 10, 100);
- steps for ~1e7 parcel-steps per measurement (``measure.steps_for``), at least 10, a multiple of the output
  interval: 100 steps at 1e5 parcels, 10 at 1e6;
- an untimed warm-up (a WARMUP_CELLS box, the same scheme and threads: compiles, or loads from Numba's
  cache, every kernel the timed run calls).

Figures: per phase, nanoseconds per parcel-step in CPU time (every thread of the process, the basis of the
ratios to SPARTA) and wall time, and parcel-steps per second of the four phases together. SPARTA itself is
measured in the same window, interleaved with this box (``bench/peers.py``, ``bench/peer_sparta.py``).
"""

from __future__ import annotations

import math

from measure import steps_for

from foamcouple.box import simulate_box
from foamcouple.physics import kinetic
from foamcouple.scene import Scene, load_scene

PARCELS_PER_CELL = 10
NU_DT = 0.14  # collisions per parcel per step
OUTPUT_INTERVAL = 10  # steps between the box's statistics
SORT_INTERVAL = 10  # steps between sorts in memory (indexed by cell between): SPARTA's reorder 10
CELL_SIDE = 0.002  # m, the built-in box's 20 mm / 10 cells
#: cells per side of the two measured boxes, named after SPARTA's sizes (n^3 * 10 parcels)
CELLS = {"1e5": 22, "1e6": 46}
QUICK_CELLS = {"1e5": 6, "1e6": 8}  # --quick: 2 160 and 5 120 parcels ...
QUICK_STEPS = 10  # ... for one output interval (~1 500 and ~3 600 collisions: the rate checked within 11 % and 7 %)
WARMUP_CELLS, WARMUP_STEPS = 2, 2
PHASES = ("move", "sort", "collide", "statistics")


def box_scene(cells: int, scheme: str, threads: int = 1, steps: int | None = None) -> Scene:
    """The built-in box matched to ``in.collide`` with ``cells`` per side (module docstring); ``steps`` steps
    (default :func:`box_steps`)."""
    parcels = PARCELS_PER_CELL * cells**3
    scene = load_scene("box").replace(**{
        "box.cells": cells, "box.length": CELL_SIDE * cells, "particles.parcels": parcels,
        "collisions.scheme": scheme, "collisions.restitution": 1.0, "collisions.friction": 0.0,
        "collisions.g0": "none", "box.output_interval": OUTPUT_INTERVAL, "run.threads": threads,
        "particles.sort_interval": SORT_INTERVAL,
    })
    box, diameter = scene.box, scene.particles.diameter
    temperature = (box.Txx + box.Tyy + box.Tzz) / 3.0
    nu = kinetic.collision_frequency(kinetic.number_density(box.volume_fraction, diameter), diameter, temperature)
    dt = NU_DT / nu
    steps = steps or box_steps(parcels)
    return scene.replace(**{"particles.dt": dt, "box.end_time": steps * dt})


def box_steps(parcels: int) -> int:
    """~1e7 parcel-steps, at least 10 steps, rounded up to whole output intervals."""
    steps = steps_for(parcels, min_steps=10, max_steps=10_000)
    return OUTPUT_INTERVAL * math.ceil(steps / OUTPUT_INTERVAL)


def measure_box(cells: int, scheme: str, threads: int = 1, *, steps: int | None = None) -> dict:
    """One warmed-up, timed box run (module docstring).

    Returns ``cells``, ``parcels``, ``steps``, ``threads``, ``dt``, ``nu_dt`` (the box's, at its sampled initial
    temperature), ``collisions_per_parcel_step`` (binary collisions between parcels, a one-sided Nanbu update
    counting 1/2) beside ``expected_collisions_per_parcel_step`` = ``nu_dt`` / 2 and the box's
    ``collision_rate_tolerance``; ``ns_wall`` and ``rate_wall`` (ns per parcel-step by phase, parcel-steps/s of
    the phases together); ``ns_cpu`` and ``rate_cpu`` the same in process CPU time, None when
    ``simulate_box`` gives no ``cpu_time_phases``; ``rate`` is ``rate_cpu`` where measured, else ``rate_wall``,
    and ``time_basis`` says which."""
    simulate_box(box_scene(WARMUP_CELLS, scheme, threads, WARMUP_STEPS))
    summary = simulate_box(box_scene(cells, scheme, threads, steps)).summary
    parcel_steps = summary["parcels"] * summary["steps"]
    ns_wall, rate_wall = _per_parcel_step(summary["wall_time_phases"], parcel_steps)
    cpu_phases = summary.get("cpu_time_phases")
    ns_cpu, rate_cpu = _per_parcel_step(cpu_phases, parcel_steps) if cpu_phases else (None, None)
    return {"cells": cells, "parcels": summary["parcels"], "steps": summary["steps"], "threads": summary["threads"],
            "scheme": scheme, "dt": summary["dt"], "nu_dt": summary["nu_dt"],
            "collisions_per_parcel_step": summary["parcel_collisions"] / parcel_steps,
            "expected_collisions_per_parcel_step": summary["nu_dt"] / 2.0,
            "collision_rate_tolerance": summary["collision_rate_tolerance"],
            "ns_wall": ns_wall, "rate_wall": rate_wall, "ns_cpu": ns_cpu, "rate_cpu": rate_cpu,
            "rate": rate_cpu if rate_cpu else rate_wall, "time_basis": "cpu" if rate_cpu else "wall"}


def _per_parcel_step(seconds: dict[str, float], parcel_steps: int) -> tuple[dict[str, float], float]:
    """(ns per parcel-step of each of PHASES, parcel-steps per second of their sum)."""
    total = sum(seconds.get(phase, 0.0) for phase in PHASES)
    return {phase: 1e9 * seconds.get(phase, 0.0) / parcel_steps for phase in PHASES}, parcel_steps / total
