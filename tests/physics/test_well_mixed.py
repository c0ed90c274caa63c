"""Thomson's (1987) well-mixed condition with walls: tracers that start uniform stay uniform (DESIGN §4, §8).

Uniform k, epsilon inside the seed riser's geometry (R = 0.14 m, 20 graded rings), zero mean flow, no gravity,
elastic frictionless walls, tracers of 1 um (tau_p = 3 us). Every dispersion model must keep them uniform in
every radial ring, the wall ring included, and in a 0.5 mm layer at the wall (wave 1's eddy model without the
wall reflection held 3.5x the uniform concentration in the wall ring, 42-80x within 0.05 mm).

Statistics: at the end, N tracers are independent and uniform in area if the condition holds, so the count
in ring j is binomial with p_j = (r_{j+1}^2 - r_j^2)/R^2, sigma_j = sqrt(N p_j (1 - p_j)); every ring (and the
wall layer) must be within 3 sigma_j. Fixed seeds: the same draw every run. The axial spread over the run
(sqrt(2 D t) ~ 5 cm) keeps every tracer far from the inlet and outlet.
"""

import numpy as np
import pytest

from foamcouple.gas_field import GasField
from foamcouple.mesh import AxisymmetricMesh
from foamcouple.physics.dispersion import lagrangian_time
from foamcouple.scene import Scene
from foamcouple.tracker import Tracker

K, EPSILON, TRACERS, DT = 0.1, 0.5, 60_000, 0.002
WALL_LAYER = 0.5e-3  # m


def _ring_deviations(mesh, radii, edges):
    """(count - expected)/sigma per annulus between ``edges``."""
    counts, _ = np.histogram(radii, bins=edges)
    p = np.diff(edges**2) / mesh.radius**2
    expected = len(radii) * p
    return (counts - expected) / np.sqrt(expected * (1.0 - p))


@pytest.mark.parametrize("model, lifetime", [("langevin", "fixed"), ("eddy", "fixed"), ("eddy", "exponential")])
def test_tracers_stay_uniform_in_every_ring_with_walls(model, lifetime):
    # Arrange
    scene = Scene().replace(**{"dispersion.model": model, "dispersion.lifetime": lifetime, "particles.drag": "Stokes",
                               "particles.wall_restitution": 1.0, "particles.wall_friction": 0.0,
                               "collisions.scheme": "off", "run.seed": 7})
    mesh = AxisymmetricMesh.from_geometry(scene.geometry)
    tracker = Tracker(scene, GasField.uniform(mesh, u_z=0.0, k=K, epsilon=EPSILON), parcel_weight=1.0,
                      inject=False, gravity=(0.0, 0.0, 0.0))
    rng = np.random.default_rng(3)
    r = (mesh.radius - 0.5e-6) * np.sqrt(rng.random(TRACERS))
    phi = rng.uniform(0.0, 2.0 * np.pi, TRACERS)
    start = np.column_stack((r * np.cos(phi), r * np.sin(phi), rng.uniform(1.0, 4.0, TRACERS)))
    tracker.add_parcels(start, np.zeros((TRACERS, 3)), diameter=1e-6, density=1000.0)
    steps = int(25 * lagrangian_time(K, EPSILON) / DT)  # 25 T_L (T_L = 30 ms; the eddy lifetime is 40 ms)
    # Act
    tracker.run(steps, DT)
    # Assert
    position = tracker.cloud.live("position")
    radii = np.hypot(position[:, 0], position[:, 1])
    assert tracker.cloud.n == TRACERS and tracker.balance.counters[4] > TRACERS  # all stayed; walls were hit
    rings = _ring_deviations(mesh, radii, mesh.r_faces)
    assert np.all(np.abs(rings) < 3.0), np.round(rings, 2)
    layer = _ring_deviations(mesh, radii, np.array([mesh.radius - WALL_LAYER, mesh.radius]))
    assert abs(layer[0]) < 3.0, layer
