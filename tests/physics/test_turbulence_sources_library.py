"""The particleSources fvOption's turbulence terms on the riser, gas only (turbulence modulation): an implicit
sink particleSkSp = c (particleSepsSp = c) lowers k and epsilon, and the explicit sink -c k_B (-c eps_B) at
that run's own solution k_B (eps_B) gives the same solution: S = particleSk - particleSkSp k acts as written
on both equations (to the solver's tolerance)."""

import numpy as np
import pytest

from foamcouple.case import Case
from foamcouple.foam import library
from foamcouple.foam.case import PATCHES, write_foam_case
from foamcouple.foam.fields import read_cell_fields, write_cell_field
from foamcouple.foam.gas import run_gas_case
from foamcouple.scene import load_scene

pytestmark = [pytest.mark.openfoam,
              pytest.mark.skipif(not library.is_current(), reason="fvOption library not built (make library)")]

SINK = 2.0  # [1/s]


def _run(root, name, fields):
    scene = load_scene("riser", ["coupling.mode=two-way", "gas.tolerance=1e-6"])
    case = root / name
    write_foam_case(scene, Case(case))
    n = scene.geometry.cells_radial * scene.geometry.cells_axial
    write_cell_field(case / "0", "particleForce", np.zeros((n, 3)), PATCHES["riser"])
    for field, values in fields.items():
        write_cell_field(case / "0", field, np.broadcast_to(values, (n,)).copy(), PATCHES["riser"])
    assert run_gas_case(scene, Case(case))["converged"]
    return read_cell_fields(Case(case), ["k", "epsilon"])


def test_implicit_and_explicit_turbulence_sinks_act_as_written(tmp_path):
    # Act
    free = _run(tmp_path, "free", {})
    implicit = _run(tmp_path, "implicit", {"particleSkSp": SINK, "particleSepsSp": SINK})
    explicit = _run(tmp_path, "explicit", {"particleSk": -SINK * implicit["k"],
                                           "particleSeps": -SINK * implicit["epsilon"]})
    # Assert
    assert implicit["k"].mean() < 0.9 * free["k"].mean()
    for name in ("k", "epsilon"):
        np.testing.assert_allclose(explicit[name], implicit[name], rtol=2e-3, atol=1e-3 * implicit[name].mean())
