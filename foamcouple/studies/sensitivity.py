"""``foamcouple sensitivity``: global sensitivity of a scene's results to uncertain inputs, with error bars
(issue 14).

Sobol' indices by SALib (Herman & Usher 2017): Saltelli's (2002) sampling scheme on a scrambled Sobol'
sequence (``SALib.sample.sobol``: N (D + 2) runs for D inputs, no second-order indices), first-order S1 and
total ST indices by the Jansen / Saltelli et al. (2010) estimators with bootstrap confidence intervals
(``SALib.analyze.sobol``; a fixed ``--seed`` gives the same sample and the same intervals). Each input is a
scene key with a range, uniform in it (``collisions.restitution=0.8:0.99``; an integer key is rounded).

The runs go through the study's path (:func:`foamcouple.studies.study.run_cases`: in-process, ``--workers N`` or
``--scheduler ADDRESS``; a run whose case holds its very scene is reused, a killed one resumed), one case per
sample in ``<dir>/sample<NNNN>``. Any picklable function of a parameter dict returning a dict of outputs can
be analysed the same way (:func:`sobol_of_function`; the tests use Ishigami's function).

**Run noise.** Every run's output carries its Monte Carlo standard error (``summary.json``'s
``standard_errors``, batch means). For each output the *noise share* is s = mean(SE²) / Var(Y): the part of
the output's variance across the sample that is run noise, not the inputs. Noise independent from run to run
leaves the first-order estimator unbiased but scaled, S1 = (1 − s) S1_f, and lifts every total index,
ST = (1 − s) ST_f + s (Jansen's estimator averages (Y_A − Y_AB)², whose noise is 2 SE²). So an S1 whose
interval lies below the share (S1 + CI < s: the input explains less than the noise does) and an ST whose
interval reaches down to it (ST − CI ≤ s: noise alone gives that much) are marked ``below noise``.

Writes ``sensitivity.csv`` (output, input, S1, S1_conf, ST, ST_conf, noise_share, below-noise flags),
``samples.csv`` (each run's inputs, outputs and SEs), ``sensitivity.md`` (the table) and ``sensitivity.png``
(bars with the intervals and the noise share). :func:`run_sensitivity` takes a :class:`SensitivityRequest`, which
the command line builds from its arguments and a Python caller makes itself.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from foamcouple import atomic
from foamcouple.errors import FoamcoupleError, warn
from foamcouple.extras import require
from foamcouple.post.profiles import WALL_CORE_HEIGHTS
from foamcouple.scene import INT_MAX, load_scene, parse_override
from foamcouple.studies.executor import Engine, execute
from foamcouple.studies.study import (MAX_RUNS, OUTPUTS, check_runs, flat_figures, known_once, output_directory,
                                      run_cases, sequence_fields, write_csv)

#: default outputs per scene kind (any other kind: the study's figures)
DEFAULT_OUTPUTS = {"box": ("collision_rate_measured",)}


@dataclass(frozen=True)
class Input:
    """An uncertain input: a scene key, uniform on [low, high]."""

    key: str
    low: float
    high: float


def parse_input(text: str) -> Input:
    """``section.key=LOW:HIGH`` (one-line errors naming the item and the form)."""
    if "=" not in text or text.count(":") != 1:
        raise FoamcoupleError(f"--vary '{text}' must be section.key=LOW:HIGH (e.g. collisions.restitution=0.8:0.99)")
    key, bounds = (part.strip() for part in text.split("=", 1))
    low_text, high_text = bounds.split(":")
    try:
        low, high = float(low_text), float(high_text)
    except ValueError:
        raise FoamcoupleError(f"--vary '{text}': LOW and HIGH must be numbers") from None
    if not (math.isfinite(low) and math.isfinite(high) and low < high):
        raise FoamcoupleError(f"--vary '{text}': needs finite LOW < HIGH")
    parse_override(f"{key}={low}")  # the key's form (section.key)
    return Input(key, low, high)


def problem_of(inputs: Sequence[Input]) -> dict:
    """SALib's problem dict."""
    if len({i.key for i in inputs}) != len(inputs):
        raise FoamcoupleError("--vary: each key at most once")
    return {"num_vars": len(inputs), "names": [i.key for i in inputs], "bounds": [[i.low, i.high] for i in inputs]}


def saltelli_sample(inputs: Sequence[Input], samples: int, seed: int) -> np.ndarray:
    """The N (D + 2) parameter rows of Saltelli's scheme (N = ``samples``, a power of two; at most MAX_RUNS rows,
    counted before any is drawn; ``seed`` >= 0)."""
    if samples < 2 or samples & (samples - 1):
        raise FoamcoupleError(f"--samples {samples}: give a power of two >= 2 (the Sobol' sequence's balance)")
    if samples * (len(inputs) + 2) > MAX_RUNS:
        runs = samples * (len(inputs) + 2)
        raise FoamcoupleError(f"--samples {samples} with {len(inputs)} inputs is {runs:.3g} runs (N (inputs + 2)): "
                              f"at most {MAX_RUNS}: fewer samples")
    if not 0 <= seed <= INT_MAX:
        raise FoamcoupleError(f"--seed {seed}: give an integer from 0 to 2**63 - 1")
    sobol = require("SALib.sample.sobol", "sensitivity")  # the [studies] extra, before any run
    return sobol.sample(problem_of(inputs), samples, calc_second_order=False, seed=seed)


def noise_share(values: np.ndarray, errors: np.ndarray) -> float:
    """mean(SE²) / Var(Y) over the sample: the share of the output's variance that is run noise (nan when a
    run has no SE, as summary.json gives none for dp_total_Pa, or when the output does not vary)."""
    variance = float(np.var(values, ddof=1))
    return float(np.mean(errors**2)) / variance if variance > 0 else math.nan


def analyse(inputs: Sequence[Input], outputs: Sequence[str], results: Sequence[dict], *, resamples: int = 1000,
            confidence: float = 0.95, seed: int = 1) -> list[dict]:
    """Sobol' S1 and ST with their bootstrap CI half-widths per (output, input), from one result dict per
    sample row (``NAME`` and, where known, ``NAME_se``), with the noise share and the below-noise flags. An
    output that some run has no finite value of (no parcel near the wall at 4 m, say) is left out, warned."""
    sobol = require("SALib.analyze.sobol", "sensitivity")
    rows = []
    for output in outputs:
        values = np.array([_number(r.get(output)) for r in results])
        errors = np.array([_number(r.get(f"{output}_se")) for r in results])  # unknown: nan, the share n/a
        if not np.all(np.isfinite(values)):
            warn(f"output {output}: {int(np.sum(~np.isfinite(values)))} of {values.size} runs have no finite value "
                 "(see samples.csv): left out of the indices; more parcels or another output (--outputs)")
            continue
        indices = sobol.analyze(problem_of(inputs), values, calc_second_order=False, num_resamples=resamples,
                                conf_level=confidence, seed=seed)
        share = noise_share(values, errors)
        for index, item in enumerate(inputs):
            row = {"output": output, "input": item.key, "low": item.low, "high": item.high}
            for kind in ("S1", "ST"):
                value, half = float(indices[kind][index]), float(indices[f"{kind}_conf"][index])
                below = value + half < share if kind == "S1" else value - half <= share  # module docstring
                row |= {kind: value, f"{kind}_conf": half, f"{kind}_below_noise": bool(below)}
            rows.append(row | {"noise_share": share, "output_mean": float(np.mean(values)),
                               "output_std": float(np.std(values, ddof=1)), "runs": values.size})
    if not rows:
        raise FoamcoupleError(f"no output with a finite value in every run ({', '.join(outputs)}): see samples.csv; "
                              "more parcels or other outputs (--outputs)")
    return rows


def _number(value) -> float:
    return float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else math.nan


def sobol_of_function(function: Callable[[dict], dict], inputs: Sequence[Input], outputs: Sequence[str],
                      samples: int, engine: Engine, *, seed: int = 1, resamples: int = 1000,
                      confidence: float = 0.95) -> list[dict]:
    """Sobol' indices of a picklable ``function(parameters) -> outputs`` (plain dicts), called through the
    executor on ``engine`` once per Saltelli row."""
    rows = saltelli_sample(inputs, samples, seed)
    parameters = [{i.key: float(v) for i, v in zip(inputs, row)} for row in rows]
    outcomes = execute(function, parameters, [f"sample{n:05d}" for n in range(len(rows))], engine,
                       what="sensitivity")
    failed = [o for o in outcomes if o.failed]
    if failed:
        raise FoamcoupleError(f"{len(failed)} of {len(rows)} sensitivity calls failed (first: {failed[0].error})")
    return analyse(inputs, outputs, [o.result for o in outcomes], resamples=resamples, confidence=confidence,
                   seed=seed)


def summary_outputs(summary: dict) -> dict[str, float]:
    """What a run offers as outputs: the numbers at the top of its summary.json and the study's figures
    (``alpha_wall_over_core_4`` ...), each with ``NAME_se`` where ``standard_errors`` holds one."""
    errors = summary.get("standard_errors") or {}
    found = {k: v for k, v in summary.items() if not isinstance(v, bool) and isinstance(v, (int, float))}
    found |= {k: v for k, v in flat_figures(summary).items() if not k.endswith("_se") and v is not None}
    return found | {f"{k}_se": errors[k] for k in list(found) if math.isfinite(_number(errors.get(k)))}


def _scene_runs(request: SensitivityRequest, inputs: Sequence[Input], rows: np.ndarray) -> list[dict]:
    """One study run per Saltelli row: the base overrides, then the row's values (integer keys rounded);
    every scene resolved, and so checked, before any runs."""
    base = [str(o) for o in request.overrides]
    template = load_scene(request.scene, base).to_dict()
    runs = []
    for number, row in enumerate(rows):
        values = {}
        for item, value in zip(inputs, row):
            section, key = item.key.split(".", 1)
            current = template.get(section, {}).get(key)
            integer = isinstance(current, int) and not isinstance(current, bool)
            values[item.key] = round(value) if integer else float(value)
        texts = base + [f"{k}={v!r}" for k, v in values.items()]
        runs.append({"name": f"sample{number:04d}", "overrides": values, "texts": texts,
                     "scene": load_scene(request.scene, texts)})
    return runs


#: the numbers each kind of summary.json may hold at its top (and the study's flat figures), by what it
#: describes: README "summary.json" (tests/smoke/test_summary_keys.py holds the table against real summaries,
#: tests/unit/studies/test_sensitivity_outputs.py these against the table). Some appear only in some runs (a two-way
#: riser's budget residuals, a pipe's dp_dz, Haff's tau): those are checked again after the runs.
SUMMARY_NUMBERS = {
    "riser": ("outer_iterations", "outer_iteration", "dp_total_Pa", "dp_gas_only_Pa", "dp_solids_weight_Pa",
              "dp_solids_acceleration_Pa",
              "dp_drag_on_gas_Pa", "dp_particle_wall_stress_Pa", "dp_pressure_force_on_particles_Pa",
              "dp_gas_wall_shear_change_Pa", "dp_budget_residual_Pa", "drag_budget_residual_Pa", "solids_holdup_kg",
              "solids_holdup_mean_kg", "mass_injected_kg", "mass_left_kg", "mass_balance_error", "parcels_lost",
              "parcel_weight", "parcels_resident", "particle_time_s", "wall_time_s", "alpha_mean",
              "alpha_bottom_over_top", *(f"alpha_wall_over_core_{h:g}" for h in WALL_CORE_HEIGHTS)),
    "gas": ("iterations", "Uc_over_Ub", "dp_dz", "dp_total_Pa", "wall_time_s"),
    "box": ("parcel_weight", "parcels", "parcels_per_cell", "number_density", "volume_fraction", "g0", "steps", "dt",
            "end_time", "initial_temperature", "final_temperature", "nu_dt", "collision_rate_measured",
            "collision_rate_theory", "collision_rate_ratio", "collision_rate_tolerance", "parcel_collisions",
            "mean_sub_cycles", "wall_time", "threads", "parcel_steps_per_second_collide", "haff_tau_theory",
            "haff_tau_fit", "haff_tau_ratio"),
}


def summary_kind(scene) -> str | None:
    """Which summary.json ``scene`` writes (SUMMARY_NUMBERS' key): a box, a riser with particles and a gas, the
    gas alone; None for a scene kind of a plug-in, whose summary foamcouple does not know."""
    if scene.scene.kind == "box":
        return "box"
    if scene.scene.kind not in ("riser", "vertical_pipe", "pipe") or not scene.has_gas:
        return None
    return "riser" if scene.has_particles else "gas"


def check_outputs(names: Sequence[str] | None, scene) -> list[str]:
    """``--outputs`` (None: the kind's defaults) before any run: given, each once, each a number the scene's
    summary.json may hold."""
    if names is None:
        return list(DEFAULT_OUTPUTS.get(scene.scene.kind, OUTPUTS))
    if not names:
        raise FoamcoupleError("--outputs: give comma-separated summary.json figures (or leave it out: the defaults)")
    kind = summary_kind(scene)
    return list(known_once(names, "--outputs", SUMMARY_NUMBERS.get(kind) if kind else None,
                           f"a {kind} summary.json has no such number"))


#: at most this many bootstrap draws in all (--resamples x --samples values per output and index)
MAX_BOOTSTRAP = 10**8


@dataclass(frozen=True)
class SensitivityRequest:
    """What ``foamcouple sensitivity`` is asked, field for option with the command line's defaults: the scene,
    the output directory (None: ``sensitivity-<scene>``), the inputs (``vary=("section.key=LOW:HIGH", ...)``),
    the outputs (None: the scene kind's defaults), the base sample size N (a power of two), the seed of the
    sample and the bootstrap, the bootstrap's resamples and confidence level, the scene keys of every run (the
    base the inputs vary from) and where the runs execute. :func:`plan_sensitivity` checks it whole before any
    run, with the command line's one-line errors."""

    scene: str
    output: str | None = None
    vary: tuple[str, ...] = ()
    outputs: tuple[str, ...] | None = None
    samples: int = 64
    seed: int = 1
    resamples: int = 1000
    confidence: float = 0.95
    overrides: tuple[str, ...] = ()
    engine: Engine = field(default_factory=Engine)

    def __post_init__(self) -> None:
        sequence_fields(self, "vary", "outputs", "overrides")


@dataclass(frozen=True)
class SensitivityPlan:
    """What a sensitivity analysis runs, every argument checked before its first run."""

    inputs: list[Input]
    outputs: list[str]
    runs: list[dict]
    out: Path
    engine: Engine


def plan_sensitivity(request: SensitivityRequest) -> SensitivityPlan:
    """The analysis of ``request``, checked whole, nothing run or written: the output directory, the bootstrap's
    settings, the inputs, the sample, every run's scene and the outputs (the engine checked itself when it was
    made)."""
    out = output_directory(request.output, f"sensitivity-{Path(request.scene).stem}")
    if request.resamples < 1 or not 0.0 < request.confidence < 1.0:
        raise FoamcoupleError(f"--resamples {request.resamples} --confidence {request.confidence}: give resamples "
                              ">= 1 and a confidence level between 0 and 1 (e.g. 0.95)")
    inputs = [parse_input(text) for text in request.vary]
    if not inputs:
        raise FoamcoupleError("foamcouple sensitivity needs at least one --vary section.key=LOW:HIGH")
    problem_of(inputs)  # each key once
    sample = saltelli_sample(inputs, request.samples, request.seed)
    if request.resamples * request.samples > MAX_BOOTSTRAP:
        raise FoamcoupleError(f"--resamples {request.resamples} x --samples {request.samples}: at most "
                              f"{MAX_BOOTSTRAP:g} bootstrap draws: fewer resamples")
    runs = _scene_runs(request, inputs, sample)
    outputs = check_outputs(request.outputs, runs[0]["scene"])
    check_runs(runs, request.engine)
    return SensitivityPlan(inputs, outputs, runs, out, request.engine)


def run_sensitivity(request: SensitivityRequest) -> list[dict]:
    """``foamcouple sensitivity``: :func:`plan_sensitivity`, the runs of the Saltelli sample of the scene, then
    the indices, the table, the plot and the CSV files; the table's rows."""
    plan = plan_sensitivity(request)
    inputs, outputs, runs, out = plan.inputs, plan.outputs, plan.runs, plan.out
    print(f"foamcouple: sensitivity of {', '.join(outputs)} to {', '.join(i.key for i in inputs)}: "
          f"{len(runs)} runs (N = {request.samples}, {len(inputs)} inputs) in {out}")
    run_cases(runs, out, plan.engine, what="sensitivity")
    results = [summary_outputs(run["summary"]) for run in runs]
    missing = [o for o in outputs if o not in results[0]]
    if missing:  # one a summary of its kind may hold, this one does not (a one-way riser's budget residual)
        valid = ", ".join(sorted(k for k in results[0] if not k.endswith("_se")))
        raise FoamcoupleError(f"--outputs {missing[0]}: not in {runs[0]['name']}'s summary.json; valid are {valid}")
    write_csv(out / "samples.csv", [{"run": run["name"], **run["overrides"],
                                     **{k: r.get(k) for o in outputs for k in (o, f"{o}_se")}}
                                    for run, r in zip(runs, results)])
    table = analyse(inputs, outputs, results, resamples=request.resamples, confidence=request.confidence,
                    seed=request.seed)
    write_csv(out / "sensitivity.csv", table)
    atomic.write_text(out / "sensitivity.md", markdown_table(table, request.confidence))
    plot(out / "sensitivity.png", table, request.confidence)
    atomic.write_json(out / "sensitivity.json", {"samples": request.samples, "seed": request.seed, "runs": len(runs),
                                                 "resamples": request.resamples, "confidence": request.confidence,
                                                 "scene": request.scene,
                                                 "overrides": [str(o) for o in request.overrides],
                                                 "inputs": [vars(i) for i in inputs], "indices": table})
    print(f"foamcouple: sensitivity in {out}: sensitivity.csv, sensitivity.md, sensitivity.png, samples.csv")
    print(markdown_table(table, request.confidence), end="")
    return table


def _index_text(row: dict, kind: str) -> str:
    text = f"{row[kind]:.3f} ± {row[f'{kind}_conf']:.3f}"
    return text + " (below noise)" if row[f"{kind}_below_noise"] else text


def markdown_table(table: list[dict], confidence: float = 0.95) -> str:
    """The README's table: per output and input S1 and ST with their CI half-widths and the noise share."""
    level = f"{100 * confidence:g} %"
    lines = [f"| output | input | range | S1 ± CI ({level}) | ST ± CI ({level}) | noise share |",
             "|---|---|---|---|---|---|"]
    for row in table:
        share = "n/a" if not math.isfinite(row["noise_share"]) else f"{row['noise_share']:.3f}"
        lines.append(f"| {row['output']} | {row['input']} | {row['low']:g}–{row['high']:g} "
                     f"| {_index_text(row, 'S1')} | {_index_text(row, 'ST')} | {share} |")
    return "\n".join(lines) + "\n"


def plot(path: Path, table: list[dict], confidence: float = 0.95) -> None:
    """One panel per output: S1 and ST bars per input with their CIs, the noise share as a dashed line;
    bars below the noise hatched."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    outputs = list(dict.fromkeys(r["output"] for r in table))
    fig, axes = plt.subplots(1, len(outputs), figsize=(4.2 * len(outputs) + 1.0, 4.2), squeeze=False)
    for ax, output in zip(axes[0], outputs):
        rows = [r for r in table if r["output"] == output]
        x = np.arange(len(rows))
        for shift, kind, colour in ((-0.2, "S1", "tab:blue"), (0.2, "ST", "tab:orange")):
            bars = ax.bar(x + shift, [r[kind] for r in rows], 0.38, yerr=[r[f"{kind}_conf"] for r in rows],
                          capsize=3, color=colour, label=kind)
            for bar, row in zip(bars, rows):
                if row[f"{kind}_below_noise"]:
                    bar.set_hatch("//")
                    bar.set_alpha(0.5)
        share = rows[0]["noise_share"]
        if math.isfinite(share):
            ax.axhline(share, color="k", ls="--", lw=1, label=f"noise share {share:.3f}")
        ax.set_xticks(x, [r["input"] for r in rows], rotation=20, ha="right", fontsize=8)
        ax.set_title(output, fontsize=9)
        ax.set_ylabel(f"Sobol' index ({100 * confidence:g} % CI)")
        ax.axhline(0.0, color="0.5", lw=0.5)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)

