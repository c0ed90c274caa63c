"""Large particle time steps (issue 9): statistics are time integrals along the paths, so a step that crosses
several cells still fills every cell it crosses (wave 1 sampled end positions: at dt = 0.05 s axial rows of
alpha were exactly 0, alpha_b/alpha_t +9.7 %, alpha_w/alpha_c(4 m) -25 %).

The seed particles (0.406 mm, babovsky_pairs collisions) tracked one-way in the converged gas-only riser field,
2 s warm-up and a 2 s window in 8 batches, at dt = 0.002 and 0.02 s: alpha_b/alpha_t within 1.5 % and
alpha_w/alpha_c at 4 m within 3 % or three standard errors of the difference, whichever is larger (batch
means of both runs; measured at 20 000 parcels with the issue-9 Langevin closure: 1.3663 / 1.3687 and
0.851 / 0.826, batch SEs 0.001-0.002 and 0.011-0.015, so the difference of the wall/core ratios has an SE of
~1.8 % and a fixed 3 % was a 1.7-sigma test: 0.854 / 0.822 on another converged gas field failed it); at
dt = 0.05 s no axial row of alpha is zero.
"""

import numpy as np
import pytest

from foamcouple.case import Case
from foamcouple.collider import Collider
from foamcouple.foam.fields import read_gas_field
from foamcouple.post import profiles
from foamcouple.tracker import Tracker

pytestmark = [pytest.mark.openfoam, pytest.mark.slow]

BATCHES = 8


def _figures(case, dt, parcels):
    scene = Case(case).scene.replace(**{"particles.dt": dt, "particles.parcels": parcels, "run.seed": 4,
                                             "collisions.scheme": "babovsky_pairs"})
    tracker = Tracker(scene, read_gas_field(Case(case), scene))
    collider = Collider(scene, tracker.mesh.ring_volumes())
    tracker.run(int(round(2.0 / dt)), collide=collider.collide)
    batches = []
    for _ in range(BATCHES):
        statistics = tracker.cell_statistics()
        tracker.run(int(round(2.0 / BATCHES / dt)), statistics=statistics, collide=collider.collide)
        batches.append(statistics.result()["volume_fraction"])
    alpha = np.mean(batches, axis=0)
    figures, errors = profiles.key_figures_with_errors(tracker.mesh, alpha, np.array(batches))
    return figures, profiles.axial_profile(tracker.mesh, alpha)[1], errors


def test_ten_times_the_seed_step_keeps_the_structure_figures(riser_gas_case):
    fine, _, fine_se = _figures(riser_gas_case, 0.002, 20_000)
    coarse, _, coarse_se = _figures(riser_gas_case, 0.02, 20_000)
    assert coarse["alpha_bottom_over_top"] == pytest.approx(fine["alpha_bottom_over_top"], rel=0.015)
    key = "alpha_wall_over_core_4"
    difference_se = np.hypot(fine_se[key], coarse_se[key])
    assert abs(coarse[key] - fine[key]) <= max(0.03 * fine[key], 3.0 * difference_se), (coarse[key], fine[key],
                                                                                      difference_se)


def test_a_step_crossing_many_cells_leaves_no_row_empty(riser_gas_case):
    _, axial, _ = _figures(riser_gas_case, 0.05, 10_000)
    assert np.all(axial > 0.0)
