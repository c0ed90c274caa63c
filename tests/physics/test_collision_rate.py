"""Collision count of an elastic Maxwellian box against Z = (1/2) n^2 sigma <g> g0 (DESIGN §5, §8).

Tolerance: the count of N_coll accepted collisions is (nearly) Poisson, relative standard deviation
1/sqrt(N_coll) (1/sqrt(2 N_coll) for the half-counted one-sided updates); 4/sqrt(N_coll) is >= 4 sigma.
The +0.5 % covers the finite-sample <g> of the initial Maxwellian and, for nanbu_babovsky, the random
walk of the total energy (one-sided updates conserve it only on average): its relative spread after
c updates per parcel is ~ sqrt(c/(1.5 N)), here c ~ 2, N = 2e5: 0.3 % in T, 0.1 % in the mean rate.
With parcels at random positions N per cell is multinomial, <N(N-1)> = Nbar^2 (1 - 1/N_total), so the
pair count with the N - 1 other parcels matches n^2 also at 5 parcels per cell."""

import math

import pytest

from tests.physics.box_common import box_scene, nu0

PARCELS = 200_000


@pytest.mark.parametrize("scheme", ["nanbu_babovsky", "babovsky_pairs", "ntc"])
@pytest.mark.parametrize("per_cell", [20, 5])
def test_elastic_collision_rate_matches_theory(scheme, per_cell):
    # Arrange: alpha = 1 %, nu dt = 0.05, 20 steps (about one collision per parcel)
    cells = round((PARCELS / per_cell) ** (1 / 3))
    dt = 0.05 / nu0(0.01)
    scene = box_scene(**{
        "collisions.scheme": scheme, "collisions.restitution": 1.0, "collisions.friction": 0.0,
        "box.cells": cells, "box.volume_fraction": 0.01, "particles.parcels": PARCELS,
        "particles.dt": dt, "box.end_time": 20 * dt, "box.output_interval": 20, "run.seed": 7,
    })  # fmt: skip
    from foamcouple.box import simulate_box

    # Act
    result = simulate_box(scene).summary
    # Assert
    n_coll = result["parcel_collisions"]
    assert n_coll > 5e4
    tolerance = 4.0 / math.sqrt(n_coll) + 0.005
    ratio = result["collision_rate_measured"] / result["collision_rate_theory"]
    assert abs(ratio - 1.0) < tolerance, (ratio, tolerance)
    assert result["counters"]["probabilities_above_one"] == 0
    assert result["counters"]["invalid_probabilities"] == 0
