"""``foamcouple post``: plots and ``summary.json`` of a finished (or interrupted) run.

For a coupled riser it reads what ``foamcouple run`` left in ``postProcessing/foamcouple/``
(``statistics.npz``: the last window's per-cell statistics with batch means; ``coupling.json``: the run's
counters; ``history.csv``: the outer iterations; the particle series) and writes ``summary.json`` and the
PNG plots beside them. A box plots its ``box.csv``; a gas-only case already has its summary.
"""

from __future__ import annotations

import csv
import json
import zipfile
from pathlib import Path

import numpy as np

from foamcouple import atomic
from foamcouple.errors import FoamcoupleError
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.post import profiles
from foamcouple.scene import Scene

RADIAL_HEIGHTS = (1.0, 2.5, 4.0)
SNAPSHOT_STRETCH = 4.0  # radial exaggeration of the side view (the riser is 18 diameters long)


def output_dir(case_dir: Path) -> Path:
    return Path(case_dir) / "postProcessing" / "foamcouple"


def post_case(scene: Scene, case_dir: Path) -> dict:
    out = output_dir(case_dir)
    if scene.scene.kind == "box":
        return _post_box(out)
    if not scene.has_particles:
        summary = out / "summary.json"
        if not summary.is_file():
            raise FoamcoupleError(f"{summary} is missing: run 'foamcouple run {case_dir}' first")
        print(f"foamcouple: gas-only case; summary in {summary}")
        return json.loads(summary.read_text())
    return _post_riser(scene, Path(case_dir), out)


def _load(out: Path, name: str) -> Path:
    path = out / name
    if not path.is_file():
        raise FoamcoupleError(f"{path} is missing: run 'foamcouple run {out.parent.parent}' first")
    return path


def riser_summary(scene: Scene, out: Path) -> dict:
    """summary.json of a coupled riser from the run's statistics and counters."""
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    stats = np.load(_load(out, "statistics.npz"))
    run = json.loads(_load(out, "coupling.json").read_text())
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


DAMAGED = (ValueError, KeyError, IndexError, EOFError, zipfile.BadZipFile, json.JSONDecodeError, csv.Error)


def _post_riser(scene: Scene, case_dir: Path, out: Path) -> dict:
    """summary.json and the plots; a damaged result file (truncated, garbage) is one line naming the fix."""
    try:
        return _report_riser(scene, case_dir, out)
    except DAMAGED as exc:
        raise FoamcoupleError(f"{out}: a result file is damaged ({type(exc).__name__}: {exc}): run "
                              f"'foamcouple run {case_dir}' again (or with --restart)") from None


def _report_riser(scene: Scene, case_dir: Path, out: Path) -> dict:
    summary = riser_summary(scene, out)
    atomic.write_json(out / "summary.json", summary)
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    stats = np.load(out / "statistics.npz")
    plots = [_plot_axial(out, summary), _plot_radial(out, mesh, stats["alpha"]), _plot_history(out)]
    snapshot = _plot_snapshot(out)
    plots += [snapshot] if snapshot else []
    print(f"foamcouple: summary {out / 'summary.json'}")
    print(f"foamcouple: plots {', '.join(str(p) for p in plots)}")
    print(f"foamcouple: open {case_dir / 'case.foam'} and {out / 'particles' / 'particles.vtp.series'} in ParaView")
    return summary


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(plt, fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _plot_axial(out: Path, summary: dict) -> Path:
    plt = _pyplot()
    z, alpha = np.array(summary["alpha_mean_axial"]).T
    se = np.array(summary["alpha_mean_axial_se"])
    fig, ax = plt.subplots(figsize=(4.5, 6))
    ax.plot(alpha, z, "-k")
    ax.fill_betweenx(z, alpha - 2 * se, alpha + 2 * se, color="0.8", label="±2 SE (batch means)")
    ax.set_xlabel("cross-section mean alpha.particles")
    ax.set_ylabel("z [m]")
    ax.legend(loc="upper right", fontsize=8)
    return _save(plt, fig, out / "alpha_axial.png")


def _plot_radial(out: Path, mesh: AxisymmetricMesh, alpha: np.ndarray) -> Path:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for height in RADIAL_HEIGHTS:
        r, a = profiles.radial_profile(mesh, alpha, height)
        ax.plot(r / mesh.radius, a, "-o", ms=3, label=f"z = {height:g} m")
    ax.set_xlabel("r / R")
    ax.set_ylabel("alpha.particles")
    ax.legend()
    return _save(plt, fig, out / "alpha_radial.png")


def _plot_history(out: Path) -> Path:
    plt = _pyplot()
    with open(_load(out, "history.csv")) as handle:
        rows = list(csv.DictReader(handle))
    fig, ax = plt.subplots(figsize=(6, 4.5))
    iterations = [int(r["iteration"]) for r in rows]
    for key in ("dU", "dalpha", "dsource"):
        values = [float(r[key]) if r[key] not in ("", "nan") else np.nan for r in rows]
        ax.semilogy(iterations, values, "-o", label=key)
    ax.set_xlabel("outer iteration")
    ax.set_ylabel("relative L2 change")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return _save(plt, fig, out / "convergence.png")


def _plot_snapshot(out: Path) -> Path | None:
    """The last particle snapshot coloured by speed, rendered off-screen with pyvista: a slab
    |y| < R/8 through the axis seen from the side, z horizontal, r stretched ×SNAPSHOT_STRETCH."""
    series = out / "particles" / "particles.vtp.series"
    if not series.is_file():
        return None
    import pyvista

    pyvista.OFF_SCREEN = True
    last = json.loads(series.read_text())["files"][-1]["name"]
    cloud = pyvista.read(out / "particles" / last)
    points = np.asarray(cloud.points)
    radius = float(np.max(np.hypot(points[:, 0], points[:, 1]))) if len(points) else 1.0
    slab = np.abs(points[:, 1]) < radius / 8.0
    side = pyvista.PolyData(np.column_stack((points[slab, 2], SNAPSHOT_STRETCH * points[slab, 0],
                                             np.zeros(int(slab.sum())))))
    side.point_data["speed [m/s]"] = np.asarray(cloud.point_data["speed"])[slab]
    plotter = pyvista.Plotter(off_screen=True, window_size=(1600, 420))
    plotter.set_background("white")
    plotter.add_mesh(side, scalars="speed [m/s]", point_size=3, cmap="viridis",
                     scalar_bar_args={"color": "black", "vertical": True, "position_x": 0.92, "width": 0.04})
    plotter.add_text(f"particles in the slab -R/8 < y < R/8; horizontal z [0, {points[:, 2].max():.1f} m], "
                     f"vertical r stretched x{SNAPSHOT_STRETCH:g}", font_size=9, color="black")
    plotter.view_xy()
    plotter.camera.zoom(2.3)
    path = out / "particles_snapshot.png"
    plotter.screenshot(str(path))
    plotter.close()
    return path


def _post_box(out: Path) -> dict:
    plt = _pyplot()
    with open(_load(out, "box.csv")) as handle:
        rows = list(csv.DictReader(handle))
    t = np.array([float(r["t"]) for r in rows])
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for key in ("T", "Txx", "Tyy", "Tzz", "Trot"):
        ax.plot(t, [float(r[key]) for r in rows], label=key)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("temperature [m²/s²]")
    ax.legend()
    _save(plt, fig, out / "box_temperature.png")
    summary = json.loads(_load(out, "summary.json").read_text())
    print(f"foamcouple: {out / 'box_temperature.png'}; summary {out / 'summary.json'}")
    return summary
