"""Cloud: structure of arrays, add, counting sort by cell with cell_start offsets, resident mass."""

import numpy as np

from foamcouple.cloud import SCALARS, Cloud


def test_bytes_per_parcel_documented():
    assert Cloud.BYTES_PER_PARCEL == 148
    assert "eddy_lifetime" in SCALARS


def test_sort_groups_by_cell_drops_left_parcels_and_carries_every_array():
    # Arrange
    cloud = Cloud(n_cells=4, capacity=2)
    slots = cloud.add(6)
    cloud.cell[slots] = [2, -1, 0, 2, 3, -1]
    cloud.eddy_lifetime[slots] = np.arange(6.0)
    cloud.position[slots, 0] = np.arange(6.0)
    cloud.weight[slots] = 1.0
    cloud.diameter[slots] = 1e-3
    cloud.density[slots] = 1000.0
    # Act
    dropped = cloud.sort()
    # Assert
    assert dropped == 2 and cloud.n == 4
    assert list(cloud.live("cell")) == [0, 2, 2, 3]
    assert list(cloud.cell_start) == [0, 1, 1, 3, 4]
    assert list(cloud.live("ident")) == [2, 0, 3, 4]
    assert list(cloud.live("eddy_lifetime")) == [2.0, 0.0, 3.0, 4.0]
    assert list(cloud.live("position")[:, 0]) == [2.0, 0.0, 3.0, 4.0]


def test_resident_mass_excludes_slots_awaiting_the_sort():
    cloud = Cloud(n_cells=2)
    slots = cloud.add(3)
    cloud.weight[slots], cloud.diameter[slots], cloud.density[slots] = 2.0, 1e-3, 1000.0
    cloud.cell[slots] = [0, -1, 1]
    one = 2.0 * 1000.0 * np.pi * 1e-9 / 6
    assert cloud.resident_count == 2
    assert np.isclose(cloud.resident_mass, 2 * one, rtol=1e-15)
    assert np.isclose(cloud.real_mass, 3 * one, rtol=1e-15)


def test_add_resets_eddy_state_so_a_new_parcel_draws_an_eddy():
    cloud = Cloud(n_cells=1)
    slots = cloud.add(2)
    assert np.all(cloud.eddy_age[slots] >= cloud.eddy_lifetime[slots])


def test_repeated_sorts_through_the_swapped_spares_keep_every_array_with_its_parcel():
    # Arrange: the sort swaps each array with a spare, so a second sort writes into the first one's arrays
    cloud = Cloud(n_cells=5)
    slots = cloud.add(40)
    rng = np.random.default_rng(2)
    cloud.cell[slots] = rng.integers(0, 5, 40)
    for name in ("position", "velocity", "omega", "eddy_velocity"):
        getattr(cloud, name)[slots] = cloud.ident[slots, None] + np.arange(3) / 4
    for name in SCALARS:
        getattr(cloud, name)[slots] = cloud.ident[slots] + 0.5
    # Act
    for _ in range(3):
        cloud.sort()
        cloud.cell[: cloud.n] = rng.integers(-1, 5, cloud.n)
    cloud.sort()
    # Assert: every row still belongs to the parcel of its id, sorted by cell
    ident = cloud.live("ident")
    assert np.all(np.diff(cloud.live("cell")) >= 0) and cloud.n < 40
    for name in ("position", "velocity", "omega", "eddy_velocity"):
        np.testing.assert_array_equal(cloud.live(name), ident[:, None] + np.arange(3) / 4)
    for name in SCALARS:
        np.testing.assert_array_equal(cloud.live(name), ident + 0.5)
