"""The box's free flight (backends/numba/periodic.py) against its definition written with divisions, bit for bit:
x - L floor(x/L) (0 where round-off leaves [0, L)) and min(int(x/(L/n)), n - 1), where the kernel divides nowhere.
The hard places are the ones tested: positions a few ulps either side of every cell face and of the box's end,
-0, flights of many box lengths either way, non-finite velocities, one cell, box lengths that are not round."""

import math

import numpy as np
import pytest

from foamcouple.backends.numba.periodic import free_flight_periodic
from foamcouple.mesh import PeriodicBoxMesh


def _reference(position, velocity, dt, length, cells):
    """The definition, one value at a time in IEEE doubles; floor an integer, as math.floor is in Numba too (so
    x - L floor(x/L) leaves -0 as -0), a non-finite x giving 0."""
    size = length / cells
    out, index = np.empty_like(position), np.empty(position.shape, dtype=np.int64)
    for p, d in np.ndindex(position.shape):
        x = float(position[p, d]) + float(velocity[p, d]) * dt
        x = x - length * math.floor(x / length) if math.isfinite(x) else math.nan
        x = x if (x < length and x >= 0.0) else 0.0
        out[p, d], index[p, d] = x, min(int(x / size), cells - 1)
    return out, (index[:, 2] * cells + index[:, 1]) * cells + index[:, 0]


def _hard_positions(length, cells, rng, n):
    """Positions within a few ulps of the faces k L/n (k = 0 .. n, the box's ends included) and of the grid's own
    thresholds, and uniform ones."""
    limit, faces = PeriodicBoxMesh(length, cells).flight_grid
    anchors = np.concatenate([np.arange(cells + 1) * (length / cells), faces[:-1], [limit, length]])
    x = rng.choice(anchors, size=(n, 3))
    for _ in range(3):
        step = rng.integers(-1, 2, size=x.shape)
        x = np.where(step < 0, np.nextafter(x, -np.inf), np.where(step > 0, np.nextafter(x, np.inf), x))
    uniform = rng.random((n, 3)) < 0.3
    return np.where(uniform, rng.uniform(0.0, length, (n, 3)), x)


@pytest.mark.parametrize("length, cells", [(0.044, 22), (0.02, 10), (1.0 / 3.0, 7), (0.1, 1), (2.5e-3, 46)])
def test_free_flight_is_its_definition_to_the_bit(length, cells):
    rng = np.random.default_rng(cells)
    n = 4000
    position = _hard_positions(length, cells, rng, n)
    velocity = np.zeros((n, 3))  # dt = 0 and zero flights first: the faces themselves
    kinds = rng.integers(0, 5, size=(n, 3))
    flights = [rng.normal(0.0, 1e-3 * length, (n, 3)), rng.normal(0.0, 30.0 * length, (n, 3)),
               np.full((n, 3), -0.0), rng.choice([np.nan, np.inf, -np.inf], size=(n, 3)), np.zeros((n, 3))]
    for kind, flight in enumerate(flights):
        velocity[kinds == kind] = flight[kinds == kind]
    position[rng.random(n) < 0.05, 0] = -0.0
    for dt in (0.0, 1.0):
        moved, cell = position.copy(), np.zeros(n, dtype=np.int32)
        free_flight_periodic(moved, velocity, cell, n, dt, length, cells, *PeriodicBoxMesh(length, cells).flight_grid)
        expected, expected_cell = _reference(position, velocity, dt, length, cells)
        assert np.array_equal(moved.view(np.int64), expected.view(np.int64))  # -0 and +0 told apart
        assert np.array_equal(cell, expected_cell)


def test_the_grid_is_the_least_float_reaching_each_index():
    length, cells = 0.044, 22
    limit, faces = PeriodicBoxMesh(length, cells).flight_grid
    size = length / cells
    assert limit / length >= 1.0 and np.nextafter(limit, 0.0) / length < 1.0
    for k in range(1, cells):
        assert faces[k] / size >= k and np.nextafter(faces[k], 0.0) / size < k
    assert faces[0] == 0.0 and faces[cells] == math.inf
