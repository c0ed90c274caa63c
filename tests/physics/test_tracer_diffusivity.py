"""Tracers (tau_p -> 0) in uniform isotropic turbulence, zero mean flow, effectively unbounded domain.

Prediction (``physics.dispersion.tracer_diffusivity``): D = sigma^2 t_e / 2 for fixed lifetimes,
D = sigma^2 t_e for exponential ones (sigma^2 = 2k/3). Every parcel starts with a fresh eddy at t = 0,
so at time t the exact mean square displacement per direction is
  fixed:       sigma^2 (m t_e^2 + (t - m t_e)^2),  m = floor(t / t_e),
  exponential: 2 sigma^2 t_e (t - t_e (1 - e^{-t/t_e}))
(renewal process); we compare the measured <x_i^2> with these, i.e. D = <x^2>/2t up to the known
start-up term. The tracer's lag (tau_p / t_e ~ 1e-5) is negligible.

Tolerance: x_i(t) is (close to) Gaussian, so the sample mean of x_i^2 over N parcels has relative
standard error sqrt(2/N) = 0.71 % for N = 40 000; 4 % is 5.6 standard errors for one direction and
4 standard errors for the difference of two directions.
"""

import math

import numpy as np
import pytest

from foamcouple.gas_field import GasField
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.physics.dispersion import eddy_lifetime, eddy_velocity_variance, tracer_diffusivity
from foamcouple.scene import Scene
from foamcouple.tracker import Tracker

K, EPS, PARCELS = 1.0, 1.0, 40_000


def run_tracers(lifetime, dt, steps):
    scene = Scene().replace(**{"dispersion.model": "eddy", "dispersion.lifetime": lifetime,
                               "particles.drag": "Stokes", "run.seed": 2024})
    mesh = AxisymmetricMesh(radius=100.0, length=200.0, cells_radial=1, cells_axial=1, radial_grading=1.0,
                            wedge_angle_deg=5.0)
    gas = GasField.uniform(mesh, u_z=0.0, k=K, epsilon=EPS, density=1.2, viscosity=1.8e-5)
    tracker = Tracker(scene, gas, parcel_weight=1.0, inject=False, gravity=(0.0, 0.0, 0.0))
    start = np.tile([0.0, 0.0, 100.0], (PARCELS, 1))
    tracker.add_parcels(start, np.zeros((PARCELS, 3)), diameter=1e-6, density=1000.0)
    tracker.run(steps, dt)
    assert tracker.cloud.n == PARCELS and tracker.balance.counters[1] == 0  # none left the domain
    displacement = tracker.cloud.live("position") - start
    return np.mean(displacement**2, axis=0), steps * dt, tracker


def test_fixed_lifetime_diffusivity_equals_prediction_in_three_directions():
    t_e = eddy_lifetime(K, EPS)
    msd, t, _ = run_tracers("fixed", dt=0.05, steps=200)  # t = 10 s ~ 50 t_e; dt < t_e
    m = math.floor(t / t_e)
    expected = eddy_velocity_variance(K) * (m * t_e**2 + (t - m * t_e) ** 2)
    assert expected / (2 * t) == pytest.approx(tracer_diffusivity(K, EPS, "fixed"), rel=0.01)
    np.testing.assert_allclose(msd, expected, rtol=0.04)
    assert max(msd) / min(msd) - 1 < 0.04


def test_exponential_lifetime_with_substeps_equals_prediction():
    t_e = eddy_lifetime(K, EPS)
    msd, t, tracker = run_tracers("exponential", dt=0.5, steps=20)  # dt = 2.5 t_e: every step sub-steps
    expected = 2 * eddy_velocity_variance(K) * t_e * (t - t_e * -math.expm1(-t / t_e))
    assert tracker.balance.counters[6] > 2 * 20 * PARCELS  # sub-steps taken, dispersion not dropped
    np.testing.assert_allclose(msd, expected, rtol=0.04)
    assert max(msd) / min(msd) - 1 < 0.04
    assert expected / (2 * t) == pytest.approx(tracer_diffusivity(K, EPS, "exponential"), rel=0.03)
