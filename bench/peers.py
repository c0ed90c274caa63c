"""The peers in one window (``make bench-peers``, and the peers section of ``make bench``): every ratio to a peer
from measurements interleaved with ours, on CPU time both sides.

- **SPARTA** (``bench/peer_sparta.py``: its ``in.collide``, built from a source at hand) against the box matched
  to it (``bench/box_problem.py``, the default scheme, 1 thread): PAIRS pairs (SPARTA, ours) at 1e5, then
  PAIRS at 1e6 with SPARTA's ``reorder 10`` (``SPARTA_RUNS``; each side runs the same steps). SPARTA's CPU time
  of its timed run against the box's process CPU time of its phases; ``box_ratio_vs_sparta_<size>`` is the
  median of the pairs' ratios (ours over SPARTA's particle-steps/s), ``_spread`` their [min, max]. Without a
  source, or when it does not build, both keys are None with the reason (how to provide the source).
- **DPMFoam** (``bench/peer_dpmfoam.py``: its particle part, drag only, CPU time) against our drag + PSIC step
  and our full default step at the same parcel and cell counts (``bench/measure.py``, 1 thread, process CPU
  time): PAIRS rounds (DPMFoam, ours drag + PSIC, ours full step), each DPMFoam run the peer of the two of ours
  that follow it: ``ratio_vs_dpmfoam`` (and ``_move_only``: our move phase) and ``ratio_full_step_vs_dpmfoam``,
  medians of the rounds, with ``_spread``. Then one pair (DPMFoam with DEM collisions, our full step at its
  size) for ``ratio_vs_dpmfoam_collisions`` and its two other normalisations.

A pair's two members run back to back, so a slow spell of a shared machine falls mostly on one pair, and
the median discards it. ``--quick`` runs tiny sizes, QUICK_PAIRS pairs.
"""

from __future__ import annotations

from statistics import median

#: pairs (rounds for DPMFoam) behind each ratio
PAIRS, QUICK_PAIRS = 3, 2
#: SPARTA in.collide per size: its grid (x, y, z: 10 particles per cell, as SPARTA's bench logs), timed steps
#: (each ~5e7 particle-steps, a few seconds), reorder interval (issue 13: ``reorder 10`` at 1e6)
SPARTA_RUNS = {"1e5": {"grid": (20, 20, 25), "steps": 500, "reorder": 0},
               "1e6": {"grid": (40, 50, 50), "steps": 50, "reorder": 10}}
#: --quick: the grids of box_problem.QUICK_CELLS, enough steps for a few ticks of CPU time
QUICK_SPARTA_RUNS = {"1e5": {"grid": (6, 6, 6), "steps": 500, "reorder": 0},
                     "1e6": {"grid": (8, 8, 8), "steps": 500, "reorder": 10}}
#: DPMFoam's drag-only problem (parcels, steps) and its DEM one (parcels, steps, dt), full and --quick
DPMFOAM_DRAG, QUICK_DPMFOAM_DRAG = (20_000, 30), (5_000, 12)
DPMFOAM_DEM, QUICK_DPMFOAM_DEM = (2_000, 6, 2e-5), (500, 4, 2e-5)


def peers_section(results: dict, *, quick: bool, sparta: bool, sparta_src: str | None, dpmfoam: bool) -> None:
    """Both peers into ``results`` (module docstring); what cannot run goes to ``results['skipped']``;
    ``sparta_src`` None: ``$SPARTA_SRC``."""
    if sparta:
        print("peers: SPARTA in.collide interleaved with the matched box", flush=True)
        sparta_pairs(results, quick=quick, sparta_src=sparta_src)
    else:
        for key in ("box_ratio_vs_sparta_1e5", "box_ratio_vs_sparta_1e6"):
            results[key] = None
            results["skipped"][key] = "--no-peer"
    if dpmfoam:
        print("peers: DPMFoam interleaved with our drag + PSIC and full steps", flush=True)
        dpmfoam_pairs(results, quick=quick)
    else:
        for key in ("ratio_vs_dpmfoam", "ratio_full_step_vs_dpmfoam", "ratio_vs_dpmfoam_collisions"):
            results[key] = None
            results["skipped"][key] = "--no-dpmfoam (or --no-peer)"


def sparta_pairs(results: dict, *, quick: bool, sparta_src: str | None) -> None:
    """``results['sparta']`` (the build and every pair) and ``box_ratio_vs_sparta_<size>`` (module docstring)."""
    import box_problem
    import peer_sparta
    from problem import FULL_STEP_SCHEME

    runs = QUICK_SPARTA_RUNS if quick else SPARTA_RUNS
    for size in runs:
        results[f"box_ratio_vs_sparta_{size}"] = None
    try:
        source = peer_sparta.resolve_source(sparta_src)
        print(f"  SPARTA {source.kind} {source.path} ({source.key}): building or reusing its serial build", flush=True)
        binary = peer_sparta.build(source)
    except peer_sparta.SpartaUnavailable as why:
        for size in runs:
            results["skipped"][f"box_ratio_vs_sparta_{size}"] = str(why)
        results["sparta"] = {"skipped": str(why)}
        print(f"  skipped: {why}", flush=True)
        return
    sparta = results["sparta"] = {"source": str(source.path), "kind": source.kind, "key": source.key,
                                  "commit": source.commit, "binary": str(binary), "sizes": {}}
    cells = box_problem.QUICK_CELLS if quick else box_problem.CELLS
    for size, run in runs.items():
        theirs, ours = [], []
        try:
            for _ in range(QUICK_PAIRS if quick else PAIRS):
                theirs.append(peer_sparta.run_collide(binary, run["grid"], run["steps"], reorder=run["reorder"]))
                ours.append(box_problem.measure_box(cells[size], FULL_STEP_SCHEME, 1, steps=run["steps"]))
                print(f"  {size}: SPARTA {theirs[-1]['rate_cpu']:.3e}, ours {ours[-1]['rate']:.3e} particle-steps/s"
                      f" (CPU): {ours[-1]['rate'] / theirs[-1]['rate_cpu']:.2f}x", flush=True)
        except Exception as error:  # SPARTA or the box failed mid-run: report it, keep the harness going
            results["skipped"][f"box_ratio_vs_sparta_{size}"] = f"{type(error).__name__}: {error}"
            continue
        ratios = [o["rate"] / t["rate_cpu"] for t, o in zip(theirs, ours)]
        sparta["sizes"][size] = {
            "pairs": len(ratios), "sparta": theirs, "ours": ours, "ratios": ratios,
            "sparta_rate_cpu": median(t["rate_cpu"] for t in theirs), "ours_rate": median(o["rate"] for o in ours),
            "ns_wall_box_phases": {phase: median(t["ns_wall"].get(section, 0.0) for t in theirs)
                                   for phase, section in peer_sparta.BOX_SECTIONS.items()}}
        results[f"box_ratio_vs_sparta_{size}"] = median(ratios)
        results[f"box_ratio_vs_sparta_{size}_spread"] = [min(ratios), max(ratios)]


def dpmfoam_pairs(results: dict, *, quick: bool) -> None:
    """``results['dpmfoam']`` (every round) and the DPMFoam ratios (module docstring)."""
    from measure import measure_full_step, measure_move
    from peer_dpmfoam import PeerProblem, particle_throughput
    from problem import DT

    skipped = results["skipped"]
    parcels, steps = QUICK_DPMFOAM_DRAG if quick else DPMFOAM_DRAG
    rounds: list[dict] = []
    failure = None
    try:
        for _ in range(QUICK_PAIRS if quick else PAIRS):
            peer = particle_throughput(PeerProblem(parcels=parcels, steps=steps))
            # drag + gravity + walls + two-way sources (DPMFoam's coupled cloud), no dispersion; its whole step
            # (move + PSIC + the sort foamcouple run does every step) and its move phase alone
            drag = measure_move(parcels, 1, dispersion="off", psic=True)
            full = measure_full_step(parcels, 1)
            rounds.append({"dpmfoam": peer, "step_drag_psic": drag["step_cpu"], "move_drag_psic": drag["move_cpu"],
                           "full_step": full["step_cpu"]})
            print(f"  DPMFoam {peer['parcel_steps_per_s']:.3e}, ours drag + PSIC {drag['step_cpu']:.3e}, full step "
                  f"{full['step_cpu']:.3e} parcel-steps/s (CPU)", flush=True)
    except Exception as error:  # no OpenFOAM, or DPMFoam failed: say so, keep the rest
        failure = f"{type(error).__name__}: {error}"
    results["dpmfoam"] = {"rounds": rounds, "failure": failure}
    for key, ours in (("ratio_vs_dpmfoam", "step_drag_psic"), ("ratio_vs_dpmfoam_move_only", "move_drag_psic"),
                      ("ratio_full_step_vs_dpmfoam", "full_step")):
        ratios = [r[ours] / r["dpmfoam"]["parcel_steps_per_s"] for r in rounds]
        results[key] = median(ratios) if ratios else None
        results[f"{key}_spread"] = [min(ratios), max(ratios)] if ratios else None
        if not ratios:
            skipped[key] = failure
    results["ratio_vs_dpmfoam_collisions"] = None
    parcels, steps, dt = QUICK_DPMFOAM_DEM if quick else DPMFOAM_DEM
    try:
        dem = particle_throughput(PeerProblem(parcels=parcels, steps=steps, dt=dt, collisions=True))
        full = measure_full_step(parcels, 1)["step_cpu"]
    except Exception as error:
        skipped["ratio_vs_dpmfoam_collisions"] = f"{type(error).__name__}: {error}"
        return
    results["dpmfoam"]["collisions"] = {**dem, "ours_full_step": full}
    # per parcel-step, each at its own step (ours 2 ms, DEM's 2e-5 s): the conservative ratio (the key); per
    # simulated parcel-second (the same physical time) and per DEM move-collide sub-step
    results["ratio_vs_dpmfoam_collisions"] = full / dem["parcel_steps_per_s"]
    results["ratio_vs_dpmfoam_collisions_simulated_time"] = full * DT / dem["parcel_seconds_per_s"]
    results["ratio_vs_dpmfoam_collisions_per_dem_substep"] = full / dem["parcel_substeps_per_s"]
