"""``foamcouple post``: plots and ``summary.json`` of a finished (or interrupted) run.

For a coupled riser it reads what ``foamcouple run`` left in ``postProcessing/foamcouple/``
(``statistics.npz``: the last window's per-cell statistics with batch means; ``coupling.json``: the run's
counters; ``history.csv``: the outer iterations; the particle series) and writes ``summary.json`` and the
PNG plots beside them (:mod:`foamcouple.post.plots`). A box plots its ``box.csv``; a gas-only case already
has its summary. Every file is read and checked before anything is written (:mod:`foamcouple.post.inputs`).
Every summary.json post writes carries a ``provenance`` block (:mod:`foamcouple.provenance`; README,
"summary.json") and ``run_state`` (whether the run that wrote its inputs finished); a riser's also the outer
iteration it describes. Every plot's title carries the verdict (:mod:`foamcouple.post.verdict`), post writes the
one-page ``report.html`` (:mod:`foamcouple.post.page`) and ends with the verdict and the headline figures,
warning of a result that is not final.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from foamcouple import atomic
from foamcouple.foam.casedir import output_dir
from foamcouple.foam.fields import read_gas_field
from foamcouple.foam.library import openfoam_version
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.post import inputs, page, plots, profiles, section, verdict
from foamcouple.post.tsuji import reference_of
from foamcouple.progress import last_run_state
from foamcouple.provenance import provenance
from foamcouple.scene import Scene


def post_case(scene: Scene, case_dir: Path) -> dict:
    """Every file is read and checked first (:mod:`foamcouple.post.inputs`: a damaged one is one line naming
    it and the way out), then summary.json and the plots are written: a refused post writes nothing."""
    return scene.scene_kind.post(scene, Path(case_dir))  # the kind's post (foamcouple/scenes/): one below


def stamped(scene: Scene, out: Path, summary: dict) -> dict:
    """``summary`` with ``run_state`` (:func:`foamcouple.progress.last_run_state`: an interrupted run's summary
    is not converged) and its ``provenance`` block (the OpenFOAM version only for a scene with a gas)."""
    state = last_run_state(out)
    summary = summary | {"run_state": state}
    if state == "interrupted" and "converged" in summary:
        summary["converged"] = False
    return summary | {"provenance": provenance(scene, openfoam_version() if scene.has_gas else None)}


def verdict_of(summary: dict, scene: Scene) -> str:
    """The verdict every plot title and the report carry (:func:`foamcouple.post.verdict.verdict`)."""
    return verdict.verdict(summary, scene.coupling.max_iterations)


def finish(scene: Scene, case_dir: Path, summary: dict, pngs: list[Path]) -> dict:
    """The end of every post: report.html, the closing lines (verdict, headline figures, the report, ParaView)
    and the warning of a summary that is not final."""
    out = output_dir(case_dir)
    said = verdict_of(summary, scene)
    report = page.case_page(out, case_dir, summary, said, verdict.is_final(summary), plots.settings(scene), pngs)
    for line in verdict.closing_lines(summary, scene.coupling.max_iterations, case_dir, report, scene.has_gas):
        print(f"foamcouple: {line}")
    verdict.warn_if_not_final(summary, scene.coupling.max_iterations, case_dir)
    return summary


def post_gas(scene: Scene, case_dir: Path) -> dict:
    """A gas-only case: its run wrote summary.json; read and check it, and write it again with its provenance."""
    out = output_dir(case_dir)
    summary = stamped(scene, out, inputs.read_gas_summary(out, Path(case_dir)))
    atomic.write_json(out / "summary.json", summary)
    print(f"foamcouple: gas-only case; summary in {out / 'summary.json'}")
    return finish(scene, Path(case_dir), summary, [])


def post_riser(scene: Scene, case_dir: Path, with_section: bool = False) -> dict:
    """A coupled riser: summary.json and the plots (:func:`_post_riser`); ``with_section``: also the measuring
    section of a vertical pipe flow (:mod:`foamcouple.post.section`)."""
    return _post_riser(scene, Path(case_dir), output_dir(case_dir), with_section)


def post_gas_section(scene: Scene, case_dir: Path) -> dict:
    """A gas-only vertical pipe: its run's summary.json with the gas figures of the measuring section."""
    out = output_dir(case_dir)
    summary = inputs.read_gas_summary(out, Path(case_dir))
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    gas = read_gas_field(case_dir, scene)
    figures, table = section.section_figures(mesh, scene.gas.velocity, gas.u_z, gas.k)
    summary["measuring_section"] = figures
    summary = stamped(scene, out, summary)
    atomic.write_json(out / "summary.json", summary)
    png = plots.plot_section(out / "section_profiles.png", table, figures["section_height_m"], case_dir, scene,
                             verdict_of(summary, scene), reference_of(scene))
    paths = [_write_section_table(out, table), png]
    print(f"foamcouple: gas-only case; summary in {out / 'summary.json'}; {', '.join(str(p) for p in paths)}")
    return finish(scene, Path(case_dir), summary, [png])


def post_box(scene: Scene, case_dir: Path) -> dict:
    """A box: its run's summary.json written again with its provenance, and the plot of its box.csv (both read
    and checked before anything is written)."""
    out = output_dir(case_dir)
    columns, summary = inputs.read_box(out, Path(case_dir))
    summary = stamped(scene, out, summary)
    atomic.write_json(out / "summary.json", summary)
    path = plots.plot_box(out / "box_temperature.png", columns, Path(case_dir), scene, verdict_of(summary, scene))
    print(f"foamcouple: {path}; summary {out / 'summary.json'}")
    return finish(scene, Path(case_dir), summary, [path])


def riser_summary(scene: Scene, out: Path, stats: dict | None = None, run: dict | None = None) -> dict:
    """summary.json of a coupled riser from the run's statistics and counters (read from ``out`` unless given,
    as :func:`foamcouple.post.inputs.read_statistics` and ``read_coupling`` return them)."""
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    case_dir = out.parent.parent
    stats = stats if stats is not None else inputs.read_statistics(out, case_dir, mesh.n_cells)
    run = run if run is not None else inputs.read_coupling(out, case_dir)
    alpha, batches = stats["alpha"], stats["alpha_batches"]

    def holdup(a: np.ndarray) -> float:
        """Window-mean solids mass in the riser [kg] (``solids_holdup_kg`` is the final, exact one)."""
        return float(np.sum(a * mesh.ring_volumes())) * scene.particles.density
    figures, errors = profiles.key_figures_with_errors(mesh, alpha, batches)
    z, axial = profiles.axial_profile(mesh, alpha)
    axial_se = profiles.batch_standard_error(np.array([profiles.axial_profile(mesh, a)[1] for a in batches]))
    summary = dict(run)
    summary |= {
        "alpha_mean_axial": [[float(a), float(b)] for a, b in zip(z, axial)],
        "alpha_mean_axial_se": [float(s) for s in axial_se],
        "alpha_bottom_over_top": figures["alpha_bottom_over_top"],
        "alpha_wall_over_core": {f"{h:g}": figures[f"alpha_wall_over_core_{h:g}"] for h in profiles.WALL_CORE_HEIGHTS},
        "standard_errors": {
            "alpha_bottom_over_top": errors["alpha_bottom_over_top"],
            **{f"alpha_wall_over_core_{h:g}": errors[f"alpha_wall_over_core_{h:g}"] for h in profiles.WALL_CORE_HEIGHTS},
            **run.get("standard_errors", {}),
        },
        "alpha_mean": float(np.sum(alpha * mesh.ring_volumes()) / np.sum(mesh.ring_volumes())),
        "solids_holdup_mean_kg": float(holdup(alpha)),
    }
    summary["standard_errors"]["solids_holdup_mean_kg"] = float(
        profiles.batch_standard_error(np.array([[holdup(a)] for a in batches]))[0])
    return summary


def _post_riser(scene: Scene, case_dir: Path, out: Path, with_section: bool = False) -> dict:
    """Read and check statistics.npz, coupling.json, history.csv and the particle series (and, with the
    measuring section, the gas of the latest time), then write summary.json and the plots."""
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    stats = inputs.read_statistics(out, case_dir, mesh.n_cells, with_velocity=with_section)
    run = inputs.read_coupling(out, case_dir)
    history = inputs.read_history(out, case_dir)
    points = inputs.read_snapshot(out, case_dir)
    gas = read_gas_field(case_dir, scene) if with_section else None
    summary = riser_summary(scene, out, stats, run)
    summary["outer_iteration"] = history[0][-1] if history[0] else None  # the window statistics.npz holds
    figures = table = None
    if gas is not None:
        figures, table = section.section_figures(mesh, scene.gas.velocity, gas.u_z, gas.k, stats["velocity"][:, 2],
                                                 stats["axial_velocity_batches"])
        summary["measuring_section"] = figures
    summary = stamped(scene, out, summary)
    atomic.write_json(out / "summary.json", summary)
    said = verdict_of(summary, scene)
    written = []
    if table is not None:
        written += [_write_section_table(out, table),
                    plots.plot_section(out / "section_profiles.png", table, figures["section_height_m"], case_dir,
                                       scene, said, reference_of(scene))]
    written += [plots.plot_axial(out / "alpha_axial.png", summary, case_dir, scene, said),
                plots.plot_radial(out / "alpha_radial.png", mesh, stats["alpha"], stats["alpha_batches"], case_dir,
                                  scene, said),
                plots.plot_history(out / "convergence.png", history, scene.coupling.tolerance, case_dir, scene, said)]
    if points is not None:
        written.append(plots.plot_snapshot(out / "particles_snapshot.png", points, mesh, case_dir, scene, said))
    print(f"foamcouple: summary {out / 'summary.json'}")
    print(f"foamcouple: plots {', '.join(str(p) for p in written)}")
    return finish(scene, case_dir, summary, [p for p in written if p.suffix == ".png"])


def _write_section_table(out: Path, table: dict[str, np.ndarray]) -> Path:
    """section_profiles.csv: one row per radial cell of the measuring section's profiles."""
    columns = list(table)
    lines = [",".join(columns)] + [",".join(f"{table[c][i]:.8g}" for c in columns)
                                   for i in range(len(table["r_over_R"]))]
    path = out / "section_profiles.csv"
    atomic.write_text(path, "\n".join(lines) + "\n")
    return path
