"""The model of the one-sided (nanbu_babovsky) collision-rate deficit and the warning built on it
(foamcouple/collider.py; measured against the box in tests/physics/test_dense_box.py)."""

import math

import numpy as np
import pytest

from foamcouple.collider import (
    ONE_SIDED_TOLERANCE,
    one_sided_bias_warning,
    one_sided_rate_ratio,
    ring_one_sided_bias_warning,
)

T = 0.01  # sqrt(T) = 0.1 m/s


def _h(size_in_collision_lengths, nu=100.0):
    """Cell side h with H = h nu/sqrt(T) = size_in_collision_lengths."""
    return size_in_collision_lengths * math.sqrt(T) / nu


@pytest.mark.parametrize(("parcels", "size"), [(20, 1.0), (80, 2.0), (10, 0.5)])
def test_small_bias_limit(parcels, size):
    # deficit -> a^2 H / (24 (N - 1)) when it is small (collider docstring)
    deficit = 1.0 - one_sided_rate_ratio(parcels, _h(size), 100.0, T)
    assert deficit == pytest.approx(size / (24.0 * (parcels - 1)), rel=0.05)


def test_deficit_grows_with_the_cell_and_falls_with_the_parcels():
    sizes = one_sided_rate_ratio(20, _h(np.array([1.0, 10.0, 100.0, 1000.0])), 100.0, T)
    assert np.all(np.diff(sizes) < 0)
    parcels = one_sided_rate_ratio(np.array([2, 5, 20, 80]), _h(60.0), 100.0, T)
    assert np.all(np.diff(parcels) > 0)
    # a drift through the cell mixes it: less deficit
    assert one_sided_rate_ratio(20, _h(60.0), 100.0, T, flush_rate=50.0) > one_sided_rate_ratio(20, _h(60.0), 100.0, T)


def test_closed_cell_and_cells_that_cannot_collide():
    assert one_sided_rate_ratio(2, math.inf, 100.0, T) < 1e-6  # two parcels alone: cooled to nothing
    ratio = one_sided_rate_ratio(np.array([0, 1, 20, 20]), _h(60.0), np.array([100.0, 100.0, 0.0, 100.0]), T)
    assert ratio[:3].tolist() == [1.0, 1.0, 1.0] and ratio[3] < 1.0


def test_warning_names_the_key_and_the_fix_only_for_nanbu():
    for scheme in ("babovsky_pairs", "ntc", "off"):
        assert one_sided_bias_warning(scheme, 20, _h(365.0), 100.0, T) is None
    text = one_sided_bias_warning("nanbu_babovsky", 20, _h(365.0), 100.0, T, alpha=0.55)
    assert text.startswith("foamcouple: warning: collisions.scheme = 'nanbu_babovsky'")
    assert "collisions.scheme=babovsky_pairs" in text and "alpha = 0.55" in text and "\n" not in text


def test_no_warning_where_the_bias_is_below_the_tolerance():
    # test_collision_rate's dilute box: alpha = 0.01, 20 per cell, H ~ 0.31: deficit ~0.07 %
    assert one_sided_bias_warning("nanbu_babovsky", 20, _h(0.31), 100.0, T) is None
    # the threshold: H/(24 (N - 1)) = tolerance
    edge = 24.0 * 19 * ONE_SIDED_TOLERANCE
    assert one_sided_bias_warning("nanbu_babovsky", 20, _h(0.8 * edge), 100.0, T) is None
    assert one_sided_bias_warning("nanbu_babovsky", 20, _h(1.3 * edge), 100.0, T) is not None


def test_per_cell_arrays_weigh_by_collisions():
    # a closed cell (no neighbours to mix with) is biased to ~100 %: it warns if it carries collisions
    parcels = np.array([20.0, 20.0, 1.0])
    size = np.array([_h(0.3), math.inf, _h(1.0)])
    assert one_sided_bias_warning("nanbu_babovsky", parcels, size, np.array([100.0, 100.0, 500.0]), T) is not None
    # ... and not if it carries 1e-5 of them (the other cell: deficit ~0.07 %)
    assert one_sided_bias_warning("nanbu_babovsky", parcels, size, np.array([100.0, 1e-3, 500.0]), T) is None
    assert one_sided_bias_warning("nanbu_babovsky", np.ones(3), size, 100.0, T) is None  # nothing can collide


def test_ring_cells_of_the_riser():
    from foamcouple.mesh import AxisymmetricMesh
    from foamcouple.physics import kinetic
    from foamcouple.scene import Scene

    mesh = AxisymmetricMesh.from_geometry(Scene().geometry)
    d = 0.406e-3

    def fields(alpha, parcels_per_cell, u_z):
        n = np.full(mesh.n_cells, kinetic.number_density(alpha, d))
        weight = float(n[0] * mesh.ring_volumes().mean() / parcels_per_cell)
        z = np.full(mesh.n_cells, kinetic.collision_rate(n[0], d, T))
        velocity = np.zeros((mesh.n_cells, 3))
        velocity[:, 2] = u_z
        return weight, n, z, np.full(mesh.n_cells, T), velocity

    weight, n, z, temp, velocity = fields(0.05, 20, 0.0)  # alpha = 5 %, stagnant: H ~ 27, deficit ~6 %
    text = ring_one_sided_bias_warning("nanbu_babovsky", mesh, weight, n, z, temp, velocity, alpha=0.05)
    assert text is not None and "alpha = 0.05" in text
    assert ring_one_sided_bias_warning("babovsky_pairs", mesh, weight, n, z, temp, velocity) is None
    weight, n, z, temp, velocity = fields(0.002, 20, 2.0)  # dilute and flushed at 2 m/s
    assert ring_one_sided_bias_warning("nanbu_babovsky", mesh, weight, n, z, temp, velocity) is None
    empty = np.zeros(mesh.n_cells)
    assert ring_one_sided_bias_warning("nanbu_babovsky", mesh, weight, empty, empty, empty, velocity) is None
