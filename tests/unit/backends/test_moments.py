"""The box's moment reduction (backends/numba/moments.py) against numpy's weighted sums, and its result the same
bit for bit on 1 and 2 threads (fixed chunks, summed in order)."""

import numpy as np
import pytest

from foamcouple.backends.numba import set_threads, thread_count
from foamcouple.backends.numba.moments import CHUNKS, SUM_C4, SUM_CXX, SUM_CZZ, SUM_ROT, peculiar_moments


def _parcels(n, seed=1):
    rng = np.random.default_rng(seed)
    velocity = rng.normal(size=(n, 3)) * [1.0, 2.0, 3.0] + [50.0, 0.0, 1.0]  # a large mean: no cancellation
    omega = rng.normal(size=(n, 3)) * 100.0
    weight, diameter = rng.uniform(1.0, 2.0, n), rng.uniform(1e-4, 5e-4, n)
    density = rng.uniform(900.0, 1100.0, n)
    return velocity, omega, weight, diameter, density


@pytest.mark.parametrize("n", [1, 3, CHUNKS - 1, 1001])
def test_moments_match_numpy(n):
    velocity, omega, weight, diameter, density = _parcels(n)
    padded = [np.concatenate([a, a[:5] * 7.0]) for a in (velocity, omega, weight, diameter, density)]  # beyond n
    mass, mean, sums = peculiar_moments(*padded, n)
    m = weight * density * np.pi * diameter**3 / 6.0
    c = velocity - (m @ velocity) / m.sum()
    c2 = np.einsum("ij,ij->i", c, c)
    expected = np.array([*(m @ (c * c)), m @ (c2 * c2), m @ (0.1 * diameter**2 * np.einsum("ij,ij->i", omega, omega))])
    assert mass == pytest.approx(m.sum(), rel=1e-14)
    assert mean == pytest.approx((m @ velocity) / m.sum(), rel=1e-14)
    order = [SUM_CXX, SUM_CXX + 1, SUM_CZZ, SUM_C4, SUM_ROT]
    # round-off only: the sums of n terms in another order
    np.testing.assert_allclose(sums[order], expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())


def test_moments_independent_of_threads():
    arrays = _parcels(10_007, seed=2)
    before = thread_count()
    try:
        set_threads(1)
        one = peculiar_moments(*arrays, 10_007)
        set_threads(2)
        two = peculiar_moments(*arrays, 10_007)
    finally:
        set_threads(before)
    assert one[0] == two[0]
    assert np.array_equal(one[1], two[1]) and np.array_equal(one[2], two[2])
