"""The Langevin model's dispersion, tracers and heavy particles with drift, at pieces as long as T_L and beyond
(DESIGN §4, §8): the joint (w, v, x) transition is exact in distribution, so no piece length enters.

* Tracers in uniform k, epsilon, zero mean flow: the fluid seen is an OU process with T_L = 0.15 k/eps
  (``physics.dispersion.lagrangian_time``); from a stationary start <x^2> = 2 sigma^2 T_L^2 (t/T_L - 1 + e^{-t/T_L})
  per direction (Taylor 1921), -> 2 (nu_t/Sc_t) t. The step is h = T_L and 5 T_L: holding the fluid seen over a
  piece (the scheme before issue 30) gives sigma^2 (h/2) coth(h/2T) at long times, +8 % and +150 % there.
* Heavy particles falling with drift v_d >> sigma: across the drift the fluid seen decorrelates in
  T = T_perp = T_L / sqrt(1 + 4 (beta v_d/sigma)^2) (Csanady 1963); a first-order (Stokes) particle driven by it has
  the velocity autocorrelation sigma^2 beta (beta e^{-s/T} - alpha e^{-s/tau}) / (beta^2 - alpha^2), alpha = 1/T,
  beta = 1/tau (Tchen 1947; Hinze 1975 §5-5), so <x^2>(t) = 2 integral_0^t (t - s) R(s) ds from a stationary state,
  -> 2 sigma^2 T_perp t. The step is T_perp and 4 T_perp, tau/T_perp = 4.1 (the kernel's crossing times are those of
  the settling slip a tau = v_d, as here, where no mean slip was measured).

Tolerance: <x^2> over N Gaussian displacements has relative SE sqrt(2/N) = 0.71 % at N = 40 000 per direction,
two directions averaged 0.5 %: 3 % (4 SE per axis, 6 SE averaged). Measured: tracers 0.997-1.004 of the formula,
heavy particles 0.996 and 0.999.
"""

import math

import numpy as np
import pytest

from foamcouple.gas_field import GasField
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.physics.dispersion import (crossing_time_scales, eddy_velocity_variance, lagrangian_time,
                                           langevin_diffusivity, ou_mean_square_displacement)
from foamcouple.scene import Scene
from foamcouple.tracker import Tracker

K, EPS, PARCELS = 1.0, 1.0, 40_000


def _tracker(gravity, diameter, density):
    scene = Scene().replace(**{"dispersion.model": "langevin", "particles.drag": "Stokes", "run.seed": 2025,
                               "collisions.scheme": "off"})
    mesh = AxisymmetricMesh(radius=200.0, length=400.0, cells_radial=1, cells_axial=1, radial_grading=1.0,
                            wedge_angle_deg=5.0)
    gas = GasField.uniform(mesh, u_z=0.0, k=K, epsilon=EPS, density=1.2, viscosity=1.8e-5)
    tracker = Tracker(scene, gas, parcel_weight=1.0, inject=False, gravity=gravity)
    start = np.tile([0.0, 0.0, 300.0], (PARCELS, 1))
    tracker.add_parcels(start, np.zeros((PARCELS, 3)), diameter=diameter, density=density)
    return tracker, start


def particle_mean_square_displacement(variance, t, tau, duration):
    """2 integral_0^t (t - s) R(s) ds for R(s) = sigma^2 beta (beta e^{-alpha s} - alpha e^{-beta s})/(beta^2 -
    alpha^2), the Stokes particle's velocity autocorrelation in an OU fluid (module docstring)."""
    alpha, beta = 1.0 / t, 1.0 / tau

    def ramp(rate):  # integral_0^t (t - s) e^{-rate s} ds
        return duration / rate + math.expm1(-rate * duration) / rate**2

    return 2.0 * variance * beta * (beta * ramp(alpha) - alpha * ramp(beta)) / (beta**2 - alpha**2)


@pytest.mark.parametrize("pieces_per_t_l", [1.0, 5.0])
def test_tracer_dispersion_is_the_ou_process_at_any_piece_length(pieces_per_t_l):
    t_l = lagrangian_time(K, EPS)
    h = pieces_per_t_l * t_l
    tracker, start = _tracker(gravity=(0.0, 0.0, 0.0), diameter=1e-6, density=1000.0)
    steps = int(round(30 * t_l / h))
    tracker.run(steps, h)
    msd = np.mean((tracker.cloud.live("position") - start) ** 2, axis=0)
    expected = ou_mean_square_displacement(eddy_velocity_variance(K), t_l, steps * h)
    np.testing.assert_allclose(msd, expected, rtol=0.03)
    assert langevin_diffusivity(K, EPS) == pytest.approx(0.09 / 0.9 * K**2 / EPS)  # nu_t / Sc_t
    assert expected / (2 * steps * h) == pytest.approx(langevin_diffusivity(K, EPS), rel=0.04)  # 30 T_L: near D


@pytest.mark.parametrize("pieces_per_t_perp", [1.0, 4.0])
def test_heavy_particles_lateral_dispersion_falls_with_the_drift_as_csanady(pieces_per_t_perp):
    sigma = math.sqrt(eddy_velocity_variance(K))
    v_d = 10.0 * sigma
    density, diameter = 1000.0, 1e-4
    tau = density * diameter**2 / (18 * 1.8e-5)
    gravity = -v_d / (tau * (1.0 - 1.2 / density))
    _, t_perp = crossing_time_scales(lagrangian_time(K, EPS), sigma, v_d)
    h = pieces_per_t_perp * t_perp
    tracker, _ = _tracker(gravity=(0.0, 0.0, gravity), diameter=diameter, density=density)
    tracker.cloud.live("velocity")[:, 2] = -v_d
    tracker.run(int(round(8 * tau / h)), h)  # to the stationary state: e^{-8} of the start's deviation
    begin = tracker.cloud.live("position").copy()
    steps = int(round(40 * tau / h))
    tracker.run(steps, h)
    msd = np.mean((tracker.cloud.live("position") - begin)[:, :2] ** 2)
    expected = particle_mean_square_displacement(sigma**2, t_perp, tau, steps * h)
    assert sigma**2 * t_perp < 0.06 * langevin_diffusivity(K, EPS)  # the drift cuts D_perp to 1/sqrt(401)
    assert msd == pytest.approx(expected, rel=0.03)
