"""``foamcouple study``: run a scene over parcel counts, time steps and a grid of scene keys.

Per run it records the wall time, the key outputs of ``summary.json`` with their Monte Carlo standard
errors (batch means), and the error against the finest run of its group (most parcels, smallest Δt,
same physics keys). Writes ``study.csv``, ``error_vs_time.png`` (log–log) and one
``sweep_<key>.png`` per swept physics key (error bars ±2 SE); each plot's title names the study directory, the
swept keys and the base scene's settings. Runs whose ``summary.json`` exists and whose case was set up
from the same fully resolved scene are not run again, so an interrupted study resumes, and a study rerun
with other base overrides reruns every run whose scene changed.
"""

from __future__ import annotations

import argparse
import csv
import io
import itertools
import json
import math
import sys
from pathlib import Path

from foamcouple import atomic, verbs
from foamcouple.errors import FoamcoupleError, one_line
from foamcouple.foam.casedir import output_dir
from foamcouple.post import plots
from foamcouple.scene import load_scene, parse_override, read_case_scene

NUMERICAL_KEYS = ("particles.parcels", "particles.dt")
OUTPUTS = ("alpha_bottom_over_top", "alpha_wall_over_core_2.5", "alpha_wall_over_core_4",
           "dp_total_Pa", "solids_holdup_mean_kg")


def _values(text: str, key: str) -> list:
    if not text:
        raise FoamcoupleError(f"--vary {key}= needs at least one value")
    return [parse_override(f"{key}={item}")[1] for item in text.split(",")]


def study_grid(args: argparse.Namespace) -> list[dict]:
    """The list of override dicts, one per run: the cartesian product of every swept key."""
    axes: dict[str, list] = {}
    if args.parcels:
        axes["particles.parcels"] = _values(args.parcels, "particles.parcels")
    if args.dt:
        axes["particles.dt"] = _values(args.dt, "particles.dt")
    for item in args.vary:
        if "=" not in item:
            raise FoamcoupleError(f"--vary '{item}' must be section.key=v1,v2")
        key, values = item.split("=", 1)
        axes[key.strip()] = _values(values, key.strip())
    keys = list(axes)
    return [dict(zip(keys, combo)) for combo in itertools.product(*axes.values())] or [{}]


def _run_name(index: int, overrides: dict) -> str:
    parts = [f"{k.split('.')[-1]}={v}" for k, v in overrides.items()]
    return f"run{index:03d}" + ("_" + "_".join(parts) if parts else "").replace("/", "-")


def _finest(runs: list[dict], run: dict) -> dict:
    """The reference of a run: same physics keys, most parcels, smallest dt."""
    physics = {k: v for k, v in run["overrides"].items() if k not in NUMERICAL_KEYS}
    group = [r for r in runs if {k: v for k, v in r["overrides"].items() if k not in NUMERICAL_KEYS} == physics]
    return min(group, key=lambda r: (-r["scene"].particles.parcels, r["scene"].particles.dt))


def run_study(args: argparse.Namespace) -> list[dict]:
    base = [str(o) for o in args.overrides]
    out = Path(args.output or f"study-{Path(args.scene).stem}")
    runs = []
    for index, overrides in enumerate(study_grid(args)):
        texts = base + [f"{k}={json.dumps(v) if isinstance(v, str) else v}" for k, v in overrides.items()]
        scene = load_scene(args.scene, texts)  # validate every run before running any
        runs.append({"name": _run_name(index, overrides), "overrides": overrides, "texts": texts, "scene": scene})
    for run in runs:
        run["summary"] = run_or_reuse(run, out / run["name"])
    rows = _table(runs)
    write_csv(out / "study.csv", rows)
    _plots(out, runs, rows, load_scene(args.scene, base))
    print(f"foamcouple: study of {len(runs)} runs in {out}: " + ", ".join(p.name for p in sorted(out.glob("*.csv")) +
                                                                   sorted(out.glob("*.png"))))
    return rows


def run_or_reuse(run: dict, case: Path) -> dict:
    """The run's summary.json: the one in ``case`` when the case was set up from the run's very scene, else
    after :func:`run_one` (so an interrupted study or validation resumes)."""
    summary = output_dir(case) / "summary.json"
    if not (summary.is_file() and same_scene(case, run["scene"])):
        run_one(run, case)
    return json.loads(summary.read_text())


def run_one(run: dict, case: Path) -> None:
    """setup (from the run's validated scene), run, post: a step's error is its one line, then the study stops
    naming the run and the step; a run that did not converge is said and kept (its row says converged = 0)."""
    steps = (("setup", lambda: verbs.setup(run["scene"], case, force=True)), ("run", lambda: verbs.run(case)),
             ("post", lambda: verbs.post(case)))
    for step, call in steps:
        try:
            result = call()
        except FoamcoupleError as exc:
            print(f"foamcouple: {one_line(str(exc))}", file=sys.stderr)
        except KeyboardInterrupt:
            print(f"foamcouple: {verbs.INTERRUPTED}", file=sys.stderr)
        else:
            if step == "run" and result is False:
                print(f"foamcouple: study run {run['name']} did NOT converge; its row says so (converged = 0)")
            continue
        raise FoamcoupleError(f"study run {run['name']} failed at '{step}' (see its case directory)")


def same_scene(case: Path, scene) -> bool:
    """Whether ``case`` was set up from exactly ``scene`` (every resolved key, not just the run's label):
    a study rerun with other base overrides, another scene file or changed defaults reruns the run."""
    try:
        return read_case_scene(case).to_dict() == scene.to_dict()
    except FoamcoupleError:
        return False


def _flat(summary: dict) -> dict[str, float]:
    flat = {k: summary.get(k) for k in ("alpha_bottom_over_top", "dp_total_Pa", "solids_holdup_mean_kg")}
    for height, value in (summary.get("alpha_wall_over_core") or {}).items():
        flat[f"alpha_wall_over_core_{float(height):g}"] = value
    errors = summary.get("standard_errors", {})
    flat |= {f"{k}_se": errors.get(k) for k in OUTPUTS}
    return flat


def _table(runs: list[dict]) -> list[dict]:
    rows = []
    for run in runs:
        ref = _flat(_finest(runs, run)["summary"])
        values = _flat(run["summary"])
        row = {"run": run["name"], **{k: v for k, v in run["overrides"].items()},
               "parcels": run["scene"].particles.parcels, "dt": run["scene"].particles.dt,
               "wall_time_s": run["summary"].get("wall_time_s"), "converged": run["summary"].get("converged")}
        for key in OUTPUTS:
            value, reference = values.get(key), ref.get(key)
            row[key] = value
            row[f"{key}_se"] = values.get(f"{key}_se")
            ok = value is not None and reference not in (None, 0)
            row[f"{key}_error"] = abs(value - reference) / abs(reference) if ok else None
        rows.append(row)
    return rows


def write_csv(path: Path, rows: list[dict]) -> None:
    columns = list(dict.fromkeys(k for row in rows for k in row))
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns)
    writer.writeheader()
    writer.writerows(rows)
    atomic.write_text(path, buffer.getvalue())


def _plots(out: Path, runs: list[dict], rows: list[dict], base) -> None:
    """The study's plots; ``base``: the scene without the swept keys (its settings go into the titles)."""
    plt = plots.pyplot()
    every = list(dict.fromkeys(k for r in runs for k in r["overrides"]))
    about = f"{len(runs)} runs, swept {', '.join(every) or 'nothing'}; base {plots.settings(base)}"
    if any(k in r["overrides"] for r in runs for k in NUMERICAL_KEYS):
        _plot_error_vs_time(plt, out, rows, about)
    swept = [k for k in every if k not in NUMERICAL_KEYS]
    for key in swept:
        _plot_sweep(plt, out, runs, rows, key, [k for k in every if k != key], about)  # a line per parcels, dt too


def _plot_error_vs_time(plt, out: Path, rows: list[dict], about: str) -> None:
    """Log–log error against the finest run of each group versus wall time, one marker per output."""
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
    for key, marker in zip(OUTPUTS, "osD^v"):
        points = [(r["wall_time_s"], r[f"{key}_error"], r.get(f"{key}_se") and r[f"{key}_se"] / abs(r[key]))
                  for r in rows if r.get(f"{key}_error") and r.get("wall_time_s") and r.get(key)]
        if not points:
            continue
        times, errors, noise = zip(*points)
        line = ax.loglog(times, errors, marker, label=f"{key}")[0]
        ax.loglog(times, [n or math.nan for n in noise], marker, mfc="none", color=line.get_color(), alpha=0.6)
    ax.set_xlabel("wall time [s]")
    ax.set_ylabel("relative error vs finest run (filled), MC standard error (open)")
    ax.grid(True, which="both", alpha=0.3)
    plots.title(ax, "error against the finest run of each group", out, about)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    plots.save(plt, fig, out / "error_vs_time.png")


def _plot_sweep(plt, out: Path, runs: list[dict], rows: list[dict], key: str, others: list[str], about: str) -> None:
    """The key outputs against one swept key, ±2 SE bars; one line per combination of the other swept keys."""
    values = list(dict.fromkeys(r["overrides"][key] for r in runs))
    groups: dict[tuple, list[int]] = {}
    for index, run in enumerate(runs):
        groups.setdefault(tuple(run["overrides"].get(k) for k in others), []).append(index)
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8))
    for ax, output in zip(axes, ("alpha_bottom_over_top", "alpha_wall_over_core_4", "dp_total_Pa")):
        for number, (combo, members) in enumerate(groups.items()):
            x = [values.index(runs[i]["overrides"][key]) for i in members]
            y = [rows[i].get(output) if rows[i].get(output) is not None else math.nan for i in members]
            err = [plots.SE_FACTOR * (rows[i].get(f"{output}_se") or 0.0) for i in members]
            label = ", ".join(f"{k.split('.')[-1]}={v}" for k, v in zip(others, combo))
            ax.errorbar(x, y, yerr=err, marker="os^vD"[number % 5], capsize=3, label=label or None,
                        color=plt.cm.tab10(number % 10))
        ax.set_xticks(range(len(values)), [str(v) for v in values])
        ax.set_xlabel(key)
        ax.set_title(f"{output} (error bars ±2 SE)", fontsize=9)
        ax.grid(True, alpha=0.3)
    if axes[0].get_legend_handles_labels()[0]:
        axes[-1].legend(fontsize=6, loc="center left", bbox_to_anchor=(1.02, 0.5))
    fig.suptitle(f"{Path(out).resolve().name}: {about}", fontsize=9)
    plots.save(plt, fig, out / f"sweep_{key.replace('.', '_')}.png")
