"""Fully developed periodic pipe, Re = 149 333 (DESIGN §8): Colebrook/Prandtl f = 0.0166, so
dp/dz = f rho U_b^2 / (2 D) = 2.27 Pa/m at rho = 1.2; U_c/U_b = 1.17-1.22 (log-law profiles)."""

import pytest

from foamcouple.case import Case
from foamcouple.mesh import graded_faces

pytestmark = pytest.mark.openfoam


def test_pressure_gradient_matches_colebrook(pipe_case, summary_of):
    summary = summary_of(pipe_case)
    assert summary["converged"]
    assert summary["dp_dz"] == pytest.approx(2.27, rel=0.08)


def test_centreline_over_bulk_velocity(pipe_case, summary_of):
    assert 1.15 <= summary_of(pipe_case)["Uc_over_Ub"] <= 1.25


def test_wall_cell_is_in_the_log_law_range(pipe_case, summary_of):
    scene = Case(pipe_case).scene
    g = scene.geometry
    faces = graded_faces(g.diameter / 2, g.cells_radial, g.radial_grading)
    friction_velocity = (summary_of(pipe_case)["dp_dz"] * g.diameter / 4 / scene.gas.density) ** 0.5
    y_plus = 0.5 * (faces[-1] - faces[-2]) * friction_velocity / scene.gas.kinematic_viscosity
    assert 30 <= y_plus <= 100
