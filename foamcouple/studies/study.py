"""``foamcouple study``: run a scene over parcel counts, time steps and a grid of scene keys.

Per run it records the wall time, the key outputs of ``summary.json`` with their Monte Carlo standard errors
(batch means), and the error against the finest run of its group (most parcels, smallest Δt, same physics
keys). Writes ``study.csv``, ``error_vs_time.png`` (log–log), one ``sweep_<key>.png`` per swept physics key
(error bars ±2 SE) and ``report.html``, the table and the plots on one self-contained page with the base
scene's provenance (:mod:`foamcouple.post.page`); each plot's title names the study directory, the swept keys
and the base scene's settings. Runs whose ``summary.json`` exists and whose case was set up from the same
fully resolved scene are not run again, so an interrupted study resumes, and a study rerun with other base
overrides reruns every run whose scene changed; a run interrupted mid-way (a killed worker) resumes from its
checkpoint. The runs execute in this process, on a local Dask cluster (``--workers N``) or on a Dask scheduler
(``--scheduler ADDRESS``): :mod:`foamcouple.studies.executor`; a failed run is reported (with its log on Dask)
and does not stop the others. :func:`run_study` takes a :class:`StudyRequest`, which the command line builds
from its arguments and a Python caller makes itself.
"""

from __future__ import annotations

import csv
import html
import io
import itertools
import json
import math
import os
import sys
import tempfile
import warnings
from collections.abc import Sequence
from contextlib import redirect_stderr, redirect_stdout
from dataclasses import dataclass, field
from pathlib import Path

from foamcouple import atomic, verbs
from foamcouple.case import Case
from foamcouple.errors import FoamcoupleError, format_warning, one_line
from foamcouple.foam.library import openfoam_version
from foamcouple.post import page, plots
from foamcouple.provenance import provenance
from foamcouple.scene import Scene, load_scene, parse_override
from foamcouple.studies.executor import Engine, execute

NUMERICAL_KEYS = ("particles.parcels", "particles.dt")
LOG_LINES = 10  # the last lines of a failed run's log that the study prints
OUTPUTS = ("alpha_bottom_over_top", "alpha_wall_over_core_2.5", "alpha_wall_over_core_4",
           "dp_total_Pa", "solids_holdup_mean_kg")


#: at most this many runs in a study, a validation or a sensitivity analysis (each is a case directory)
MAX_RUNS = 100_000
#: a run's directory name and its log's (NAME.log) must fit the file system's 255 bytes
MAX_NAME_BYTES = 251


def _values(values: str | Sequence, key: str, flag: str) -> list:
    """The swept values of ``key``: the option's comma-separated text or a Python caller's sequence, each parsed
    and checked as the scene key's override would be."""
    items = values.split(",") if isinstance(values, str) else [str(value) for value in values]
    if not values:
        raise FoamcoupleError(f"{flag}: give at least one value of {key} (comma-separated)")
    return [parse_override(f"{key}={item}")[1] for item in items]


def sequence_fields(request, *names: str) -> None:
    """In a request's ``__post_init__``: a lone text (or number) given for a sequence field ``vary="k=1,2"``
    becomes the one-item tuple the option would give, a list a tuple (the request stays frozen and hashable)."""
    for name in names:
        value = getattr(request, name)
        if value is not None and not isinstance(value, tuple):
            object.__setattr__(request, name, (value,) if isinstance(value, (str, int, float)) else tuple(value))


@dataclass(frozen=True)
class StudyRequest:
    """What ``foamcouple study`` is asked, field for option with the command line's defaults: the scene (a
    built-in name or a TOML file), the study directory (None: ``study-<scene>``), the swept values as the
    options give them (``parcels="100,200"``, ``dt="1e-4,5e-5"``, ``vary=("section.key=v1,v2", ...)``; ``parcels``
    and ``dt`` may also be sequences of numbers, ``parcels=(100, 200)``), the
    scene keys every run overrides and where the runs execute. :func:`plan_study` checks it whole before any
    run, with the command line's one-line errors."""

    scene: str
    output: str | None = None
    parcels: str | Sequence[int] | None = None
    dt: str | Sequence[float] | None = None
    vary: tuple[str, ...] = ()
    overrides: tuple[str, ...] = ()
    engine: Engine = field(default_factory=Engine)

    def __post_init__(self) -> None:
        sequence_fields(self, "vary", "overrides")
        for name in ("parcels", "dt"):  # a lone number is a one-value sweep
            if isinstance(getattr(self, name), (int, float)):
                object.__setattr__(self, name, (getattr(self, name),))


def study_grid(request: StudyRequest) -> list[dict]:
    """The list of override dicts, one per run: the cartesian product of every swept key (each key swept once,
    at most MAX_RUNS runs, counted before the product is built)."""
    axes: dict[str, list] = {}

    def sweep(key: str, text: str, flag: str) -> None:
        key = key.strip()
        if key in axes:
            raise FoamcoupleError(f"{flag}: {key} is swept twice: --parcels, --dt and the --vary options name "
                                  "each key at most once")
        axes[key] = _values(text, key, flag)

    if request.parcels is not None:
        sweep("particles.parcels", request.parcels, "--parcels")
    if request.dt is not None:
        sweep("particles.dt", request.dt, "--dt")
    for item in request.vary:
        if "=" not in item:
            raise FoamcoupleError(f"--vary '{item}' must be section.key=v1,v2")
        key, values = item.split("=", 1)
        sweep(key, values, f"--vary '{item}'")
    count = math.prod(len(values) for values in axes.values())
    if count > MAX_RUNS:
        raise FoamcoupleError(f"the study sweeps {count:.3g} runs ({' x '.join(str(len(v)) for v in axes.values())}): "
                              f"at most {MAX_RUNS}: sweep fewer values")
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


@dataclass(frozen=True)
class StudyPlan:
    """What a study runs, every argument checked before its first run: the runs (each scene resolved), the
    study directory, the engine, and the scene the plots' titles describe."""

    runs: list[dict]
    out: Path
    engine: Engine
    base: Scene


def plan_study(request: StudyRequest) -> StudyPlan:
    """The study of ``request``, checked whole and nothing run or written: the study directory, the grid,
    every run's scene and directory name (the engine checked itself when it was made)."""
    out = output_directory(request.output, f"study-{Path(request.scene).stem}")
    base = [str(o) for o in request.overrides]
    runs = []
    for index, overrides in enumerate(study_grid(request)):
        texts = base + [f"{k}={json.dumps(v) if isinstance(v, str) else v}" for k, v in overrides.items()]
        runs.append({"name": _run_name(index, overrides), "overrides": overrides, "texts": texts,
                     "scene": load_scene(request.scene, texts)})
    check_runs(runs, request.engine)
    try:
        titled = load_scene(request.scene, base)
    except FoamcoupleError:  # the base alone may be invalid where each run's swept key makes it valid
        titled = runs[0]["scene"]
    return StudyPlan(runs, out, request.engine, titled)


def run_study(request: StudyRequest) -> list[dict]:
    """``foamcouple study``: :func:`plan_study`, every run (or its reused summary), then ``study.csv``, the
    plots and ``report.html``; the study table's rows."""
    plan = plan_study(request)
    run_cases(plan.runs, plan.out, plan.engine, what="study")
    rows = _table(plan.runs)
    write_csv(plan.out / "study.csv", rows)
    about = _about(plan.runs, plan.base)
    pngs = _plots(plan.out, plan.runs, rows, about)
    _page(plan.out, rows, pngs, about, provenance(plan.base, openfoam_version() if plan.base.has_gas else None))
    print(f"foamcouple: study of {len(plan.runs)} runs in {plan.out}: " + ", ".join(
        p.name for p in sorted(plan.out.glob("*.csv")) + sorted(plan.out.glob("*.png"))) + ", report.html")
    return rows


def output_directory(given: str | None, default: str) -> Path:
    """``-o``'s directory (``default`` when not given), checked before any run: not empty, an existing
    directory or a new name, where a directory can be created (the runs' cases)."""
    text = default if given is None else given
    if not text.strip() or "\x00" in text:
        raise FoamcoupleError(f"-o {text!r}: give a directory name (default: {default})")
    out = Path(text)
    try:
        if out.exists() and not out.is_dir():
            raise FoamcoupleError(f"-o {text}: exists and is not a directory: give a directory")
        parent = next(p for p in (out.absolute(), *out.absolute().parents) if p.exists())
    except OSError as exc:  # a name too long for the file system
        raise FoamcoupleError(f"-o {text[:80]}: {exc.strerror or exc}: give another directory") from None
    try:  # a directory made and removed again: what the runs will do there (os.access is True for root, on /proc)
        os.rmdir(tempfile.mkdtemp(prefix=".foamcouple-probe-", dir=parent))
    except OSError as exc:
        raise FoamcoupleError(f"-o {text}: cannot create a directory in {parent} ({exc.strerror or exc}): give "
                              "another directory") from None
    return out


def known_once(names: Sequence[str], flag: str, valid: Sequence[str] | None, what: str = "") -> Sequence[str]:
    """The items of a comma-separated option ``flag``: each named once and, unless ``valid`` is None, one of
    ``valid`` (``what``: what an unknown one is not, for its one-line error)."""
    for name in names:
        if valid is not None and name not in valid:
            raise FoamcoupleError(f"{flag} {name[:60]!r}: {what or 'unknown'}; valid are {', '.join(valid)}")
        if names.count(name) > 1:
            raise FoamcoupleError(f"{flag}: {name[:60]} named twice: name each once")
    return names


def check_runs(runs: list[dict], engine: Engine) -> None:
    """Before any run: at most MAX_RUNS, names that fit a directory and unique, and on Dask one thread each."""
    if len(runs) > MAX_RUNS:
        raise FoamcoupleError(f"{len(runs)} runs: at most {MAX_RUNS}: fewer samples or values")
    for run in runs:
        if len(run["name"].encode("utf-8", "surrogateescape")) > MAX_NAME_BYTES:
            raise FoamcoupleError(f"run name {run['name'][:60]}… is longer than {MAX_NAME_BYTES} bytes (its "
                                  "directory and log): sweep fewer keys or shorter values")
    names = [run["name"] for run in runs]
    if len(set(names)) != len(names):
        repeated = next(name for name in names if names.count(name) > 1)
        raise FoamcoupleError(f"run {repeated} twice: name each scene or value once")
    if engine.distributed:
        threaded = [r for r in runs if r["scene"].run.threads != 1]
        if threaded:
            raise FoamcoupleError(f"run.threads = {threaded[0]['scene'].run.threads} in {threaded[0]['name']}: on "
                                  "--workers or --scheduler every run has one thread (one run per worker process): "
                                  "drop run.threads")


def run_cases(runs: list[dict], out: Path, engine: Engine, *, what: str) -> None:
    """Run (or reuse) every run in ``out/<name>`` on ``engine`` and set ``run["summary"]`` (:func:`check_runs`
    first, as each verb's plan did). Every run is tried;
    the failed ones are then said with the end of their logs and are one error naming them all (a rerun
    reuses the finished runs and resumes the others)."""
    out = out.absolute()  # a Dask worker's current directory is not ours
    check_runs(runs, engine)
    for run in runs:
        run["case"] = str(out / run["name"])
        run["log"] = str(out / "logs" / f"{run['name']}.log") if engine.distributed else None
        run["summary"] = reused_summary(run, Case(run["case"]))
    todo = [run for run in runs if run["summary"] is None]
    if len(todo) < len(runs):
        print(f"foamcouple: {what}: {len(runs) - len(todo)} of {len(runs)} runs reused (their cases hold their scenes)")
    outcomes = execute(run_case, todo, [r["name"] for r in todo], engine, what=what) if todo else []
    for run, outcome in zip(todo, outcomes):
        run["summary"] = outcome.result
        if outcome.failed:
            print(f"foamcouple: {what} run {run['name']} failed: {outcome.error}", file=sys.stderr)
            if run["log"] and Path(run["log"]).is_file():
                tail = Path(run["log"]).read_text(errors="replace").splitlines()[-LOG_LINES:]
                print(f"foamcouple: the end of its log {run['log']}:", *("    " + line for line in tail), sep="\n",
                      file=sys.stderr)
    failed = [o.name for o in outcomes if o.failed]
    if failed:
        raise FoamcoupleError(f"{len(failed)} of {len(runs)} {what} runs failed ({', '.join(failed)}; see above): fix "
                              f"the cause and rerun the {what} (finished runs are reused, interrupted ones resumed)")


def run_case(run: dict) -> dict:
    """One run wherever it executes (the executor's per-run function: picklable, a plain dict in and out):
    :func:`run_or_reuse` of ``run["case"]``, with everything it prints (Python's and the C libraries' file
    descriptors 1 and 2 alike: VTK writes there) appended to ``run["log"]`` when given (a Dask worker's)."""
    case = Case(run["case"])
    if not run.get("log"):
        return run_or_reuse(run, case)
    log = Path(run["log"])
    log.parent.mkdir(parents=True, exist_ok=True)
    formatting = warnings.formatwarning
    warnings.formatwarning = format_warning  # one line per warning, as the CLI prints them
    sys.stdout.flush()
    sys.stderr.flush()
    saved = (os.dup(1), os.dup(2))
    try:
        with open(log, "a", encoding="utf-8", buffering=1) as handle, redirect_stdout(handle), redirect_stderr(handle):
            os.dup2(handle.fileno(), 1)
            os.dup2(handle.fileno(), 2)
            try:
                return run_or_reuse(run, case)
            finally:
                handle.flush()
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in saved:
            os.close(fd)
        warnings.formatwarning = formatting


def reused_summary(run: dict, case: Case) -> dict | None:
    """The summary.json in ``case`` when the case was set up from the run's very scene (else None)."""
    summary = case.summary_file
    return json.loads(summary.read_text()) if summary.is_file() and same_scene(case, run["scene"]) else None


def run_or_reuse(run: dict, case: Case) -> dict:
    """The run's summary.json: :func:`reused_summary`, else the one :func:`run_one` writes (so an interrupted
    study or validation resumes)."""
    found = reused_summary(run, case)
    if found is None:
        run_one(run, case)
        found = json.loads(case.summary_file.read_text())
    return found


def run_one(run: dict, case: Case) -> None:
    """setup (from the run's validated scene), run, post: a step's error is printed, then the run fails
    naming the step, the case and the cause; a run that did not converge is said and kept (its row says
    converged = 0). A case set up from the run's very scene that holds a checkpoint (a run killed with its
    worker) is not set up again: ``run`` resumes it from the checkpoint."""
    resumable = case.checkpoint_file.is_file() and same_scene(case, run["scene"])
    steps = (("setup", lambda: verbs.setup(run["scene"], case, force=True)), ("run", lambda: verbs.run(case)),
             ("post", lambda: verbs.post(case)))
    for step, call in steps[1:] if resumable else steps:
        try:
            result = call()
        except FoamcoupleError as exc:  # Ctrl-C is not caught: it stops the study (the CLI says how to resume)
            print(f"foamcouple: {one_line(str(exc))}", file=sys.stderr)
            raise FoamcoupleError(f"at '{step}' of {case}: {one_line(str(exc))}") from None
        if step == "run" and result is False:
            print(f"foamcouple: study run {run['name']} did NOT converge; its row says so (converged = 0)")


def same_scene(case: Case, scene) -> bool:
    """Whether ``case`` was set up from exactly ``scene`` (every resolved key, not just the run's label):
    a study rerun with other base overrides, another scene file or changed defaults reruns the run."""
    try:
        return case.scene.to_dict() == scene.to_dict()
    except FoamcoupleError:
        return False


def flat_figures(summary: dict) -> dict[str, float]:
    """A run's figures as one flat dict: the study's outputs (``alpha_wall_over_core_<z>`` per height) and their
    standard errors (``<output>_se``)."""
    flat = {k: summary.get(k) for k in ("alpha_bottom_over_top", "dp_total_Pa", "solids_holdup_mean_kg")}
    for height, value in (summary.get("alpha_wall_over_core") or {}).items():
        flat[f"alpha_wall_over_core_{float(height):g}"] = value
    errors = summary.get("standard_errors", {})
    flat |= {f"{k}_se": errors.get(k) for k in OUTPUTS}
    return flat


def _table(runs: list[dict]) -> list[dict]:
    rows = []
    for run in runs:
        ref = flat_figures(_finest(runs, run)["summary"])
        values = flat_figures(run["summary"])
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


def _about(runs: list[dict], base) -> str:
    """What the study is, for its titles and its page; ``base``: the scene without the swept keys."""
    every = list(dict.fromkeys(k for r in runs for k in r["overrides"]))
    return f"{len(runs)} runs, swept {', '.join(every) or 'nothing'}; base {plots.settings(base)}"


def _page(out: Path, rows: list[dict], pngs: list[Path], about: str, provenance: dict) -> Path:
    """``out``/report.html of a study (:mod:`foamcouple.post.page`): whether every run converged, the study table,
    its plots and the provenance of its base scene."""
    unconverged = [row["run"] for row in rows if not row.get("converged", True)]
    verdict = (f"{len(rows)} runs, all converged" if not unconverged else
               f"{len(unconverged)} of {len(rows)} runs NOT converged ({', '.join(unconverged)}): not final")
    columns = list(dict.fromkeys(k for row in rows for k in row))
    runs = page.table(columns, [[row.get(c) for c in columns] for row in rows])
    sections = [("Runs", f'<p>{html.escape(about)}</p><div class="wide">{runs}</div>'
                 + '<p class="note">The columns are study.csv\'s; <code>_se</code>: one batch-means standard '
                   "error, <code>_error</code>: relative error against the finest run of its group.</p>")]
    if pngs:
        sections.append(("Plots", "".join(page.image(p) for p in pngs)))
    sections.append(("Provenance", page.table(["key", "value"], page.flat_rows(provenance))))
    return page.write_page(out / page.REPORT, f"foamcouple study: {Path(out).resolve().name}", verdict,
                           not unconverged, sections)


def _plots(out: Path, runs: list[dict], rows: list[dict], about: str) -> list[Path]:
    """The study's plots (their paths), titled with ``about``."""
    plt = plots.pyplot()
    every = list(dict.fromkeys(k for r in runs for k in r["overrides"]))
    written = []
    if any(k in r["overrides"] for r in runs for k in NUMERICAL_KEYS):
        written.append(_plot_error_vs_time(plt, out, rows, about))
    swept = [k for k in every if k not in NUMERICAL_KEYS]
    for key in swept:  # a line per parcels, dt too
        written.append(_plot_sweep(plt, out, runs, rows, key, [k for k in every if k != key], about))
    return written


def _plot_error_vs_time(plt, out: Path, rows: list[dict], about: str) -> Path:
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
    return plots.save(plt, fig, out / "error_vs_time.png")


def _plot_sweep(plt, out: Path, runs: list[dict], rows: list[dict], key: str, others: list[str], about: str) -> Path:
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
    return plots.save(plt, fig, out / f"sweep_{key.replace('.', '_')}.png")
