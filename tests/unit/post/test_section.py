"""The measuring-section reductions of a vertical pipe flow (foamcouple.post.section) on fields with known
answers: exact for profiles linear in r (the near-wall points are linear interpolations), zero development
change for a z-independent field, the development change of a field that grows linearly in z."""

import numpy as np
import pytest

from foamcouple.mesh import AxisymmetricMesh
from foamcouple.post import section
from foamcouple.scene import Geometry


@pytest.fixture()
def mesh():
    return AxisymmetricMesh.from_geometry(Geometry(length=5.0, diameter=0.0305, cells_radial=10, cells_axial=200))


def test_linear_profile_gives_exact_figures(mesh):
    r, z = mesh.cell_centres_rz()
    gas = 20.0 - 8.0 * r / mesh.radius  # linear in r, the same at every height
    k = np.full(mesh.n_cells, 0.06)
    particles = 18.0 - 6.0 * r / mesh.radius
    batches = np.array([particles + 0.1 * (-1) ** b for b in range(8)])
    figures, table = section.section_figures(mesh, 15.0, gas, k, particles, batches)
    r0 = r[0] / mesh.radius
    assert figures["gas_centre_velocity"] == pytest.approx(20.0 - 8.0 * r0, rel=1e-12)
    assert figures["gas_centre_over_bulk"] == pytest.approx((20.0 - 8.0 * r0) / 15.0, rel=1e-12)
    assert figures["gas_velocity_0.95R"] == pytest.approx(20.0 - 8.0 * 0.95, rel=1e-12)
    assert figures["particle_velocity_0.93R"] == pytest.approx(18.0 - 6.0 * 0.93, rel=1e-12)
    assert figures["turbulence_intensity_centre"] == pytest.approx(np.sqrt(2 * 0.06 / 3) / (20.0 - 8.0 * r0))
    assert figures["gas_development_change_20D"] == pytest.approx(0.0, abs=1e-14)
    assert figures["particle_development_change_20D"] == pytest.approx(0.0, abs=1e-14)
    # batches alternate by ±0.1: SE = std(ddof=1)/sqrt(8) of ±0.1
    expected_se = np.std([0.1 * (-1) ** b for b in range(8)], ddof=1) / np.sqrt(8)
    assert figures["standard_errors"]["particle_centre_velocity"] == pytest.approx(expected_se, rel=1e-10)
    assert set(table) >= {"r_over_R", "gas_axial_velocity", "particle_axial_velocity", "particle_axial_velocity_se"}


def test_development_change_of_a_growing_field(mesh):
    """U = a z: the change between the section and 20 D upstream is a 20 D / U_b, to within one row (each band
    is the whole rows whose centres lie within ±2.5 D of its height)."""
    _, z = mesh.cell_centres_rz()
    gas = 10.0 + 0.5 * z
    figures, _ = section.section_figures(mesh, 10.0, gas, np.full(mesh.n_cells, 0.01))
    row = mesh.length / mesh.cells_axial
    assert figures["gas_development_change_20D"] == pytest.approx(0.5 * 20 * 0.0305 / 10.0, abs=0.5 * row / 10.0)
    assert "particle_centre_velocity" not in figures
    assert figures["section_height_m"] == pytest.approx(5.0 - 10 * 0.0305)
