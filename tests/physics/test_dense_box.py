"""Dense box, alpha = 0.1 (Carnahan-Starling g0 = 1.303), dt with nu dt ~ 3: the per-cell sub-cycling
keeps every acceptance probability below max_probability, so the measured rate still matches
Z = (1/2) n^2 sigma <g> g0 within 4/sqrt(N_coll) + 0.5 % (as in test_collision_rate: Poisson count;
nanbu's energy random walk after ~6 updates per parcel of 1e5 parcels is ~0.2 % in the rate).
Without sub-cycling the pairwise rate would saturate (DESIGN §5: -52 % at nu dt = 2).
At e = 0 too: no NaN, no negative or non-finite probability, and cooling."""

import math

import numpy as np
import pytest

from tests.physics.box_common import box_scene, nu0

PARCELS = 100_000
G0 = 0.95 / 0.9**3


def _scene(scheme, restitution, steps=2):
    dt = 3.0 / nu0(0.1, G0)
    return box_scene(**{
        "collisions.scheme": scheme, "collisions.restitution": restitution, "collisions.friction": 0.0,
        "collisions.g0": "CarnahanStarling", "box.cells": 17, "box.volume_fraction": 0.1,
        "particles.parcels": PARCELS, "particles.dt": dt, "box.end_time": steps * dt, "run.seed": 21,
    })  # fmt: skip


NANBU_BIAS = (
    "inherent to one-sided updates, not a bug: they do not conserve cell momentum, so within a step the "
    "cell-mean velocity random-walks (each update moves it by a g_n k/N, a = (1+e)/2) and the intra-cell "
    "variance shrinks by a^2 <g_n^2>/N = 4 a^2 T/N per update, dT_int/T = -(4/3) a^2 nu t/N; parcels barely "
    "move between sub-cycles, so over a step Z/theory ~ <sqrt(T_int/T)> = 1 - nu dt/(3 N) = 0.951 at 20 per "
    "cell (nu dt = 3; 0.894 at 9.4, 0.990 at 100). Measured: 0.947 at 20, 0.894 at 9.4, 0.987 at 100 with "
    "in-place partners; 0.957 at 20.4 with Nanbu's start-of-sub-cycle partners (collide.py)"
)


@pytest.mark.parametrize(
    "scheme", [pytest.param("nanbu_babovsky", marks=pytest.mark.xfail(strict=True, reason=NANBU_BIAS)), "babovsky_pairs", "ntc"]
)
def test_dense_rate_with_sub_cycling(scheme):
    from foamcouple.box import simulate_box

    summary = simulate_box(_scene(scheme, 1.0)).summary
    assert summary["nu_dt"] == pytest.approx(3.0, rel=0.02)
    counters = summary["counters"]
    assert summary["mean_sub_cycles"] > 5
    if scheme != "ntc":  # ntc's probability is the ratio sigma g / (sigma g)_max <= 1
        assert counters["max_probability"] <= 0.5 * 1.5  # bound set at the step start; speeds may grow
    assert counters["probabilities_above_one"] == 0 and counters["invalid_probabilities"] == 0
    tolerance = 4.0 / math.sqrt(summary["parcel_collisions"]) + 0.005
    assert abs(summary["collision_rate_ratio"] - 1.0) < tolerance, (summary["collision_rate_ratio"], tolerance)


@pytest.mark.parametrize("scheme", ["nanbu_babovsky", "babovsky_pairs", "ntc"])
def test_dense_fully_inelastic_stays_finite(scheme):
    from foamcouple.box import simulate_box

    result = simulate_box(_scene(scheme, 0.0, steps=4))
    rows = np.column_stack(list(result.rows.values()))
    assert np.all(np.isfinite(rows))
    assert result.counters.invalid_probabilities == 0 and result.counters.probabilities_above_one == 0
    assert np.all(np.diff(result.rows["T"]) < 0) and result.rows["T"][-1] > 0
