"""What a coupled riser needs from its scene alone is refused by ``setup`` (issue 32), not by ``run`` after its
first gas solve: an inflow that sets the parcel weight (``particles.velocity`` and ``particles.mass_flux`` > 0;
a particle mass in floating point: ``particles.diameter=1e-300`` was a ZeroDivisionError), and g0's cap below its
closure's packing (``collisions.alpha_max=0.7`` with MaAhmadi, 0.644). ``foamcouple/scenes/riser.py``."""

from __future__ import annotations

import pytest

from foamcouple.cli import main


@pytest.mark.parametrize("overrides, words", [
    (["particles.diameter=1e-300"], ["particles.diameter = 1e-300", "particle mass 0 kg", "beyond floating point"]),
    (["particles.mass_flux=0"], ["particles.mass_flux = 0", "must be > 0"]),
    (["particles.velocity=0"], ["particles.velocity = 0", "must be > 0"]),
    (["collisions.g0=MaAhmadi", "collisions.alpha_max=0.7"], ["collisions.alpha_max = 0.7", "MaAhmadi"]),
], ids=["d-1e-300", "no-mass-flux", "no-velocity", "g0-cap"])
def test_setup_refuses_a_riser_its_run_cannot_start(tmp_path, capsys, overrides, words):
    out = tmp_path / "case"
    assert main(["setup", "riser", "-o", str(out), *overrides]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("foamcouple: ") and all(w in lines[0] for w in words), lines
    assert not out.exists()


def test_the_gas_alone_needs_no_particle_inflow(tmp_path):
    assert main(["setup", "riser", "-o", str(tmp_path / "case"), "coupling.mode=off", "particles.mass_flux=0"]) == 0
