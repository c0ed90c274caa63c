"""The Langevin model's diffusivity, tracers and heavy particles with drift (DESIGN §4, §8).

* Tracers in uniform k, epsilon, zero mean flow: the fluid seen is an OU process with T_L = 0.15 k/eps
  (``physics.dispersion.lagrangian_time``), held constant over the kernel's pieces h = min(dt, 0.1 T_L)
  and updated exactly between them, whose exact mean square displacement per direction is
  h^2 sigma^2 [n + 2 sum_{m=1}^{n-1} (n - m) a^m], a = e^{-h/T}, after n pieces from a stationary start;
  the long-time slope is ``langevin_discrete_diffusivity`` -> sigma^2 T_L = nu_t/Sc_t.
* Heavy particles falling with drift v_d >> sigma: across the drift the fluid seen decorrelates in
  T_perp = T_L / sqrt(1 + 4 (beta v_d/sigma)^2) (Csanady 1963), and the particles' long-time lateral
  diffusivity is the fluid seen's: D_perp = sigma^2 T_perp (discretised as above). The slip seen is
  |v_d e_z + sigma w| ~ v_d (1 + (3/2)(sigma/v_d)^2): at v_d/sigma = 10 the prediction with v_d is 1.5 % high.

Tolerance: <x^2> over N Gaussian displacements has relative SE sqrt(2/N) = 0.71 % at N = 40 000 per
direction; 4 % (5.6 SE) for tracers, 4 % + the 1.5 % slip bias for the heavy particles.
"""

import math

import numpy as np
import pytest

from foamcouple.backends.numba.move import CROSSING_FRACTION, TRACER_FRACTION
from foamcouple.gas_field import GasField
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.physics.dispersion import (crossing_time_scales, eddy_velocity_variance, lagrangian_time,
                                           langevin_diffusivity, langevin_discrete_diffusivity)
from foamcouple.scene import Scene
from foamcouple.tracker import Tracker

K, EPS, PARCELS = 1.0, 1.0, 40_000


def _piecewise_msd(variance, t, h, n):
    a = math.exp(-h / t)
    m = np.arange(1, n)
    return h * h * variance * (n + 2.0 * np.sum((n - m) * a**m))


def _run(dt, steps, gravity, diameter, density, drag="Stokes"):
    scene = Scene().replace(**{"dispersion.model": "langevin", "particles.drag": drag, "run.seed": 2025,
                               "collisions.scheme": "off"})
    mesh = AxisymmetricMesh(radius=200.0, length=400.0, cells_radial=1, cells_axial=1, radial_grading=1.0,
                            wedge_angle_deg=5.0)
    gas = GasField.uniform(mesh, u_z=0.0, k=K, epsilon=EPS, density=1.2, viscosity=1.8e-5)
    tracker = Tracker(scene, gas, parcel_weight=1.0, inject=False, gravity=gravity)
    start = np.tile([0.0, 0.0, 300.0], (PARCELS, 1))
    tracker.add_parcels(start, np.zeros((PARCELS, 3)), diameter=diameter, density=density)
    return tracker, start


def test_tracer_diffusivity_is_the_ou_prediction_and_nu_t_over_sc_t():
    t_l = lagrangian_time(K, EPS)
    h = min(0.01, TRACER_FRACTION * t_l)
    tracker, start = _run(dt=h, steps=0, gravity=(0.0, 0.0, 0.0), diameter=1e-6, density=1000.0)
    steps = int(round(30 * t_l / h))
    tracker.run(steps, h)
    msd = np.mean((tracker.cloud.live("position") - start) ** 2, axis=0)
    expected = _piecewise_msd(eddy_velocity_variance(K), t_l, h, steps)
    np.testing.assert_allclose(msd, expected, rtol=0.04)
    assert langevin_diffusivity(K, EPS) == pytest.approx(0.09 / 0.9 * K**2 / EPS)  # nu_t / Sc_t
    assert langevin_discrete_diffusivity(eddy_velocity_variance(K), t_l, h) == pytest.approx(
        langevin_diffusivity(K, EPS), rel=0.01)


def test_heavy_particles_lateral_diffusivity_falls_with_the_drift_as_csanady():
    sigma = math.sqrt(eddy_velocity_variance(K))
    v_d = 10.0 * sigma
    density, diameter = 1000.0, 1e-4
    tau = density * diameter**2 / (18 * 1.8e-5)
    gravity = -v_d / (tau * (1.0 - 1.2 / density))
    t_l = lagrangian_time(K, EPS)
    _, t_perp = crossing_time_scales(t_l, sigma, v_d)
    h = min(TRACER_FRACTION * t_l, CROSSING_FRACTION * t_perp)
    tracker, start = _run(dt=h, steps=0, gravity=(0.0, 0.0, gravity), diameter=diameter, density=density)
    velocity = tracker.cloud.live("velocity")
    velocity[:, 2] = -v_d
    warm = int(round(5 * max(tau, t_perp) / h))
    tracker.run(warm, h)
    begin = tracker.cloud.live("position").copy()
    steps = int(round(60 * max(tau, t_perp) / h))
    tracker.run(steps, h)
    displacement = tracker.cloud.live("position") - begin
    measured = np.mean(displacement[:, :2] ** 2, axis=0) / (2 * steps * h)
    predicted = langevin_discrete_diffusivity(sigma**2, t_perp, h)
    assert predicted < 0.06 * langevin_diffusivity(K, EPS)  # the drift cuts D_perp to 1/sqrt(401) of the tracers'
    np.testing.assert_allclose(measured, predicted, rtol=0.055)
