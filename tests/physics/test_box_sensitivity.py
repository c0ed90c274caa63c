"""``foamcouple sensitivity`` on the periodic box (issue 14): the collision rate's Sobol' indices to the
restitution e, the friction μ and the volume fraction α with the Carnahan–Starling g0.

Kinetic theory: Z = (1/2) n² π d² g0(α) √(16 T/π) with n ∝ α, so Z ∝ α² g0(α): a factor ~60 over
α = 0.05–0.3, while e and μ act only through the cooling of the box, and the runs last 0.5 collision times
at most (ν ≤ 2500 /s at α = 0.3, T = 0.01 m²/s², 0.2 ms), so they change Z by far less than its Monte Carlo
noise. Expected: α's total index dominates (its interval above 0.5 and 100× the others), μ's total index is
zero within its bootstrap interval, and both e and μ are marked below the run noise. Every run shares
``run.seed`` (common random numbers). Reduced size: N = 16 (80 box runs, ~25 s); ``FOAMCOUPLE_FULL=1``: N = 64.
"""

from __future__ import annotations

import csv

import pytest

from foamcouple.cli import main
from tests.physics.box_common import FULL

pytestmark = pytest.mark.slow

SAMPLES = 64 if FULL else 16
BASE = ['collisions.g0="CarnahanStarling"', "particles.parcels=1000", "box.cells=2", "box.end_time=2e-4",
        "particles.dt=2e-5", "box.output_interval=1"]


def test_volume_fraction_dominates_the_collision_rate_and_friction_is_nil(tmp_path):
    # Arrange
    out = tmp_path / "sensitivity"
    # Act
    code = main(["sensitivity", "box", "-o", str(out), "--samples", str(SAMPLES), "--vary",
                 "collisions.restitution=0.8:1", "--vary", "collisions.friction=0:0.5", "--vary",
                 "box.volume_fraction=0.05:0.3", "--outputs", "collision_rate_measured", *BASE])
    # Assert
    assert code == 0
    with open(out / "sensitivity.csv") as handle:
        rows = {row["input"]: {k: float(v) if k not in ("output", "input") and v not in ("True", "False") else v
                               for k, v in row.items()} for row in csv.DictReader(handle)}
    alpha, restitution, friction = (rows[k] for k in ("box.volume_fraction", "collisions.restitution",
                                                      "collisions.friction"))
    assert alpha["ST"] - alpha["ST_conf"] > 0.5
    assert alpha["ST"] > 100 * max(restitution["ST"], friction["ST"])
    assert abs(friction["ST"]) <= friction["ST_conf"]
    assert restitution["ST_below_noise"] == "True" and friction["ST_below_noise"] == "True"
    assert alpha["ST_below_noise"] == "False"
    assert 0.0 < alpha["noise_share"] < 0.1  # the runs' batch SEs are known and small against Var(Z)
    assert (out / "sensitivity.png").stat().st_size > 0
    assert "| collision_rate_measured | box.volume_fraction |" in (out / "sensitivity.md").read_text()
    with open(out / "samples.csv") as handle:
        assert len(list(csv.DictReader(handle))) == SAMPLES * 5
