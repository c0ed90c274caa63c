"""The rough wall (``particles.wall_model = "rough"``, Sommerfeld & Huber 1999; :mod:`foamcouple.physics.wall`).

* **Roughness angle given the impact angle.** Frictionless, no spin: one impact on the normal tilted by gamma
  gives the wall-normal velocity v_n' = |v| (sin(alpha) - (1 + e) sin(alpha + gamma) cos(gamma)) (v_n > 0
  towards the wall), and gamma has the truncated normal N(0, Delta gamma | gamma > -alpha) (shadow effect).
  At alpha = 45 deg, Delta gamma = 3.8 deg every rebound leaves after one impact (a second needs
  gamma < -20 deg, 5 sigma): the kernel's mean v_n' over 40 000 impacts must be the quadrature of that closed
  form within 3 standard errors (at alpha = 30 deg, 6.5 deg, 2 % of the parcels, gamma < -14 deg, hit the
  roughness twice); at alpha = 2 deg
  (grazing, shadowed) every angle drawn is > -alpha, the parcels all leave the wall, and their mean
  rebound angle is larger than the smooth wall's (S&H's finding: roughness raises small rebound angles).
* **In the riser.** Rough walls keep every parcel inside, the mass balance to round-off, and change the
  wall hits' outcome (not bit-identical to smooth); smooth walls are the default.
"""

import math

import numpy as np

from foamcouple.backends.numba.move import rough_rebound, wall_rebound
from foamcouple.backends.numba.streams import stream
from foamcouple.gas_field import GasField
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.physics.wall import mean_roughness_angle
from foamcouple.scene import Scene
from foamcouple.tracker import Tracker

IMPACTS, E = 40_000, 0.8


def _impacts(alpha_deg, roughness_deg, friction=0.0):
    """Rebound velocities of IMPACTS unit-speed parcels hitting the wall normal (1, 0, 0) at alpha."""
    alpha, roughness = math.radians(alpha_deg), math.radians(roughness_deg)
    v = np.array([math.sin(alpha), 0.0, math.cos(alpha)])
    out = np.empty((IMPACTS, 3))
    for i in range(IMPACTS):
        _, *w = rough_rebound(np.uint64(stream(9, 0, i)), *v, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1e-3, E, friction, roughness)
        out[i] = w[:3]
    return out


def _expected_normal_velocity(alpha, roughness):
    """E[v_n'] over the truncated normal, by quadrature."""
    gamma = np.linspace(-alpha, 8.0 * roughness, 200_001)
    density = np.exp(-0.5 * (gamma / roughness) ** 2)
    value = math.sin(alpha) - (1.0 + E) * np.sin(alpha + gamma) * np.cos(gamma)
    return float(np.trapezoid(value * density, gamma) / np.trapezoid(density, gamma))


def test_mean_rebound_normal_velocity_matches_the_truncated_normal_closed_form():
    # Act
    rebound = _impacts(45.0, 3.8)
    # Assert
    normal = rebound[:, 0]
    assert np.all(normal < 0.0)
    expected = _expected_normal_velocity(math.radians(45.0), math.radians(3.8))
    error = normal.std(ddof=1) / math.sqrt(IMPACTS)
    assert abs(normal.mean() - expected) < 3.0 * error, (normal.mean(), expected, error)
    smooth = wall_rebound(math.sqrt(0.5), 0.0, math.sqrt(0.5), 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1e-3, E, 0.0)
    assert normal.std() > 0.05 * abs(smooth[0])  # the rough wall scatters
    twice = _impacts(30.0, 6.5)
    assert np.all(twice[:, 0] < 0.0)  # those that met the roughness twice left too


def test_grazing_impacts_are_shadowed_and_rebound_steeper_than_on_a_smooth_wall():
    # Act
    rebound = _impacts(2.0, 6.5, friction=0.3)
    # Assert
    assert np.all(rebound[:, 0] < 0.0)  # every parcel leaves the wall
    angle = np.degrees(np.arctan2(-rebound[:, 0], np.hypot(rebound[:, 1], rebound[:, 2])))
    smooth = wall_rebound(math.sin(math.radians(2.0)), 0.0, math.cos(math.radians(2.0)), 0.0, 0.0, 0.0, 1.0, 0.0,
                          0.0, 1e-3, E, 0.3)
    smooth_angle = math.degrees(math.atan2(-smooth[0], math.hypot(smooth[1], smooth[2])))
    assert angle.mean() > 2.0 * smooth_angle
    # the truncated normal's mean, for the first angle drawn (a closed form of the shadow effect)
    assert mean_roughness_angle(math.radians(2.0), math.radians(6.5)) > 0.0


def test_rough_walls_keep_every_parcel_and_the_mass_balance():
    # Arrange
    base = {"dispersion.model": "langevin", "collisions.scheme": "off", "run.seed": 3, "particles.parcels": 2000}
    mesh = AxisymmetricMesh(radius=0.05, length=1.0, cells_radial=6, cells_axial=10, radial_grading=0.5,
                            wedge_angle_deg=5.0)
    gas = GasField.uniform(mesh, u_z=6.0, k=0.5, epsilon=5.0)
    results = {}
    for model in ("smooth", "rough"):
        scene = Scene().replace(**base, **{"particles.wall_model": model})
        tracker = Tracker(scene, gas)
        # Act
        tracker.run(200)
        results[model] = tracker.cloud.live("velocity").copy()
        # Assert
        assert tracker.balance.counters[4] > 500  # walls were hit
        assert tracker.outside_count() == 0
        assert abs(tracker.mass_defect) <= 1e-12 * tracker.balance.injected_mass
    assert Scene().particles.wall_model == "smooth"
    assert results["smooth"].shape != results["rough"].shape or not np.array_equal(results["smooth"], results["rough"])
