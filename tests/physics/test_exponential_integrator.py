"""The exponential update is exact for Stokes drag in a constant gas velocity, for any dt/tau.

Analytic solution with a = g (1 - rho_g/rho_p), v_inf = u + a tau:
v(t) = v_inf + (v0 - v_inf) e^{-t/tau},  x(t) = x0 + v_inf t + (v0 - v_inf) tau (1 - e^{-t/tau}).
Tolerance 1e-10 (absolute on v; on x relative to max(1 m, |x|), as x reaches 1e3 m at dt/tau = 1e3):
only round-off separates the composed steps from the formula.
"""

import math

import numpy as np
import pytest

from foamcouple.gas_field import GasField
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.scene import Scene
from foamcouple.tracker import GRAVITY, Tracker

RHO_P, RHO_G, MU = 1000.0, 1.2, 1.8e-5
GAS_U = np.array([0.0, 0.0, 3.0])


def stokes_tracker(diameter, x0, v0):
    scene = Scene().replace(**{"dispersion.model": "off", "particles.drag": "Stokes"})
    mesh = AxisymmetricMesh(radius=1e5, length=1e6, cells_radial=1, cells_axial=1, radial_grading=1.0,
                            wedge_angle_deg=5.0)
    gas = GasField.uniform(mesh, u_z=GAS_U[2], k=0.0, density=RHO_G, viscosity=MU)
    tracker = Tracker(scene, gas, parcel_weight=1.0, inject=False)
    tracker.add_parcels(x0[None, :], v0[None, :], diameter=diameter, density=RHO_P)
    return tracker


@pytest.mark.parametrize("ratio", [1e-3, 0.1, 1.0, 10.0, 1e3])
def test_matches_the_analytic_solution(ratio):
    # Arrange
    diameter = 1e-4
    tau = RHO_P * diameter**2 / (18 * MU)
    dt, steps = ratio * tau, 40
    x0, v0 = np.array([0.1, -0.2, 5e5]), np.array([0.5, -0.3, 1.0])
    tracker = stokes_tracker(diameter, x0, v0)
    v_inf = GAS_U + np.array(GRAVITY) * (1 - RHO_G / RHO_P) * tau
    # Act
    worst_v = worst_x = 0.0
    for step in range(1, steps + 1):
        tracker.step(dt)
        t = step * dt
        v_exact = v_inf + (v0 - v_inf) * math.exp(-t / tau)
        x_exact = x0 + v_inf * t + (v0 - v_inf) * tau * -math.expm1(-t / tau)
        worst_v = max(worst_v, np.max(np.abs(tracker.cloud.velocity[0] - v_exact)))
        worst_x = max(worst_x, np.max(np.abs(tracker.cloud.position[0] - x_exact) / np.maximum(1.0, np.abs(x_exact))))
    # Assert
    assert worst_v < 1e-10
    assert worst_x < 1e-10


def test_tracer_limit_slip_is_gravity_times_tau():
    # tau = 1e-6 s at dt = 2 ms (dt/tau = 2000): v - u = a tau to 1e-9, no blow-up
    tau = 1e-6
    diameter = math.sqrt(18 * MU * tau / RHO_P)
    tracker = stokes_tracker(diameter, np.array([0.0, 0.0, 5e5]), np.array([10.0, -5.0, 100.0]))
    for _ in range(100):
        tracker.step(0.002)
    slip = tracker.cloud.velocity[0] - GAS_U
    expected = np.array(GRAVITY) * (1 - RHO_G / RHO_P) * tau
    assert np.all(np.isfinite(tracker.cloud.position[0]))
    assert np.max(np.abs(slip - expected)) < 1e-9
