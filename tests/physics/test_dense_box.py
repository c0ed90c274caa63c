"""Dense elastic box, Carnahan-Starling g0 (issue 9, item 8 and deliverable 7): alpha = 0.1, 0.3 and 0.55
(g0 = 1.303, 2.478, 7.956), nu dt = 0.1 and ~3 (sub-cycled: ~16 sub-cycles keep every acceptance probability
below max_probability; without them the pairwise rate saturates, DESIGN §5: -52 % at nu dt = 2), 20 parcels
per cell, 1000 steps. Acceptance: the default scheme (``Scene().collisions.scheme``) counts
Z = (1/2) n^2 sigma <g> g0 within 4/sqrt(N_coll) + 0.5 % of theory; ``ntc`` is held to the same at nu dt ~ 3
(its (sigma g)_max is refreshed per sub-cycle; at nu dt = 0.1 the README table has its numbers).

Tolerance. (i) Counting: the accepted pairs are nearly Poisson, relative sd 1/sqrt(N_coll): 4/sqrt(N_coll) is
>= 4 sigma. (ii) The sample: the pair schemes conserve momentum and energy in every collision, so the i.i.d.
Maxwellian start is stationary and the expected rate is exact, but the drawn start's cell occupancies and cell
energies carry a sampling error. While parcels stay in their cells it does not average out: at alpha = 0.55,
nu dt = 0.1 they move sqrt(6 D t) ~ 0.2 mm (D = 1.5 T/nu, 100 collision times) in 1.25 mm cells, so only the
number of cells beats it down. Measured sd of the whole ratio over seeds (counting included), babovsky_pairs,
alpha = 0.55: at nu dt = 0.1, 0.37 % with 512 cells (12 seeds), 0.17 % with 1728 cells (10 seeds), 0.10 % with
the test's 4096 cells of 1.25 mm (8 seeds; tolerance 0.70 % = 6.7 sd); at nu dt ~ 3
(3000 collision times, parcels partly mix) 0.11 % with the test's 512 cells (20 seeds; 0.60 % = 5.5 sd), but
0.35 % with 216 cells of 3.3 mm (6 seeds), hence not fewer. The finite-sample <g> that the +0.5 % was meant
for is part of this.

Measured (seed 21), ratio at alpha = 0.1 / 0.3 / 0.55: babovsky_pairs 1.0000 / 1.0012 / 1.0023 at nu dt = 0.1
(tolerance 0.70 %), 0.9997 / 0.9993 / 1.0010 at nu dt ~ 3 (0.60 %); ntc 1.0006 / 1.0003 / 1.0002 and
1.0000 / 0.9996 / 0.9999; energy unchanged to 1e-10 in all.

nanbu_babovsky (selectable for comparison, not the default) misses this acceptance. Its one-sided update
shrinks the velocity spread inside a cell for as long as parcels stay in it (model and fit in
foamcouple/collider.py): the deficit grows with H = h nu/sqrt(T), the cell size in collision lengths, over
N - 1, not with the step (the old explanation, 1 - nu dt/(3N) per step, was wrong: the bias is the same at
nu dt = 0.1 without sub-cycling). The test asserts that it IS biased, by what the model behind
:func:`foamcouple.collider.one_sided_bias_warning` predicts (within x0.5-2; measured x0.7-1.5), and that the box
warns. Measured here (the last 80 % of the run; alpha = 0.1 / 0.3 / 0.55): 0.982 / 0.857 / 0.596 at nu dt = 0.1,
0.976 / 0.935 / 0.634 at nu dt ~ 3, model 0.978 / 0.897 / 0.690 (its deficit x0.63-1.39 of the model's; at
nu dt ~ 3 the deficit is 0.6-1.1 of that at 0.1: a 3-collision-length flight per step mixes a little more).
The whole-run ratio against the initial temperature, 1000 steps of 10 240 parcels at 2.5 mm:
0.986 / 0.849 / 0.637 at nu dt = 0.1 and 0.969 / 0.726 / 0.624 at nu dt ~ 3 (T ends at 1.30 / 0.44 / 0.66 T0).
Its rate is taken against theory at the current temperature, interval by interval, over the last 80 %
of the run (its energy random-walks: relative spread sqrt(c/(1.5 N)) after c updates per parcel, 20 % after 600), of
1000 steps at nu dt = 0.1 and 200 at nu dt = 3 (>= 100 collision times: the deficit settles within ~H/16).
Two elastic parcels alone in one cell: the pair schemes keep their energy to round-off, nanbu_babovsky cools
them (|g|^2 shrinks by e^-1 per update on average; measured T/T0 = 2.1e-4 after 3000 steps of nu dt = 0.1).
At e = 0 too: no NaN, no negative or non-finite probability, and cooling."""

import math

import numpy as np
import pytest

from foamcouple.collider import one_sided_rate_ratio
from foamcouple.physics.g0 import radial_distribution
from foamcouple.scene import Scene
from tests.physics.box_common import box_scene, nu0

DEFAULT = Scene().collisions.scheme
ALPHAS = (0.1, 0.3, 0.55)
NU_DT = (0.1, 3.0)
STEPS = 1000
CELLS = {0.1: 16, 3.0: 8}  # 81 920 and 10 240 parcels: see the sampling sd above (3-9 s a case)
# 2.5 mm cells, 20 per cell: 10 240 parcels; at alpha = 0.1 (deficit ~2 %, near the 0.5 % + counting of the
# acceptance) 81 920 in a box twice as large, the same cells
NANBU_BOX = {0.1: (16, 0.04), 0.3: (8, 0.02), 0.55: (8, 0.02)}
NANBU_STEPS = {0.1: 1000, 3.0: 200}  # >= 100 collision times: its deficit has settled after the first 20 %
CASES = [pytest.param(alpha, nu_dt, id=f"{alpha}-{nu_dt:g}") for nu_dt in NU_DT for alpha in ALPHAS]


def _g0(alpha):
    return float(radial_distribution("CarnahanStarling", alpha, 0.6))


def _scene(scheme, alpha, nu_dt, cells, restitution=1.0, steps=STEPS, output_interval=STEPS, parcels=None,
           length=0.02):
    dt = nu_dt / nu0(alpha, _g0(alpha))
    return box_scene(**{
        "box.length": length,
        "collisions.scheme": scheme, "collisions.restitution": restitution, "collisions.friction": 0.0,
        "collisions.g0": "CarnahanStarling", "box.cells": cells, "box.volume_fraction": alpha,
        "particles.parcels": parcels or 20 * cells**3, "particles.dt": dt, "box.end_time": steps * dt,
        "box.output_interval": output_interval, "run.seed": 21,
    })  # fmt: skip


def _check_counters(summary, nu_dt):
    assert summary["nu_dt"] == pytest.approx(nu_dt, rel=0.02)
    counters = summary["counters"]
    assert counters["probabilities_above_one"] == 0 and counters["invalid_probabilities"] == 0
    if nu_dt > 1:
        assert summary["mean_sub_cycles"] > 5


@pytest.mark.parametrize(("alpha", "nu_dt"), CASES)
def test_dense_elastic_rate_of_the_default_scheme(alpha, nu_dt):
    _check_rate(DEFAULT, alpha, nu_dt)


@pytest.mark.parametrize("alpha", ALPHAS)
def test_dense_elastic_rate_ntc_sub_cycled(alpha):
    _check_rate("ntc", alpha, 3.0)


def _check_rate(scheme, alpha, nu_dt):
    from foamcouple.box import simulate_box

    # Arrange / Act
    summary = simulate_box(_scene(scheme, alpha, nu_dt, CELLS[nu_dt])).summary
    # Assert
    _check_counters(summary, nu_dt)
    assert summary["steps"] >= 1000 and summary["parcels_per_cell"] == 20
    if scheme in ("babovsky_pairs", "ntc"):  # energy exact per collision at e = 1, mu = 0
        assert summary["final_temperature"] == pytest.approx(summary["initial_temperature"], rel=1e-10)
    tolerance = 4.0 / math.sqrt(summary["parcel_collisions"]) + 0.005
    assert summary["collision_rate_tolerance"] == pytest.approx(tolerance)
    assert abs(summary["collision_rate_ratio"] - 1.0) < tolerance, (summary["collision_rate_ratio"], tolerance)
    assert summary["warnings"] == []


@pytest.mark.parametrize("nu_dt", NU_DT)
@pytest.mark.parametrize("alpha", ALPHAS)
def test_nanbu_babovsky_undercounts_as_its_model_predicts(alpha, nu_dt):
    from foamcouple.box import simulate_box

    # Arrange / Act
    cells, length = NANBU_BOX[alpha]
    scene = _scene("nanbu_babovsky", alpha, nu_dt, cells, steps=NANBU_STEPS[nu_dt], output_interval=10, length=length)
    result = simulate_box(scene)
    summary, rows = result.summary, result.rows
    # Assert: the rate per interval against theory at the interval's temperature (Z ~ sqrt(T))
    _check_counters(summary, nu_dt)
    t0 = summary["initial_temperature"]
    sqrt_t = 0.5 * (np.sqrt(rows["T"][1:]) + np.sqrt(rows["T"][:-1])) / math.sqrt(t0)
    ratio = np.diff(rows["collisions"]) / np.diff(rows["t"]) / (summary["collision_rate_theory"] * sqrt_t)
    window = slice(len(ratio) // 5, None)  # the last 80 % (>= 80 collision times; the first 20 settle)
    steady = float(ratio[window].mean())
    window_collisions = summary["parcel_collisions"] * 0.8
    nu = summary["nu_dt"] / summary["dt"]
    predicted = one_sided_rate_ratio(summary["parcels_per_cell"], scene.box.length / scene.box.cells, nu, t0)
    # it misses the acceptance above, also held to the window's own (wider) tolerance
    tolerance = 4.0 / math.sqrt(window_collisions) + 0.005
    assert 1.0 - steady > tolerance, (steady, tolerance)
    assert 0.5 < (1.0 - steady) / (1.0 - predicted) < 2.0, (steady, predicted)
    (warning,) = summary["warnings"]
    assert "collisions.scheme" in warning and "babovsky_pairs" in warning and f"alpha = {alpha:.3g}" in warning


@pytest.mark.parametrize("scheme", [DEFAULT, "nanbu_babovsky"])
def test_two_elastic_parcels_alone_in_a_cell(scheme):
    from foamcouple.box import simulate_box

    # Arrange: one cell of a periodic box, so the two parcels never leave it; alpha = 0.1, nu dt = 0.1
    scene = _scene(scheme, 0.1, 0.1, cells=1, steps=3000, output_interval=100, parcels=2)
    # Act
    summary = simulate_box(scene).summary
    # Assert
    temperature = summary["final_temperature"] / summary["initial_temperature"]
    if scheme == "nanbu_babovsky":
        assert temperature < 1e-3  # measured 2.1e-4 (seed 21; 1.7e-5 with seed 3): "cools them 10^4 x" (issue 9)
        assert "a closed cell" in summary["warnings"][0]
    else:
        assert summary["parcel_collisions"] > 100  # measured 378
        assert temperature == pytest.approx(1.0, abs=1e-12)
        assert summary["warnings"] == []


@pytest.mark.parametrize("scheme", ["nanbu_babovsky", "babovsky_pairs", "ntc"])
def test_dense_fully_inelastic_stays_finite(scheme):
    from foamcouple.box import simulate_box

    result = simulate_box(_scene(scheme, 0.1, 3.0, cells=17, restitution=0.0, steps=4, output_interval=1,
                                 parcels=100_000))  # fmt: skip
    rows = np.column_stack(list(result.rows.values()))
    assert np.all(np.isfinite(rows))
    assert result.counters.invalid_probabilities == 0 and result.counters.probabilities_above_one == 0
    assert np.all(np.diff(result.rows["T"]) < 0) and result.rows["T"][-1] > 0
