"""The seed riser, gas only: 17.9 diameters is too short to develop (DESIGN §8), so the pressure drop
exceeds the fully developed 11.4 Pa (2.27 Pa/m x 5 m) and the centreline still accelerates at the outlet."""

import pytest

from foamcouple.case import Case
from foamcouple.foam.fields import read_gas_field

pytestmark = pytest.mark.openfoam


def test_converges_within_a_thousand_iterations(riser_gas_case, summary_of):
    summary = summary_of(riser_gas_case)
    assert summary["converged"] and summary["iterations"] < 1000


def test_pressure_drop_exceeds_fully_developed(riser_gas_case, summary_of):
    assert summary_of(riser_gas_case)["dp_total_Pa"] > 11.4


def test_centreline_velocity_still_rising_at_outlet(riser_gas_case):
    scene = Case(riser_gas_case).scene
    gas = read_gas_field(Case(riser_gas_case), scene)
    nr, nz = scene.geometry.cells_radial, scene.geometry.cells_axial
    axis = gas.u_z[::nr]
    assert axis.shape == (nz,)
    assert axis[-1] > axis[-11] > axis[nz // 2] > scene.gas.velocity
