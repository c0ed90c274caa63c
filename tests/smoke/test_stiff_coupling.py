"""Stiff two-way coupling never "converges" on noise (issue 9): 1 um particles (tau_p = 3 us << dt = 2 ms) at
G_s = 100 kg/m^2 s, no collisions, two seeds. Either the run converges and its pressure drop is within 10 % of
the mixture momentum balance (gas-only drop + solids weight + solids acceleration), or it ends NOT converged
with exit code 3 and says which test failed. Wave 1 reported "converged" at -4782 and +13 490 Pa against
~ +1500 Pa, exit code 0.

Measured at 5000 parcels, 2 s windows: converged after 8 outer iterations, dp_total 1531 Pa against a balance
of 1498 Pa (+2.2 %). CI runs 3000 parcels and 1 s windows and the first seed (``slow``: FOAMCOUPLE_FULL=1 runs
5000 and 2 s, and both seeds; each run is ~5 min of CI on the 2-core machine).
"""

from __future__ import annotations

import json

import pytest

from tests.conftest import foamcouple_cli
from tests.physics.box_common import FULL

pytestmark = [pytest.mark.openfoam, pytest.mark.slow]

SIZE = (("particles.parcels=5000",) if FULL else
        ("particles.parcels=3000", "coupling.warmup_time=1.0", "coupling.averaging_time=1.0"))


@pytest.mark.parametrize("seed", [12345, 1] if FULL else [12345])
def test_stiff_two_way_converges_on_the_balance_or_says_not_converged(tmp_path, seed):
    case = tmp_path / "stiff"
    setup = foamcouple_cli("setup", "riser", "-o", str(case), "particles.diameter=1e-6", "particles.mass_flux=100",
                           "collisions.scheme=off", f"run.seed={seed}", *SIZE)
    assert setup.returncode == 0, setup.stderr
    run = foamcouple_cli("run", str(case))
    summary = json.loads((case / "postProcessing" / "foamcouple" / "coupling.json").read_text())
    balance = summary["dp_gas_only_Pa"] + summary["dp_solids_weight_Pa"] + summary["dp_solids_acceleration_Pa"]
    assert run.returncode in (0, 3), run.stderr
    assert summary["converged"] == (run.returncode == 0)
    if run.returncode == 0:
        assert abs(summary["dp_total_Pa"] - balance) <= 0.1 * abs(summary["dp_total_Pa"]), summary
    else:
        assert "NOT converged" in run.stderr and summary["convergence_failures"]
