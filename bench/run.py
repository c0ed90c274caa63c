"""``make bench``: our kernels per phase, the 2-thread speed-up, the box matched to SPARTA, the O(N) check,
memory, the bandwidth limit and the peers (SPARTA, DPMFoam) in one window.

A benchmark, not a test (STYLE point 10): it prints a table and writes ``bench/results.json``; nothing here
asserts on speed. Sections (each skipped with its reason when a piece is missing):

1. **kernels** — per size (default 1e4, 1e5, 1e6, 1e7 parcels) and thread count (1, 2), on the one problem
   of ``bench/problem.py`` (the seed riser made taller with the parcel count, ~20 parcels per 25 mm cell, the
   surrogate of its converged k-epsilon field, Δt = 2 ms), timed by ``bench/measure.py`` (``Tracker.step`` and
   its PhaseTimers — the timers ``foamcouple run`` prints). Phases, in parcel-steps/s: ``full_step`` with the
   scene's default models (move + ``langevin`` + PSIC + path-integrated statistics + sort + ``babovsky_pairs``;
   ``full_step_cpu`` the same in process CPU time) with its own split (``move_langevin_psic``, ``sort``,
   ``collide_babovsky_pairs``); ``collide_<scheme>`` of the full step with each other scheme; of the step
   without collisions or statistics, ``move_drag`` (drag + gravity + walls), ``move_eddy`` (+ eddy dispersion),
   ``move_eddy_psic`` (+ eddy + PSIC) and ``move_langevin`` (+ Langevin dispersion); the marginal rates between
   two move figures, ``dispersion`` (eddy), ``dispersion_langevin``, ``psic_accumulation`` (with eddy) and
   ``psic_statistics_langevin`` (what PSIC and the statistics add to the full step's move);
   ``langevin_pieces_per_parcel_step`` the full step's pieces per parcel-step at the headline size, 1 thread.
2. **2 threads** — ``full_step_2threads`` and ``speedup_2threads``: medians of PAIRS interleaved (1-thread,
   2-thread) full-step measurements at the headline size (1e6, or the largest), so that a slow spell of a shared
   machine falls on both members of a pair; ``speedup_2threads_spread`` the pairs' [min, max] ratio.
3. **box** — ``bench/box_problem.py``: the periodic DSMC box matched to SPARTA's bench ``in.collide`` (10
   parcels per cell, ν·Δt = 0.14, elastic hard spheres, statistics every 10th step, sorted in memory every 10th
   step and indexed by cell between: SPARTA's ``reorder 10``) at 1e5 and 1e6 parcels,
   every scheme and thread count; ns per parcel-step by phase (CPU and wall), parcel-steps/s, collisions per
   parcel-step; ``box_1e5_1thread``, ``box_1e6_1thread`` (the default scheme).
4. **O(N)** — cost per parcel-step of the full step at 1e7 parcels over that at 1e5 (1 thread).
5. **memory** — ``Cloud.BYTES_PER_PARCEL`` and the peak RSS of the kernel sections (getrusage).
6. **limit** — ``bench/stream.py`` bandwidth (numba triad, STREAM convention) and the move kernel's bytes
   per parcel-step (every state array read, the updated ones written: :func:`move_bytes_per_parcel_step`);
   ``move_bandwidth_fraction`` = move_drag rate × bytes ÷ bandwidth (1 thread, 1e6 or the largest size).
7. **peers** — ``bench/peers.py`` (``make bench-peers`` runs it alone): SPARTA's ``in.collide``, built from its
   source when at hand (``SPARTA_SRC`` or ``--sparta-src``), interleaved with the matched box
   (``box_ratio_vs_sparta_1e5``, ``_1e6``), and DPMFoam interleaved with our drag + PSIC and full steps
   (``ratio_vs_dpmfoam``, ``ratio_full_step_vs_dpmfoam``; ``ratio_vs_dpmfoam_collisions`` with its DEM): every
   ratio a median of pairs measured back to back, CPU time both sides.

The targets printed at the end are issue 13's acceptance and the issue-6 ones still meaningful (TARGETS).

Options: ``--sizes 1e4,1e5``, ``--threads 1,2``, ``--quick`` (1e4 and 3e4, few steps, QUICK_PAIRS pairs, the
box at 6^3 and 8^3 cells for QUICK_STEPS steps, small STREAM arrays, small peers), ``--peers-only`` (the peers
section alone, into ``bench/peers.json`` unless ``--output``), ``--sparta-src PATH``, ``--no-peer`` (neither
peer), ``--no-dpmfoam``, ``--no-stream``, ``--output PATH``.
"""

from __future__ import annotations

import argparse
import datetime
import functools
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


# --- sections ---------------------------------------------------------------------------------------
def kernel_section(sizes, threads_list, quick: bool) -> dict:
    """Every phase at every size and thread count: ``{'1e4': {'1': {phase: rate}}}`` plus skip reasons."""
    try:
        import measure
        from problem import DISPERSION, FULL_STEP_SCHEME, SCHEMES
    except Exception as error:  # a kernel module that fails to import mid-edit
        return {"table": {}, "schemes": [], "skipped": {"kernels": f"{type(error).__name__}: {error}"}}
    table: dict = {}
    skipped: dict[str, str] = {}
    for parcels in sizes:
        timing = _timing(measure, parcels, quick)
        for threads in threads_list:
            row: dict[str, float] = {}
            label = f"{parcels:.0e} parcels, {threads} thread(s)"
            # the full step's own PhaseTimers split, under the table's names (its move is move + the default
            # dispersion + PSIC + the cell statistics, integrated along the paths)
            full_step_names = {"full_step": "full_step", "step_cpu": "full_step_cpu",
                               "move": f"move_{DISPERSION}_psic", "sort": "sort",
                               "collide": f"collide_{FULL_STEP_SCHEME}",
                               "substeps_per_parcel_step": f"{DISPERSION}_substeps_per_parcel",
                               "accepted_per_parcel_step": "accepted_per_parcel"}
            _try(row, skipped, f"full_step {label}", full_step_names, measure.measure_full_step, parcels, threads,
                 **timing)
            for scheme in SCHEMES:
                if scheme != FULL_STEP_SCHEME:
                    _try(row, skipped, f"collide_{scheme} {label}", {"collide": f"collide_{scheme}"},
                         measure.measure_collide, scheme, parcels, threads, **timing)
            for name, dispersion, psic, names in MOVE_ROWS:
                _try(row, skipped, f"{name} {label}", {"move": name, **names}, measure.measure_move, parcels,
                     threads, dispersion=dispersion, psic=psic, **timing)
            for name, (with_it, without_it) in _marginals(DISPERSION).items():
                row[name] = _marginal(row.get(with_it), row.get(without_it))
            table.setdefault(_size_key(parcels), {})[str(threads)] = row
            print(f"  {label}: " + ", ".join(f"{k} {v:.3g}" for k, v in row.items() if v is not None), flush=True)
    return {"table": table, "schemes": list(SCHEMES), "skipped": skipped, "dispersion": DISPERSION,
            "scheme": FULL_STEP_SCHEME}


#: The move measurements (the step without collisions or statistics): (row, dispersion model, PSIC, the
#: measurement's other figures the row keeps, renamed).
MOVE_ROWS = (("move_drag", "off", False, {}),
             ("move_eddy", "eddy", False, {"substeps_per_parcel_step": "eddy_substeps_per_parcel",
                                           "eddies_per_parcel_step": "eddies_per_parcel"}),
             ("move_eddy_psic", "eddy", True, {}),
             ("move_langevin", "langevin", False, {"substeps_per_parcel_step": "langevin_substeps_per_parcel"}))


def _marginals(dispersion: str) -> dict[str, tuple[str, str]]:
    """The marginal rates, row: (with it, without it); the last is what PSIC and the cell statistics add to the
    full step's move (``dispersion``, problem.DISPERSION)."""
    return {"dispersion": ("move_eddy", "move_drag"), "dispersion_langevin": ("move_langevin", "move_drag"),
            "psic_accumulation": ("move_eddy_psic", "move_eddy"),
            f"psic_statistics_{dispersion}": (f"move_{dispersion}_psic", f"move_{dispersion}")}


PAIRS, QUICK_PAIRS = 5, 2  # interleaved (1-thread, 2-thread) full-step pairs behind the 2-thread figures


def _timing(measure, parcels: int, quick: bool) -> dict[str, int]:
    """Timed and warm-up steps of one kernel measurement at ``parcels`` (--quick: 3 and 1, a smoke run)."""
    return {"steps": measure.steps_for(parcels, max_steps=3 if quick else 100), "warmup_steps": 1 if quick else 2}


def thread_pairs_section(headline: int, threads_list, quick: bool) -> dict:
    """The 2-thread figures from interleaved (1-thread, 2-thread) pairs of full steps at the headline size
    (``measure.measure_thread_pairs``): ``full_step_2threads`` and ``speedup_2threads`` their medians,
    ``speedup_2threads_spread`` the pairs' [min, max] ratio; ``{'skipped': ...}`` without 1 and 2 threads."""
    if not {1, 2} <= set(threads_list):
        return {"skipped": f"needs threads 1 and 2 (threads run: {list(threads_list)})"}
    try:
        import measure

        pairs = measure.measure_thread_pairs(headline, QUICK_PAIRS if quick else PAIRS, 2,
                                             **_timing(measure, headline, quick))
    except Exception as error:  # a kernel mid-edit: report the section, keep the harness going
        return {"skipped": _why(error)}
    print(f"  {pairs['pairs']} interleaved pairs at {headline:.0e} parcels: speed-ups "
          + ", ".join(f"{r:.2f}" for r in pairs["speedups"]), flush=True)
    return pairs


def box_section(threads_list, quick: bool) -> dict:
    """The box matched to SPARTA's ``in.collide`` (``bench/box_problem.py``), every scheme and thread count at
    both sizes (--quick: more than 1 thread for the default scheme only, the threaded box being the same code for
    every scheme): ``{'1e5': {scheme: {'1': figures}}}`` plus skip reasons."""
    try:
        import box_problem
        from problem import FULL_STEP_SCHEME, SCHEMES
    except Exception as error:  # a kernel module that fails to import mid-edit
        return {"table": {}, "skipped": {"box": f"{type(error).__name__}: {error}"}}
    table: dict = {}
    skipped: dict[str, str] = {}
    for size, cells in (box_problem.QUICK_CELLS if quick else box_problem.CELLS).items():
        for scheme in SCHEMES:
            runs = threads_list if scheme == FULL_STEP_SCHEME or not quick else [t for t in threads_list if t == 1]
            for threads in runs:
                figures: dict = {}
                _try(figures, skipped, f"box {size} {scheme} {threads} thread(s)", None, box_problem.measure_box,
                     cells, scheme, threads, steps=box_problem.QUICK_STEPS if quick else None)
                if figures:
                    table.setdefault(size, {}).setdefault(scheme, {})[str(threads)] = figures
                    print(f"  box {size} ({figures['parcels']} parcels, {figures['steps']} steps) {scheme} x{threads}: "
                          f"{figures['rate']:.3g} parcel-steps/s ({figures['time_basis']}), "
                          f"{figures['collisions_per_parcel_step']:.4f} collisions per parcel-step", flush=True)
    return {"table": table, "skipped": skipped, "scheme": FULL_STEP_SCHEME, "sizes": list(box_problem.CELLS),
            "phases": box_problem.PHASES}


def _box_headlines(results: dict, scheme: str, sizes) -> None:
    """``box_<size>_1thread``: the default scheme's parcel-steps/s, 1 thread, CPU time where the box gives it
    (the ratios to SPARTA are the peers section's)."""
    for size in sizes:
        figures = results["box"].get(size, {}).get(scheme, {}).get("1")
        results[f"box_{size}_1thread"] = figures["rate"] if figures else None
        results[f"box_{size}_1thread_time_basis"] = figures["time_basis"] if figures else None
        if figures and figures["time_basis"] != "cpu":
            results["skipped"][f"box_{size}_cpu_time"] = ("foamcouple.box.simulate_box gives no "
                                                          "summary['cpu_time_phases']: wall time used")


def _try(row: dict, skipped: dict, name: str, names: dict[str, str] | None, measurement, *args, **options) -> None:
    """Run ``measurement(*args, **options)`` and copy its figures into ``row`` as ``names`` renames them (None:
    all, as they are); a failure goes to ``skipped[name]`` and the harness goes on."""
    try:
        result = measurement(*args, **options)
        row.update(result if names is None else {new: result[old] for old, new in names.items()})
    except Skipped as why:
        skipped[name] = str(why)
    except Exception as error:  # a kernel mid-edit: report the section, keep the harness going
        skipped[name] = _why(error)


def _why(error: Exception) -> str:
    """A failed measurement's one-line reason for ``results['skipped']``."""
    lines = str(error).strip().splitlines()
    return f"{type(error).__name__}: {lines[0][:300] if lines else ''}"


def _marginal(with_it: float | None, without_it: float | None) -> float | None:
    """Parcel-steps/s of what one measurement adds to another (1 / the extra seconds per parcel-step);
    None when the difference is within the noise (not positive)."""
    if not with_it or not without_it or 1.0 / with_it <= 1.0 / without_it:
        return None
    return 1.0 / (1.0 / with_it - 1.0 / without_it)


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
def run(sizes, threads_list=(1, 2), *, quick: bool = False, sparta: bool = True, dpmfoam: bool = True,
        sparta_src: str | None = None, stream: bool = True) -> dict:
    """Run every section and return the results dict (what ``bench/results.json`` holds)."""
    began = time.perf_counter()
    sizes = sorted(int(s) for s in sizes)
    results = _header(sizes, threads_list, quick)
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
    results["schemes"] = kernels["schemes"]
    results["full_step_dispersion"], results["full_step_scheme"] = kernels.get("dispersion"), kernels.get("scheme")
    skipped.update(kernels["skipped"])
    results["peak_rss_mib_kernels"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0

    headline = 1_000_000 if 1_000_000 in sizes else sizes[-1]
    results["headline_parcels"] = headline
    results["full_step_1thread"] = _rate(table, headline, 1, "full_step")
    results["full_step_1thread_cpu"] = _rate(table, headline, 1, "full_step_cpu")
    results["langevin_pieces_per_parcel_step"] = _rate(table, headline, 1, "langevin_substeps_per_parcel")
    print(f"2 threads: interleaved (1-thread, 2-thread) pairs of full steps at {headline:.0e} parcels", flush=True)
    pairs = results["thread_pairs"] = thread_pairs_section(headline, threads_list, quick)
    for key, figure in (("full_step_2threads", "full_step_threaded"), ("speedup_2threads", "speedup"),
                        ("speedup_2threads_spread", "speedup_spread")):
        results[key] = pairs.get(figure)
        if "skipped" in pairs:
            skipped[key] = pairs["skipped"]

    print("box matched to SPARTA's in.collide", flush=True)
    box = box_section(threads_list, quick)
    results["box"], results["box_phases"] = box["table"], box.get("phases")
    skipped.update(box["skipped"])
    if "sizes" in box:
        _box_headlines(results, box["scheme"], box["sizes"])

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

    _peers(results, quick=quick, sparta=sparta, dpmfoam=dpmfoam, sparta_src=sparta_src)
    return _close(results, began)


def run_peers(*, quick: bool = False, sparta: bool = True, dpmfoam: bool = True,
              sparta_src: str | None = None) -> dict:
    """The peers section alone (``make bench-peers``); every other required key None, with ``--peers-only``."""
    began = time.perf_counter()
    results = _header([], [1], quick)
    _peers(results, quick=quick, sparta=sparta, dpmfoam=dpmfoam, sparta_src=sparta_src)
    for key in REQUIRED_KEYS:
        if results.get(key) is None and key not in results["skipped"]:
            results[key] = None
            results["skipped"][key] = "--peers-only"
    return _close(results, began)


def _header(sizes, threads_list, quick: bool) -> dict:
    """The results dict's run description: date, machine, sizes and threads."""
    return {"date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
            "nproc": os.cpu_count(), "cpu_model": _cpu_model(), "python": platform.python_version(),
            "load_average": list(os.getloadavg()), "sizes": sizes, "threads": list(threads_list), "quick": quick,
            "skipped": {}}


def _peers(results: dict, *, quick: bool, sparta: bool, dpmfoam: bool, sparta_src: str | None) -> None:
    """The peers section (``bench/peers.py``), or its keys None with the option that left it out."""
    from peers import peers_section

    began_load = os.getloadavg()
    peers_section(results, quick=quick, sparta=sparta, sparta_src=sparta_src, dpmfoam=dpmfoam)
    results["peers_load_average"] = {"before": list(began_load), "after": list(os.getloadavg())}


def _close(results: dict, began: float) -> dict:
    """Reasons for the missing keys, peak memory and the run's wall time."""
    _explain_missing(results)
    results["peak_rss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    results["wall_s"] = time.perf_counter() - began
    results["peak_rss_mib_children"] = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
    return results


#: The keys scripts read (issues 6, 13 and 30); each is a finite number or has its reason in
#: ``results['skipped']`` (the peers' ratios always give their own).
REQUIRED_KEYS = ("full_step_1thread", "full_step_1thread_cpu", "full_step_2threads", "speedup_2threads",
                 "ratio_vs_dpmfoam", "ratio_full_step_vs_dpmfoam", "ratio_vs_dpmfoam_collisions",
                 "move_bandwidth_fraction", "cost_ratio_1e7_vs_1e5", "bytes_per_parcel",
                 "box_1e5_1thread", "box_1e6_1thread", "box_ratio_vs_sparta_1e5", "box_ratio_vs_sparta_1e6",
                 "nproc", "cpu_model", "date")
_SECTION_OF = {"full_step_1thread": "full_step", "full_step_1thread_cpu": "full_step",
               "full_step_2threads": "full_step", "speedup_2threads": "full_step",
               "move_bandwidth_fraction": "move_drag", "box_1e5_1thread": "box", "box_1e6_1thread": "box"}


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


# --- the table --------------------------------------------------------------------------------------
def _phases(schemes, dispersion: str, scheme: str) -> tuple[tuple[str, str], ...]:
    """(key, label) of the table's rows, in step order; † marks the full step's own PhaseTimers."""
    return (("move_drag", "move: drag+gravity+walls"), ("move_eddy", "move: + eddy dispersion"),
            ("move_eddy_psic", "move: + eddy + PSIC"), ("move_langevin", "move: + langevin dispersion"),
            (f"move_{dispersion}_psic", f"move: + {dispersion} + PSIC + stat†"),
            ("dispersion", "  eddy dispersion alone*"), ("dispersion_langevin", "  langevin dispersion alone*"),
            ("psic_accumulation", "  PSIC accumulation alone*"),
            (f"psic_statistics_{dispersion}", f"  PSIC + statistics ({dispersion})*"), ("sort", "sort†"),
            (f"collide_{scheme}", f"collide {scheme}†"),
            *((f"collide_{s}", f"collide {s}") for s in schemes if s != scheme),
            ("full_step", "FULL STEP†"), ("full_step_cpu", "FULL STEP, CPU time†"))


def print_table(results: dict) -> None:
    print()
    print(f"foamcouple bench — {results['date']} — {results['cpu_model']}, nproc {results['nproc']}")
    print("problem: bench/problem.py (seed riser scaled to ~20 parcels per cell, surrogate k-epsilon gas, dt 2 ms);"
          " timing: bench/measure.py (Tracker.step + PhaseTimers)")
    threads_list = results["threads"]
    header = f"{'phase [parcel-steps/s]':<34}" + "".join(
        f"{f'{_size_key(size)} ×{t}':>11}" for size in results["sizes"] for t in threads_list)
    print(header)
    print("-" * len(header))
    dispersion, scheme = results.get("full_step_dispersion"), results.get("full_step_scheme")
    print(f"full step: {dispersion} dispersion + PSIC + cell statistics + sort + {scheme} (the scene's defaults)")
    for key, label in _phases(results.get("schemes", []), dispersion, scheme):
        cells = []
        for size in results["sizes"]:
            for t in threads_list:
                value = _rate(results["kernels"], size, t, key)
                cells.append(f"{value:>11.3e}" if value is not None else f"{'—':>11}")
        print(f"{label:<34}" + "".join(cells))
    print("* marginal rate: 1 / (extra seconds per parcel-step) between two move measurements (— : within noise)")
    print("† the full step's own PhaseTimers (the cell statistics are integrated in the move; CPU time: every thread"
          " of the process); the other schemes' collide: the full step with that scheme; the other moves: the step"
          " without collisions or statistics")
    print()
    print_box_table(results)
    show = functools.partial(_show, results)
    print(f"headline size {results['headline_parcels']:.0e} parcels")
    show("full step, 1 thread [parcel-steps/s]", "full_step_1thread", ".3e")
    show("full step, 2 threads [parcel-steps/s]", "full_step_2threads", ".3e")
    show("full step, 1 thread, CPU time [parcel-steps/s]", "full_step_1thread_cpu", ".3e")
    show("2-thread speed-up (median of interleaved pairs)", "speedup_2threads", ".2f", "×")
    spread = results.get("speedup_2threads_spread")
    if spread:
        print(f"  {'  spread of the pairs (min-max)':<56}{spread[0]:.2f}–{spread[1]:.2f}×"
              f" ({results['thread_pairs']['pairs']} pairs)")
    show("box 1e5, default scheme, 1 thread [parcel-steps/s]", "box_1e5_1thread", ".3e")
    show("box 1e6, default scheme, 1 thread [parcel-steps/s]", "box_1e6_1thread", ".3e")
    show("O(N): cost per parcel-step 1e7 / 1e5 (1 thread)", "cost_ratio_1e7_vs_1e5", ".2f")
    show("cost per parcel-step largest / smallest size", "cost_ratio_largest_vs_smallest", ".2f")
    show("bytes of state per parcel", "bytes_per_parcel", "d", " B")
    show("peak RSS of the kernel sections", "peak_rss_mib_kernels", ".0f", " MiB")
    show("peak RSS of the whole run", "peak_rss_mib", ".0f", " MiB")
    show("wall time of the bench run", "wall_s", ".0f", " s")
    bw = results.get("bandwidth_GBps")
    if bw:
        print("  bandwidth [GB/s]: " + ", ".join(f"{k} {v:.1f}" for k, v in bw.items()
                                                 if not k.startswith(("array_", "threads_used"))))
    show("move kernel bytes per parcel-step", "move_bytes_per_parcel_step", "d", " B")
    show("move bandwidth bound, 1 thread [parcel-steps/s]", "move_bandwidth_bound_1thread", ".3e")
    show("move_drag fraction of the bound, 1 thread", "move_bandwidth_fraction", ".1%")
    print_peers(results)
    print_targets(results)
    print_skipped(results)


def _show(results: dict, label: str, key: str, fmt: str = ".3g", unit: str = "") -> None:
    """One headline figure, or — with its reason."""
    value = results.get(key)
    text = format(value, fmt) + unit if isinstance(value, (int, float)) else "— (" + str(
        results["skipped"].get(key, "not run")) + ")"
    print(f"  {label:<56}{text}")


def _show_ratio(results: dict, label: str, key: str) -> None:
    """A peer ratio with the [min, max] of its pairs."""
    spread = results.get(f"{key}_spread")
    _show(results, label, key, ".2f", "×" + (f" (pairs {spread[0]:.2f}–{spread[1]:.2f}×)" if spread else ""))


def print_peers(results: dict) -> None:
    """The peers section: every pair (peer, ours) as measured, then each ratio, the median of its pairs."""
    load = results.get("peers_load_average", {})
    print("peers in one window (bench/peers.py: each pair back to back, CPU time both sides; load average "
          + " -> ".join(f"{values[0]:.2f}" for values in load.values()) + ")")
    sparta = results.get("sparta") or {}
    if "sizes" in sparta:
        print(f"  SPARTA {sparta['key']} (commit {sparta['commit'] or 'unknown'}, from {sparta['source']}), serial:")
    for size, pairs in sparta.get("sizes", {}).items():
        first = pairs["sparta"][0]
        print(f"  {size}: SPARTA in.collide {first['particles']} particles {first['steps']} steps"
              f"{' reorder ' + str(first['reorder']) if first['reorder'] else ''}, ours "
              f"{pairs['ours'][0]['parcels']} parcels {pairs['ours'][0]['steps']} steps [particle-steps/s, CPU]:")
        for theirs, ours, ratio in zip(pairs["sparta"], pairs["ours"], pairs["ratios"]):
            print(f"    SPARTA {theirs['rate_cpu']:.3e} (wall {theirs['rate_wall']:.3e}), ours {ours['rate']:.3e}:"
                  f" {ratio:.2f}×")
    _show_ratio(results, "box 1e5 over SPARTA 1e5", "box_ratio_vs_sparta_1e5")
    _show_ratio(results, "box 1e6 over SPARTA 1e6 reorder 10", "box_ratio_vs_sparta_1e6")
    dpmfoam = results.get("dpmfoam") or {}
    for r in dpmfoam.get("rounds", []):
        peer = r["dpmfoam"]
        print(f"  DPMFoam drag {peer['parcels']} parcels {peer['cells']} cells dt {peer['dt']:.0e} s: "
              f"{peer['parcel_steps_per_s']:.3e}; ours drag + PSIC {r['step_drag_psic']:.3e}, full step "
              f"{r['full_step']:.3e} [parcel-steps/s, CPU]")
    _show_ratio(results, "drag + PSIC step over DPMFoam drag", "ratio_vs_dpmfoam")
    _show_ratio(results, "  (our move phase alone)", "ratio_vs_dpmfoam_move_only")
    _show_ratio(results, "full default step over DPMFoam drag", "ratio_full_step_vs_dpmfoam")
    dem = dpmfoam.get("collisions")
    if dem:
        print(f"  DPMFoam DEM {dem['parcels']} parcels {dem['cells']} cells dt {dem['dt']:.0e} s: "
              f"{dem['parcel_steps_per_s']:.3e} ({dem['dem_subcycles_per_step']:.0f} DEM sub-steps/step); ours full"
              f" step {dem['ours_full_step']:.3e} [parcel-steps/s, CPU]")
    _show(results, "ratio vs DPMFoam DEM, per parcel-step (the key)", "ratio_vs_dpmfoam_collisions", ".1f", "×")
    _show(results, "ratio vs DPMFoam DEM, per simulated parcel-second", "ratio_vs_dpmfoam_collisions_simulated_time",
          ".0f", "×")
    _show(results, "ratio vs DPMFoam DEM, per DEM move-collide sub-step",
          "ratio_vs_dpmfoam_collisions_per_dem_substep", ".1f", "×")
    print("  (DPMFoam's DEM must resolve each contact: 2e-5 s steps, each sub-cycled; our DSMC step is 2 ms, so one of"
          " our parcel-steps covers 100 of its steps of simulated time)")


def print_skipped(results: dict) -> None:
    if results["skipped"]:
        print("skipped:")
        for name, why in results["skipped"].items():
            print(f"  {name}: {why}")


def print_box_table(results: dict) -> None:
    """The box matched to SPARTA's ``in.collide``: per size, SPARTA's row when measured in this run (the median
    of its pairs; its own breakdown, wall, and its particle-steps/s in CPU time), then each scheme and thread
    count: ns per parcel-step by phase in CPU time (wall time in brackets; wall only where the box gives no CPU
    time), parcel-steps/s, that over SPARTA's and collisions per parcel-step."""
    phases = results.get("box_phases")
    if not results.get("box"):
        return
    print("box matched to SPARTA's in.collide (bench/box_problem.py: 10 parcels per cell, nu dt = 0.14, elastic hard"
          " spheres, statistics every 10th step, sorted in memory every 10th step and indexed by cell between)")
    header = (f"{'ns per parcel-step, CPU (wall)':<34}" + "".join(f"{phase:>14}" for phase in phases)
              + f"{'parcel-steps/s':>16}{'/SPARTA':>9}{'coll/p-step':>13}")
    print(header)
    print("-" * len(header))
    measured = (results.get("sparta") or {}).get("sizes", {})
    for size, by_scheme in results["box"].items():
        sparta = measured.get(size)
        if sparta:
            walls = [f"({sparta['ns_wall_box_phases'][phase]:.1f})" for phase in phases]
            print(f"{size + ' SPARTA in.collide':<34}" + "".join(f"{wall:>14}" for wall in walls)
                  + f"{sparta['sparta_rate_cpu']:>16.3e}")
        else:
            print(f"{size + ' SPARTA in.collide':<34}not measured in this run: "
                  + str(results["skipped"].get(f"box_ratio_vs_sparta_{size}", "not run"))[:120])
        for scheme, by_threads in by_scheme.items():
            for threads, r in by_threads.items():
                cells = "".join(f"{_cpu_and_wall(r, phase):>14}" for phase in phases)
                label = f"{size} {scheme} x{threads} ({r['parcels']})"
                over = f"{r['rate'] / sparta['sparta_rate_cpu']:>8.2f}x" if sparta else f"{'—':>9}"
                print(f"{label:<34}{cells}{r['rate']:>16.3e}{over}{r['collisions_per_parcel_step']:>13.4f}")
    print("  (each row's parcels in brackets, its steps in results.json; collisions per parcel-step: nu dt / 2 = 0.070"
          " expected; SPARTA's row: its sections Move, Sort, Coll, Output, wall, at 1e6 with reorder 10)")
    print()


def _cpu_and_wall(figures: dict, phase: str) -> str:
    """'CPU (wall)' ns per parcel-step of a box phase, '(wall)' where there is no CPU time."""
    wall = f"({figures['ns_wall'][phase]:.1f})"
    return f"{figures['ns_cpu'][phase]:.1f} {wall}" if figures["ns_cpu"] else wall


#: The targets: (label, key, bound, True when the figure must be at least the bound), by the issue that set
#: them: issue 13's acceptance, and issue 6's that it keeps.
TARGETS = {
    "issue 13": (("full step, 1 thread >= 1e7 parcel-steps/s", "full_step_1thread", 1e7, True),
                 ("full step, 2 threads >= 1.8x 1 thread", "speedup_2threads", 1.8, True),
                 ("box 1e5, default scheme >= 1.5x SPARTA", "box_ratio_vs_sparta_1e5", 1.5, True),
                 ("box 1e6, default scheme >= 1.5x SPARTA (reorder 10)", "box_ratio_vs_sparta_1e6", 1.5, True),
                 (">= 20x DPMFoam, drag", "ratio_vs_dpmfoam", 20.0, True)),
    "issue 6, kept": ((">= 20x DPMFoam, collisions (per parcel-step)", "ratio_vs_dpmfoam_collisions", 20.0, True),
                      ("cost per parcel-step 1e7 / 1e5 <= 1.5", "cost_ratio_1e7_vs_1e5", 1.5, False),
                      ("bytes of state per parcel <= 160", "bytes_per_parcel", 160, False)),
}


def print_targets(results: dict) -> None:
    """Each target: met, or missed by what factor (figure over bound, or bound over figure)."""
    for issue, targets in TARGETS.items():
        print(f"targets ({issue}):")
        for label, key, bound, at_least in targets:
            value = results.get(key)
            if not isinstance(value, (int, float)):
                verdict = "not measured"
            elif (value >= bound) if at_least else (value <= bound):
                verdict = f"met ({value:.3g})"
            else:
                verdict = f"missed ({value:.3g}: {bound / value if at_least else value / bound:.2f}x short)"
            print(f"  {label:<56}{verdict}")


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
    parser.add_argument("--peers-only", action="store_true",
                        help="the peers section alone (make bench-peers), into bench/peers.json unless --output")
    parser.add_argument("--sparta-src", help="SPARTA's source: a checkout, an extracted tree or a git dir "
                                             "(default $SPARTA_SRC; without one the SPARTA ratios are null)")
    parser.add_argument("--no-peer", action="store_true", help="skip both peers (SPARTA and DPMFoam)")
    parser.add_argument("--no-dpmfoam", action="store_true", help="skip DPMFoam")
    parser.add_argument("--no-stream", action="store_true", help="skip the bandwidth measurement")
    parser.add_argument("--output", type=Path)
    args = parser.parse_args(argv)
    sizes = ([int(float(s)) for s in args.sizes.split(",")] if args.sizes
             else list(QUICK_SIZES if args.quick else DEFAULT_SIZES))
    threads_list = tuple(int(t) for t in args.threads.split(","))
    peers = {"quick": args.quick, "sparta": not args.no_peer, "dpmfoam": not (args.no_peer or args.no_dpmfoam),
             "sparta_src": args.sparta_src}
    if args.peers_only:
        results = _json_safe(run_peers(**peers))
    else:
        results = _json_safe(run(sizes, threads_list, stream=not args.no_stream, **peers))
    output = args.output or BENCH_DIR / ("peers.json" if args.peers_only else "results.json")
    output.parent.mkdir(parents=True, exist_ok=True)
    tmp = output.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(results, indent=1) + "\n")
    tmp.replace(output)
    if args.peers_only:
        print(f"\nfoamcouple bench, peers only — {results['date']} — {results['cpu_model']}, "
              f"nproc {results['nproc']}")
        print_peers(results)
        print_skipped(results)
    else:
        print_table(results)
    print(f"\nwrote {output}")
    return results


if __name__ == "__main__":
    main()
