"""Mass balance over a riser run, no parcel outside the domain, and the wall rebound's invariants."""

import math

import numpy as np
import pytest

from foamcouple.backends.numba.move import wall_rebound
from foamcouple.gas_field import GasField
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.scene import Scene
from foamcouple.tracker import Tracker


def riser_tracker(**overrides):
    scene = Scene().replace(**{"geometry.length": 1.0, "geometry.cells_axial": 40, "geometry.cells_radial": 10,
                               "particles.parcels": 4000, "particles.mass_flux": 30.0, **overrides})
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    # a core–annulus gas: fast core, slow wall region, high k at the wall (sub-stepping there)
    r, _ = mesh.cell_centres_rz()
    u_z = 8.0 * (1 - (r / mesh.radius) ** 6) + 0.5
    u_r = -0.3 * r / mesh.radius
    k = 0.05 + 2.0 * (r / mesh.radius) ** 8
    eps = 0.5 + 400.0 * (r / mesh.radius) ** 12
    gas = GasField(mesh, u_r, u_z, k, eps, 0.09 * k**2 / eps, 1.2, 1.8e-5)
    return Tracker(scene, gas)


def test_injected_equals_left_plus_resident_and_no_parcel_outside():
    # Arrange
    tracker = riser_tracker(**{"particles.sort_interval": 3})
    # Act
    for _ in range(400):
        tracker.step()
        assert tracker.outside_count() == 0
    # Assert
    b = tracker.balance
    assert b.outlet_mass > 0 and b.counters[4] > 0  # parcels left, and walls were hit
    assert abs(tracker.mass_defect) <= 1e-13 * b.injected_mass
    assert tracker.cloud.resident_count + b.counters[1] + b.counters[3] == b.injected_parcels


def test_elastic_frictionless_rebound_conserves_energy_and_spin():
    rng = np.random.default_rng(7)
    for _ in range(1000):
        v, w = rng.normal(size=3), rng.normal(size=3) * 100
        phi = rng.uniform(0, 2 * math.pi)
        n = (math.cos(phi), math.sin(phi), 0.0)
        out = wall_rebound(*v, *w, *n, 4e-4, 1.0, 0.0)
        assert sum(c * c for c in out[:3]) == pytest.approx(v @ v, rel=1e-14, abs=1e-300)
        assert out[3:] == tuple(w)


def test_rebound_restitution_and_friction_regimes():
    n = (1.0, 0.0, 0.0)
    d, e = 4e-4, 0.8
    # normal: v_n' = -e v_n
    out = wall_rebound(2.0, 0.3, 0.0, 0.0, 0.0, 0.0, *n, d, e, 0.0)
    assert out[0] == pytest.approx(-e * 2.0, rel=1e-15) and out[1] == 0.3
    # sticking (large mu): the tangential contact velocity v_t + (d/2)(omega x n)_t vanishes
    vx, vy, vz, wx, wy, wz = wall_rebound(2.0, 0.3, -0.1, 5.0, -2.0, 7.0, *n, d, e, 10.0)
    contact = np.array([vx, vy, vz]) + 0.5 * d * np.cross([wx, wy, wz], n)
    assert np.allclose(contact[1:], 0.0, atol=1e-14)
    # sliding (small mu): the tangential impulse is mu (1 + e) m v_n
    vx, vy, vz, *_ = wall_rebound(2.0, 3.0, 0.0, 0.0, 0.0, 0.0, *n, d, e, 0.1)
    assert vy == pytest.approx(3.0 - 0.1 * (1 + e) * 2.0, rel=1e-14) and vz == 0.0


def test_elastic_frictionless_walls_conserve_kinetic_energy_in_a_run():
    # no gravity, negligible drag (mu_gas = 1e-30: tau ~ 1e28 s) -> speed changes only at the wall
    scene = Scene().replace(**{"dispersion.model": "off", "particles.wall_restitution": 1.0,
                               "particles.wall_friction": 0.0})
    mesh = AxisymmetricMesh(radius=0.1, length=1e6, cells_radial=5, cells_axial=1, radial_grading=0.5,
                            wedge_angle_deg=5.0)
    gas = GasField.uniform(mesh, u_z=0.0, k=0.0, density=1e-30, viscosity=1e-30)
    tracker = Tracker(scene, gas, parcel_weight=1.0, inject=False, gravity=(0.0, 0.0, 0.0))
    rng = np.random.default_rng(3)
    count = 2000
    r = 0.09 * np.sqrt(rng.random(count))
    phi = rng.uniform(0, 2 * np.pi, count)
    position = np.column_stack((r * np.cos(phi), r * np.sin(phi), np.full(count, 5e5)))
    tracker.add_parcels(position, rng.normal(size=(count, 3)), diameter=4e-4, density=1000.0)
    energy0 = np.sum(tracker.cloud.live("velocity") ** 2)
    tracker.run(500, 0.01)
    assert tracker.balance.counters[4] > 5 * count  # many bounces
    assert tracker.outside_count() == 0
    assert np.sum(tracker.cloud.live("velocity") ** 2) == pytest.approx(energy0, rel=1e-12)
