"""The particleSources fvOption on the riser, gas only: a uniform force f along z over length L lowers
the kinematic pressure drop by f L (2 m/s^2 x 5 m = 10 m^2/s^2); a uniform drag coefficient Sp raises
it by about Sp U_b L (0.25 x 8 x 5 = 10; not exact: -Sp U acts on the local, not the bulk, velocity);
serial and parallel runs agree."""

import numpy as np
import pytest

from foamcouple.case import Case
from foamcouple.foam import library
from foamcouple.foam.case import PATCHES, write_foam_case
from foamcouple.foam.fields import write_cell_field
from foamcouple.foam.gas import run_gas_case
from foamcouple.foam.summary import kinematic_pressure_drop
from foamcouple.scene import load_scene

pytestmark = [pytest.mark.openfoam,
              pytest.mark.skipif(not library.is_current(), reason="fvOption library not built (make library)")]

# Tight residualControl: the serial/parallel comparison is at 1e-5 of a small pressure drop.
TOLERANCE = "gas.tolerance=1e-6"


@pytest.fixture(scope="module")
def pressure_drop(tmp_path_factory):
    """Kinematic pressure drop of a riser run with uniform sources, memoised per (force, Sp, np)."""
    root, done = tmp_path_factory.mktemp("sources"), {}

    def run(force: float, sp: float, np_ranks: int = 1) -> float:
        key = (force, sp, np_ranks)
        if key not in done:
            scene = load_scene("riser", ["coupling.mode=two-way", TOLERANCE, f"run.np={np_ranks}"])
            case = root / f"f{force}-sp{sp}-np{np_ranks}"
            write_foam_case(scene, Case(case))
            n = scene.geometry.cells_radial * scene.geometry.cells_axial
            write_cell_field(case / "0", "particleForce", np.tile([0.0, 0.0, force], (n, 1)), PATCHES["riser"])
            write_cell_field(case / "0", "particleSp", np.full(n, sp), PATCHES["riser"])
            assert run_gas_case(scene, Case(case))["converged"]
            done[key] = kinematic_pressure_drop(Case(case))
        return done[key]

    return run


def test_uniform_force_lowers_pressure_drop_by_f_times_length(pressure_drop):
    assert pressure_drop(0.0, 0.0) - pressure_drop(2.0, 0.0) == pytest.approx(10.0, rel=0.005)


def test_implicit_drag_raises_pressure_drop(pressure_drop):
    assert pressure_drop(0.0, 0.25) - pressure_drop(0.0, 0.0) == pytest.approx(10.0, rel=0.03)


def test_serial_and_parallel_agree(pressure_drop):
    assert pressure_drop(2.0, 0.0, np_ranks=2) == pytest.approx(pressure_drop(2.0, 0.0), rel=1e-5)
