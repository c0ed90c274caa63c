"""``make bench``: our kernels per phase, the O(N) check, memory, the peer (DPMFoam) and the bandwidth limit.

A benchmark, not a test (STYLE point 10): it prints a table and writes ``bench/results.json``; nothing here
asserts on speed. Sections (each skipped with its reason when a piece is missing):

1. **kernels** — per size (default 1e4, 1e5, 1e6, 1e7 parcels, ~20 per cell) and thread count (1, 2), on the
   seed riser scaled so its cells keep the seed's size (20·s × 200·s cells, diameter 0.28·s, length 5·s), a
   core–annulus gas field (as ``bench/bench_move.py``), parcels uniform in the volume with a 0.1 m/s spread on
   a 2 m/s upflow, sorted by cell once before timing, Δt = 2 ms. Phases, in parcel-steps/s:
   ``move_drag`` (drag + gravity + walls), ``move_eddy`` (+ eddy dispersion), ``move_eddy_psic`` (+ PSIC
   accumulation), ``sort``, ``collide_<scheme>`` for each scheme, and ``full_step`` (move + eddy + PSIC +
   sort + ``nanbu_babovsky``, through ``Tracker.step`` and its PhaseTimers — the timers ``foamcouple run``
   prints). Functions: :func:`measure_move`, :func:`measure_collide`, :func:`measure_full_step`.
2. **O(N)** — cost per parcel-step of the full step at 1e7 parcels over that at 1e5 (1 thread).
3. **memory** — ``Cloud.BYTES_PER_PARCEL`` and the peak RSS of the kernel sections (getrusage).
4. **peer** — ``bench/peer_dpmfoam.py``: DPMFoam's particle part without and with DEM pair collisions; our
   figures at the same parcel and cell counts (1 thread, as DPMFoam runs serially) give the ratios.
5. **limit** — ``bench/stream.py`` bandwidth (numba triad, STREAM convention) and the move kernel's bytes
   per parcel-step (every state array read, the updated ones written: :func:`move_bytes_per_parcel_step`);
   ``move_bandwidth_fraction`` = move_drag rate × bytes ÷ bandwidth (1 thread, 1e6 or the largest size).

Options: ``--sizes 1e4,1e5``, ``--threads 1,2``, ``--quick`` (1e4 and 3e4, few steps, small STREAM arrays,
small peer), ``--no-peer``, ``--no-stream``, ``--output PATH``.
"""

from __future__ import annotations

import argparse
import datetime
import gc
import json
import math
import os
import platform
import resource
import sys
import time
from pathlib import Path

import numpy as np

BENCH_DIR = Path(__file__).resolve().parent
if str(BENCH_DIR) not in sys.path:
    sys.path.insert(0, str(BENCH_DIR))

DEFAULT_SIZES = (10_000, 100_000, 1_000_000, 10_000_000)
QUICK_SIZES = (10_000, 30_000)
PARCELS_PER_CELL = 20.0
SCHEMES = ("nanbu_babovsky", "babovsky_pairs", "ntc")
FULL_STEP_SCHEME = "nanbu_babovsky"
VELOCITY_SPREAD = 0.1  # m/s, the granular fluctuation given to every parcel (so collisions happen)
TARGET_PARCEL_STEPS = 3_000_000  # per measurement: steps = clamp(target / parcels, min_steps, max_steps)


# --- what a missing piece looks like ------------------------------------------------------------------
class Skipped(Exception):
    """A section cannot run (a kernel module or OpenFOAM is missing); the message says why."""


def _require(module: str, *names: str):
    """Import ``module`` and return the named attributes, or raise Skipped saying which is missing."""
    try:
        imported = __import__(module, fromlist=list(names) or ["_"])
    except Exception as error:  # ImportError, or a kernel module that fails to import mid-edit
        raise Skipped(f"{module} cannot be imported ({type(error).__name__}: {error})") from error
    missing = [name for name in names if not hasattr(imported, name)]
    if missing:
        raise Skipped(f"{module} has no {', '.join(missing)}")
    return [getattr(imported, name) for name in names] if len(names) != 1 else getattr(imported, names[0])


# --- the problem our kernels run --------------------------------------------------------------------
def scaled_scene(parcels: int, threads: int, dispersion: str = "eddy", scheme: str = FULL_STEP_SCHEME):
    """The seed scene on a riser scaled to ``parcels / 20`` cells of the seed's cell size."""
    Scene = _require("foamcouple.scene", "Scene")
    cells = max(parcels / PARCELS_PER_CELL, 40.0)
    scale = math.sqrt(cells / 4000.0)
    nr = max(2, round(20 * scale))
    nz = max(1, round(cells / nr))
    return Scene().replace(**{
        "geometry.cells_radial": nr, "geometry.cells_axial": nz,
        "geometry.diameter": 0.28 * nr / 20, "geometry.length": 5.0 * nz / 200,
        "dispersion.model": dispersion, "run.threads": threads, "particles.parcels": parcels,
        "collisions.scheme": scheme,
    })


def build_tracker(parcels: int, threads: int, dispersion: str = "eddy", scheme: str = FULL_STEP_SCHEME, seed: int = 1):
    """A Tracker with ``parcels`` parcels placed uniformly in the scaled riser, sorted by cell, no injection."""
    GasField = _require("foamcouple.gas_field", "GasField")
    AxisymmetricMesh = _require("foamcouple.mesh", "AxisymmetricMesh")
    Tracker = _require("foamcouple.tracker", "Tracker")
    scene = scaled_scene(parcels, threads, dispersion, scheme)
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    r, _ = mesh.cell_centres_rz()
    x = r / mesh.radius
    u_z = 9.0 * (1 - x**8) + 0.3
    k = 0.1 + 1.5 * x**10
    eps = 0.6 + 300.0 * x**14
    gas = GasField(mesh, np.zeros_like(r), u_z, k, eps, 0.09 * k**2 / eps, 1.2, 1.8e-5)
    tracker = Tracker(scene, gas, inject=False, threads=threads)
    rng = np.random.default_rng(seed)
    rad = (mesh.radius - scene.particles.diameter) * np.sqrt(rng.random(parcels))
    phi = rng.uniform(0, 2 * np.pi, parcels)
    z = rng.uniform(0, mesh.length, parcels)
    position = np.column_stack((rad * np.cos(phi), rad * np.sin(phi), z))
    velocity = VELOCITY_SPREAD * rng.standard_normal((parcels, 3))
    velocity[:, 2] += 2.0
    tracker.add_parcels(position, velocity)
    tracker.cloud.sort()
    return tracker


def _steps(parcels: int, min_steps: int = 3, max_steps: int = 100) -> int:
    return int(min(max_steps, max(min_steps, TARGET_PARCEL_STEPS // max(parcels, 1))))


# --- the three measurements the lead wires to the kernels ---------------------------------------------
def measure_move(parcels: int, threads: int = 1, *, steps: int | None = None, dispersion: str = "eddy",
                 psic: bool = False, tracker=None) -> dict[str, float]:
    """Parcel-steps/s of ``Tracker.move`` (drag + gravity + walls [+ eddy dispersion] [+ PSIC accumulation])
    and of the counting sort that follows each move: ``{'move': ..., 'sort': ..., 'substeps_per_parcel': ...}``."""
    tracker = tracker if tracker is not None else build_tracker(parcels, threads, dispersion)
    steps = steps or _steps(parcels)
    dt = tracker.particles.dt
    accumulator = tracker.psic_accumulator() if psic else None
    tracker.move(1e-6, accumulator)  # compile / warm the caches
    tracker.cloud.sort()
    substep_index = _substep_counter_index()
    moved = sorted_ = 0.0
    parcel_steps, substeps = 0, 0.0
    for _ in range(steps):
        n = tracker.cloud.resident_count
        began = time.perf_counter()
        counters = tracker.move(dt, accumulator)
        middle = time.perf_counter()
        tracker.cloud.sort()
        sorted_ += time.perf_counter() - middle
        moved += middle - began
        parcel_steps += n
        if substep_index is not None:
            substeps += float(counters[substep_index])
    return {"move": parcel_steps / moved, "sort": parcel_steps / sorted_, "substeps_per_parcel": substeps / parcel_steps}


def _substep_counter_index():
    try:
        return _require("foamcouple.backends.numba.move", "SUBSTEPS")
    except Skipped:
        return None


def measure_collide(scheme: str, parcels: int, threads: int = 1, *, steps: int | None = None,
                    tracker=None) -> dict[str, float]:
    """Parcel-steps/s of one DSMC collision step (``Collider.collide`` on the sorted cloud) for ``scheme``:
    ``{'collide': ..., 'accepted_per_parcel': ..., 'sub_cycles_per_cell': ...}``."""
    Collider = _require("foamcouple.collider", "Collider")
    tracker = tracker if tracker is not None else build_tracker(parcels, threads, "off", scheme)
    steps = steps or _steps(parcels)
    scene = tracker.scene.replace(**{"collisions.scheme": scheme})
    collider = Collider(scene, tracker.mesh.ring_volumes())
    cloud, dt = tracker.cloud, tracker.particles.dt
    collider.collide(cloud, dt)  # compile
    collider.reset_counters()
    began = time.perf_counter()
    for _ in range(steps):
        collider.collide(cloud, dt)
    elapsed = time.perf_counter() - began
    totals = collider.totals
    cells = max(1, tracker.mesh.n_cells)
    return {"collide": cloud.n * steps / elapsed, "accepted_per_parcel": totals.accepted / (cloud.n * steps),
            "sub_cycles_per_cell": totals.sub_cycles / (cells * steps)}


def measure_full_step(parcels: int, threads: int = 1, *, steps: int | None = None, scheme: str = FULL_STEP_SCHEME,
                      dispersion: str = "eddy", tracker=None) -> dict[str, float]:
    """Parcel-steps/s of ``Tracker.step`` with PSIC, eddy dispersion and ``scheme`` collisions (move → sort →
    collide), with its own PhaseTimers split: ``{'full_step': ..., 'phase_<name>': ...}``."""
    Collider = _require("foamcouple.collider", "Collider")
    PhaseTimers = _require("foamcouple.timers", "PhaseTimers")
    tracker = tracker if tracker is not None else build_tracker(parcels, threads, dispersion, scheme)
    steps = steps or _steps(parcels)
    collider = Collider(tracker.scene, tracker.mesh.ring_volumes())
    accumulator = tracker.psic_accumulator()
    dt = tracker.particles.dt
    timers = PhaseTimers()
    tracker.step(1e-6, psic=accumulator, collide=collider.collide, timers=timers)  # compile
    timers.reset()
    parcel_steps = 0
    began = time.perf_counter()
    for _ in range(steps):
        parcel_steps += tracker.cloud.resident_count
        tracker.step(dt, psic=accumulator, collide=collider.collide, timers=timers)
    elapsed = time.perf_counter() - began
    result = {"full_step": parcel_steps / elapsed}
    result |= {f"phase_{name}": parcel_steps / seconds for name, seconds in timers.as_dict().items() if seconds > 0}
    return result


# --- sections ---------------------------------------------------------------------------------------
def kernel_section(sizes, threads_list, quick: bool) -> dict:
    """Every phase at every size and thread count: ``{'1e4': {'1': {phase: rate}}}`` plus skip reasons."""
    table: dict = {}
    skipped: dict[str, str] = {}
    max_steps = 6 if quick else 100
    for parcels in sizes:
        steps = _steps(parcels, max_steps=max_steps)
        for threads in threads_list:
            row: dict[str, float] = {}
            label = f"{parcels:.0e} parcels, {threads} thread(s)"
            _try(row, skipped, f"move_drag {label}", lambda: {
                "move_drag": (r := measure_move(parcels, threads, steps=steps, dispersion="off"))["move"],
                "sort": r["sort"]})
            gc.collect()
            try:
                tracker = build_tracker(parcels, threads, "eddy")
            except Skipped as why:
                skipped[f"kernels {label}"] = str(why)
                table.setdefault(_size_key(parcels), {})[str(threads)] = row
                continue
            _try(row, skipped, f"move_eddy {label}", lambda: {
                "move_eddy": (r := measure_move(parcels, threads, steps=steps, tracker=tracker))["move"],
                "eddy_substeps_per_parcel": r["substeps_per_parcel"]})
            _try(row, skipped, f"move_eddy_psic {label}", lambda: {
                "move_eddy_psic": measure_move(parcels, threads, steps=steps, psic=True, tracker=tracker)["move"]})
            for scheme in SCHEMES:
                _try(row, skipped, f"collide_{scheme} {label}", lambda: {
                    f"collide_{scheme}": measure_collide(scheme, parcels, threads, steps=steps, tracker=tracker)["collide"]})
            tracker = None  # free the cloud before the full-step run
            gc.collect()
            _try(row, skipped, f"full_step {label}", lambda: measure_full_step(parcels, threads, steps=steps))
            gc.collect()
            table.setdefault(_size_key(parcels), {})[str(threads)] = row
            print(f"  {label}: " + ", ".join(f"{k} {v:.3g}" for k, v in row.items() if not k.startswith("phase_")),
                  flush=True)
    return {"table": table, "skipped": skipped}


def _try(row: dict, skipped: dict, name: str, measure) -> None:
    try:
        row.update(measure())
    except Skipped as why:
        skipped[name] = str(why)
    except Exception as error:  # a kernel mid-edit: report the section, keep the harness going
        skipped[name] = f"{type(error).__name__}: {str(error).strip().splitlines()[0][:300]}"


def _size_key(parcels: int) -> str:
    return f"{parcels:.0e}".replace("+0", "").replace("+", "")


def move_bytes_per_parcel_step() -> int:
    """Bytes the move kernel streams per parcel-step: every state array it takes is read (all but ``ident``),
    the ones it updates are written (position, velocity, omega, eddy velocity, age, lifetime, cell). Gas
    fields are per cell (cache-resident at ~20 parcels per cell) and not counted."""
    Cloud = _require("foamcouple.cloud", "Cloud")
    cloud = Cloud(n_cells=1, capacity=1)
    per_slot = {name: getattr(cloud, name).itemsize * (getattr(cloud, name).size // getattr(cloud, name).shape[0])
                for name in ("position", "velocity", "omega", "eddy_velocity", "weight", "diameter", "density",
                             "eddy_age", "eddy_lifetime", "cell")}
    written = ("position", "velocity", "omega", "eddy_velocity", "eddy_age", "eddy_lifetime", "cell")
    return int(sum(per_slot.values()) + sum(per_slot[name] for name in written))


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _finite(value) -> float | None:
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) else None


def _rate(table: dict, parcels: int | None, threads: int, key: str) -> float | None:
    if parcels is None:
        return None
    return _finite(table.get(_size_key(parcels), {}).get(str(threads), {}).get(key))


# --- the harness -------------------------------------------------------------------------------------
def run(sizes, threads_list=(1, 2), *, quick: bool = False, peer: bool = True, stream: bool = True) -> dict:
    """Run every section and return the results dict (what ``bench/results.json`` holds)."""
    sizes = sorted(int(s) for s in sizes)
    results: dict = {
        "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
        "nproc": os.cpu_count(), "cpu_model": _cpu_model(), "python": platform.python_version(),
        "sizes": sizes, "threads": list(threads_list), "quick": quick, "skipped": {},
    }
    skipped = results["skipped"]
    try:
        Cloud = _require("foamcouple.cloud", "Cloud")
        results["bytes_per_parcel"] = int(Cloud.BYTES_PER_PARCEL)
    except Skipped as why:
        results["bytes_per_parcel"] = None
        skipped["bytes_per_parcel"] = str(why)

    print(f"kernels: sizes {', '.join(f'{s:.0e}' for s in sizes)}, threads {list(threads_list)}", flush=True)
    kernels = kernel_section(sizes, threads_list, quick)
    table = results["kernels"] = kernels["table"]
    skipped.update(kernels["skipped"])
    results["peak_rss_mib_kernels"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0

    headline = 1_000_000 if 1_000_000 in sizes else sizes[-1]
    results["headline_parcels"] = headline
    results["full_step_1thread"] = _rate(table, headline, 1, "full_step")
    results["full_step_2threads"] = _rate(table, headline, 2, "full_step")
    one, two = results["full_step_1thread"], results["full_step_2threads"]
    results["speedup_2threads"] = two / one if one and two else None

    # O(N): cost per parcel-step at 1e7 over 1e5 (1 thread)
    big, small = _rate(table, 10_000_000, 1, "full_step"), _rate(table, 100_000, 1, "full_step")
    results["cost_ratio_1e7_vs_1e5"] = small / big if big and small else None
    if results["cost_ratio_1e7_vs_1e5"] is None:
        skipped["cost_ratio_1e7_vs_1e5"] = "needs full_step at 1e5 and 1e7 parcels (sizes run: " \
                                         f"{', '.join(f'{s:.0e}' for s in sizes)})"
    lo, hi = _rate(table, sizes[0], 1, "full_step"), _rate(table, sizes[-1], 1, "full_step")
    results["cost_ratio_largest_vs_smallest"] = lo / hi if lo and hi and len(sizes) > 1 else None

    # the limit: bandwidth and the move kernel's fraction of it
    results["move_bytes_per_parcel_step"] = None
    results["move_bandwidth_fraction"] = None
    if stream:
        try:
            from stream import measure_bandwidth

            bandwidth = measure_bandwidth(mib=64 if quick else 512, repeats=3 if quick else 5,
                                          threads=tuple(threads_list), with_numpy=not quick)
            results["bandwidth_GBps"] = bandwidth
            move_bytes = move_bytes_per_parcel_step()
            results["move_bytes_per_parcel_step"] = move_bytes
            for threads in threads_list:
                label = "1thread" if threads == 1 else f"{threads}threads"
                gbps = bandwidth.get(f"triad_{label}")
                results[f"move_bandwidth_bound_{label}"] = gbps * 1e9 / move_bytes if gbps else None
                move = _rate(table, headline, threads, "move_drag")
                fraction = move * move_bytes / (gbps * 1e9) if move and gbps else None
                results[f"move_bandwidth_fraction_{label}"] = fraction
            results["move_bandwidth_fraction"] = results.get("move_bandwidth_fraction_1thread")
            if results["move_bandwidth_fraction"] is None:
                skipped["move_bandwidth_fraction"] = "no move_drag figure at the headline size"
        except Skipped as why:
            skipped["stream"] = str(why)
    else:
        skipped["stream"] = "--no-stream"

    # the peer in the same run
    results["ratio_vs_dpmfoam"] = None
    results["ratio_vs_dpmfoam_collisions"] = None
    if peer:
        _peer_section(results, quick)
    else:
        skipped["peer"] = "--no-peer"
    _explain_missing(results)
    results["peak_rss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    results["peak_rss_mib_children"] = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    return results


#: The keys scripts read (issue 6); each is a finite number or has its reason in ``results['skipped']``.
REQUIRED_KEYS = ("full_step_1thread", "full_step_2threads", "ratio_vs_dpmfoam", "ratio_vs_dpmfoam_collisions",
                 "move_bandwidth_fraction", "cost_ratio_1e7_vs_1e5", "bytes_per_parcel", "nproc", "cpu_model", "date")
_SECTION_OF = {"full_step_1thread": "full_step", "full_step_2threads": "full_step", "ratio_vs_dpmfoam": "peer",
               "ratio_vs_dpmfoam_collisions": "peer", "move_bandwidth_fraction": "move_drag"}


def _explain_missing(results: dict) -> None:
    """Give every missing required key a reason: its own, or that of the section it comes from."""
    skipped = results["skipped"]
    for key in REQUIRED_KEYS:
        if results.get(key) is not None or key in skipped:
            continue
        section = _SECTION_OF.get(key, key)
        headline = f"{results.get('headline_parcels', 0):.0e} parcels"
        reasons = sorted((f"{name}: {why}" for name, why in skipped.items() if name.startswith(section)),
                         key=lambda text: headline not in text)
        skipped[key] = reasons[0] if reasons else "not measured"


def _peer_section(results: dict, quick: bool) -> None:
    """DPMFoam without and with DEM collisions, then ours at the same parcel counts (1 thread) → ratios."""
    skipped = results["skipped"]
    try:
        from peer_dpmfoam import measure_peer

        if quick:
            peer = measure_peer(5_000, 12, collision_parcels=500, collision_steps=4)
        else:
            peer = measure_peer()
    except Exception as error:  # no OpenFOAM, or DPMFoam failed: say so, keep the rest
        skipped["peer"] = f"{type(error).__name__}: {error}"
        return
    results["dpmfoam"] = peer
    drag, dem = peer["drag"], peer.get("collisions")
    ours: dict = {}
    try:
        # drag + gravity + walls + two-way sources (DPMFoam's coupled cloud), no dispersion, 1 thread
        ours["move_drag_psic"] = measure_move(drag["parcels"], 1, dispersion="off", psic=True,
                                              steps=_steps(drag["parcels"], max_steps=30))["move"]
        results["ratio_vs_dpmfoam"] = ours["move_drag_psic"] / drag["parcel_steps_per_s"]
    except Exception as error:
        skipped["ratio_vs_dpmfoam"] = f"{type(error).__name__}: {error}"
    if dem is not None:
        try:
            ours["full_step"] = measure_full_step(dem["parcels"], 1, steps=_steps(dem["parcels"], max_steps=30))[
                "full_step"]
            # per parcel-step, each at its own step (ours 2 ms, DEM's 2e-5 s): the conservative ratio
            results["ratio_vs_dpmfoam_collisions"] = ours["full_step"] / dem["parcel_steps_per_s"]
            # per simulated parcel-second (the same physical time) and per DEM sub-step, for the note
            our_dt = scaled_scene(dem["parcels"], 1).particles.dt
            results["ratio_vs_dpmfoam_collisions_simulated_time"] = (
                ours["full_step"] * our_dt / dem["parcel_seconds_per_s"])
            results["ratio_vs_dpmfoam_collisions_per_dem_substep"] = ours["full_step"] / dem["parcel_substeps_per_s"]
        except Exception as error:
            skipped["ratio_vs_dpmfoam_collisions"] = f"{type(error).__name__}: {error}"
    results["ours_at_peer_sizes"] = ours


# --- the table --------------------------------------------------------------------------------------
PHASES = ("move_drag", "move_eddy", "move_eddy_psic", "sort", *(f"collide_{s}" for s in SCHEMES), "full_step")


def print_table(results: dict) -> None:
    print()
    print(f"foamcouple bench — {results['date']} — {results['cpu_model']}, nproc {results['nproc']}")
    threads_list = results["threads"]
    header = f"{'phase [parcel-steps/s]':<26}" + "".join(
        f"{f'{size:.0e} ×{t}':>12}" for size in results["sizes"] for t in threads_list)
    print(header)
    print("-" * len(header))
    for phase in PHASES:
        cells = []
        for size in results["sizes"]:
            for t in threads_list:
                value = _rate(results["kernels"], size, t, phase)
                cells.append(f"{value:>12.3e}" if value is not None else f"{'—':>12}")
        print(f"{phase:<26}" + "".join(cells))
    print()

    def show(label: str, key: str, fmt: str = ".3g", unit: str = "") -> None:
        value = results.get(key)
        text = format(value, fmt) + unit if isinstance(value, (int, float)) else "— (" + str(
            results["skipped"].get(key, "not run")) + ")"
        print(f"  {label:<52}{text}")

    print(f"headline size {results['headline_parcels']:.0e} parcels")
    show("full step, 1 thread [parcel-steps/s]", "full_step_1thread", ".3e")
    show("full step, 2 threads [parcel-steps/s]", "full_step_2threads", ".3e")
    show("2-thread speed-up", "speedup_2threads", ".2f", "×")
    show("O(N): cost per parcel-step 1e7 / 1e5", "cost_ratio_1e7_vs_1e5", ".2f")
    show("cost per parcel-step largest / smallest size", "cost_ratio_largest_vs_smallest", ".2f")
    show("bytes of state per parcel", "bytes_per_parcel", "d", " B")
    show("peak RSS of the kernel sections", "peak_rss_mib_kernels", ".0f", " MiB")
    bw = results.get("bandwidth_GBps")
    if bw:
        print("  bandwidth [GB/s]: " + ", ".join(f"{k} {v:.1f}" for k, v in bw.items()
                                                 if not k.startswith(("array_", "threads_used"))))
    show("move kernel bytes per parcel-step", "move_bytes_per_parcel_step", "d", " B")
    show("move bandwidth bound, 1 thread [parcel-steps/s]", "move_bandwidth_bound_1thread", ".3e")
    show("move_drag fraction of the bound, 1 thread", "move_bandwidth_fraction", ".1%")
    peer = results.get("dpmfoam")
    if peer:
        for label in ("drag", "collisions"):
            if label in peer:
                r = peer[label]
                print(f"  DPMFoam {label:<11} {r['parcels']:>7} parcels {r['cells']:>6} cells dt {r['dt']:.0e} s: "
                      f"{r['parcel_steps_per_s']:.3e} parcel-steps/s"
                      + (f" ({r['dem_subcycles_per_step']:.0f} DEM sub-steps/step)" if r["dem_subcycles_per_step"] else ""))
    show("ratio vs DPMFoam, drag (ours move+PSIC, 1 thread)", "ratio_vs_dpmfoam", ".1f", "×")
    show("ratio vs DPMFoam DEM, per parcel-step", "ratio_vs_dpmfoam_collisions", ".0f", "×")
    show("ratio vs DPMFoam DEM, per simulated parcel-second", "ratio_vs_dpmfoam_collisions_simulated_time", ".0f", "×")
    show("ratio vs DPMFoam DEM, per DEM sub-step", "ratio_vs_dpmfoam_collisions_per_dem_substep", ".1f", "×")
    if results["skipped"]:
        print("skipped:")
        for name, why in results["skipped"].items():
            print(f"  {name}: {why}")


def _json_safe(value):
    if isinstance(value, dict):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    return value


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", help="comma-separated parcel counts (default 1e4,1e5,1e6,1e7)")
    parser.add_argument("--threads", default="1,2", help="comma-separated thread counts")
    parser.add_argument("--quick", action="store_true", help="small sizes and few steps: a smoke run")
    parser.add_argument("--no-peer", action="store_true", help="skip DPMFoam")
    parser.add_argument("--no-stream", action="store_true", help="skip the bandwidth measurement")
    parser.add_argument("--output", type=Path, default=BENCH_DIR / "results.json")
    args = parser.parse_args(argv)
    sizes = ([int(float(s)) for s in args.sizes.split(",")] if args.sizes
             else list(QUICK_SIZES if args.quick else DEFAULT_SIZES))
    threads_list = tuple(int(t) for t in args.threads.split(","))
    results = _json_safe(run(sizes, threads_list, quick=args.quick, peer=not args.no_peer, stream=not args.no_stream))
    args.output.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.output.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(results, indent=1) + "\n")
    tmp.replace(args.output)
    print_table(results)
    print(f"\nwrote {args.output}")
    return results


if __name__ == "__main__":
    main()
