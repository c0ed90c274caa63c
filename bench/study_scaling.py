"""The scaling of ``foamcouple study`` on Dask (issue 14, item 3): the same study timed in-process, on
``--workers 1``, on ``--workers 2`` and against a scheduler and workers started as separate processes
(``dask scheduler`` + ``dask worker --nthreads 1``, as on a cluster; ``--cluster-workers`` of them).

A benchmark, not a test (STYLE point 10): it prints a table and writes JSON; nothing asserts on speed. Each
mode runs ``python -m foamcouple.cli study`` in a fresh directory (so no run is reused), after one untimed
warm-up run that fills Numba's cache. Figures:

* ``wall_s`` per mode (the study command's wall time; for ``scheduler`` the scheduler and workers were
  started before the clock, as a cluster's are);
* ``speedup_workers2`` = wall(workers 1) / wall(workers 2), ``speedup_vs_in_process`` = wall(in-process) /
  wall(workers 2);
* ``overhead_per_run_s`` = (wall(workers 1) − wall(in-process)) / runs: what the Dask path costs per run
  (cluster start, worker imports and kernel loads spread over the runs, the scheduling);
* ``identical``: whether every mode's study.csv holds the in-process figures (wall times aside).

The study is the scene with ``--vary`` axes as ``foamcouple study`` takes them, or ``--runs N`` seeds
(``run.seed=1..N``) when no ``--vary`` is given; trailing ``section.key=value`` items are its base overrides.
Example (tiny, a minute or two): ``bench/study_scaling.py --runs 4 riser particles.parcels=300
coupling.max_iterations=2 gas.max_iterations=60 geometry.cells_axial=40 geometry.cells_radial=6
coupling.warmup_time=0.2 coupling.rewarm_time=0.1 coupling.averaging_time=0.2``.
"""

from __future__ import annotations

import argparse
import csv
import datetime
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from dask_processes import dask_processes  # noqa: E402
from run import _cpu_model  # noqa: E402  (make bench's machine description)

MODES = ("in_process", "workers1", "workers2", "scheduler")


def _study(scene: str, out: Path, axes: list[str], overrides: list[str], engine: list[str]) -> float:
    """Wall time [s] of one ``foamcouple study`` command (its output in ``out``.log)."""
    command = [sys.executable, "-m", "foamcouple.cli", "study", scene, "-o", str(out), *axes, *engine, *overrides]
    start = time.perf_counter()
    with open(f"{out}.log", "w") as log:
        proc = subprocess.run(command, stdout=log, stderr=subprocess.STDOUT, check=False)
    wall = time.perf_counter() - start
    if proc.returncode not in (0, 3):
        raise SystemExit(f"study_scaling: '{' '.join(command)}' failed (exit {proc.returncode}); see {out}.log")
    return wall


def _figures(out: Path) -> list[dict]:
    """study.csv without its wall times."""
    with open(out / "study.csv") as handle:
        return [{k: v for k, v in row.items() if k != "wall_time_s"} for row in csv.DictReader(handle)]


def measure(scene: str, axes: list[str], overrides: list[str], runs: int, directory: Path,
            modes: list[str], cluster_workers: int) -> dict:
    warm = directory / "warm-up"
    _study(scene, warm, [], overrides, [])  # fills Numba's cache: no mode pays the compilation
    results: dict = {"modes": {}}
    for mode in modes:
        out = directory / mode
        if mode == "scheduler":
            with dask_processes(directory / "dask", cluster_workers) as cluster:
                wall = _study(scene, out, axes, overrides, ["--scheduler", cluster.address])
        else:
            engine = {"in_process": [], "workers1": ["--workers", "1"], "workers2": ["--workers", "2"]}[mode]
            wall = _study(scene, out, axes, overrides, engine)
        results["modes"][mode] = {"wall_s": wall, "wall_per_run_s": wall / runs}
        print(f"study_scaling: {mode:10s} {wall:8.1f} s  ({wall / runs:.2f} s per run)", flush=True)
    walls = {mode: entry["wall_s"] for mode, entry in results["modes"].items()}
    if "workers1" in walls and "workers2" in walls:
        results["speedup_workers2"] = walls["workers1"] / walls["workers2"]
    if "in_process" in walls and "workers2" in walls:
        results["speedup_vs_in_process"] = walls["in_process"] / walls["workers2"]
    if "in_process" in walls and "workers1" in walls:
        results["overhead_per_run_s"] = (walls["workers1"] - walls["in_process"]) / runs
    reference = _figures(directory / modes[0])
    results["identical"] = all(_figures(directory / mode) == reference for mode in modes)
    return results


def _run_count(axes: list[str], runs: int) -> int:
    count = 1
    for axis in axes[1::2]:
        count *= len(axis.split("=", 1)[1].split(","))
    return count if axes else runs


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scene", help="built-in scene or TOML file of the study")
    parser.add_argument("overrides", nargs="*", metavar="section.key=value", help="base overrides of every run")
    parser.add_argument("--runs", type=int, default=4, help="runs (run.seed=1..N) when no --vary is given")
    parser.add_argument("--vary", action="append", default=[], metavar="section.key=v1,v2",
                        help="a study axis, as foamcouple study takes it (repeat)")
    parser.add_argument("--modes", default=",".join(MODES), help=f"comma-separated, of {', '.join(MODES)}")
    parser.add_argument("--cluster-workers", type=int, default=2,
                        help="dask worker processes of the scheduler mode (default 2)")
    parser.add_argument("--directory", default=None, help="where the studies go (default: a temporary directory)")
    parser.add_argument("--output", default="bench/study_scaling.json", help="JSON file to write")
    args = parser.parse_args(argv)
    modes = [m for m in args.modes.split(",") if m]
    unknown = [m for m in modes if m not in MODES]
    if unknown:
        parser.error(f"--modes {unknown[0]}: valid are {', '.join(MODES)}")
    axes = [item for vary in args.vary for item in ("--vary", vary)] or ["--vary", "run.seed=" + ",".join(
        str(seed) for seed in range(1, args.runs + 1))]
    runs = _run_count(axes, args.runs)
    directory = Path(args.directory or tempfile.mkdtemp(prefix="study-scaling-"))
    directory.mkdir(parents=True, exist_ok=True)
    print(f"study_scaling: {runs} runs of {args.scene} {' '.join(args.overrides)} in {directory}", flush=True)
    results = {"date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
               "nproc": os.cpu_count(), "cpu_model": _cpu_model(), "load_average": os.getloadavg(),
               "scene": args.scene, "overrides": args.overrides, "axes": axes, "runs": runs,
               "cluster_workers": args.cluster_workers, "directory": str(directory)}
    results |= measure(args.scene, axes, args.overrides, runs, directory, modes, args.cluster_workers)
    results["load_average_end"] = os.getloadavg()  # other jobs on the machine inflate the parallel modes most
    for key in ("speedup_workers2", "speedup_vs_in_process", "overhead_per_run_s", "identical"):
        if key in results:
            print(f"study_scaling: {key} = {results[key]:.3g}" if not isinstance(results[key], bool)
                  else f"study_scaling: {key} = {results[key]}")
    Path(args.output).parent.mkdir(parents=True, exist_ok=True)
    Path(args.output).write_text(json.dumps(results, indent=2) + "\n")
    print(f"study_scaling: wrote {args.output}")
    return results


if __name__ == "__main__":
    main()
