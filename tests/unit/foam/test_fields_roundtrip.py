"""Field I/O: the writer's per-cell fields come back bit for bit in OpenFOAM cell order (read from the time
directory, float64), uniform fields as one value per cell, and blockMesh's cells are exactly
foamcouple.mesh's structured (r, z) index."""

import numpy as np
import pytest

from foamcouple.case import Case
from foamcouple.foam.case import write_foam_case
from foamcouple.foam.fields import patch_types, read_cell_fields, write_cell_field
from foamcouple.foam.runner import mesh_case, run_app
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.scene import load_scene

pytestmark = pytest.mark.openfoam


@pytest.fixture(scope="module")
def small_riser(tmp_path_factory):
    scene = load_scene("riser", ["coupling.mode=off", "geometry.cells_radial=12", "geometry.cells_axial=30"])
    case = tmp_path_factory.mktemp("roundtrip")
    write_foam_case(scene, Case(case))
    mesh_case(Case(case))
    return scene, case


def test_random_fields_round_trip_exactly(small_riser):
    scene, case = small_riser
    n = AxisymmetricMesh.from_geometry(scene.geometry).n_cells
    rng = np.random.default_rng(7)
    scalar, vector = rng.normal(size=n) * 1e3, rng.normal(size=(n, 3))
    patches = patch_types(Case(case))
    write_cell_field(case / "0", "particleSp", scalar, patches)
    write_cell_field(case / "0", "particleForce", vector, patches)
    back = read_cell_fields(Case(case), ["particleSp", "particleForce"])
    assert back["particleSp"].dtype == np.float64
    np.testing.assert_array_equal(back["particleSp"], scalar)
    np.testing.assert_array_equal(back["particleForce"], vector)


def test_uniform_fields_are_one_value_per_cell(small_riser):
    scene, case = small_riser
    n = AxisymmetricMesh.from_geometry(scene.geometry).n_cells
    back = read_cell_fields(Case(case), ["U", "p"])  # 0/: uniform (0 0 U_b) and uniform 0
    assert back["U"].shape == (n, 3) and back["p"].shape == (n,)
    np.testing.assert_array_equal(back["U"], np.broadcast_to(back["U"][0], (n, 3)))
    assert np.all(back["p"] == back["p"][0])


def test_written_values_keep_full_precision(small_riser, tmp_path):
    value = np.array([0.1 + 1e-15, np.pi, -1.0 / 3.0])
    path = write_cell_field(tmp_path, "particleSp", value, {"walls": "wall", "front": "wedge"})
    text = path.read_text()
    assert all(repr(float(v)) in text or f"{v:.17g}" in text for v in value)
    assert "type            wedge;" in text and "type            zeroGradient;" in text


def test_block_mesh_cells_are_the_structured_index(small_riser):
    scene, case = small_riser
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    for func in ("writeCellCentres", "writeCellVolumes"):
        run_app(Case(case), "postProcess", ["-func", func, "-time", "0"], log=Case(case).log(func))
    values = read_cell_fields(Case(case), ["C", "V"])
    centres = values["C"].astype(float)
    radius = np.hypot(centres[:, 0], centres[:, 1])
    np.testing.assert_array_equal(mesh.locate(radius, centres[:, 2]), np.arange(mesh.n_cells))
    assert np.all(np.abs(centres[:, 1]) < 1e-6)  # symmetric about the x-z plane: U_x is radial
    np.testing.assert_allclose(values["V"], mesh.wedge_volumes(), rtol=2e-6)
