"""A diverging simpleFoam run ends in one clear error that quotes the log, not in garbage (issue 2).

A uniform particleForce of 1e8 m/s² blows the riser up in the first SIMPLE iteration (continuity error
~2e3, above the runner's 1e3 threshold), with the real solver."""

import numpy as np
import pytest

from foamcouple.case import Case
from foamcouple.errors import FoamcoupleError
from foamcouple.foam import library
from foamcouple.foam.case import PATCHES, write_foam_case
from foamcouple.foam.fields import write_cell_field
from foamcouple.foam.gas import run_gas_case
from foamcouple.scene import load_scene

pytestmark = [pytest.mark.openfoam,
              pytest.mark.skipif(not library.is_current(), reason="fvOption library not built (make library)")]


def test_diverged_solver_is_a_clear_error(tmp_path):
    scene = load_scene("riser", ["coupling.mode=two-way"])
    write_foam_case(scene, Case(tmp_path))
    n = scene.geometry.cells_radial * scene.geometry.cells_axial
    write_cell_field(tmp_path / "0", "particleForce", np.tile([0.0, 0.0, 1e8], (n, 1)), PATCHES["riser"])
    write_cell_field(tmp_path / "0", "particleSp", np.zeros(n), PATCHES["riser"])

    with pytest.raises(FoamcoupleError) as error:
        run_gas_case(scene, Case(tmp_path))

    message = str(error.value)
    assert "diverged" in message and "log.simpleFoam" in message and "\n" not in message
    assert not (tmp_path / "postProcessing" / "foamcouple" / "summary.json").exists()
