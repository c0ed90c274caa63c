"""``make bench``: our kernels per phase, the O(N) check, memory, the peer (DPMFoam) and the bandwidth limit.

A benchmark, not a test (STYLE point 10): it prints a table and writes ``bench/results.json``; nothing here
asserts on speed. Sections (each skipped with its reason when a piece is missing):

1. **kernels** — per size (default 1e4, 1e5, 1e6, 1e7 parcels) and thread count (1, 2), on the one problem
   of ``bench/problem.py`` (the seed riser made taller with the parcel count, ~20 parcels per 25 mm cell, the
   surrogate of its converged k-epsilon field, Δt = 2 ms), timed by ``bench/measure.py`` (``Tracker.step`` and
   its PhaseTimers — the timers ``foamcouple run`` prints). Phases, in parcel-steps/s: ``full_step`` (move +
   eddy + PSIC + path-integrated statistics + sort + ``nanbu_babovsky``) with its own split (``move_eddy_psic``,
   ``sort``, ``collide_nanbu_babovsky``); ``collide_<scheme>`` of the full step with each other scheme;
   ``move_drag`` (drag + gravity + walls) and ``move_eddy`` (+ eddy dispersion) of the step without
   collisions; ``dispersion`` and ``psic_accumulation``, the marginal rates between two move figures.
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
        from problem import FULL_STEP_SCHEME, SCHEMES
    except Exception as error:  # a kernel module that fails to import mid-edit
        return {"table": {}, "schemes": [], "skipped": {"kernels": f"{type(error).__name__}: {error}"}}
    table: dict = {}
    skipped: dict[str, str] = {}
    for parcels in sizes:
        steps = measure.steps_for(parcels, max_steps=6 if quick else 100)
        for threads in threads_list:
            row: dict[str, float] = {}
            label = f"{parcels:.0e} parcels, {threads} thread(s)"
            # the full step's own PhaseTimers split, under the table's names (its move is move + eddy + PSIC)
            full_step_names = {"full_step": "full_step", "move": "move_eddy_psic", "sort": "sort",
                               "collide": f"collide_{FULL_STEP_SCHEME}",
                               "substeps_per_parcel_step": "eddy_substeps_per_parcel",
                               "eddies_per_parcel_step": "eddies_per_parcel",
                               "accepted_per_parcel_step": "accepted_per_parcel"}
            _try(row, skipped, f"full_step {label}", full_step_names, measure.measure_full_step, parcels, threads,
                 steps=steps)
            for scheme in SCHEMES:
                if scheme != FULL_STEP_SCHEME:
                    _try(row, skipped, f"collide_{scheme} {label}", {"collide": f"collide_{scheme}"},
                         measure.measure_collide, scheme, parcels, threads, steps=steps)
            for dispersion, name in (("off", "move_drag"), ("eddy", "move_eddy")):
                _try(row, skipped, f"{name} {label}", {"move": name}, measure.measure_move, parcels, threads,
                     dispersion=dispersion, steps=steps)
            row["dispersion"] = _marginal(row.get("move_eddy"), row.get("move_drag"))
            row["psic_accumulation"] = _marginal(row.get("move_eddy_psic"), row.get("move_eddy"))
            table.setdefault(_size_key(parcels), {})[str(threads)] = row
            print(f"  {label}: " + ", ".join(f"{k} {v:.3g}" for k, v in row.items() if v is not None), flush=True)
    return {"table": table, "schemes": list(SCHEMES), "skipped": skipped}


def _try(row: dict, skipped: dict, name: str, names: dict[str, str], measurement, *args, **options) -> None:
    """Run ``measurement(*args, **options)`` and copy its figures into ``row`` as ``names`` renames them;
    a failure goes to ``skipped[name]`` and the harness goes on."""
    try:
        result = measurement(*args, **options)
        row.update({new: result[old] for old, new in names.items()})
    except Skipped as why:
        skipped[name] = str(why)
    except Exception as error:  # a kernel mid-edit: report the section, keep the harness going
        skipped[name] = f"{type(error).__name__}: {str(error).strip().splitlines()[0][:300]}"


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
def run(sizes, threads_list=(1, 2), *, quick: bool = False, peer: bool = True, stream: bool = True) -> dict:
    """Run every section and return the results dict (what ``bench/results.json`` holds)."""
    began = time.perf_counter()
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
    results["schemes"] = kernels["schemes"]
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
    results["wall_s"] = time.perf_counter() - began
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
        from measure import measure_move

        # drag + gravity + walls + two-way sources (DPMFoam's coupled cloud), no dispersion, 1 thread; the
        # whole step (move + PSIC + the sort foamcouple run does every step), and its move phase alone
        drag_step = measure_move(drag["parcels"], 1, dispersion="off", psic=True)
        ours["step_drag_psic"], ours["move_drag_psic"] = drag_step["step"], drag_step["move"]
        results["ratio_vs_dpmfoam"] = ours["step_drag_psic"] / drag["parcel_steps_per_s"]
        results["ratio_vs_dpmfoam_move_only"] = ours["move_drag_psic"] / drag["parcel_steps_per_s"]
    except Exception as error:
        skipped["ratio_vs_dpmfoam"] = f"{type(error).__name__}: {error}"
    if dem is not None:
        try:
            from measure import measure_full_step
            from problem import DT

            ours["full_step"] = measure_full_step(dem["parcels"], 1)["full_step"]
            # per parcel-step, each at its own step (ours 2 ms, DEM's 2e-5 s): the conservative ratio (the key)
            results["ratio_vs_dpmfoam_collisions"] = ours["full_step"] / dem["parcel_steps_per_s"]
            # per simulated parcel-second (the same physical time) and per DEM move-collide sub-step
            results["ratio_vs_dpmfoam_collisions_simulated_time"] = (
                ours["full_step"] * DT / dem["parcel_seconds_per_s"])
            results["ratio_vs_dpmfoam_collisions_per_dem_substep"] = ours["full_step"] / dem["parcel_substeps_per_s"]
        except Exception as error:
            skipped["ratio_vs_dpmfoam_collisions"] = f"{type(error).__name__}: {error}"
    results["ours_at_peer_sizes"] = ours


# --- the table --------------------------------------------------------------------------------------
def _phases(schemes) -> tuple[tuple[str, str], ...]:
    """(key, label) of the table's rows, in step order."""
    return (("move_drag", "move: drag+gravity+walls"), ("move_eddy", "move: + eddy dispersion"),
            ("move_eddy_psic", "move: + eddy + PSIC"), ("dispersion", "  eddy dispersion alone*"),
            ("psic_accumulation", "  PSIC accumulation alone*"), ("sort", "sort"),
            *((f"collide_{s}", f"collide {s}") for s in schemes),
            ("full_step", "FULL STEP"))


def print_table(results: dict) -> None:
    print()
    print(f"foamcouple bench — {results['date']} — {results['cpu_model']}, nproc {results['nproc']}")
    print("problem: bench/problem.py (seed riser scaled to ~20 parcels per cell, surrogate k-epsilon gas, dt 2 ms);"
          " timing: bench/measure.py (Tracker.step + PhaseTimers)")
    threads_list = results["threads"]
    header = f"{'phase [parcel-steps/s]':<28}" + "".join(
        f"{f'{_size_key(size)} ×{t}':>11}" for size in results["sizes"] for t in threads_list)
    print(header)
    print("-" * len(header))
    for key, label in _phases(results.get("schemes", [])):
        cells = []
        for size in results["sizes"]:
            for t in threads_list:
                value = _rate(results["kernels"], size, t, key)
                cells.append(f"{value:>11.3e}" if value is not None else f"{'—':>11}")
        print(f"{label:<28}" + "".join(cells))
    print("* marginal rate: 1 / (extra seconds per parcel-step) between two move measurements (— : within noise)")
    print("  collide nanbu_babovsky, sort and move: + eddy + PSIC are the full step's own PhaseTimers (the cell"
          " statistics are integrated in the move);"
          " the other schemes' collide, the full step with that scheme")
    print()

    def show(label: str, key: str, fmt: str = ".3g", unit: str = "") -> None:
        value = results.get(key)
        text = format(value, fmt) + unit if isinstance(value, (int, float)) else "— (" + str(
            results["skipped"].get(key, "not run")) + ")"
        print(f"  {label:<56}{text}")

    print(f"headline size {results['headline_parcels']:.0e} parcels")
    show("full step, 1 thread [parcel-steps/s]", "full_step_1thread", ".3e")
    show("full step, 2 threads [parcel-steps/s]", "full_step_2threads", ".3e")
    show("2-thread speed-up", "speedup_2threads", ".2f", "×")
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
    peer = results.get("dpmfoam")
    if peer:
        for label in ("drag", "collisions"):
            if label in peer:
                r = peer[label]
                print(f"  DPMFoam {label:<11} {r['parcels']:>7} parcels {r['cells']:>6} cells dt {r['dt']:.0e} s: "
                      f"{r['parcel_steps_per_s']:.3e} parcel-steps/s"
                      + (f" ({r['dem_subcycles_per_step']:.0f} DEM sub-steps/step)" if r["dem_subcycles_per_step"] else ""))
    ours = results.get("ours_at_peer_sizes") or {}
    for key, label in (("step_drag_psic", "ours, drag+PSIC step, 1 thread"), ("full_step", "ours, full step, 1 thread")):
        if key in ours:
            print(f"  {label:<56}{ours[key]:.3e} parcel-steps/s")
    show("ratio vs DPMFoam, drag (our whole step, 1 thread)", "ratio_vs_dpmfoam", ".1f", "×")
    show("  (our move phase alone)", "ratio_vs_dpmfoam_move_only", ".1f", "×")
    show("ratio vs DPMFoam DEM, per parcel-step (the key)", "ratio_vs_dpmfoam_collisions", ".1f", "×")
    show("ratio vs DPMFoam DEM, per simulated parcel-second", "ratio_vs_dpmfoam_collisions_simulated_time", ".0f", "×")
    show("ratio vs DPMFoam DEM, per DEM move-collide sub-step", "ratio_vs_dpmfoam_collisions_per_dem_substep",
         ".1f", "×")
    print("  (DPMFoam's DEM must resolve each contact: 2e-5 s steps, each sub-cycled; our DSMC step is 2 ms, so one of"
          " our parcel-steps covers 100 of its steps of simulated time)")
    print_targets(results)
    if results["skipped"]:
        print("skipped:")
        for name, why in results["skipped"].items():
            print(f"  {name}: {why}")


#: Issue 6's targets: (label, key, bound, True when the figure must be at least the bound).
TARGETS = (("full step, 1 thread >= 1e7 parcel-steps/s", "full_step_1thread", 1e7, True),
           ("full step, 2 threads >= 1.7x 1 thread", "speedup_2threads", 1.7, True),
           (">= 20x DPMFoam, drag", "ratio_vs_dpmfoam", 20.0, True),
           (">= 20x DPMFoam, collisions (per parcel-step)", "ratio_vs_dpmfoam_collisions", 20.0, True),
           ("cost per parcel-step 1e7 / 1e5 <= 1.5", "cost_ratio_1e7_vs_1e5", 1.5, False),
           ("bytes of state per parcel <= 160", "bytes_per_parcel", 160, False))


def print_targets(results: dict) -> None:
    """Each target: met, or missed by what factor (figure over bound, or bound over figure)."""
    print("targets (issue 6):")
    for label, key, bound, at_least in TARGETS:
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
