"""Settling from rest in still air with Schiller–Naumann drag (DESIGN §8 verification table).

d = 0.406 mm, rho_p = 1038, air rho = 1.2, mu = 1.8e-5: v_t = 1.6856 m/s (Re 45.6);
from rest v = 0.8168, 1.2811, 1.6520 m/s at t = 0.1, 0.2, 0.5 s (the converged ODE solution).
The exponential update freezes tau over each step at the step's slip: a first-order error in dt,
measured 0.08 % at t = 0.1 s for dt = 2 ms, inside the 0.5 % asked.
"""

import numpy as np
import pytest

from foamcouple.gas_field import GasField
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.scene import Scene
from foamcouple.tracker import Tracker


def still_air_tracker():
    scene = Scene().replace(**{"dispersion.model": "off", "particles.drag": "SchillerNaumann"})
    mesh = AxisymmetricMesh(radius=10.0, length=100.0, cells_radial=1, cells_axial=1, radial_grading=1.0,
                            wedge_angle_deg=5.0)
    gas = GasField.uniform(mesh, u_z=0.0, k=0.0, density=1.2, viscosity=1.8e-5)
    tracker = Tracker(scene, gas, parcel_weight=1.0, inject=False)
    tracker.add_parcels(np.array([[0.0, 0.0, 99.0]]), np.zeros((1, 3)), diameter=0.406e-3, density=1038.0)
    return tracker


def test_velocity_from_rest_and_terminal_velocity():
    # Arrange
    tracker = still_air_tracker()
    reference = {50: 0.8168, 100: 1.2811, 250: 1.6520}
    measured = {}
    # Act
    for step in range(1, 2001):
        tracker.step(0.002)
        if step in reference:
            measured[step] = -tracker.cloud.velocity[0, 2]
    terminal = -tracker.cloud.velocity[0, 2]
    # Assert
    for step, v in reference.items():
        assert measured[step] == pytest.approx(v, rel=5e-3), f"t = {step * 0.002} s"
    assert terminal == pytest.approx(1.6856, rel=1e-3)
    assert abs(tracker.cloud.velocity[0, 0]) + abs(tracker.cloud.velocity[0, 1]) == 0.0
