"""The plots of ``foamcouple post`` (issue 15, item 6), drawn from synthetic statistics whose errors are known:
the figures are caught before they are written (``plots.save``) and read back from matplotlib's objects."""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from foamcouple.mesh import AxisymmetricMesh
from foamcouple.post import plots, profiles
from foamcouple.scene import load_scene

RISER = load_scene("riser", ["particles.parcels=2000"])
MESH = AxisymmetricMesh.from_geometry(RISER.geometry)


@pytest.fixture
def figures(monkeypatch) -> list:
    """The figures the plot functions draw, instead of PNG files."""
    caught = []

    def keep(plt, fig, path, *, layout=True):
        if layout:
            fig.tight_layout()
        fig.canvas.draw()
        caught.append(fig)
        return path
    monkeypatch.setattr(plots, "save", keep)
    yield caught
    plots.pyplot().close("all")


def _alpha(seed: int = 1) -> np.ndarray:
    return 0.01 + 0.002 * np.random.default_rng(seed).random(MESH.n_cells)


def test_the_title_names_the_case_and_its_settings(tmp_path):
    riser = plots.settings(RISER)
    for text in ("scene 'riser'", "2000 parcels", "collisions babovsky_pairs", "coupling two-way",
                 "dispersion langevin"):
        assert text in riser
    assert "gas only (kEpsilon, U = 8 m/s)" in plots.settings(load_scene("riser", ["coupling.mode=\"off\""]))
    box = plots.settings(load_scene("box", ["collisions.restitution=0.9"]))
    assert "e = 0.9" in box and "α = 0.01" in box and "coupling" not in box
    fig, ax = plots.pyplot().subplots()
    plots.title(ax, "what", tmp_path / "my-case", riser)
    assert ax.get_title().startswith("what\nmy-case: scene 'riser'")


@pytest.mark.parametrize("widths, says", [
    (np.full(10, 1e-9), "narrower than the line (4 SE ≤ 1e-09)"),
    (np.r_[np.full(3, 1e-9), np.full(7, 0.2)], "narrower than the line at 3 of 10 points"),
    (np.full(10, 0.2), None),
])
def test_a_band_thinner_than_its_line_says_so(widths, says):
    fig, ax = plots.pyplot().subplots(figsize=(5, 4))
    ax.set_xlim(0, 1)  # the line, 1.2 pt of ~4 in, is ~0.004 wide in data units
    label = plots.band_label(ax, widths, "x", plots.LINE_WIDTH)
    assert label == ("±2 SE (batch means)" if says is None else f"±2 SE (batch means): {says}")


def test_alpha_axial_draws_a_visible_band_and_labels_it(figures, tmp_path):
    z = 0.5 * (MESH.z_faces[1:] + MESH.z_faces[:-1])
    alpha = 0.01 + 0.005 * np.exp(-z)
    for se, narrow in ((np.full_like(z, 1e-3), False), (np.full_like(z, 1e-7), True)):
        summary = {"alpha_mean_axial": [[a, b] for a, b in zip(z, alpha)], "alpha_mean_axial_se": list(se)}
        plots.plot_axial(tmp_path / "a.png", summary, tmp_path / "case", RISER, "converged")
        ax = figures[-1].axes[0]
        band = ax.collections[0]
        assert band.get_alpha() >= 0.3
        assert ("narrower than the line" in band.get_label()) == narrow
        assert ax.get_xlabel().endswith("[–]") and ax.get_ylabel() == "z [m]"


def test_alpha_radial_has_error_bars_of_two_batch_standard_errors(figures, tmp_path):
    alpha, spread = _alpha(), 4e-4
    batches = np.array([alpha - spread, alpha + spread])  # two batches ±d: SE = std(ddof=1)/sqrt(2) = d
    plots.plot_radial(tmp_path / "r.png", MESH, alpha, batches, tmp_path / "case", RISER, "converged")
    ax = figures[-1].axes[0]
    assert len(ax.containers) == len(plots.RADIAL_HEIGHTS)
    for container, height in zip(ax.containers, plots.RADIAL_HEIGHTS):
        _, a = profiles.radial_profile(MESH, alpha, height)
        segments = container.lines[2][0].get_segments()
        lows, highs = np.array([s[0][1] for s in segments]), np.array([s[1][1] for s in segments])
        np.testing.assert_allclose(highs - a, 2 * spread, rtol=1e-9)
        np.testing.assert_allclose(a - lows, 2 * spread, rtol=1e-9)
        assert container.get_label().startswith(f"z = {height:g} m, error bars ±2 SE")


def test_convergence_shows_the_tolerance_the_noise_and_whole_iterations(figures, tmp_path):
    history = ([0, 1, 2], {"dU": [math.nan, 0.05, 0.01], "dalpha": [math.nan, 0.2, 0.04],
                           "dsource": [1.0, 0.3, 0.1], "dalpha_noise": [0.25, 0.04, 0.037],
                           "dsource_noise": [0.1, 0.025, 0.022]})
    plots.plot_history(tmp_path / "c.png", history, 0.02, tmp_path / "case", RISER, "NOT converged")
    ax = figures[-1].axes[0]
    labels = {line.get_label(): line for line in ax.lines}
    assert set(np.unique(labels["coupling.tolerance = 0.02"].get_ydata())) == {0.02}
    assert labels["dalpha noise (2√2 SE)"].get_ydata()[2] == 0.037
    assert labels["dsource noise (2√2 SE)"].get_ydata()[1] == 0.025
    ticks = [t for t in ax.get_xticks() if ax.get_xlim()[0] <= t <= ax.get_xlim()[1]]
    assert ticks and all(t == round(t) for t in ticks)
    assert "NOT converged" in ax.get_title() and "case: scene 'riser'" in ax.get_title()


def test_the_snapshot_is_a_scatter_of_every_parcel_with_axes_and_no_vtk(figures, tmp_path):
    rng = np.random.default_rng(3)
    n = 5000
    r, theta, z = MESH.radius * np.sqrt(rng.random(n)), 2 * np.pi * rng.random(n), MESH.length * rng.random(n)
    points = np.column_stack((r * np.cos(theta), r * np.sin(theta), z))
    speed = 2 + 4 * z / MESH.length
    vtk_before = {m for m in sys.modules if "vtk" in m.lower() or "pyvista" in m}
    plots.plot_snapshot(tmp_path / "s.png", (points, speed), MESH, tmp_path / "case", RISER, "converged")
    assert {m for m in sys.modules if "vtk" in m.lower() or "pyvista" in m} == vtk_before
    fig = figures[-1]
    panels = [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]
    assert len(panels) == 5  # 5 m of a 0.14 m radius: 1 m a panel
    assert sum(len(ax.collections[0].get_offsets()) for ax in panels) == n
    assert panels[0].get_ylabel() == "z [m]" and panels[0].get_xlim() == (0, 1)
    assert [ax.get_ylabel() for ax in fig.axes if ax not in panels] == ["parcel speed [m/s]"]
    box = panels[0].get_window_extent()
    stretch = (1.0 / box.height) / (MESH.radius / box.width)
    assert f"stretched ×{stretch:.1f} against z" in fig.get_supxlabel()
    assert "case: scene 'riser'" in fig.get_suptitle().replace("\n", " ")


def test_an_empty_snapshot_still_draws(figures, tmp_path):
    plots.plot_snapshot(tmp_path / "s.png", (np.empty((0, 3)), np.empty(0)), MESH, tmp_path / "case", RISER,
                        "converged")
    assert "all 0 parcels" in figures[-1].get_suptitle()
