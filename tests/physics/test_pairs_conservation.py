"""babovsky_pairs updates both partners of every collision with equal parcel weights: box momentum is
conserved to round-off at any e and mu, and at e = 1, mu = 0 the kinetic energy as well (DESIGN §5).
Round-off: each collision adds ~1e-16 relative error; 40 steps x ~3e4 collisions random-walk to
~1e-14, so 1e-12 relative to sum(m |v|) (momentum) and to E (energy) is a safe bound."""

import numpy as np
import pytest

from foamcouple.collider import collide


def _cells(rng, parcels=20_000, n_cells=1000):
    cell = np.sort(rng.integers(0, n_cells, parcels))
    cell_start = np.searchsorted(cell, np.arange(n_cells + 1)).astype(np.int64)
    velocity = rng.standard_normal((parcels, 3)) * 0.1 + np.array([0.3, -0.2, 0.1])
    omega = rng.standard_normal((parcels, 3)) * 100.0
    diameter = np.full(parcels, 0.406e-3)
    density = np.full(parcels, 1038.0)
    weight = np.full(parcels, 0.12)
    # cell volume chosen for nu dt ~ 0.3 per step
    volume = np.full(n_cells, 20 * 0.12 * np.pi * 0.406e-3**2 * 0.23 * 1e-3 / 0.3)
    return velocity, omega, diameter, density, weight, cell_start, volume


def _energy(velocity, omega, diameter, density):
    m = density * np.pi * diameter**3 / 6
    return 0.5 * np.sum(m * np.einsum("ij,ij->i", velocity, velocity)) + 0.5 * np.sum(
        0.1 * m * diameter**2 * np.einsum("ij,ij->i", omega, omega)
    )


@pytest.mark.parametrize(("restitution", "friction"), [(1.0, 0.0), (0.8, 0.4), (0.0, 1e9)])
def test_pairs_conserve_momentum_and_elastic_energy(restitution, friction):
    # Arrange
    rng = np.random.default_rng(3)
    velocity, omega, diameter, density, weight, cell_start, volume = _cells(rng)
    m = density * np.pi * diameter**3 / 6
    p0 = m @ velocity
    scale = np.sum(m * np.linalg.norm(velocity, axis=1))
    e0 = _energy(velocity, omega, diameter, density)
    # Act
    collided = 0
    for step in range(40):
        counters = collide(
            "babovsky_pairs", velocity, omega, diameter, density, weight, cell_start, volume, 1e-3,
            restitution=restitution, friction=friction, seed=5, step=step,
        )  # fmt: skip
        collided += counters.accepted
    # Assert
    assert collided > 5e4
    assert np.linalg.norm(m @ velocity - p0) < 1e-12 * scale
    e1 = _energy(velocity, omega, diameter, density)
    if restitution == 1.0 and friction == 0.0:
        assert abs(e1 - e0) < 1e-12 * e0
    else:
        assert e1 < e0


def test_nanbu_is_one_sided():
    # the one-sided update does not conserve momentum per collision (only on average): it must move
    rng = np.random.default_rng(3)
    velocity, omega, diameter, density, weight, cell_start, volume = _cells(rng)
    m = density * np.pi * diameter**3 / 6
    p0 = m @ velocity
    collide("nanbu_babovsky", velocity, omega, diameter, density, weight, cell_start, volume, 1e-3,
            restitution=1.0, friction=0.0, seed=5, step=0)  # fmt: skip
    assert np.linalg.norm(m @ velocity - p0) > 1e-10 * np.sum(m * np.linalg.norm(velocity, axis=1))
