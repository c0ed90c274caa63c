"""Cloud.index: the parcels grouped by cell without moving them (SPARTA's steps between reorders).

An index lists each cell's slots in slot order (``members``), exactly the order a sort would move them into; so a
collision step on an indexed cloud must give every parcel (by id) the same post-collision state, to the bit, as
on the sorted cloud — for every scheme, with parcels that left (cell < 0) among the slots and unequal weights
and sizes. And a box that sorts only every 10th step keeps its collision rate.
"""

import numpy as np
import pytest

from foamcouple.box import simulate_box
from foamcouple.cloud import Cloud
from foamcouple.collider import cell_volume_fraction, collide
from foamcouple.physics.collision import COLLISION_SCHEMES
from foamcouple.scene import load_scene

N_CELLS = 30
PARCELS = 600


def _shuffled_cloud(seed: int) -> Cloud:
    """600 parcels in random slot order over 30 cells (a tenth of them left: cell -1), spread speeds, sizes
    and weights."""
    rng = np.random.default_rng(seed)
    cloud = Cloud(n_cells=N_CELLS, capacity=16)
    slots = cloud.add(PARCELS)
    cloud.cell[slots] = np.where(rng.random(PARCELS) < 0.1, -1, rng.integers(0, N_CELLS, PARCELS))
    cloud.position[slots] = rng.random((PARCELS, 3))
    cloud.velocity[slots] = rng.normal(0.0, 1.0, (PARCELS, 3))
    cloud.omega[slots] = rng.normal(0.0, 100.0, (PARCELS, 3))
    cloud.diameter[slots] = rng.uniform(3e-4, 5e-4, PARCELS)
    cloud.density[slots] = 1000.0
    cloud.weight[slots] = rng.choice([1e3, 2e3], PARCELS)
    return cloud


def _state_by_ident(cloud: Cloud, slots) -> dict[int, tuple]:
    return {int(cloud.ident[p]): (*cloud.velocity[p], *cloud.omega[p]) for p in slots}


def test_index_lists_each_cells_parcels_in_the_order_a_sort_moves_them_to():
    # Arrange
    indexed, sorted_cloud = _shuffled_cloud(1), _shuffled_cloud(1)
    # Act
    listed = indexed.index()
    sorted_cloud.sort()
    # Assert: same offsets, the same ids per cell in the same order; nothing moved or dropped by the index
    assert listed == sorted_cloud.n
    assert np.array_equal(indexed.cell_start, sorted_cloud.cell_start)
    assert np.array_equal(indexed.ident[indexed.members[:listed]], sorted_cloud.ident[:listed])
    assert indexed.n == PARCELS
    assert np.array_equal(sorted_cloud.members[:listed], np.arange(listed))  # a sort's members: the identity


@pytest.mark.parametrize("scheme", [name for name, code in COLLISION_SCHEMES.codes().items() if code is not None])
def test_a_collision_step_on_an_indexed_cloud_is_the_sorted_clouds_to_the_bit(scheme):
    # Arrange
    indexed, sorted_cloud = _shuffled_cloud(2), _shuffled_cloud(2)
    indexed.index()
    sorted_cloud.sort()
    volume = np.full(N_CELLS, 2e-6)  # ~18 parcels of W 1e3-2e3 per cell: alpha ~ 0.8 %, several sub-cycles
    totals = []
    # Act
    for cloud in (indexed, sorted_cloud):
        counters = collide(scheme, cloud.velocity, cloud.omega, cloud.diameter, cloud.density, cloud.weight,
                           cloud.cell_start, volume, 2e-3, restitution=0.9, friction=0.3, g0="CarnahanStarling",
                           seed=7, step=3, members=cloud.members)
        totals.append(counters.as_dict())
    # Assert
    listed = int(indexed.cell_start[-1])
    assert totals[0] == totals[1] and totals[0]["accepted"] > 100
    assert _state_by_ident(indexed, indexed.members[:listed]) == _state_by_ident(sorted_cloud, range(listed))


def test_cell_volume_fraction_of_an_indexed_cloud_is_the_sorted_clouds():
    indexed, sorted_cloud = _shuffled_cloud(3), _shuffled_cloud(3)
    indexed.index()
    sorted_cloud.sort()
    volume = np.full(N_CELLS, 2e-6)
    from_index = cell_volume_fraction(indexed.diameter, indexed.weight, indexed.cell_start, volume, indexed.members)
    from_sort = cell_volume_fraction(sorted_cloud.diameter, sorted_cloud.weight, sorted_cloud.cell_start, volume)
    assert np.allclose(from_index, from_sort, rtol=1e-12, atol=0.0)


def test_a_box_sorted_every_tenth_step_keeps_its_collision_rate():
    # the built-in elastic box (20 000 parcels, 200 steps, ~7e4 collisions), sorted in memory every 10th step and
    # indexed between: the measured rate stays within the box's own tolerance, 4 Poisson sigma + 0.5 % (2.1 %)
    summary = simulate_box(load_scene("box", ["particles.sort_interval=10"])).summary
    assert abs(summary["collision_rate_ratio"] - 1.0) <= summary["collision_rate_tolerance"]
